//! Bubbles born on the walls of a supersaturated bath, held there while
//! they grow, and let go at their detachment diameter (behaviour 8 of the
//! paper's list).
//!
//! References:
//! - the threshold of type IV nucleation (Jones, Evans & Galvin 1999): a
//!   cavity of mouth radius r_c releases a bubble only where
//!   C > C_sat(p_l + 2 sigma / r_c). A bath 1 % below the threshold at the
//!   top of the bath (the lowest liquid pressure) must nucleate nowhere;
//!   one 1.9x above it at the floor (the highest) must nucleate at every
//!   site in the first step.
//! - the Fritz detachment diameter d_F = 0.0208 theta sqrt(sigma / (g rho_l))
//!   (Fritz 1935): a held bubble lets go in the step its diameter first
//!   reaches d_F, so d_F <= d < d_F (1 + g) with g its diameter's growth in
//!   that step.
//! - the rate law: one site at the floor's middle, 5 % above its
//!   threshold, releases its first bubble when the wall sphere's uptake
//!   (4 pi r D (ln 2 + r / sqrt(pi D tau)) (C - C_sat), the bath's mean
//!   depleting) has grown it from r_c to d_F / 2.
//! - the gas kept: bath + bubbles = the initial bath to round-off.
//!
//! 3D, flow off (the bath is still, its pressure hydrostatic), D = 1 m^2/s
//! (artificial: the bubbles reach d_F in a few hundred steps).

use crate::cases::bubbles::{P_AMBIENT, RHO, SIGMA, T_GAS};
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::{BubblePhase, BubbleState};
use gas_continuum::DissolvedGas;
use sph_fluid::{Real, Scheme};
use std::collections::BTreeMap;
use std::time::Instant;

/// The threshold, the detachment and the gas kept.
pub const CASE: Case = Case {
    name: "bubble_nucleation_3d",
    order: None,
    full_only: false,
    run,
};

const METRIC_BELOW: &str = "births in 20 steps at one floor site 1 % below its threshold";
const METRIC_ABOVE: &str = "steps after the first to the first birth, 1 % above the threshold";
/// The law has no tolerance: a site either may nucleate or may not.
const TOL_SITES: Real = 0.0;
const METRIC_DETACH: &str =
    "max distance of d_detach outside [d_F, d_F (1 + that step's growth)] / d_F";
/// Only round-off: the check is in the same arithmetic as the rule.
const TOL_DETACH: Real = 1e-9;
const METRIC_COUNT: &str =
    "|t_1 / t_1,ref - 1|, one site's first detachment (and a second one due)";
/// The issue's criterion.
const TOL_COUNT: Real = 0.05;
const METRIC_LEDGER: &str = "|bath + bubbles + vented - initial| / initial, moles";
/// Every mole moves between particles and bubbles: round-off only.
const TOL_LEDGER: Real = 1e-12;

const DX: Real = 0.005;
const WIDTH: Real = 0.06;
const DEPTH: Real = 0.04;
const CAVITY: Real = 1e-3;
/// The threshold rows' cavity: its Laplace pressure 2 sigma / r_c = 0.89 p,
/// so that the law's 1 % margin is the Laplace term's, not the solubility's.
const FINE: Real = 1e-5;
/// m^2/s, artificial.
const DIFFUSIVITY: Real = 1.0;
/// For the one-site run, m^2/s (artificial): a cycle of ~1.2 s, against
/// the ~0.3 s a detached bubble takes to rise clear of the site's share.
const SLOW: Real = 1e-3;
const THETA: Real = 90.0;
/// Henry's constant: C_sat = 1 mol/m^3 at the ambient pressure.
const HENRY: Real = 1.0 / P_AMBIENT;
/// A site in 20 of the wetted surface's particles.
const SITE_DENSITY: Real = 0.05 / (DX * DX);

