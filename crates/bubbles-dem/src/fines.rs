//! Flotation of fines (`[bubbles.fines]`, behaviour 5 of the paper's
//! list): small solid particles suspended in the bath, carried by it and
//! settling through it, that stick to the bubbles they meet, ride them
//! (adding their weight) and drop off when their bubble bursts.
//!
//! A fine is a sphere of diameter d_p and density rho_p, far smaller than
//! the bath's spacing. Its motion is one-way: the bath drags it, it does
//! not push the bath (a dilute cloud: at 0.2 % solids by volume the bath
//! would feel a 0.2 % change of its weight, within the WCSPH density
//! error). Its equation, with the liquid's velocity u interpolated at it
//! and phi the bath's kernel sum there (1 inside, ~0.5 at the surface),
//!
//!   (rho_p + C_A phi rho_l) dv/dt = (rho_p - phi rho_l) g
//!                                   + 18 mu f(Re_p) / d_p^2 (u - v),
//!
//! Stokes drag with the Schiller-Naumann factor f = 1 + 0.15 Re_p^0.687 and
//! the added mass C_A = 1/2 of a sphere, is stepped exactly over a step with
//! u, f and phi held, so a fine whose response time is 1e-5 s needs no
//! smaller step: v relaxes to u plus its settling velocity. (A fine lighter
//! than the bath floats where phi = rho_p / rho_l.) Walls push it out, and
//! take its velocity into them. So do pellets, seen through their SPH
//! particles: the pellets' share s of the kernel sum at a fine is 1/2 on a
//! pellet's surface, and a sample that finds the fine's surface past it
//! (s - 1/2) / |grad s| + r_p > 0 moves it out along -grad s by that much,
//! at most the skin a sample (case flotation_2d: fines settling onto a
//! fixed plate rest on it, the deepest 0.03 dx in; fines placed inside it
//! leave it). A fine inside a pellet out of the bath's reach moves with
//! the pellet until a sample reaches the bath.
//!
//! The encounter: the bubbles are under the bath's spacing too, so the
//! bath does not resolve the flow around them. A fine's path relative to
//! a bubble is taken straight over a step, and a fine meets a bubble when
//! that path enters the sphere of radius r_b + r_p around it (the geometric
//! encounter, the swept volume pi (r_b + r_p)^2 per unit of relative path).
//! A real bubble's flow deflects most fines around it: of those in its
//! swept tube, only the fraction E_c (the collision efficiency) touches it,
//! and of those that touch, only E_a (the attachment efficiency) thins
//! the film between them to rupture within the contact time and sticks.
//! So an encounter attaches with probability E_c E_a, drawn from the
//! phase's seeded stream. E_c is that of Yoon and Luttrell (1989) for the
//! intermediate Reynolds numbers of bubbles in flotation,
//!
//!   E_c = (3/2 + 4 Re_b^0.72 / 15) (d_p / d_b)^2,   Re_b = rho_l |u - v_b| d_b / mu,
//!
//! (from the stream function of a sphere between the Stokes and potential
//! flows; at most 1). E_a depends on the fines' surface (hydrophobicity,
//! the film's induction time) and is the scene's `attachment_probability`.
//!
//! A fine that attached sits on its bubble's surface where it met it and
//! moves with it. Its weight less its buoyancy, (rho_p - phi rho_l) V_p g,
//! and its mass join the bubble's equation (phase.rs); the bath takes the
//! reaction as it takes the bubble's other forces, so bath plus bubbles
//! keep their momentum as before, the riders' weight an outside force on
//! them. A fine's own momentum is outside that budget (one-way): caught,
//! it takes its bubble's velocity, and a merge weighs the velocities by
//! the gas as before, not by the riders. A merged bubble keeps
//! the fines of both; a split one leaves them on the daughter that keeps
//! its identity. When its bubble bursts (or dissolves) the fine is let go
//! where it is, at its bubble's velocity: free again, it settles back into
//! the bath unless it floats.
//!
//! In 2D a fine stands for one sphere per metre of depth, as a bubble's
//! gas is per metre: its motion is a sphere's, E_c is the sphere's (a 2D
//! bubble is a cylinder; the formula is not re-derived for it), and the
//! swept width of an encounter is 2 (r_b + r_p).

use crate::bubble::{Bubble, BubbleState};
use crate::grid::CellGrid;
use crate::share::{particle_grid, support_of};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_fluid::config::{boxed, finite_positive};
use sph_fluid::{
    ConfigError, GAS_FRACTION_FIELD, ParticleKind, PhaseTable, Real, SolidContact, SolidsQuery,
    StepContext, Vector,
};
use sph_kernels::{Dim, Domain, Kernel, Space, WendlandC2};
use std::collections::HashMap;

/// The added-mass coefficient of a sphere, 1.
pub const FINE_ADDED_MASS: Real = 0.5;

/// At most this many fines in a run (their frames and checkpoints grow
/// with them: 1e6 fines are ~60 MB a frame).
pub const MAX_FINES: usize = 1_000_000;

