//! Discrete bubbles (`bubbles-dem`): each case builds a bath from a scene
//! and adds the bubble phase to its scheme.
//!
//! - Terminal rise of a single bubble in a still slag bath (one-way, the
//!   bath's flow off): against the Tomiyama terminal speed of the
//!   reference data (d = 10 mm in slag rho 2800, mu 0.3, sigma 0.45:
//!   0.228 m/s) within 5 % in 3D; in 2D (a cylinder of unit depth) against
//!   the same drag law's own 2D terminal speed. The bubble's growth as it
//!   rises against the ideal gas at the bath's hydrostatic pressure.
//! - Head-on collision, no liquid: restitution and contact time of the
//!   reference example (m* = 1, k = 1e5, e = 0.5: t_c = 1.0174e-2 s) within 1 %.
//! - Coalescence: a pair whose contact outlasts the film-drainage time
//!   coalesces, one whose contact is shorter bounces; gas and momentum
//!   kept to round-off. Split: a collision above the surface-energy
//!   threshold splits a bubble, one below does not.
//! - Foam: a constant arrival rate R and exponential lifetimes tau give a
//!   time-averaged foam count R tau within 10 %; the gas ledger closes.
//! - Momentum: bubbles moving through a periodic bath without gravity;
//!   bath plus bubbles keep their momentum to 1e-12 of the impulses
//!   exchanged.

use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::{
    BubbleConfig, BubblePhase, BubbleSourceConfig, BubbleState, Liquid, Tomiyama, terminal_speed,
};
use pyro_driver::Scheme;
use sph_fluid::{ParticleKind, Real, Vector};
use sph_kernels::by_dimension;
use std::time::Instant;

/// Single-bubble terminal rise (Tomiyama).
pub const CASE_RISE: Case = Case {
    name: "bubble_terminal_rise",
    order: None,
    full_only: false,
    run: run_rise,
};

/// Single-bubble terminal rise, two-way coupled, at two share widths
/// (the quick ladder runs the 2D rows, ~10 s each; the 3D runs take
/// ~2 min each and are the full ladder's).
pub const CASE_RISE_TWO_WAY: Case = Case {
    name: "bubble_terminal_rise_two_way",
    order: None,
    full_only: false,
    run: run_rise_two_way,
};

/// Head-on collision: restitution and contact time.
pub const CASE_COLLISION: Case = Case {
    name: "bubble_collision",
    order: None,
    full_only: false,
    run: run_collision,
};

/// Coalescence against drainage time, and the split threshold.
pub const CASE_EVENTS: Case = Case {
    name: "bubble_coalesce_split",
    order: None,
    full_only: false,
    run: run_events,
};

/// Foam count at steady state and the gas ledger.
pub const CASE_FOAM: Case = Case {
    name: "bubble_foam_steady_state_2d",
    order: None,
    full_only: false,
    run: run_foam,
};

/// A bubble held under a fixed plate pushes it up by its buoyancy.
pub const CASE_UNDER_PLATE: Case = Case {
    name: "bubble_under_plate_2d",
    order: None,
    full_only: false,
    run: run_under_plate,
};

/// A bubbly column: the floor carries the liquid alone, the surface rises
/// by the bubbles' volume.
pub const CASE_COLUMN: Case = Case {
    name: "bubble_column_buoyancy_2d",
    order: None,
    full_only: false,
    run: run_column,
};

/// The shear lift: a bubble's lateral drift in a frozen linear shear.
pub const CASE_LIFT: Case = Case {
    name: "bubble_lift_shear_2d",
    order: None,
    full_only: false,
    run: run_lift,
};

/// Momentum of bath plus bubbles.
pub const CASE_MOMENTUM: Case = Case {
    name: "bubble_momentum_2d",
    order: None,
    full_only: false,
    run: run_momentum,
};

/// Slag of the reference data (shared by the bubble cases), and its gas.
pub(crate) const RHO: Real = 2800.0;
pub(crate) const MU: Real = 0.3;
pub(crate) const SIGMA: Real = 0.45;
pub(crate) const T_GAS: Real = 1773.0;
pub(crate) const P_AMBIENT: Real = 101_325.0;

/// The `[[material]]` table of the slag of the reference data, at
/// `sound_speed` (m/s), with `extra` keys (each line ending in a newline).
pub(crate) fn slag_material(sound_speed: Real, extra: &str) -> String {
    format!(
        "[[material]]\nname = \"slag\"\ndensity = {RHO}\nviscosity = {MU}\nsound_speed = {sound_speed}\n{extra}"
    )
}

/// A still slag bath `width` wide (square in 3D) and `depth` deep in a
/// tank, `flow` on or off.
fn bath(dim: usize, dx: Real, width: Real, depth: Real, flow: bool, end: Real) -> String {
    let v = |a: Real, b: Real, c: Real| {
        if dim == 3 {
            format!("[{a}, {b}, {c}]")
        } else {
            format!("[{a}, {c}]")
        }
    };
    let g = if dim == 3 {
        "[0.0, 0.0, -9.81]"
    } else {
        "[0.0, -9.81]"
    };
    format!(
        r#"name = "bubble_bath"
dimension = {dim}
[particles]
spacing = {dx}
[physics]
gravity = {g}
flow = {flow}
[time]
end = {end}
dt_max = 1e-3
{slag}[[fluid_block]]
material = "slag"
lo = {lo}
hi = {hi}
[tank]
lo = {lo}
hi = {top}
"#,
        slag = slag_material(20.0, "cavitation_pressure = 0.0\n"),
        lo = v(0.0, 0.0, 0.0),
        hi = v(width, width, depth),
        top = v(width, width, depth + 0.05),
    )
}

fn bubble_config() -> BubbleConfig {
    BubbleConfig {
        surface_tension: SIGMA,
        temperature: Some(T_GAS),
        ambient_pressure: P_AMBIENT,
        ..BubbleConfig::default()
    }
}

fn scheme<const D: usize>(src: &str) -> Result<Scheme<D>, String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    util::composition::<D>(src, "bubble_bath.toml")
}

fn phase<const D: usize>(sim: &Scheme<D>) -> Option<&BubblePhase<D>> {
    sim.get::<BubblePhase<D>>()
}

fn gravity<const D: usize>() -> Vector<D> {
    let mut g = Vector::<D>::zeros();
    g[D - 1] = -9.81;
    g
}

