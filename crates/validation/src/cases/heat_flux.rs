//! A prescribed heat flux q into a semi-infinite solid (Carslaw & Jaeger
//! 2.9): T = T0 + (2 q / k) [sqrt(alpha t / pi) exp(-x^2 / (4 alpha t)) minus
//! (x / 2) erfc(x / (2 sqrt(alpha t)))]. Quasi-1D, conduction only, the flux
//! wall at x < 0. Checks the energy delivered against q A t and the
//! temperature profile.

use super::heat_slabs::erf;
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::f64::consts::PI;
use std::time::Instant;

/// A prescribed heat flux into a semi-infinite solid (Carslaw & Jaeger 2.9).
/// No order: at fixed h / dx the error is the kernel's quadrature error,
/// the same at every dx (1.054 % at both quick rungs).
pub const CASE: Case = Case {
    name: "heat_flux_wall",
    order: None,
    full_only: false,
    run,
};

const METRIC_ENERGY: &str = "|E(t) - E(0) - q A t| / (q A t)";
const METRIC_PROFILE: &str = "L2 temperature error / surface rise at t_end";
/// 2 %: the flux is spread by a smoothed surface delta whose lattice sum
/// differs from its integral by the kernel's quadrature error.
const TOL_ENERGY: f64 = 0.02;
const TOL_PROFILE: f64 = 0.03;
const Q: f64 = 1.0;
const T_END: f64 = 0.01;

fn run(quick: bool) -> Vec<Row> {
    let ladder: &[f64] = if quick {
        &[0.02, 0.01]
    } else {
        &[0.02, 0.01, 0.005]
    };
    let mut rows = Vec::new();
    for &dx in ladder {
        let ly = 8.0 * dx;
        let src = util::conduction_strip("flux", -3.0 * dx, 1.0, dx, T_END, T_END / 20.0)
            + &util::unit_conductor(1.0, ly, 10.0)
            + &format!(
                r#"[[wall]]
lo = [{wlo}, 0.0]
hi = [0.0, {ly}]
heat_flux = {Q}
"#,
                wlo = -3.0 * dx,
            );
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&src, "flux.toml") {
            Ok(s) => s,
            Err(e) => {
                rows.push(failed(CASE.name, dx, METRIC_ENERGY, TOL_ENERGY, e));
                continue;
            }
        };
        let energy = |s: &pyro_driver::Scheme<2>| {
            let p = &s.fluid.particles;
            let h = p.scalar(sph_fluid::fields::ENTHALPY).unwrap_or(&[]);
            (0..p.len())
                .filter(|&a| p.kind[a] == ParticleKind::Fluid)
                .map(|a| p.mass[a] * h[a])
                .sum::<f64>()
        };
        let mut substeps = 0usize;
        let e0 = energy(&sim);
        if let Err(e) = pyro_driver::compiled::initialise(&mut sim)
            .map_err(|e| e.to_string())
            .and_then(|_| util::run_until(&mut sim, T_END - 1e-15, |s| substeps += s.last_substeps))
        {
            rows.push(failed(CASE.name, dx, METRIC_ENERGY, TOL_ENERGY, e));
            continue;
        }
        let t = sim.fluid.time;
        let delivered = energy(&sim) - e0;
        let expect = Q * ly * t;
        let p = &sim.fluid.particles;
        let temp = p.scalar(sph_fluid::fields::TEMPERATURE).unwrap_or(&[]);
        let exact = |x: f64| {
            let s = (t / PI).sqrt() * (-x * x / (4.0 * t)).exp()
                - 0.5 * x * (1.0 - erf(x / (2.0 * t.sqrt())));
            10.0 + 2.0 * Q * s
        };
        let rise = 2.0 * Q * (t / PI).sqrt();
        let (mut sq, mut n) = (0.0, 0usize);
        for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
            sq += ((temp[a] - exact(p.position[a][0])) / rise).powi(2);
            n += 1;
        }
        let wall = started.elapsed().as_secs_f64();
        let note = format!(
            "delivered {delivered:.5e} J/m vs q A t = {expect:.5e}; surface rise {rise:.4} K; {substeps} conduction steps"
        );
        rows.push(row(
            CASE.name,
            dx,
            p.len(),
            substeps as u64,
            wall,
            METRIC_ENERGY,
            ((delivered - expect) / expect).abs(),
            TOL_ENERGY,
            note.clone(),
        ));
        rows.push(row(
            CASE.name,
            dx,
            p.len(),
            substeps as u64,
            wall,
            METRIC_PROFILE,
            (sq / n.max(1) as f64).sqrt(),
            TOL_PROFILE,
            note,
        ));
    }
    rows
}
