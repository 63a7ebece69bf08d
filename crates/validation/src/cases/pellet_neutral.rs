//! A neutrally buoyant pellet at rest in a still bath stays put (docs/references.md,
//! "Model notes"): the pressure forces on its
//! particles sum to the weight of the displaced bath (phase.rs), so the net
//! force is only the bath's residual noise. Drift over 1 s under 0.1 dx.
//!
//! And momentum exchange: in a closed periodic box with no gravity, a
//! moving pellet and the bath trade momentum through antisymmetric pair
//! forces, so bath + pellet momentum is constant to round-off.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// A neutrally buoyant pellet staying put in a still bath.
pub const CASE: Case = Case {
    name: "pellet_neutral_2d",
    order: false,
    full_only: false,
    run,
};

/// Bath plus pellet momentum in a closed periodic box constant to round-off.
pub const CASE_MOMENTUM: Case = Case {
    name: "pellet_momentum_box_2d",
    order: false,
    full_only: false,
    run: run_momentum,
};

const METRIC: &str = "max |X(t) - X(0)| over 1 s / dx";
/// The issue's criterion.
const TOLERANCE: f64 = 0.1;

fn run(_quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let src = util::pellet_tank_2d(
        "pellet_neutral",
        dx,
        0.12,
        0.1,
        // Slag's upper viscosity (docs/references.md: 0.1-0.5 Pa s). The pellet
        // rides the bath's residual sloshing noise: at 0.1 Pa s that noise
        // (bath speeds to 0.03 m/s) carries it 0.36 dx in 1 s.
        (5860.0, 0.5, 15.0),
        5860.0,
        "shape = { kind = \"ball\", radius = 0.0125 }\nposition = [0.06, 0.05]",
        1.0,
        1.3,
    );
    let started = Instant::now();
    let mut sim = match util::composition::<2>(&util::plain_continuity(&src), "pellet_neutral.toml")
    {
        Ok(s) => s,
        Err(e) => return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)],
    };
    if let Err(e) = sim.initialise() {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e.to_string())];
    }
    let Some(b0) = util::pellet_body(&sim, 0) else {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, "no pellet".into())];
    };
    let mut drift: f64 = 0.0;
    let mut spin: f64 = 0.0;
    let mut k = 0u64;
    let r = util::run_until(&mut sim, 1.0, |s| {
        k += 1;
        if k.is_multiple_of(20)
            && let Some(b) = util::pellet_body(s, 0)
        {
            drift = drift.max((b.position - b0.position).norm());
            spin = spin.max(b.orientation.abs());
        }
    });
    if let Err(e) = r {
        return vec![failed(CASE.name, dx, METRIC, TOLERANCE, e)];
    }
    vec![row(
        CASE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        drift / dx,
        TOLERANCE,
        format!(
            "ball D = 10 dx at mid-depth, rho_p = rho_f = 5860, mu 0.5 Pa s; max rotation {spin:.2e} rad; \
             sampled every 20 steps"
        ),
    )]
}

const METRIC_P: &str = "|P(t) - P(0)| / sum m|v| (bath + pellet)";
/// Round-off of the pair sums over 400 steps.
const TOLERANCE_P: f64 = 1e-12;

fn run_momentum(_quick: bool) -> Vec<Row> {
    let dx = 0.005;
    let src = format!(
        r#"name = "pellet_momentum"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [0.2, 0.2]
periodic = [true, true]
[particles]
spacing = {dx}
[time]
end = 1.0
[[material]]
name = "bath"
density = 1000.0
viscosity = 0.05
sound_speed = 10.0
[[material]]
name = "pellet"
density = 2500.0
sound_speed = 10.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [0.2, 0.2]
[[pellet]]
shape = {{ kind = "cuboid", half_extents = [0.02, 0.01] }}
position = [0.1, 0.1]
rotation_deg = 30
velocity = [0.3, -0.1]
angular_velocity = 4.0
material = "pellet"
"#
    );
    let started = Instant::now();
    let mut sim =
        match util::composition::<2>(&util::plain_continuity(&src), "pellet_momentum.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(CASE_MOMENTUM.name, dx, METRIC_P, TOLERANCE_P, e)],
        };
    if let Err(e) = sim.initialise() {
        return vec![failed(
            CASE_MOMENTUM.name,
            dx,
            METRIC_P,
            TOLERANCE_P,
            e.to_string(),
        )];
    }
    let total = |s: &pyro_driver::Scheme<2>| {
        let p = &s.fluid.particles;
        let mut m = nalgebra::Vector2::zeros();
        let mut scale = 0.0;
        for a in 0..p.len() {
            if p.kind[a] == sph_fluid::ParticleKind::Fluid {
                m += p.velocity[a] * p.mass[a];
                scale += p.mass[a] * p.velocity[a].norm();
            }
        }
        let b = util::pellet_body(s, 0).expect("a pellet");
        (m + b.velocity * b.mass, scale + b.mass * b.velocity.norm())
    };
    let (p0, scale) = total(&sim);
    let mut peak_fluid = 0.0f64;
    for _ in 0..400 {
        if let Err(e) = sim.step() {
            return vec![failed(
                CASE_MOMENTUM.name,
                dx,
                METRIC_P,
                TOLERANCE_P,
                e.to_string(),
            )];
        }
        peak_fluid = peak_fluid.max(
            total(&sim).1 - util::pellet_body(&sim, 0).map_or(0.0, |b| b.mass * b.velocity.norm()),
        );
    }
    let (p1, _) = total(&sim);
    vec![row(
        CASE_MOMENTUM.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_P,
        (p1 - p0).norm() / scale,
        TOLERANCE_P,
        format!(
            "periodic box, no gravity; the pellet hands the bath up to {:.2e} kg m/s of |momentum|",
            peak_fluid
        ),
    )]
}
