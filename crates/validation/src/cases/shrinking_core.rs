//! The shrinking core under chemical control (docs/references.md,
//! "Pellets"): a disc of radius R holding reactant n (mol/m^3) reacts on its
//! exposed surface at a constant rate r (mol per m^2 per s), so its
//! unreacted core shrinks at dr_c/dt = -r / n and the reacted fraction
//! follows 1 - (1 - X)^(1/2) = t / tau with tau = n R / r (2D; the 3D law
//! has the cube root, Levenspiel, Chemical Reaction Engineering, ch. 25).
//!
//! What it tests: the reacting area of the sampled staircase surface (the
//! colour gradient of the exposed medium, reaction.rs) and the front's
//! progress through spent product. The run is isothermal and without the
//! heat sink (enthalpy 0, bath and pellet at one temperature, the flow off),
//! so the Arrhenius rate is constant. R is the sampled disc's area radius,
//! sqrt(N dx^2 / pi). Rows at R = 10 dx and (full ladder) 20 dx: the
//! largest deviation of 1 - (1 - X)^(1/2) from t / tau over outputs every
//! 0.05 tau while X < 0.9, relative to t / tau, within the issue's 5 %.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::f64::consts::PI;
use std::time::Instant;

/// The isothermal shrinking core against its analytic law.
pub const CASE: Case = Case {
    name: "reaction_shrinking_core_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC: &str = "max |1 - (1 - X)^(1/2) - t/tau| / (t/tau), X < 0.9";
const TOLERANCE: f64 = 0.05;

fn run(quick: bool) -> Vec<Row> {
    let rungs: &[f64] = if quick { &[10.0] } else { &[10.0, 20.0] };
    rungs.iter().map(|&per_radius| core(per_radius)).collect()
}

fn core(per_radius: f64) -> Row {
    let name = CASE.name;
    let radius = 0.01;
    let dx = radius / per_radius;
    let temperature: f64 = 1773.0;
    let (density, activation) = (1.2e4, 166e3);
    // A rate that consumes the disc in tau ~ 1 s.
    let rate = density * radius;
    let pre = rate / (-activation / (8.314_462_618 * temperature)).exp();
    let box_side = 4.0 * radius;
    let c = 0.5 * box_side;
    let t_end = 1.0;
    let dt = 2e-3;
    let src = format!(
        r#"name = "shrinking_core"
dimension = 2
[particles]
spacing = {dx}
[physics]
flow = false
[time]
end = {t_end}
dt_max = {dt}
[heat]
[[material]]
name = "bath"
density = 2800.0
sound_speed = 20.0
conductivity = 1.0
heat_capacity = 1000.0
[[material]]
name = "pellet"
density = 1860.0
sound_speed = 20.0
conductivity = 1.0
heat_capacity = 1000.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [{box_side}, {box_side}]
temperature = {temperature}
[[pellet]]
material = "pellet"
shape = {{ kind = "ball", radius = {radius} }}
position = [{c}, {c}]
temperature = {temperature}
[reaction]
law = "arrhenius"
pre_exponential = {pre}
activation_energy = {activation}
enthalpy = 0.0
gas_yield = 1.0
reactant_density = {density}
"#
    );
    let res = format!("R/dx = {per_radius}");
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&src, "shrinking_core.toml") {
        Ok(s) => s,
        Err(e) => return failed(name, dx, METRIC, TOLERANCE, format!("{res}: {e}")),
    };
    let Some(body) = util::pellet_body(&sim, 0) else {
        return failed(name, dx, METRIC, TOLERANCE, format!("{res}: no pellet"));
    };
    let sampled = (body.offsets.len() as f64 * dx * dx / PI).sqrt();
    let tau = density * sampled / rate;
    let reacted = |s: &pyro_driver::Scheme<2>| {
        s.get::<rigid_pellets::PelletPhase<2>>()
            .and_then(|p| p.reaction.as_ref())
            .map_or(f64::NAN, |r| r.reacted_fraction(0))
    };
    let (mut worst, mut next, mut samples) = (0.0f64, 0.05 * tau, Vec::new());
    let r = util::run_until(&mut sim, t_end, |s| {
        if s.fluid.time + 1e-12 < next {
            return;
        }
        next += 0.05 * tau;
        let x = reacted(s);
        if x.is_nan() || x >= 0.9 {
            return;
        }
        let exact = s.fluid.time / tau;
        let got = 1.0 - (1.0 - x).sqrt();
        worst = worst.max((got - exact).abs() / exact);
        samples.push(format!("{exact:.2}:{got:.3}"));
    });
    if let Err(e) = r {
        return failed(name, dx, METRIC, TOLERANCE, format!("{res}: {e}"));
    }
    row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC,
        if samples.is_empty() {
            f64::INFINITY
        } else {
            worst
        },
        TOLERANCE,
        format!(
            "{res}: r = {rate} mol/(m^2 s), sampled R = {sampled:.5} m, tau = {tau:.4} s; \
             t/tau:1-(1-X)^0.5 {}",
            samples.join(" ")
        ),
    )
}

