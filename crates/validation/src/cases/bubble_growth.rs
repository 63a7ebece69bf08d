//! A bubble held still in a supersaturated bath grows by diffusion
//! (behaviour 7 of the paper's list).
//!
//! Reference: the quasi-steady diffusion-limited uptake of a sphere of
//! radius r (Epstein & Plesset 1950, their steady term; Sh = 2 at rest):
//! q = 4 pi r D (C_inf - C_sat(p + 2 sigma / r)). The bath is a periodic
//! cube of side L, one bubble in each cell; the far-field concentration of
//! a periodic array of sinks q, relative to the bath's mean C_mean, is
//! C_inf = C_mean + xi q / (4 pi D L) with xi = 2.837297 (the simple cubic
//! lattice's constant of the periodic Green's function: Hasimoto 1959), so
//!
//!   q_ref = 4 pi r D (C_mean - C_sat) / (1 - xi r / L),
//!
//! with C_mean the bath's moles over its liquid volume, as it depletes.
//! Quasi-steady needs the bubble to change slowly against diffusion over
//! its share (Ja = (C - C_sat) R T / p = 0.002 << (r / l)^2 ~ 0.06) and the
//! start's transient to have died (the slowest mode of the cell, time
//! L^2 / (4 pi^2 D)): the window is t in [0.1, 0.3] L^2 / D, after four
//! of those times.
//!
//! The same bubble in an undersaturated bath (C0 = 0.046 against 0.05)
//! dissolves by the same law, with the sign reversed.
//!
//! The resolved bath is depleted around the bubble by its own uptake;
//! the model takes that back (growth.rs, "the undisturbed
//! concentration"). Without it the uptake is low by about r / l ~ 25 %
//! at the start. D = 1 m^2/s is artificial, as in the diffusion case: the
//! run sees only sqrt(D t) / dx.

use crate::cases::bubbles::{P_AMBIENT, SIGMA, T_GAS};
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::BubblePhase;
use gas_continuum::DissolvedGas;
use sph_fluid::{ParticleKind, Real, Vector};
use std::f64::consts::PI;
use std::time::Instant;

/// The held bubble's uptake against the quasi-steady law.
pub const CASE: Case = Case {
    name: "bubble_growth_3d",
    order: None,
    full_only: false,
    run,
};

const METRIC_RATE: &str = "max |q / q_ref - 1| over t in [0.1, 0.3] L^2/D (quasi-steady uptake)";
const METRIC_RATE_OUT: &str =
    "max |q / q_ref - 1| over t in [0.1, 0.3] L^2/D, dissolving (C0 < C_sat)";
const METRIC_RADIUS: &str = "|r(t_end) / r_ref(t_end) - 1|, the law's ODE from t = 0.1 L^2/D";
const METRIC_RADIUS_OUT: &str =
    "|r(t_end) / r_ref(t_end) - 1|, the law's ODE from t = 0.1 L^2/D, dissolving";
/// A rate error e moves the radius over the window by about e / 6 (the
/// window grows r by ~30 %, and r ~ n^(1/3)): 0.5 % fails a rate ~3 % off
/// all through the window. (The issue asks 2 %, which only a rate ~12 %
/// off would fail.) Measured 0.35 %, 0.32 % dissolving.
const TOL_RADIUS: Real = 0.005;
/// The share's depletion is taken back with the continuous kernel's
/// self-potential, while the particles resolve it with the SPH Laplacian
/// at 2-5 dx: that difference, and what is left of the transient (under
/// 1 %), are what remains. 4 % fails a model without the correction
/// (~ -20 % in the window) and one whose correction is a third off.
const TOL_RATE: Real = 0.04;
const METRIC_LEDGER: &str = "|bath + bubble - initial| / initial, moles";
/// Every mole moves between a particle and the bubble: round-off only,
/// that of summing the particles' moles (N eps = 7e-12 at 64,000). A
/// leak from a cap or a dissolved bubble would be of the step's uptake,
/// ~1e-3 of the bubble's gas.
const TOL_LEDGER: Real = 1e-10;