/// Mixed into the phase's seed for the fines' placement and for the
/// attachment draws, two streams of their own.
const PLACEMENT_STREAM: u64 = 0x00f1_9e50_1ace;
const DRAW_STREAM: u64 = 0x000f_19e5_d4a3;

/// How far a fine and the bath's particles may move apart, as a share of
/// h, before the bath is sampled at it again, 0.1. Between, the last sample
/// serves (the bath's velocity is then off by ~0.1 h |grad u|, under the
/// kernel interpolation's own error). Sampling every step cost 5x the
/// rest of a 2D bubble scene's step at 20,000 fines. The bath's motion at
/// a fine is bounded by the fastest particle of its last sample.
pub const FINE_SKIN: Real = 0.1;

/// The oldest a fine's sample may be, s: a bath spinning up from rest, or
/// its dissolved gas building up, changes at a fine that neither moves;
/// the bubbles' view of the bath is averaged over the same time
/// (phase.rs's FILTER_TIME).
pub const FINE_MAX_AGE: Real = crate::phase::FILTER_TIME;

/// Fines per parallel task.
const GRAIN: usize = 256;

/// `[bubbles.fines]`: a cloud of fine solids placed uniformly at random in
/// a box at the start.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FinesConfig {
    /// Diameter, m.
    pub diameter: Real,
    /// Density of the solid, kg/m^3.
    pub density: Real,
    /// How many fines (per metre of depth in 2D).
    pub count: usize,
    /// Lower corner of the box they are placed in, m.
    pub lo: Vec<Real>,
    /// Upper corner, m.
    pub hi: Vec<Real>,
    /// E_a: the share of the fines that touch a bubble that stick to it, 1.
    pub attachment_probability: Real,
}

impl FinesConfig {
    /// Range checks for a `dimension`-D scene; keys relative to
    /// `[bubbles.fines]`.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        finite_positive("diameter", self.diameter, "the fines' diameter (m)")?;
        finite_positive("density", self.density, "the fines' density (kg/m^3)")?;
        if self.count == 0 || self.count > MAX_FINES {
            return Err(ConfigError::new(
                "count",
                format!("must lie between 1 and {MAX_FINES}, got {}", self.count),
            ));
        }
        boxed("", &self.lo, &self.hi, dimension)?;
        let p = self.attachment_probability;
        if !(p.is_finite() && p > 0.0 && p <= 1.0) {
            return Err(ConfigError::new(
                "attachment_probability",
                format!("must lie in (0, 1], got {p}"),
            ));
        }
        Ok(())
    }

    /// V_p, m^3: the volume of one fine.
    pub fn volume(&self) -> Real {
        Space::<3>::ball_volume(0.5 * self.diameter)
    }

    /// rho_p V_p, kg.
    pub fn mass(&self) -> Real {
        self.density * self.volume()
    }
}

/// E_c of Yoon and Luttrell (1989): the share of the fines in a bubble's
/// swept tube that its flow lets touch it, for a fine of diameter
/// `fine_diameter` and a bubble of `bubble_diameter` (m) at the bubble's
/// Reynolds number `reynolds`; at most 1.
pub fn collision_efficiency(fine_diameter: Real, bubble_diameter: Real, reynolds: Real) -> Real {
    let ratio = fine_diameter / bubble_diameter;
    ((1.5 + 4.0 * reynolds.max(0.0).powf(0.72) / 15.0) * ratio * ratio).min(1.0)
}

/// The fine's response time tau_p = (rho_p + C_A phi rho_l) d_p^2 /
/// (18 mu f(Re_p)), s.
pub fn response_time(
    config: &FinesConfig,
    liquid_density: Real,
    viscosity: Real,
    submerged: Real,
    slip: Real,
) -> Real {
    let d = config.diameter;
    let re = liquid_density * slip * d / viscosity;
    let f = 1.0 + 0.15 * re.powf(0.687);
    (config.density + FINE_ADDED_MASS * submerged * liquid_density) * d * d / (18.0 * viscosity * f)
}

/// Stokes' settling velocity of a fine in a still liquid, m/s (down for a
/// fine heavier than the liquid).
pub fn stokes_settling<const D: usize>(
    config: &FinesConfig,
    liquid_density: Real,
    viscosity: Real,
    gravity: &Vector<D>,
) -> Vector<D> {
    gravity * ((config.density - liquid_density) * config.diameter.powi(2) / (18.0 * viscosity))
}

/// One fine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fine<const D: usize> {
    /// Stable identity.
    pub id: u64,
    /// Centre, m.
    pub position: Vector<D>,
    /// m/s.
    pub velocity: Vector<D>,
    /// The bubble it rides, by id (none: free in the bath).
    pub carrier: Option<u64>,
    /// Unit vector from its carrier's centre to it.
    pub seat: Vector<D>,
    /// The bath at it when last sampled (none: out of the bath's reach).
    pub bath: Option<BathAt<D>>,
    /// How far it and the bath's particles may have moved apart since,
    /// m (infinite: never sampled).
    pub travel: Real,
    /// Its bath has been sampled since it was last judged as a nucleation
    /// site (`nucleation.on_fines`).
    pub nucleation_due: bool,
    /// Time since that sample, s.
    pub age: Real,
}

