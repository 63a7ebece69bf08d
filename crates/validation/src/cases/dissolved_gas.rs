//! Dissolved gas diffusing from a step (Crank, "The Mathematics of
//! Diffusion", 2.2): a bath holding C0 for x < 0 and none beyond, with one
//! diffusivity D, has C = C0/2 erfc(x / (2 sqrt(D t))).
//!
//! Quasi-1D: periodic across, the dissolved-gas transport only
//! (`physics.flow = false`), the far ends beyond 4 sqrt(D t). D = 1 m^2/s
//! is artificial (real melts: ~1e-9): it brings the profile to a width of
//! many particles in a few hundred steps; the operator does not see D and
//! t apart, only sqrt(D t)/dx. The moles are conserved to round-off.

use crate::cases::heat_slabs::erf;
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use gas_continuum::DissolvedGas;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// The step's diffusion against the erf solution.
/// Its order (2, at least 1.5) is a row of its own, on the two finest rungs.
pub const CASE: Case = Case {
    name: "dissolved_gas_diffusion_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC_L2: &str = "max |C - C_erf| / C0 over 4 times (erf step)";
const METRIC_LEDGER: &str = "max |N(t) - N(0)| / N(0), dissolved moles";
/// On the worst particle, 0.2 % at dx = 0.01 (sqrt(D t) = 10 dx), scaled
/// by (dx / 0.01)^2 for a second-order operator (the Brookshaw Laplacian on
/// a lattice, away from the ends). The issue asks 2 %; that would pass a
/// diffusivity 10 % off (measured: 1.2 % at every rung), while 0.2 % fails
/// one 2 % off (0.24 %). Measured: 2.0e-3, 5.1e-4, 1.4e-4.
const TOL_L2: f64 = 2e-3;
const METRIC_ORDER: &str = "2 - observed order of the worst error, two finest rungs";
/// Second order expected; below 1.5 the operator has lost an order.
const TOL_ORDER: f64 = 0.5;
/// Each pair moves moles between two particles: only round-off remains.
const TOL_LEDGER: f64 = 1e-12;
const C0: f64 = 40.0;
const D: f64 = 1.0;
const T_END: f64 = 0.01;

fn scene(dx: f64) -> String {
    let ly = 8.0 * dx;
    format!(
        r#"name = "dissolved_step"
dimension = 2
[domain]
lo = [-0.6, 0.0]
hi = [0.6, {ly}]
periodic = [false, true]
[particles]
spacing = {dx}
[physics]
flow = false
[time]
end = {T_END}
dt_max = {dt_max}
[dissolved_gas]
[[material]]
name = "melt"
density = 1.0
sound_speed = 1.0
gas_diffusivity = {D}
[[fluid_block]]
material = "melt"
lo = [-0.6, 0.0]
hi = [0.0, {ly}]
dissolved_gas = {C0}
[[fluid_block]]
material = "melt"
lo = [0.0, 0.0]
hi = [0.6, {ly}]
"#,
        dt_max = T_END / 20.0
    )
}

fn run(quick: bool) -> Vec<Row> {
    let ladder: &[f64] = if quick {
        &[0.02, 0.01]
    } else {
        &[0.02, 0.01, 0.005]
    };
    let name = CASE.name;
    let exact = |x: f64, t: f64| 0.5 * C0 * (1.0 - erf(x / (2.0 * (D * t).sqrt())));
    let mut rows = Vec::new();
    let mut worst_by_dx: Vec<(f64, f64)> = Vec::new();
    for &dx in ladder {
        let tol = TOL_L2 * (dx / 0.01).powi(2);
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&scene(dx), "dissolved_step.toml") {
            Ok(s) => s,
            Err(e) => {
                rows.push(failed(name, dx, METRIC_L2, tol, e));
                continue;
            }
        };
        if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
            rows.push(failed(name, dx, METRIC_L2, tol, e.to_string()));
            continue;
        }
        let n0 = DissolvedGas::total(&sim.fluid.particles);
        let (mut worst, mut count, mut ledger, mut steps) = (0.0f64, 0usize, 0.0f64, 0u64);
        let mut broke = None;
        for frac in [0.25, 0.5, 0.75, 1.0] {
            if let Err(e) = util::run_until(&mut sim, frac * T_END - 1e-15, |s| {
                ledger = ledger.max((DissolvedGas::total(&s.fluid.particles) - n0).abs() / n0);
                steps += 1;
            }) {
                broke = Some(e);
                break;
            }
            let p = &sim.fluid.particles;
            let t = sim.fluid.time;
            let c = p
                .scalar(sph_fluid::fields::DISSOLVED_CONCENTRATION)
                .unwrap_or(&[]);
            for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
                worst = worst.max((c[a] - exact(p.position[a][0], t)).abs() / C0);
                count += 1;
            }
        }
        if let Some(e) = broke {
            rows.push(failed(name, dx, METRIC_L2, tol, e));
            continue;
        }
        let wall = started.elapsed().as_secs_f64();
        let n = sim.fluid.particles.len();
        let note = format!(
            "D = {D} m^2/s (artificial), sqrt(D t_end) = {:.3} m = {:.1} dx; {steps} steps of {:.2e} s",
            (D * T_END).sqrt(),
            (D * T_END).sqrt() / dx,
            sim.fluid.dt
        );
        let l2 = if count > 0 { worst } else { f64::INFINITY };
        worst_by_dx.push((dx, l2));
        rows.push(row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_L2,
            l2,
            tol,
            note.clone(),
        ));
        rows.push(row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_LEDGER,
            ledger,
            TOL_LEDGER,
            note,
        ));
    }
    if let [.., (dx1, e1), (dx2, e2)] = worst_by_dx[..] {
        let order = (e1 / e2).ln() / (dx1 / dx2).ln();
        rows.push(row(
            name,
            dx2,
            0,
            0,
            0.0,
            METRIC_ORDER,
            (2.0 - order).max(0.0),
            TOL_ORDER,
            format!("observed order {order:.2} between dx = {dx1} and {dx2}"),
        ));
    }
    rows
}