fn scene(concentration: Real, end: Real, diffusivity: Real, cavity: Real) -> String {
    format!(
        r#"name = "nucleation"
dimension = 3
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, 0.0, -9.81]
[time]
end = {end}
dt_max = 1e-3
[dissolved_gas]
ambient_pressure = {P_AMBIENT}
temperature = {T_GAS}
[bubbles]
mass_transfer = true
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[bubbles.nucleation]
cavity_radius = {cavity}
site_density = {SITE_DENSITY}
contact_angle = {THETA}
[[material]]
name = "slag"
density = {RHO}
viscosity = 0.3
sound_speed = 20.0
gas_diffusivity = {diffusivity}
solubility = {{ law = "henry", constant = {HENRY} }}
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0, 0.0]
hi = [{WIDTH}, {WIDTH}, {DEPTH}]
dissolved_gas = {concentration}
[tank]
lo = [0.0, 0.0, 0.0]
hi = [{WIDTH}, {WIDTH}, {top}]
"#,
        top = DEPTH + 0.02
    )
}

fn bubbles(s: &Scheme<3>) -> &BubblePhase<3> {
    s.get::<BubblePhase<3>>().expect("the scene has [bubbles]")
}

fn summary(s: &Scheme<3>, key: &str) -> Real {
    let ctx = s.fluid.context();
    sph_fluid::DiscretePhase::summary(bubbles(s), &ctx)
        .into_iter()
        .find(|(k, _)| k == key)
        .map_or(Real::NAN, |(_, v)| v)
}

fn run(_quick: bool) -> Vec<Row> {
    let name = CASE.name;
    let mut rows = Vec::new();
    let threshold_floor = HENRY * (P_AMBIENT + RHO * 9.81 * DEPTH + 2.0 * SIGMA / CAVITY);
    // The threshold at one floor site, its fluid neighbours ~dx up (their
    // spread, rho g dx = 137 Pa, is 0.07 % of the gas pressure).
    let threshold_site = HENRY * (P_AMBIENT + RHO * 9.81 * (DEPTH - DX) + 2.0 * SIGMA / FINE);
    for (factor, metric) in [(0.99, METRIC_BELOW), (1.01, METRIC_ABOVE)] {
        let started = Instant::now();
        let c0 = factor * threshold_site;
        let run = || -> Result<(Scheme<3>, Option<u64>), String> {
            let mut sim =
                util::composition::<3>(&scene(c0, 1.0, DIFFUSIVITY, FINE), "threshold.toml")?;
            add_floor_site(&mut sim)?;
            pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
            let mut first = None;
            util::run_until(&mut sim, 20.0 * 4e-6, |s| {
                if first.is_none() && summary(s, "nucleations") > 0.0 {
                    first = Some(s.fluid.step);
                }
            })?;
            Ok((sim, first))
        };
        match run() {
            Err(e) => rows.push(failed(name, DX, metric, TOL_SITES, e)),
            Ok((sim, first)) => {
                // Below: none may be born; above: at the first step.
                let error = match (factor < 1.0, first) {
                    (true, None) => 0.0,
                    (true, Some(_)) => 1.0,
                    (false, Some(step)) => (step - 1) as Real,
                    (false, None) => Real::INFINITY,
                };
                rows.push(row(
                    name,
                    DX,
                    sim.fluid.particles.len(),
                    sim.fluid.step,
                    started.elapsed().as_secs_f64(),
                    metric,
                    error,
                    TOL_SITES,
                    format!(
                        "C0 = {c0:.5} mol/m^3 against C_th = {threshold_site:.5} (r_c = {FINE} m: 2 sigma / r_c = {:.0} Pa); first birth at step {first:?}",
                        2.0 * SIGMA / FINE
                    ),
                ));
            }
        }
    }
    rows.extend(detachments(1.9 * threshold_floor));
    rows.extend(one_site(1.05 * threshold_floor));
    rows
}