/// What the fines have done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FineCounts {
    /// Fines whose path entered a bubble's swept sphere.
    pub encounters: u64,
    /// Of those, the fines that stuck.
    pub attachments: u64,
    /// Fines let go by a bubble that burst or dissolved.
    pub releases: u64,
    /// Bubbles born on a fine (`nucleation.on_fines`), which carry it off.
    pub nucleations: u64,
}

/// The fines and what a step hands the next: all of it the checkpoint's.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Cloud<const D: usize> {
    fines: Vec<Fine<D>>,
    counts: FineCounts,
    /// Free fines' positions at the start of the last drift (by index).
    start: Vec<Vector<D>>,
    /// (id, centre) of every bubble at the start of the last drift.
    carriers_start: Vec<(u64, Vector<D>)>,
    /// A drift has been recorded and not yet judged for encounters (with
    /// the flow off the drift closes the step, so it crosses a checkpoint).
    drifted: bool,
}

impl<const D: usize> Cloud<D> {
    /// The fine of `id` (ids are 1..=count, in order).
    fn fine_mut(&mut self, id: u64) -> Option<&mut Fine<D>> {
        self.fines
            .get_mut((id as usize).wrapping_sub(1))
            .filter(|f| f.id == id)
    }
}

/// Puts fine `f` (radius `radius`, m) on `bubble`'s surface along the
/// unit vector `seat` from its centre, moving with it.
fn ride<const D: usize>(
    f: &mut Fine<D>,
    bubble: &Bubble<D>,
    seat: Vector<D>,
    radius: Real,
    domain: &Domain<D>,
) {
    f.carrier = Some(bubble.id);
    f.seat = seat;
    f.position = bubble.position + seat * (bubble.radius + radius);
    domain.wrap(&mut f.position);
    f.velocity = bubble.velocity;
}

/// What the checkpoint carries.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FinesState<const D: usize> {
    cloud: Cloud<D>,
    draw_words: u128,
}

/// The bath at a free fine, kernel-interpolated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BathAt<const D: usize> {
    /// The liquid's velocity, m/s.
    pub velocity: Vector<D>,
    /// kg/m^3.
    pub liquid_density: Real,
    /// Pa s.
    pub viscosity: Real,
    /// phi, the kernel sum over every particle (walls too), at most 1.
    pub kernel_sum: Real,
    /// The fine's response time there at its slip then, s (its drag
    /// factor f changes little once it has relaxed to its settling).
    pub response_time: Real,
    /// The fastest of the bath and pellet particles sampled, m/s: how fast
    /// they there move away from the sample.
    pub fastest: Real,
    /// The pellets in reach (none: no pellet particle within the support).
    pub solid: Option<SolidAt<D>>,
}

impl<const D: usize> BathAt<D> {
    /// Whether any liquid was in reach (a fine deep inside a pellet, out of
    /// the bath's reach, has none: it moves with the pellet).
    pub fn has_liquid(&self) -> bool {
        self.liquid_density > 0.0
    }
}

/// The pellets at a fine, from their SPH particles: the share s of the
/// kernel sum that is a pellet's, 1/2 on its surface (the particles sit
/// dx/2 inside it, the bath's dx/2 outside), and its gradient, which points
/// into the pellet.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidAt<const D: usize> {
    /// s, in [0, 1].
    pub share: Real,
    /// grad s, 1/m.
    pub share_gradient: Vector<D>,
    /// The pellet particles' kernel-weighted velocity, m/s.
    pub velocity: Vector<D>,
}

impl<const D: usize> SolidAt<D> {
    /// How deep a sphere of `radius` there is inside the pellet, m, from the
    /// share's first-order distance to 1/2 (negative: clear of it), and the
    /// outward normal; none where the share is flat (deep inside).
    pub fn overlap(&self, radius: Real) -> Option<(Real, Vector<D>)> {
        let g = self.share_gradient.norm();
        (g > 0.0).then(|| ((self.share - 0.5) / g + radius, -self.share_gradient / g))
    }
}

/// Moves a fine whose fresh sample finds it inside a pellet out along the
/// share's gradient to the surface, and takes its velocity into the pellet
/// (the pellet's own velocity there kept); the next step samples it anew.
///
/// The share's first-order distance holds near its 1/2 contour only (its
/// gradient fades as the bath leaves the support: at 1.5 dx deep it read
/// 14 dx), so one sample moves a fine at most `max_move` (the skin); a
/// deeper one leaves over a few samples. A move past the skin makes the
/// next step sample it anew.
fn push_out_of_pellet<const D: usize>(
    f: &mut Fine<D>,
    radius: Real,
    max_move: Real,
    domain: &Domain<D>,
) {
    let Some(solid) = f.bath.and_then(|at| at.solid) else {
        return;
    };
    let Some((depth, n)) = solid.overlap(radius).filter(|&(depth, _)| depth > 0.0) else {
        return;
    };
    let moved = depth.min(max_move);
    f.position += n * moved;
    domain.wrap(&mut f.position);
    let into = (f.velocity - solid.velocity).dot(&n);
    if into < 0.0 {
        f.velocity -= n * into;
    }
    if moved >= max_move {
        f.travel = Real::INFINITY;
    }
}

