//! A frozen shell on a floating pellet: a cold light disc
//! (Table 1 pellet, 298 K, D = 4 mm) released at the surface of a hot bath
//! with a melting range (Table 1 bath at 1973 K with the freezing scene's
//! latent heat 247 kJ/kg and 1700-1750 K mushy zone, mu 0.1 Pa s) freezes
//! a shell of bath onto itself while it floats, and the shell remelts as the
//! pellet heats. The shell moves with the pellet (rigid_pellets::shell).
//!
//! Checks, at D/dx = 8 and 16 (dx 0.5 and 0.25 mm): the peak frozen mass of
//! the shell (sum of m f_s over its particles) and the time it has fallen
//! to a tenth of its peak agree within 10 % between the two resolutions
//! (the issue's criterion). The frozen mass, not the mass of every particle
//! moving with the pellet: the shell also takes in mush too viscous for the
//! explicit step, and that threshold, nu dt / h^2, moves with the
//! resolution (measured: the carried mass peaked at 0.0616 and 0.0682
//! kg/m, 10.7 % apart, while the shell remelted at 1.649 and 1.718 s). The
//! enthalpy of
//! bath and pellet in the insulated tank is conserved to round-off; the
//! pellet is still afloat at the end (its centre within a radius of the
//! surface). Before the shell model a free pellet beside the freezing bath
//! blew up within 0.01 s (its explicit viscous coupling to 1e4 Pa s
//! neighbours), so the run reaching its end is part of the check.

use crate::harness::{Case, failed};
use crate::report::Row;
use crate::util;
use rigid_pellets::PelletPhase;
use sph_fluid::heat::{ENTHALPY, SOLID_FRACTION, thermal_mass};
use std::time::Instant;

