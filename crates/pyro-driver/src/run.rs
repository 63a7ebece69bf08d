//! Running a scene: the step loop with outputs, checkpoints and progress.

use crate::checkpoint::{self, Checkpoint, CheckpointError, Schedule};
use crate::composition::{Composition, StepError};
use crate::output::{self, DiagnosticsCsv, num, vtu::PvdCollection};
use crate::scene::{LoadedScene, SceneError};
use crate::{build, probes};
use rigid_pellets::ShapeDim;
use sph_kernels::Space;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("run stopped: {0}")]
    Step(#[from] StepError),
    #[error("cannot write output {path}: {source}")]
    Output {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl RunError {
    /// CLI exit code: 2 for bad input, 1 for a run that failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            RunError::Scene(_) | RunError::Checkpoint(_) => 2,
            _ => 1,
        }
    }
}

fn io_at(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Output {
        path: path.to_owned(),
        source,
    }
}

#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Draw a progress bar (a terminal) or print progress lines.
    pub progress: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct RunSummary {
    pub particles: usize,
    pub steps: u64,
    pub end_time: f64,
    pub wall_seconds: f64,
}

/// The default output folder `out/<scene name>`.
pub fn default_out(scene: &LoadedScene) -> PathBuf {
    PathBuf::from("out").join(&scene.scene.name)
}

/// Runs a scene from its start.
pub fn run_scene(loaded: &LoadedScene, opts: &RunOptions) -> Result<RunSummary, RunError> {
    match loaded.scene.dimension {
        2 => run_dim::<2>(loaded, opts, None),
        _ => run_dim::<3>(loaded, opts, None),
    }
}

/// Continues the run whose checkpoint is `dir/checkpoint.bin`, writing into
/// `dir`, to the scene's end time or to `end` (s) when given.
pub fn resume(dir: &Path, progress: bool, end: Option<f64>) -> Result<RunSummary, RunError> {
    let path = dir.join("checkpoint.bin");
    let bytes = checkpoint::read_bytes(&path)?;
    let opts = RunOptions {
        out: dir.to_owned(),
        progress,
    };
    match checkpoint::dimension(&path, &bytes)? {
        2 => {
            let c = checkpoint::decode::<2>(&path, &bytes)?;
            let loaded = with_end(LoadedScene::from_str(&c.scene_source, &c.scene_path)?, end);
            run_dim::<2>(&loaded, &opts, Some(c))
        }
        3 => {
            let c = checkpoint::decode::<3>(&path, &bytes)?;
            let loaded = with_end(LoadedScene::from_str(&c.scene_source, &c.scene_path)?, end);
            run_dim::<3>(&loaded, &opts, Some(c))
        }
        d => Err(CheckpointError::Dimension {
            path,
            found: d,
            expected: 2,
        }
        .into()),
    }
}

fn with_end(mut loaded: LoadedScene, end: Option<f64>) -> LoadedScene {
    if let Some(t) = end {
        loaded.scene.time.end = t;
    }
    loaded
}

fn diagnostics_columns<const D: usize>(loaded: &LoadedScene) -> Vec<String> {
    let mut c: Vec<String> = [
        "step",
        "time",
        "dt",
        "dt_limiter",
        "kinetic_energy",
        "mass",
        "fluid_particles",
        "max_speed",
        "max_density_deviation",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for a in 0..D {
        c.push(format!("momentum_{}", ["x", "y", "z"][a]));
    }
    if loaded.scene.heat.is_some() {
        c.push("thermal_energy".into());
        c.push("frozen_mass".into());
        c.push("conduction_substeps".into());
        c.push("stiff_viscous_particles".into());
        c.push("explicit_viscous_steps".into());
        c.push("fluid_temperature_min".into());
        c.push("fluid_temperature_max".into());
    }
    c.extend(loaded.scene.probes.iter().map(|p| p.name.clone()));
    c
}

fn diagnostics_row<const D: usize>(loaded: &LoadedScene, sim: &Composition<D>) -> Vec<String> {
    let f = &sim.fluid;
    let d = f.diagnostics();
    let mut row = vec![
        f.step.to_string(),
        num(f.time),
        num(f.dt),
        f.limiter.name().to_owned(),
        num(d.kinetic_energy),
        num(d.mass),
        d.fluid_particles.to_string(),
        num(d.max_speed),
        num(d.max_density_deviation),
    ];
    for a in 0..D {
        row.push(num(d.momentum[a]));
    }
    if loaded.scene.heat.is_some() {
        let (energy, frozen) = thermal_totals(loaded, f);
        row.push(num(energy));
        row.push(num(frozen));
        row.push(sim.last_substeps.to_string());
        row.push(f.stiff_particles.to_string());
        row.push(num(f.explicit_viscous_steps));
        let p = &f.particles;
        let (lo, hi) = p
            .scalar(sph_fluid::heat::TEMPERATURE)
            .map_or((f64::NAN, f64::NAN), |t| {
                (0..p.len())
                    .filter(|&a| p.kind[a] == sph_fluid::ParticleKind::Fluid)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
                        (lo.min(t[a]), hi.max(t[a]))
                    })
            });
        row.push(num(lo));
        row.push(num(hi));
    }
    for p in &loaded.scene.probes {
        row.push(num(probes::evaluate(f, p)));
    }
    row.extend(sim.model_diagnostics().into_iter().map(|(_, v)| num(v)));
    row
}

