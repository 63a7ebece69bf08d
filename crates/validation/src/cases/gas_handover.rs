//! The continuum-to-discrete hand-over (`[bubbles.from_continuum]`): gas
//! made faster than the continuum can carry it becomes bubbles, so the
//! bath vents what it is given.
//!
//! Set-up: a 2D slag bath 60 mm wide and deep, filled at the start with
//! continuum gas at eps = 0.29 (just under its largest fraction, 0.3) that
//! rises at a constant slip u_s = 0.05 m/s, and a lance over the whole
//! width 10-15 mm above the floor that injects Q = 0.0128 mol/(s m). The
//! continuum at its largest fraction carries at most
//! eps_max u_s W / V_m = 0.3 x 0.05 x 0.06 / 0.143 = 6.3e-3 mol/(s m)
//! (Kynch flux; V_m the molar volume at 1773 K and ~1.03e5 Pa), half of Q:
//! without the hand-over the rest is held at the lance and piles up
//! (measured, this bath without `[bubbles.from_continuum]`: the vented
//! rate over 1-3 s was 0.40 Q, and the held gas grew from 8.4e-3 to
//! 2.4e-2 mol/m). With it, the held gas becomes 5 mm bubbles that rise
//! and burst at the surface (the held gas stayed at 1.2e-3 mol/m).
//!
//! References:
//! - mass balance at steady state: once the bath has settled (the bubbles'
//!   transit and the foam's 0.05 s lifetime take well under 1 s) the
//!   vented rate, continuum plus bursts, equals Q. The rate is the
//!   least-squares slope of the cumulative vented gas from 1 s to the end
//!   (5 s; 8 s in the full ladder); the tolerance, 5 %. Bursts come
//!   in lumps: a 15 mm coalesced bubble holds ~1e-3 mol, 2.3 % of the
//!   quick window's gas. Measured 0.7 % low at c0 = 12 m/s once the gassy
//!   bath started in balance (2026-12-23); before, its floor started at
//!   6x the mixture's weight, the bath sloshed, its inventory crept up by
//!   ~3 % of the window's gas, and the rate was 3.9 % low at c0 = 20 m/s
//!   and 4.2 % at 12. If another change moves it past 5 %, lengthen the
//!   run, not the tolerance. Over 1-3 s the rate read 0.7-4.9 % from one
//!   round-off change to the next, and 9.1 % with the tank's third wall
//!   layer gone (2026-12-24), where 1-6 s read 1.1 %: the 2 s window's
//!   lumps, not a bias, so the quick run became 5 s. At the split's gassy
//!   default (0.5 here, from 0.9; 2026-12-24 late) the 1-5 s rate read
//!   0.29 % off; 1.3 % since the split's 16 h ramp (2026-12-25).
//! - the ledger across the forms (pyro_driver::gas_ledger): made =
//!   continuum + bubbles + vented, each term its model's own, to
//!   round-off; and the moles the continuum gave equal those the bubbles
//!   took, counted apart on each side, with nothing overdrawn.

use crate::cases::gas_transport::slag_bath;
use crate::harness::{Case, failed, row};
use crate::report::Row;
use crate::util;
use bubbles_dem::BubblePhase;
use gas_continuum::GasTransport;
use sph_fluid::{Real, Scheme};
use std::time::Instant;

/// The vented rate and the ledgers with the hand-over on.
pub const CASE: Case = Case {
    name: "gas_handover_2d",
    order: None,
    full_only: false,
    run,
};

const METRIC_RATE: &str = "|vented rate / generated rate - 1| from 1 s to the end (5 s; full 8 s)";
/// The criterion.
const TOL_RATE: Real = 0.05;
const METRIC_LEDGER: &str = "|made - continuum - bubbles - vented| / made, moles";
/// Every mole moves between the forms: round-off only.
const TOL_LEDGER: Real = 1e-12;
const METRIC_HANDED: &str = "(|given - taken| + overdrawn) / taken, continuum to bubbles, moles";
/// Two sums of the same moles: round-off only.
const TOL_HANDED: Real = 1e-12;

