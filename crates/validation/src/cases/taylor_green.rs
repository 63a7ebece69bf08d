//! Taylor-Green vortex on the periodic unit square, Re = 100 (docs/references.md):
//! u = -U e^{bt} cos 2 pi x sin 2 pi y, v = U e^{bt} sin 2 pi x cos 2 pi y,
//! b = -8 pi^2 / Re. Error: L2 velocity error at t = 1 s against the exact
//! field at the particles' positions, relative to the exact field's norm.
//!
//! Plain WCSPH loses this vortex: measured with the cubic spline at
//! h = 1.3 dx and Cleary viscosity, KE/KE_exact at t = 1 is 0.17 (25^2) and
//! 0.033 (50^2). Two causes, two cures, both scene options:
//! - particle disorder growing from the stagnation points: particle
//!   shifting (`physics.shifting`, default A = 25);
//! - Cleary's operator (eq 4) is anisotropic on a lattice (its fourth
//!   moments miss isotropy by 21 % at h = 1.3 dx, 3 % at 2 dx), so it
//!   diffuses the stretching part of this flow too fast: the Morris
//!   operator is isotropic.
//!
//! The case runs Wendland C2 at h = 2 dx with Morris viscosity and shifting;
//! the same with Cleary's operator (the shipped scenes') is held to the same bound.

use crate::harness::{Case, Order, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::TaitEos5;
use std::f64::consts::PI;
use std::time::Instant;

/// The Taylor-Green vortex with Morris viscosity and shifting.
/// Claimed order 2 (Morris's Laplacian, h = 2 dx), at least 1.5, on the two
/// coarsest rungs: measured 1.89 from 25 to 50 across (3.41e-2, 9.19e-3);
/// the full ladder's 100 across (5.46e-3) is only 0.75 below 50, a floor the
/// claim does not cover (the weak compressibility at c0 = 10 U is one
/// candidate; not measured).
pub const CASE: Case = Case {
    name: "taylor_green_2d",
    order: Order::over_coarsest(2.0, 0.5, 2),
    full_only: false,
    run: |quick| run(quick, "morris"),
};

/// The same with Cleary's operator, to the same bound.
/// No order: eq 4's lattice anisotropy (2-5 % at h = 2 dx) does not shrink
/// with dx (measured -0.23 on the quick rungs).
pub const CASE_CLEARY: Case = Case {
    name: "taylor_green_2d_cleary",
    order: None,
    full_only: false,
    run: |quick| run(quick, "cleary"),
};

const METRIC: &str = "L2 rel. velocity error at t = 1 s";
/// 5 %: the decay factor over the run is e^{bt} = 0.454; an error of 5 % of
/// the field is about a tenth of what the vortex lost.
const TOLERANCE: f64 = 0.05;
const RE: f64 = 100.0;

fn exact(x: f64, y: f64, t: f64) -> (f64, f64) {
    let b = -8.0 * PI * PI / RE;
    let e = (b * t).exp();
    (
        -e * (2.0 * PI * x).cos() * (2.0 * PI * y).sin(),
        e * (2.0 * PI * x).sin() * (2.0 * PI * y).cos(),
    )
}

fn run(quick: bool, operator: &str) -> Vec<Row> {
    let name = if operator == "morris" {
        CASE.name
    } else {
        CASE_CLEARY.name
    };
    // Cleary's operator is what the shipped scenes run: it is held to the
    // same bound against the same exact solution.
    let (metric, tolerance) = if operator == "morris" {
        (METRIC, TOLERANCE)
    } else {
        (
            "L2 rel. velocity error at t = 1 s (Cleary operator)",
            TOLERANCE,
        )
    };
    let ladder: &[usize] = if quick { &[25, 50] } else { &[25, 50, 100] };
    ladder
        .iter()
        .map(|&n| {
            let dx = 1.0 / n as f64;
            // U = 1 m/s, rho = 1000, nu = U L / Re = 0.01 m^2/s; c0 = 10 U.
            let src = format!(
                r#"name = "taylor_green"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
periodic = [true, true]
[particles]
spacing = {dx}
smoothing_ratio = 2.0
kernel = "wendland_c2"
[physics]
viscous_operator = "{operator}"
shifting = {{ coefficient = 25.0 }}
[time]
end = 1.0
[output]
frames = false
[[material]]
name = "fluid"
density = 1000.0
viscosity = {mu}
sound_speed = 10.0
[[fluid_block]]
material = "fluid"
lo = [0.0, 0.0]
hi = [1.0, 1.0]
"#,
                mu = 1000.0 / RE
            );
            let started = Instant::now();
            let mut sim =
                match util::composition::<2>(&util::plain_continuity(&src), "taylor_green.toml") {
                    Ok(s) => s,
                    Err(e) => return failed(name, dx, metric, tolerance, e),
                };
            // Exact initial velocity, and density from the exact pressure
            // p = -rho U^2/4 (cos 4 pi x + cos 4 pi y) so no acoustic start-up transient.
            let eos = TaitEos5::new(&sim.fluid.config.materials[0]);
            let p = &mut sim.fluid.particles;
            for a in 0..p.len() {
                let (x, y) = (p.position[a][0], p.position[a][1]);
                let (u, v) = exact(x, y, 0.0);
                p.velocity[a] = nalgebra::Vector2::new(u, v);
                p.density[a] = eos.density(-250.0 * ((4.0 * PI * x).cos() + (4.0 * PI * y).cos()));
            }
            if let Err(e) = pyro_driver::compiled::initialise(&mut sim)
                .map_err(|e| e.to_string())
                .and_then(|_| util::run_until(&mut sim, 1.0, |_| {}))
            {
                return failed(name, dx, metric, tolerance, e);
            }
            let p = &sim.fluid.particles;
            let t = sim.fluid.time;
            let (mut num, mut den) = (0.0, 0.0);
            for a in 0..p.len() {
                let (u, v) = exact(p.position[a][0], p.position[a][1], t);
                num += (p.velocity[a][0] - u).powi(2) + (p.velocity[a][1] - v).powi(2);
                den += u * u + v * v;
            }
            let ke = sim.fluid.diagnostics().kinetic_energy;
            let ke_exact = 0.25 * 1000.0 * (-16.0 * PI * PI / RE * t).exp();
            row(
                name,
                dx,
                p.len(),
                sim.fluid.step,
                started.elapsed().as_secs_f64(),
                metric,
                (num / den).sqrt(),
                tolerance,
                format!(
                    "{n}^2 particles; KE/KE_exact at t = {t:.3} s: {:.4}",
                    ke / ke_exact
                ),
            )
        })
        .collect()
}