/// The fines of a run, inside the bubble phase.
pub struct Fines<const D: usize> {
    config: FinesConfig,
    cloud: Cloud<D>,
    draws: ChaCha8Rng,
}

impl<const D: usize> Fines<D> {
    /// `config.count` fines placed uniformly at random in its box with the
    /// phase's `seed`, at rest.
    pub fn new(config: FinesConfig, seed: u64) -> Self {
        let mut place = ChaCha8Rng::seed_from_u64(seed ^ PLACEMENT_STREAM);
        let fines = (0..config.count)
            .map(|i| {
                // `validate` checked the corners' length for a scene; in code
                // a short one places along the missing axes at 0.
                let position = Vector::<D>::from_fn(|a, _| {
                    let u: Real = place.random();
                    let (lo, hi) = (
                        config.lo.get(a).copied().unwrap_or(0.0),
                        config.hi.get(a).copied().unwrap_or(0.0),
                    );
                    lo + u * (hi - lo)
                });
                Fine {
                    id: i as u64 + 1,
                    position,
                    velocity: Vector::<D>::zeros(),
                    carrier: None,
                    seat: Vector::<D>::zeros(),
                    bath: None,
                    travel: Real::INFINITY,
                    nucleation_due: true,
                    age: 0.0,
                }
            })
            .collect();
        Self {
            draws: ChaCha8Rng::seed_from_u64(seed ^ DRAW_STREAM),
            config,
            cloud: Cloud {
                fines,
                ..Cloud::default()
            },
        }
    }

    /// The fines.
    pub fn fines(&self) -> &[Fine<D>] {
        &self.cloud.fines
    }

    /// The configuration.
    pub fn config(&self) -> &FinesConfig {
        &self.config
    }

    /// The counts so far.
    pub fn counts(&self) -> FineCounts {
        self.cloud.counts
    }

    /// How many fines ride a bubble now.
    pub fn riding(&self) -> usize {
        self.cloud
            .fines
            .iter()
            .filter(|f| f.carrier.is_some())
            .count()
    }

    /// Notes where the bubbles are before they drift.
    pub fn before_drift(&mut self, bubbles: &[Bubble<D>]) {
        self.cloud.carriers_start.clear();
        self.cloud
            .carriers_start
            .extend(bubbles.iter().map(|b| (b.id, b.position)));
    }

    /// Moves the free fines over `dt` at their velocity and keeps them out
    /// of the solids and in the domain; then seats the riders on their
    /// bubbles (already drifted).
    pub fn drift(
        &mut self,
        bubbles: &[Bubble<D>],
        solids: &[Box<dyn SolidsQuery<D>>],
        domain: &Domain<D>,
        dt: Real,
    ) {
        let radius = 0.5 * self.config.diameter;
        self.cloud.start.clear();
        self.cloud
            .start
            .extend(self.cloud.fines.iter().map(|f| f.position));
        self.cloud
            .fines
            .par_iter_mut()
            .with_min_len(GRAIN)
            .filter(|f| f.carrier.is_none())
            .for_each_init(Vec::new, |found: &mut Vec<SolidContact<D>>, f| {
                f.position += f.velocity * dt;
                domain.wrap(&mut f.position);
                for a in 0..D {
                    if domain.is_periodic(a) {
                        continue;
                    }
                    if f.position[a] < domain.lo[a] || f.position[a] > domain.hi[a] {
                        f.position[a] = f.position[a].clamp(domain.lo[a], domain.hi[a]);
                        f.velocity[a] = 0.0;
                    }
                }
                for s in solids {
                    found.clear();
                    s.contacts(&f.position, radius, found);
                    for c in found.iter() {
                        f.position += c.normal * c.depth;
                        let into = (f.velocity - c.velocity).dot(&c.normal);
                        if into < 0.0 {
                            f.velocity -= c.normal * into;
                        }
                    }
                }
            });
        self.seat_riders(bubbles, &[], domain);
        self.cloud.drifted = true;
    }

    /// Puts each riding fine on its bubble (following `merged`, (absorbed
    /// id, into id) in order), and lets go of those whose bubble is gone.
    pub fn seat_riders(
        &mut self,
        bubbles: &[Bubble<D>],
        merged: &[(u64, u64)],
        domain: &Domain<D>,
    ) {
        if !self.cloud.fines.iter().any(|f| f.carrier.is_some()) {
            return;
        }
        let index: HashMap<u64, usize> =
            bubbles.iter().enumerate().map(|(k, b)| (b.id, k)).collect();
        let into: HashMap<u64, u64> = merged.iter().copied().collect();
        let radius = 0.5 * self.config.diameter;
        let mut released = 0;
        for f in &mut self.cloud.fines {
            let Some(mut id) = f.carrier else {
                continue;
            };
            // A chain of merges within one step ends at a bubble that was
            // not merged away (each step merges a bubble at most once).
            for _ in 0..=merged.len() {
                match into.get(&id) {
                    Some(&next) => id = next,
                    None => break,
                }
            }
            match index.get(&id) {
                Some(&k) => ride(f, &bubbles[k], f.seat, radius, domain),
                None => {
                    f.carrier = None;
                    // Its last sample is from before it was caught.
                    f.travel = Real::INFINITY;
                    released += 1;
                }
            }
        }
        self.cloud.counts.releases += released;
    }

