//! The pellets' reaction as a source term, and the plume it drives.
//!
//! - Isothermal first order (docs/references.md "source-term test"): a pellet
//!   whose reactant reacts uniformly at dn/dt = -k n has reacted
//!   X = 1 - exp(-k t), and the gas it has made is n0 X; a quarter of it
//!   dissolves in the bath (`dissolved_fraction`) and the rest is released;
//!   both ledgers close: released = in bath + vented, dissolved = a quarter
//!   of the made; the pellet's mass falls by the mass of all the gas (CO,
//!   28 g/mol) to round-off, and the neutral ball, lighter, rises.
//! - A plume from a fixed source lifts a neutrally buoyant pellet above it
//!   by at least half its diameter within 1 s; with the gas off, the same
//!   pellet moves less than 0.5 dx.

use crate::cases::gas_transport::total;
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use std::time::Instant;

/// Isothermal first-order reaction X = 1 - exp(-k t) and the closed gas ledger.
pub const CASE_FIRST_ORDER: Case = Case {
    name: "reaction_first_order_2d",
    order: None,
    full_only: false,
    run: run_first_order,
};

/// A fixed source's plume lifting a neutrally buoyant pellet.
pub const CASE_PLUME: Case = Case {
    name: "gas_plume_lifts_pellet_2d",
    order: None,
    full_only: false,
    run: run_plume,
};

const METRIC_X: &str = "max over outputs |X - (1 - e^-kt)| / (1 - e^-kt)";
/// The criterion.
const TOLERANCE_X: f64 = 0.01;
const METRIC_GAS: &str = "max(|G - n0 X| / G, |G - N_bath - N_vented| / G), gas";
/// Round-off of the summed sources.
const TOLERANCE_GAS: f64 = 1e-10;
const METRIC_MASS: &str = "|(M0 - M) - M_CO G| / (M_CO G), pellet mass";
const METRIC_DISSOLVED: &str =
    "max(|N_dissolved - f G|, |released - (1 - f) G|, dissolved ledger) / G";
/// The share of the gas made that dissolves.
const DISSOLVED_FRACTION: f64 = 0.25;
/// CO, kg/mol.
const M_GAS: f64 = 0.028;