const L: Real = 0.1;
const D: Real = 1.0;
const R0: Real = 0.003;
/// The bath's initial concentration, growing and dissolving, and the
/// saturation at the ambient pressure, mol/m^3.
const C0: Real = 0.064;
const C0_OUT: Real = 0.046;
const C_SAT: Real = 0.05;
/// The periodic Green's function's constant of the simple cubic lattice.
const XI: Real = 2.837297;

fn scene(dx: Real, c0: Real) -> String {
    format!(
        r#"name = "bubble_growth"
dimension = 3
[domain]
lo = [0.0, 0.0, 0.0]
hi = [{L}, {L}, {L}]
periodic = [true, true, true]
[particles]
spacing = {dx}
[physics]
flow = false
gravity = [0.0, 0.0, 0.0]
[time]
end = 1.0
dt_max = 1e-4
[dissolved_gas]
ambient_pressure = {P_AMBIENT}
temperature = {T_GAS}
[bubbles]
mass_transfer = true
two_way = false
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[[material]]
name = "slag"
density = 2800.0
viscosity = 0.3
sound_speed = 20.0
gas_diffusivity = {D}
solubility = {{ law = "henry", constant = {k} }}
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0, 0.0]
hi = [{L}, {L}, {L}]
dissolved_gas = {c0}
"#,
        k = C_SAT / P_AMBIENT
    )
}

fn run(quick: bool) -> Vec<Row> {
    let ladder: &[Real] = if quick { &[0.005] } else { &[0.005, 0.0025] };
    let mut rows: Vec<Row> = ladder.iter().flat_map(|&dx| at(dx, C0)).collect();
    rows.extend(at(ladder[0], C0_OUT));
    rows
}