const METRIC_RISE: &str = "|U - U_T| / U_T (Tomiyama terminal speed)";
/// The issue's criterion.
const TOLERANCE_RISE: Real = 0.05;
const METRIC_GROWTH: &str = "|growth - ideal gas| / ideal-gas growth, d(top)/d(bottom) - 1";
/// The bath's pressure is the weakly-compressible one, within ~1 % of rho g
/// depth; 10 % of the growth leaves room for it and catches a bubble that
/// does not grow (error 1) or grows twice as fast.
const TOLERANCE_GROWTH: Real = 0.1;

fn run_rise(_quick: bool) -> Vec<Row> {
    let mut rows = rise::<3>(0.005, 0.1, 0.16);
    rows.extend(rise::<2>(0.0025, 0.1, 0.16));
    rows
}

/// A single bubble's rise, measured.
struct RiseRun {
    /// Mean rise speed over the window, m/s.
    speed: Real,
    /// The terminal speed of the drag law at the window's middle diameter, m/s.
    reference: Real,
    /// Diameter at the window's middle, m.
    d_mid: Real,
    /// Diameters at t = 0.02 s and at the window's end, m.
    d_first: Real,
    d_last: Real,
    /// The window's heights crossed, m.
    z0: Real,
    z1: Real,
    /// Mean upward liquid velocity at the bubble and the drag's slip
    /// (bubble less liquid, upward) over the window, m/s.
    liquid: Real,
    slip: Real,
    /// Mean upward liquid acceleration at the bubble (filtered), m/s^2:
    /// the undisturbed bath's is zero, so it is the bubble's own.
    acceleration: Real,
    particles: usize,
    steps: u64,
    wall: f64,
}

/// One bubble of d = 10 mm released at rest 30 mm above the floor of a
/// slag bath, mean speed while its centre crosses [70, 110] mm.
fn measure_rise<const D: usize>(
    dx: Real,
    width: Real,
    depth: Real,
    config: BubbleConfig,
    flow: bool,
) -> Result<RiseRun, String>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let liquid = Liquid {
        density: RHO,
        viscosity: MU,
        surface_tension: SIGMA,
        gravity: 9.81,
    };
    let d0 = 0.01;
    let started = Instant::now();
    let mut sim = scheme::<D>(&bath(D, dx, width, depth, flow, 1.0))?;
    let mut x0 = Vector::<D>::repeat(0.5 * width);
    x0[D - 1] = 0.03;
    let p0 = P_AMBIENT + RHO * 9.81 * (depth - 0.03);
    let mut ph = BubblePhase::<D>::new(config, Vec::new(), gravity::<D>(), RHO, MU);
    ph.add_bubble(x0, Vector::<D>::zeros(), 0.5 * d0, T_GAS, p0, true);
    sim.phases.push(Box::new(ph));
    let (from, to) = (0.07, 0.11);
    let mut crossed: Vec<(Real, Real, Real)> = Vec::new(); // (t, z, d)
    let mut first_d = Real::NAN;
    // The liquid's velocity at the bubble and the drag's slip, along up.
    let (mut liquid_sum, mut slip_sum, mut samples) = (0.0, 0.0, 0.0);
    let mut acceleration_sum = 0.0;
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    // Until the bubble has crossed the window (or 1 s).
    while sim.fluid.time < 1.0 {
        pyro_driver::compiled::step(&mut sim).map_err(|e| e.to_string())?;
        let Some(b) = phase(&sim).and_then(|p| p.bubbles().first()) else {
            break;
        };
        let z = b.position[D - 1];
        if first_d.is_nan() && sim.fluid.time > 0.02 {
            first_d = 2.0 * b.radius;
        }
        if (from..=to).contains(&z) {
            crossed.push((sim.fluid.time, z, 2.0 * b.radius));
            liquid_sum += b.liquid_velocity[D - 1];
            slip_sum -= b.slip[D - 1];
            acceleration_sum += b.liquid_acceleration[D - 1];
            samples += 1.0;
        } else if z > to {
            break;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    if crossed.len() < 2 {
        return Err("the bubble did not cross 70-110 mm within 1 s".into());
    }
    let (t0, z0, _) = crossed[0];
    let (t1, z1, d1) = *crossed.last().expect("two samples");
    let d_mid = crossed[crossed.len() / 2].2;
    Ok(RiseRun {
        speed: (z1 - z0) / (t1 - t0),
        reference: terminal_speed::<D>(&Tomiyama, &liquid, 0.5 * d_mid),
        d_mid,
        d_first: first_d,
        d_last: d1,
        z0,
        z1,
        liquid: liquid_sum / samples,
        slip: slip_sum / samples,
        acceleration: acceleration_sum / samples,
        particles: sim.fluid.particles.len(),
        steps: sim.fluid.step,
        wall,
    })
}

/// The one-way rows: the rise speed and the growth.
fn rise<const D: usize>(dx: Real, width: Real, depth: Real) -> Vec<Row>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let name = CASE_RISE.name;
    let config = BubbleConfig {
        two_way: false,
        ..bubble_config()
    };
    let run = match measure_rise::<D>(dx, width, depth, config, false) {
        Ok(r) => r,
        Err(e) => return vec![failed(name, dx, METRIC_RISE, TOLERANCE_RISE, e)],
    };
    let (u, u_ref) = (run.speed, run.reference);
    let reference = reference_text::<D>(&run);
    // Growth from t = 0.02 s (z ~ 31 mm) to the last sample: the ideal gas
    // at fixed moles and temperature, V ~ 1/p, p = p_a + rho g (H - z).
    let z_first = 0.03;
    let p_first = P_AMBIENT + RHO * 9.81 * (depth - z_first);
    let p_last = P_AMBIENT + RHO * 9.81 * (depth - run.z1);
    let exponent = 1.0 / D as Real;
    let expected = (p_first / p_last).powf(exponent) - 1.0;
    let got = run.d_last / run.d_first - 1.0;
    let r = |metric, value, tolerance, note| {
        row(
            name,
            dx,
            run.particles,
            run.steps,
            run.wall,
            metric,
            value,
            tolerance,
            note,
        )
    };
    vec![
        r(
            METRIC_RISE,
            (u / u_ref - 1.0).abs(),
            TOLERANCE_RISE,
            format!(
                "{D}D, one-way, bath still (flow off), d0 = 10 mm at 30 mm in a {width} m wide, {depth} m deep slag bath \
                 (2800, 0.3 Pa s, sigma 0.45): U = {u:.4} m/s over z {:.3}-{:.3} m; {reference}",
                run.z0, run.z1
            ),
        ),
        r(
            METRIC_GROWTH,
            ((got - expected) / expected).abs(),
            TOLERANCE_GROWTH,
            format!(
                "{D}D: d grew {:.4} % from z = 30 mm to {:.0} mm against {:.4} % for the ideal gas at rho g depth",
                100.0 * got,
                1e3 * run.z1,
                100.0 * expected
            ),
        ),
    ]
}

