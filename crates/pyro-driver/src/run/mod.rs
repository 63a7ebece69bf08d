//! Running a scene: the step loop with outputs, checkpoints and progress.

mod outputs;
mod progress;

pub use outputs::{diagnostics_columns, diagnostics_row};
pub use progress::Progress;

use crate::assemble::{self, AssembleError, Saved};
use crate::checkpoint::{self, Checkpoint, CheckpointError, Schedule};
use crate::scene::{LoadedScene, SceneError};
use outputs::Outputs;
use sph_fluid::{Scheme, SchemeError};
use sph_kernels::Space;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why a run did not start or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is rejected (exit code 2).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The checkpoint to resume from is refused (exit code 2).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The scheme failed, e.g. an instability mid-run (exit code 1).
    #[error("run stopped: {0}")]
    Step(#[from] SchemeError),
    /// A command-line value is out of range (exit code 2).
    #[error("{0}")]
    Argument(String),
    /// An output file cannot be written (exit code 1).
    #[error("cannot write output {path}: {source}")]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl RunError {
    /// CLI exit code: 2 for bad input, 1 for a run that failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            RunError::Scene(_) | RunError::Checkpoint(_) | RunError::Argument(_) => 2,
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

/// How to run a scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Draw a progress bar (a terminal) or print progress lines.
    pub progress: bool,
    /// Stop after this many steps of this run (as at its end: last frame,
    /// checkpoint), if it has not reached the end time before.
    pub max_steps: Option<u64>,
}

/// What a finished run did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunSummary {
    /// Particles, including boundary particles.
    pub particles: usize,
    /// Steps taken, counting those before a resume.
    pub steps: u64,
    /// Simulated time reached, s.
    pub end_time: f64,
    /// Wall-clock time, including that before a resume, s.
    pub wall_seconds: f64,
}

/// The default output folder `out/<scene name>`.
pub fn default_out(scene: &LoadedScene) -> PathBuf {
    PathBuf::from("out").join(&scene.scene.name)
}

/// Runs a scene from its start.
pub fn run_scene(loaded: &LoadedScene, opts: &RunOptions) -> Result<RunSummary, RunError> {
    crate::dimension::dispatch!(loaded.scene.dimension, D => run_dim::<D>(loaded, opts, None))
}

/// Continues the run whose checkpoint is `dir/checkpoint.bin`, writing into
/// `dir`, to the scene's end time or to `end` (s) when given.
pub fn resume(dir: &Path, progress: bool, end: Option<f64>) -> Result<RunSummary, RunError> {
    let path = dir.join("checkpoint.bin");
    let bytes = checkpoint::read_bytes(&path)?;
    let opts = RunOptions {
        out: dir.to_owned(),
        progress,
        max_steps: None,
    };
    let dim = checkpoint::dimension(&path, &bytes)?;
    if dim != 2 && dim != 3 {
        return Err(CheckpointError::Dimension {
            path,
            found: dim,
            expected: 2,
        }
        .into());
    }
    crate::dimension::dispatch!(dim, D => {
        let c = checkpoint::decode::<D>(&path, &bytes)?;
        if let Some(t) = end
            && !(t.is_finite() && t > c.fluid.time)
        {
            return Err(RunError::Argument(format!(
                "--end {t}: must be a finite time in s past the checkpoint's ({} s)",
                c.fluid.time
            )));
        }
        let loaded = with_end(LoadedScene::from_str(&c.scene_source, &c.scene_path)?, end);
        run_dim::<D>(&loaded, &opts, Some(c))
    })
}

fn with_end(mut loaded: LoadedScene, end: Option<f64>) -> LoadedScene {
    if let Some(t) = end {
        loaded.scene.time.end = t;
    }
    loaded
}

/// What `run.json` says that does not change during a run, and where it goes.
struct RunRecord<'a> {
    path: PathBuf,
    loaded: &'a LoadedScene,
    particles: usize,
    models: Vec<String>,
    fields: serde_json::Value,
}

