//! What a run writes as it goes: diagnostics.csv, the VTU frames and their
//! PVD index, one CSV per phase table (pellets.csv), one per phase summary
//! (bubbles.csv, at each diagnostics time), PNG snapshots. The
//! columns come from the fluid and from each model's own diagnostics; no
//! model is named here.

use crate::checkpoint::Schedule;
use crate::output::probes;
use crate::output::{self, DiagnosticsCsv, num, vtu::PvdCollection};
use crate::scene::LoadedScene;
use sph_fluid::{Real, Scheme, VISCOSITY_FIELD};
use std::path::{Path, PathBuf};

use super::{RunError, io_at};

/// The fluid's own columns of diagnostics.csv.
fn fluid_columns<const D: usize>(scheme: &Scheme<D>) -> Vec<String> {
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
    c.push("wall_guard_moves".into());
    c.push("wall_guard_depth [m]".into());
    if stiff_viscosity(scheme) {
        c.push("stiff_viscous_particles".into());
        c.push("explicit_viscous_steps".into());
    }
    c
}

/// A model varies the viscosity per particle (solidification), so the
/// viscous force may go implicit on the stiff ones.
fn stiff_viscosity<const D: usize>(scheme: &Scheme<D>) -> bool {
    scheme.fluid.particles.scalar(VISCOSITY_FIELD).is_some()
}

/// Every column: the fluid's, the probes', then each model's.
pub fn diagnostics_columns<const D: usize>(loaded: &LoadedScene, scheme: &Scheme<D>) -> Vec<String>
where
    sph_kernels::Space<D>: crate::SceneDim<D>,
{
    let mut c = fluid_columns(scheme);
    c.extend(loaded.scene.probes.iter().map(|p| p.name.clone()));
    c.extend(scheme.model_diagnostics().into_iter().map(|(name, _)| name));
    c.extend(
        crate::gas_ledger::columns(scheme)
            .into_iter()
            .map(|(name, _)| name),
    );
    c
}

/// One row in the order of `diagnostics_columns`.
pub fn diagnostics_row<const D: usize>(loaded: &LoadedScene, scheme: &Scheme<D>) -> Vec<String>
where
    sph_kernels::Space<D>: crate::SceneDim<D>,
{
    let f = &scheme.fluid;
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
    row.push(f.wall_guard_moves().to_string());
    row.push(num(f.wall_guard_depth()));
    if stiff_viscosity(scheme) {
        row.push(f.stiff_particles.to_string());
        row.push(num(f.explicit_viscous_steps));
    }
    for p in &loaded.scene.probes {
        row.push(num(probes::evaluate(f, p)));
    }
    row.extend(scheme.model_diagnostics().into_iter().map(|(_, v)| num(v)));
    row.extend(
        crate::gas_ledger::columns(scheme)
            .into_iter()
            .map(|(_, v)| num(v)),
    );
    row
}

/// The open output files of a run.
pub struct Outputs {
    dir: PathBuf,
    csv: DiagnosticsCsv,
    pvd: PvdCollection,
    pvd_path: PathBuf,
    /// One CSV per phase with a table, in phase order (None: no table).
    tables: Vec<PhaseCsv>,
    /// One CSV per phase with a summary, in phase order (None: none).
    summaries: Vec<PhaseCsv>,
    /// One VTU series per phase with a table (`bubbles.pvd`), when frames are on.
    phase_series: Vec<Option<PvdCollection>>,
    /// The phases' further member series (the fines), by name.
    member_series: Vec<(String, PvdCollection)>,
    snapshot_dir: PathBuf,
    default_snapshot_field: &'static str,
}

/// A phase's CSVs: its summary (`NAME.csv`) when it has one, and its
/// members' table (`NAME_members.csv`, or `NAME.csv` without a summary).
type PhaseCsv = Option<(DiagnosticsCsv, PathBuf)>;

/// Opens a CSV fresh, or continues it on a resumed run.
type OpenCsv<'a> = dyn Fn(&Path, &[String]) -> Result<DiagnosticsCsv, RunError> + 'a;