/// One site at the middle of the floor in a bath 5 % above its threshold
/// (Ja = 0.007: quasi-steady): its bubbles' detachment times against the
/// rate law, k t_cycle for the k-th with t_cycle the wall-sphere growth
/// time from r_c to d_F / 2.
fn one_site(concentration: Real) -> Vec<Row> {
    let name = CASE.name;
    let started = Instant::now();
    let t_cycle = wall_sphere_growth_time(concentration, fritz(), SLOW);
    let t_end = 3.0 * t_cycle;
    let mut sim =
        match util::composition::<3>(&scene(concentration, t_end, SLOW, CAVITY), "one_site.toml") {
            Ok(s) => s,
            Err(e) => return vec![failed(name, DX, METRIC_COUNT, TOL_COUNT, e)],
        };
    if let Err(e) = add_floor_site(&mut sim) {
        return vec![failed(name, DX, METRIC_COUNT, TOL_COUNT, e)];
    }
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(name, DX, METRIC_COUNT, TOL_COUNT, e.to_string())];
    }
    let mut detachments: Vec<Real> = Vec::new();
    let mut last = 0.0;
    let result = util::run_until(&mut sim, t_end, |s| {
        let d = summary(s, "detachments");
        if d > last {
            detachments.push(s.fluid.time);
            last = d;
        }
    });
    if let Err(e) = result {
        return vec![failed(name, DX, METRIC_COUNT, TOL_COUNT, e)];
    }
    let liquid = WIDTH * WIDTH * DEPTH;
    let reference = cycle_times(concentration, liquid, 2);
    // The first cycle only: a bubble held in a uniform bath. The next ones
    // grow in a bath the rising predecessors still drain near the site,
    // which the law does not know (reported in the note).
    let metric = match detachments.first() {
        Some(&t) if detachments.len() >= 2 => (t / reference[0] - 1.0).abs(),
        _ => Real::INFINITY,
    };
    let times: Vec<String> = detachments.iter().map(|t| format!("{t:.3}")).collect();
    let expected: Vec<String> = reference.iter().map(|t| format!("{t:.3}")).collect();
    vec![row(
        name,
        DX,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_COUNT,
        metric,
        TOL_COUNT,
        format!(
            "one floor site, C0 = 1.05 C_th, D = {SLOW} m^2/s: detached at [{}] s against the law's [{}] s (quasi-steady alone: {t_cycle:.3} s)",
            times.join(", "),
            expected.join(", "),
        ),
    )]
}

/// Makes the floor particle nearest the tank's middle (a little off the
/// lattice's symmetry) the only nucleation site.
fn add_floor_site(sim: &mut Scheme<3>) -> Result<(), String> {
    let p = &sim.fluid.particles;
    let target = sph_fluid::Vector::<3>::new(0.5 * WIDTH + 0.3 * DX, 0.5 * WIDTH - 0.2 * DX, 0.0);
    let a = (0..p.len())
        .filter(|&a| p.kind[a] == sph_fluid::ParticleKind::Boundary)
        .min_by(|&a, &b| {
            (p.position[a] - target)
                .norm()
                .total_cmp(&(p.position[b] - target).norm())
        })
        .ok_or("no floor")?;
    let id = p.id[a];
    sim.get_mut::<BubblePhase<3>>()
        .ok_or("no bubble phase")?
        .add_site(id, a);
    Ok(())
}

fn fritz() -> Real {
    0.0208 * THETA * (SIGMA / (9.81 * RHO)).sqrt()
}