fn reference_text<const D: usize>(run: &RiseRun) -> String {
    let (d, u) = (1e3 * run.d_mid, run.reference);
    by_dimension::<D, _>(
        format!(
            "the same law for a cylinder of unit depth (area d per metre) at d = {d:.3} mm: {u:.4} m/s"
        ),
        format!("Tomiyama at d = {d:.3} mm: {u:.4} m/s (reference data: 0.228 at 10 mm)"),
    )
}

const METRIC_SMOOTHING: &str =
    "|U(share 2) - U(share 3)| / U(share 3), two-way terminal speed at two share widths";
/// The issue's criterion: the self-induced correction makes the terminal
/// speed independent of the share's width.
const TOLERANCE_SMOOTHING: Real = 0.03;

fn run_rise_two_way(quick: bool) -> Vec<Row> {
    let mut rows = rise_two_way::<2>(0.0025, 0.1, 0.16);
    if !quick {
        rows.extend(rise_two_way::<3>(0.005, 0.1, 0.16));
    }
    rows
}

/// The two-way rows: the bath flows and takes the bubble's volume and
/// reaction; the rise speed at share widths 2 and 3 x max(h, r), each
/// against Tomiyama, and their difference.
fn rise_two_way<const D: usize>(dx: Real, width: Real, depth: Real) -> Vec<Row>
where
    sph_kernels::Space<D>: rigid_pellets::ShapeDim<D>,
{
    let name = CASE_RISE_TWO_WAY.name;
    let mut runs = Vec::new();
    for share in [2.0, 3.0] {
        let config = BubbleConfig {
            share_smoothing: share,
            ..bubble_config()
        };
        match measure_rise::<D>(dx, width, depth, config, true) {
            Ok(r) => runs.push((share, r)),
            Err(e) => return vec![failed(name, dx, METRIC_RISE, TOLERANCE_RISE, e)],
        }
    }
    let mut rows: Vec<Row> = runs
        .iter()
        .map(|(share, run)| {
            row(
                name,
                dx,
                run.particles,
                run.steps,
                run.wall,
                METRIC_RISE,
                (run.speed / run.reference - 1.0).abs(),
                TOLERANCE_RISE,
                format!(
                    "{D}D, two-way (the bath flows, takes the bubble's volume and reaction), share {share} x max(h, r): \
                     U = {:.4} m/s over z {:.3}-{:.3} m, the drag's slip {:.4} m/s, the liquid at the bubble {:+.4} m/s \
                     and {:+.3} m/s^2 upward; {}",
                    run.speed,
                    run.z0,
                    run.z1,
                    run.slip,
                    run.liquid,
                    run.acceleration,
                    reference_text::<D>(run)
                ),
            )
        })
        .collect();
    let (a, b) = (&runs[0].1, &runs[1].1);
    rows.push(row(
        name,
        dx,
        b.particles,
        a.steps + b.steps,
        a.wall + b.wall,
        METRIC_SMOOTHING,
        (a.speed / b.speed - 1.0).abs(),
        TOLERANCE_SMOOTHING,
        format!(
            "{D}D: U = {:.4} m/s at share 2, {:.4} at share 3",
            a.speed, b.speed
        ),
    ));
    rows
}

const METRIC_E: &str = "|e - e_set| / e_set, restitution";
const METRIC_TC: &str = "|t_c - t_c,ref| / t_c,ref, contact time";
/// The issue's criterion.
const TOLERANCE_COLLISION: Real = 0.01;

/// A far-off bath block only: the bubbles meet where no liquid reaches them.
fn empty_tank(gravity: bool) -> String {
    let g = if gravity { -9.81 } else { 0.0 };
    let slag = slag_material(20.0, "");
    format!(
        r#"name = "no_liquid"
dimension = 3
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 1.0, 1.0]
[particles]
spacing = 0.02
[physics]
gravity = [0.0, 0.0, {g}]
flow = false
[time]
end = 1.0
dt_max = 1e-5
{slag}[[fluid_block]]
material = "slag"
lo = [0.9, 0.9, 0.0]
hi = [1.0, 1.0, 0.06]
"#
    )
}

/// Two bubbles of radius r meeting head-on at `speed` (each at speed/2);
/// returns (restitution, contact time, the phase at the end).
fn head_on(
    config: BubbleConfig,
    density: Real,
    radius: Real,
    speed: Real,
    t_end: Real,
) -> Result<(Real, Real, Scheme<3>), String> {
    let mut sim = scheme::<3>(&empty_tank(false))?;
    let mut ph = BubblePhase::<3>::new(config, Vec::new(), Vector::<3>::zeros(), density, MU);
    let gap = 1e-4;
    let c = Vector::<3>::new(0.4, 0.4, 0.4);
    let dx = Vector::<3>::new(radius + 0.5 * gap, 0.0, 0.0);
    let v = Vector::<3>::new(0.5 * speed, 0.0, 0.0);
    ph.add_bubble(c - dx, v, radius, T_GAS, P_AMBIENT, true);
    ph.add_bubble(c + dx, -v, radius, T_GAS, P_AMBIENT, true);
    sim.phases.push(Box::new(ph));
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    let (mut began, mut ended) = (Real::NAN, Real::NAN);
    let mut prev: Option<(Real, Real)> = None; // (t, overlap)
    let mut after = Real::NAN;
    util::run_until(&mut sim, t_end, |s| {
        let Some(p) = phase(s) else { return };
        let b = p.bubbles();
        if b.len() != 2 {
            return;
        }
        let overlap = b[0].radius + b[1].radius - (b[1].position - b[0].position).norm();
        let t = s.fluid.time;
        if let Some((t_prev, o_prev)) = prev {
            // The crossings of zero overlap, interpolated within the step.
            let cross =
                |t_prev: Real, o_prev: Real| t_prev + (t - t_prev) * o_prev / (o_prev - overlap);
            if o_prev <= 0.0 && overlap > 0.0 && began.is_nan() {
                began = cross(t_prev, o_prev);
            }
            if o_prev > 0.0 && overlap <= 0.0 && ended.is_nan() {
                ended = cross(t_prev, o_prev);
                after = (b[1].velocity - b[0].velocity)[0] / speed;
            }
        }
        prev = Some((t, overlap));
    })?;
    Ok((after, ended - began, sim))
}

