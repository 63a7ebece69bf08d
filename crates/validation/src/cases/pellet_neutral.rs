//! A neutrally buoyant pellet at rest in a still bath stays put (docs/references.md,
//! "Model notes"): the pressure forces on its
//! particles sum to the weight of the displaced bath (phase.rs), so the net
//! force is only the bath's residual noise. Drift over 1 s (0.5 s in 3D
//! and in the quick ladder) under 0.1 dx, at h = 1.3 dx (cubic spline) and at h = 2 dx (Wendland
//! C2): at 1.3 dx the bath's lattice once locked onto the pellet's
//! staircase and pinned pellets, so a pass there alone could be for the
//! wrong reason; at 2 dx there is no lock and the pellet is free to drift.
//! The full ladder adds h = 2 dx with the cubic spline, which fails in 2D:
//! the still bath itself is unstable there (the spline's pairing
//! instability; without the pellet its kinetic energy grows from 3e-6 to
//! 8e-4 J/m between 0.3 and 0.9 s, where the Wendland bath stays near
//! 1e-6). Measured drifts: 2D 0.008, 0.002 and 0.19 dx; 3D over 0.5 s
//! 0.003, 0.008 and 0.009 dx (no pairing yet in that time). At the
//! split's 0.98 default (2026-12-25): 2D 0.0029, 0.0024 and 0.175 dx, 3D
//! 0.0026, 0.0082 and 0.0091 dx.
//!
//! And momentum exchange: in a closed periodic box with no gravity, a
//! moving pellet and the bath trade momentum through antisymmetric pair
//! forces, so bath + pellet momentum is constant to round-off.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use rigid_pellets::{RigidDim, ShapeDim};
use sph_kernels::Space;
use std::time::Instant;

/// A neutrally buoyant pellet staying put in a still bath (2D, both h).
pub const CASE: Case = Case {
    name: "pellet_neutral_2d",
    order: None,
    full_only: false,
    run,
};

/// The same in 3D, both h (full ladder: ~50,000 particles).
pub const CASE_3D: Case = Case {
    name: "pellet_neutral_3d",
    order: None,
    full_only: true,
    run: run_3d,
};

/// Bath plus pellet momentum in a closed periodic box constant to round-off.
pub const CASE_MOMENTUM: Case = Case {
    name: "pellet_momentum_box_2d",
    order: None,
    full_only: false,
    run: run_momentum,
};

const METRIC: &str = "max |X(t) - X(0)| / dx";
/// The issue's criterion.
const TOLERANCE: f64 = 0.1;

/// Slag's upper viscosity (docs/references.md: 0.1-0.5 Pa s). The pellet
/// rides the bath's residual sloshing noise: at 0.1 Pa s that noise (bath
/// speeds to 0.03 m/s) carries it 0.36 dx in 1 s (2D, h = 1.3 dx).
const BATH: (f64, f64, f64) = (5860.0, 0.5, 15.0);

/// (h / dx, kernel) of the rungs. The quick ladder runs the 2D scenes'
/// setting only (h = 2 dx, Wendland C2): at h = 1.3 dx the bath's lock on
/// the pellet's staircase can hold it for the wrong reason, and the 3D
/// scenes' setting (1.3 dx, cubic spline) is the full ladder's 3D case.
const RUNGS: [(f64, &str); 3] = [
    (1.3, "cubic_spline"),
    (2.0, "wendland_c2"),
    (2.0, "cubic_spline"),
];

fn rungs(quick: bool) -> &'static [(f64, &'static str)] {
    if quick { &RUNGS[1..2] } else { &RUNGS }
}

fn run(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    // The quick sentinel over 0.5 s (a 1 % imbalance of buoyancy and
    // weight, at the light disc's drag scaled down, ~5 mm/s, moves the ball
    // ~1 dx in that time, 10x the tolerance); the full ladder over 1 s.
    let t_end = if quick { 0.5 } else { 1.0 };
    rungs(quick)
        .iter()
        .map(|&(ratio, kernel)| {
            let src = util::pellet_tank_2d(
                "pellet_neutral",
                dx,
                0.12,
                0.1,
                BATH,
                BATH.0,
                "shape = { kind = \"ball\", radius = 0.0125 }\nposition = [0.06, 0.05]",
                t_end,
                ratio,
            );
            let src = util::with_kernel(&src, kernel);
            drift::<2>(
                CASE.name,
                &src,
                dx,
                (ratio, kernel),
                t_end,
                "ball D = 10 dx",
            )
        })
        .collect()
}

fn run_3d(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    rungs(quick)
        .iter()
        .map(|&(ratio, kernel)| {
            let src = util::pellet_tank_3d(
                "pellet_neutral_3d",
                dx,
                0.06,
                0.05,
                BATH,
                BATH.0,
                "shape = { kind = \"ball\", radius = 0.01 }\nposition = [0.03, 0.03, 0.025]",
                0.5,
                ratio,
            );
            let src = util::with_kernel(&src, kernel);
            drift::<3>(
                CASE_3D.name,
                &src,
                dx,
                (ratio, kernel),
                0.5,
                "sphere D = 8 dx in a 24 dx box",
            )
        })
        .collect()
}

/// The largest distance the pellet's centre moves from where it started,
/// over `t_end`, sampled every 20 steps.
fn drift<const D: usize>(
    name: &str,
    src: &str,
    dx: f64,
    (ratio, kernel): (f64, &str),
    t_end: f64,
    what: &str,
) -> Row
where
    Space<D>: RigidDim<D> + ShapeDim<D>,
{
    let started = Instant::now();
    let metric = format!("{METRIC}, h = {ratio} dx, {kernel}");
    let metric = metric.as_str();
    let mut sim = match util::initialised::<D>(&util::plain_continuity(src), "pellet_neutral.toml")
    {
        Ok(s) => s,
        Err(e) => return failed(name, dx, metric, TOLERANCE, e),
    };
    let Some(b0) = util::pellet_body(&sim, 0) else {
        return failed(name, dx, metric, TOLERANCE, "no pellet".into());
    };
    let mut drift: f64 = 0.0;
    let mut spin: f64 = 0.0;
    let mut k = 0u64;
    let r = util::run_until(&mut sim, t_end, |s| {
        k += 1;
        if k.is_multiple_of(20)
            && let Some(b) = util::pellet_body(s, 0)
        {
            drift = drift.max((b.position - b0.position).norm());
            spin = spin.max(<Space<D>>::angular_norm(&b.angular_velocity()));
        }
    });
    if let Err(e) = r {
        return failed(name, dx, metric, TOLERANCE, e);
    }
    row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        metric,
        drift / dx,
        TOLERANCE,
        format!(
            "{what} at mid-depth, h = {ratio} dx, rho_p = rho_f = {}, mu {} Pa s, {t_end} s; \
             largest spin {spin:.2e} rad/s; sampled every 20 steps",
            BATH.0, BATH.1
        ),
    )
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
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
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
        if let Err(e) = pyro_driver::compiled::step(&mut sim) {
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