/// The reacted fraction of a cold pellet heating in a hot bath converges
/// with the spacing.
pub const CASE_CONVERGENCE: Case = Case {
    name: "reaction_interface_convergence_2d",
    order: None,
    full_only: false,
    run: run_convergence,
};

const METRIC_C: &str = "|X(dx) - X(dx/2)| / X(dx/2), reacted fraction";
/// Self-convergence at first order or better: the finer pair's difference
/// at most 0.6 of the coarser pair's (2^-1 = 0.5 plus a margin), and the
/// coarse rung's own difference within 10 %.
const TOLERANCE_C: f64 = 0.10;
const RATIO_C: f64 = 0.6;
const METRIC_SINK: &str =
    "|E(t) - E(0) + dH_r n_reacted| / Q, heat sink (Q: heat conducted into the pellet)";
/// Round-off: ~1000 steps, each moving the conducted heat's share through
/// sums good to ~1e-16 of it (1e-13), with a margin for the more steps and
/// particles of finer rungs (R/dx 20, full ladder, not yet measured). A
/// sink off by a part in 1e6 would miss by ~1e-9.
const TOLERANCE_SINK: f64 = 1e-11;

/// A cold pellet (the paper's: D 20 mm, 1860 kg/m^3, k 19, c_p 1434, at
/// 300 K) in a hot bath (5860, k 53, c_p 241, at 1773 K), the flow off so
/// only conduction and the reaction act: the carbothermic rate with its
/// heat sink. The rate takes the interface temperature between each pellet
/// particle and its bath neighbours; the reacted fraction at 2 s at R/dx =
/// 5, 10, 20 must converge. The box is insulated, so each rung also closes
/// the heat sink's ledger: the heat held falls by the reaction's enthalpy
/// times the moles reacted, to round-off.
fn run_convergence(quick: bool) -> Vec<Row> {
    let name = CASE_CONVERGENCE.name;
    let radius = 0.01;
    let per_radius: &[f64] = if quick {
        &[5.0, 10.0]
    } else {
        &[5.0, 10.0, 20.0]
    };
    let t_end = 2.0;
    let started = Instant::now();
    let mut got = Vec::new();
    let mut sinks = Vec::new();
    for &n in per_radius {
        let dx = radius / n;
        let box_side = 5.0 * radius;
        let c = 0.5 * box_side;
        let src = format!(
            r#"name = "reaction_convergence"
dimension = 2
[particles]
spacing = {dx}
[physics]
flow = false
[time]
end = {t_end}
dt_max = 2e-3
[heat]
[[material]]
name = "bath"
density = 5860.0
sound_speed = 20.0
conductivity = 53.0
heat_capacity = 241.0
[[material]]
name = "pellet"
density = 1860.0
sound_speed = 20.0
conductivity = 19.0
heat_capacity = 1434.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [{box_side}, {box_side}]
temperature = 1773.0
[[pellet]]
material = "pellet"
shape = {{ kind = "ball", radius = {radius} }}
position = [{c}, {c}]
temperature = 300.0
[reaction]
preset = "carbothermic"
"#
        );
        let mut sim = match util::initialised::<2>(&src, "reaction_convergence.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(name, dx, METRIC_C, TOLERANCE_C, e)],
        };
        let (e0, pellet0) = heat_held(&sim);
        if let Err(e) = util::run_until(&mut sim, t_end, |_| {}) {
            return vec![failed(name, dx, METRIC_C, TOLERANCE_C, e)];
        }
        let Some(reaction) = sim
            .get::<rigid_pellets::PelletPhase<2>>()
            .and_then(|p| p.reaction.as_ref())
        else {
            return vec![failed(
                name,
                dx,
                METRIC_C,
                TOLERANCE_C,
                "no reaction".into(),
            )];
        };
        let x = reaction.reacted_fraction(0);
        // The heat sink's ledger: the box is insulated (no walls) and
        // conduction conserves sum rho_th V H pairwise, so the heat held
        // falls by exactly the reaction's enthalpy times the moles reacted.
        let reacted = reaction.initial[0] - reaction.inventory[0].iter().sum::<f64>();
        let sink = reaction.reaction.enthalpy * reacted;
        let (e1, pellet1) = heat_held(&sim);
        // Round-off scales with the heat the sums move, which conduction
        // into the pellet dominates: the pellet's gain plus what it sank.
        let conducted = pellet1 - pellet0 + sink;
        sinks.push(row(
            name,
            dx,
            sim.fluid.particles.len(),
            sim.fluid.step,
            0.0,
            METRIC_SINK,
            ((e1 - e0) + sink).abs() / conducted,
            TOLERANCE_SINK,
            format!(
                "R/dx {n:.0}: heat held {e0:.6e} -> {e1:.6e} J/m, enthalpy x moles reacted \
                 {:.0} J/mol x {reacted:.5e} mol/m = {sink:.6e} J/m (off by {:.1e} of it); \
                 conducted into the pellet {conducted:.4e} J/m",
                reaction.reaction.enthalpy,
                ((e1 - e0) + sink).abs() / sink
            ),
        ));
        got.push((dx, x, sim.fluid.particles.len(), sim.fluid.step));
    }
    let wall = started.elapsed().as_secs_f64();
    let listing: Vec<String> = got
        .iter()
        .map(|(dx, x, _, _)| format!("R/dx {:.0}: X = {x:.5}", radius / dx))
        .collect();
    let mut rows = Vec::new();
    let diffs: Vec<f64> = got
        .windows(2)
        .map(|w| (w[0].1 - w[1].1).abs() / w[1].1)
        .collect();
    for (i, d) in diffs.iter().enumerate() {
        let (dx, _, n, steps) = got[i + 1];
        // The finer pair must shrink at first order or better.
        let (error, tolerance, metric) = if i == 0 {
            (*d, TOLERANCE_C, METRIC_C.to_owned())
        } else {
            (
                d / diffs[i - 1],
                RATIO_C,
                "ratio of successive |X(dx) - X(dx/2)| (first order: 0.5)".to_owned(),
            )
        };
        rows.push(row(
            name,
            dx,
            n,
            steps,
            wall,
            &metric,
            error,
            tolerance,
            format!(
                "cold pellet in a hot bath, flow off, carbothermic rate at the interface temperature, t = {t_end} s; {}",
                listing.join(", ")
            ),
        ));
    }
    rows.extend(sinks);
    rows
}

/// Heat held by every particle and by the pellet's, sum rho_th V H, J (per
/// metre in 2D): the ledger conduction conserves
/// (`sph_fluid::heat::conduction::thermal_mass`).
fn heat_held(sim: &pyro_driver::Scheme<2>) -> (f64, f64) {
    let p = &sim.fluid.particles;
    let Some(h) = p.scalar(sph_fluid::fields::ENTHALPY) else {
        return (f64::NAN, f64::NAN);
    };
    let (materials, dx) = (&sim.fluid.config.materials, sim.fluid.config.spacing);
    let held = |a: usize| sph_fluid::heat::conduction::thermal_mass(p, materials, dx, a) * h[a];
    let all = (0..p.len()).filter(|&a| h[a].is_finite()).map(held).sum();
    let pellet = (0..p.len())
        .filter(|&a| h[a].is_finite() && p.kind[a] == sph_fluid::ParticleKind::Rigid)
        .map(held)
        .sum();
    (all, pellet)
}