impl RunRecord<'_> {
    /// Rewrites `run.json` (through a temporary file, so a reader never
    /// sees half of it) with the run's state now.
    fn write<const D: usize>(
        &self,
        scheme: &Scheme<D>,
        wall: f64,
        status: &str,
        warnings: &[String],
    ) -> Result<(), RunError> {
        let mut scene_echo: serde_json::Value =
            serde_json::to_value(&self.loaded.scene).unwrap_or(serde_json::Value::Null);
        // The kernel the run used, also where the scene left it to the default.
        if let Some(k) = scene_echo.pointer_mut("/particles/kernel") {
            *k = serde_json::to_value(self.loaded.scene.particles.kernel())
                .unwrap_or(serde_json::Value::Null);
        }
        // And the split's fraction in force: its default depends on the
        // gas models and thermal buoyancy (assemble::particles::
        // split_fraction), without gravity there is no split, and a
        // closed, full box takes out the whole column whatever it says.
        if let Some(h) = scene_echo.pointer_mut("/physics/hydrostatic_split") {
            let on = scheme.fluid.config.gravity.norm() > 0.0;
            let fraction = scheme
                .fluid
                .config
                .hydrostatic_split
                .filter(|_| on)
                .map_or(0.0, |h| h.fraction);
            *h = serde_json::json!({ "fraction": fraction });
        }
        let json = serde_json::json!({
            "pyro_version": env!("CARGO_PKG_VERSION"),
            "scene_path": self.loaded.path,
            "scene": scene_echo,
            "models": self.models,
            "fields": self.fields,
            "particles": self.particles,
            "steps": scheme.fluid.step,
            "simulated_time": scheme.fluid.time,
            "wall_seconds": wall,
            "threads": rayon::current_num_threads(),
            "status": status,
            "warnings": warnings,
        });
        let path = &self.path;
        let tmp = path.with_extension("json.tmp");
        std::fs::write(
            &tmp,
            serde_json::to_string_pretty(&json).unwrap_or_default(),
        )
        .map_err(io_at(path))?;
        std::fs::rename(&tmp, path).map_err(io_at(path))
    }
}

/// Whether a checkpoint is due at `t` (never at the last step, which
/// writes its own, nor before the first step), moving the schedule on.
fn checkpoint_due(
    schedule: &mut Schedule,
    t: f64,
    step: u64,
    last: bool,
    interval: f64,
    end: f64,
) -> bool {
    if interval > 0.0 && t >= schedule.next_checkpoint && !last && step > 0 {
        schedule.next_checkpoint = next_on_grid(t, interval, end);
        return true;
    }
    if schedule.next_checkpoint == 0.0 {
        schedule.next_checkpoint = interval;
    }
    false
}

/// The VTU frames' per-particle fields with their units, for a plotting
/// script: the fluid's own and every model field the particles carry.
fn field_units<const D: usize>(scheme: &Scheme<D>) -> serde_json::Value {
    let mut fields = serde_json::Map::new();
    for (name, unit) in [
        ("velocity", "m/s"),
        ("density", "kg/m^3"),
        ("pressure", "Pa"),
        ("material", "index into the scene's [[material]] list"),
        ("kind", "0 fluid, 1 wall, 2 pellet"),
        ("id", "stable particle number"),
    ] {
        fields.insert(name.into(), unit.into());
    }
    for s in &scheme.fluid.particles.scalars {
        fields.insert(s.name().into(), s.id().unit().into());
    }
    serde_json::Value::Object(fields)
}

