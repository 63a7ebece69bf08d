//! A light sphere rising in 3D against Schiller and Naumann (full ladder).
//!
//! The 3D paper scenes' light pellet (rho 1860 in a bath of 5860, mu
//! 0.5 Pa s, D = 25 mm): released at rest 1.5 D above the floor of a square
//! tank 6 D wide; its mean speed while the centre rises from 2.5 D to
//! 4.5 D above the floor is compared with the terminal speed of the
//! Schiller-Naumann drag, C_D = 24/Re (1 + 0.15 Re^0.687) (Re < 800), slowed
//! by the wall factor of Di Felice (1996) for a sphere in a tube,
//! U/U_inf = ((1 - l)/(1 - 0.33 l))^a with a = (3.3 + 0.085 Re)/(1 + 0.1 Re)
//! and l = D / D_tube. The square tank enters as the tube of the same
//! cross-section, D_tube = 2 W / sqrt(pi) (the inscribed tube, D_tube = W,
//! would slow the sphere 1.4 % more at this Re). Re ~ 140: a steady,
//! axisymmetric wake (a sphere's wake turns unsteady near Re 210).
//!
//! Three rows at the scenes' h = 1.3 dx, each within 15 % (the issue's
//! criterion): the paper's pellet at D/dx = 8 and at D/dx = 5, the paper
//! scenes' own resolution, whose error their comments quote; and the
//! near-neutral example of the project's reference sheet, a 15 mm pellet of
//! 2000 kg/m^3 in slag (2800, mu 0.3 Pa s), 0.148 m/s unbounded at Re 20.8,
//! at D/dx = 8. (In 2D at h = 1.3 dx, before the hydrostatic split, that
//! pellet rose ~10x too slowly: the bath locked onto its staircase.) These
//! run Cleary's operator, the scenes'; two more run the paper's pellet at
//! D/dx = 8 and 5 with the isotropic one (`cleary_isotropic`). Measured
//! 2026-12-24: Cleary 12.2 % and 16.2 % slow (the second fails), the
//! near-neutral pellet 36.8 % slow (fails); isotropic 8.8 % and 14.7 %
//! with the lattice's 3D matrix, 9.8 % and 13.4 % with each particle's own
//! (1,036 s and 146 s on 2 cores; run before the viscous step's stability
//! bound, which does not bind here: the step is acoustic, ~1e-4 s against
//! a viscous ~1e-2 s). Those were at the hydrostatic split's former
//! default of 0.9; at 0.98 (2026-12-25) the near-neutral pellet was
//! 26.5 % slow (1,007 s), the D/dx = 5 light pellet 16.2 % as before
//! (51 s). With the split's 16 h ramp that takes out the whole column
//! below it (2026-12-25, later) the near-neutral pellet is 6.6 % slow
//! (U = 0.114 against 0.122 m/s; passes; 2,039 s on a shared machine).
//! The other rows with that ramp (2026-12-25, `pyro-validate
//! pellet_rise_speed_3d`, 76 min on the shared 2 cores): Cleary 3.1 % slow
//! at D/dx = 8 (U = 0.4246 against 0.4383 m/s) and 20.6 % at D/dx = 5
//! (0.348; fails, worse than the 16.2 % of before); isotropic 1.5 % and
//! 24.5 % (was 9.8 % and 13.4 %). The tank is 6.5 D deep, so at D/dx = 5
//! the pellet rises 20 to 10 dx below the surface, inside the 16 h
//! (20.8 dx) ramp, where p' keeps up to 0.21 of the ramp's column and the
//! reference curves; at D/dx = 8 it rises 32 to 16 dx below, mostly under
//! the ramp, where p' holds only (1 - theta) of the column.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// A light sphere's rise speed against Schiller-Naumann with a wall factor.
pub const CASE: Case = Case {
    name: "pellet_rise_speed_3d",
    order: None,
    full_only: true,
    run,
};

const METRIC: &str = "|U - U_SN f_w| / (U_SN f_w) (Schiller-Naumann, Di Felice wall factor)";
/// The criterion in 3D.
const TOLERANCE: f64 = 0.15;