fn run_collision(_quick: bool) -> Vec<Row> {
    let name = CASE_COLLISION.name;
    // The reference example: m* = 1 with each bubble's added mass
    // C_A rho V = 2 kg (r = 50 mm: rho = 2 / (0.5 V)), k = 1e5, e = 0.5.
    let radius: Real = 0.05;
    let volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let density = 2.0 / (0.5 * volume);
    let config = BubbleConfig {
        contact_stiffness: Some(1.0e5),
        restitution: 0.5,
        coalescence: false,
        split: false,
        ..bubble_config()
    };
    let started = Instant::now();
    match head_on(config, density, radius, 1.0, 0.03) {
        Ok((e, tc, sim)) => {
            let wall = started.elapsed().as_secs_f64();
            let note = format!(
                "two bubbles r = 50 mm, added mass 2 kg each (m* = 1.00005 with their gas), k = 1e5 N/m, \
                 e = 0.5, 1 m/s closing, no liquid, dt 1e-5 s: e = {e:.5}, t_c = {tc:.6e} s (reference 1.0174e-2)"
            );
            vec![
                row(
                    name,
                    0.0,
                    0,
                    sim.fluid.step,
                    wall,
                    METRIC_E,
                    (e / 0.5 - 1.0).abs(),
                    TOLERANCE_COLLISION,
                    note.clone(),
                ),
                row(
                    name,
                    0.0,
                    0,
                    sim.fluid.step,
                    wall,
                    METRIC_TC,
                    (tc / 1.0174e-2 - 1.0).abs(),
                    TOLERANCE_COLLISION,
                    note,
                ),
            ]
        }
        Err(e) => vec![failed(name, 0.0, METRIC_E, TOLERANCE_COLLISION, e)],
    }
}

const METRIC_EVENT: &str = "outcome wrong (1) or right (0), and |gas or momentum change| / scale";
/// Round-off.
const TOLERANCE_EVENT: Real = 1e-12;

fn run_events(_quick: bool) -> Vec<Row> {
    let name = CASE_EVENTS.name;
    let mut rows = Vec::new();
    // 10 mm bubbles in slag: film drainage 64.2 ms. With their own Laplace
    // stiffness (2 pi sigma) a free contact lasts ~37 ms: they bounce; at
    // k = 0.5 N/m it lasts ~90 ms: they coalesce.
    let r = 0.005;
    let film = bubbles_dem::events::Film {
        initial: 1e-4,
        rupture: 1e-8,
    };
    let t_drain = bubbles_dem::events::drainage_time(r, r, RHO, SIGMA, film);
    for (stiffness, expect_merge) in [(None, false), (Some(0.5), true)] {
        let config = BubbleConfig {
            contact_stiffness: stiffness,
            split: false,
            ..bubble_config()
        };
        let started = Instant::now();
        let label = stiffness.map_or("2 pi sigma".to_owned(), |k| format!("{k} N/m"));
        match event_run(config, r, 0.1, 0.25) {
            Ok(o) => {
                rows.push(event_row(
                    &o,
                    started.elapsed().as_secs_f64(),
                    (o.count == 1) == expect_merge,
                    format!(
                        "coalescence, k = {label}: contact {:.1} ms against drainage {:.1} ms; {} bubble(s) left \
                         ({} expected); gas change {:.1e}, momentum change {:.1e} (relative)",
                        1e3 * o.contact_time,
                        1e3 * t_drain,
                        o.count,
                        if expect_merge { 1 } else { 2 },
                        o.gas_change,
                        o.momentum_change
                    ),
                ));
            }
            Err(e) => rows.push(failed(name, 0.0, METRIC_EVENT, TOLERANCE_EVENT, e)),
        }
    }
    // Split threshold: 1/2 m* v^2 against sigma 4 pi r^2 (2^(1/3) - 1).
    let m_eff = 0.5 * RHO * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let m_star = 0.5 * m_eff;
    let e_split = bubbles_dem::events::split_energy::<3>(r, SIGMA);
    let v_threshold = (2.0 * e_split / m_star).sqrt();
    for (factor, expect_split) in [(0.9, false), (1.1, true)] {
        let config = BubbleConfig {
            coalescence: false,
            ..bubble_config()
        };
        let started = Instant::now();
        match event_run(config, r, factor * v_threshold, 0.05) {
            Ok(o) => {
                rows.push(event_row(
                    &o,
                    started.elapsed().as_secs_f64(),
                    (o.splits > 0) == expect_split,
                    format!(
                        "split at {factor} x the threshold speed {v_threshold:.4} m/s (surface energy {e_split:.3e} J): \
                         {} split(s) ({}), {} bubbles at the end (daughters meeting the partner split again); \
                         gas change {:.1e}, momentum change {:.1e}",
                        o.splits,
                        if expect_split { "some expected" } else { "none expected" },
                        o.count,
                        o.gas_change,
                        o.momentum_change
                    ),
                ));
            }
            Err(e) => rows.push(failed(name, 0.0, METRIC_EVENT, TOLERANCE_EVENT, e)),
        }
    }
    rows
}

/// The row of one event run: wrong outcome counts 1, else the larger of
/// the gas's and the momentum's relative change.
fn event_row(o: &EventOutcome, wall: Real, right: bool, note: String) -> Row {
    let wrong: Real = if right { 0.0 } else { 1.0 };
    row(
        CASE_EVENTS.name,
        0.0,
        0,
        o.steps,
        wall,
        METRIC_EVENT,
        wrong.max(o.gas_change).max(o.momentum_change),
        TOLERANCE_EVENT,
        note,
    )
}

struct EventOutcome {
    count: usize,
    splits: u64,
    steps: u64,
    contact_time: Real,
    gas_change: Real,
    momentum_change: Real,
}

