//! Flotation of fines (behaviour 5 of the paper's list): a row of bubbles
//! rising through a uniform cloud of fines in a still slag bath.
//!
//! References:
//! - the efficiency model (fines.rs): a fine in a bubble's swept strip,
//!   within r_b + r_p of its path, attaches with probability
//!   E_c(d_p, d_b, Re_b) E_a, E_c of Yoon and Luttrell (1989) at the
//!   bubble's Reynolds number when it passes. With the bath still and the
//!   fines neutrally buoyant, the fines stay where they were placed and
//!   each bubble rises straight up, so the expected number of attachments
//!   is sum over the fines in the strips of E_c E_a, with the radius and
//!   slip the bubble had at each fine's height. Binomial noise on ~850
//!   attachments is 3.3 %; the issue's tolerance, 10 %, is 3 of it.
//! - the geometric encounters: exactly the fines in the strips (only a
//!   fine that the radius's growth over one step swallows at the strip's
//!   edge can differ), 1 %.
//! - the release: every fine that attached is let go when its bubble
//!   bursts in the foam (an exact count).
//!
//! 2D, flow off (the bath still, its pressure hydrostatic), one-way bubbles
//! 5 mm across, fines 1.5 mm across (d_p / d_b = 0.3, coarse for fines and
//! past the d_p << d_b the formula was derived for, so that ~850 of 14,000
//! attach: E_c scales as (d_p / d_b)^2; the case checks the mechanics of
//! the model, not its physics) at E_a = 0.5.

use crate::cases::bubbles::{MU, P_AMBIENT, RHO, SIGMA, T_GAS, slag_material};
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::drag::{Liquid, loaded_terminal_speed};
use bubbles_dem::fines::collision_efficiency;
use bubbles_dem::{BubblePhase, DragLaw};
use sph_fluid::{Real, Scheme, Vector};
use std::time::Instant;

/// Attachments, encounters and releases.
pub const CASE: Case = Case {
    name: "flotation_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC_ATTACHED: &str = "|attached / sum of E_c E_a over the fines in the swept strips - 1|";
/// The issue's criterion (3 binomial standard deviations here).
const TOL_ATTACHED: Real = 0.10;
const METRIC_ENCOUNTERS: &str = "|encounters / fines within r_b + r_p of a path - 1|";
/// Geometry only: fines at a strip's edge within one step's growth of it.
const TOL_ENCOUNTERS: Real = 0.01;
const METRIC_RELEASED: &str =
    "fines that rode and are not free within 2 d_b of the surface once every bubble has burst";
/// A count: a fine is let go where its bubble bursts, in the foam at the
/// surface (its rim 1.5 d_b from its centre at most), and a neutral fine
/// then sinks ~0.5 mm in the 0.1 s left.
const TOL_RELEASED: Real = 0.0;
const METRIC_LOADED: &str =
    "|u / u_T - 1|, u_T where drag balances buoyancy less the riding fines' weight (3D)";
/// The balance is the model's own; what is left is the bubble's lag
/// behind its slowly changing terminal speed (its radius grows 0.1 % per
/// cm of rise; drag relaxation ~10 ms) and the filtered pressure's.
const TOL_LOADED: Real = 0.02;

const DX: Real = 0.004;
const WIDTH: Real = 0.12;
const DEPTH: Real = 0.07;
const BUBBLE_D: Real = 0.005;
const FINE_D: Real = 0.0015;
const E_A: Real = 0.5;
const BUBBLES: usize = 10;
const FINES: usize = 14_000;
/// The cloud's box, m: the bubbles reach their terminal speed below it.
const CLOUD_LO: [Real; 2] = [0.005, 0.02];
const CLOUD_HI: [Real; 2] = [0.115, 0.06];
/// Where the bubbles start, m.
const START_Y: Real = 0.005;

fn scene(end: Real) -> String {
    format!(
        r#"name = "flotation"
dimension = 2
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, -9.81]
[time]
end = {end}
dt_max = 1e-3
[bubbles]
two_way = false
coalescence = false
split = false
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
foam_lifetime = 0.05
lifetime_distribution = "fixed"
[bubbles.fines]
diameter = {FINE_D}
density = {RHO}
count = {FINES}
lo = [{}, {}]
hi = [{}, {}]
attachment_probability = {E_A}
{slag}[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [{WIDTH}, {DEPTH}]
[tank]
lo = [0.0, 0.0]
hi = [{WIDTH}, {top}]
"#,
        CLOUD_LO[0],
        CLOUD_LO[1],
        CLOUD_HI[0],
        CLOUD_HI[1],
        top = DEPTH + 0.03,
        slag = slag_material(20.0, ""),
    )
}

/// One bubble in a 3D still bath rising through a cloud of heavy fines.
fn loaded_scene() -> String {
    format!(
        r#"name = "loaded"
dimension = 3
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, 0.0, -9.81]
[time]
end = 1.0
dt_max = 1e-3
[bubbles]
two_way = false
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[bubbles.fines]
diameter = 0.001
density = {HEAVY}
count = 3000
lo = [0.014, 0.014, 0.015]
hi = [0.026, 0.026, 0.035]
attachment_probability = 1.0
{slag}[[fluid_block]]
material = "slag"
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.04, {LOADED_DEPTH}]
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.04, 0.1]
"#,
        slag = slag_material(20.0, ""),
    )
}

