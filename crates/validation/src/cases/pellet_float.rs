//! Floating and rising pellets (REFERENCE.md, "Pellets").
//!
//! Floating: a rectangle (width 3x its height H, stable flat at these
//! density ratios: metacentric height b^2 / (12 s H) - H (1 - s) / 2 > 0)
//! released at the surface settles with the submerged area fraction
//! s = rho_p / rho_f. The fraction is measured on the sampled volume (N_y
//! rows of height dx) against the free surface far from the pellet, averaged
//! over the last 0.3 s; tolerance dx / H (the criterion).
//!
//! Rising: a light disc (the REFERENCE example, D = 15 mm, rho 2000 in slag
//! rho 2800, mu 0.3 Pa s) released from rest, terminal speed averaged over
//! a window after it has settled, at three resolutions (self-convergence)
//! and against the drag balance of a circular cylinder,
//! (rho_f - rho_p) g pi D^2 / 4 = 1/2 rho_f U^2 D C_D(Re), with White's
//! correlation C_D = 1 + 10 Re^(-2/3) (1 < Re < 2e5), within 25 %.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

pub const CASE_FLOAT: Case = Case {
    name: "pellet_floating_fraction_2d",
    order: false,
    full_only: false,
    run: run_float,
};

pub const CASE_RISE: Case = Case {
    name: "pellet_rise_speed_2d",
    order: true,
    full_only: false,
    run: run_rise,
};

const METRIC_F: &str = "|submerged fraction - rho_p/rho_f|";

fn run_float(_quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let (half_w, half_h) = (0.03, 0.01);
    let rho_f = 5860.0;
    let mut rows = Vec::new();
    for rho_p in [1860.0, 2930.0] {
        let s = rho_p / rho_f;
        let depth = 0.08;
        // Released with its expected draft, so it settles quickly.
        let y0 = depth + half_h - 2.0 * half_h * s;
        let pellet = format!(
            "shape = {{ kind = \"cuboid\", half_extents = [{half_w}, {half_h}] }}\nposition = [0.1, {y0}]"
        );
        let src = util::pellet_tank_2d(
            "pellet_float",
            dx,
            0.2,
            depth,
            (rho_f, 0.2, 12.0),
            rho_p,
            &pellet,
            1.2,
        );
        let tolerance = dx / (2.0 * half_h);
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&src, "pellet_float.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(CASE_FLOAT.name, dx, METRIC_F, tolerance, e)],
        };
        if let Err(e) = sim.initialise() {
            return vec![failed(
                CASE_FLOAT.name,
                dx,
                METRIC_F,
                tolerance,
                e.to_string(),
            )];
        }
        let (mut sum, mut n, mut k) = (0.0, 0usize, 0u64);
        let r = util::run_until(&mut sim, 1.2, |sim| {
            k += 1;
            if sim.fluid.time < 0.9 || !k.is_multiple_of(10) {
                return;
            }
            let p = &sim.fluid.particles;
            // Free surface: the top fluid particle (+ dx/2) in the columns
            // more than 4 dx beside the pellet.
            let Some(b) = util::pellet_body(sim, 0) else {
                return;
            };
            let (mut top, mut bottom, mut rows_lo, mut rows_hi) =
                (f64::NEG_INFINITY, 0.0, f64::INFINITY, f64::NEG_INFINITY);
            for a in 0..p.len() {
                let x = p.position[a];
                match p.kind[a] {
                    sph_fluid::ParticleKind::Fluid
                        if (x[0] - b.position[0]).abs() > half_w + 4.0 * dx =>
                    {
                        top = top.max(x[1]);
                    }
                    sph_fluid::ParticleKind::Rigid => {
                        rows_lo = rows_lo.min(x[1]);
                        rows_hi = rows_hi.max(x[1]);
                    }
                    _ => {}
                }
            }
            let _ = &mut bottom;
            // The sampled volume spans (rows_hi - rows_lo) + dx when flat.
            let height = rows_hi - rows_lo + dx;
            let surface = top + 0.5 * dx;
            let submerged = (surface - (rows_lo - 0.5 * dx)) / height;
            sum += submerged;
            n += 1;
        });
        if let Err(e) = r {
            return vec![failed(CASE_FLOAT.name, dx, METRIC_F, tolerance, e)];
        }
        let fraction = sum / n.max(1) as f64;
        let tilt = util::pellet_body(&sim, 0).map_or(f64::NAN, |b| b.orientation);
        rows.push(row(
            CASE_FLOAT.name,
            dx,
            sim.fluid.particles.len(),
            sim.fluid.step,
            started.elapsed().as_secs_f64(),
            METRIC_F,
            (fraction - s).abs(),
            tolerance,
            format!(
                "rho_p/rho_f = {s:.3}: measured {fraction:.3} (mean of {n} samples, t 0.9-1.2 s); \
                 tilt at the end {tilt:.2e} rad; tolerance dx/H"
            ),
        ));
    }
    rows
}

/// White's cylinder drag, C_D = 1 + 10 Re^(-2/3).
fn white_cd(re: f64) -> f64 {
    1.0 + 10.0 * re.powf(-2.0 / 3.0)
}