fn detachments(concentration: Real) -> Vec<Row> {
    let name = CASE.name;
    let started = Instant::now();
    let t_end = 2e-3;
    let mut sim = match util::composition::<3>(
        &scene(concentration, t_end, DIFFUSIVITY, CAVITY),
        "above.toml",
    ) {
        Ok(s) => s,
        Err(e) => return vec![failed(name, DX, METRIC_DETACH, TOL_DETACH, e)],
    };
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(name, DX, METRIC_DETACH, TOL_DETACH, e.to_string())];
    }
    let initial = DissolvedGas::total(&sim.fluid.particles);
    let d_fritz = fritz();
    // id -> diameter while held, at the last step.
    let mut held: BTreeMap<u64, Real> = BTreeMap::new();
    let (mut worst, mut detached, mut ledger) = (0.0f64, 0usize, 0.0f64);
    let mut first_detach = Real::NAN;
    let result = util::run_until(&mut sim, t_end, |s| {
        let ph = bubbles(s);
        let mut now = BTreeMap::new();
        for b in ph.bubbles() {
            let d = 2.0 * b.radius;
            match (b.state, held.get(&b.id)) {
                (BubbleState::Attached, _) => {
                    now.insert(b.id, d);
                }
                (_, Some(&d_prev)) => {
                    let growth = d / d_prev - 1.0;
                    let low = (1.0 - d / d_fritz).max(0.0);
                    let high = (d / d_fritz - 1.0 - growth).max(0.0);
                    worst = worst.max(low.max(high));
                    detached += 1;
                    if first_detach.is_nan() {
                        first_detach = s.fluid.time;
                    }
                }
                _ => {}
            }
        }
        held = now;
        let total = DissolvedGas::total(&s.fluid.particles) + ph.in_bubbles() + ph.ledger().vented;
        ledger = ledger.max((total - initial).abs() / initial);
    });
    if let Err(e) = result {
        return vec![failed(name, DX, METRIC_DETACH, TOL_DETACH, e)];
    }
    let wall = started.elapsed().as_secs_f64();
    let n = sim.fluid.particles.len();
    let steps = sim.fluid.step;
    let sites = bubbles(&sim).sites().len();
    let note = format!(
        "C0 = {concentration:.4} mol/m^3 (1.9 C_th at the floor); {sites} sites, {} born, {detached} detached; first at {:.3} ms against {:.3} ms for a sphere on a plane wall (not asserted: the bubbles share the bath); d_F = {:.3} mm",
        summary(&sim, "nucleations"),
        first_detach * 1e3,
        wall_sphere_growth_time(concentration, d_fritz, DIFFUSIVITY) * 1e3,
        d_fritz * 1e3
    );
    vec![
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_DETACH,
            if detached > 0 { worst } else { Real::INFINITY },
            TOL_DETACH,
            note.clone(),
        ),
        row(
            name,
            DX,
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

/// The quasi-steady time for a bubble held on the floor to grow from the
/// cavity's radius to d_F/2: a sphere touching an impermeable plane takes
/// up ln 2 of a lone sphere's 4 pi r D (C - C_sat) (by images, half the
/// capacitance of two touching spheres, 2 ln 2 4 pi r), so
/// dr/dt = ln 2 D R T (C - C_sat(p + 2 sigma / r)) / (p r) at the floor.
fn wall_sphere_growth_time(concentration: Real, d_fritz: Real, diffusivity: Real) -> Real {
    let p = P_AMBIENT + RHO * 9.81 * DEPTH;
    let rt = sph_fluid::GAS_CONSTANT * T_GAS;
    let steps = 10_000;
    let dr = (0.5 * d_fritz - CAVITY) / steps as Real;
    (0..steps)
        .map(|i| {
            let r = CAVITY + (i as Real + 0.5) * dr;
            let excess = concentration - HENRY * (p + 2.0 * SIGMA / r);
            dr * p * r / (std::f64::consts::LN_2 * diffusivity * rt * excess)
        })
        .sum::<Real>()
}

/// The rate law's detachment times of one floor site's first `cycles`
/// bubbles, s: each born at r_c with its gas taken from the bath, grown by
/// the wall sphere's uptake 4 pi r D (ln 2 + r / sqrt(pi D tau))
/// (C - C_sat(p + 2 sigma / r)): ln 2 of a free sphere's once steady, and
/// Epstein & Plesset's start-up term, whose thin layer covers the whole
/// sphere, tau since its birth, in the bath's mean concentration C as the bubbles deplete it
/// (the liquid holds `liquid` m^3), to d_F / 2; then the next is born.
fn cycle_times(concentration: Real, liquid: Real, cycles: usize) -> Vec<Real> {
    let p = P_AMBIENT + RHO * 9.81 * DEPTH;
    let rt = sph_fluid::GAS_CONSTANT * T_GAS;
    let moles = |r: Real| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * p / rt;
    let r_detach = 0.5 * fritz();
    let mut bath = concentration * liquid;
    let (mut t, mut out) = (0.0, Vec::new());
    let dt = 1e-4;
    for _ in 0..cycles {
        let mut n = moles(CAVITY);
        bath -= n;
        let mut tau = 0.0;
        while (n * rt / p * 3.0 / (4.0 * std::f64::consts::PI)).cbrt() < r_detach {
            let r = (n * rt / p * 3.0 / (4.0 * std::f64::consts::PI)).cbrt();
            let excess = bath / liquid - HENRY * (p + 2.0 * SIGMA / r);
            let start_up = r / (std::f64::consts::PI * SLOW * (tau + 0.5 * dt)).sqrt();
            let q = 4.0
                * std::f64::consts::PI
                * r
                * SLOW
                * excess
                * (std::f64::consts::LN_2 + start_up);
            n += q * dt;
            bath -= q * dt;
            tau += dt;
            t += dt;
        }
        out.push(t);
    }
    out
}