/// Total enthalpy sum m H over particles whose enthalpy evolves (fluid and
/// conducting solids), J (per metre in 2D), and
/// the frozen mass sum m f_s over fluid of materials with a latent heat, kg.
pub fn thermal_totals<const D: usize>(
    loaded: &LoadedScene,
    f: &sph_fluid::FluidSystem<D>,
) -> (f64, f64) {
    let p = &f.particles;
    let (Some(h), Some(fs)) = (
        p.scalar(sph_fluid::heat::ENTHALPY.0),
        p.scalar(sph_fluid::heat::SOLID_FRACTION),
    ) else {
        return (0.0, 0.0);
    };
    let mut energy = 0.0;
    let mut frozen = 0.0;
    for a in 0..p.len() {
        // Walls held at a temperature or insulated carry no evolving enthalpy.
        if !h[a].is_finite() {
            continue;
        }
        energy += sph_fluid::heat::thermal_mass(p, &f.config.materials, f.config.spacing, a) * h[a];
        if p.kind[a] == sph_fluid::ParticleKind::Fluid
            && loaded.scene.materials[p.material[a] as usize].latent_heat > 0.0
        {
            frozen += p.mass[a] * fs[a];
        }
    }
    (energy, frozen)
}

#[allow(clippy::too_many_arguments)]
fn write_run_json(
    path: &Path,
    loaded: &LoadedScene,
    sim_particles: usize,
    steps: u64,
    time: f64,
    wall: f64,
    status: &str,
    models: &[String],
) -> Result<(), RunError> {
    let scene_echo: serde_json::Value =
        serde_json::to_value(&loaded.scene).unwrap_or(serde_json::Value::Null);
    let json = serde_json::json!({
        "pyro_version": env!("CARGO_PKG_VERSION"),
        "scene_path": loaded.path,
        "scene": scene_echo,
        "models": models,
        "particles": sim_particles,
        "steps": steps,
        "simulated_time": time,
        "wall_seconds": wall,
        "threads": rayon::current_num_threads(),
        "status": status,
    });
    let tmp = path.with_extension("json.tmp");
    std::fs::write(
        &tmp,
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    )
    .map_err(io_at(path))?;
    std::fs::rename(&tmp, path).map_err(io_at(path))
}

