//! Floating and rising pellets (docs/references.md, "Pellets").
//!
//! Floating: a rectangle (width 3x its height H, stable flat at these
//! density ratios: metacentric height b^2 / (12 s H) - H (1 - s) / 2 > 0)
//! released at the surface settles with the submerged area fraction
//! s = rho_p / rho_f. The fraction is measured on the sampled volume (N_y
//! rows of height dx) against the free surface far from the pellet, averaged
//! over the last 0.3 s; tolerance dx / H (the criterion).
//!
//! Rising: a light disc (the paper's pellet, D = 20 mm, rho 1860 in a bath
//! of 5860) in a viscous slag (mu 1.5 Pa s, so that Re ~ 26 and the steady
//! wake of a cylinder applies: it sheds from Re ~ 47) released from rest
//! near the floor of a tank 20 D wide (at 10 D the walls slowed it by 7 %,
//! measured at D/dx = 8 and Re ~ 90; the effect at 20 D is not measured
//! and counts against the tolerance), its speed averaged while its centre rises from 0.12 to
//! 0.22 m of a 0.3 m bath (past its acceleration, a few diameters short of
//! the surface), against the drag balance of an unbounded circular cylinder,
//! (rho_f - rho_p) g pi D^2 / 4 = 1/2 rho_f U^2 D C_D(Re), with the steady
//! drag computed by Dennis & Chang (1970), J. Fluid Mech. 42:471 (Table:
//! Re 5, 10, 20, 40 give C_D 4.116, 2.846, 2.045, 1.522; interpolated in
//! log-log), within 10 %. White's correlation 1 + 10 Re^(-2/3), used
//! before, lies 15 % above those values at Re 20. The quick ladder runs
//! one coarse rung (D/dx = 6, h = 2 dx); the full ladder three resolutions
//! (self-convergence) at h = 2 dx and at the default 1.3 dx.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// A floating rectangle's submerged fraction against rho_p / rho_f.
pub const CASE_FLOAT: Case = Case {
    name: "pellet_floating_fraction_2d",
    order: None,
    full_only: false,
    run: run_float,
};

/// A light disc's rise speed against the cylinder's drag balance.
/// No order: the tank's walls leave a bias against the unbounded cylinder;
/// its convergence is the self-convergence row.
pub const CASE_RISE: Case = Case {
    name: "pellet_rise_speed_2d",
    order: None,
    full_only: false,
    run: run_rise,
};

const METRIC_F: &str = "|submerged fraction - rho_p/rho_f|";

fn run_float(quick: bool) -> Vec<Row> {
    // The quick ladder floats the paper's light pellet, averaged over
    // 0.4-0.6 s (it is released at its draft; its error was 3.8e-3 there
    // against 4.7e-4 over 0.9-1.2 s, measured); the full one also a
    // half-density one (the
    // draft is linear in the density ratio), over 0.9-1.2 s.
    let (densities, window): (&[f64], _) = if quick {
        (&[1860.0], (0.4, 0.6))
    } else {
        (&[1860.0, 2930.0], (0.9, 1.2))
    };
    densities
        .iter()
        .flat_map(|&rho_p| floating(CASE_FLOAT.name, rho_p, 0.0125, window))
        .collect()
}

/// A slab 0.06 m wide and 2 `half_h` tall of density `rho_p` floating in
/// a bath of 5860 kg/m^3 (dx = 2.5 mm): its submerged fraction against
/// rho_p / rho_f, within 0.03 once the slab is at least 10 particles tall
/// (the criterion), within dx / (2 half_h) below that (the surface
/// is resolved to about a particle), averaged over the `(from, end)`
/// window of time, s. Rows named `name`.
pub(crate) fn floating(name: &str, rho_p: f64, half_h: f64, (from, end): (f64, f64)) -> Vec<Row> {
    let dx = 0.0025;
    let half_w = 0.03;
    let rho_f = 5860.0;
    let mut rows = Vec::new();
    {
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
            end,
            1.3,
        );
        let tolerance = if 2.0 * half_h >= 10.0 * dx - 1e-12 {
            0.03
        } else {
            dx / (2.0 * half_h)
        };
        let started = Instant::now();
        let mut sim = match util::composition::<2>(&src, "pellet_float.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(name, dx, METRIC_F, tolerance, e)],
        };
        if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
            return vec![failed(name, dx, METRIC_F, tolerance, e.to_string())];
        }
        let (mut sum, mut n, mut k) = (0.0, 0usize, 0u64);
        let r = util::run_until(&mut sim, end, |sim| {
            k += 1;
            if sim.fluid.time < from || !k.is_multiple_of(10) {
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
            return vec![failed(name, dx, METRIC_F, tolerance, e)];
        }
        let fraction = sum / n.max(1) as f64;
        let tilt = util::pellet_body(&sim, 0).map_or(f64::NAN, |b| b.orientation);
        rows.push(row(
            name,
            dx,
            sim.fluid.particles.len(),
            sim.fluid.step,
            started.elapsed().as_secs_f64(),
            METRIC_F,
            (fraction - s).abs(),
            tolerance,
            format!(
                "rho_p/rho_f = {s:.3}: measured {fraction:.3} (mean of {n} samples, t {from}-{end} s); \
                 tilt at the end {tilt:.2e} rad; H = {:.0} dx",
                2.0 * half_h / dx
            ),
        ));
    }
    rows
}