    /// The fine `id`, if still free, rides `bubble` (born on it) with its
    /// seat toward `seat`, a unit vector (zero: below, along the last axis).
    pub fn carry_off(&mut self, id: u64, bubble: &Bubble<D>, seat: Vector<D>, domain: &Domain<D>) {
        let radius = 0.5 * self.config.diameter;
        let seat = if seat.norm() > 0.0 {
            seat
        } else {
            Vector::<D>::from_fn(|a, _| if a == D - 1 { -1.0 } else { 0.0 })
        };
        let Some(f) = self.cloud.fine_mut(id) else {
            return;
        };
        if f.carrier.is_some() {
            return;
        }
        ride(f, bubble, seat, radius, domain);
        self.cloud.counts.nucleations += 1;
    }

    /// The fines `ids` have been judged as nucleation sites on their last
    /// sample (in id order, as `fines` holds them).
    pub fn judged(&mut self, ids: &[u64]) {
        for &id in ids {
            if let Some(f) = self.cloud.fine_mut(id) {
                f.nucleation_due = false;
            }
        }
    }

    /// The riding fines of each bubble (by position in `bubbles`).
    pub fn riders(&self, bubbles: &[Bubble<D>]) -> Vec<u32> {
        let mut count = vec![0; bubbles.len()];
        if !self.cloud.fines.iter().any(|f| f.carrier.is_some()) {
            return count;
        }
        let index: HashMap<u64, usize> =
            bubbles.iter().enumerate().map(|(k, b)| (b.id, k)).collect();
        for f in &self.cloud.fines {
            if let Some(k) = f.carrier.and_then(|id| index.get(&id)) {
                count[*k] += 1;
            }
        }
        count
    }

    /// The encounters of the last drift: every free fine whose straight
    /// path relative to a bubble in the bath entered the sphere of radius
    /// r_b + r_p around it, the earliest such bubble first, attaches with
    /// probability `efficiency[k]` E_a (E_c of bubble k). In fine order, so
    /// that the draws are the same on any thread count.
    pub fn encounter(&mut self, bubbles: &[Bubble<D>], efficiency: &[Real], domain: &Domain<D>) {
        if !std::mem::take(&mut self.cloud.drifted) {
            return;
        }
        let same = self.cloud.carriers_start.len() == bubbles.len()
            && self
                .cloud
                .carriers_start
                .iter()
                .zip(bubbles)
                .all(|((id, _), b)| *id == b.id);
        if !same || bubbles.is_empty() || self.cloud.start.len() != self.cloud.fines.len() {
            return;
        }
        let radius = 0.5 * self.config.diameter;
        let moved: Vec<Vector<D>> = self
            .cloud
            .carriers_start
            .iter()
            .zip(bubbles)
            .map(|((_, x0), b)| domain.displacement(&b.position, x0))
            .collect();
        let bubble_reach = moved.iter().map(|d| d.norm()).fold(0.0, Real::max);
        let fine_reach = self
            .cloud
            .fines
            .iter()
            .zip(&self.cloud.start)
            .filter(|(f, _)| f.carrier.is_none())
            .map(|(f, x0)| domain.displacement(&f.position, x0).norm())
            .fold(0.0, Real::max);
        let r_max = bubbles.iter().map(|b| b.radius).fold(0.0, Real::max);
        let cell = r_max + radius + bubble_reach + fine_reach;
        let centres: Vec<Vector<D>> = bubbles.iter().map(|b| b.position).collect();
        let grid = CellGrid::build(domain, cell, &centres, |k| bubbles[k].state.in_bath());
        let hits: Vec<Option<(usize, Vector<D>)>> = self
            .cloud
            .fines
            .par_iter()
            .zip(self.cloud.start.par_iter())
            .with_min_len(GRAIN)
            .map(|(f, x0)| {
                if f.carrier.is_some() {
                    return None;
                }
                let travel = domain.displacement(&f.position, x0);
                let mut first: Option<(Real, usize, Vector<D>)> = None;
                grid.for_each_near(domain, &f.position, |k| {
                    let b = &bubbles[k];
                    let reach = b.radius + radius;
                    let r1 = domain.displacement(&f.position, &b.position);
                    let d = travel - moved[k];
                    let r0 = r1 - d;
                    if let Some(s) = entry(&r0, &d, reach)
                        && first.is_none_or(|(t, _, _)| s < t)
                    {
                        first = Some((s, k, (r0 + d * s) / reach));
                    }
                });
                first.map(|(_, k, seat)| (k, seat))
            })
            .collect();
        let p_attach = self.config.attachment_probability;
        for (f, hit) in self.cloud.fines.iter_mut().zip(hits) {
            let Some((k, seat)) = hit else {
                continue;
            };
            self.cloud.counts.encounters += 1;
            let u: Real = self.draws.random();
            if u < efficiency.get(k).copied().unwrap_or(0.0) * p_attach {
                ride(f, &bubbles[k], seat, radius, domain);
                self.cloud.counts.attachments += 1;
            }
        }
    }