fn run_dim<const D: usize>(
    loaded: &LoadedScene,
    opts: &RunOptions,
    resumed: Option<Checkpoint<D>>,
) -> Result<RunSummary, RunError>
where
    Space<D>: ShapeDim<D>,
{
    let sc = &loaded.scene;
    let out = &opts.out;
    let (mut sim, mut schedule) = match resumed {
        Some(c) => {
            let sim = build::reattach::<D>(loaded, c.fluid, &c.phases, &c.transports).map_err(
                |reason| CheckpointError::Decode {
                    path: opts.out.join("checkpoint.bin"),
                    reason,
                },
            )?;
            (sim, c.schedule)
        }
        None => {
            let mut sim = build::composition::<D>(loaded)?;
            sim.initialise()?;
            (sim, Schedule::default())
        }
    };
    let fresh = sim.fluid.step == 0;
    std::fs::create_dir_all(out).map_err(io_at(out))?;
    let mut columns = diagnostics_columns::<D>(loaded);
    columns.extend(sim.model_diagnostics().into_iter().map(|(name, _)| name));
    let csv_path = out.join("diagnostics.csv");
    let mut csv = if fresh {
        DiagnosticsCsv::create(&csv_path, &columns)
    } else {
        DiagnosticsCsv::resume(&csv_path, &columns, sim.fluid.step)
    }
    .map_err(io_at(&csv_path))?;
    let pvd_path = out.join("particles.pvd");
    let mut pvd = if fresh {
        PvdCollection::new(&pvd_path)
    } else {
        let mut p =
            PvdCollection::load(&pvd_path).unwrap_or_else(|_| PvdCollection::new(&pvd_path));
        p.retain_until(sim.fluid.time);
        p
    };
    // One CSV per phase with a table (pellets.csv), rows at the frame times.
    let mut tables: Vec<(DiagnosticsCsv, PathBuf)> = Vec::new();
    for phase in &sim.phases {
        if let Some(table) = phase.table(&sim.fluid.context()) {
            let path = out.join(format!("{}.csv", phase.name()));
            let mut columns = vec!["step".to_owned(), "time [s]".to_owned()];
            columns.extend(table.columns);
            let csv = if fresh {
                DiagnosticsCsv::create(&path, &columns)
            } else {
                DiagnosticsCsv::resume(&path, &columns, sim.fluid.step)
            }
            .map_err(io_at(&path))?;
            tables.push((csv, path));
        }
    }
    let snapshot_dir = out.join("snapshots");
    if sc.output.snapshots.is_some() {
        std::fs::create_dir_all(&snapshot_dir).map_err(io_at(&snapshot_dir))?;
    }
    let default_snapshot_field = if sc.gas.is_some() {
        sph_fluid::GAS_FRACTION_FIELD
    } else if sc.heat.is_some() {
        "temperature"
    } else {
        "speed"
    };
    let json_path = out.join("run.json");
    let ckpt_path = out.join("checkpoint.bin");
    let models = sim.models();
    let particles = sim.fluid.particles.len();
    let started = Instant::now();
    let wall_before = schedule.wall_seconds;
    write_run_json(
        &json_path,
        loaded,
        particles,
        sim.fluid.step,
        sim.fluid.time,
        wall_before,
        "running",
        &models,
    )?;

    let frame_dt = sc.output.interval;
    let diag_dt = sc.output.diagnostics_interval.unwrap_or(frame_dt / 10.0);
    let ckpt_dt = sc.output.checkpoint_interval;
    let end = sc.time.end;
    let mut progress = crate::run::Progress::new(opts.progress, end, sim.fluid.time);

    let save_checkpoint =
        |sim: &Composition<D>, schedule: &Schedule, wall: f64| -> Result<(), RunError> {
            let mut s = schedule.clone();
            s.wall_seconds = wall;
            let c = Checkpoint {
                pyro_version: env!("CARGO_PKG_VERSION").to_owned(),
                scene_source: loaded.source.clone(),
                scene_path: loaded.path.clone(),
                fluid: sim.fluid.clone(),
                phases: sim
                    .phases
                    .iter()
                    .map(|p| (p.name().to_owned(), p.save_state()))
                    .collect(),
                transports: sim
                    .transports
                    .iter()
                    .map(|t| (t.field().0.to_owned(), t.save_state()))
                    .collect(),
                schedule: s,
            };
            checkpoint::write(&ckpt_path, &c).map_err(io_at(&ckpt_path))
        };

    let mut failure: Option<StepError> = None;
    loop {
        let t = sim.fluid.time;
        if t >= schedule.next_diagnostics - 1e-12 {
            csv.row(&diagnostics_row(loaded, &sim))
                .map_err(io_at(&csv_path))?;
            schedule.next_diagnostics = if diag_dt > 0.0 {
                t + diag_dt - (t % diag_dt)
            } else {
                t
            };
        }
        let last = t >= end - 1e-12;
        let outputs = sc.output.frames || sc.output.snapshots.is_some() || !tables.is_empty();
        if outputs && (t >= schedule.next_frame - 1e-12 || last) {
            if sc.output.frames {
                let name = output::write_frame(out, schedule.frame_index, &sim.fluid)
                    .map_err(io_at(out))?;
                pvd.push(t, &name).map_err(io_at(&pvd_path))?;
            }
            if let Some(spec) = &sc.output.snapshots {
                let path = snapshot_dir.join(format!("frame_{:05}.png", schedule.frame_index));
                output::write_snapshot(&path, &sim.fluid, spec, default_snapshot_field).map_err(
                    |e| RunError::Output {
                        path: path.clone(),
                        source: std::io::Error::other(e),
                    },
                )?;
            }
            for (phase, (csv, path)) in sim.phases.iter().zip(tables.iter_mut()) {
                if let Some(table) = phase.table(&sim.fluid.context()) {
                    for row in &table.rows {
                        let mut cells = vec![sim.fluid.step.to_string(), num(t)];
                        cells.extend(row.iter().map(|&x| num(x)));
                        csv.row(&cells).map_err(io_at(path))?;
                    }
                }
            }
            schedule.frame_index += 1;
            schedule.next_frame = if frame_dt > 0.0 {
                (t / frame_dt).floor() * frame_dt + frame_dt
            } else {
                end
            };
        }
        if ckpt_dt > 0.0 && t >= schedule.next_checkpoint && !last && sim.fluid.step > 0 {
            schedule.next_checkpoint = (t / ckpt_dt).floor() * ckpt_dt + ckpt_dt;
            csv.flush().map_err(io_at(&csv_path))?;
            for (t, path) in &mut tables {
                t.flush().map_err(io_at(path))?;
            }
            save_checkpoint(
                &sim,
                &schedule,
                wall_before + started.elapsed().as_secs_f64(),
            )?;
        } else if schedule.next_checkpoint == 0.0 {
            schedule.next_checkpoint = ckpt_dt;
        }
        if last {
            break;
        }
        if let Err(e) = sim.step() {
            failure = Some(e);
            break;
        }
        progress.update(sim.fluid.time, sim.fluid.step);
    }
    progress.finish();
    csv.flush().map_err(io_at(&csv_path))?;
    for (t, path) in &mut tables {
        t.flush().map_err(io_at(path))?;
    }
    let wall = wall_before + started.elapsed().as_secs_f64();
    let summary = RunSummary {
        particles,
        steps: sim.fluid.step,
        end_time: sim.fluid.time,
        wall_seconds: wall,
    };
    if let Some(e) = failure {
        // Keep what was written; the state that failed is not written out.
        write_run_json(
            &json_path,
            loaded,
            particles,
            summary.steps,
            summary.end_time,
            wall,
            &format!("failed: {e}"),
            &models,
        )?;
        return Err(e.into());
    }
    save_checkpoint(&sim, &schedule, wall)?;
    write_run_json(
        &json_path,
        loaded,
        particles,
        summary.steps,
        summary.end_time,
        wall,
        "finished",
        &models,
    )?;
    Ok(summary)
}