/// Schiller-Naumann drag coefficient.
fn schiller_naumann_cd(re: f64) -> f64 {
    24.0 / re * (1.0 + 0.15 * re.powf(0.687))
}

/// Terminal speed of a sphere in an unbounded bath, by bisection, m/s.
fn sphere_terminal_speed(d: f64, rho_f: f64, rho_p: f64, mu: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let weight = (rho_f - rho_p).abs() * 9.81 * pi * d.powi(3) / 6.0;
    let (mut lo, mut hi) = (1e-6, 10.0);
    for _ in 0..200 {
        let u = 0.5 * (lo + hi);
        let drag = 0.5 * rho_f * u * u * pi * d * d / 4.0 * schiller_naumann_cd(rho_f * u * d / mu);
        if drag > weight { hi = u } else { lo = u }
    }
    0.5 * (lo + hi)
}

/// Di Felice's wall factor U / U_inf for a sphere of diameter d in a tube of
/// diameter `tube` at the sphere's Reynolds number `re`.
fn wall_factor(d: f64, tube: f64, re: f64) -> f64 {
    let l = d / tube;
    let a = (3.3 + 0.085 * re) / (1.0 + 0.1 * re);
    ((1.0 - l) / (1.0 - 0.33 * l)).powf(a)
}

/// The wall-corrected terminal speed, m/s, and its Reynolds number: the
/// factor is taken at the bounded speed's own Re (a fixed point).
fn reference_speed(d: f64, width: f64, rho_f: f64, rho_p: f64, mu: f64) -> (f64, f64) {
    let tube = 2.0 * width / std::f64::consts::PI.sqrt();
    let u_inf = sphere_terminal_speed(d, rho_f, rho_p, mu);
    let mut u = u_inf;
    for _ in 0..50 {
        u = u_inf * wall_factor(d, tube, rho_f * u * d / mu);
    }
    (u, rho_f * u * d / mu)
}

/// One rising sphere: what it is, its diameter D (m), the bath's and its
/// density (kg/m^3), the bath's viscosity (Pa s), D/dx and the viscous
/// operator (the scene format's name).
struct Riser {
    what: &'static str,
    d: f64,
    rho_f: f64,
    rho_p: f64,
    mu: f64,
    per_d: f64,
    operator: &'static str,
}

/// The paper's light pellet at D/dx = `per_d` with `operator`.
const fn light(what: &'static str, per_d: f64, operator: &'static str) -> Riser {
    Riser {
        what,
        d: 0.025,
        rho_f: 5860.0,
        rho_p: 1860.0,
        mu: 0.5,
        per_d,
        operator,
    }
}

const RISERS: [Riser; 5] = [
    light("the paper's light pellet", 8.0, "cleary"),
    light(
        "the paper's light pellet at the 3D scenes' resolution",
        5.0,
        "cleary",
    ),
    Riser {
        what: "the reference sheet's near-neutral pellet",
        d: 0.015,
        rho_f: 2800.0,
        rho_p: 2000.0,
        mu: 0.3,
        per_d: 8.0,
        operator: "cleary",
    },
    // The isotropic viscous operator (its torque rows: pellet_torque_2d/3d).
    light("the paper's light pellet", 8.0, "cleary_isotropic"),
    light(
        "the paper's light pellet at the 3D scenes' resolution",
        5.0,
        "cleary_isotropic",
    ),
];

fn run(_quick: bool) -> Vec<Row> {
    RISERS.iter().map(rise).collect()
}

