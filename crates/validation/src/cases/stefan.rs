//! One-phase Stefan problem, melting (Neumann; docs/references.md): a pure solid
//! at its melting point Tm, the wall at x = 0 held at Tw > Tm from t = 0.
//! The melt grows as s = 2 lambda sqrt(alpha t), lambda e^{lambda^2}
//! erf(lambda) = St / sqrt(pi), St = c (Tw - Tm) / L; behind the front
//! T = Tw + (Tm - Tw) erf(x / (2 sqrt(alpha t))) / erf(lambda).
//! The simulated front is the melted length: sum of (1 - f_s) dx^D over
//! the cross-section, which for a pure substance is exact bookkeeping of
//! the enthalpy method. Quasi-1D, conduction only, wall particles at Tw.

use super::heat_slabs::erf;
use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// One-phase Stefan melting at St = 0.1.
/// Claimed order 1 (the enthalpy method's front), at least 0.7. Measured
/// since the walls show the bath their mirrored temperature (2026-12-25,
/// `sph_fluid::heat::conduction`): over the full ladder's dx = 0.02, 0.01
/// and 0.005 the front errors 1.9e-3, 5.4e-4, 2.2e-4 (order 1.55) at
/// St = 0.1 and 2.7e-3, 8.5e-4, 4.9e-4 (1.23) at St = 1, where the quick
/// pair gives 1.65. Before, every layer of the wall held at Tw put a thermal
/// resistance of ~0.56 dx at its face: errors of 4.3 % and 4.0 % at 0.02,
/// orders 0.96 and 0.95. The finest pair at St = 1 (0.80) says the
/// enthalpy method's own front error is the first-order one left.
/// At St = 0.1 the quick ladder runs one rung: the full ladder checks it.
pub const CASE_ST01: Case = Case {
    name: "stefan_melting_st0.1",
    order: Order::of(1.0, 0.3),
    full_only: false,
    run: |quick| run(quick, 0.1, 0.220016),
};

/// One-phase Stefan melting at St = 1.
/// Claimed order 1, at least 0.7 (measured: see `CASE_ST01`).
pub const CASE_ST1: Case = Case {
    name: "stefan_melting_st1",
    order: Order::of(1.0, 0.3),
    full_only: false,
    run: |quick| run(quick, 1.0, 0.620063),
};

const METRIC_FRONT: &str = "max |s - s_exact| / s_exact over 4 times";
const METRIC_PROFILE: &str = "L2 melt temperature error / (Tw - Tm) at t_end";
/// 1 % of the front position: four times the largest error measured since
/// the walls' mirrored temperature (0.27 % at St = 1, dx = 0.02; 0.17 % at
/// St = 0.01 in `extreme_matrix`), a quarter of the held walls' 4 %. The
/// ladder starts where the earliest sampled front (0.25 m) spans 12
/// particles. (5 % until 2026-12-25.)
const TOL_FRONT: f64 = 0.01;
/// 2 % of Tw - Tm: twice the largest measured (0.98 % at St = 0.01,
/// dx = 0.02; 0.65 % at St = 0.1). Of the held walls' profiles at
/// dx = 0.02 it fails St = 1's 2.20 % but not St = 0.1's 1.99 %: the
/// front rows are the ones that tell the two apart. (3 % until 2026-12-25.)
const TOL_PROFILE: f64 = 0.02;
const TM: f64 = 1000.0;
const TW: f64 = 1001.0;

/// lambda from St by Newton on lambda e^{lambda^2} erf(lambda) = St / sqrt(pi).
pub fn lambda_of(st: f64) -> f64 {
    let target = st / std::f64::consts::PI.sqrt();
    let mut l: f64 = 0.5;
    for _ in 0..100 {
        let f = l * (l * l).exp() * erf(l) - target;
        let df =
            (l * l).exp() * (erf(l) * (1.0 + 2.0 * l * l)) + l * 2.0 / std::f64::consts::PI.sqrt();
        l -= f / df;
    }
    l
}

fn run(quick: bool, st: f64, lambda: f64) -> Vec<Row> {
    let name = if st < 0.5 {
        CASE_ST01.name
    } else {
        CASE_ST1.name
    };
    // St = 0.1 takes 8x the steps of St = 1 (its front needs 8x as long to
    // reach 0.5 m: t_end = (0.5 / 2 lambda)^2): the quick ladder runs its
    // coarse rung only, St = 1 two.
    let ladder: &[f64] = match (quick, st < 0.5) {
        (true, true) => &[0.02],
        (true, false) => &[0.02, 0.01],
        (false, _) => &[0.02, 0.01, 0.005],
    };
    melting(name, ladder, st, lambda)
}