fn event_run(
    config: BubbleConfig,
    r: Real,
    speed: Real,
    t_end: Real,
) -> Result<EventOutcome, String> {
    let mut sim = scheme::<3>(&empty_tank(false).replace("dt_max = 1e-5", "dt_max = 1e-4"))?;
    let mut ph = BubblePhase::<3>::new(config, Vec::new(), Vector::<3>::zeros(), RHO, MU);
    let c = Vector::<3>::new(0.4, 0.4, 0.4);
    let dx = Vector::<3>::new(r + 5e-5, 0.0, 0.0);
    // Unequal speeds, so the pair's momentum is not zero.
    ph.add_bubble(
        c - dx,
        Vector::<3>::new(0.7 * speed, 0.0, 0.0),
        r,
        T_GAS,
        P_AMBIENT,
        true,
    );
    ph.add_bubble(
        c + dx,
        Vector::<3>::new(-0.3 * speed, 0.0, 0.0),
        r,
        T_GAS,
        P_AMBIENT,
        true,
    );
    let (n0, p0) = (ph.in_bubbles(), ph.momentum());
    let scale = ph
        .bubbles()
        .iter()
        .map(|b| b.moles * 0.028 * b.velocity.norm())
        .sum::<Real>();
    sim.phases.push(Box::new(ph));
    pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
    let mut touching = 0.0;
    util::run_until(&mut sim, t_end, |s| {
        if let Some(p) = phase(s) {
            let b = p.bubbles();
            if b.len() == 2 && b[0].radius + b[1].radius > (b[1].position - b[0].position).norm() {
                touching += s.fluid.dt;
            }
        }
    })?;
    let ph = phase(&sim).ok_or("no bubble phase")?;
    Ok(EventOutcome {
        count: ph.bubbles().len(),
        splits: ph.counts().splits,
        steps: sim.fluid.step,
        contact_time: touching,
        gas_change: (ph.in_bubbles() - n0).abs() / n0,
        momentum_change: (ph.momentum() - p0).norm() / scale,
    })
}

const METRIC_FOAM: &str = "|<N_foam> - R tau| / (R tau)";
/// The issue's criterion.
const TOLERANCE_FOAM: Real = 0.10;
const METRIC_LEDGER: &str = "|injected - in bubbles - vented| / injected, gas";
/// Round-off of the summed moles.
const TOLERANCE_LEDGER: Real = 1e-12;

fn run_foam(_quick: bool) -> Vec<Row> {
    let name = CASE_FOAM.name;
    let dx = 0.005;
    // R = 100 bubbles/s (per metre of depth) of d = 6 mm over the floor of
    // a 0.2 m wide, 0.1 m deep bath, tau = 0.25 s: R tau = 25; averaged
    // from 5 tau after the first arrival over 20 s (2,000 arrivals).
    let (rate, tau) = (100.0, 0.25);
    let t_end = 22.0;
    let started = Instant::now();
    let src = bath(2, dx, 0.2, 0.1, false, t_end);
    let mut sim = match scheme::<2>(&src) {
        Ok(s) => s,
        Err(e) => return vec![failed(name, dx, METRIC_FOAM, TOLERANCE_FOAM, e)],
    };
    let config = BubbleConfig {
        coalescence: false,
        split: false,
        foam_lifetime: tau,
        two_way: false,
        ..bubble_config()
    };
    let source = BubbleSourceConfig {
        position: None,
        lo: Some(vec![0.02, 0.01]),
        hi: Some(vec![0.18, 0.02]),
        bubbles_per_second: Some(rate),
        moles_per_second: None,
        diameter: 0.006,
        diameter_log_sd: 0.0,
        start: 0.0,
        end: None,
        seed: Some(3),
    };
    let ph = BubblePhase::<2>::new(config, vec![source], gravity::<2>(), RHO, MU);
    sim.phases.push(Box::new(ph));
    let mut first_arrival = Real::NAN;
    let (mut weighted, mut span) = (0.0, 0.0);
    let mut arrivals_at_start = 0u64;
    let r = pyro_driver::compiled::initialise(&mut sim)
        .map_err(|e| e.to_string())
        .and_then(|_| {
            util::run_until(&mut sim, t_end, |s| {
                let Some(p) = phase(s) else { return };
                let foam = p
                    .bubbles()
                    .iter()
                    .filter(|b| b.state == BubbleState::Foam)
                    .count();
                if foam > 0 && first_arrival.is_nan() {
                    first_arrival = s.fluid.time;
                }
                if s.fluid.time >= first_arrival + 5.0 * tau {
                    if span == 0.0 {
                        arrivals_at_start = p.counts().bursts + foam as u64;
                    }
                    weighted += foam as Real * s.fluid.dt;
                    span += s.fluid.dt;
                }
            })
        });
    let wall = started.elapsed().as_secs_f64();
    if let Err(e) = r {
        return vec![failed(name, dx, METRIC_FOAM, TOLERANCE_FOAM, e)];
    }
    let Some(p) = phase(&sim) else {
        return vec![failed(
            name,
            dx,
            METRIC_FOAM,
            TOLERANCE_FOAM,
            "no bubble phase".into(),
        )];
    };
    let mean = weighted / span;
    let foam_now = p
        .bubbles()
        .iter()
        .filter(|b| b.state == BubbleState::Foam)
        .count() as u64;
    let arrivals = p.counts().bursts + foam_now - arrivals_at_start;
    let l = p.ledger();
    let ledger = (l.injected - p.in_bubbles() - l.vented).abs() / l.injected;
    let expected = rate * tau;
    let n = sim.fluid.particles.len();
    let steps = sim.fluid.step;
    vec![
        row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_FOAM,
            (mean / expected - 1.0).abs(),
            TOLERANCE_FOAM,
            format!(
                "R = {rate}/s of d = 6 mm, tau = {tau} s exponential, coalescence and splitting off, bath still: \
                 <N_foam> = {mean:.2} over {span:.1} s from {:.2} s ({arrivals} arrivals) against R tau = {expected}; \
                 {} bursts, {} births",
                first_arrival + 5.0 * tau,
                p.counts().bursts,
                p.counts().births
            ),
        ),
        row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_LEDGER,
            ledger,
            TOLERANCE_LEDGER,
            format!(
                "injected {:.6e} mol/m = in bubbles {:.4e} + vented {:.6e}",
                l.injected,
                p.in_bubbles(),
                l.vented
            ),
        ),
    ]
}

const METRIC_MOMENTUM: &str = "|P(t) - P(0)| / sum of |impulses| exchanged, bath + bubbles";
/// The issue's criterion.
const TOLERANCE_MOMENTUM: Real = 1e-12;

