//! Bubbles breaking in shear (behaviour 6 of the paper's list).
//!
//! References:
//! - viscous breakup in simple shear at a low viscosity ratio lambda: the
//!   critical capillary number Ca_c = mu_l gamma r / sigma = 0.0541
//!   lambda^(-2/3) (Hinch & Acrivos 1980): 17.9 for CO in slag. In a bath
//!   sheared at gamma = 5,000 1/s that is r_c = 5.36 mm; bubbles 5 % below
//!   it must stay whole and bubbles 5 % above must break, into two equal
//!   daughters that keep the moles and the gas's momentum.
//! - turbulent breakup: Hinze's (1955) largest stable diameter
//!   d_max = 0.725 (sigma / rho_l)^(3/5) epsilon^(-2/5), here at epsilon
//!   = 0.15 W/kg in a still bath (d_max = 8.1 mm): 5 % below whole, 5 %
//!   above broken.
//!
//! The shear is imposed on a still bath (`physics.flow = false`, the
//! particles keep their velocities u = (gamma (z - z0), 0, 0)), so the
//! shear the bubbles read is the kernel gradient of a known field; its
//! error is a row of its own.

use crate::cases::bubbles::{MU, P_AMBIENT, RHO, SIGMA, T_GAS};
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::breakup::{critical_capillary, hinze_diameter};
use bubbles_dem::{BubblePhase, BubbleState};
use sph_fluid::{Real, Scheme, Vector};
use std::time::Instant;

/// The viscous and turbulent thresholds.
pub const CASE: Case = Case {
    name: "bubble_breakup_3d",
    order: None,
    full_only: false,
    run,
};

const METRIC_SHEAR: &str = "max |gamma_dot at the bubbles / gamma - 1| (kernel gradient)";
/// The kernel gradient of a linear field in difference form off the
/// lattice, at a share of smoothing 2 r ~ 2 dx: its first moment is -I
/// within ~1e-3 (measured 4e-5). Far under the 5 % margin of the threshold
/// rows, so that those decide on the law alone.
const TOL_SHEAR: Real = 1e-3;
const METRIC_WRONG: &str = "bubbles on the wrong side of the threshold / bubbles";
/// The law has no tolerance.
const TOL_WRONG: Real = 0.0;
const METRIC_KEPT: &str = "max |moles after - before| / before, |daughters' volume ratio - 1|";
/// A split halves the moles exactly: round-off. (That it copies the
/// velocity, keeping the gas's momentum, is a unit test: here the drag
/// changes the velocities over the steps.)
const TOL_KEPT: Real = 1e-12;

const DX: Real = 0.005;
const L: Real = 0.08;
const MU_GAS: Real = 5e-5;
const GAMMA: Real = 5000.0;
const EPSILON: Real = 0.15;

fn scene(turbulent: bool) -> String {
    let eps = if turbulent {
        format!("turbulent_dissipation = {EPSILON}\n")
    } else {
        String::new()
    };
    format!(
        r#"name = "breakup"
dimension = 3
[domain]
lo = [0.0, 0.0, 0.0]
hi = [{L}, {L}, {L}]
periodic = [true, true, false]
[particles]
spacing = {DX}
[physics]
flow = false
gravity = [0.0, 0.0, 0.0]
[time]
end = 1.0
dt_max = 1e-6
[bubbles]
two_way = false
temperature = {T_GAS}
surface_tension = {SIGMA}
ambient_pressure = {P_AMBIENT}
[bubbles.breakup]
gas_viscosity = {MU_GAS}
{eps}[[material]]
name = "slag"
density = {RHO}
viscosity = {MU}
sound_speed = 20.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0, 0.0]
hi = [{L}, {L}, {L}]
"#
    )
}

fn phase(s: &Scheme<3>) -> &BubblePhase<3> {
    s.get::<BubblePhase<3>>().expect("the scene has [bubbles]")
}

fn run(_quick: bool) -> Vec<Row> {
    let r_viscous = critical_capillary(MU_GAS / MU) * SIGMA / (MU * GAMMA);
    let r_turbulent = 0.5 * hinze_diameter(1.17, SIGMA, RHO, EPSILON);
    let mut rows = thresholds(false, r_viscous);
    rows.extend(thresholds(true, r_turbulent));
    rows
}