/// Each phase's members' table and summary CSVs, opened with `open_csv`.
fn phase_csvs<const D: usize>(
    scheme: &Scheme<D>,
    dir: &Path,
    open_csv: &OpenCsv,
) -> Result<(Vec<PhaseCsv>, Vec<PhaseCsv>), RunError> {
    let mut tables = Vec::new();
    let mut summaries = Vec::new();
    let ctx = scheme.fluid.context();
    let with_time = |names: Vec<String>| {
        let mut columns = vec!["step".to_owned(), "time [s]".to_owned()];
        columns.extend(names);
        columns
    };
    for phase in &scheme.phases {
        let summary = phase.summary(&ctx);
        let table_name = if summary.is_empty() {
            summaries.push(None);
            format!("{}.csv", phase.name())
        } else {
            let path = dir.join(format!("{}.csv", phase.name()));
            let columns = with_time(summary.into_iter().map(|(name, _)| name).collect());
            summaries.push(Some((open_csv(&path, &columns)?, path)));
            format!("{}_members.csv", phase.name())
        };
        tables.push(match phase.table(&ctx) {
            Some(table) => {
                let path = dir.join(table_name);
                Some((open_csv(&path, &with_time(table.columns))?, path))
            }
            None => None,
        });
    }
    Ok((tables, summaries))
}

impl Outputs {
    /// Opens (a new run) or reopens (a resumed one, at the scheme's step) every file.
    pub fn open<const D: usize>(
        loaded: &LoadedScene,
        scheme: &Scheme<D>,
        dir: &Path,
    ) -> Result<Self, RunError>
    where
        sph_kernels::Space<D>: crate::SceneDim<D>,
    {
        let fresh = scheme.fluid.step == 0;
        std::fs::create_dir_all(dir).map_err(io_at(dir))?;
        let open_csv = |path: &Path, columns: &[String]| {
            if fresh {
                DiagnosticsCsv::create(path, columns)
            } else {
                DiagnosticsCsv::resume(path, columns, scheme.fluid.step)
            }
            .map_err(io_at(path))
        };
        let csv_path = dir.join("diagnostics.csv");
        let csv = open_csv(&csv_path, &diagnostics_columns(loaded, scheme))?;
        let series = |path: &Path| {
            if fresh {
                PvdCollection::new(path)
            } else {
                let mut p = PvdCollection::load(path).unwrap_or_else(|_| PvdCollection::new(path));
                p.retain_until(scheme.fluid.time);
                p
            }
        };
        let pvd_path = dir.join("particles.pvd");
        let pvd = series(&pvd_path);
        let phase_series = scheme
            .phases
            .iter()
            .map(|phase| {
                let has =
                    loaded.scene.output.frames && phase.table(&scheme.fluid.context()).is_some();
                has.then(|| series(&dir.join(format!("{}.pvd", phase.name()))))
            })
            .collect();
        let member_series = if loaded.scene.output.frames {
            let ctx = scheme.fluid.context();
            scheme
                .phases
                .iter()
                .flat_map(|phase| phase.member_series(&ctx))
                .map(|(name, _)| (name.to_owned(), series(&dir.join(format!("{name}.pvd")))))
                .collect()
        } else {
            Vec::new()
        };
        let (tables, summaries) = phase_csvs(scheme, dir, &open_csv)?;
        let snapshot_dir = dir.join("snapshots");
        if loaded.scene.output.snapshots.is_some() {
            std::fs::create_dir_all(&snapshot_dir).map_err(io_at(&snapshot_dir))?;
        }
        Ok(Self {
            dir: dir.to_owned(),
            csv,
            pvd,
            pvd_path,
            tables,
            summaries,
            phase_series,
            member_series,
            snapshot_dir,
            default_snapshot_field: default_snapshot_field(scheme),
        })
    }

    /// Whether the run writes anything at frame times.
    pub fn has_frames(&self, loaded: &LoadedScene) -> bool {
        let o = &loaded.scene.output;
        o.frames || o.snapshots.is_some() || self.tables.iter().any(Option::is_some)
    }

    /// A diagnostics row.
    pub fn diagnostics<const D: usize>(
        &mut self,
        loaded: &LoadedScene,
        scheme: &Scheme<D>,
    ) -> Result<(), RunError>
    where
        sph_kernels::Space<D>: crate::SceneDim<D>,
    {
        let path = self.csv.path().to_owned();
        self.csv
            .row(&diagnostics_row(loaded, scheme))
            .map_err(io_at(&path))?;
        let f = &scheme.fluid;
        for (phase, slot) in scheme.phases.iter().zip(self.summaries.iter_mut()) {
            if let Some((csv, path)) = slot {
                let mut cells = vec![f.step.to_string(), num(f.time)];
                cells.extend(phase.summary(&f.context()).iter().map(|&(_, x)| num(x)));
                csv.row(&cells).map_err(io_at(path))?;
            }
        }
        Ok(())
    }