fn run_momentum(_quick: bool) -> Vec<Row> {
    let name = CASE_MOMENTUM.name;
    let dx = 0.005;
    let slag = slag_material(20.0, "background_pressure = 2.0e4\n");
    let src = format!(
        r#"name = "bubble_momentum"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [0.1, 0.1]
periodic = [true, true]
[particles]
spacing = {dx}
[physics]
gravity = [0.0, 0.0]
[time]
end = 0.1
{slag}[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.1, 0.1]
"#
    );
    let started = Instant::now();
    let mut sim = match scheme::<2>(&src) {
        Ok(s) => s,
        Err(e) => return vec![failed(name, dx, METRIC_MOMENTUM, TOLERANCE_MOMENTUM, e)],
    };
    let mut ph = BubblePhase::<2>::new(bubble_config(), Vec::new(), Vector::<2>::zeros(), RHO, MU);
    for (x, y, vx, vy) in [
        (0.03, 0.03, 0.2, 0.1),
        (0.07, 0.05, -0.1, 0.2),
        (0.05, 0.08, 0.0, -0.3),
    ] {
        ph.add_bubble(
            Vector::<2>::new(x, y),
            Vector::<2>::new(vx, vy),
            0.004,
            T_GAS,
            P_AMBIENT,
            false,
        );
    }
    sim.phases.push(Box::new(ph));
    let total = |s: &Scheme<2>| -> Vector<2> {
        let p = &s.fluid.particles;
        let bath = (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .fold(Vector::<2>::zeros(), |m, a| m + p.velocity[a] * p.mass[a]);
        bath + phase(s).map_or(Vector::<2>::zeros(), |b| b.momentum())
    };
    let r = pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string());
    if let Err(e) = r {
        return vec![failed(name, dx, METRIC_MOMENTUM, TOLERANCE_MOMENTUM, e)];
    }
    let p0 = total(&sim);
    let mut worst: Real = 0.0;
    let r = util::run_until(&mut sim, 0.1, |s| {
        let scale = phase(s).map_or(0.0, |b| b.exchanged_impulse());
        if scale > 0.0 {
            worst = worst.max((total(s) - p0).norm() / scale);
        }
    });
    let wall = started.elapsed().as_secs_f64();
    if let Err(e) = r {
        return vec![failed(name, dx, METRIC_MOMENTUM, TOLERANCE_MOMENTUM, e)];
    }
    let scale = phase(&sim).map_or(0.0, |b| b.exchanged_impulse());
    vec![row(
        name,
        dx,
        sim.fluid.particles.len(),
        sim.fluid.step,
        wall,
        METRIC_MOMENTUM,
        worst,
        TOLERANCE_MOMENTUM,
        format!(
            "three bubbles d = 8 mm given 0.2-0.3 m/s in a periodic 0.1 m slag square without gravity, two-way, 0.1 s: \
             impulses exchanged {scale:.3e} N s/m; final |P - P0| = {:.2e}",
            (total(&sim) - p0).norm()
        ),
    )]
}

const METRIC_PLATE: &str = "|dF_plate - rho_l g V| / (rho_l g V), bubble under a fixed plate";
/// The plate's force is the bath's noisy pressure sum; averaged over
/// 0.25 s its scatter is a few per cent of the bubble's buoyancy.
const TOLERANCE_PLATE: Real = 0.10;
const METRIC_INSIDE: &str = "deepest bubble overlap with the plate / r, less the bound 0.5";
/// The bound itself, to round-off: a bubble is put back at half its
/// radius from its deepest particle, in up to four passes. (One pass left
/// 1.2e-4 r: moving off one particle brought the next one closer.)
const TOLERANCE_INSIDE: Real = 1e-9;

/// The plate's mean upward force over 0.25-0.5 s, N/m, with and without a
/// 16 mm bubble placed against its underside; and the bubble's deepest
/// overlap with the plate's particles, as a share of its radius.
fn run_under_plate(_quick: bool) -> Vec<Row> {
    let name = CASE_UNDER_PLATE.name;
    let dx = 0.0025;
    let plate = "shape = { kind = \"cuboid\", half_extents = [0.03, 0.005] }\nposition = [0.06, 0.06]\nmotion = \"prescribed\"";
    let src = util::pellet_tank_2d(
        "bubble_under_plate",
        dx,
        0.12,
        0.1,
        (RHO, MU, 15.0),
        RHO,
        plate,
        0.5,
        2.0,
    );
    let r = 0.008;
    let started = Instant::now();
    let run = |with_bubble: bool| -> Result<(Real, Real, Real, u64, usize), String> {
        let mut sim = scheme::<2>(&src)?;
        let mut ph = BubblePhase::<2>::new(bubble_config(), Vec::new(), gravity::<2>(), RHO, MU);
        // Touching the plate's lowest particles (y = 0.055 + dx/2).
        let y = 0.055 + 0.5 * dx - r - 0.5 * dx;
        let p0 = P_AMBIENT + RHO * 9.81 * (0.1 - y);
        if with_bubble {
            ph.add_bubble(
                Vector::<2>::new(0.06, y),
                Vector::<2>::zeros(),
                r,
                T_GAS,
                p0,
                false,
            );
        }
        sim.phases.insert(0, Box::new(ph));
        pyro_driver::compiled::initialise(&mut sim).map_err(|e| e.to_string())?;
        let (mut sum, mut span, mut deepest) = (0.0, 0.0, 0.0_f64);
        util::run_until(&mut sim, 0.5, |s| {
            let p = &s.fluid.particles;
            if let Some(b) = phase(s).and_then(|ph| ph.bubbles().first()) {
                let nearest = (0..p.len())
                    .filter(|&a| p.kind[a] == ParticleKind::Rigid)
                    .map(|a| (p.position[a] - b.position).norm())
                    .fold(Real::INFINITY, Real::min);
                deepest = deepest.max((b.radius + 0.5 * dx - nearest) / b.radius);
            }
            if s.fluid.time >= 0.25
                && let Some(body) = util::pellet_body(s, 0)
            {
                sum += body.fluid_force[1] * s.fluid.dt;
                span += s.fluid.dt;
            }
        })?;
        let volume = phase(&sim)
            .and_then(|ph| ph.bubbles().first())
            .map_or(0.0, |b| b.volume());
        Ok((
            sum / span,
            volume,
            deepest,
            sim.fluid.step,
            sim.fluid.particles.len(),
        ))
    };
    match (run(true), run(false)) {
        (Ok((with, volume, deepest, steps, n)), Ok((without, _, _, _, _))) => {
            let wall = started.elapsed().as_secs_f64();
            let buoyancy = RHO * 9.81 * volume;
            let rise = with - without;
            vec![
                row(
                    name,
                    dx,
                    n,
                    steps,
                    wall,
                    METRIC_PLATE,
                    ((rise - buoyancy) / buoyancy).abs(),
                    TOLERANCE_PLATE,
                    format!(
                        "a fixed 60 x 10 mm plate in a still slag bath (h = 2 dx), a d = 16 mm bubble against its \
                         underside, two-way: the plate's upward force {with:.4} N/m against {without:.4} without \
                         the bubble, a rise of {rise:.4} against rho_l g V = {buoyancy:.4} N/m (mean over 0.25-0.5 s)"
                    ),
                ),
                row(
                    name,
                    dx,
                    n,
                    steps,
                    wall,
                    METRIC_INSIDE,
                    (deepest - 0.5).max(0.0),
                    TOLERANCE_INSIDE,
                    format!(
                        "deepest overlap {deepest:.3} r (contacts start at 0, the bubble is put back at 0.5 r)"
                    ),
                ),
            ]
        }
        (a, b) => vec![failed(
            name,
            dx,
            METRIC_PLATE,
            TOLERANCE_PLATE,
            format!("{:?} / {:?}", a.err(), b.err()),
        )],
    }
}