/// Steady drag of a circular cylinder, Dennis & Chang (1970), Re 5-40,
/// log-log interpolation between their values (extrapolated outside).
fn dennis_chang_cd(re: f64) -> f64 {
    const TABLE: [(f64, f64); 4] = [(5.0, 4.116), (10.0, 2.846), (20.0, 2.045), (40.0, 1.522)];
    let k = TABLE
        .windows(2)
        .position(|w| re <= w[1].0)
        .unwrap_or(TABLE.len() - 2);
    let ((r0, c0), (r1, c1)) = (TABLE[k], TABLE[k + 1]);
    let slope = (c1 / c0).ln() / (r1 / r0).ln();
    c0 * (re / r0).powf(slope)
}

/// Terminal speed of a 2D cylinder from the drag balance, by bisection, m/s.
fn cylinder_terminal_speed(d: f64, rho_f: f64, rho_p: f64, mu: f64) -> f64 {
    let weight = (rho_f - rho_p) * 9.81 * std::f64::consts::PI * d * d / 4.0;
    let (mut lo, mut hi) = (1e-6, 10.0);
    for _ in 0..200 {
        let u = 0.5 * (lo + hi);
        let drag = 0.5 * rho_f * u * u * d * dennis_chang_cd(rho_f * u * d / mu);
        if drag > weight { hi = u } else { lo = u }
    }
    0.5 * (lo + hi)
}

const METRIC_R: &str = "|U - U_DC| / U_DC (Dennis & Chang cylinder drag)";
/// h/dx of the quick rung. At the default 1.3 the bath locked onto the
/// staircase of the sampled surface before the hydrostatic split (the
/// crystal stiffness of a deep bath, sph_fluid::hydrostatic): the disc rose
/// at 0.19 m/s instead of 0.37 (D/dx = 8, mu 0.5, measured).
const SMOOTHING: f64 = 2.0;
/// The criterion against the steady drag.
const TOLERANCE_R: f64 = 0.10;

/// One rising-disc run: mean speed while the centre crosses y in
/// [y_from, y_to], m/s, and the row's note.
#[allow(clippy::too_many_arguments)]
fn rise(
    d: f64,
    per_diameter: f64,
    (rho_f, rho_p, mu, c0): (f64, f64, f64, f64),
    (width, depth): (f64, f64),
    (y_from, y_to): (f64, f64),
    t_end: f64,
    smoothing_ratio: f64,
) -> Result<(f64, Row), String> {
    let dx = d / per_diameter;
    let pellet = format!(
        "shape = {{ kind = \"ball\", radius = {} }}\nposition = [{}, {}]",
        0.5 * d,
        0.5 * width,
        2.0 * d
    );
    let src = util::pellet_tank_2d(
        "pellet_rise",
        dx,
        width,
        depth,
        (rho_f, mu, c0),
        rho_p,
        &pellet,
        t_end,
        smoothing_ratio,
    );
    let started = Instant::now();
    let mut sim = util::composition::<2>(&src, "pellet_rise.toml")?;
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    // (y, t) where the centre first passed y_from and y_to.
    let mut from: Option<(f64, f64)> = None;
    let mut to: Option<(f64, f64)> = None;
    let mut sway: f64 = 0.0;
    // Until the centre has passed y_to (the pellet then breaks the surface,
    // whose splash is no business of this case) or t_end.
    while to.is_none() && sim.fluid.time < t_end {
        pyro_driver::compiled::step(&mut sim).map_err(|e| e.to_string())?;
        if let Some(b) = util::pellet_body(&sim, 0) {
            let (y, t) = (b.position[1], sim.fluid.time);
            if y >= y_from && from.is_none() {
                from = Some((y, t));
            }
            if y >= y_to && to.is_none() {
                to = Some((y, t));
            }
            sway = sway.max((b.position[0] - 0.5 * width).abs());
        }
    }
    let (Some((y0, t0)), Some((y1, t1))) = (from, to) else {
        let y = util::pellet_body(&sim, 0).map_or(f64::NAN, |b| b.position[1]);
        return Err(format!(
            "the pellet did not cross y = {y_from}..{y_to} m by t = {t_end} s (at y = {y:.4} m)"
        ));
    };
    let u = (y1 - y0) / (t1 - t0);
    let r = row(
        CASE_RISE.name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_R,
        f64::NAN,
        TOLERANCE_R,
        format!(
            "D/dx = {per_diameter}: U = {u:.4} m/s while the centre rose {y_from}-{y_to} m (t {t0:.3}-{t1:.3} s); \
             rho_p/rho_f = {rho_p}/{rho_f}, mu {mu} Pa s, h = {smoothing_ratio} dx, tank {:.0} D wide, bath {depth} m; \
             max sideways drift {sway:.1e} m",
            width / d
        ),
    );
    Ok((u, r))
}