/// The checkpoint of the run as it stands.
fn checkpoint_of<const D: usize>(
    loaded: &LoadedScene,
    scheme: &Scheme<D>,
    schedule: &Schedule,
    wall: f64,
) -> Result<Checkpoint<D>, StateError> {
    let mut s = schedule.clone();
    s.wall_seconds = wall;
    let mut phases = Vec::new();
    for p in &scheme.phases {
        phases.push((p.name().to_owned(), p.save_state()?));
    }
    let mut transports = Vec::new();
    for t in &scheme.transports {
        let name = t.field();
        let bytes = t
            .save_state()
            .map_err(|reason| StateError(format!("{name}: {reason}")))?;
        transports.push((name.name().to_owned(), bytes));
    }
    Ok(Checkpoint {
        pyro_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene_source: loaded.source.clone(),
        scene_path: loaded.path.clone(),
        fluid: scheme.fluid.clone(),
        phases,
        transports,
        schedule: s,
    })
}

/// A model's state could not be saved.
#[derive(Debug, thiserror::Error)]
#[error("cannot save the state: {0}")]
pub struct StateError(String);

impl From<sph_fluid::PhaseError> for StateError {
    fn from(e: sph_fluid::PhaseError) -> Self {
        StateError(e.to_string())
    }
}

/// The scheme and schedule a run starts from: built new and initialised,
/// or assembled around a checkpoint.
fn start<const D: usize>(
    loaded: &LoadedScene,
    opts: &RunOptions,
    resumed: Option<Checkpoint<D>>,
) -> Result<(Scheme<D>, Schedule), RunError>
where
    Space<D>: crate::SceneDim<D>,
{
    let decode = |reason: String| CheckpointError::Decode {
        path: opts.out.join("checkpoint.bin"),
        reason,
    };
    match resumed {
        Some(c) => {
            let saved = Saved {
                fluid: c.fluid,
                phases: c.phases,
                transports: c.transports,
            };
            let scheme = assemble::assemble::<D>(loaded, Some(saved)).map_err(|e| match e {
                AssembleError::Scene(e) => RunError::Scene(e),
                AssembleError::State(reason) => decode(reason).into(),
            })?;
            Ok((scheme, c.schedule))
        }
        None => {
            let mut scheme = assemble::scheme::<D>(loaded)?;
            scheme.initialise()?;
            Ok((scheme, Schedule::default()))
        }
    }
}

/// Writes the diagnostics row and the frame when they are due at the
/// scheme's time (a frame always at the `last` time), and moves the schedule on.
fn write_due<const D: usize>(
    out: &mut Outputs,
    loaded: &LoadedScene,
    scheme: &Scheme<D>,
    schedule: &mut Schedule,
    last: bool,
) -> Result<(), RunError>
where
    Space<D>: crate::SceneDim<D>,
{
    let o = &loaded.scene.output;
    let t = scheme.fluid.time;
    let diag_dt = o.diagnostics_interval.unwrap_or(o.interval / 10.0);
    if t >= schedule.next_diagnostics - DUE {
        out.diagnostics(loaded, scheme)?;
        schedule.next_diagnostics = if diag_dt > 0.0 {
            t + diag_dt - (t % diag_dt)
        } else {
            t
        };
    }
    if out.has_frames(loaded) && (t >= schedule.next_frame - DUE || last) {
        out.frame(loaded, scheme, schedule)?;
        schedule.frame_index += 1;
        schedule.next_frame = next_on_grid(t, o.interval, loaded.scene.time.end);
    }
    Ok(())
}

/// Advances a schedule time past `t` on a grid of `interval` (0: `end`).
/// Mach number past which the bath is no longer weakly compressible: its
/// density varies by ~Ma^2 / 2, 5 % at 0.3.
const MACH_WARNING: f64 = 0.3;

