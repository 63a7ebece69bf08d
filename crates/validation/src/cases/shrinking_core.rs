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
    order: false,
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