/// Terminal speed of a 2D cylinder from the drag balance, by bisection, m/s.
fn cylinder_terminal_speed(d: f64, rho_f: f64, rho_p: f64, mu: f64) -> f64 {
    let weight = (rho_f - rho_p) * 9.81 * std::f64::consts::PI * d * d / 4.0;
    let (mut lo, mut hi) = (1e-6, 10.0);
    for _ in 0..200 {
        let u = 0.5 * (lo + hi);
        let drag = 0.5 * rho_f * u * u * d * white_cd(rho_f * u * d / mu);
        if drag > weight { hi = u } else { lo = u }
    }
    0.5 * (lo + hi)
}

const METRIC_R: &str = "|U - U_White| / U_White";
/// The criterion against the correlation.
const TOLERANCE_R: f64 = 0.25;

fn run_rise(quick: bool) -> Vec<Row> {
    let (d, rho_f, rho_p, mu) = (0.015, 2800.0, 2000.0, 0.3);
    let u_ref = cylinder_terminal_speed(d, rho_f, rho_p, mu);
    let re = rho_f * u_ref * d / mu;
    let per_diameter: &[f64] = if quick {
        &[6.0, 8.0, 12.0]
    } else {
        &[8.0, 12.0, 16.0]
    };
    let (width, depth) = (0.12, 0.2);
    let mut rows = Vec::new();
    let mut speeds = Vec::new();
    for &n in per_diameter {
        let dx = d / n;
        let pellet = format!(
            "shape = {{ kind = \"ball\", radius = {} }}\nposition = [{}, {}]",
            0.5 * d,
            0.5 * width,
            2.0 * d
        );
        // c0 = 14 m/s: 10 sqrt(g depth) = 14, and 70x the rise speed.
        let src = util::pellet_tank_2d(
            "pellet_rise",
            dx,
            width,
            depth,
            (rho_f, mu, 14.0),
            rho_p,
            &pellet,
            0.55,
        );
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&src, "pellet_rise.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(CASE_RISE.name, dx, METRIC_R, TOLERANCE_R, e)],
        };
        if let Err(e) = sim.initialise() {
            return vec![failed(
                CASE_RISE.name,
                dx,
                METRIC_R,
                TOLERANCE_R,
                e.to_string(),
            )];
        }
        let (mut y_start, mut t_start) = (f64::NAN, f64::NAN);
        let mut sway: f64 = 0.0;
        let r = util::run_until(&mut sim, 0.55, |sim| {
            if let Some(b) = util::pellet_body(sim, 0) {
                if sim.fluid.time >= 0.3 && y_start.is_nan() {
                    (y_start, t_start) = (b.position[1], sim.fluid.time);
                }
                sway = sway.max((b.position[0] - 0.5 * width).abs());
            }
        });
        if let Err(e) = r {
            return vec![failed(CASE_RISE.name, dx, METRIC_R, TOLERANCE_R, e)];
        }
        let Some(b) = util::pellet_body(&sim, 0) else {
            continue;
        };
        let u = (b.position[1] - y_start) / (sim.fluid.time - t_start);
        speeds.push(u);
        rows.push(row(
            CASE_RISE.name,
            dx,
            sim.fluid.particles.len(),
            sim.fluid.step,
            started.elapsed().as_secs_f64(),
            METRIC_R,
            (u / u_ref - 1.0).abs(),
            TOLERANCE_R,
            format!(
                "D/dx = {n}: U = {u:.4} m/s over t 0.3-0.55 s (top at y = {:.3} m, bath {depth}); \
                 White: {u_ref:.4} m/s at Re = {re:.1}; tank 8 D wide; max sideways drift {sway:.1e} m",
                b.position[1] + 0.5 * d
            ),
        ));
    }
    if speeds.len() == 3 {
        // Self-convergence: the change between the two finer resolutions is
        // smaller than between the two coarser ones.
        let (c1, c2) = ((speeds[1] - speeds[0]).abs(), (speeds[2] - speeds[1]).abs());
        rows.push(row(
            CASE_RISE.name,
            d / per_diameter[2],
            0,
            0,
            0.0,
            "self-convergence |U3 - U2| / |U2 - U1|",
            c2 / c1.max(1e-300),
            1.0,
            format!(
                "U = {:.4}, {:.4}, {:.4} m/s",
                speeds[0], speeds[1], speeds[2]
            ),
        ));
    }
    rows
}

#[cfg(test)]
mod tests {
    #[test]
    fn white_balance_matches_the_hand_estimate() {
        // The REFERENCE example in 2D: the drag balance solved by hand
        // gives U ~ 0.18 m/s at Re ~ 25.
        let u = super::cylinder_terminal_speed(0.015, 2800.0, 2000.0, 0.3);
        let weight = 800.0 * 9.81 * std::f64::consts::PI * 0.015f64.powi(2) / 4.0;
        let re = 2800.0 * u * 0.015 / 0.3;
        let drag = 0.5 * 2800.0 * u * u * 0.015 * super::white_cd(re);
        assert!((drag / weight - 1.0).abs() < 1e-9);
        assert!(u > 0.1 && u < 0.3, "{u}");
    }
}