/// A warning when some fluid particle moves faster than `MACH_WARNING`
/// times its material's sound speed, naming it, the time and the step.
fn mach_warning<const D: usize>(scheme: &Scheme<D>) -> Option<String> {
    let f = &scheme.fluid;
    let p = &f.particles;
    let (a, mach) = (0..p.len())
        .filter(|&a| p.is_fluid(a))
        .map(|a| {
            let c0 = f.config.materials[p.material[a] as usize].sound_speed;
            (a, p.velocity[a].norm() / c0)
        })
        .max_by(|x, y| x.1.total_cmp(&y.1))?;
    (mach > MACH_WARNING).then(|| {
        format!(
            "particle {} moves at Mach {mach:.2} (speed / sound speed) at t = {:.6} s (step {}): past \
             {MACH_WARNING} the bath is no longer weakly compressible; raise the material's sound speed",
            p.id[a], f.time, f.step
        )
    })
}

/// The Mach warning, checked every 20 steps until it has been given once.
fn mach_warning_due<const D: usize>(scheme: &Scheme<D>, given: &[String]) -> Option<String> {
    let mach_given = given.iter().any(|w| w.contains("moves at Mach"));
    (!mach_given && scheme.fluid.step.is_multiple_of(20))
        .then(|| mach_warning(scheme))
        .flatten()
}

/// A time within `DUE` of a scheduled one counts as reaching it: a frame
/// due at 0.1 s is written by the step that lands at 0.1 - 1e-13 s, and
/// the next one is then due at 0.2 s (not 0.1 s again).
const DUE: f64 = 1e-12;

fn next_on_grid(t: f64, interval: f64, end: f64) -> f64 {
    if interval > 0.0 {
        ((t + DUE) / interval).floor() * interval + interval
    } else {
        end
    }
}

/// The warnings the last step raised, each once a run: the Mach number
/// past its bound, the wall guard's first put-back.
fn step_warnings<const D: usize>(
    scheme: &Scheme<D>,
    warnings: &[String],
    guard_warned: &mut bool,
) -> Vec<String> {
    let mut new: Vec<String> = mach_warning_due(scheme, warnings).into_iter().collect();
    if !*guard_warned && scheme.fluid.wall_guard_moves() > 0 {
        *guard_warned = true;
        new.push(format!(
            "at t = {:.4} s (step {}) the wall guard put a fluid particle back out of a solid wall, {:.2e} m deep: the flow there is under-resolved (diagnostics columns `wall_guard_moves` count them, `wall_guard_depth` gives the deepest so far){}",
            scheme.fluid.time,
            scheme.fluid.step,
            scheme.fluid.wall_guard_depth(),
            split_hint(scheme)
        ));
    }
    new
}

/// In a gassy bath, the hydrostatic split can make a floor yield: where a
/// column's mean gas fraction exceeds 1 - fraction, p - p_ref is negative
/// and the wall rows pull (docs/scenes.md). Said only where some particle
/// holds more gas than that (else no column can); otherwise nothing.
fn split_hint<const D: usize>(scheme: &Scheme<D>) -> String {
    let (Some(split), Some(eps)) = (
        scheme.fluid.config.hydrostatic_split,
        scheme
            .fluid
            .particles
            .scalar(sph_fluid::fields::GAS_FRACTION),
    ) else {
        return String::new();
    };
    let p = &scheme.fluid.particles;
    let (mut gas, mut volume, mut most) = (0.0, 0.0, 0.0_f64);
    for (a, &e) in eps.iter().enumerate() {
        if p.kind[a] == sph_fluid::ParticleKind::Fluid && e.is_finite() {
            let v = p.mass[a] / p.density[a];
            gas += e * v;
            volume += v;
            most = most.max(e);
        }
    }
    let room = 1.0 - split.fraction;
    if most <= room {
        return String::new();
    }
    let mean = if volume > 0.0 { gas / volume } else { 0.0 };
    format!(
        "; the bath holds gas (mean fraction {mean:.3}, up to {most:.3} now): with `physics.hydrostatic_split.fraction` = {:.3} the floor pushes only under columns whose mean gas fraction stays below {room:.3}; if a column holds more, lower the fraction (docs/scenes.md)",
        split.fraction
    )
}

