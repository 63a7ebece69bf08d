//! Two semi-infinite slabs in contact (Carslaw & Jaeger; docs/references.md):
//! contact temperature Tc = (e1 T1 + e2 T2) / (e1 + e2), e = sqrt(k rho c),
//! and T = Tc + (Ti - Tc) erf(|x| / (2 sqrt(alpha_i t))) in each slab.
//! Quasi-1D: periodic across, conduction only (`physics.flow = false`),
//! the far ends insulated and beyond 4 sqrt(alpha t). The flow step is
//! t_end / 20 and conduction sub-cycles under it.
//!
//! Two contrasts: k2/k1 = 10 (rho c equal, REFERENCE's example,
//! Tc - T2 = 0.240253) and the stiff k2/k1 = 1000 with rho c2 = 100 (so
//! alpha2 = 10 as in the first; Tc - T2 = 3.152e-3).

use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::time::Instant;

/// Two slabs in contact, k2/k1 = 10.
/// Claimed order 1 (the harmonic mean at the jump), at least 0.7: measured
/// 0.85 on the quick rungs.
pub const CASE_K10: Case = Case {
    name: "heat_slabs_k10",
    order: Order::of(1.0, 0.3),
    full_only: false,
    run: |quick| run(quick, 10.0, 1.0),
};

/// Two slabs in contact, the stiff k2/k1 = 1000.
/// No order claimed: at k2/k1 = 1000 the L2 error stalls near 6e-4
/// (0.38 between the quick rungs), as at 1e4 (docs/robustness.md).
pub const CASE_K1000: Case = Case {
    name: "heat_slabs_k1000",
    order: None,
    full_only: false,
    run: |quick| run(quick, 1000.0, 100.0),
};

const METRIC_L2: &str = "L2 temperature error / (T1 - T2) over 4 times";
const METRIC_INTERFACE: &str = "max |T - T_exact| / (T1 - T2) at the interface particles";
/// The issue's bound on the interface temperature.
const TOL_INTERFACE: f64 = 0.01;
/// 2 %: the harmonic-mean operator is first order at a jump (docs/references.md),
/// ~1e-2 at 12 particles per diffusion length is expected; 2 % keeps the
/// coarse rung honest.
const TOL_L2: f64 = 0.02;
const T1: f64 = 2.0;
const T2: f64 = 1.0;
const T_END: f64 = 0.01;

pub use sph_kernels::special::erf;

fn scene(dx: f64, k2: f64, rho_c2: f64) -> String {
    let ly = 8.0 * dx;
    util::conduction_strip("slabs", -0.5, 1.5, dx, T_END, T_END / 20.0)
        + &format!(
            r#"[[material]]
name = "slab1"
density = 1.0
sound_speed = 1.0
conductivity = 1.0
heat_capacity = 1.0
[[material]]
name = "slab2"
density = {rho_c2}
sound_speed = 1.0
conductivity = {k2}
heat_capacity = 1.0
[[fluid_block]]
material = "slab1"
lo = [-0.5, 0.0]
hi = [0.0, {ly}]
temperature = {T1}
[[fluid_block]]
material = "slab2"
lo = [0.0, 0.0]
hi = [1.5, {ly}]
temperature = {T2}
"#
        )
}

fn run(quick: bool, k2: f64, rho_c2: f64) -> Vec<Row> {
    let name = if k2 == 10.0 {
        CASE_K10.name
    } else {
        CASE_K1000.name
    };
    let ladder: &[f64] = if quick {
        &[0.02, 0.01]
    } else {
        &[0.02, 0.01, 0.005]
    };
    contrast(name, ladder, k2, rho_c2)
}

/// The slabs at k2/k1 = `k2` and rho c2 = `rho_c2` (slab 1: 1 and 1) over
/// `ladder`, rows named `name`.
pub(crate) fn contrast(name: &str, ladder: &[f64], k2: f64, rho_c2: f64) -> Vec<Row> {
    let (e1, e2) = (1.0f64, (k2 * rho_c2).sqrt());
    let tc = (e1 * T1 + e2 * T2) / (e1 + e2);
    let (a1, a2) = (1.0, k2 / rho_c2);
    let exact = |x: f64, t: f64| {
        if x < 0.0 {
            tc + (T1 - tc) * erf(-x / (2.0 * (a1 * t).sqrt()))
        } else {
            tc + (T2 - tc) * erf(x / (2.0 * (a2 * t).sqrt()))
        }
    };
    let mut rows = Vec::new();
    for &dx in ladder {
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&scene(dx, k2, rho_c2), "slabs.toml") {
            Ok(s) => s,
            Err(e) => {
                rows.push(failed(name, dx, METRIC_L2, TOL_L2, e));
                continue;
            }
        };
        if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
            rows.push(failed(name, dx, METRIC_L2, TOL_L2, e.to_string()));
            continue;
        }
        let (mut sq, mut count, mut interface, mut substeps) = (0.0, 0usize, 0.0f64, 0usize);
        let mut total_substeps = 0usize;
        for frac in [0.25, 0.5, 0.75, 1.0] {
            if let Err(e) = util::run_until(&mut sim, frac * T_END - 1e-15, |s| {
                total_substeps += s.last_substeps
            }) {
                rows.push(failed(name, dx, METRIC_L2, TOL_L2, e));
                break;
            }
            substeps = substeps.max(sim.last_substeps);
            let p = &sim.fluid.particles;
            let t = sim.fluid.time;
            let temp = p.scalar(sph_fluid::fields::TEMPERATURE).unwrap_or(&[]);
            for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
                let x = p.position[a][0];
                let err = (temp[a] - exact(x, t)) / (T1 - T2);
                sq += err * err;
                count += 1;
                if x.abs() < dx {
                    interface = interface.max(err.abs());
                }
            }
        }
        let wall = started.elapsed().as_secs_f64();
        let n = sim.fluid.particles.len();
        let note = format!(
            "Tc = {tc:.6}; flow step {:.2e} s, up to {substeps} conduction sub-steps each ({total_substeps} in all)",
            sim.fluid.dt
        );
        rows.push(row(
            name,
            dx,
            n,
            total_substeps as u64,
            wall,
            METRIC_L2,
            (sq / count.max(1) as f64).sqrt(),
            TOL_L2,
            note.clone(),
        ));
        rows.push(row(
            name,
            dx,
            n,
            total_substeps as u64,
            wall,
            METRIC_INTERFACE,
            interface,
            TOL_INTERFACE,
            note,
        ));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::erf;

    #[test]
    fn erf_matches_known_values() {
        // erf(0.5), erf(1), erf(2), erf(3) to 1e-12.
        for (x, v) in [
            (0.5, 0.5204998778130465),
            (1.0, 0.8427007929497149),
            (2.0, 0.9953222650189527),
            (3.0, 0.9999779095030014),
        ] {
            assert!((erf(x) - v).abs() < 1e-12, "erf({x}) = {}", erf(x));
        }
    }

    #[test]
    fn reference_contact_temperature() {
        // docs/references.md: k1 = 1, k2 = 10, rho c = 1, T1 = 1, T2 = 0 -> Tc = 0.240253.
        let (e1, e2) = (1.0f64, 10.0f64.sqrt());
        assert!(((e1 * 1.0) / (e1 + e2) - 0.240253).abs() < 1e-6);
    }
}