const HEAVY: Real = 7000.0;
const LOADED_DEPTH: Real = 0.08;
/// Where the loaded bubble's speed is read, m: 2 cm above the cloud.
const READ_AT: Real = 0.055;

/// The loaded bubble's rise speed against the balance with its riders.
fn loaded_rise() -> Row {
    let name = CASE.name;
    let started = Instant::now();
    let mut sim = match util::composition::<3>(&loaded_scene(), "loaded.toml") {
        Ok(s) => s,
        Err(e) => return failed(name, DX, METRIC_LOADED, TOL_LOADED, e),
    };
    let Some(ph) = sim.get_mut::<BubblePhase<3>>() else {
        return failed(
            name,
            DX,
            METRIC_LOADED,
            TOL_LOADED,
            "no bubble phase".into(),
        );
    };
    let z0 = 0.006;
    ph.add_bubble(
        Vector::<3>::new(0.0203, 0.0197, z0),
        Vector::<3>::zeros(),
        0.5 * BUBBLE_D,
        T_GAS,
        P_AMBIENT + RHO * 9.81 * (LOADED_DEPTH - z0),
        true,
    );
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return failed(name, DX, METRIC_LOADED, TOL_LOADED, e.to_string());
    }
    let mut read = None;
    while read.is_none() && sim.fluid.time < 1.0 {
        if let Err(e) = pyro_driver::compiled::step(&mut sim) {
            return failed(name, DX, METRIC_LOADED, TOL_LOADED, e.to_string());
        }
        let ph = sim
            .get::<BubblePhase<3>>()
            .expect("the scene has [bubbles]");
        if let (Some(b), Some(f)) = (ph.bubbles().first(), ph.fines())
            && b.position[2] > READ_AT
        {
            read = Some((b.clone(), f.riding(), f.config().clone()));
        }
    }
    let Some((b, riders, fines)) = read else {
        return failed(
            name,
            DX,
            METRIC_LOADED,
            TOL_LOADED,
            format!("the bubble did not reach z = {READ_AT} m"),
        );
    };
    let liquid = Liquid {
        density: b.liquid_density,
        viscosity: MU,
        surface_tension: SIGMA,
        gravity: 9.81,
    };
    let closure = DragLaw::default().closure();
    let lift = |load: Real| loaded_terminal_speed::<3>(closure, &liquid, b.radius, load);
    let weight = riders as Real * fines.volume() * (fines.density - liquid.density) * 9.81;
    let (loaded, free) = (lift(weight), lift(0.0));
    let u = b.slip.norm();
    row(
        name,
        DX,
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_LOADED,
        (u / loaded - 1.0).abs(),
        TOL_LOADED,
        format!(
            "{riders} fines of {HEAVY} kg/m^3 ride it: u = {u:.4} m/s against u_T = {loaded:.4} m/s ({free:.4} m/s unloaded) at d_b = {:.3} mm",
            2e3 * b.radius
        ),
    )
}