fn at(dx: Real, c0: Real) -> Vec<Row> {
    let name = CASE.name;
    let started = Instant::now();
    let growing = c0 > C_SAT;
    let (metric_rate, metric_radius) = if growing {
        (METRIC_RATE, METRIC_RADIUS)
    } else {
        (METRIC_RATE_OUT, METRIC_RADIUS_OUT)
    };
    let mut sim = match util::composition::<3>(&scene(dx, c0), "bubble_growth.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(name, dx, metric_rate, TOL_RATE, e)],
    };
    // Off the lattice's symmetry points, as a bubble would be.
    let centre = Vector::<3>::new(0.513 * L, 0.487 * L, 0.502 * L);
    let Some(phase) = sim.get_mut::<BubblePhase<3>>() else {
        return vec![failed(
            name,
            dx,
            metric_rate,
            TOL_RATE,
            "no bubble phase".into(),
        )];
    };
    phase.add_bubble(centre, Vector::<3>::zeros(), R0, T_GAS, P_AMBIENT, true);
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(name, dx, metric_rate, TOL_RATE, e.to_string())];
    }
    let p = &sim.fluid.particles;
    let liquid: Real = (0..p.len())
        .filter(|&a| p.kind[a] == ParticleKind::Fluid)
        .map(|a| p.mass[a] / p.density[a])
        .sum();
    let in_bubble = |s: &sph_fluid::Scheme<3>| {
        s.get::<BubblePhase<3>>()
            .and_then(|b| b.bubbles().first().map(|b| (b.moles, b.radius, b.pressure)))
    };
    let total0 = DissolvedGas::total(p) + in_bubble(&sim).map_or(0.0, |b| b.0);
    // (t, moles, radius, pressure, bath moles) each step.
    let mut history: Vec<(Real, Real, Real, Real, Real)> = Vec::new();
    let mut ledger = 0.0f64;
    let t_end = 0.3 * L * L / D;
    let result = util::run_until(&mut sim, t_end, |s| {
        let bath = DissolvedGas::total(&s.fluid.particles);
        if let Some((n, r, pr)) = in_bubble(s) {
            history.push((s.fluid.time, n, r, pr, bath));
            ledger = ledger.max((bath + n - total0).abs() / total0);
        }
    });
    if let Err(e) = result {
        return vec![failed(name, dx, metric_rate, TOL_RATE, e)];
    }
    let wall = started.elapsed().as_secs_f64();
    let steps = history.len() as u64;
    let n = sim.fluid.particles.len();
    // q by central differences over +-5 steps, against q_ref at the middle.
    let (mut worst, mut count, mut first, mut last) = (0.0f64, 0, Real::NAN, Real::NAN);
    for i in 5..history.len().saturating_sub(5) {
        let (t, _, r, pr, bath) = history[i];
        if t < 0.1 * L * L / D {
            continue;
        }
        let q = (history[i + 5].1 - history[i - 5].1) / (history[i + 5].0 - history[i - 5].0);
        let saturation = C_SAT / P_AMBIENT * (pr + 2.0 * SIGMA / r);
        let q_ref = 4.0 * PI * r * D * (bath / liquid - saturation) / (1.0 - XI * r / L);
        let e = q / q_ref - 1.0;
        if first.is_nan() {
            first = e;
        }
        last = e;
        worst = worst.max(e.abs());
        count += 1;
    }
    let metric = if count > 0 { worst } else { Real::INFINITY };
    let r_end = history.last().map_or(Real::NAN, |h| h.2);
    let radius_error = match history.iter().find(|h| h.0 >= 0.1 * L * L / D) {
        Some(&(t1, n1, r1, pr, bath1)) => {
            let r_ref = reference_radius(
                t1,
                n1,
                r1,
                pr,
                bath1,
                liquid,
                history.last().map_or(t1, |h| h.0),
            );
            (r_end / r_ref - 1.0).abs()
        }
        None => Real::INFINITY,
    };
    let note = format!(
        "{steps} steps; r {:.2} -> {:.2} mm, q / q_ref - 1 from {first:+.4} to {last:+.4}; D = {D} m^2/s (artificial)",
        R0 * 1e3,
        r_end * 1e3
    );
    vec![
        row(
            name,
            dx,
            n,
            steps,
            wall,
            metric_rate,
            metric,
            TOL_RATE,
            note.clone(),
        ),
        row(
            name,
            dx,
            n,
            steps,
            wall,
            metric_radius,
            radius_error,
            TOL_RADIUS,
            note.clone(),
        ),
        row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_LEDGER,
            ledger,
            TOL_LEDGER,
            note,
        ),
    ]
}

/// The radius at `t_end` by the quasi-steady law's ODE (RK4, 2,000
/// steps) from the run's state at t1: moles n1 at radius r1 and liquid
/// pressure `pressure`, the bath holding `bath1` in `liquid` m^3; the gas
/// at the liquid's pressure fixes the radius, as in the model.
fn reference_radius(
    t1: Real,
    n1: Real,
    r1: Real,
    pressure: Real,
    bath1: Real,
    liquid: Real,
    t_end: Real,
) -> Real {
    let radius = |n: Real| r1 * (n / n1).cbrt();
    let rate = |n: Real| {
        let r = radius(n);
        let bath = bath1 - (n - n1);
        let saturation = C_SAT / P_AMBIENT * (pressure + 2.0 * SIGMA / r);
        4.0 * PI * r * D * (bath / liquid - saturation) / (1.0 - XI * r / L)
    };
    let steps = 2000;
    let h = (t_end - t1) / steps as Real;
    let mut n = n1;
    for _ in 0..steps {
        let k1 = rate(n);
        let k2 = rate(n + 0.5 * h * k1);
        let k3 = rate(n + 0.5 * h * k2);
        let k4 = rate(n + h * k3);
        n += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    radius(n)
}
