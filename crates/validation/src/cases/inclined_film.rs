//! A free-surface film flowing down a gently inclined floor (Nusselt's
//! film; docs/references.md, "Channel flows"): the bath is periodic along
//! the floor, gravity leans by sin(alpha) = 0.004 along it, and the film
//! starts from rest. The exact start-up (no-slip floor, stress-free flat
//! top, depth H) is
//!   u(y, t) = (g_x / nu) (H y - y^2 / 2)
//!             - sum_n 2 g_x / (nu H k_n^3) sin(k_n y) exp(-nu k_n^2 t),
//!   k_n = (2n + 1) pi / (2 H),
//! the steady part Nusselt's half parabola with its largest speed,
//! g_x H^2 / (2 nu), at the surface.
//!
//! Why: a bath at rest under gravity is a particle lattice that resists
//! shear with a yield stress of the order of a per cent of the pressure
//! its pair term acts on (p' under the hydrostatic split,
//! sph_fluid::hydrostatic). The film's shear stress, rho g_x (H - y), is
//! 0.004 of the hydrostatic pressure at every depth; with the split's
//! ramp of before 2026-12-25 p' was ~4 theta rho g h plus 2 % of the
//! column, so tau / p' rose from 0.4 % near the surface (where p' is
//! nearly p) to ~2 % at the floor, and the film could shear only where
//! it exceeded the lattice's yield ratio. The
//! closed channel flows run without gravity and cannot see this; the open
//! heated bath (`natural_convection_open_2d`) does, and fails.
//!
//! Units: H = 0.1 m (30 dx), nu = 7.1e-3 m^2/s (spin-up H^2 / nu = 1.4 s),
//! g = 9.81 m/s^2, c0 = 10 sqrt(g H); compared at t = 2 s, where the film
//! is within 3 % of steady, on every fluid particle: the L2 error of u
//! against the exact u at the particle's height, relative to the exact
//! profile's norm. Tolerance 3 %, the channel flows' bound.
//!
//! Rungs: h = 2 dx (Wendland C2) in the quick ladder; the full ladder adds
//! h = 1.3 dx (the cubic spline, the default), which fails. Measured
//! (2026-12-25; the surface speed against the exact 0.0268 m/s): with the
//! ramp of before, h = 2 dx 0.0264 (L2 1.9 %); h = 1.3 dx 0.0088 (L2
//! 61 %: the film's upper two thirds slide as one plug, the rows below in
//! steps; at the plug's lower edge, ~20 dx deep, tau / p' is ~1.5 %).
//! With the 16 h ramp that takes out the whole column below it (the
//! default since): 0.0263 (1.8 %) and 0.0200 (19 %). Temporary builds
//! with g = 71 m/s^2 (sin alpha 0.004), the ramp of before: h = 1.3 dx 44 %
//! of the exact surface speed at the split's default, 94 % with theta = 1
//! and a plain ramp of h / 2 (no margin left in p'), -1 % (a solid) with
//! the split off.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use sph_fluid::ParticleKind;
use std::f64::consts::PI;
use std::time::Instant;

