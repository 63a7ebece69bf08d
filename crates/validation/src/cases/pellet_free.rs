//! A free pellet with no fluid: the rigid step through the whole driver
//! (placement of its particles each step included). A symmetric top (a
//! cuboid with two equal half-widths, so I1 = I2) spinning about a tilted
//! axis: its centre moves at constant velocity, its angular momentum L is
//! constant, and its symmetry axis precesses about L at the rate |L| / I1
//! (Landau & Lifshitz, Mechanics, section 33).

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use nalgebra::{UnitQuaternion, Vector3};
use rigid_pellets::PelletPhase;
use std::time::Instant;

/// Torque-free precession of a symmetric top with no fluid.
pub const CASE: Case = Case {
    name: "pellet_free_rotation_3d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "symmetry-axis angle error vs |L|/I1 precession (rad)";

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.005;
    let dt = 1e-3;
    let t_end = 2.0;
    let omega = [1.5, 0.0, 4.0];
    let src = format!(
        r#"name = "free_pellet"
dimension = 3
[domain]
lo = [-0.3, -0.3, -0.3]
hi = [0.3, 0.3, 0.3]
[particles]
spacing = {dx}
[time]
end = {t_end}
dt_max = {dt}
[[material]]
name = "pellet"
density = 2000.0
sound_speed = 10.0
[[pellet]]
shape = {{ kind = "cuboid", half_extents = [0.02, 0.02, 0.04] }}
position = [0.0, 0.0, 0.0]
velocity = [0.1, -0.05, 0.02]
angular_velocity = [{}, {}, {}]
material = "pellet"
"#,
        omega[0], omega[1], omega[2]
    );
    let started = Instant::now();
    let mut sim = match util::composition::<3>(&util::plain_continuity(&src), "free_pellet.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC, 0.0, e)],
    };
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(CASE.name, dx, METRIC, 0.0, e.to_string())];
    }
    let state = |sim: &pyro_driver::Scheme<3>| {
        sim.get::<PelletPhase<3>>()
            .map(|p| p.bodies[0].clone())
            .ok_or(())
    };
    let Ok(b0) = state(&sim) else {
        return vec![failed(CASE.name, dx, METRIC, 0.0, "no pellet state".into())];
    };
    // Two particles' distance: the placement keeps the body rigid.
    let pair = |sim: &pyro_driver::Scheme<3>| {
        // By id: storage is re-sorted as the run goes.
        let p = &sim.fluid.particles;
        let at = |id: u64| p.id.iter().position(|&i| i == id).unwrap_or(0);
        (p.position[at(0)] - p.position[at(p.len() as u64 - 1)]).norm()
    };
    let d0 = pair(&sim);
    if let Err(e) = util::run_until(&mut sim, t_end - 0.5 * dt, |_| {}) {
        return vec![failed(CASE.name, dx, METRIC, 0.0, e)];
    }
    let Ok(b) = state(&sim) else {
        return vec![failed(CASE.name, dx, METRIC, 0.0, "no pellet state".into())];
    };
    let t = sim.fluid.time;
    let l0 = b0.angular_momentum;
    let i1 = b0.inertia[(0, 0)];
    let axis0 = b0.orientation * Vector3::z();
    let expect = UnitQuaternion::from_scaled_axis(l0.normalize() * (l0.norm() / i1 * t)) * axis0;
    let axis = b.orientation * Vector3::z();
    let angle = axis.dot(&expect).clamp(-1.0, 1.0).acos();
    let w = b0.angular_velocity().norm();
    // The drift's midpoint rule: global error ~ (w dt)^2 w t.
    let tolerance = (w * dt).powi(2) * w * t;
    let dl = (b.angular_momentum - l0).norm() / l0.norm();
    let dx_err = (b.position - b0.position - b0.velocity * t).norm();
    let rigid = (pair(&sim) - d0).abs();
    let energy = b.kinetic_energy() / b0.kinetic_energy() - 1.0;
    let mut rows = vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        angle,
        tolerance,
        format!(
            "I1 = I2 = {:.4e}, I3 = {:.4e} kg m^2; |w| = {w:.3} rad/s, dt = {dt} s, t = {t:.3} s; \
             tolerance (w dt)^2 w t; kinetic energy drift {energy:.2e}",
            i1,
            b0.inertia[(2, 2)]
        ),
    )];
    // Exactness checks, each to round-off of ~2000 steps.
    for (metric, e, tol) in [
        ("|L(t) - L(0)| / |L(0)|", dl, 1e-12),
        ("|X(t) - X(0) - V t| (m)", dx_err, 1e-12),
        ("change of a particle-pair distance (m)", rigid, 1e-12),
    ] {
        rows.push(row(
            CASE.name,
            dx,
            sim.fluid.particles.len(),
            sim.fluid.step,
            0.0,
            metric,
            e,
            tol,
            "torque- and force-free: exact up to round-off".into(),
        ));
    }
    rows
}