const METRIC_FLOOR: &str = "|p_floor - g M_liquid / W| / (g M_liquid / W), bubbly column";
/// The issue's criterion: counting the bubbles' buoyancy twice (or not at
/// all) shifts the floor's load by ~2 eps (10 % at eps = 5 %).
const TOLERANCE_FLOOR: Real = 0.02;
const METRIC_LEVEL: &str = "|rise - V_bubbles / W| / (V_bubbles / W), free-surface rise";
/// The issue's criterion.
const TOLERANCE_LEVEL: Real = 0.1;

/// A 2D column of slag 0.1 m deep, periodic across 0.1 m (no side walls
/// to carry weight, no circulation cell), fed over its whole floor with
/// d = 8 mm bubbles from 0.3 s: at steady state the bottom row's pressure
/// is the liquid's weight per area alone (the mixture carries the
/// bubbles' buoyancy, the reaction takes it back), and the free surface
/// stands higher by the bath's bubble volume over the width. Both are
/// measured against the same quantities over 0.1-0.3 s, before any bubble.
fn run_column(_quick: bool) -> Vec<Row> {
    let name = CASE_COLUMN.name;
    let dx = 0.004;
    let (width, depth) = (0.1, 0.1);
    let (start, from, t_end) = (0.3, 0.9, 1.8);
    let slag = slag_material(15.0, "cavitation_pressure = 0.0\n");
    let src = format!(
        r#"name = "bubbly_column"
dimension = 2
[domain]
lo = [0.0, -0.02]
hi = [{width}, 0.25]
periodic = [true, false]
[particles]
spacing = {dx}
[physics]
gravity = [0.0, -9.81]
[time]
end = {t_end}
dt_max = 1e-3
[output]
frames = false
{slag}[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [{width}, {depth}]
[[wall]]
lo = [0.0, -0.016]
hi = [{width}, 0.0]
"#
    );
    let started = Instant::now();
    let mut sim = match scheme::<2>(&src) {
        Ok(s) => s,
        Err(e) => return vec![failed(name, dx, METRIC_FLOOR, TOLERANCE_FLOOR, e)],
    };
    let config = BubbleConfig {
        coalescence: false,
        split: false,
        foam_lifetime: 0.02,
        ..bubble_config()
    };
    let rest = config.foam_rest_fraction;
    let source = BubbleSourceConfig {
        position: None,
        lo: Some(vec![0.0, 0.012]),
        hi: Some(vec![width, 0.02]),
        bubbles_per_second: Some(30.0),
        moles_per_second: None,
        diameter: 0.008,
        diameter_log_sd: 0.0,
        start,
        end: None,
        seed: Some(5),
    };
    sim.phases.push(Box::new(BubblePhase::<2>::new(
        config,
        vec![source],
        gravity::<2>(),
        RHO,
        MU,
    )));
    let columns = (width / dx).round() as usize;
    // (floor pressure, its expected value, surface height, bubble volume in
    // the bath) summed over a window, with the time.
    #[derive(Default)]
    struct Window {
        pressure: Real,
        expected: Real,
        level: Real,
        volume: Real,
        submerged: Real,
        time: Real,
    }
    let (mut before, mut during) = (Window::default(), Window::default());
    let sample = |s: &Scheme<2>, w: &mut Window| {
        let p = &s.fluid.particles;
        let (mut mass, mut p_sum, mut z_sum, mut n) = (0.0, 0.0, 0.0, 0usize);
        let mut top = vec![Real::MIN; columns];
        for a in 0..p.len() {
            if p.kind[a] != ParticleKind::Fluid {
                continue;
            }
            mass += p.mass[a];
            let x = p.position[a];
            if x[1] < dx {
                p_sum += p.pressure[a];
                z_sum += x[1];
                n += 1;
            }
            let c = ((x[0] / dx) as usize).min(columns - 1);
            top[c] = top[c].max(x[1]);
        }
        let z = z_sum / n.max(1) as Real;
        let dt = s.fluid.dt;
        w.pressure += p_sum / n.max(1) as Real * dt;
        // The liquid's weight per area, less the liquid below the row.
        w.expected += (9.81 * mass / width - RHO * 9.81 * z) * dt;
        w.level += (top.iter().sum::<Real>() / columns as Real) * dt;
        if let Some(ph) = phase(s) {
            let (mut v, mut sub) = (0.0, 0.0);
            for b in ph.bubbles() {
                let vb = std::f64::consts::PI * b.radius * b.radius;
                match b.state {
                    BubbleState::Submerged | BubbleState::Attached => {
                        v += vb;
                        sub += vb;
                    }
                    BubbleState::Foam => v += rest * vb,
                }
            }
            w.volume += v * dt;
            w.submerged += sub * dt;
        }
        w.time += dt;
    };
    let r = pyro_driver::compiled::initialise(&mut sim)
        .map_err(|e| e.to_string())
        .and_then(|_| {
            util::run_until(&mut sim, t_end, |s| {
                let t = s.fluid.time;
                if (0.1..start).contains(&t) {
                    sample(s, &mut before);
                } else if t >= from {
                    sample(s, &mut during);
                }
            })
        });
    let wall = started.elapsed().as_secs_f64();
    if let Err(e) = r {
        return vec![failed(name, dx, METRIC_FLOOR, TOLERANCE_FLOOR, e)];
    }
    let mean = |x: Real, w: &Window| x / w.time;
    let (p0, e0) = (
        mean(before.pressure, &before),
        mean(before.expected, &before),
    );
    let (p1, e1) = (
        mean(during.pressure, &during),
        mean(during.expected, &during),
    );
    let rise = mean(during.level, &during) - mean(before.level, &before);
    let bubble_volume = mean(during.volume, &during);
    let expected_rise = bubble_volume / width;
    let level = mean(during.level, &during);
    let eps_column = mean(during.submerged, &during) / (width * level);
    let n = sim.fluid.particles.len();
    let steps = sim.fluid.step;
    let counts = phase(&sim).map(|p| p.counts()).unwrap_or_default();
    if eps_column < 0.05 {
        return vec![failed(
            name,
            dx,
            METRIC_FLOOR,
            TOLERANCE_FLOOR,
            format!(
                "the column's mean gas fraction is {eps_column:.3}, under the 5 % the case needs"
            ),
        )];
    }
    let double = e1 * (1.0 + eps_column);
    vec![
        row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_FLOOR,
            (p1 / e1 - 1.0).abs(),
            TOLERANCE_FLOOR,
            format!(
                "d = 8 mm at 30/s over the floor, coalescence and splitting off, column-mean eps {:.1} %: bottom-row p = {p1:.1} Pa \
                 against the liquid's weight {e1:.1} Pa over {from}-{t_end} s (with the bubbles' buoyancy on the floor too: ~{double:.0} Pa); \
                 before the bubbles {p0:.1} Pa against {e0:.1} ({:+.2} %); {} births",
                100.0 * eps_column,
                100.0 * (p0 / e0 - 1.0),
                counts.births
            ),
        ),
        row(
            name,
            dx,
            n,
            steps,
            wall,
            METRIC_LEVEL,
            (rise / expected_rise - 1.0).abs(),
            TOLERANCE_LEVEL,
            format!(
                "the surface (mean of each column's top particle) rose {:.2} mm against {:.2} mm = bubble volume in the bath \
                 (submerged + {rest} of the foam's) over the width",
                1e3 * rise,
                1e3 * expected_rise
            ),
        ),
    ]
}