/// The floor of a bath with two-way bubbles holds (the wall guard,
/// `sph_fluid::FluidSystem::set_solid_walls`).
pub const CASE_FLOOR: Case = Case {
    name: "gas_handover_floor_2d",
    order: None,
    full_only: false,
    run: run_floor,
};

const DX: Real = 0.0025;
const RATE: Real = 0.0128;
const START: Real = 1.0;
/// The end of the quick run, s; the full ladder's averages 7 s.
const END_QUICK: Real = 5.0;
const END_FULL: Real = 8.0;

/// The bath at its default hydrostatic split, 0.5 for its
/// models (`pyro_driver::assemble::particles::split_fraction`): its
/// columns hold gas up to the bubbles' cap, `bubbles.max_fraction` = 0.5
/// (the continuum's 0.3 plus the two-way bubbles' volume), and the split
/// leaves p - p_ref >= 0 only where a column's mean gas fraction is below
/// 1 - fraction: at the former default 0.9 p - p_ref went negative in the
/// lower bath and the floor's wall rows pulled (put-backs to 3 s: 37,397
/// at 0.9, 10,041 at 0.5, 5,765 with the split off; 902 with one-way
/// bubbles at 0.9). (At dx 4 mm, the floor case's bath, the split made no
/// difference: another cause, docs/references.md.)
fn scene(end: Real) -> String {
    scene_at(DX, 12.0, end)
}

fn scene_at(dx: Real, c0: Real, end: Real) -> String {
    let models = format!(
        "[gas]\nclosure = \"constant_slip\"\nrise_speed = 0.05\ntemperature = 1773.0\n\
         [[gas_source]]\nlo = [0.0, 0.01]\nhi = [0.06, 0.015]\nrate = {RATE}\n\
         [bubbles]\nfoam_lifetime = 0.05\nlifetime_distribution = \"fixed\"\n\
         [bubbles.from_continuum]\ndiameter = 0.005"
    );
    // c0 12 m/s: 15x sqrt(g H) of the 60 mm bath and ~100x a 5 mm
    // bubble's rise (0.11 m/s); 40 % fewer steps than the other slag baths' SLAG_C0, 20 m/s.
    slag_bath(
        "gas_handover",
        dx,
        (0.5, c0),
        end,
        [0.06, 0.06],
        [0.06, 0.12],
        &models,
        "gas_fraction = 0.29",
        "",
    )
}

/// Cumulative vented gas, continuum and bursts, mol/m.
fn vented(sim: &Scheme<2>) -> Real {
    let continuum = sim
        .get::<GasTransport<2>>()
        .map_or(Real::NAN, |g| g.ledger.vented);
    let bubbles = sim
        .get::<BubblePhase<2>>()
        .map_or(Real::NAN, |b| b.ledger().vented);
    continuum + bubbles
}

/// The least-squares slope of y over t.
fn slope(samples: &[(Real, Real)]) -> Real {
    let n = samples.len() as Real;
    let (mt, my) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, y)| (a + t / n, b + y / n));
    let (num, den) = samples.iter().fold((0.0, 0.0), |(a, b), &(t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt) * (t - mt))
    });
    num / den
}

