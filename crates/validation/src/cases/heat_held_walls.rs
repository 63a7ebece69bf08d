//! Steady conduction between two walls held at T_h and T_c (docs/references.md,
//! "Walls held at a temperature"): a bath of length L, periodic across,
//! settles to the linear profile T = T_h - (T_h - T_c) x / L whose
//! gradient is the walls' difference over L. The row compares the bath's
//! interior gradient (least squares over the middle third, column means)
//! with (T_h - T_c) / L.
//!
//! What it guards: the temperature a held wall shows the bath. Held at T_w
//! in every layer, the layers beyond the face pin the bath and each wall
//! acts as a thermal resistance ~0.56 dx thick: the lattice's exact steady
//! solution (`scripts/wall_temperature.py`, cubic spline, h = 1.3 dx) has
//! the gradient 10.0 %, 5.3 % and 2.7 % low at L = 10, 20 and 40 dx; with
//! the mirrored temperature 2 T_w - T~ the bath sees now, 0.16 %, 0.08 %
//! and 0.04 % low (the Shepard extrapolation's first-order error).
//! Tolerance 0.5 %: three times the mirror's error at the coarsest rung,
//! a fifth of the held walls' at the finest. Order 1 claimed (the
//! extrapolation's), at least 0.7.
//!
//! And no overshoot: the mirror's image puts negative weights on the bath
//! next to a wall, so unlike a plain held wall it could drive the bath
//! beyond T_h or T_c. A second row takes the largest excursion outside
//! [T_c, T_h] over every step, over T_h - T_c: zero to round-off (1e-9).

use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// Steady conduction between two held walls.
pub const CASE: Case = Case {
    name: "heat_held_walls",
    order: Order::of(1.0, 0.3),
    full_only: false,
    run,
};

const METRIC: &str = "|dT/dx / ((T_c - T_h) / L) - 1| (steady, between held walls)";
const TOLERANCE: f64 = 0.005;
const METRIC_OVERSHOOT: &str = "largest bath temperature outside [T_c, T_h], over T_h - T_c";
const TOLERANCE_OVERSHOOT: f64 = 1e-9;
const T_HOT: f64 = 301.0;
const T_COLD: f64 = 300.0;
const LENGTH: f64 = 1.0;
/// 20 times the slowest mode's decay time L^2 / (pi^2 alpha), alpha = 1:
/// its residue is e^-20 of the start.
const T_END: f64 = 2.0;

fn run(quick: bool) -> Vec<Row> {
    let cells: &[f64] = if quick {
        &[10.0, 20.0]
    } else {
        &[10.0, 20.0, 40.0]
    };
    cells.iter().flat_map(|&n| held(LENGTH / n)).collect()
}

fn held(dx: f64) -> Vec<Row> {
    let name = CASE.name;
    let layers = 3.0 * dx;
    let ly = 8.0 * dx;
    // Flow steps of T_END / 400: fewer conduction sub-steps a flow step
    // than `MAX_SUBSTEPS` at every rung.
    let src = util::conduction_strip("held", -layers, LENGTH + layers, dx, T_END, T_END / 400.0)
        + &util::unit_conductor(LENGTH, ly, 0.5 * (T_HOT + T_COLD))
        + &format!(
            r#"[[wall]]
lo = [{wlo}, 0.0]
hi = [0.0, {ly}]
temperature = {T_HOT}
[[wall]]
lo = [{LENGTH}, 0.0]
hi = [{whi}, {ly}]
temperature = {T_COLD}
"#,
            wlo = -layers,
            whi = LENGTH + layers,
        );
    let started = Instant::now();
    let mut sim = match util::composition::<2>(&src, "held.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(name, dx, METRIC, TOLERANCE, e)],
    };
    let mut substeps = 0usize;
    let mut overshoot: f64 = 0.0;
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim)
        .map_err(|e| e.to_string())
        .and_then(|_| {
            util::run_until(&mut sim, T_END - 1e-15, |s| {
                substeps += s.last_substeps;
                let p = &s.fluid.particles;
                if let Some(t) = p.scalar(sph_fluid::fields::TEMPERATURE) {
                    for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
                        overshoot = overshoot.max(t[a] - T_HOT).max(T_COLD - t[a]);
                    }
                }
            })
        })
    {
        return vec![failed(name, dx, METRIC, TOLERANCE, e)];
    }
    let p = &sim.fluid.particles;
    let Some(temp) = p.scalar(sph_fluid::fields::TEMPERATURE) else {
        return vec![failed(
            name,
            dx,
            METRIC,
            TOLERANCE,
            "no temperature field".into(),
        )];
    };
    // Column means over the middle third, then their least-squares slope.
    let columns = (LENGTH / dx).round() as usize;
    let mut sums = vec![(0.0, 0usize); columns];
    for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
        let c = (p.position[a][0] / dx).floor();
        if c >= 0.0 && (c as usize) < columns {
            sums[c as usize].0 += temp[a];
            sums[c as usize].1 += 1;
        }
    }
    let points: Vec<(f64, f64)> = (columns / 3..columns - columns / 3)
        .filter(|&c| sums[c].1 > 0)
        .map(|c| ((c as f64 + 0.5) * dx, sums[c].0 / sums[c].1 as f64))
        .collect();
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(x, y), &(px, py)| (x + px / n, y + py / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(sxy, sxx), &(px, py)| {
        (sxy + (px - mx) * (py - my), sxx + (px - mx) * (px - mx))
    });
    let slope = sxy / sxx;
    let exact = (T_COLD - T_HOT) / LENGTH;
    let first = sums.first().map_or(f64::NAN, |s| s.0 / s.1.max(1) as f64);
    let wall = started.elapsed().as_secs_f64();
    let at = |metric: &str, error: f64, tolerance: f64, note: String| {
        row(
            name,
            dx,
            p.len(),
            substeps as u64,
            wall,
            metric,
            error,
            tolerance,
            note,
        )
    };
    vec![
        at(
            METRIC,
            (slope / exact - 1.0).abs(),
            TOLERANCE,
            format!(
                "L/dx = {:.0}: gradient {slope:.6} vs {exact:.6} K/m over {} columns; first column {first:.5} K \
                 (linear profile {:.5}); {substeps} conduction steps",
                LENGTH / dx,
                points.len(),
                T_HOT + exact * 0.5 * dx
            ),
        ),
        at(
            METRIC_OVERSHOOT,
            overshoot.max(0.0) / (T_HOT - T_COLD),
            TOLERANCE_OVERSHOOT,
            format!("L/dx = {:.0}: over every step", LENGTH / dx),
        ),
    ]
}