const METRIC_LIFT: &str =
    "|ds_x - (-C_L gamma U^2 / g)| / |C_L gamma U^2 / g|, lift's lateral slip in a linear shear";
/// The vorticity from the share's kernel curl is within 1 % on a lattice
/// (unit test); the rest is the drag's change with the small lateral slip.
const TOLERANCE_LIFT: Real = 0.05;

/// A d = 5 mm bubble rising through a frozen shear u_x = gamma (y - y_c)
/// of a still slag bath (flow off, one-way), with the lift on and off.
/// It follows the liquid sideways; the lift adds F_L = C_L rho V U gamma
/// along x (U its rise, omega = -gamma), which the drag balances with a
/// lateral slip: ds_x = -C_L rho V gamma U / beta = -C_L gamma U^2 / g,
/// beta U = rho g V the vertical balance. The difference of the mean
/// (u_x - v_x) over the window between the two runs takes out the slip
/// the added mass needs to follow the liquid.
fn run_lift(_quick: bool) -> Vec<Row> {
    let name = CASE_LIFT.name;
    let (dx, width, depth, gamma, y_c) = (0.0025, 0.1, 0.16, 4.0, 0.07);
    let started = Instant::now();
    let mut means = Vec::new();
    let (mut particles, mut steps, mut rise, mut d_mid) = (0, 0, 0.0, 0.0);
    for lift in [false, true] {
        let mut sim = match scheme::<2>(&bath(2, dx, width, depth, false, 1.0)) {
            Ok(s) => s,
            Err(e) => return vec![failed(name, dx, METRIC_LIFT, TOLERANCE_LIFT, e)],
        };
        let p = &mut sim.fluid.particles;
        for a in 0..p.len() {
            if p.kind[a] == ParticleKind::Fluid {
                p.velocity[a] = Vector::<2>::new(gamma * (p.position[a][1] - y_c), 0.0);
            }
        }
        let config = BubbleConfig {
            two_way: false,
            lift,
            ..bubble_config()
        };
        let mut ph = BubblePhase::<2>::new(config, Vec::new(), gravity::<2>(), RHO, MU);
        let p0 = P_AMBIENT + RHO * 9.81 * (depth - 0.03);
        let x0 = Vector::<2>::new(0.5 * width, 0.03);
        ph.add_bubble(
            x0,
            Vector::<2>::new(gamma * (0.03 - y_c), 0.0),
            0.0025,
            T_GAS,
            p0,
            true,
        );
        sim.phases.push(Box::new(ph));
        let (mut slip_x, mut up, mut d, mut n) = (0.0, 0.0, 0.0, 0.0);
        let r = pyro_driver::compiled::initialise(&mut sim)
            .map_err(|e| e.to_string())
            .and_then(|_| {
                while sim.fluid.time < 2.0 {
                    pyro_driver::compiled::step(&mut sim).map_err(|e| e.to_string())?;
                    let Some(b) = phase(&sim).and_then(|p| p.bubbles().first()) else {
                        return Err("the bubble was lost".to_owned());
                    };
                    let z = b.position[1];
                    if (0.05..=0.09).contains(&z) {
                        slip_x += b.liquid_velocity[0] - b.velocity[0];
                        up += b.velocity[1];
                        d += 2.0 * b.radius;
                        n += 1.0;
                    } else if z > 0.09 {
                        return Ok(());
                    }
                }
                Err("the bubble did not cross 50-90 mm within 2 s".to_owned())
            });
        if let Err(e) = r {
            return vec![failed(name, dx, METRIC_LIFT, TOLERANCE_LIFT, e)];
        }
        means.push(slip_x / n);
        rise = up / n;
        d_mid = d / n;
        particles = sim.fluid.particles.len();
        steps += sim.fluid.step;
    }
    let wall = started.elapsed().as_secs_f64();
    let re = RHO * rise * d_mid / MU;
    let eo = RHO * 9.81 * d_mid * d_mid / SIGMA;
    let cl =
        bubbles_dem::lift::tomiyama_lift_coefficient(re, bubbles_dem::lift::horizontal_eotvos(eo));
    let expected = -cl * gamma * rise * rise / 9.81;
    let got = means[1] - means[0];
    vec![row(
        name,
        dx,
        particles,
        steps,
        wall,
        METRIC_LIFT,
        (got / expected - 1.0).abs(),
        TOLERANCE_LIFT,
        format!(
            "d = {:.2} mm rising at U = {rise:.4} m/s (Re {re:.2}, Eo_d {:.2}: C_L = {cl:.4}) through u_x = {gamma} (y - {y_c}) 1/s: \
             mean u_x - v_x over 50-90 mm {:.3e} m/s without lift, {:.3e} with: ds_x = {got:.3e} against {expected:.3e}",
            1e3 * d_mid,
            bubbles_dem::lift::horizontal_eotvos(eo),
            means[0],
            means[1]
        ),
    )]
}