/// Mean speed of one sphere while its centre rises from 2.5 D to 4.5 D
/// above the floor, against the wall-corrected Schiller-Naumann speed.
fn rise(s: &Riser) -> Row {
    let &Riser {
        what,
        d,
        rho_f,
        rho_p,
        mu,
        per_d,
        operator,
    } = s;
    let width = 6.0 * d;
    let (u_ref, re) = reference_speed(d, width, rho_f, rho_p, mu);
    let u_inf = sphere_terminal_speed(d, rho_f, rho_p, mu);
    let dx = d / per_d;
    let depth = 6.5 * d;
    // 10 sqrt(g depth) (the still bath's rule), and at least 20 x the rise.
    let c0 = (10.0 * (9.81 * depth).sqrt()).max(20.0 * u_ref);
    let src = util::pellet_tank_3d(
        "pellet_rise_3d",
        dx,
        width,
        depth,
        (rho_f, mu, c0),
        rho_p,
        &format!(
            "shape = {{ kind = \"ball\", radius = {} }}\nposition = [{}, {}, {}]",
            0.5 * d,
            0.5 * width,
            0.5 * width,
            1.5 * d
        ),
        1.0,
        1.3,
    )
    .replacen(
        "[physics]\n",
        &format!("[physics]\nviscous_operator = \"{operator}\"\n"),
        1,
    );
    let (z_from, z_to) = (2.5 * d, 4.5 * d);
    let started = Instant::now();
    let measured = (|| -> Result<(f64, f64, usize, u64), String> {
        let mut sim = util::initialised::<3>(&src, "pellet_rise_3d.toml")?;
        let (mut from, mut to) = (None, None);
        let mut sway: f64 = 0.0;
        while to.is_none() && sim.fluid.time < 1.0 {
            pyro_driver::compiled::step(&mut sim).map_err(|e| e.to_string())?;
            if let Some(b) = util::pellet_body(&sim, 0) {
                let (z, t) = (b.position[2], sim.fluid.time);
                if z >= z_from && from.is_none() {
                    from = Some((z, t));
                }
                if z >= z_to && to.is_none() {
                    to = Some((z, t));
                }
                let off = (b.position[0] - 0.5 * width).hypot(b.position[1] - 0.5 * width);
                sway = sway.max(off);
            }
        }
        let (Some((z0, t0)), Some((z1, t1))) = (from, to) else {
            return Err(format!(
                "{what}: the sphere did not rise from {z_from} to {z_to} m by 1 s"
            ));
        };
        Ok((
            (z1 - z0) / (t1 - t0),
            sway,
            sim.fluid.particles.len(),
            sim.fluid.step,
        ))
    })();
    match measured {
        Ok((u, sway, n, steps)) => row(
            CASE.name,
            dx,
            n,
            steps,
            started.elapsed().as_secs_f64(),
            METRIC,
            (u / u_ref - 1.0).abs(),
            TOLERANCE,
            format!(
                "{what}, D = {d} m, rho {rho_p} in {rho_f}, mu {mu} Pa s, D/dx = {per_d}, h = 1.3 dx, {operator}, \
                 c0 {c0:.1} m/s: U = {u:.4} m/s while the centre rose {z_from:.4}-{z_to:.4} m; \
                 Schiller-Naumann {u_inf:.4} m/s unbounded, {u_ref:.4} with the wall factor \
                 (tank 6 D wide, Re = {re:.1}); largest sideways drift {sway:.1e} m"
            ),
        ),
        Err(e) => failed(CASE.name, dx, METRIC, TOLERANCE, e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stokes' limit: a tiny, slow sphere settles at (rho_p - rho_f) g D^2 /
    /// (18 mu), and the wall factor tends to Di Felice's creeping-flow form.
    #[test]
    fn stokes_limit_and_the_wall_factor() {
        let (d, mu) = (1e-4, 1.0);
        let u = sphere_terminal_speed(d, 1000.0, 2000.0, mu);
        let stokes = 1000.0 * 9.81 * d * d / (18.0 * mu);
        assert!((u / stokes - 1.0).abs() < 1e-3, "{u} vs {stokes}");
        let f = wall_factor(0.1, 1.0, 0.0);
        assert!((f - (0.9f64 / 0.967).powf(3.3)).abs() < 1e-12);
        assert!(wall_factor(0.1, 1.0, 500.0) > f);
    }
    /// The reference sheet's example: 15 mm, 2000 kg/m^3 in slag (2800,
    /// 0.3 Pa s) rises at 0.148 m/s, Re 20.8.
    #[test]
    fn the_reference_sheets_example() {
        let u = sphere_terminal_speed(0.015, 2800.0, 2000.0, 0.3);
        assert!((u - 0.148).abs() < 5e-4, "{u}");
        assert!((2800.0 * u * 0.015 / 0.3 - 20.8).abs() < 0.1);
    }
}