fn run_dim<const D: usize>(
    loaded: &LoadedScene,
    opts: &RunOptions,
    resumed: Option<Checkpoint<D>>,
) -> Result<RunSummary, RunError>
where
    Space<D>: crate::SceneDim<D>,
{
    let (mut scheme, mut schedule) = start(loaded, opts, resumed)?;
    let mut out = Outputs::open(loaded, &scheme, &opts.out)?;
    let ckpt_path = opts.out.join("checkpoint.bin");
    let run_json = RunRecord {
        path: opts.out.join("run.json"),
        loaded,
        particles: scheme.fluid.particles.len(),
        models: scheme.models(),
        fields: field_units(&scheme),
    };
    let started = Instant::now();
    let wall_before = schedule.wall_seconds;
    let wall = || wall_before + started.elapsed().as_secs_f64();
    let record = |scheme: &Scheme<D>, status: &str, warnings: &[String]| {
        run_json.write(scheme, wall(), status, warnings)
    };
    let mut warnings: Vec<String> = Vec::new();
    let save = |scheme: &Scheme<D>, schedule: &Schedule| -> Result<(), RunError> {
        let c = checkpoint_of(loaded, scheme, schedule, wall()).map_err(|e| RunError::Output {
            path: ckpt_path.clone(),
            source: std::io::Error::other(e),
        })?;
        checkpoint::write(&ckpt_path, &c).map_err(io_at(&ckpt_path))
    };
    record(&scheme, "running", &warnings)?;
    let end = loaded.scene.time.end;
    let mut progress = Progress::new(opts.progress, end, scheme.fluid.time);
    let mut failure: Option<SchemeError> = None;
    let first_step = scheme.fluid.step;
    // A resumed run warned before if the guard had acted by then.
    let mut guard_warned = scheme.fluid.wall_guard_moves() > 0;
    loop {
        let t = scheme.fluid.time;
        let budget_spent = opts
            .max_steps
            .is_some_and(|n| scheme.fluid.step - first_step >= n);
        let last = t >= end - DUE || budget_spent;
        write_due(&mut out, loaded, &scheme, &mut schedule, last)?;
        let interval = loaded.scene.output.checkpoint_interval;
        if checkpoint_due(&mut schedule, t, scheme.fluid.step, last, interval, end) {
            out.flush()?;
            save(&scheme, &schedule)?;
        }
        if last {
            break;
        }
        if let Err(e) = scheme.step() {
            failure = Some(e);
            break;
        }
        progress.update(scheme.fluid.time, scheme.fluid.step);
        for w in step_warnings(&scheme, &warnings, &mut guard_warned) {
            eprintln!("warning: {w}");
            warnings.push(w);
            record(&scheme, "running", &warnings)?;
        }
    }
    progress.finish();
    out.flush()?;
    let summary = RunSummary {
        particles: run_json.particles,
        steps: scheme.fluid.step,
        end_time: scheme.fluid.time,
        wall_seconds: wall(),
    };
    if let Some(e) = failure {
        // Keep what was written; the state that failed is not written out.
        record(&scheme, &format!("failed: {e}"), &warnings)?;
        return Err(e.into());
    }
    save(&scheme, &schedule)?;
    record(&scheme, "finished", &warnings)?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::next_on_grid;

    #[test]
    fn a_step_a_hair_short_of_a_frame_takes_that_frame() {
        // 0.30000000000000004 and 0.29999999999999993 both take frame 0.3.
        assert!((next_on_grid(0.1 + 0.2, 0.1, 1.0) - 0.4).abs() < 1e-12);
        assert!((next_on_grid(0.3 - 1e-13, 0.1, 1.0) - 0.4).abs() < 1e-12);
        assert!((next_on_grid(0.25, 0.1, 1.0) - 0.3).abs() < 1e-12);
        assert_eq!(next_on_grid(0.25, 0.0, 1.0), 1.0);
    }
}