fn phase(s: &Scheme<2>) -> &BubblePhase<2> {
    s.get::<BubblePhase<2>>().expect("the scene has [bubbles]")
}

/// The bubbles' paths: x of each, m.
fn paths() -> Vec<Real> {
    let pitch = (CLOUD_HI[0] - CLOUD_LO[0]) / BUBBLES as Real;
    (0..BUBBLES)
        .map(|i| CLOUD_LO[0] + (i as Real + 0.5) * pitch)
        .collect()
}

fn run(_quick: bool) -> Vec<Row> {
    let mut rows = cloud();
    rows.push(loaded_rise());
    rows.extend(nucleation_on_fines());
    rows.extend(fines_on_a_plate());
    rows
}

const METRIC_INSIDE: &str = "deepest fine inside a fixed plate, (top + r_p - y) / dx, at any step";
/// A sample pushes a fine out to the pellet's share of 1/2; between
/// samples a settling fine moves at most FINE_SKIN h = 0.13 dx; the share's
/// first-order distance to its contour is off by ~0.1 dx on a lattice.
const TOL_INSIDE: Real = 0.25;
const METRIC_LANDED: &str = "fines over the plate not resting on it at the end";
const TOL_LANDED: Real = 0.0;
/// The plate's top, m, and its half width.
const PLATE_TOP: Real = 0.036;
const PLATE_HALF_W: Real = 0.03;

/// A still slag bath (flow off) with a fixed plate (a prescribed pellet at
/// rest, 60 x 12 mm) and 400 heavy fines (1 mm, 7000 kg/m^3) placed in
/// [lo, hi], run for 2 s.
fn plate_scene(lo: [Real; 2], hi: [Real; 2]) -> String {
    format!(
        r#"name = "fines_on_a_plate"
dimension = 2
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, -9.81]
[time]
end = 2.0
dt_max = 2e-3
[bubbles]
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[bubbles.fines]
diameter = {PLATE_FINE_D}
density = {HEAVY}
count = 400
lo = [{}, {}]
hi = [{}, {}]
attachment_probability = 1.0
{slag}[[material]]
name = "steel"
density = 7800.0
sound_speed = 20.0
[[pellet]]
material = "steel"
shape = {{ kind = "cuboid", half_extents = [{PLATE_HALF_W}, {PLATE_HALF_H}] }}
position = [0.06, {}]
motion = "prescribed"
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.12, 0.08]
[tank]
lo = [0.0, 0.0]
hi = [0.12, 0.1]
"#,
        lo[0],
        lo[1],
        hi[0],
        hi[1],
        PLATE_TOP - PLATE_HALF_H,
        slag = slag_material(20.0, ""),
    )
}

const PLATE_FINE_D: Real = 0.001;
const PLATE_HALF_H: Real = 0.006;
const METRIC_LEFT: &str = "fines placed inside the plate still deeper than 0.25 dx in it at 2 s";
const TOL_LEFT: Real = 0.0;
const METRIC_STRIDE: &str = "largest move of a fine in one step / dx, placed inside the plate";
/// A step moves a fine by its settling (15 um here) and at most one push
/// of the skin, 0.1 h = 0.13 dx (the share's distance read 14 dx at 1.5 dx
/// deep: uncapped, such a fine was thrown across the tank).
const TOL_STRIDE: Real = 0.25;

/// How deep the point `x` is inside the plate, m (negative: outside).
fn plate_depth(x: &Vector<2>) -> Real {
    let dx_ = PLATE_HALF_W - (x[0] - 0.06).abs();
    let dy = PLATE_HALF_H - (x[1] - (PLATE_TOP - PLATE_HALF_H)).abs();
    dx_.min(dy)
}

