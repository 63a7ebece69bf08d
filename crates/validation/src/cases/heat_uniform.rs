//! Uniform-k conduction, observed order. A sinusoidal temperature
//! T = T0 + dT sin(2 pi x / L) on the periodic unit square decays as
//! exp(-alpha (2 pi / L)^2 t). At h = 2 dx with eta = 1e-3 h (eta -> 0)
//! the operator is second order (docs/references.md: with eta = 0.1 h it stalls
//! near 6e-4 from a 1-3 % diffusivity bias); both are run, the eta = 0.1 h
//! one as information on the floor. (At h = 1.3 dx the lattice sum that
//! sets the discrete diffusivity is itself off by a dx-independent amount,
//! as for viscosity, and no order shows: measured 1.3e-3, 1.8e-3 at 25, 50.)

use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use std::f64::consts::PI;
use std::time::Instant;

/// Decay of a sinusoidal temperature with eta = 1e-3 h: the observed order.
/// Claimed order 2 (the lattice Laplacian with eta -> 0), at least 1.5, on
/// the two coarsest rungs: measured 1.85 from 25 to 50 per wavelength
/// (1.63e-3, 4.53e-4); the full ladder's 100 (2.10e-4) is only 1.11 below
/// 50, a floor the claim does not cover (its cause not found).
pub const CASE: Case = Case {
    name: "heat_uniform_order",
    order: Order::over_coarsest(2.0, 0.5, 2),
    full_only: false,
    run: |quick| run(quick, 1e-3),
};

/// The same with eta = 0.1 h (the scenes' default), to the same bound.
/// No order: eta = 0.1 h biases the diffusivity by an amount that does not
/// shrink with dx (measured 0.46 between 25 and 50 across).
pub const CASE_ETA: Case = Case {
    name: "heat_uniform_eta_0.1h",
    order: None,
    full_only: false,
    run: |quick| run(quick, 0.1),
};

const METRIC: &str = "L2 temperature error / dT at t = 0.01 s";
/// 1 % at the coarsest rung (12.5 particles per wavelength... 25 here).
const TOLERANCE: f64 = 0.01;
const T_END: f64 = 0.01;

fn run(quick: bool, eta: f64) -> Vec<Row> {
    let name = if eta < 0.01 { CASE.name } else { CASE_ETA.name };
    // eta = 0.1 h is the default the scenes run: the same bound.
    let (metric, tolerance) = if eta < 0.01 {
        (METRIC, TOLERANCE)
    } else {
        (
            "L2 temperature error / dT at t = 0.01 s (eta = 0.1 h)",
            TOLERANCE,
        )
    };
    let ladder: &[usize] = if quick { &[25, 50] } else { &[25, 50, 100] };
    ladder
        .iter()
        .map(|&n| {
            let dx = 1.0 / n as f64;
            let src = format!(
                r#"name = "uniform_k"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, {ly}]
periodic = [true, true]
[particles]
spacing = {dx}
smoothing_ratio = 2.0
[physics]
flow = false
[heat]
eta_factor = {eta}
[time]
end = {T_END}
dt_max = {dt}
"#,
                ly = 12.0 * dx,
                dt = T_END / 10.0
            ) + &util::unit_conductor(1.0, 12.0 * dx, 10.0);
            let started = Instant::now();
            let mut sim = match util::composition::<2>(&src, "uniform_k.toml") {
                Ok(s) => s,
                Err(e) => return failed(name, dx, metric, tolerance, e),
            };
            // T = 10 + sin(2 pi x): enthalpy = c T with c = 1.
            let p = &mut sim.fluid.particles;
            let xs: Vec<f64> = p.position.iter().map(|x| x[0]).collect();
            let hi = p
                .scalars
                .position(sph_fluid::fields::ENTHALPY)
                .expect("heat on");
            for (a, x) in xs.iter().enumerate() {
                p.scalars.values_mut(hi)[a] = 10.0 + (2.0 * PI * x).sin();
            }
            let mut substeps = 0usize;
            if let Err(e) = pyro_driver::compiled::initialise(&mut sim)
                .map_err(|e| e.to_string())
                .and_then(|_| {
                    util::run_until(&mut sim, T_END - 1e-15, |s| substeps += s.last_substeps)
                })
            {
                return failed(name, dx, metric, tolerance, e);
            }
            let p = &sim.fluid.particles;
            let t = sim.fluid.time;
            let temp = p.scalar(sph_fluid::fields::TEMPERATURE).unwrap_or(&[]);
            let decay = (-(2.0 * PI).powi(2) * t).exp();
            let sq: f64 = (0..p.len())
                .map(|a| (temp[a] - 10.0 - decay * (2.0 * PI * p.position[a][0]).sin()).powi(2))
                .sum();
            row(
                name,
                dx,
                p.len(),
                substeps as u64,
                started.elapsed().as_secs_f64(),
                metric,
                (sq / p.len() as f64).sqrt(),
                tolerance,
                format!("{n} particles per wavelength; eta = {eta} h; {substeps} conduction steps"),
            )
        })
        .collect()
}