fn run_first_order(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let k = 2.0;
    // The quick ladder follows the first k t = 1 (X to 63 %), the full one
    // k t = 2 (86 %): the law is the same exponential throughout.
    let t_end = if quick { 0.5 } else { 1.0 };
    let mut src = util::pellet_tank_2d(
        "reaction_first_order",
        dx,
        0.1,
        0.08,
        (5860.0, 0.5, 15.0),
        5860.0,
        "shape = { kind = \"ball\", radius = 0.01 }\nposition = [0.05, 0.04]",
        t_end,
        1.3,
    );
    src = src.replacen(
        "viscosity = 0.5\n",
        "viscosity = 0.5\ngas_diffusivity = 1e-9\n",
        1,
    );
    src.push_str(&format!(
        "[gas]\ntemperature = 1773.0\n[dissolved_gas]\n[reaction]\nlaw = \"first_order\"\nrate_constant = {k}\n\
         reactant_density = 1.2e4\nenthalpy = 0.0\ngas_yield = 1.0\ngas_molar_mass = {M_GAS}\n\
         dissolved_fraction = {DISSOLVED_FRACTION}\n"
    ));
    let started = Instant::now();
    let fail = |why: String| {
        vec![
            failed(
                CASE_FIRST_ORDER.name,
                dx,
                METRIC_X,
                TOLERANCE_X,
                why.clone(),
            ),
            failed(
                "reaction_gas_ledger_2d",
                dx,
                METRIC_GAS,
                TOLERANCE_GAS,
                why.clone(),
            ),
            failed(
                "reaction_mass_loss_2d",
                dx,
                METRIC_MASS,
                TOLERANCE_GAS,
                why.clone(),
            ),
            failed(
                "reaction_dissolved_split_2d",
                dx,
                METRIC_DISSOLVED,
                TOLERANCE_GAS,
                why,
            ),
        ]
    };
    let mut sim = match util::initialised::<2>(&src, "reaction_first_order.toml") {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let (m0, y0) =
        util::pellet_body(&sim, 0).map_or((f64::NAN, f64::NAN), |b| (b.mass, b.position[1]));
    let reaction = |s: &pyro_driver::Scheme<2>| {
        s.get::<rigid_pellets::PelletPhase<2>>()
            .and_then(|p| p.reaction.clone())
    };
    let reacted = |s: &pyro_driver::Scheme<2>| -> (f64, f64) {
        reaction(s).map_or((f64::NAN, f64::NAN), |r| {
            (r.reacted_fraction(0), r.initial[0])
        })
    };
    let mut next = 0.1;
    let mut worst_x: f64 = 0.0;
    let mut samples = Vec::new();
    let r = util::run_until(&mut sim, t_end, |s| {
        if s.fluid.time >= next {
            let exact = 1.0 - (-k * s.fluid.time).exp();
            let got = reacted(s).0;
            samples.push(format!("{:.2}:{got:.4}/{exact:.4}", s.fluid.time));
            worst_x = worst_x.max((got - exact).abs() / exact);
            next += 0.1;
        }
    });
    if let Err(e) = r {
        return fail(e);
    }
    let (x, n0) = reacted(&sim);
    let (m_end, y_end) =
        util::pellet_body(&sim, 0).map_or((f64::NAN, f64::NAN), |b| (b.mass, b.position[1]));
    // All the gas the reaction made, and the released part the gas model took.
    let generated = reaction(&sim).map_or(f64::NAN, |r| r.gas_generated.iter().sum());
    let released = total(&sim, "gas_generated");
    let in_bath = total(&sim, "gas_in_bath");
    let vented = total(&sim, "gas_vented");
    let dissolved = total(&sim, "dissolved_gas [mol]");
    let dissolved_ledger = total(&sim, "dissolved_ledger_error").abs();
    let e_made = (generated - n0 * x).abs() / generated;
    let e_ledger = (released - in_bath - vented).abs() / generated;
    let e_split = [
        (dissolved - DISSOLVED_FRACTION * generated).abs(),
        (released - (1.0 - DISSOLVED_FRACTION) * generated).abs(),
        dissolved_ledger,
    ]
    .into_iter()
    .fold(0.0, f64::max)
        / generated;
    let wall = started.elapsed().as_secs_f64();
    let n = sim.fluid.particles.len();
    vec![
        row(
            CASE_FIRST_ORDER.name,
            dx,
            n,
            sim.fluid.step,
            wall,
            METRIC_X,
            worst_x,
            TOLERANCE_X,
            format!(
                "ball D = 8 dx, neutral, every particle dn/dt = -{k} n (isothermal), outputs every 0.1 s to {t_end} s; \
                 X({t_end} s) = {x:.6} against {:.6}; t:X/exact {}",
                1.0 - (-k * t_end).exp(),
                samples.join(" ")
            ),
        ),
        row(
            "reaction_gas_ledger_2d",
            dx,
            n,
            sim.fluid.step,
            wall,
            METRIC_GAS,
            e_made.max(e_ledger),
            TOLERANCE_GAS,
            format!(
                "generated {generated:.6e} mol/m, n0 X {:.6e}; released {released:.6e}: in bath {in_bath:.4e} + vented {vented:.4e}; \
                 |G - n0 X|/G = {e_made:.1e}, ledger {e_ledger:.1e}",
                n0 * x
            ),
        ),
        row(
            "reaction_dissolved_split_2d",
            dx,
            n,
            sim.fluid.step,
            wall,
            METRIC_DISSOLVED,
            e_split,
            TOLERANCE_GAS,
            format!(
                "f = {DISSOLVED_FRACTION}: dissolved {dissolved:.6e} mol/m against f G = {:.6e}; released {released:.6e} against {:.6e}; \
                 dissolved ledger {dissolved_ledger:.1e} mol/m",
                DISSOLVED_FRACTION * generated,
                (1.0 - DISSOLVED_FRACTION) * generated
            ),
        ),
        row(
            "reaction_mass_loss_2d",
            dx,
            n,
            sim.fluid.step,
            wall,
            METRIC_MASS,
            ((m0 - m_end) - M_GAS * generated).abs() / (M_GAS * generated),
            TOLERANCE_GAS,
            format!(
                "M0 = {m0:.6} kg/m, M = {m_end:.6} ({:.2} % lighter: the neutral ball's centre moved from y = {y0:.5} to {y_end:.5} m)",
                100.0 * (1.0 - m_end / m0)
            ),
        ),
    ]
}

const METRIC_PLUME: &str = "(D/2) / lift with the plume; control: drift / (0.5 dx)";
/// Both ratios must stay under 1: lift >= D/2 with gas, drift < 0.5 dx without.
const TOLERANCE_PLUME: f64 = 1.0;

fn run_plume(quick: bool) -> Vec<Row> {
    let dx = 0.0025;
    let diameter = 0.02;
    // The quick ladder stops at 0.4 s (the lift criterion is the same; the
    // ball had risen 13 mm by 0.3 s, 22 mm by 0.4 s and 44 mm by 0.6 s,
    // measured).
    let t_end = if quick { 0.4 } else { 1.0 };
    let base = util::pellet_tank_2d(
        "gas_plume",
        dx,
        0.2,
        0.12,
        (5860.0, 0.5, 15.0),
        5860.0,
        "shape = { kind = \"ball\", radius = 0.01 }\nposition = [0.1, 0.05]",
        t_end,
        2.0,
    );
    // 0.02 mol/(s m) over a 2 cm strip of the floor, 2.5 cm below the
    // pellet: a plume of ~10-15 % gas.
    let gas = "[gas]\ntemperature = 1773.0\n[[gas_source]]\nlo = [0.09, 0.0]\nhi = [0.11, 0.01]\nrate = 0.02\n";
    let run = |src: &str| -> Result<(f64, usize, u64), String> {
        let mut sim = util::initialised::<2>(src, "gas_plume.toml")?;
        let b0 = util::pellet_body(&sim, 0).ok_or("no pellet")?;
        util::run_until(&mut sim, t_end, |_| {})?;
        let b = util::pellet_body(&sim, 0).ok_or("no pellet")?;
        Ok((
            (b.position - b0.position)[1],
            sim.fluid.particles.len(),
            sim.fluid.step,
        ))
    };
    let started = Instant::now();
    let with_gas = run(&format!("{base}{gas}"));
    // The gas-off control (a neutral pellet stays put: also
    // pellet_neutral_2d's check) runs in the full ladder only.
    let without = if quick { Ok((0.0, 0, 0)) } else { run(&base) };
    match (with_gas, without) {
        (Ok((lift, n, steps)), Ok((drift, _, _))) => {
            let ratio = (0.5 * diameter / lift.max(1e-30)).max(drift.abs() / (0.5 * dx));
            vec![row(
                CASE_PLUME.name,
                dx,
                n,
                steps,
                started.elapsed().as_secs_f64(),
                METRIC_PLUME,
                if lift > 0.0 { ratio } else { f64::INFINITY },
                TOLERANCE_PLUME,
                format!(
                    "neutral ball D = 20 mm (8 dx, h = 2 dx) 25 mm above a 0.02 mol/(s m) source in a 0.12 m slag \
                     bath (5860, 0.5 Pa s): lifted {:.1} mm in {t_end} s (criterion >= 10 mm); gas off: {}",
                    1e3 * lift,
                    if quick {
                        "not run (quick ladder)".to_owned()
                    } else {
                        format!("moved {:.3} dx (criterion < 0.5)", drift / dx)
                    }
                ),
            )]
        }
        (a, b) => {
            let why = format!("{:?} / {:?}", a.err(), b.err());
            vec![failed(
                CASE_PLUME.name,
                dx,
                METRIC_PLUME,
                TOLERANCE_PLUME,
                why,
            )]
        }
    }
}