fn run(quick: bool) -> Vec<Row> {
    let end = if quick { END_QUICK } else { END_FULL };
    let name = CASE.name;
    let started = Instant::now();
    let mut sim = match util::initialised::<2>(&scene(end), "gas_handover.toml") {
        Ok(s) => s,
        Err(e) => return vec![failed(name, DX, METRIC_RATE, TOL_RATE, e)],
    };
    let mut samples = Vec::new();
    let mut next = START;
    let stepped = util::run_until(&mut sim, end, |s| {
        if s.fluid.time >= next {
            samples.push((s.fluid.time, vented(s)));
            next += 0.01;
        }
    });
    if let Err(e) = stepped {
        return vec![failed(name, DX, METRIC_RATE, TOL_RATE, e)];
    }
    let wall = started.elapsed().as_secs_f64();
    let (n, steps) = (sim.fluid.particles.len(), sim.fluid.step);
    let rate = slope(&samples);
    let (Some(g), Some(b), Some(l)) = (
        sim.get::<GasTransport<2>>(),
        sim.get::<BubblePhase<2>>(),
        pyro_driver::gas_ledger::gas_across_forms(&sim),
    ) else {
        return vec![failed(
            name,
            DX,
            METRIC_RATE,
            TOL_RATE,
            "the scene lacks a gas model".into(),
        )];
    };
    let (given, taken) = (g.ledger.to_bubbles, b.ledger().from_continuum);
    let counts = b.counts();
    vec![
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_RATE,
            (rate / RATE - 1.0).abs(),
            TOL_RATE,
            format!(
                "60 x 60 mm slag bath at eps 0.29, u_s 0.05 m/s, lance Q = {RATE} mol/(s m), twice the continuum's \
                 6.3e-3; vented {rate:.4e} mol/(s m) over {START}-{end} s; {} bubbles handed over, {} coalescences, \
                 {} bursts; hydrostatic split {}, {} wall-guard put-backs in {steps} steps",
                counts.handovers,
                counts.coalescences,
                counts.bursts,
                sim.fluid
                    .config
                    .hydrostatic_split
                    .map_or(0.0, |h| h.fraction),
                sim.fluid.wall_guard_moves()
            ),
        ),
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_LEDGER,
            l.error().abs() / l.made,
            TOL_LEDGER,
            format!(
                "made {:.4e} mol/m = continuum {:.4e} + bubbles {:.4e} + vented {:.4e} (error {:.1e})",
                l.made,
                l.continuum,
                l.bubbles,
                l.vented,
                l.error()
            ),
        ),
        row(
            name,
            DX,
            n,
            steps,
            wall,
            METRIC_HANDED,
            ((given - taken).abs() + g.ledger.overdrawn) / taken,
            TOL_HANDED,
            format!(
                "the continuum gave {given:.6e} mol/m, the bubbles took {taken:.6e}, overdrawn {:.1e}",
                g.ledger.overdrawn
            ),
        ),
    ]
}

const METRIC_FLOOR: &str = "fluid particles outside the tank, dx 4 mm, c0 20 m/s, to 2.5 s";

/// The hand-over bath at dx = 4 mm and c0 = 20 m/s, where a particle left
/// through the floor before the wall guard: at 1.79 s with the build of
/// 2026-12-24 before it (`pyro run` of this scene to 5.4 s; at 5.37 s and
/// 2.71 s in earlier sessions' builds, the run being chaotic). With the
/// guard the same run reaches 5.4 s, the guard putting back ~3 particles
/// a step: the floor is soft under the lance's swelling at 15 particles
/// of depth (an open question, not a passed one). Tolerance: none may leave.
fn run_floor(_quick: bool) -> Vec<Row> {
    let (dx, end) = (0.004, 2.5);
    let name = CASE_FLOOR.name;
    let started = Instant::now();
    let run = util::initialised::<2>(&scene_at(dx, 20.0, end), "gas_handover_floor.toml")
        .and_then(|mut sim| util::run_until(&mut sim, end, |_| {}).map(|()| sim));
    let sim = match run {
        Ok(sim) => sim,
        Err(e) => return vec![failed(name, dx, METRIC_FLOOR, 0.0, e)],
    };
    let p = &sim.fluid.particles;
    let outside = (0..p.len())
        .filter(|&a| p.kind[a] == sph_fluid::ParticleKind::Fluid)
        .filter(|&a| {
            let x = p.position[a];
            !(0.0..=0.06).contains(&x[0]) || x[1] < 0.0
        })
        .count();
    vec![row(
        name,
        dx,
        p.len(),
        sim.fluid.step,
        started.elapsed().as_secs_f64(),
        METRIC_FLOOR,
        outside as Real,
        0.0,
        format!(
            "{} wall-guard put-backs in {} steps",
            sim.fluid.wall_guard_moves(),
            sim.fluid.step
        ),
    )]
}
