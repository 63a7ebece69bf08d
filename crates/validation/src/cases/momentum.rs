//! Momentum conservation: in a closed, periodic, force-free box the pair
//! forces of eq 4 are antisymmetric, so total momentum is constant to round-off.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// Total momentum of a periodic, force-free box constant to round-off.
pub const CASE: Case = Case {
    name: "momentum_periodic_box",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "|P(t) - P(0)| / sum m|v|";
/// Round-off of ~1e4 pair sums per particle per step over 500 steps.
const TOLERANCE: f64 = 1e-12;

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.025;
    let src = format!(
        r#"name = "momentum"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
periodic = [true, true]
[particles]
spacing = {dx}
resort_interval = 10
[time]
end = 1.0
[[material]]
name = "water"
density = 1000.0
viscosity = 1.0
sound_speed = 20.0
[[fluid_block]]
material = "water"
lo = [0.0, 0.0]
hi = [1.0, 1.0]
"#
    );
    let started = Instant::now();
    let mut sim = match util::composition::<2>(&util::plain_continuity(&src), "momentum.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)],
    };
    // Deterministic pseudo-random velocities (|v| <= 1 m/s) and density noise.
    let p = &mut sim.fluid.particles;
    for a in 0..p.len() {
        let s = ((a as f64 + 1.0) * 12.9898).sin() * 43758.5453;
        let t = ((a as f64 + 1.0) * 78.233).sin() * 12345.678;
        p.velocity[a] = nalgebra::Vector2::new(s.fract(), t.fract());
        p.density[a] *= 1.0 + 0.01 * (3.0 * s).fract();
    }
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
    }
    let p0 = sim.fluid.diagnostics().momentum;
    let scale: f64 = (0..sim.fluid.particles.len())
        .map(|a| sim.fluid.particles.mass[a] * sim.fluid.particles.velocity[a].norm())
        .sum();
    for _ in 0..500 {
        if let Err(e) = pyro_driver::compiled::step(&mut sim) {
            return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
        }
    }
    let p1 = sim.fluid.diagnostics().momentum;
    let error = (p1 - p0).norm() / scale;
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        error,
        TOLERANCE,
        format!(
            "P(0) = ({:.3e}, {:.3e}), P(end) = ({:.3e}, {:.3e}) kg m/s",
            p0[0], p0[1], p1[0], p1[1]
        ),
    )]
}