/// Heavy fines settling in a still bath (flow off) onto a fixed plate:
/// none may sink into it, and each comes to rest on its top, r_p above the
/// plate's sampled surface. Without the pellet's push they fell through it
/// (a fine inside a pellet found no bath and fell freely). And fines placed
/// inside the plate leave it in steps no longer than the skin.
fn fines_on_a_plate() -> Vec<Row> {
    let name = CASE.name;
    let r_p = 0.5 * PLATE_FINE_D;
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(
        &plate_scene([0.035, 0.04], [0.085, 0.05]),
        "fines_on_a_plate.toml",
    ) {
        Ok(s) => s,
        Err(e) => return vec![failed(name, DX, METRIC_INSIDE, TOL_INSIDE, e)],
    };
    let over = |x: &Vector<2>| (x[0] - 0.06).abs() < PLATE_HALF_W - 2.0 * r_p;
    let mut deepest = Real::NEG_INFINITY;
    let stepped = util::run_until(&mut sim, 2.0, |s| {
        for f in phase(s).fines().map_or(&[][..], |f| f.fines()) {
            if over(&f.position) && f.position[1] > PLATE_TOP - 2.0 * PLATE_HALF_H {
                deepest = deepest.max((PLATE_TOP + r_p - f.position[1]) / DX);
            }
        }
    });
    if let Err(e) = stepped {
        return vec![failed(name, DX, METRIC_INSIDE, TOL_INSIDE, e)];
    }
    let fines = phase(&sim).fines().map_or(&[][..], |f| f.fines());
    let resting = |y: Real| (y - (PLATE_TOP + r_p)).abs() <= TOL_INSIDE * DX;
    let above: Vec<_> = fines.iter().filter(|f| over(&f.position)).collect();
    let astray = above.iter().filter(|f| !resting(f.position[1])).count();
    let lowest = above
        .iter()
        .map(|f| f.position[1])
        .fold(Real::INFINITY, Real::min);
    let (n, steps, wall) = (
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
    );
    // Stokes: (rho_p - rho_l) g d^2 / (18 mu).
    let settling = (HEAVY - RHO) * 9.81 * PLATE_FINE_D.powi(2) / (18.0 * MU);
    let note = format!(
        "400 fines (1 mm, {HEAVY} kg/m^3, Stokes settling {:.1} mm/s) released 4-14 mm over a fixed 60 x 12 mm \
         plate in a still slag bath, 2 s: {} over it at the end, lowest at {:.2} mm (top + r_p = {:.2} mm)",
        1e3 * settling,
        above.len(),
        1e3 * lowest,
        1e3 * (PLATE_TOP + r_p)
    );
    let mut rows = vec![
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_INSIDE,
            deepest,
            TOL_INSIDE,
            note.clone(),
        ),
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_LANDED,
            if above.is_empty() {
                Real::INFINITY
            } else {
                astray as Real
            },
            TOL_LANDED,
            note,
        ),
    ];
    // Placed inside the plate (a cloud box overlapping a pellet).
    let started = Instant::now();
    let inside = plate_scene(
        [
            0.06 - PLATE_HALF_W + 0.002,
            PLATE_TOP - 2.0 * PLATE_HALF_H + 0.001,
        ],
        [0.06 + PLATE_HALF_W - 0.002, PLATE_TOP - 0.001],
    );
    let mut sim = match util::initialised::<2>(&inside, "fines_in_a_plate.toml") {
        Ok(s) => s,
        Err(e) => {
            rows.push(failed(name, DX, METRIC_LEFT, TOL_LEFT, e));
            return rows;
        }
    };
    let positions = |s: &Scheme<2>| -> Vec<Vector<2>> {
        phase(s).fines().map_or(Vec::new(), |f| {
            f.fines().iter().map(|f| f.position).collect()
        })
    };
    let mut last = positions(&sim);
    let mut stride: Real = 0.0;
    let stepped = util::run_until(&mut sim, 2.0, |s| {
        let now = positions(s);
        for (a, b) in now.iter().zip(&last) {
            stride = stride.max((a - b).norm() / DX);
        }
        last = now;
    });
    if let Err(e) = stepped {
        rows.push(failed(name, DX, METRIC_LEFT, TOL_LEFT, e));
        return rows;
    }
    let still_in = last
        .iter()
        .filter(|x| plate_depth(x) > TOL_INSIDE * DX)
        .count();
    let on_top = last.iter().filter(|x| resting(x[1]) && over(x)).count();
    let note = format!(
        "400 of the same fines placed inside the plate: {still_in} still inside at 2 s, {on_top} resting on its top"
    );
    let (n, steps, wall) = (
        sim.fluid.particles.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
    );
    rows.push(row(
        name,
        DX,
        n,
        steps,
        wall,
        METRIC_LEFT,
        still_in as Real,
        TOL_LEFT,
        note.clone(),
    ));
    rows.push(row(
        name,
        DX,
        n,
        steps,
        wall,
        METRIC_STRIDE,
        stride,
        TOL_STRIDE,
        note,
    ));
    rows
}