    /// Steps the free fines' velocities over `dt` in the bath (the exact
    /// solution of their equation with the bath held): the bath is sampled
    /// anew at a fine once it and the particles may have moved apart by
    /// `FINE_SKIN` h since the last sample. Out of the bath's reach a fine
    /// falls freely. A pellet pushes a fine out when a sample finds it
    /// inside (its share of the kernel sum past 1/2 at the fine's surface),
    /// taking the fine's velocity into it; a fine deep inside one, out of
    /// the bath's reach (placed there), moves with it.
    pub fn relax(&mut self, ctx: &StepContext<D>, gravity: &Vector<D>, dt: Real) {
        if dt <= 0.0 || self.cloud.fines.iter().all(|f| f.carrier.is_some()) {
            return;
        }
        let p = ctx.particles;
        let domain = ctx.domain();
        let h = ctx.h();
        // The fastest particle of its last sample stands for the bath's
        // motion at a fine (the fastest anywhere, a splash at 1.2 m/s in
        // the 2D scene, made every fine sample 3x as often).
        let skin = FINE_SKIN * h;
        for f in self.cloud.fines.iter_mut().filter(|f| f.carrier.is_none()) {
            let bath = f.bath.map_or(0.0, |b| b.fastest);
            f.travel += (f.velocity.norm() + bath) * dt;
            f.age += dt;
        }
        let due = |f: &Fine<D>| f.travel > skin || f.age > FINE_MAX_AGE;
        let stale = self
            .cloud
            .fines
            .iter()
            .any(|f| f.carrier.is_none() && due(f));
        let grid = if stale {
            particle_grid(p, domain, support_of(h))
        } else {
            CellGrid::default()
        };
        let viscosities = ctx.viscosities();
        let eps = p.scalar(GAS_FRACTION_FIELD);
        let config = &self.config;
        let radius = 0.5 * config.diameter;
        let kernel = Kernel::<WendlandC2, D>::new(h);
        let support_squared = kernel.support().powi(2);
        // One pass over the particles near the fine, every field at once
        // (the share's weights, kept for a bubble, are not needed here:
        // gathering them first cost 0.3 of the sample).
        let bath_at = |x: &Vector<D>, v: &Vector<D>| -> Option<BathAt<D>> {
            let mut at = BathAt {
                velocity: Vector::<D>::zeros(),
                liquid_density: 0.0,
                viscosity: 0.0,
                kernel_sum: 0.0,
                response_time: 0.0,
                fastest: 0.0,
                solid: None,
            };
            let mut fluid = 0.0;
            // The pellets' kernel sum S, its gradient and their velocity.
            let (mut solid, mut solid_gradient, mut solid_velocity) =
                (0.0, Vector::<D>::zeros(), Vector::<D>::zeros());
            grid.for_each_near(domain, x, |a| {
                let r = domain.displacement(x, &p.position[a]);
                let r2 = r.norm_squared();
                if r2 >= support_squared {
                    return;
                }
                let volume = p.mass[a] / p.density[a];
                let vw = volume * kernel.w(r2.sqrt());
                at.kernel_sum += vw;
                match p.kind[a] {
                    ParticleKind::Fluid if vw > 0.0 => {
                        fluid += vw;
                        at.velocity += p.velocity[a] * vw;
                        at.liquid_density += vw * sph_fluid::liquid_density(p.density[a], eps, a);
                        at.viscosity += vw * viscosities.get(a);
                        at.fastest = at.fastest.max(p.velocity[a].norm_squared());
                    }
                    ParticleKind::Rigid => {
                        let vg = kernel.grad(&r) * volume;
                        solid += vw;
                        solid_gradient += vg;
                        solid_velocity += p.wall_velocity[a] * vw;
                        at.fastest = at.fastest.max(p.wall_velocity[a].norm_squared());
                    }
                    _ => {}
                }
            });
            // s = S / max(K, 1): S / K in the bath, S itself where the
            // kernel sum is short (in the air by a dry pellet, where S / K
            // would be 1 everywhere), so it is 1/2 on a pellet's surface
            // either way.
            let solid = (solid > 0.0).then(|| {
                let k = at.kernel_sum;
                let (share, share_gradient) = if k > 1.0 {
                    // grad K, in a second pass only by a pellet.
                    let mut sum_gradient = Vector::<D>::zeros();
                    grid.for_each_near(domain, x, |a| {
                        let r = domain.displacement(x, &p.position[a]);
                        if r.norm_squared() < support_squared {
                            sum_gradient += kernel.grad(&r) * (p.mass[a] / p.density[a]);
                        }
                    });
                    (
                        solid / k,
                        (solid_gradient * k - sum_gradient * solid) / (k * k),
                    )
                } else {
                    (solid, solid_gradient)
                };
                SolidAt {
                    share: share.clamp(0.0, 1.0),
                    share_gradient,
                    velocity: solid_velocity / solid,
                }
            });
            if fluid <= 0.0 {
                // Inside a pellet out of the bath's reach, it carries the
                // fine; in the air beside one, the fine falls freely.
                return solid.filter(|s| s.share >= 0.5).map(|s| BathAt {
                    velocity: s.velocity,
                    fastest: at.fastest.sqrt(),
                    solid: Some(s),
                    ..at
                });
            }
            let velocity = at.velocity / fluid;
            let liquid_density = at.liquid_density / fluid;
            let viscosity = at.viscosity / fluid;
            let kernel_sum = at.kernel_sum.clamp(0.0, 1.0);
            let slip = (velocity - v).norm();
            Some(BathAt {
                velocity,
                liquid_density,
                viscosity,
                kernel_sum,
                response_time: response_time(config, liquid_density, viscosity, kernel_sum, slip),
                fastest: at.fastest.sqrt(),
                solid,
            })
        };
        self.cloud
            .fines
            .par_iter_mut()
            .with_min_len(GRAIN)
            .filter(|f| f.carrier.is_none())
            .for_each(|f| {
                if due(f) {
                    f.bath = bath_at(&f.position, &f.velocity);
                    f.travel = 0.0;
                    f.age = 0.0;
                    f.nucleation_due = true;
                    push_out_of_pellet(f, radius, skin, domain);
                }
                match f.bath {
                    None => f.velocity += gravity * dt,
                    Some(at) if !at.has_liquid() => f.velocity = at.velocity,
                    Some(at) => {
                        let phi = at.kernel_sum;
                        let rho = at.liquid_density;
                        let tau = at.response_time;
                        let inertia = config.density + FINE_ADDED_MASS * phi * rho;
                        let weight = gravity * ((config.density - phi * rho) / inertia);
                        if tau.is_finite() && tau > 0.0 {
                            let settled = at.velocity + weight * tau;
                            f.velocity = settled + (f.velocity - settled) * (-dt / tau).exp();
                        } else {
                            // An inviscid bath (viscosity 0) has no drag.
                            f.velocity += weight * dt;
                        }
                    }
                }
            });
    }