    /// Everything written at a frame time: the VTU frame, the snapshot and
    /// the phases' table rows.
    pub fn frame<const D: usize>(
        &mut self,
        loaded: &LoadedScene,
        scheme: &Scheme<D>,
        schedule: &Schedule,
    ) -> Result<(), RunError> {
        let f = &scheme.fluid;
        let t = f.time;
        if loaded.scene.output.frames {
            let name = output::write_frame(&self.dir, schedule.frame_index, f)
                .map_err(io_at(&self.dir))?;
            self.pvd.push(t, &name).map_err(io_at(&self.pvd_path))?;
        }
        if let Some(spec) = &loaded.scene.output.snapshots {
            let path = self
                .snapshot_dir
                .join(format!("frame_{:05}.png", schedule.frame_index));
            let bubbles = bubble_discs(scheme);
            output::write_snapshot(&path, f, spec, self.default_snapshot_field, &bubbles).map_err(
                |e| RunError::Output {
                    path: path.clone(),
                    source: std::io::Error::other(e),
                },
            )?;
        }
        for (phase, series) in scheme.phases.iter().zip(self.phase_series.iter_mut()) {
            let (Some(pvd), Some(table)) = (series, phase.table(&f.context())) else {
                continue;
            };
            let name =
                output::write_table_frame(&self.dir, phase.name(), schedule.frame_index, &table)
                    .map_err(io_at(&self.dir))?;
            pvd.push(t, &name).map_err(io_at(&self.dir))?;
        }
        let ctx = f.context();
        let members = scheme
            .phases
            .iter()
            .flat_map(|phase| phase.member_series(&ctx));
        for ((name, pvd), (_, table)) in self.member_series.iter_mut().zip(members) {
            let file = output::write_table_frame(&self.dir, name, schedule.frame_index, &table)
                .map_err(io_at(&self.dir))?;
            pvd.push(t, &file).map_err(io_at(&self.dir))?;
        }
        for (phase, slot) in scheme.phases.iter().zip(self.tables.iter_mut()) {
            let (Some((csv, path)), Some(table)) = (slot, phase.table(&f.context())) else {
                continue;
            };
            for row in &table.rows {
                let mut cells = vec![f.step.to_string(), num(t)];
                cells.extend(row.iter().map(|&x| num(x)));
                csv.row(&cells).map_err(io_at(path))?;
            }
        }
        Ok(())
    }

    /// Flushes every CSV (before a checkpoint and at the end).
    pub fn flush(&mut self) -> Result<(), RunError> {
        let path = self.csv.path().to_owned();
        self.csv.flush().map_err(io_at(&path))?;
        for (csv, path) in self.tables.iter_mut().chain(&mut self.summaries).flatten() {
            csv.flush().map_err(io_at(path))?;
        }
        Ok(())
    }
}

/// What snapshots show when the scene names no field: the gas fraction
/// when the particles carry gas, else the temperature, else the speed.
fn default_snapshot_field<const D: usize>(scheme: &Scheme<D>) -> &'static str {
    let p = &scheme.fluid.particles;
    if p.scalar(sph_fluid::GAS_FRACTION_FIELD).is_some() {
        sph_fluid::GAS_FRACTION_FIELD.name()
    } else if p.scalar(sph_fluid::heat::TEMPERATURE).is_some() {
        sph_fluid::heat::TEMPERATURE.name()
    } else {
        "speed"
    }
}

/// (centre, radius, fill, dot) of every bubble and fine, for the snapshots:
/// bubbles at their radius, submerged white and foam yellow; fines over
/// them as dots of at least 0.2 dx (a 0.5 mm fine is under a pixel),
/// free grey and riding red.
fn bubble_discs<const D: usize>(
    scheme: &Scheme<D>,
) -> Vec<(sph_fluid::Vector<D>, Real, [u8; 3], bool)> {
    use crate::output::snapshot::{FINE_FILL, FOAM_FILL, RIDING_FINE_FILL, SUBMERGED_FILL};
    use sph_fluid::DiscLook;
    let ctx = scheme.fluid.context();
    scheme
        .phases
        .iter()
        .flat_map(|phase| phase.discs(&ctx))
        .map(|d| {
            // (fill, drawn whole within the slab rather than cut by it)
            let (fill, dot) = match d.look {
                DiscLook::Bubble => (SUBMERGED_FILL, false),
                DiscLook::Foam => (FOAM_FILL, false),
                DiscLook::Fine => (FINE_FILL, true),
                DiscLook::RidingFine => (RIDING_FINE_FILL, true),
            };
            (d.position, d.radius, fill, dot)
        })
        .collect()
}