const METRIC_BELOW: &str = "births on 200 fines in 5 steps, 1 % below their threshold";
const METRIC_ABOVE: &str = "fines without a bubble after 5 steps, 1 % above their threshold";
/// The law has no tolerance: a fine either may nucleate or may not.
const TOL_SITES: Real = 0.0;
/// The threshold rows' cavity: its Laplace pressure sigma / r_c (2D) =
/// 0.44 p, so that the law's 1 % margin is the Laplace term's.
const CAVITY: Real = 1e-5;
const BAND: [Real; 2] = [0.03, 0.032];

/// A still 2D bath, C0 uniform, with 200 free fines in a thin band: each
/// is a nucleation site (`on_fines`), its threshold C_th = K (p_l +
/// sigma / r_c) at the liquid's pressure there (nucleation.rs).
fn fines_scene(concentration: Real) -> String {
    format!(
        r#"name = "fine_sites"
dimension = 2
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, -9.81]
[time]
end = 1.0
dt_max = 1e-5
[dissolved_gas]
ambient_pressure = {P_AMBIENT}
temperature = {T_GAS}
[bubbles]
two_way = false
mass_transfer = true
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[bubbles.nucleation]
cavity_radius = {CAVITY}
site_density = 1.0
on_walls = false
on_pellets = false
on_fines = true
[bubbles.fines]
diameter = 1e-4
density = {RHO}
count = 200
lo = [0.01, {}]
hi = [0.05, {}]
attachment_probability = 1.0
{slag}[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.06, {FINE_BATH}]
dissolved_gas = {concentration}
[tank]
lo = [0.0, 0.0]
hi = [0.06, 0.08]
"#,
        BAND[0],
        BAND[1],
        slag = slag_material(
            20.0,
            &format!(
                "gas_diffusivity = 1e-9\nsolubility = {{ law = \"henry\", constant = {} }}\n",
                1.0 / P_AMBIENT
            )
        ),
    )
}

const FINE_BATH: Real = 0.06;

/// No fine nucleates 1 % below the lowest threshold of the band (its
/// top: the least pressure), every one 1 % above the highest (its floor),
/// each carried off by its bubble.
fn nucleation_on_fines() -> Vec<Row> {
    let name = CASE.name;
    let threshold =
        |y: Real| (P_AMBIENT + RHO * 9.81 * (FINE_BATH - y) + SIGMA / CAVITY) / P_AMBIENT;
    let mut rows = Vec::new();
    for (c0, metric) in [
        (0.99 * threshold(BAND[1]), METRIC_BELOW),
        (1.01 * threshold(BAND[0]), METRIC_ABOVE),
    ] {
        let started = Instant::now();
        let mut sim = match util::initialised::<2>(&fines_scene(c0), "fine_sites.toml") {
            Ok(s) => s,
            Err(e) => {
                rows.push(failed(name, DX, metric, TOL_SITES, e));
                continue;
            }
        };
        let mut error = None;
        for _ in 0..5 {
            if let Err(e) = pyro_driver::compiled::step(&mut sim) {
                error = Some(e.to_string());
                break;
            }
        }
        if let Some(e) = error {
            rows.push(failed(name, DX, metric, TOL_SITES, e));
            continue;
        }
        let ph = phase(&sim);
        let (born, riding) = ph
            .fines()
            .map_or((0, 0), |f| (f.counts().nucleations, f.riding()));
        let below = metric == METRIC_BELOW;
        let miss = if below {
            born as Real
        } else {
            (200 - born.min(200)) as Real
        };
        rows.push(row(
            name,
            DX,
            sim.fluid.particles.len(),
            sim.fluid.step,
            started.elapsed().as_secs_f64(),
            metric,
            miss,
            TOL_SITES,
            format!(
                "C0 = {c0:.5} mol/m^3 (C_th = {:.5} to {:.5} over the band); {born} bubbles born on fines, {riding} fines riding",
                threshold(BAND[1]),
                threshold(BAND[0])
            ),
        ));
    }
    rows
}