fn run_rise(quick: bool) -> Vec<Row> {
    // The paper's light pellet (Table 1: rho 1860 in a bath of 5860) in a
    // viscous slag: Re ~ 26, a steady wake.
    let (d, rho_f, rho_p, mu) = (0.02, 5860.0, 1860.0, 1.5);
    let u_ref = cylinder_terminal_speed(d, rho_f, rho_p, mu);
    let re = rho_f * u_ref * d / mu;
    // The quick ladder keeps one sentinel rung (~30 s); the ladder and its
    // self-convergence are the full ladder's (~6 min of the quick one before).
    let per_diameter: &[f64] = if quick { &[6.0] } else { &[8.0, 12.0, 16.0] };
    let smoothings: &[f64] = if quick {
        &[SMOOTHING]
    } else {
        &[SMOOTHING, 1.3]
    };
    let mut rows = Vec::new();
    for &smoothing in smoothings {
        rows.extend(rise_ladder(
            d,
            (rho_f, rho_p, mu),
            per_diameter,
            smoothing,
            (u_ref, re),
            quick,
        ));
    }
    rows
}

/// The rungs of one h/dx and, with three, their self-convergence row.
fn rise_ladder(
    d: f64,
    (rho_f, rho_p, mu): (f64, f64, f64),
    per_diameter: &[f64],
    smoothing: f64,
    (u_ref, re): (f64, f64),
    quick: bool,
) -> Vec<Row> {
    let mut rows = Vec::new();
    let mut speeds = Vec::new();
    // The quick sentinel runs a smaller tank (15 D wide, 0.25 m deep, the
    // speed over 0.12-0.18 m, the top still 3.5 D below the surface);
    // c0 = 10 sqrt(g depth) and ~50x the rise speed. Its error at D/dx 6,
    // h = 2 dx: 6.3 % (25 s) against 4.2 % in the 20 D tank (52 s).
    let (tank, window, c0) = if quick {
        ((0.3, 0.25), (0.12, 0.18), 16.0)
    } else {
        ((0.4, 0.3), (0.12, 0.22), 18.0)
    };
    for &n in per_diameter {
        match rise(d, n, (rho_f, rho_p, mu, c0), tank, window, 0.9, smoothing) {
            Ok((u, mut r)) => {
                r.error = (u / u_ref - 1.0).abs();
                r.passed = r.error <= TOLERANCE_R;
                r.note = format!("{}; Dennis & Chang: {u_ref:.4} m/s at Re = {re:.1}", r.note);
                speeds.push(u);
                rows.push(r);
            }
            Err(e) => rows.push(failed(CASE_RISE.name, d / n, METRIC_R, TOLERANCE_R, e)),
        }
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
    fn dennis_chang_table_is_reproduced_and_interpolated_monotonically() {
        assert!((super::dennis_chang_cd(20.0) - 2.045).abs() < 1e-12);
        assert!((super::dennis_chang_cd(10.0) - 2.846).abs() < 1e-12);
        let mid = super::dennis_chang_cd(28.0);
        assert!(mid < 2.045 && mid > 1.522, "{mid}");
    }

    #[test]
    fn drag_balance_matches_the_hand_estimate() {
        // The paper's light pellet at mu 1.5: by hand U ~ 0.34 m/s at Re ~ 26
        // (C_D ~ 1.81).
        let u = super::cylinder_terminal_speed(0.02, 5860.0, 1860.0, 1.5);
        let weight = 4000.0 * 9.81 * std::f64::consts::PI * 0.02f64.powi(2) / 4.0;
        let re = 5860.0 * u * 0.02 / 1.5;
        let drag = 0.5 * 5860.0 * u * u * 0.02 * super::dennis_chang_cd(re);
        assert!((drag / weight - 1.0).abs() < 1e-9);
        assert!(u > 0.31 && u < 0.37, "{u}");
        assert!(re > 20.0 && re < 40.0, "{re}");
    }
}