/// The film down the incline against its exact start-up.
pub const CASE: Case = Case {
    name: "inclined_film_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "L2 rel. velocity error of a free-surface film on an incline";
/// The closed channel flows' bound (channel.rs).
const TOLERANCE: f64 = 0.03;

/// Film depth H, m; kinematic viscosity, m^2/s; gravity, m/s^2; the
/// incline's sin(alpha); the time compared, s.
const DEPTH: f64 = 0.1;
const NU: f64 = 7.1e-3;
const G: f64 = 9.81;
const SLOPE: f64 = 0.004;
const T_END: f64 = 2.0;

/// The exact start-up profile at height `y`, m/s (module documentation).
fn exact(y: f64, t: f64) -> f64 {
    let gx = G * SLOPE;
    let mut u = gx / NU * (DEPTH * y - 0.5 * y * y);
    for n in 0..200 {
        let k = (2 * n + 1) as f64 * PI / (2.0 * DEPTH);
        u -= 2.0 * gx / (NU * DEPTH * k.powi(3)) * (k * y).sin() * (-NU * k * k * t).exp();
    }
    u
}

fn run(quick: bool) -> Vec<Row> {
    let ratios: &[f64] = if quick { &[2.0] } else { &[2.0, 1.3] };
    ratios.iter().map(|&r| film(r)).collect()
}

fn film(smoothing_ratio: f64) -> Row {
    let name = CASE.name;
    let dx = DEPTH / 30.0;
    let width = 15.0 * dx;
    let layers = util::wall_thickness(smoothing_ratio, dx);
    let gy = G * (1.0 - SLOPE * SLOPE).sqrt();
    let src = format!(
        r#"name = "incline"
dimension = 2
[domain]
lo = [0.0, {lo}]
hi = [{width}, {hi}]
periodic = [true, false]
[particles]
spacing = {dx}
smoothing_ratio = {smoothing_ratio}
[physics]
gravity = [{gx}, -{gy}]
[time]
end = {T_END}
[[material]]
name = "fluid"
density = 1000.0
viscosity = {mu}
sound_speed = {c0}
[[fluid_block]]
material = "fluid"
lo = [0.0, 0.0]
hi = [{width}, {DEPTH}]
[[wall]]
lo = [0.0, -{layers}]
hi = [{width}, 0.0]
"#,
        lo = -layers - 3.0 * dx,
        hi = 1.6 * DEPTH,
        gx = G * SLOPE,
        mu = NU * 1000.0,
        c0 = 10.0 * (G * DEPTH).sqrt(),
    );
    let res = format!("h = {smoothing_ratio} dx, H/dx = 30");
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "incline.toml") {
        Ok(s) => s,
        Err(e) => return failed(name, dx, METRIC, TOLERANCE, format!("{res}: {e}")),
    };
    if let Err(e) = util::run_until(&mut sim, T_END, |_| {}) {
        return failed(name, dx, METRIC, TOLERANCE, format!("{res}: {e}"));
    }
    let p = &sim.fluid.particles;
    let t = sim.fluid.time;
    let (mut err2, mut norm2) = (0.0, 0.0);
    let (mut top_sum, mut top_n) = (0.0, 0usize);
    for a in (0..p.len()).filter(|&a| p.kind[a] == ParticleKind::Fluid) {
        let y = p.position[a][1];
        let u = p.velocity[a][0];
        let e = exact(y, t);
        err2 += (u - e) * (u - e);
        norm2 += e * e;
        if y > DEPTH - dx {
            top_sum += u;
            top_n += 1;
        }
    }
    let surface = top_sum / top_n.max(1) as f64;
    row(
        name,
        dx,
        p.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        (err2 / norm2).sqrt(),
        TOLERANCE,
        format!(
            "{res}: the top row's mean speed {surface:.4} m/s against {:.4} (exact at the surface, t = {t:.2} s)",
            exact(DEPTH, t)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_up_series_is_at_rest_at_first_and_nusselt_s_film_at_last() {
        let steady = |y: f64| G * SLOPE / NU * (DEPTH * y - 0.5 * y * y);
        for k in 1..=10 {
            let y = DEPTH * k as f64 / 10.0;
            assert!(exact(y, 0.0).abs() < 1e-4 * steady(DEPTH), "y {y}");
            assert!((exact(y, 100.0) - steady(y)).abs() < 1e-12, "y {y}");
        }
        // The slowest mode's decay: at t the surface lags steady by
        // about 32 / pi^3 exp(-nu (pi / 2H)^2 t).
        let lag = 1.0 - exact(DEPTH, T_END) / steady(DEPTH);
        let k0 = PI / (2.0 * DEPTH);
        let predicted = 32.0 / PI.powi(3) * (-NU * k0 * k0 * T_END).exp();
        assert!(
            (lag - predicted).abs() < 0.1 * predicted,
            "{lag} vs {predicted}"
        );
    }
}