    /// The state for a checkpoint.
    pub fn save(&self) -> FinesState<D> {
        FinesState {
            cloud: self.cloud.clone(),
            draw_words: self.draws.get_word_pos(),
        }
    }

    /// Restores what `save` wrote; refuses one of another cloud.
    pub fn load(&mut self, state: FinesState<D>) -> Result<(), String> {
        if state.cloud.fines.len() != self.config.count {
            return Err(format!(
                "the checkpoint holds {} fines, the scene {}",
                state.cloud.fines.len(),
                self.config.count
            ));
        }
        self.cloud = state.cloud;
        self.draws.set_word_pos(state.draw_words);
        Ok(())
    }

    /// One row per fine, for their own frame series.
    pub fn table(&self) -> PhaseTable {
        let axes = ["x", "y", "z"];
        let mut columns = vec!["id".to_owned()];
        columns.extend((0..D).map(|a| format!("{} [m]", axes[a])));
        columns.extend((0..D).map(|a| format!("v{} [m/s]", axes[a])));
        columns.push("carrier (bubble id, 0 free)".to_owned());
        columns.push("diameter [m]".to_owned());
        let rows = self
            .cloud
            .fines
            .iter()
            .map(|f| {
                let mut r = vec![f.id as Real];
                r.extend(f.position.iter());
                r.extend(f.velocity.iter());
                r.push(f.carrier.unwrap_or(0) as Real);
                r.push(self.config.diameter);
                r
            })
            .collect();
        PhaseTable { columns, rows }
    }
}

/// The fines' load on a bubble with `riders` of them: (mass, kg; weight
/// less buoyancy, N) with the bubble's kernel sum for the submerged share.
pub fn load<const D: usize>(
    config: &FinesConfig,
    riders: u32,
    bubble: &Bubble<D>,
    gravity: &Vector<D>,
) -> (Real, Vector<D>) {
    if riders == 0 {
        return (0.0, Vector::<D>::zeros());
    }
    let n = Real::from(riders);
    let submerged = match bubble.state {
        BubbleState::Submerged => 1.0,
        _ => bubble.kernel_sum.clamp(0.0, 1.0),
    };
    let weight =
        gravity * (n * config.volume() * (config.density - submerged * bubble.liquid_density));
    (n * config.mass(), weight)
}