/// Four bubbles at z0 = L/2, two 5 % below `r_c` and two 5 % above, in the
/// shear (or, turbulent, in a still bath); three steps.
fn thresholds(turbulent: bool, r_c: Real) -> Vec<Row> {
    let name = CASE.name;
    let label = if turbulent { "turbulent" } else { "viscous" };
    let started = Instant::now();
    let mut sim = match util::composition::<3>(&scene(turbulent), "breakup.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(name, DX, METRIC_WRONG, TOL_WRONG, e)],
    };
    let z0 = 0.5 * L;
    if !turbulent {
        let p = &mut sim.fluid.particles;
        for a in 0..p.len() {
            p.velocity[a] = Vector::<3>::new(GAMMA * (p.position[a][2] - z0), 0.0, 0.0);
        }
    }
    // At the corners of a square 0.5 L wide, off the lattice.
    let sizes = [0.95, 1.05, 0.95, 1.05];
    let Some(ph) = sim.get_mut::<BubblePhase<3>>() else {
        return vec![failed(
            name,
            DX,
            METRIC_WRONG,
            TOL_WRONG,
            "no bubble phase".into(),
        )];
    };
    for (i, f) in sizes.iter().enumerate() {
        let (x, y) = (0.23 + 0.5 * (i % 2) as Real, 0.27 + 0.5 * (i / 2) as Real);
        let at = Vector::<3>::new(x * L, y * L, z0 + 0.0013);
        ph.add_bubble(at, Vector::<3>::zeros(), f * r_c, T_GAS, P_AMBIENT, true);
    }
    let before: Vec<(u64, Real, Real)> = phase(&sim)
        .bubbles()
        .iter()
        .map(|b| (b.id, b.moles, b.radius))
        .collect();
    let n0 = moles(phase(&sim));
    if let Err(e) = pyro_driver::compiled::initialise(&mut sim) {
        return vec![failed(name, DX, METRIC_WRONG, TOL_WRONG, e.to_string())];
    }
    let mut steps = 0u64;
    let mut shear_error = 0.0f64;
    let result = util::run_until(&mut sim, 3e-6 - 1e-12, |s| {
        steps += 1;
        if !turbulent && steps == 1 {
            for rate in phase(s).strain_rates() {
                shear_error = shear_error.max((rate / GAMMA - 1.0).abs());
            }
        }
    });
    if let Err(e) = result {
        return vec![failed(name, DX, METRIC_WRONG, TOL_WRONG, e)];
    }
    let bubbles = phase(&sim).bubbles();
    // Each original: broken iff above; the daughters equal.
    let (mut wrong, mut ratio) = (0usize, 0.0f64);
    for (k, (id, _, r0)) in before.iter().enumerate() {
        let above = sizes[k] > 1.0;
        let whole = bubbles
            .iter()
            .any(|b| b.id == *id && (b.radius / r0 - 1.0).abs() < 0.1);
        if above == whole {
            wrong += 1;
        }
        if above && !whole {
            // The parent keeps its id; its sister is the newest near it.
            let parent = bubbles.iter().find(|b| b.id == *id);
            let sister = bubbles
                .iter()
                .filter(|b| b.id > before.last().map_or(0, |x| x.0))
                .min_by(|a, b| {
                    let d = |x: &bubbles_dem::Bubble<3>| {
                        parent.map_or(Real::MAX, |p| (x.position - p.position).norm())
                    };
                    d(a).total_cmp(&d(b))
                });
            if let (Some(p), Some(s)) = (parent, sister) {
                ratio = ratio.max((p.volume() / s.volume() - 1.0).abs());
            } else {
                ratio = Real::INFINITY;
            }
        }
    }
    let kept = ((moles(phase(&sim)) - n0).abs() / n0).max(ratio);
    let all_submerged = bubbles.iter().all(|b| b.state == BubbleState::Submerged);
    let wall = started.elapsed().as_secs_f64();
    let n = sim.fluid.particles.len();
    let note = format!(
        "{label}: r_c = {:.3} mm, 4 bubbles at 0.95 and 1.05 r_c; {} bubbles after {steps} steps{}",
        r_c * 1e3,
        bubbles.len(),
        if all_submerged {
            ""
        } else {
            " (some left the bath)"
        }
    );
    let mut rows = vec![
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_WRONG,
            wrong as Real / sizes.len() as Real,
            TOL_WRONG,
            note.clone(),
        ),
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_KEPT,
            kept,
            TOL_KEPT,
            note.clone(),
        ),
    ];
    if !turbulent {
        rows.insert(
            0,
            row(
                name,
                DX,
                n,
                steps,
                wall,
                METRIC_SHEAR,
                shear_error,
                TOL_SHEAR,
                note,
            ),
        );
    }
    rows
}

fn moles(ph: &BubblePhase<3>) -> Real {
    ph.bubbles().iter().map(|b| b.moles).sum()
}