/// A cold pellet's shell growing and remelting while it floats.
pub const CASE: Case = Case {
    name: "frozen_shell_moving_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC_PEAK: &str = "|peak frozen mass of the shell, fine / coarse - 1|";
const METRIC_REMELT: &str = "|t(shell < peak / 10), fine / coarse - 1|";
const METRIC_E: &str = "|E(t) - E(0)| / sum thermal mass |H|";
const METRIC_AFLOAT: &str = "|y - surface| / R at the end";
/// The issue's criterion between two resolutions.
const TOLERANCE_AGREE: f64 = 0.10;
/// Round-off of the pairwise conduction sums over ~1e5 steps.
const TOLERANCE_E: f64 = 1e-10;
/// Afloat: the centre within a radius of the surface.
const TOLERANCE_AFLOAT: f64 = 1.0;

const RADIUS: f64 = 0.002;
const SURFACE: f64 = 0.012;
const T_END: f64 = 2.5;
/// The quick ladder's sentinel: the coarse run while the shell grows.
const T_QUICK: f64 = 0.5;
const METRIC_FORMED: &str = "0.1 pellet mass / peak frozen mass of the shell";

fn scene(dx: f64, t_end: f64) -> String {
    format!(
        r#"name = "frozen_shell_moving"
dimension = 2
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
[heat]
[time]
end = {t_end}
cfl = 0.4
[[material]]
name = "bath"
density = 5860.0
viscosity = 0.1
sound_speed = 4.0
conductivity = 53.0
heat_capacity = 241.0
latent_heat = 2.47e5
solidus = 1700.0
liquidus = 1750.0
cavitation_pressure = 0.0
[[material]]
name = "pellet"
density = 1860.0
sound_speed = 4.0
conductivity = 19.0
heat_capacity = 1434.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [0.024, {SURFACE}]
temperature = 1973.0
[tank]
lo = [0.0, 0.0]
hi = [0.024, 0.018]
[[pellet]]
material = "pellet"
shape = {{ kind = "ball", radius = {RADIUS} }}
position = [0.012, 0.0115]
temperature = 298.0
"#
    )
}

/// One run's peak frozen mass of the shell and peak mass carried (kg/m),
/// the time the frozen mass fell to a tenth of its peak (s), the relative enthalpy error, the final centre height (m),
/// and the row data (particles, steps, wall time).
struct Run {
    pellet_mass: f64,
    peak: f64,
    carried: f64,
    remelted: f64,
    energy: f64,
    height: f64,
    particles: usize,
    steps: u64,
    wall: f64,
}

impl Run {
    /// A report row of this run at spacing `dx`.
    fn row(&self, dx: f64, metric: &str, error: f64, tolerance: f64, note: String) -> Row {
        crate::harness::row(
            CASE.name,
            dx,
            self.particles,
            self.steps,
            self.wall,
            metric,
            error,
            tolerance,
            note,
        )
    }
}

fn one(dx: f64, t_end: f64) -> Result<Run, String> {
    let started = Instant::now();
    let mut sim = util::initialised::<2>(&scene(dx, t_end), "frozen_shell_moving.toml")?;
    let energy = |s: &pyro_driver::Scheme<2>| {
        let f = &s.fluid;
        let p = &f.particles;
        let h = p.scalar(ENTHALPY).unwrap_or(&[]);
        let (mut e, mut scale) = (0.0, 0.0);
        for (a, &h_a) in h.iter().enumerate() {
            if h_a.is_finite() {
                let m = thermal_mass(p, &f.config.materials, f.config.spacing, a);
                e += m * h_a;
                scale += m * h_a.abs();
            }
        }
        (e, scale)
    };
    // (mass carried, frozen mass) of the shell, kg/m.
    let shell_mass = |s: &pyro_driver::Scheme<2>| -> (f64, f64) {
        let Some(phase) = s.get::<PelletPhase<2>>() else {
            return (0.0, 0.0);
        };
        let p = &s.fluid.particles;
        let solid = p.scalar(SOLID_FRACTION).unwrap_or(&[]);
        let ids: std::collections::HashSet<u64> =
            phase.shells.iter().flatten().map(|m| m.id).collect();
        (0..p.len())
            .filter(|&a| ids.contains(&p.id[a]))
            .fold((0.0, 0.0), |(m, f), a| {
                (
                    m + p.mass[a],
                    f + p.mass[a] * solid.get(a).copied().unwrap_or(0.0),
                )
            })
    };
    let (e0, scale) = energy(&sim);
    let (mut peak, mut carried, mut remelted) = (0.0f64, 0.0f64, f64::NAN);
    let mut k = 0u64;
    util::run_until(&mut sim, t_end, |s| {
        k += 1;
        if !k.is_multiple_of(10) {
            return;
        }
        let (c, m) = shell_mass(s);
        carried = carried.max(c);
        peak = peak.max(m);
        if peak > 0.0 && m < 0.1 * peak && remelted.is_nan() {
            remelted = s.fluid.time;
        }
    })?;
    let (e1, _) = energy(&sim);
    let body = util::pellet_body(&sim, 0).ok_or("no pellet")?;
    let height = body.position[1];
    Ok(Run {
        pellet_mass: body.mass,
        peak,
        carried,
        remelted,
        energy: (e1 - e0).abs() / scale,
        height,
        particles: sim.fluid.particles.len(),
        steps: sim.fluid.step,
        wall: started.elapsed().as_secs_f64(),
    })
}

fn run(quick: bool) -> Vec<Row> {
    let (coarse, fine) = (0.0005, 0.00025);
    if quick {
        return sentinel(coarse);
    }
    let runs: Vec<(f64, Result<Run, String>)> = [coarse, fine]
        .iter()
        .map(|&dx| (dx, one(dx, T_END)))
        .collect();
    let mut rows = Vec::new();
    for (dx, r) in &runs {
        match r {
            Ok(r) => {
                let note = format!(
                    "D/dx = {:.0}: peak frozen shell {:.4e} kg/m (carried {:.4e}), below a tenth of it from \
                     t = {:.3} s; centre at y = {:.5} m (surface {SURFACE} m)",
                    2.0 * RADIUS / dx,
                    r.peak,
                    r.carried,
                    r.remelted,
                    r.height
                );
                rows.push(r.row(*dx, METRIC_E, r.energy, TOLERANCE_E, note.clone()));
                rows.push(r.row(
                    *dx,
                    METRIC_AFLOAT,
                    (r.height - SURFACE).abs() / RADIUS,
                    TOLERANCE_AFLOAT,
                    note,
                ));
            }
            Err(e) => {
                rows.push(failed(CASE.name, *dx, METRIC_E, TOLERANCE_E, e.clone()));
            }
        }
    }
    match (&runs[0].1, &runs[1].1) {
        (Ok(c), Ok(f)) => {
            let agree = |a: f64, b: f64| {
                let e = (b / a - 1.0).abs();
                if e.is_finite() { e } else { f64::INFINITY }
            };
            let note = format!(
                "peak frozen {:.4e} / {:.4e} kg/m (carried {:.4e} / {:.4e}), remelted at {:.3} / {:.3} s \
                 (coarse / fine)",
                c.peak, f.peak, c.carried, f.carried, c.remelted, f.remelted
            );
            rows.push(f.row(
                fine,
                METRIC_PEAK,
                agree(c.peak, f.peak),
                TOLERANCE_AGREE,
                note.clone(),
            ));
            rows.push(f.row(
                fine,
                METRIC_REMELT,
                agree(c.remelted, f.remelted),
                TOLERANCE_AGREE,
                note,
            ));
        }
        _ => {
            rows.push(failed(
                CASE.name,
                fine,
                METRIC_PEAK,
                TOLERANCE_AGREE,
                "a run failed".into(),
            ));
        }
    }
    rows
}

/// The quick ladder's rows: the coarse run to `T_QUICK`, while the shell
/// grows: a shell of at least a tenth of the pellet's mass formed and moved
/// with the floating pellet, and the enthalpy is conserved.
fn sentinel(dx: f64) -> Vec<Row> {
    match one(dx, T_QUICK) {
        Ok(r) => {
            let note = format!(
                "D/dx = {:.0} to {T_QUICK} s: peak frozen shell {:.4e} kg/m (carried {:.4e}) on a pellet of {:.4e} \
                 kg/m; centre at y = {:.5} m (surface {SURFACE} m)",
                2.0 * RADIUS / dx,
                r.peak,
                r.carried,
                r.pellet_mass,
                r.height
            );
            vec![
                r.row(
                    dx,
                    METRIC_FORMED,
                    0.1 * r.pellet_mass / r.peak.max(1e-300),
                    1.0,
                    note.clone(),
                ),
                r.row(dx, METRIC_E, r.energy, TOLERANCE_E, note.clone()),
                r.row(
                    dx,
                    METRIC_AFLOAT,
                    (r.height - SURFACE).abs() / RADIUS,
                    TOLERANCE_AFLOAT,
                    note,
                ),
            ]
        }
        Err(e) => vec![failed(CASE.name, dx, METRIC_FORMED, 1.0, e)],
    }
}