/// Where along `r0 + s d` (s in [0, 1]) a point outside the sphere of
/// radius `reach` about the origin first enters it; none if it starts
/// inside or misses.
fn entry<const D: usize>(r0: &Vector<D>, d: &Vector<D>, reach: Real) -> Option<Real> {
    let c = r0.norm_squared() - reach * reach;
    if c <= 0.0 {
        return None;
    }
    let a = d.norm_squared();
    if a == 0.0 {
        return None;
    }
    let b = r0.dot(d);
    // |r0 + s d|^2 = reach^2: a s^2 + 2 b s + c = 0.
    let disc = b * b - a * c;
    if b >= 0.0 || disc < 0.0 {
        return None;
    }
    let s = (-b - disc.sqrt()) / a;
    (s <= 1.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> FinesConfig {
        FinesConfig {
            diameter: 1e-4,
            density: 5000.0,
            count: 10,
            lo: vec![0.0, 0.0],
            hi: vec![0.1, 0.1],
            attachment_probability: 0.5,
        }
    }

    #[test]
    fn yoon_luttrell_efficiency_at_a_hand_computed_point_and_capped() {
        // d_p / d_b = 0.1, Re = 10: (1.5 + 4 * 10^0.72 / 15) 0.01 = 0.028995.
        let e = collision_efficiency(1e-4, 1e-3, 10.0);
        assert!((e - 0.028_995).abs() < 1e-6, "{e}");
        // Stokes limit: 1.5 (d_p / d_b)^2.
        assert!((collision_efficiency(1e-4, 1e-3, 0.0) - 0.015).abs() < 1e-15);
        assert_eq!(collision_efficiency(1e-3, 1e-3, 100.0), 1.0);
    }

    #[test]
    fn a_path_enters_a_sphere_once_at_its_first_crossing() {
        let r0 = Vector::<2>::new(-2.0, 0.5);
        let d = Vector::<2>::new(4.0, 0.0);
        // x = -2 + 4 s meets x^2 + 0.25 = 1 at x = -sqrt(0.75).
        let s = entry(&r0, &d, 1.0).unwrap();
        assert!((s - (2.0 - 0.75f64.sqrt()) / 4.0).abs() < 1e-12);
        // Passing beside, stopping short, starting inside, moving away.
        assert!(entry(&Vector::<2>::new(-2.0, 1.5), &d, 1.0).is_none());
        assert!(entry(&r0, &Vector::<2>::new(0.5, 0.0), 1.0).is_none());
        assert!(entry(&Vector::<2>::new(0.0, 0.5), &d, 1.0).is_none());
        assert!(entry(&r0, &(-d), 1.0).is_none());
    }

    #[test]
    fn bad_values_name_their_key() {
        config().validate(2).unwrap();
        let c = FinesConfig {
            attachment_probability: 0.0,
            ..config()
        };
        assert_eq!(c.validate(2).unwrap_err().key, "attachment_probability");
        let c = FinesConfig {
            count: 0,
            ..config()
        };
        assert_eq!(c.validate(2).unwrap_err().key, "count");
        assert_eq!(config().validate(3).unwrap_err().key, "lo");
    }

    #[test]
    fn the_placement_is_the_seeds_and_within_the_box() {
        let a = Fines::<2>::new(config(), 7);
        let b = Fines::<2>::new(config(), 7);
        assert_eq!(a.fines(), b.fines());
        assert!(
            a.fines()
                .iter()
                .all(|f| (0..2).all(|k| (0.0..=0.1).contains(&f.position[k])))
        );
        assert_ne!(a.fines(), Fines::<2>::new(config(), 8).fines());
    }

    #[test]
    fn a_pellets_share_past_one_half_gives_the_depth_and_the_outward_normal() {
        // s = 1/2 - 40 (y - y_surface): 0.6 at 2.5 mm under the surface.
        let solid = SolidAt::<2> {
            share: 0.6,
            share_gradient: Vector::<2>::new(0.0, -40.0),
            velocity: Vector::<2>::zeros(),
        };
        let (depth, n) = solid.overlap(5e-4).expect("a gradient");
        assert!((depth - (0.1 / 40.0 + 5e-4)).abs() < 1e-15, "{depth}");
        assert_eq!(n, Vector::<2>::new(0.0, 1.0));
        // Clear of it by more than the radius: negative.
        let clear = SolidAt::<2> {
            share: 0.1,
            ..solid
        };
        assert!(clear.overlap(5e-4).expect("a gradient").0 < 0.0);
        // Deep inside, flat: no direction to leave by.
        let deep = SolidAt::<2> {
            share: 1.0,
            share_gradient: Vector::<2>::zeros(),
            ..solid
        };
        assert!(deep.overlap(5e-4).is_none());
    }

    #[test]
    fn a_fine_settles_at_the_stokes_velocity_in_a_still_liquid() {
        // Exactness of the step: relaxing from rest over many tau gives the
        // terminal velocity of the force balance.
        let c = config();
        let (rho, mu) = (2800.0, 0.3);
        let g = Vector::<3>::new(0.0, 0.0, -9.81);
        let terminal = stokes_settling(&c, rho, mu, &g);
        let mut v = Vector::<3>::zeros();
        for _ in 0..50 {
            let tau = response_time(&c, rho, mu, 1.0, v.norm());
            let inertia = c.density + FINE_ADDED_MASS * rho;
            let settled = g * ((c.density - rho) / inertia * tau);
            v = settled + (v - settled) * (-1e-3 / tau).exp();
        }
        // Re_p = 3.7e-5 here: the Schiller-Naumann factor is 1 + 1.4e-4.
        let re = rho * terminal.norm() * c.diameter / mu;
        let expected = terminal / (1.0 + 0.15 * re.powf(0.687));
        assert!(
            (v - expected).norm() / expected.norm() < 1e-6,
            "{v} {expected}"
        );
        assert!((v - terminal).norm() / terminal.norm() < 2e-4);
    }
}