/// Progress on long runs: a bar on a terminal, otherwise a line every 10 %.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    end: f64,
    start_time: f64,
    started: Instant,
    last_draw: Instant,
    next_line: f64,
    enabled: bool,
}

impl Progress {
    pub fn new(enabled: bool, end: f64, now: f64) -> Self {
        use std::io::IsTerminal;
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {msg} ETA {eta}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            bar,
            end,
            start_time: now,
            started: Instant::now(),
            last_draw: Instant::now(),
            next_line: 0.1,
            enabled,
        }
    }

    pub fn update(&mut self, t: f64, step: u64) {
        if !self.enabled || self.last_draw.elapsed().as_secs_f64() < 0.25 {
            return;
        }
        self.last_draw = Instant::now();
        let frac =
            ((t - self.start_time) / (self.end - self.start_time).max(1e-300)).clamp(0.0, 1.0);
        let wall = self.started.elapsed().as_secs_f64();
        let msg = format!(
            "t = {t:.4} / {:.4} s, step {step}, {:.0} steps/s",
            self.end,
            step as f64 / wall.max(1e-9)
        );
        match &self.bar {
            Some(b) => {
                b.set_position((frac * 1000.0) as u64);
                b.set_message(msg);
            }
            None => {
                if frac >= self.next_line {
                    let eta = if frac > 0.0 {
                        wall * (1.0 - frac) / frac
                    } else {
                        0.0
                    };
                    eprintln!("[{:3.0} %] {msg}, ETA {eta:.0} s", frac * 100.0);
                    self.next_line = (frac * 10.0).floor() / 10.0 + 0.1;
                }
            }
        }
    }

    pub fn finish(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