/// The row of bubbles through the cloud.
fn cloud() -> Vec<Row> {
    let name = CASE.name;
    let started = Instant::now();
    // The bubbles reach the surface at ~0.6 s and burst 0.05 s later.
    let t_end = 2.0;
    let mut sim = match util::composition::<2>(&scene(t_end), "flotation.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(name, DX, METRIC_ATTACHED, TOL_ATTACHED, e)],
    };
    let Some(ph) = sim.get_mut::<BubblePhase<2>>() else {
        return vec![failed(
            name,
            DX,
            METRIC_ATTACHED,
            TOL_ATTACHED,
            "no bubble phase".into(),
        )];
    };
    for &x in &paths() {
        let p = P_AMBIENT + RHO * 9.81 * (DEPTH - START_Y);
        ph.add_bubble(
            Vector::<2>::new(x, START_Y),
            Vector::<2>::zeros(),
            0.5 * BUBBLE_D,
            T_GAS,
            p,
            true,
        );
    }
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(
            name,
            DX,
            METRIC_ATTACHED,
            TOL_ATTACHED,
            e.to_string(),
        )];
    }
    let fines0: Vec<Vector<2>> = phase(&sim)
        .fines()
        .map(|f| f.fines().iter().map(|f| f.position).collect())
        .unwrap_or_default();
    // Each bubble's (height, radius, |slip|) as it rises, to the cloud's top.
    let mut tracks: Vec<Vec<(Real, Real, Real)>> = vec![Vec::new(); BUBBLES];
    let mut passed_at = None;
    // Every fine that rode a bubble at the end of some step.
    let mut rode: std::collections::BTreeSet<u64> = std::collections::BTreeSet::new();
    let mut result = Ok(());
    while sim.fluid.time < t_end && phase(&sim).counts().bursts < BUBBLES as u64 {
        if let Err(e) = pyro_driver::compiled::step(&mut sim) {
            result = Err(e.to_string());
            break;
        }
        let s = &sim;
        if let Some(f) = phase(s).fines() {
            rode.extend(
                f.fines()
                    .iter()
                    .filter(|f| f.carrier.is_some())
                    .map(|f| f.id),
            );
        }
        let bubbles = phase(s).bubbles();
        for b in bubbles {
            let k = (b.id - 1) as usize;
            if k < BUBBLES {
                tracks[k].push((b.position[1], b.radius, b.slip.norm()));
            }
        }
        if passed_at.is_none()
            && bubbles
                .iter()
                .all(|b| b.position[1] - b.radius > CLOUD_HI[1] + FINE_D)
        {
            passed_at = Some(phase(s).fines().map_or(Default::default(), |f| f.counts()));
        }
    }
    if let Err(e) = result {
        return vec![failed(name, DX, METRIC_ATTACHED, TOL_ATTACHED, e)];
    }
    let Some(counts) = passed_at else {
        return vec![failed(
            name,
            DX,
            METRIC_ATTACHED,
            TOL_ATTACHED,
            format!("the bubbles had not all passed the cloud by t = {t_end} s"),
        )];
    };
    // The expectation from the tracks.
    let mut in_strips = 0usize;
    let mut expected = 0.0;
    for (k, &x) in paths().iter().enumerate() {
        let track = &tracks[k];
        if track.len() < 2 {
            return vec![failed(
                name,
                DX,
                METRIC_ATTACHED,
                TOL_ATTACHED,
                format!("bubble {k} has no track"),
            )];
        }
        let ys: Vec<Real> = track.iter().map(|t| t.0).collect();
        let at = |y: Real, f: fn(&(Real, Real, Real)) -> Real| {
            let vals: Vec<Real> = track.iter().map(f).collect();
            util::interp(&ys, &vals, y)
        };
        for f in &fines0 {
            let r = at(f[1], |t| t.1);
            if (f[0] - x).abs() > r + 0.5 * FINE_D {
                continue;
            }
            in_strips += 1;
            let slip = at(f[1], |t| t.2);
            let re = RHO * slip * 2.0 * r / MU;
            expected += collision_efficiency(FINE_D, 2.0 * r, re) * E_A;
        }
    }
    let end = phase(&sim)
        .fines()
        .map(|f| (f.counts(), f.riding()))
        .unwrap_or_default();
    let (final_counts, riding) = end;
    let bursts = phase(&sim).counts().bursts;
    let (astray, lowest) = phase(&sim).fines().map_or((usize::MAX, Real::NAN), |f| {
        let rode: Vec<_> = f.fines().iter().filter(|f| rode.contains(&f.id)).collect();
        let astray = rode
            .iter()
            .filter(|f| f.carrier.is_some() || (f.position[1] - DEPTH).abs() > 2.0 * BUBBLE_D)
            .count();
        let lowest = rode
            .iter()
            .map(|f| f.position[1])
            .fold(Real::INFINITY, Real::min);
        (astray, lowest)
    });
    let (r_mid, slip_mid) = {
        let t = &tracks[0];
        let y = 0.5 * (CLOUD_LO[1] + CLOUD_HI[1]);
        let ys: Vec<Real> = t.iter().map(|t| t.0).collect();
        let rs: Vec<Real> = t.iter().map(|t| t.1).collect();
        let vs: Vec<Real> = t.iter().map(|t| t.2).collect();
        (util::interp(&ys, &rs, y), util::interp(&ys, &vs, y))
    };
    let re_mid = RHO * slip_mid * 2.0 * r_mid / MU;
    let particles = sim.fluid.particles.len();
    let steps = sim.fluid.step;
    let wall = started.elapsed().as_secs_f64();
    vec![
        row(
            name,
            DX,
            particles,
            steps,
            wall,
            METRIC_ATTACHED,
            (counts.attachments as Real / expected - 1.0).abs(),
            TOL_ATTACHED,
            format!(
                "{} attached against {expected:.1} expected ({} fines in the strips of {BUBBLES} bubbles); mid-cloud d_b = {:.3} mm, u = {slip_mid:.4} m/s, Re_b = {re_mid:.2}, E_c = {:.4}, E_a = {E_A}",
                counts.attachments,
                in_strips,
                2e3 * r_mid,
                collision_efficiency(FINE_D, 2.0 * r_mid, re_mid)
            ),
        ),
        row(
            name,
            DX,
            particles,
            steps,
            wall,
            METRIC_ENCOUNTERS,
            (counts.encounters as Real / in_strips as Real - 1.0).abs(),
            TOL_ENCOUNTERS,
            format!(
                "{} encounters, {in_strips} fines in the strips",
                counts.encounters
            ),
        ),
        row(
            name,
            DX,
            particles,
            steps,
            wall,
            METRIC_RELEASED,
            if bursts as usize == BUBBLES && !rode.is_empty() {
                astray as Real
            } else {
                Real::INFINITY
            },
            TOL_RELEASED,
            format!(
                "{bursts} of {BUBBLES} bubbles burst by t = {t_end} s; {} released of {} attached, {riding} riding; of the {} that rode, {astray} astray, lowest at {lowest:.4} m (surface {DEPTH} m)",
                final_counts.releases,
                final_counts.attachments,
                rode.len()
            ),
        ),
    ]
}