/// Stefan melting at Stefan number `st` (`lambda` its root) over `ladder`,
/// rows named `name`.
pub(crate) fn melting(name: &str, ladder: &[f64], st: f64, lambda: f64) -> Vec<Row> {
    // rho = c = k = 1: alpha = 1; L from St with Tw - Tm = 1.
    let latent = (TW - TM) / st;
    // The front reaches 0.5 m at t_end.
    let t_end = (0.5 / (2.0 * lambda)).powi(2);
    let mut rows = Vec::new();
    for &dx in ladder {
        let ly = 8.0 * dx;
        let src = util::conduction_strip("stefan", -3.0 * dx, 1.5, dx, t_end, t_end / 40.0)
            + &format!(
                r#"[[material]]
name = "pcm"
density = 1.0
sound_speed = 1.0
conductivity = 1.0
heat_capacity = 1.0
latent_heat = {latent}
solidus = {TM}
liquidus = {TM}
[[fluid_block]]
material = "pcm"
lo = [0.0, 0.0]
hi = [1.5, {ly}]
temperature = {TM}
[[wall]]
lo = [{wlo}, 0.0]
hi = [0.0, {ly}]
temperature = {TW}
"#,
                wlo = -3.0 * dx,
            );
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&src, "stefan.toml") {
            Ok(s) => s,
            Err(e) => {
                rows.push(failed(name, dx, METRIC_FRONT, TOL_FRONT, e));
                continue;
            }
        };
        // The block starts solid at Tm (the default at a melting point).
        if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
            rows.push(failed(name, dx, METRIC_FRONT, TOL_FRONT, e.to_string()));
            continue;
        }
        let mut front_err = 0.0f64;
        let mut substeps = 0usize;
        let mut ok = true;
        for frac in [0.25, 0.5, 0.75, 1.0] {
            if let Err(e) = util::run_until(&mut sim, frac * t_end - 1e-12, |s| {
                substeps += s.last_substeps
            }) {
                rows.push(failed(name, dx, METRIC_FRONT, TOL_FRONT, e));
                ok = false;
                break;
            }
            let p = &sim.fluid.particles;
            let fs = p.scalar(sph_fluid::fields::SOLID_FRACTION).unwrap_or(&[]);
            let melted: f64 = (0..p.len())
                .filter(|&a| p.kind[a] == ParticleKind::Fluid)
                .map(|a| (1.0 - fs[a]) * dx * dx)
                .sum();
            let s_sim = melted / ly;
            let s_exact = 2.0 * lambda * sim.fluid.time.sqrt();
            front_err = front_err.max((s_sim / s_exact - 1.0).abs());
        }
        if !ok {
            continue;
        }
        let p = &sim.fluid.particles;
        let t = sim.fluid.time;
        let temp = p.scalar(sph_fluid::fields::TEMPERATURE).unwrap_or(&[]);
        let s_exact = 2.0 * lambda * t.sqrt();
        let (mut sq, mut count) = (0.0, 0usize);
        for a in (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Fluid && p.position[a][0] < s_exact - dx)
        {
            let x = p.position[a][0];
            let exact = TW + (TM - TW) * erf(x / (2.0 * t.sqrt())) / erf(lambda);
            sq += ((temp[a] - exact) / (TW - TM)).powi(2);
            count += 1;
        }
        let wall = started.elapsed().as_secs_f64();
        let note = format!(
            "St = {st}, lambda = {lambda}; front at t_end {:.4} m; {substeps} conduction steps",
            s_exact
        );
        rows.push(row(
            name,
            dx,
            p.len(),
            substeps as u64,
            wall,
            METRIC_FRONT,
            front_err,
            TOL_FRONT,
            note.clone(),
        ));
        rows.push(row(
            name,
            dx,
            p.len(),
            substeps as u64,
            wall,
            METRIC_PROFILE,
            (sq / count.max(1) as f64).sqrt(),
            TOL_PROFILE,
            note,
        ));
    }
    rows
}

#[cfg(test)]
mod tests {
    #[test]
    fn lambda_matches_reference_table() {
        for (st, l) in [
            (0.01, 0.070593),
            (0.1, 0.220016),
            (0.5, 0.464786),
            (1.0, 0.620063),
            (2.0, 0.800601),
        ] {
            assert!(
                (super::lambda_of(st) - l).abs() < 2e-6,
                "St {st}: {}",
                super::lambda_of(st)
            );
        }
    }
}
