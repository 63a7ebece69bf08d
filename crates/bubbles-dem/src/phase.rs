//! The bubbles as a `DiscretePhase` of the scheme.
//!
//! A bubble's equation (m_g the gas's mass, V its volume, C_A the
//! added-mass coefficient, * the liquid at the bubble):
//!
//!   (m_g + C_A rho_l V) dv/dt = F_p + F_D + F_c + C_A rho_l V (Du/Dt)*,
//!   F_p = (1 - eps*) rho_l V ((Du/Dt)* - g)   (the pressure-gradient force),
//!   F_D = drag on the slip u* - v              (drag.rs),
//!   F_c = contacts with bubbles and solids     (contact.rs).
//!
//! F_p is evaluated from the liquid's acceleration, not from the SPH
//! pressure gradient, whose acoustic noise would drive the bubble; that
//! acceleration (and the pressure that sizes the bubble) is filtered over
//! `FILTER_TIME`. One-way it is the bath's acceleration interpolated at the
//! bubble; two-way the bath there also answers to the bubble's own share,
//! so it is the rate of change of the bath's half-step velocity seen along
//! the bubble's path, less the push of the bubbles' reactions
//! (`path_rate_of`, taken in `drift`). eps* is the gas fraction at the
//! bubble less the bubble's own share.
//!
//! Two-way coupling in the mixture form: the bubble's volume joins the
//! bath's gas fraction through its share (share.rs), so the mixture carries
//! its buoyancy; the force handed back is -(F_p + F_D + F_AM) with
//! F_AM = C_A rho_l V ((Du/Dt)* - dv/dt), which by the bubble's equation is
//! F_c - m_g dv/dt: a free bubble at terminal speed hands nothing back, one
//! held under a solid pushes the bath down as hard as the solid holds it.
//! The bubble is integrated with the bath's kick-drift-kick and the same
//! accelerations over the same half steps, so bath plus bubbles conserve
//! momentum to round-off.
//!
//! Per step (`Scheme::step`): `drift` kicks the bubbles by half a step,
//! moves them, and writes their shares into the gas fraction; `exchange`
//! samples the bath, evaluates the forces and hands back the reaction;
//! `advance` completes the kick, then contacts turn into coalescences and
//! splits, bubbles join the foam and burst, and sources inject. With the
//! flow off the bath stands still and the coupling is one-way: `advance`
//! moves the bubbles itself.
//!
//! The explicit step is limited by the drag's relaxation time
//! m_eff / (dF_D/du) and by a twentieth of the contact time (contact.rs)
//! at the added-mass inertia; both are far above a bath's acoustic step
//! (10 mm in slag: 12 ms and 36 ms against ~0.1 ms), so the bubbles take
//! the bath's step without sub-steps.

use crate::breakup::strain_of;
use crate::bubble::{Bubble, BubbleState, Newborn, moles_in};
use crate::config::{BubbleConfig, BubbleSourceConfig, LifetimeDistribution};
use crate::contact::{SpringDashpot, laplace_stiffness, reduced};
use crate::drag::{Liquid, drag_per_slip};
use crate::events::{Film, daughter_radius, drainage_time, split_energy};
use crate::fines::{Fines, FinesState, collision_efficiency};
use crate::grid::CellGrid;
use crate::growth::{
    GrowthInputs, GrowthLedger, KernelPotential, MAX_DRAIN, MAX_GROWTH_PER_STEP, mass_transfer,
};
use crate::handover::{HeldGas, hand_over};
use crate::lift::{horizontal_eotvos, slip_cross_vorticity, tomiyama_lift_coefficient};
use crate::nucleation::{
    ParticleFinder, Site, fritz_diameter, held_centre, outward_normal, reconcile, surface_particles,
};
use crate::self_induced::{SelfInducedMobility, displacement_coupling, undisturbed_slip};
use crate::share::{
    Share, interpolate, particle_grid, peak_fraction, share_at, share_smoothing_length, support_of,
};
use crate::source::{BubbleSource, SourceState};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_fluid::fields::{DISSOLVED_GAS, GAS_EXCESS};
use sph_fluid::heat::conduction::TEMPERATURE;
use sph_fluid::{
    DiscretePhase, Exchange, GAS_FRACTION_FIELD, GAS_MOLES_FIELD, GasForm, ParticleKind, Particles,
    PhaseError, PhaseTable, Real, SolidContact, SolidsQuery, SoluteLaws, StepContext, Vector,
};
use sph_kernels::{Dim, Domain, Space};
use std::collections::{BTreeMap, HashMap};

/// Time over which the liquid's acceleration and pressure at a bubble are
/// averaged, s: a weakly-compressible bath's acoustic noise (periods
/// ~2h/c ~ 0.5 ms) averages out; the flow's own changes (tens of ms) pass.
pub const FILTER_TIME: Real = 0.01;

/// The deepest a bubble may sink into a solid, as a share of its radius:
/// past it the bubble is put back (a bubble never ends up inside a solid).
pub const MAX_SOLID_OVERLAP: Real = 0.5;

/// The pellet a particle belongs to (`sph_fluid::fields::BODY`).
const BODY_FIELD: sph_fluid::FieldId = sph_fluid::fields::BODY;

/// The most bubbles a run may hold (~1 kB each with their shares).
pub const MAX_BUBBLES: usize = 2_000_000;

/// How far above rho0 the bubbles' gas may press the liquid of a surface
/// particle, 1: 5e-3, an overpressure of ~5e-3 rho0 c0^2 (5.6 kPa in slag
/// at c0 = 20 m/s). At 2e-2 (24 kPa) gassy particles under the foam burst
/// out of the bath and left the tank.
pub const SWELLING_OVERPRESSURE: Real = 5e-3;

/// Kernel sum below which a particle is at a free surface (or in a
/// splash): part of its support is empty.
pub const SURFACE_SUM: Real = 0.9;

/// The fewest bubbles one thread takes in the parallel loops: below it a
/// few dozen bubbles run on one thread (the foam case's 30-60 bubbles took
/// 12.4 s split across threads against 9.3 s serial).
const PARALLEL_GRAIN: usize = 64;

/// How far a bubble and the particles around it may move apart, as a
/// share of its share's smoothing length, before its weights are found
/// anew, 1. Between, the last weights serve the interpolation, the gas
/// fraction and the reaction alike, so they still sum to one and bath plus
/// bubbles keep their momentum; a weight is then off by ~|W'/W| 0.02 H, a
/// few per cent at the support's edge where it is small. Finding them
/// every step cost 0.6 of the bubble phase (2,000 bubbles, 2D).
pub const SHARE_SKIN: Real = 0.02;

/// Every this many surface markings all shares' particles are marked, the
/// rest mark only the shares found anew (`mark_surface`).
const FULL_MARKING: u32 = 8;

/// Mixed into the seed for the draw of the nucleation sites, so that it is
/// a stream of its own.
const SITE_STREAM: u64 = 0x5ee_d51e;

/// Passes of the projection that puts a bubble back out of a pellet.
const PROJECTION_PASSES: usize = 4;

/// The gas the bubbles have handled, mol (per metre in 2D).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BubbleLedger {
    /// Injected by the sources (and given at the start).
    pub injected: Real,
    /// Released to the atmosphere by bursting.
    pub vented: Real,
    /// Taken from the continuum gas held beyond its largest fraction
    /// (handover.rs).
    pub from_continuum: Real,
}

/// How many events of each kind have happened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EventCounts {
    /// Pairs merged.
    pub coalescences: u64,
    /// Bubbles split in two.
    pub splits: u64,
    /// Foam bubbles burst.
    pub bursts: u64,
    /// Bubbles born.
    pub births: u64,
    /// Bubbles made of held continuum gas (handover.rs).
    pub handovers: u64,
}

/// The bath at a bubble, interpolated with its share's weights.
struct Sample<const D: usize> {
    velocity: Vector<D>,
    liquid_density: Real,
    viscosity: Real,
    /// The gas fraction at the bubble less its own share.
    eps_others: Real,
    /// The bubble's own share of it.
    eps_own: Real,
    /// The liquid's vorticity, (x, y, z) (2D: z only), 1/s; zero
    /// without lift.
    vorticity: [Real; 3],
    acceleration: Vector<D>,
    gauge: Real,
    temperature: Option<Real>,
    /// sqrt(2 S:S), 1/s, and the stretching axis; zero without breakup.
    strain_rate: Real,
    stretch: [Real; 3],
}

/// Where a nucleated bubble is born.
#[derive(Clone, Copy, Debug)]
enum BirthSite {
    /// At the surface site of this index, held there.
    Surface(usize),
    /// On the fine of this id, which it carries off.
    Fine(u64),
}

/// Where a bubble was when its share was found, and how far its
/// particles may have moved relative to it since.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct ShareOrigin<const D: usize> {
    id: u64,
    centre: Vector<D>,
    /// The share's smoothing length, m.
    smoothing_length: Real,
    /// sum of max_a |v_a - v_k| dt since, m.
    travel: Real,
}

/// A pair in contact this step (by position in `bubbles`).
#[derive(Clone, Copy, Debug)]
struct Touch {
    i: usize,
    j: usize,
    /// Normal approach speed, m/s (> 0 closing).
    approach: Real,
    /// Reduced effective mass, kg.
    reduced_mass: Real,
    /// Unit normal from j to i.
    normal_ji: [Real; 3],
}

/// Everything the checkpoint carries.
#[derive(Serialize, Deserialize)]
struct Saved<const D: usize> {
    bubbles: Vec<Bubble<D>>,
    next_id: u64,
    ledger: BubbleLedger,
    counts: EventCounts,
    contacts: Vec<((u64, u64), Real)>,
    lifetime_words: u128,
    sources: Vec<SourceState>,
    /// The bath's smoothing length of the last exchange, m (the next
    /// drift's shares use it).
    smoothing_length: Real,
    /// The particles marked at the surface at the last exchange (the next
    /// drift's gas-room bound uses them), and the particle count.
    at_surface: (Vec<u32>, usize),
    /// The shares as they stand (they are kept over steps: SHARE_SKIN).
    shares: Vec<Share>,
    share_ids: Vec<u64>,
    share_origin: Vec<ShareOrigin<D>>,
    shares_fresh: bool,
    marks_due: bool,
    marks_kept: u32,
    /// Last, so that a checkpoint without them is refused as too short.
    growth: GrowthLedger,
    sites: Vec<Site<D>>,
    sites_drawn: bool,
    breakup_count: u64,
    fines: Option<FinesState<D>>,
}

/// The discrete bubbles of a run.
pub struct BubblePhase<const D: usize> {
    config: BubbleConfig,
    gravity: Vector<D>,
    bubbles: Vec<Bubble<D>>,
    sources: Vec<BubbleSource<D>>,
    solids: Vec<Box<dyn SolidsQuery<D>>>,
    lifetimes: ChaCha8Rng,
    next_id: u64,
    ledger: BubbleLedger,
    counts: EventCounts,
    /// (smaller id, larger id) -> time the contact began, s.
    contacts: BTreeMap<(u64, u64), Real>,
    shares: Vec<Share>,
    /// The ids of each share's particles, in its order: a re-sort
    /// of the particles between `drift` and `exchange` shows as a change.
    share_ids: Vec<Vec<u64>>,
    /// Each share's bubble, where it was found and its travel since.
    share_origin: Vec<ShareOrigin<D>>,
    /// The surface marks follow the shares (found with them).
    marks_due: bool,
    /// The shares came from a checkpoint and are checked before use.
    verify_shares: bool,
    /// The fluid's `order_epoch` and particle count the shares' indices
    /// were last known to match (none after a resume): while both hold,
    /// no re-sort moved the particles and the ids need no check.
    checked_order: Option<(u64, usize)>,
    /// The bubbles whose shares were found anew since the surface was last
    /// marked, or all of them (`mark_surface`).
    remark: Vec<u32>,
    remark_all: bool,
    /// Markings since the last of all shares' particles.
    marks_kept: u32,
    grid: CellGrid<D>,
    shares_fresh: bool,
    touches: Vec<Touch>,
    default_density: Real,
    default_viscosity: Real,
    fraction_capped: Real,
    last_h: Real,
    force_scale: Real,
    impulse_scale: Real,
    /// Particles at a free surface or in a splash (kernel sum under
    /// `SURFACE_SUM`) among those the bubbles share with, at the last
    /// exchange: they cannot expand to take gas (write_fractions).
    at_surface: Vec<bool>,
    /// The induced flow's table, two-way with the correction on.
    mobility: Option<SelfInducedMobility<D>>,
    /// The dissolved gas's laws and the fluid's material count, with
    /// mass transfer on.
    solutes: Option<(Box<dyn SoluteLaws>, usize)>,
    /// The share kernel's potentials (growth.rs), with mass transfer.
    potential: Option<KernelPotential>,
    /// dn/dt of each bubble from the last exchange, mol/s (empty without
    /// mass transfer).
    growth_rate: Vec<Real>,
    growth: GrowthLedger,
    /// The step at which the fastest-growing bubble of the last exchange
    /// changes its gas by `MAX_GROWTH_PER_STEP`, s.
    growth_limit: Real,
    /// The surfaces' cavities (nucleation.rs), drawn at the first exchange.
    sites: Vec<Site<D>>,
    sites_drawn: bool,
    /// The Fritz diameter d_F at which a held bubble detaches, m.
    detach_diameter: Real,
    /// Births found by the last exchange, made by the next advance.
    births: Vec<(BirthSite, Newborn<D>)>,
    /// Bubbles of held continuum gas the last exchange found, made by the
    /// next advance (their gas left the bath with the sources).
    handed_over: Vec<Newborn<D>>,
    /// Bubbles (by id) the last exchange found breaking, and their
    /// stretching axes; broken by the next advance.
    breakups: Vec<(u64, Real, [Real; 3])>,
    breakup_count: u64,
    /// Each bubble's strain rate at the last exchange, 1/s (empty without
    /// breakup).
    strain_rates: Vec<Real>,
    /// The fines the bath carries and the bubbles float, with fines on.
    fines: Option<Fines<D>>,
    /// (absorbed id, into id) of this step's coalescences, for the fines.
    merged: Vec<(u64, u64)>,
    /// The fines the last exchange judged as nucleation sites.
    fines_judged: Vec<u64>,
    lost: Option<PhaseError>,
}

impl<const D: usize> BubblePhase<D> {
    /// The phase of `config` (validated) with `sources`, gravity `g`
    /// (m/s^2), and the bath's material density and viscosity (kg/m^3,
    /// Pa s) for a bubble out of reach of every bath particle.
    pub fn new(
        config: BubbleConfig,
        sources: Vec<BubbleSourceConfig>,
        gravity: Vector<D>,
        bath_density: Real,
        bath_viscosity: Real,
    ) -> Self {
        let lifetimes = ChaCha8Rng::seed_from_u64(config.seed);
        // The gas's density is left out of the Fritz balance (1e-4 of the bath's).
        let detach_diameter = config.nucleation.as_ref().map_or(Real::INFINITY, |n| {
            fritz_diameter(
                n.contact_angle,
                config.surface_tension,
                gravity.norm(),
                bath_density,
            )
        });
        let mobility = (config.two_way && config.self_induced_correction)
            .then(SelfInducedMobility::<D>::wendland);
        let fines = config.fines.clone().map(|f| Fines::new(f, config.seed));
        Self {
            sources: sources
                .into_iter()
                .enumerate()
                .map(|(i, s)| BubbleSource::new(s, i))
                .collect(),
            config,
            gravity,
            bubbles: Vec::new(),
            solids: Vec::new(),
            lifetimes,
            next_id: 1,
            ledger: BubbleLedger::default(),
            counts: EventCounts::default(),
            contacts: BTreeMap::new(),
            shares: Vec::new(),
            share_ids: Vec::new(),
            share_origin: Vec::new(),
            marks_due: true,
            verify_shares: false,
            checked_order: None,
            remark: Vec::new(),
            remark_all: true,
            marks_kept: 0,
            grid: CellGrid::default(),
            shares_fresh: false,
            touches: Vec::new(),
            default_density: bath_density,
            default_viscosity: bath_viscosity,
            fraction_capped: 0.0,
            last_h: 0.0,
            force_scale: 0.0,
            impulse_scale: 0.0,
            at_surface: Vec::new(),
            mobility,
            solutes: None,
            potential: None,
            growth_rate: Vec::new(),
            growth: GrowthLedger::default(),
            growth_limit: Real::INFINITY,
            sites: Vec::new(),
            sites_drawn: false,
            detach_diameter,
            births: Vec::new(),
            handed_over: Vec::new(),
            breakups: Vec::new(),
            breakup_count: 0,
            strain_rates: Vec::new(),
            fines,
            merged: Vec::new(),
            fines_judged: Vec::new(),
            lost: None,
        }
    }

    /// Lets the bubbles exchange gas with the bath's dissolved gas, whose
    /// `laws` cover the fluid's `materials` (with `mass_transfer` on).
    pub fn with_solutes(mut self, laws: Box<dyn SoluteLaws>, materials: usize) -> Self {
        self.solutes = Some((laws, materials));
        self.potential = Some(KernelPotential::wendland());
        self
    }

    /// Makes the solid particle at `index` (id `id`) a nucleation site, in
    /// place of the drawn ones (for controlled set-ups; with nucleation on).
    pub fn add_site(&mut self, id: u64, index: usize) {
        self.sites.push(Site {
            particle: id,
            index,
            normal: Vector::<D>::zeros(),
            bubble: None,
        });
        self.sites_drawn = true;
    }

    /// Each bubble's strain rate sqrt(2 S:S) at the last exchange, 1/s
    /// (with breakup; empty without).
    pub fn strain_rates(&self) -> &[Real] {
        &self.strain_rates
    }

    /// The surfaces' nucleation sites (empty before the first exchange).
    pub fn sites(&self) -> &[Site<D>] {
        &self.sites
    }

    /// The gas exchanged with the dissolved gas so far.
    pub fn growth_ledger(&self) -> GrowthLedger {
        self.growth
    }

    /// Adds a solid the bubbles must stay out of (walls, pellets).
    pub fn with_solids(mut self, solids: Box<dyn SolidsQuery<D>>) -> Self {
        self.solids.push(solids);
        self
    }

    /// Places a bubble of radius r (m) at `position` with `velocity` at the
    /// start, at `temperature` (K) and absolute `pressure` (Pa); its share
    /// is phased in like an injected bubble's unless `full_share`.
    pub fn add_bubble(
        &mut self,
        position: Vector<D>,
        velocity: Vector<D>,
        radius: Real,
        temperature: Real,
        pressure: Real,
        full_share: bool,
    ) -> u64 {
        let mut b = Bubble::new(self.next_id, position, radius, temperature, pressure);
        b.velocity = velocity;
        b.liquid_density = self.default_density;
        if full_share {
            b.share = 1.0;
        }
        self.next_id += 1;
        self.ledger.injected += b.moles;
        self.bubbles.push(b);
        self.shares_fresh = false;
        self.next_id - 1
    }

    /// The fines, with fines on.
    pub fn fines(&self) -> Option<&Fines<D>> {
        self.fines.as_ref()
    }

    /// The bubbles.
    pub fn bubbles(&self) -> &[Bubble<D>] {
        &self.bubbles
    }

    /// The configuration.
    pub fn config(&self) -> &BubbleConfig {
        &self.config
    }

    /// The gas ledger.
    pub fn ledger(&self) -> BubbleLedger {
        self.ledger
    }

    /// The event counts.
    pub fn counts(&self) -> EventCounts {
        self.counts
    }

    /// sum over steps of dt sum_k (|F_p| + |F_D| + |F_AM|), N s: the
    /// scale of the momentum the bubbles and the bath have exchanged.
    pub fn exchanged_impulse(&self) -> Real {
        self.impulse_scale
    }

    /// Gas in the bubbles now, mol.
    pub fn in_bubbles(&self) -> Real {
        self.bubbles.iter().map(|b| b.moles).sum()
    }

    /// sum m_g v over the bubbles, kg m/s (per metre in 2D).
    pub fn momentum(&self) -> Vector<D> {
        self.bubbles.iter().fold(Vector::<D>::zeros(), |m, b| {
            m + b.velocity * (b.moles * self.config.molar_mass)
        })
    }

    fn effective_mass(&self, b: &Bubble<D>) -> Real {
        effective_mass(&self.config, b)
    }

    /// The share of a bubble's volume in the bath now: phased in, and
    /// only the submerged part of a foam bubble.
    fn shared_volume(&self, b: &Bubble<D>) -> Real {
        // A held bubble may sit on a pellet floating at the surface: only
        // its part in the bath, as a foam bubble's.
        let submerged = match b.state {
            BubbleState::Submerged => 1.0,
            BubbleState::Foam | BubbleState::Attached => b.kernel_sum.clamp(0.0, 1.0),
        };
        b.share * submerged * b.volume()
    }

    /// Finds every bubble's share anew.
    fn refresh_shares(&mut self, p: &Particles<D>, domain: &Domain<D>, h: Real) {
        self.share_origin.clear();
        self.shares_fresh = false;
        self.refresh_stale_shares(p, domain, h);
    }

    /// Finds anew the shares of the bubbles that are new or changed since
    /// their share was found, or that may have moved apart from their
    /// particles by more than SHARE_SKIN of its smoothing length (all of
    /// them when the bubbles themselves changed: born, merged, split,
    /// burst). A kept share still sums to one.
    fn refresh_stale_shares(&mut self, p: &Particles<D>, domain: &Domain<D>, h: Real) {
        let factor = self.config.share_smoothing;
        let same_bubbles = self.shares.len() == self.bubbles.len()
            && self.share_origin.len() == self.bubbles.len()
            && self
                .bubbles
                .iter()
                .zip(&self.share_origin)
                .all(|(b, o)| b.id == o.id);
        if !same_bubbles {
            self.share_origin.clear();
        }
        let stale: Vec<bool> = (0..self.bubbles.len())
            .map(|k| {
                let b = &self.bubbles[k];
                let Some(o) = self.share_origin.get(k) else {
                    return true;
                };
                let hk = share_smoothing_length(h, b.radius, factor);
                let moved = domain.displacement(&b.position, &o.centre).norm() + o.travel;
                (hk / o.smoothing_length - 1.0).abs() > 1e-3
                    || moved > SHARE_SKIN * o.smoothing_length
            })
            .collect();
        if self.shares_fresh && !stale.iter().any(|&x| x) {
            return;
        }
        if same_bubbles && self.shares_fresh {
            self.remark
                .extend((0..stale.len()).filter(|&k| stale[k]).map(|k| k as u32));
        } else {
            self.remark_all = true;
        }
        let cell = self
            .bubbles
            .iter()
            .map(|b| support_of(share_smoothing_length(h, b.radius, factor)))
            .fold(support_of(h * factor), Real::max);
        self.grid = particle_grid(p, domain, cell);
        self.shares.resize_with(self.bubbles.len(), Share::default);
        self.share_origin.resize(
            self.bubbles.len(),
            ShareOrigin {
                id: 0,
                centre: Vector::<D>::zeros(),
                smoothing_length: 1.0,
                travel: 0.0,
            },
        );
        self.share_ids.resize_with(self.bubbles.len(), Vec::new);
        let grid = &self.grid;
        self.bubbles
            .par_iter_mut()
            .zip(self.shares.par_iter_mut())
            .zip(self.share_origin.par_iter_mut())
            .zip(self.share_ids.par_iter_mut())
            .zip(stale.par_iter())
            .with_min_len(PARALLEL_GRAIN)
            .for_each(|((((b, s), o), ids), &stale)| {
                if !stale {
                    return;
                }
                let hk = share_smoothing_length(h, b.radius, factor);
                share_at(p, grid, domain, &b.position, hk, s);
                ids.clear();
                ids.extend(s.weights.iter().map(|&(a, _)| p.id[a as usize]));
                b.kernel_sum = s.kernel_sum;
                *o = ShareOrigin {
                    id: b.id,
                    centre: b.position,
                    smoothing_length: hk,
                    travel: 0.0,
                };
            });
        self.shares_fresh = true;
        self.marks_due = true;
    }

    /// Adds to each share's travel the most its particles can have moved
    /// relative to its bubble over `dt`: max |v_a - v_k| dt.
    fn add_share_travel(&mut self, p: &Particles<D>, dt: Real) {
        self.share_origin
            .par_iter_mut()
            .zip(self.shares.par_iter())
            .zip(self.bubbles.par_iter())
            .with_min_len(PARALLEL_GRAIN)
            .for_each(|((o, s), b)| {
                let fastest = s
                    .weights
                    .iter()
                    .map(|&(a, _)| (p.velocity[a as usize] - b.velocity).norm_squared())
                    .fold(0.0, Real::max);
                o.travel += fastest.sqrt() * dt;
            });
    }

    /// Whether the shares still point at the particles they were found on
    /// (a re-sort moves them; a checkpoint may not match its run).
    fn shares_match(&self, p: &Particles<D>) -> bool {
        self.shares.len() == self.share_ids.len()
            && self.shares.iter().zip(&self.share_ids).all(|(s, ids)| {
                s.weights.len() == ids.len()
                    && s.weights
                        .iter()
                        .zip(ids)
                        .all(|(&(a, _), &id)| p.id.get(a as usize) == Some(&id))
            })
    }

    /// Flags, among the particles the bubbles share with, those whose
    /// kernel sum (self, bath, walls and pellets) is under `SURFACE_SUM`.
    /// Only the shares found anew since the last marking are marked again
    /// (`remark`), unless the bubbles or the particles changed (`remark_all`)
    /// or `FULL_MARKING` markings have passed: a kept share's particles keep
    /// their marks that long (a foam bubble riding with its surface
    /// particles keeps its share while their neighbours change).
    fn mark_surface(&mut self, ctx: &StepContext<D>) {
        let p = ctx.particles;
        let all = self.remark_all
            || self.at_surface.len() != p.len()
            || self.marks_kept + 1 >= FULL_MARKING;
        if all {
            self.at_surface.clear();
            self.at_surface.resize(p.len(), false);
            self.marks_kept = 0;
        } else {
            self.marks_kept += 1;
        }
        let self_weight = sph_kernels::with_kernel!(ctx.config.kernel, K => {
            sph_kernels::Kernel::<K, D>::new(ctx.h()).w(0.0)
        });
        let mut seen = vec![false; p.len()];
        let mut marked: Vec<usize> = Vec::new();
        let shares: Box<dyn Iterator<Item = &Share>> = if all {
            Box::new(self.shares.iter())
        } else {
            Box::new(
                self.remark
                    .iter()
                    .filter_map(|&k| self.shares.get(k as usize)),
            )
        };
        for s in shares {
            for &(a, _) in &s.weights {
                let a = a as usize;
                if !seen[a] && a < ctx.neighbours.particles() {
                    seen[a] = true;
                    marked.push(a);
                }
            }
        }
        let sums: Vec<(usize, bool)> = marked
            .par_iter()
            .with_min_len(16 * PARALLEL_GRAIN)
            .map(|&a| {
                let pairs = ctx.neighbours.of(a);
                let mut sum = p.mass[a] / p.density[a] * self_weight;
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    sum += p.mass[b] / p.density[b] * pairs.w[k];
                }
                (a, sum < SURFACE_SUM)
            })
            .collect();
        for (a, surface) in sums {
            self.at_surface[a] = surface;
        }
        self.remark.clear();
        self.remark_all = false;
    }

    /// Moves the particles' gas fraction toward the bubbles' shares, by at
    /// most `swelling_rate` dt: a weakly-compressible particle cannot
    /// swell faster than its sound speed allows (the continuum gas's
    /// swelling lag, gas-continuum's transport.rs). Without the lag, foam
    /// bubbles crowding the surface raised fractions faster than the
    /// particles could expand: the 2D bubble scene stopped at 1.3 s with a
    /// particle's liquid compressed 50 %.
    fn write_fractions(&mut self, p: &mut Particles<D>, dt: Real) {
        let current = sph_fluid::take_gas_fraction_part(p, GasForm::Bubbles);
        let mut eps = vec![0.0; current.len()];
        for (b, s) in self.bubbles.iter().zip(&self.shares) {
            let v = self.shared_volume(b);
            for &(a, w) in &s.weights {
                let a = a as usize;
                eps[a] += v * w * p.density[a] / p.mass[a];
            }
        }
        let step = self.config.swelling_rate * dt;
        let rho0 = self.default_density;
        let mut capped = 0.0;
        let continuum = sph_fluid::other_gas_fraction_part(p, GasForm::Bubbles);
        for (a, e) in eps.iter_mut().enumerate() {
            // A particle at the surface or in a splash takes no more gas
            // than it has room for: its liquid rho/(1 - eps) at most
            // SWELLING_OVERPRESSURE above rho0. With few neighbours its
            // density cannot fall as it swells, so the gas it is given
            // compresses its liquid instead. (Without the bound a splash
            // particle among foam bubbles rose to eps 0.26 at its
            // unexpanded density, 20 % over rho0: the 2D bubble scene
            // stopped at 1.5 s.) Inside the bath the pressure expands a
            // particle as it swells, and the bound would refuse the
            // particles the bath's own weight compresses.
            let cap = if self.at_surface.get(a).copied().unwrap_or(false) {
                let room = (1.0 - p.density[a] / (rho0 * (1.0 + SWELLING_OVERPRESSURE))).max(0.0);
                self.config.max_fraction.min(room)
            } else {
                self.config.max_fraction
            };
            // With the continuum gas beside, the sum stays within the cap.
            let cap = match continuum {
                Some(c) => (cap - c[a]).max(0.0),
                None => cap,
            };
            if *e > cap {
                capped += (*e - cap) * p.mass[a] / p.density[a];
                *e = cap;
            }
            *e = current[a] + (*e - current[a]).clamp(-step, step);
        }
        self.fraction_capped = capped;
        sph_fluid::set_gas_fraction_part(p, GasForm::Bubbles, eps);
    }

    /// Two-way: the liquid's acceleration at each bubble from the bath's
    /// half-step velocities at it (`path_rate_of`), filtered over
    /// `FILTER_TIME`; each bubble's sample is kept for the next drift.
    fn sample_path(&mut self, half_velocity: &[Vector<D>], dt: Real) {
        let filter = 1.0 - (-dt / FILTER_TIME).exp();
        self.bubbles
            .par_iter_mut()
            .zip(self.shares.par_iter())
            .with_min_len(PARALLEL_GRAIN)
            .for_each(|(b, s)| {
                if s.weights.is_empty() {
                    b.liquid_sampled = false;
                    return;
                }
                let seen = s.weights.iter().fold(Vector::<D>::zeros(), |sum, &(a, w)| {
                    sum + half_velocity[a as usize] * w
                });
                if b.liquid_sampled {
                    let rate = path_rate_of(
                        &seen,
                        &b.liquid_half_velocity,
                        b.half_step,
                        dt,
                        &b.bath_push,
                    );
                    b.liquid_acceleration += (rate - b.liquid_acceleration) * filter;
                }
                b.liquid_half_velocity = seen;
                b.half_step = dt;
                b.liquid_sampled = true;
            });
    }

    fn open_and_drift(&mut self, domain: &Domain<D>, dt: Real) {
        if let Some(f) = &mut self.fines {
            f.before_drift(&self.bubbles);
        }
        for b in &mut self.bubbles {
            b.velocity += b.acceleration * (0.5 * dt);
            b.position += b.velocity * dt;
            domain.wrap(&mut b.position);
        }
        self.keep_out_of_solids();
        if let Some(f) = &mut self.fines {
            f.drift(&self.bubbles, &self.solids, domain, dt);
        }
    }

    fn keep_out_of_solids(&mut self) {
        let mut found = Vec::new();
        for b in &mut self.bubbles {
            for s in &self.solids {
                found.clear();
                s.contacts(&b.position, b.radius, &mut found);
                for c in &found {
                    let excess = c.depth - MAX_SOLID_OVERLAP * b.radius;
                    if excess > 0.0 {
                        push_out(b, &c.normal, excess, &c.velocity);
                    }
                }
            }
        }
    }

    fn stiffness(&self, reduced_radius: Real) -> Real {
        stiffness::<D>(&self.config, reduced_radius)
    }

    /// Contact forces on every bubble, N; records the touching pairs.
    fn contact_forces(&mut self, domain: &Domain<D>) -> Vec<Vector<D>> {
        let n = self.bubbles.len();
        let mut force = vec![Vector::<D>::zeros(); n];
        self.touches.clear();
        if n == 0 {
            return force;
        }
        let r_max = self.bubbles.iter().map(|b| b.radius).fold(0.0, Real::max);

        let reach = 2.0 * r_max * (1.0 + self.config.foam_cohesion_range);
        let positions: Vec<Vector<D>> = self.bubbles.iter().map(|b| b.position).collect();
        let grid = CellGrid::build(domain, reach, &positions, |_| true);
        let e = self.config.restitution;
        for i in 0..n {
            let bi = &self.bubbles[i];
            let mut pairs = Vec::new();
            grid.for_each_near(domain, &bi.position, |j| {
                if j > i {
                    pairs.push(j);
                }
            });
            for j in pairs {
                let bj = &self.bubbles[j];
                let d = domain.displacement(&bi.position, &bj.position);
                let dist = d.norm();
                if dist == 0.0 {
                    continue;
                }
                let rstar = reduced(bi.radius, bj.radius);
                let delta = bi.radius + bj.radius - dist;
                let cohesive = bi.state == BubbleState::Foam && bj.state == BubbleState::Foam;
                let reach = if cohesive {
                    -self.config.foam_cohesion_range * rstar
                } else {
                    0.0
                };
                if delta <= reach {
                    continue;
                }
                let normal = d / dist;
                let (mi, mj) = (self.effective_mass(bi), self.effective_mass(bj));
                let mstar = mi * mj / (mi + mj);
                let law = SpringDashpot::new(self.stiffness(rstar), e, mstar);
                let approach = -(bi.velocity - bj.velocity).dot(&normal);
                // The linear law as it is (its dashpot may pull at the end of
                // a contact): then e and t_c are exactly those of contact.rs.
                // Clipping it to push only raised e from 0.5 to 0.55.
                let f = law.force(delta, approach);
                force[i] += normal * f;
                force[j] -= normal * f;
                if delta > 0.0 {
                    let mut nj = [0.0; 3];
                    nj[..D].copy_from_slice(normal.as_slice());
                    self.touches.push(Touch {
                        i,
                        j,
                        approach,
                        reduced_mass: mstar,
                        normal_ji: nj,
                    });
                }
            }
        }
        // A solid pushes and never pulls: its dashpot's pull at the end of
        // a contact would be handed to the bath around the bubble, toward
        // the wall (the 2D scene's bath leaked through its walls).
        let mut found: Vec<SolidContact<D>> = Vec::new();
        for (i, b) in self.bubbles.iter().enumerate() {
            let m = self.effective_mass(b);
            let law = SpringDashpot::new(self.stiffness(b.radius), e, m);
            for s in &self.solids {
                found.clear();
                s.contacts(&b.position, b.radius, &mut found);
                for c in &found {
                    let approach = -(b.velocity - c.velocity).dot(&c.normal);
                    force[i] += c.normal * law.force(c.depth, approach).max(0.0);
                }
            }
        }
        force
    }

    /// Contacts with pellets, through their SPH particles: each pellet
    /// (`body` field) touches a bubble at its particle nearest the centre,
    /// a sphere of radius dx/2, with the wall stiffness (R* = r). Adds the
    /// force to `force` and returns (particle, force on it) for the
    /// reactions.
    fn pellet_contacts(
        &mut self,
        p: &Particles<D>,
        domain: &Domain<D>,
        spacing: Real,
        force: &mut [Vector<D>],
    ) -> Vec<(usize, Vector<D>)> {
        let mut reactions = Vec::new();
        let Some(body) = p.scalar(BODY_FIELD) else {
            return reactions;
        };
        let e = self.config.restitution;
        let grain = 0.5 * spacing;
        for (k, b) in self.bubbles.iter_mut().enumerate() {
            // Nearest particle of each pellet: (body, particle, distance).
            let mut nearest: Vec<(u32, usize, Real)> = Vec::new();
            let reach = b.radius + grain;
            self.grid.for_each_near(domain, &b.position, |a| {
                if p.kind[a] != ParticleKind::Rigid {
                    return;
                }
                let d = domain.displacement(&b.position, &p.position[a]).norm();
                if d >= reach {
                    return;
                }
                let id = body[a] as u32;
                match nearest.iter_mut().find(|n| n.0 == id) {
                    Some(n) if d < n.2 => *n = (id, a, d),
                    Some(_) => {}
                    None => nearest.push((id, a, d)),
                }
            });
            for &(_, a, d) in &nearest {
                if d <= 0.0 {
                    continue;
                }
                let normal = domain.displacement(&b.position, &p.position[a]) / d;
                let depth = reach - d;
                let m = effective_mass(&self.config, b);
                let law = SpringDashpot::new(stiffness::<D>(&self.config, b.radius), e, m);
                let approach = -(b.velocity - p.wall_velocity[a]).dot(&normal);
                let f = normal * law.force(depth, approach).max(0.0);
                force[k] += f;
                reactions.push((a, -f));
            }
        }
        reactions
    }

    /// Puts back every bubble sunk past `MAX_SOLID_OVERLAP` r into a
    /// pellet, against its deepest particle (a sphere of dx/2), in a few
    /// passes (moving off one particle can bring the next one closer), and
    /// removes its velocity into the pellet. After the bubbles are resized.
    /// The velocity removed is not handed on: handing its impulse
    /// m_eff dv to the pellet (and the reaction to the bath) raised the
    /// plate's push from 0.91 to 1.51 of the bubble's buoyancy in case
    /// bubble_under_plate_2d.
    fn keep_out_of_pellets(&mut self, p: &Particles<D>, domain: &Domain<D>, spacing: Real) {
        if p.scalar(BODY_FIELD).is_none() {
            return;
        }
        let grain = 0.5 * spacing;
        for b in &mut self.bubbles {
            let reach = b.radius + grain;
            for _ in 0..PROJECTION_PASSES {
                let mut deepest: Option<(usize, Real)> = None;
                self.grid.for_each_near(domain, &b.position, |a| {
                    if p.kind[a] == ParticleKind::Rigid {
                        let d = domain.displacement(&b.position, &p.position[a]).norm();
                        if deepest.is_none_or(|(_, dd)| d < dd) {
                            deepest = Some((a, d));
                        }
                    }
                });
                let Some((a, d)) = deepest else { break };
                let excess = reach - d - MAX_SOLID_OVERLAP * b.radius;
                if excess <= 0.0 || d <= 0.0 {
                    break;
                }
                let normal = domain.displacement(&b.position, &p.position[a]) / d;
                push_out(b, &normal, excess, &p.wall_velocity[a]);
            }
        }
    }

    fn liquid_at(&self, b: &Bubble<D>, viscosity: Real) -> Liquid {
        liquid(&self.config, &self.gravity, b.liquid_density, viscosity)
    }

    fn draw_lifetime(&mut self) -> Real {
        let tau = self.config.foam_lifetime;
        match self.config.lifetime_distribution {
            LifetimeDistribution::Exponential => {
                let u: Real = 1.0 - self.lifetimes.random::<Real>();
                -tau * u.ln()
            }
            LifetimeDistribution::Fixed => tau,
        }
    }

    /// Coalescences and splits from this step's contacts, at time `now`.
    fn collide(&mut self, now: Real, density: Real) {
        let mut in_contact = BTreeMap::new();
        let mut merges: Vec<(usize, usize)> = Vec::new();
        let mut splits: Vec<(usize, [Real; 3])> = Vec::new();
        let mut used = vec![false; self.bubbles.len()];
        let film = Film {
            initial: self.config.film_initial,
            rupture: self.config.film_rupture,
        };
        for t in self.touches.clone() {
            let (bi, bj) = (&self.bubbles[t.i], &self.bubbles[t.j]);
            let key = (bi.id.min(bj.id), bi.id.max(bj.id));
            let began = self.contacts.get(&key).copied();
            in_contact.insert(key, began.unwrap_or(now));
            if used[t.i] || used[t.j] {
                continue;
            }
            if began.is_none() && self.config.split {
                // A new contact: is its energy enough to split one of them?
                let energy = 0.5 * t.reduced_mass * t.approach.max(0.0).powi(2);
                let sigma = self.config.surface_tension;
                let (big, small) = if bi.radius >= bj.radius {
                    (t.i, t.j)
                } else {
                    (t.j, t.i)
                };
                let min_r = 0.5 * self.config.min_diameter;
                let pick = [big, small].into_iter().find(|&k| {
                    let r = self.bubbles[k].radius;
                    energy > split_energy::<D>(r, sigma) && daughter_radius::<D>(r) >= min_r
                });
                if let Some(k) = pick {
                    splits.push((k, t.normal_ji));
                    used[t.i] = true;
                    used[t.j] = true;
                    in_contact.remove(&key);
                    continue;
                }
            }
            if self.config.coalescence {
                let since = now - began.unwrap_or(now);
                if since
                    >= drainage_time(
                        bi.radius,
                        bj.radius,
                        density,
                        self.config.surface_tension,
                        film,
                    )
                {
                    merges.push((t.i, t.j));
                    used[t.i] = true;
                    used[t.j] = true;
                    in_contact.remove(&key);
                }
            }
        }
        self.contacts = in_contact;
        let mut remove = vec![false; self.bubbles.len()];
        for (i, j) in merges {
            self.merged.push((self.bubbles[j].id, self.bubbles[i].id));
            self.merge(i, j);
            remove[j] = true;
            self.counts.coalescences += 1;
        }
        let mut born = Vec::new();
        for (k, n) in splits {
            born.push(self.split(k, n));
            self.counts.splits += 1;
        }
        let mut k = 0;
        self.bubbles.retain(|_| {
            k += 1;
            !remove[k - 1]
        });
        self.bubbles.extend(born);
    }

    /// Merges bubble j into bubble i: moles and sum m_g v conserved, the
    /// merged bubble at the centre of volume.
    fn merge(&mut self, i: usize, j: usize) {
        let bj = self.bubbles[j].clone();
        let bi = &mut self.bubbles[i];
        let (vi, vj) = (bi.volume(), bj.volume());
        let (ni, nj) = (bi.moles, bj.moles);
        let offset = bj.position - bi.position;
        bi.position += offset * (vj / (vi + vj));
        bi.velocity = (bi.velocity * ni + bj.velocity * nj) / (ni + nj);
        bi.acceleration = (bi.acceleration * ni + bj.acceleration * nj) / (ni + nj);
        bi.share = (bi.share * vi + bj.share * vj) / (vi + vj);
        bi.moles = ni + nj;
        bi.radius = Space::<D>::ball_radius(vi + vj);
        bi.liquid_sampled = false;
        if bj.state == BubbleState::Submerged {
            bi.state = BubbleState::Submerged;
            bi.foam_age = 0.0;
            bi.lifetime = Real::INFINITY;
        }
    }

    /// Splits bubble k into two equal daughters side by side across the
    /// collision normal; returns the second (the first replaces k). Each
    /// daughter has half the gas at the parent's velocity, so sum m_g v is
    /// kept. The split's surface energy is not taken out of the motion:
    /// the drag dissipates the collision's energy within its relaxation
    /// time either way.
    fn split(&mut self, k: usize, normal: [Real; 3]) -> Bubble<D> {
        let n = Vector::<D>::from_fn(|a, _| normal[a]);
        let mut across = Vector::<D>::zeros();
        across[0] = -n[1];
        across[1] = n[0];
        self.split_along(k, across)
    }

    /// Splits bubble k into two equal daughters at +-r_d along `across`
    /// (x if zero); returns the second (the first replaces k).
    fn split_along(&mut self, k: usize, mut across: Vector<D>) -> Bubble<D> {
        if across.norm() == 0.0 {
            across[0] = 1.0;
        }
        let across = across.normalize();
        let id = self.next_id;
        self.next_id += 1;
        let parent = &mut self.bubbles[k];
        parent.moles *= 0.5;
        let rd = daughter_radius::<D>(parent.radius);
        parent.radius = rd;
        parent.liquid_sampled = false;
        let mut second = parent.clone();
        second.id = id;
        parent.position += across * rd;
        second.position -= across * rd;
        second
    }

    /// Adds the last exchange's mass transfer to the bubbles (the bath got
    /// its share as the exchange's sources); a bubble that gave all its gas
    /// is gone.
    fn grow(&mut self, dt: Real) {
        if self.growth_rate.len() != self.bubbles.len() {
            return;
        }
        let mut absorbed = 0.0;
        for (b, &rate) in self.bubbles.iter_mut().zip(&self.growth_rate) {
            if rate != 0.0 {
                // All of it when the rate asks for all (round-off left none).
                let dn = if rate * dt <= -b.moles * (1.0 - 1e-9) {
                    -b.moles
                } else {
                    rate * dt
                };
                b.moles += dn;
                absorbed += dn;
                b.resize();
            }
        }
        self.growth.absorbed += absorbed;
        self.growth_rate.clear();
    }

    /// Removes the bubbles that gave all their gas to the bath (after the
    /// collisions, whose contacts index the bubbles as they were).
    fn remove_dissolved(&mut self) {
        let before = self.bubbles.len();
        self.bubbles.retain(|b| b.moles > 0.0);
        self.growth.dissolutions += (before - self.bubbles.len()) as u64;
    }

    /// The breakups the last exchange found: each bubble into two equal
    /// daughters along its stretching axis (breakup.rs).
    fn break_up(&mut self) {
        for (id, moles, axis) in std::mem::take(&mut self.breakups) {
            let Some(k) = self.bubbles.iter().position(|b| b.id == id) else {
                continue;
            };
            // Already split, merged or grown by the collisions: the next
            // exchange judges it anew.
            let b = &self.bubbles[k];
            if b.state != BubbleState::Submerged
                || b.moles != moles
                || self.bubbles.len() >= MAX_BUBBLES
            {
                continue;
            }
            let across = Vector::<D>::from_fn(|a, _| axis[a]);
            let second = self.split_along(k, across);
            self.bubbles.push(second);
            self.breakup_count += 1;
        }
    }

    /// Held bubbles at their Fritz diameter let go and rise; one whose
    /// site has come to the free surface (a pellet floating up) opens
    /// there and bursts in this step (`foam_and_bursts`): released as a
    /// free bubble of the cavity's size it would rise nowhere and, far
    /// below the flow's scales, limit the step.
    fn detach(&mut self) {
        let surface = self.config.foam_threshold;
        for b in &mut self.bubbles {
            if b.state != BubbleState::Attached {
                continue;
            }
            if b.wetted && b.kernel_sum < surface {
                b.state = BubbleState::Foam;
                b.foam_age = 0.0;
                b.lifetime = 0.0;
            } else if 2.0 * b.radius >= self.detach_diameter {
                b.state = BubbleState::Submerged;
                self.growth.detachments += 1;
            }
        }
    }

    /// Draws the sites at the first call; then finds each site's particle
    /// and normal, and puts each held bubble on its site, at its velocity.
    fn hold_attached(&mut self, ctx: &StepContext<D>) {
        let Some(n) = &self.config.nucleation else {
            return;
        };
        let p = ctx.particles;
        let domain = ctx.domain();
        let spacing = ctx.config.spacing;
        if !self.sites_drawn {
            let mut surface: Vec<(u64, usize)> =
                surface_particles(p, ctx.neighbours, domain, spacing, n.on_walls, n.on_pellets)
                    .into_iter()
                    .map(|a| (p.id[a], a))
                    .collect();
            // In id order: the draw does not depend on the particles' order.
            surface.sort_unstable();
            let chance = (n.site_density * spacing.powi(D as i32 - 1)).min(1.0);
            let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed ^ SITE_STREAM);
            for (id, a) in surface {
                if rng.random::<Real>() < chance {
                    self.sites.push(Site {
                        particle: id,
                        index: a,
                        normal: outward_normal(p, ctx.neighbours, domain, spacing, a),
                        bubble: None,
                    });
                }
            }
            self.sites_drawn = true;
        }
        let mut finder = ParticleFinder::new(p);
        for s in &mut self.sites {
            if let Some(a) = finder.find(s.particle, s.index) {
                s.index = a;
                let normal = outward_normal(p, ctx.neighbours, domain, spacing, a);
                // Out of the bath (a pellet lifted clear) it keeps the last.
                if normal != Vector::<D>::zeros() {
                    s.normal = normal;
                }
            }
        }
        reconcile(&mut self.sites, &mut self.bubbles);
        let by_id: HashMap<u64, usize> = self
            .bubbles
            .iter()
            .enumerate()
            .filter(|(_, b)| b.state == BubbleState::Attached)
            .map(|(k, b)| (b.id, k))
            .collect();
        for s in &self.sites {
            let Some(id) = s.bubble else { continue };
            if let Some(&k) = by_id.get(&id) {
                let b = &mut self.bubbles[k];
                b.position = held_centre(p, s.index, &s.normal, spacing, b.radius);
                domain.wrap(&mut b.position);
                b.velocity = p.velocity[s.index];
            }
        }
    }

    /// A bubble of the cavities' radius at each free site whose bath can
    /// feed it (nucleation.rs), its gas taken from the site's fluid
    /// neighbours with their kernel weights into `source` (mol/s); the
    /// bubbles are made by the step's `advance` (an exchange without one,
    /// the scheme's first, leaves the bath as it is).
    fn nucleate(&mut self, ctx: &StepContext<D>, source: &mut [Real]) {
        let (Some(nc), Some((laws, materials))) = (&self.config.nucleation, &self.solutes) else {
            return;
        };
        let p = ctx.particles;
        let Some(n) = p.scalar(DISSOLVED_GAS) else {
            return;
        };
        let temperature_field = p.scalar(TEMPERATURE);
        let (rc, dt, spacing) = (nc.cavity_radius, ctx.dt, ctx.config.spacing);
        let hk = share_smoothing_length(ctx.h(), rc, self.config.share_smoothing);
        let domain = ctx.domain();
        let mut grid = None;
        let bubbles = &self.bubbles;
        let config = &self.config;
        // A bubble of radius r_c at `centre` if the bath there can feed it:
        // its gas leaves the particles around into `source`.
        let mut try_birth = |centre: Vector<D>,
                             velocity: Vector<D>,
                             source: &mut [Real],
                             born: &[(BirthSite, Newborn<D>)]| {
            // Not inside a bubble (the one that just left still covers
            // its site for a while), nor overlapping one born this step
            // (two fines closer than 2 r_c).
            if bubbles
                .iter()
                .any(|b| domain.displacement(&b.position, &centre).norm() < b.radius + rc)
                || born
                    .iter()
                    .any(|(_, nb)| domain.displacement(&nb.centre, &centre).norm() < 2.0 * rc)
            {
                return None;
            }
            // Over the share the new bubble will have: its growth reads the
            // same bath (a narrower read next to a reacting pellet saw more
            // gas than the bubble then found, and it dissolved at once).
            let grid = grid.get_or_insert_with(|| particle_grid(p, domain, support_of(hk)));
            let mut share = Share::default();
            share_at(p, grid, domain, &centre, hk, &mut share);
            // Not at the free surface: there the gas vents.
            if share.weights.is_empty() || share.kernel_sum < config.foam_threshold {
                return None;
            }
            let sampled = crate::growth::sample(&share, p, n, laws.as_ref(), *materials);
            if sampled.weight <= 0.0 {
                return None;
            }
            let liquid = config.ambient_pressure + interpolate(&share, |b| p.pressure[b]).max(0.0);
            let t = match (temperature_field, config.temperature) {
                (Some(t), _) => interpolate(&share, |b| t[b]),
                (None, Some(t)) => t,
                (None, None) => Real::NAN,
            };
            let p_gas = crate::growth::gas_pressure(liquid, config.surface_tension, rc, D);
            let c_sat = crate::growth::saturation(&sampled, laws.as_ref(), t, p_gas)?;
            if !(t.is_finite() && sampled.concentration > c_sat) {
                return None;
            }
            // Its size by the ideal gas at the liquid's pressure, as every
            // bubble's here.
            let moles = moles_in::<D>(rc, t, liquid);
            let carriers: Vec<(usize, Real)> = share
                .weights
                .iter()
                .map(|&(b, w)| (b as usize, w))
                .filter(|&(b, _)| crate::growth::carries(p, laws.as_ref(), b))
                .collect();
            let enough = carriers.iter().all(|&(b, w)| {
                let already = (-source[b] * dt).max(0.0);
                moles * w / sampled.weight + already <= MAX_DRAIN * n[b]
            });
            if !enough {
                return None;
            }
            for &(b, w) in &carriers {
                source[b] -= moles * w / sampled.weight / dt;
            }
            Some(Newborn {
                centre,
                velocity,
                temperature: t,
                pressure: liquid,
                moles,
            })
        };
        let mut born = Vec::new();
        for (i, site) in self.sites.iter().enumerate() {
            let a = site.index;
            if site.bubble.is_some()
                || p.id.get(a) != Some(&site.particle)
                || site.normal == Vector::<D>::zeros()
            {
                continue;
            }
            let centre = held_centre(p, a, &site.normal, spacing, rc);
            if let Some(b) = try_birth(centre, p.velocity[a], source, &born) {
                born.push((BirthSite::Surface(i), b));
            }
        }
        if let (true, Some(fines)) = (nc.on_fines, &self.fines) {
            // A free fine whose bath was sampled this step (fines.rs), its
            // bubble above it.
            let up = if self.gravity.norm() > 0.0 {
                -self.gravity.normalize()
            } else {
                Vector::<D>::from_fn(|a, _| if a == D - 1 { 1.0 } else { 0.0 })
            };
            let r_p = 0.5 * fines.config().diameter;
            self.fines_judged.clear();
            for f in fines.fines() {
                if f.carrier.is_some()
                    || f.bath.is_none_or(|b| !b.has_liquid())
                    || !f.nucleation_due
                {
                    continue;
                }
                // Judged once a sample: the bath there changes as it moves.
                self.fines_judged.push(f.id);
                let centre = f.position + up * (rc + r_p);
                if let Some(b) = try_birth(centre, f.velocity, source, &born) {
                    born.push((BirthSite::Fine(f.id), b));
                }
            }
        }
        self.births = born;
    }

    /// The bubbles the last exchange found born (their gas left the bath
    /// with its sources), held on their sites.
    fn give_birth(&mut self, domain: &Domain<D>) {
        let Some(nc) = &self.config.nucleation else {
            return;
        };
        let rc = nc.cavity_radius;
        // The fines judged by the exchange whose births these are (the
        // scheme's first exchange has no advance: its judgement is made anew).
        if let Some(f) = &mut self.fines {
            f.judged(&std::mem::take(&mut self.fines_judged));
        }
        for (site, birth) in std::mem::take(&mut self.births) {
            if self.bubbles.len() >= MAX_BUBBLES {
                break;
            }
            let moles = birth.moles;
            let id = self.add_born(domain, &birth, rc);
            match site {
                BirthSite::Surface(i) => {
                    if let Some(b) = self.bubbles.last_mut() {
                        b.state = BubbleState::Attached;
                    }
                    self.sites[i].bubble = Some(id);
                }
                BirthSite::Fine(fine) => {
                    let down = self
                        .gravity
                        .try_normalize(0.0)
                        .unwrap_or_else(Vector::<D>::zeros);
                    if let (Some(f), Some(b)) = (&mut self.fines, self.bubbles.last()) {
                        f.carry_off(fine, b, down, domain);
                    }
                }
            }
            self.growth.nucleated += moles;
            self.growth.nucleations += 1;
        }
    }

    /// Adds `birth` as a submerged bubble of radius r (m), its centre
    /// wrapped into the domain; returns its id.
    fn add_born(&mut self, domain: &Domain<D>, birth: &Newborn<D>, radius: Real) -> u64 {
        let mut centre = birth.centre;
        domain.wrap(&mut centre);
        let mut b = Bubble::new(
            self.next_id,
            centre,
            radius,
            birth.temperature,
            birth.pressure,
        );
        self.next_id += 1;
        b.velocity = birth.velocity;
        b.liquid_density = self.default_density;
        b.moles = birth.moles;
        self.bubbles.push(b);
        self.shares_fresh = false;
        self.next_id - 1
    }

    /// The bubbles of held continuum gas the last exchange found (their
    /// gas left the continuum with its sinks).
    fn make_handed_over(&mut self, domain: &Domain<D>) {
        for birth in std::mem::take(&mut self.handed_over) {
            let volume = crate::bubble::gas_volume(birth.moles, birth.temperature, birth.pressure);
            let radius = Space::<D>::ball_radius(volume);
            self.add_born(domain, &birth, radius);
            self.ledger.from_continuum += birth.moles;
            self.counts.handovers += 1;
        }
    }

    fn foam_and_bursts(&mut self, dt: Real) {
        let threshold = self.config.foam_threshold;
        let mut vented = 0.0;
        let mut bursts = 0;
        let mut joined = Vec::new();
        for (i, b) in self.bubbles.iter_mut().enumerate() {
            b.age += dt;
            match b.state {
                BubbleState::Submerged => {
                    if b.wetted && b.kernel_sum < threshold {
                        joined.push(i);
                    }
                }
                BubbleState::Foam => b.foam_age += dt,
                BubbleState::Attached => {}
            }
        }
        for i in joined {
            let lifetime = self.draw_lifetime();
            let b = &mut self.bubbles[i];
            b.state = BubbleState::Foam;
            b.foam_age = 0.0;
            b.lifetime = lifetime;
        }
        self.bubbles.retain(|b| {
            let burst = b.state == BubbleState::Foam && b.foam_age >= b.lifetime;
            if burst {
                vented += b.moles;
                bursts += 1;
            }
            !burst
        });
        self.ledger.vented += vented;
        self.counts.bursts += bursts;
    }

    fn inject(&mut self, ctx: &StepContext<D>, dt: Real) {
        if !self.sources.iter().any(|s| s.active(ctx.time, dt)) {
            return;
        }
        let p = ctx.particles;
        let domain = ctx.domain();
        let h = ctx.h();
        let temperature_field = p.scalar(TEMPERATURE);
        let fixed_temperature = self.config.temperature;
        let ambient = self.config.ambient_pressure;
        let factor = self.config.share_smoothing;
        let grid = particle_grid(p, domain, support_of(h * factor));
        let site = |x: &Vector<D>| {
            let mut s = Share::default();
            share_at(p, &grid, domain, x, h * factor, &mut s);
            let pressure = ambient + interpolate(&s, |a| p.pressure[a]).max(0.0);
            let temperature = match (temperature_field, fixed_temperature) {
                (Some(t), _) if !s.weights.is_empty() => interpolate(&s, |a| t[a]),
                (_, Some(t)) => t,
                _ => Real::NAN,
            };
            (pressure, temperature)
        };
        let mut births = Vec::new();
        let existing: Vec<(Vector<D>, Real)> = self
            .bubbles
            .iter()
            .map(|b| (b.position, b.radius))
            .collect();
        let free = |x: &Vector<D>, r: Real| {
            existing
                .iter()
                .all(|(y, ry)| domain.displacement(x, y).norm() > r + ry)
        };
        for (i, src) in self.sources.iter_mut().enumerate() {
            let before = births.len();
            births.extend(src.births(
                ctx.time,
                dt,
                |d, x| {
                    let (pr, t) = site(x);
                    moles_in::<D>(0.5 * d, t, pr)
                },
                free,
            ));
            if births.len() - before >= crate::source::MAX_BIRTHS_PER_STEP {
                self.lost = Some(PhaseError {
                    phase: "bubbles",
                    reason: format!(
                        "bubble_source[{i}] makes {} or more bubbles in one step of {:.3e} s at t = {:.4} s: \
                         lower its rate",
                        crate::source::MAX_BIRTHS_PER_STEP,
                        dt,
                        ctx.time
                    ),
                });
                return;
            }
        }
        if self.bubbles.len() + births.len() > MAX_BUBBLES {
            self.lost = Some(PhaseError {
                phase: "bubbles",
                reason: format!(
                    "more than {MAX_BUBBLES} bubbles at t = {:.4} s: lower the sources' rates or shorten their lifetime",
                    ctx.time
                ),
            });
            return;
        }
        for birth in births {
            let (pressure, temperature) = site(&birth.position);
            if !temperature.is_finite() {
                self.lost = Some(PhaseError {
                    phase: "bubbles",
                    reason: "a bubble is born where no temperature is known: give \
                             `bubbles.temperature` or a heat model"
                        .into(),
                });
                return;
            }
            self.add_bubble(
                birth.position,
                Vector::<D>::zeros(),
                0.5 * birth.diameter,
                temperature,
                pressure,
                false,
            );
            self.counts.births += 1;
        }
    }
}

/// The liquid's vorticity at bubble `b` from its share's particles, the
/// kernel curl in difference form, sum_a V_a grad W(x_k - x_a) x (u_a - u~)
/// at smoothing length `hk` (u~ the share's velocity; the difference
/// cancels the kernel's zeroth-order error near a surface), as (x, y, z).
fn vorticity_at<const D: usize>(
    p: &Particles<D>,
    domain: &Domain<D>,
    b: &Bubble<D>,
    share: &Share,
    mean_velocity: &Vector<D>,
    hk: Real,
) -> [Real; 3] {
    let g = velocity_gradient_at(p, domain, b, share, mean_velocity, hk);
    [g[2][1] - g[1][2], g[0][2] - g[2][0], g[1][0] - g[0][1]]
}

/// The liquid's velocity gradient G_ij = du_i/dx_j at bubble `b`, the
/// kernel gradient over its share's particles in difference form,
/// sum_a V_a (u_a - u~)_i d_j W(x_k - x_a) at smoothing length `hk`.
fn velocity_gradient_at<const D: usize>(
    p: &Particles<D>,
    domain: &Domain<D>,
    b: &Bubble<D>,
    share: &Share,
    mean_velocity: &Vector<D>,
    hk: Real,
) -> [[Real; 3]; 3] {
    let kernel = sph_kernels::Kernel::<sph_kernels::WendlandC2, D>::new(hk);
    let mut g = [[0.0; 3]; 3];
    for &(a, _) in &share.weights {
        let a = a as usize;
        let r = domain.displacement(&b.position, &p.position[a]);
        let grad = kernel.grad(&r) * (p.mass[a] / p.density[a]);
        let du = p.velocity[a] - mean_velocity;
        for (i, row) in g.iter_mut().enumerate().take(D) {
            for (j, gij) in row.iter_mut().enumerate().take(D) {
                *gij += du[i] * grad[j];
            }
        }
    }
    g
}

/// The liquid's acceleration at a bubble two-way, m/s^2, from the bath's
/// half-step velocities interpolated at it at two drifts in a row, `seen`
/// now (after a step `dt`) and `seen_before` (after `dt_before`). The
/// scheme's kick-drift-kick changes a half-step velocity by the last
/// acceleration times the mean of the two steps, so this is that
/// acceleration exactly, less `push`, what the bubbles' reactions added to
/// it. Along the bubble's path it is (d/dt + v . grad) u*:
/// - the flow the bubble's own share drives (its gas lightens the
///   particles around it, which rise) moves with the bubble, so along its
///   path it hardly changes and drops out, where the bath's acceleration at
///   the bubble keeps it (that part is what made the two-way rise 6-7 %
///   fast in 2D);
/// - without `push`, a bubble held against a solid, whose reaction (F_p
///   and the added mass go to the solid, the bath gets their opposite)
///   answers to this rate, closes a loop whose gain, (1 + C_A) rho_l V over
///   its share's liquid mass, passed one under a plate: the bath rang;
/// - the cost: the liquid's own rate is (d/dt + u . grad), so this errs by
///   (v - u*) . grad u* where the liquid has gradients along the slip: up
///   where a plume speeds up above its source, the other way where it
///   slows under the surface. Adding the term with the gradient sampled at
///   the bubble brings back the gradient of the bubble's own flow, and with
///   it the whole bias (measured: the 2D rise +7 % again).
fn path_rate_of<const D: usize>(
    seen: &Vector<D>,
    seen_before: &Vector<D>,
    dt_before: Real,
    dt: Real,
    push: &Vector<D>,
) -> Vector<D> {
    (seen - seen_before) / (0.5 * (dt_before + dt)) - push
}

/// m_g + C_A rho_l V: the gas's mass and the added mass, kg (per metre in 2D).
fn effective_mass<const D: usize>(config: &BubbleConfig, b: &Bubble<D>) -> Real {
    b.moles * config.molar_mass + config.added_mass_coefficient * b.liquid_density * b.volume()
}

/// The contact spring at reduced radius R* (m): the scene's, or the
/// bubbles' own Laplace stiffness (contact.rs), N/m (per metre in 2D).
fn stiffness<const D: usize>(config: &BubbleConfig, reduced_radius: Real) -> Real {
    config
        .contact_stiffness
        .unwrap_or_else(|| laplace_stiffness::<D>(config.surface_tension, reduced_radius))
}

/// The liquid as the drag sees it.
fn liquid<const D: usize>(
    config: &BubbleConfig,
    gravity: &Vector<D>,
    density: Real,
    viscosity: Real,
) -> Liquid {
    Liquid {
        density,
        viscosity,
        surface_tension: config.surface_tension,
        gravity: gravity.norm(),
    }
}

/// Moves a bubble `excess` (m) out of a solid along `normal` and removes
/// its velocity into it (relative to the solid's `velocity`).
fn push_out<const D: usize>(
    b: &mut Bubble<D>,
    normal: &Vector<D>,
    excess: Real,
    velocity: &Vector<D>,
) {
    b.position += normal * excess;
    let into = (b.velocity - velocity).dot(normal);
    if into < 0.0 {
        b.velocity -= normal * into;
    }
}

impl<const D: usize> DiscretePhase<D> for BubblePhase<D> {
    fn name(&self) -> &'static str {
        "bubbles"
    }

    /// Reads wall particles only as neighbours of fluid particles (shares, hand-over) or walls' fluid neighbours (nucleation).
    fn reads_wall_wall_pairs(&self, _: &sph_fluid::Particles<D>) -> bool {
        false
    }

    fn drift(
        &mut self,
        particles: &mut Particles<D>,
        half_velocity: &mut [Vector<D>],
        domain: &Domain<D>,
        dt: Real,
    ) {
        self.open_and_drift(domain, dt);
        if self.config.two_way {
            // The share's smoothing length needs h, which drift is not
            // given: the last exchange's, or the lattice's at the start.
            let h = self.last_h;
            if self.verify_shares {
                // The first drift after a resume checks the saved shares.
                self.shares_fresh &= self.shares_match(particles);
                self.verify_shares = false;
            }
            if self.shares_fresh {
                self.add_share_travel(particles, dt);
                self.refresh_stale_shares(particles, domain, h);
            } else {
                self.refresh_shares(particles, domain, h);
            }
            self.write_fractions(particles, dt);
            self.sample_path(half_velocity, dt);
        }
    }

    fn exchange(
        &mut self,
        ctx: &StepContext<D>,
        acceleration: &[Vector<D>],
        out: &mut Exchange<D>,
    ) {
        let p = ctx.particles;
        let domain = ctx.domain();
        self.last_h = ctx.h();
        if self.config.nucleation.is_some() {
            self.hold_attached(ctx);
        }
        // The fluid re-sorts its particles between `drift` and here every
        // `resort_interval` steps: then the shares point at other particles.
        let order = (ctx.order_epoch, p.len());
        let moved = self.checked_order != Some(order);
        if !self.shares_fresh || (moved && !self.shares_match(p)) {
            self.refresh_shares(p, domain, ctx.h());
        } else {
            // One-way the drift keeps no shares: they are kept here.
            if !self.config.two_way {
                self.add_share_travel(p, ctx.dt);
            }
            self.refresh_stale_shares(p, domain, ctx.h());
        }
        self.checked_order = Some(order);
        if self.marks_due {
            self.mark_surface(ctx);
            self.marks_due = false;
        }
        let riders = match &mut self.fines {
            Some(f) => {
                // E_c of each bubble at its slip of the last exchange.
                let viscosities = ctx.viscosities();
                let fine_diameter = f.config().diameter;
                let efficiency: Vec<Real> = self
                    .bubbles
                    .iter()
                    .zip(&self.shares)
                    .map(|(b, s)| {
                        let mu = if s.weights.is_empty() {
                            self.default_viscosity
                        } else {
                            interpolate(s, |a| viscosities.get(a))
                        };
                        let rho = if b.liquid_density > 0.0 {
                            b.liquid_density
                        } else {
                            self.default_density
                        };
                        let d = 2.0 * b.radius;
                        collision_efficiency(fine_diameter, d, rho * b.slip.norm() * d / mu)
                    })
                    .collect();
                f.encounter(&self.bubbles, &efficiency, domain);
                f.relax(ctx, &self.gravity, ctx.dt);
                f.riders(&self.bubbles)
            }
            None => Vec::new(),
        };
        let mut contact = self.contact_forces(domain);
        let pellet_reactions = self.pellet_contacts(p, domain, ctx.config.spacing, &mut contact);
        let eps = p.scalar(GAS_FRACTION_FIELD);
        let temperature_field = p.scalar(TEMPERATURE);
        let viscosities = ctx.viscosities();
        let filter = 1.0 - (-ctx.dt / FILTER_TIME).exp();
        let ca = self.config.added_mass_coefficient;
        let closure = self.config.drag.closure();
        let two_way = self.config.two_way && ctx.config.flow;
        let h = ctx.h();
        let extent = domain.extent().max();
        self.force_scale = 0.0;
        let mut back = if two_way {
            vec![Vector::<D>::zeros(); p.len()]
        } else {
            Vec::new()
        };
        // The bath at each bubble, read in parallel (each bubble's own).
        let two_way_share = self.config.two_way;
        let lift = self.config.lift;
        let breaking = self.config.breakup.is_some();
        // Two-way, the bath's acceleration around a bubble is mostly the
        // bubble's own doing (its share lightens the mixture there, which
        // rises): (Du/Dt)* is taken along the bubble's path instead, in
        // `drift` (`sample_path`).
        let path_rate = two_way;
        let factor = self.config.share_smoothing;
        let lift_h = |b: &Bubble<D>| share_smoothing_length(h, b.radius, factor);
        let samples: Vec<Option<Sample<D>>> = self
            .bubbles
            .par_iter()
            .zip(self.shares.par_iter())
            .with_min_len(PARALLEL_GRAIN)
            .map(|(b, s)| {
                if s.weights.is_empty() {
                    return None;
                }
                // One pass over the share: every field at once.
                let own_volume = self.shared_volume(b);
                let mut sm = Sample {
                    velocity: Vector::<D>::zeros(),
                    liquid_density: 0.0,
                    viscosity: 0.0,
                    eps_others: 0.0,
                    eps_own: 0.0,
                    vorticity: [0.0; 3],
                    acceleration: Vector::<D>::zeros(),
                    gauge: 0.0,
                    temperature: temperature_field.map(|_| 0.0),
                    strain_rate: 0.0,
                    stretch: [0.0; 3],
                };
                for &(a, w) in &s.weights {
                    let a = a as usize;
                    sm.velocity += p.velocity[a] * w;
                    sm.acceleration += acceleration[a] * w;
                    sm.liquid_density += w * sph_fluid::liquid_density(p.density[a], eps, a);
                    sm.viscosity += w * viscosities.get(a);
                    sm.gauge += w * p.pressure[a];
                    if let Some(e) = eps {
                        sm.eps_others += w * e[a];
                        if two_way_share {
                            sm.eps_own += w * own_volume * w * p.density[a] / p.mass[a];
                        }
                    }
                    if let (Some(t), Some(sum)) = (temperature_field, sm.temperature.as_mut()) {
                        *sum += w * t[a];
                    }
                }
                if lift {
                    sm.vorticity = vorticity_at(p, domain, b, s, &sm.velocity, lift_h(b));
                }
                if breaking && b.state == BubbleState::Submerged {
                    let g = velocity_gradient_at(p, domain, b, s, &sm.velocity, lift_h(b));
                    (sm.strain_rate, sm.stretch) = strain_of::<D>(&g);
                }
                sm.gauge = sm.gauge.max(0.0);
                sm.eps_others = (sm.eps_others - sm.eps_own).max(0.0);
                Some(sm)
            })
            .collect();
        let growing = self.config.mass_transfer && self.solutes.is_some();
        self.breakups.clear();
        self.strain_rates.clear();
        // The site particle holding each attached bubble (none without
        // nucleation: no lookup then).
        let nucleating = self.config.nucleation.is_some();
        let held_at: Vec<Option<usize>> = self
            .bubbles
            .iter()
            .filter(|_| nucleating)
            .map(|b| {
                (b.state == BubbleState::Attached)
                    .then(|| {
                        self.sites
                            .iter()
                            .find(|s| s.bubble == Some(b.id))
                            .map(|s| s.index)
                    })
                    .flatten()
            })
            .collect();
        let mut viscosity_at = Vec::with_capacity(if growing { self.bubbles.len() } else { 0 });
        for (k, contact_k) in contact.iter().enumerate() {
            let b = &mut self.bubbles[k];
            let reached = samples[k].is_some();
            let mut u = Vector::<D>::zeros();
            let mut viscosity = self.default_viscosity;
            let mut eps_others = 0.0;
            let mut eps_own = 0.0;
            if let Some(sm) = &samples[k] {
                u = sm.velocity;
                b.liquid_density = sm.liquid_density;
                viscosity = sm.viscosity;
                eps_others = sm.eps_others;
                eps_own = sm.eps_own;
                b.pressure += (self.config.ambient_pressure + sm.gauge - b.pressure) * filter;
                if let Some(t) = sm.temperature {
                    b.temperature = t;
                }
                b.resize();
            }
            if b.liquid_density <= 0.0 {
                b.liquid_density = self.default_density;
            }
            let volume = b.volume();
            let rho = b.liquid_density;
            let submerged = match b.state {
                BubbleState::Submerged => 1.0,
                // Held: the part of it in the bath (on a pellet at the
                // surface, about half).
                BubbleState::Attached => b.kernel_sum.clamp(0.0, 1.0),
                // Buoyant while more than its rest share is submerged,
                // pulled back below it (the weight of its films, which hold
                // the foam on the bath): it rests with that share in the
                // bath. Out of the bath's reach it still weighs. (Without
                // the pull, bubbles pushed up from below flew off the foam.)
                BubbleState::Foam => {
                    let phi = b.kernel_sum.clamp(0.0, 1.0);
                    let rest = self.config.foam_rest_fraction;
                    (phi - rest) / (1.0 - rest)
                }
            };
            b.wetted = reached;
            let wet = if reached || b.state == BubbleState::Foam {
                1.0
            } else {
                0.0
            };
            let liquid = liquid(&self.config, &self.gravity, rho, viscosity);
            let swarm = self.config.swarm.factor(eps_others);
            let drag_of = |x: Real| wet * drag_per_slip::<D>(closure, &liquid, b.radius, x, swarm);
            let mut slip = u - b.velocity;
            if let (Some(m), true, BubbleState::Submerged) = (&self.mobility, two_way, b.state) {
                // The bath feels -(F_D + F_AM) from this bubble and makes
                // way for its volume: take the flow the drag part induces
                // and the displacement backflow out of the liquid's
                // velocity (self_induced.rs).
                let hk = share_smoothing_length(h, b.radius, self.config.share_smoothing);
                let seen = slip.norm();
                let backflow = displacement_coupling::<D>(eps_own);
                let x = undisturbed_slip(seen, |x| {
                    drag_of(x) * m.per_force(x, rho, viscosity, hk, extent) - backflow
                });
                if seen > 0.0 {
                    slip *= x / seen;
                }
            }
            // Two-way the drift took the rate along the path (`sample_path`).
            if let (Some(sm), false) = (&samples[k], path_rate) {
                b.liquid_acceleration += (sm.acceleration - b.liquid_acceleration) * filter;
            }
            b.liquid_velocity = u;
            b.slip = slip;
            if breaking {
                self.strain_rates
                    .push(samples[k].as_ref().map_or(0.0, |sm| sm.strain_rate));
            }
            if let (Some(bc), Some(sm)) = (&self.config.breakup, &samples[k])
                && b.state == BubbleState::Submerged
                && 2.0 * daughter_radius::<D>(b.radius) >= self.config.min_diameter
                && bc.breaks(
                    b.radius,
                    viscosity,
                    rho,
                    sm.strain_rate,
                    self.config.surface_tension,
                )
            {
                self.breakups.push((b.id, b.moles, sm.stretch));
            }
            if growing {
                viscosity_at.push(viscosity);
            }
            let pressure_force = (b.liquid_acceleration - self.gravity)
                * ((1.0 - eps_others) * rho * volume * b.share * submerged * wet);
            let drag = slip * drag_of(slip.norm());
            let lift_force = match (&samples[k], b.state) {
                (Some(sm), BubbleState::Submerged) if self.config.lift => {
                    let d = 2.0 * b.radius;
                    let re = rho * slip.norm() * d / viscosity;
                    let eo = rho * self.gravity.norm() * d * d / self.config.surface_tension;
                    let cl = tomiyama_lift_coefficient(re, horizontal_eotvos(eo));
                    slip_cross_vorticity(&slip, sm.vorticity) * (cl * rho * volume * wet)
                }
                _ => Vector::<D>::zeros(),
            };
            let gas_mass = b.moles * self.config.molar_mass;
            let m_eff = effective_mass(&self.config, b);
            // The riding fines' mass and weight less buoyancy (fines.rs).
            let (load_mass, load_weight) = match (&self.fines, riders.get(k)) {
                (Some(f), Some(&n)) => crate::fines::load(f.config(), n, b, &self.gravity),
                _ => (0.0, Vector::<D>::zeros()),
            };
            let added = b.liquid_acceleration * (ca * rho * volume);
            let held = held_at.get(k).copied().flatten();
            let acc = if held.is_some() {
                // Held: the solid takes what would move it.
                Vector::<D>::zeros()
            } else {
                (pressure_force + drag + lift_force + contact_k + added + load_weight)
                    / (m_eff + load_mass)
            };
            b.acceleration = acc;
            let added_mass_force = (b.liquid_acceleration - acc) * (ca * rho * volume);
            self.force_scale +=
                pressure_force.norm() + drag.norm() + lift_force.norm() + added_mass_force.norm();
            // A foam bubble hands the bath only its submerged share of
            // the reaction (the rest is carried by the foam's films, which
            // the model leaves out), so its pull and its contacts with the
            // foam above are not pressed onto the few surface particles in
            // its reach: handing them all back flung those particles out
            // of the bath (the 2D scene stopped at 2.6 s).
            let coupled = match b.state {
                BubbleState::Submerged => 1.0,
                BubbleState::Foam | BubbleState::Attached => b.kernel_sum.clamp(0.0, 1.0),
            };
            let reaction = (contact_k + load_weight - acc * (gas_mass + load_mass)) * coupled;
            if two_way {
                // The bath takes -(F_p + F_D + F_L + F_AM) = contact + W_f
                // - (m_g + m_f) a, W_f and m_f the riding fines'.
                // A held bubble's solid takes F_p + F_D + F_L + F_AM + contact
                // (+ its riders' weight), so the bath gets -(F_p + F_D + F_L +
                // F_AM) as from any bubble.
                let (bath_share, site) = match held {
                    Some(a) => {
                        let fluid = pressure_force + drag + lift_force + added_mass_force;
                        (-fluid, Some((a, fluid + contact_k + load_weight)))
                    }
                    None => (reaction, None),
                };
                for &(a, w) in &self.shares[k].weights {
                    let a = a as usize;
                    back[a] += bath_share * (w / p.mass[a]);
                }
                // The site is a solid particle: it does not move the liquid.
                if let Some((a, f)) = site {
                    back[a] += f / p.mass[a];
                }
            }
        }
        if two_way {
            // What the bubbles' reactions push the liquid at each bubble
            // with; the next drift's path rate takes it out.
            let back = &back;
            self.bubbles
                .par_iter_mut()
                .zip(self.shares.par_iter())
                .with_min_len(PARALLEL_GRAIN)
                .for_each(|(b, s)| {
                    b.bath_push = s.weights.iter().fold(Vector::<D>::zeros(), |sum, &(a, w)| {
                        sum + back[a as usize] * w
                    });
                });
        }
        if let (true, Some((laws, materials)), Some(potential)) =
            (growing, &self.solutes, &self.potential)
        {
            let smoothing: Vec<Real> = self
                .bubbles
                .iter()
                .map(|b| share_smoothing_length(h, b.radius, factor))
                .collect();
            let held: Vec<bool> = held_at.iter().map(Option::is_some).collect();
            let input = GrowthInputs {
                laws: laws.as_ref(),
                materials: *materials,
                surface_tension: self.config.surface_tension,
                potential,
                held: &held,
                smoothing_length: &smoothing,
                viscosity: &viscosity_at,
                dt: ctx.dt,
                min_diameter: self.config.min_diameter,
            };
            let mut transfer = mass_transfer(&self.bubbles, &self.shares, p, &input);
            self.growth_limit = self
                .bubbles
                .iter()
                .zip(&transfer.rate)
                // Held newborns, far smaller than the flow's scales, grow
                // in the steps the flow sets (the particles' cap bounds
                // what they take): limiting to them stalled the paper
                // scene at ~1e-6 s steps.
                .filter(|(b, q)| **q > 0.0 && b.state != BubbleState::Attached)
                .map(|(b, q)| MAX_GROWTH_PER_STEP * b.moles / q.abs())
                .fold(Real::INFINITY, Real::min);
            self.growth_rate = transfer.rate;
            if self.config.nucleation.is_some() && !transfer.source.is_empty() {
                self.nucleate(ctx, &mut transfer.source);
            }
            out.scalar_sources.push((DISSOLVED_GAS, transfer.source));
        }
        if let (Some(fc), Some(excess)) = (&self.config.from_continuum, p.scalar(GAS_EXCESS)) {
            let held = HeldGas {
                particles: p,
                neighbours: ctx.neighbours,
                domain,
                excess,
                temperature: self.config.temperature,
                ambient: self.config.ambient_pressure,
                dt: ctx.dt,
            };
            let (births, sink) = hand_over(&held, fc);
            if self.bubbles.len() + births.len() > MAX_BUBBLES {
                self.lost = Some(PhaseError {
                    phase: "bubbles",
                    reason: format!(
                        "the held continuum gas would make {} bubbles at t = {} s, past the {MAX_BUBBLES} a run may hold: give bubbles.from_continuum a larger diameter",
                        births.len(),
                        ctx.time
                    ),
                });
            } else {
                // Always the last exchange's: the scheme's first exchange
                // (at initialise) drops its sinks, and its births with them.
                if !births.is_empty() {
                    out.scalar_sources.push((GAS_MOLES_FIELD, sink));
                }
                self.handed_over = births;
            }
        }
        self.keep_out_of_pellets(p, domain, ctx.config.spacing);
        if two_way && !self.bubbles.is_empty() {
            // The pellets feel their contacts with the bubbles through
            // their particles (summed into the body's force and torque:
            // this phase runs before the pellets').
            for (a, f) in pellet_reactions {
                back[a] += f / p.mass[a];
            }
            out.acceleration = back;
        }
    }

    fn advance(&mut self, ctx: &StepContext<D>, dt: Real) -> Result<(), PhaseError> {
        if let Some(e) = self.lost.take() {
            return Err(e);
        }
        for b in &mut self.bubbles {
            b.velocity += b.acceleration * (0.5 * dt);
        }
        self.grow(dt);
        self.detach();
        self.impulse_scale += self.force_scale * dt;
        let density = self.default_density;
        self.collide(ctx.time + dt, density);
        self.remove_dissolved();
        self.foam_and_bursts(dt);
        self.inject(ctx, dt);
        self.give_birth(ctx.domain());
        self.make_handed_over(ctx.domain());
        self.break_up();
        if let Some(f) = &mut self.fines {
            f.seat_riders(&self.bubbles, &self.merged, ctx.domain());
        }
        self.merged.clear();
        // Phase the shares in at the bath's swelling limit.
        let rate = self.config.swelling_rate;
        for (b, s) in self.bubbles.iter_mut().zip(&self.shares) {
            if b.share < 1.0 {
                let peak = peak_fraction(ctx.particles, s, b.volume()).max(1e-12);
                b.share = (b.share + rate * dt / peak).min(1.0);
            }
        }
        if let Some(e) = self.lost.take() {
            return Err(e);
        }
        if !ctx.config.flow {
            self.open_and_drift(ctx.domain(), dt);
        }
        for b in &self.bubbles {
            let ok = b
                .position
                .iter()
                .chain(b.velocity.iter())
                .all(|x| x.is_finite())
                && b.radius.is_finite();
            if !ok {
                return Err(PhaseError {
                    phase: "bubbles",
                    reason: format!(
                        "bubble {} has a non-finite state at t = {} s (radius {} m, velocity {:?})",
                        b.id,
                        ctx.time + dt,
                        b.radius,
                        b.velocity.as_slice()
                    ),
                });
            }
        }
        Ok(())
    }

    fn max_stable_dt(&self) -> Option<Real> {
        let mut limit = self.growth_limit;
        let closure = self.config.drag.closure();
        // A held bubble is not integrated: it moves with its site.
        for b in self
            .bubbles
            .iter()
            .filter(|b| b.state != BubbleState::Attached)
        {
            let m = self.effective_mass(b);
            let liquid = self.liquid_at(b, self.default_viscosity);
            let slip = (b.velocity.norm()).max(1e-3);
            // dF/du of the drag, about 2x F/u at large Re: the relaxation time.
            let beta = 2.0 * drag_per_slip::<D>(closure, &liquid, b.radius, slip, 1.0);
            if beta > 0.0 {
                limit = limit.min(m / beta);
            }
            let law = SpringDashpot::new(self.stiffness(b.radius), self.config.restitution, m);
            limit = limit.min(law.contact_time(0.5 * m) / 20.0);
        }
        limit.is_finite().then_some(limit)
    }

    fn save_state(&self) -> Result<Vec<u8>, PhaseError> {
        let saved = Saved {
            bubbles: self.bubbles.clone(),
            next_id: self.next_id,
            ledger: self.ledger,
            counts: self.counts,
            contacts: self.contacts.iter().map(|(k, v)| (*k, *v)).collect(),
            lifetime_words: self.lifetimes.get_word_pos(),
            sources: self.sources.iter().map(|s| s.state()).collect(),
            smoothing_length: self.last_h,
            at_surface: (
                (0..self.at_surface.len())
                    .filter(|&a| self.at_surface[a])
                    .map(|a| a as u32)
                    .collect(),
                self.at_surface.len(),
            ),
            shares: self.shares.clone(),
            share_ids: self.share_ids.concat(),
            share_origin: self.share_origin.clone(),
            shares_fresh: self.shares_fresh,
            marks_due: self.marks_due,
            marks_kept: self.marks_kept,
            growth: self.growth,
            sites: self.sites.clone(),
            sites_drawn: self.sites_drawn,
            breakup_count: self.breakup_count,
            fines: self.fines.as_ref().map(Fines::save),
        };
        bincode::serde::encode_to_vec(&saved, bincode::config::standard()).map_err(|e| PhaseError {
            phase: "bubbles",
            reason: format!("state not encodable: {e}"),
        })
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), PhaseError> {
        let (saved, read): (Saved<D>, usize) =
            bincode::serde::decode_from_slice(bytes, bincode::config::standard()).map_err(|e| {
                PhaseError {
                    phase: "bubbles",
                    reason: format!("checkpoint's bubble state unreadable: {e}"),
                }
            })?;
        if read != bytes.len() {
            return Err(PhaseError {
                phase: "bubbles",
                reason: format!(
                    "checkpoint's bubble state is {} bytes, of which a state reads {read}: another version's",
                    bytes.len()
                ),
            });
        }
        match (&mut self.fines, saved.fines) {
            (Some(f), Some(state)) => f.load(state).map_err(|reason| PhaseError {
                phase: "bubbles",
                reason,
            })?,
            (None, None) => {}
            (mine, _) => {
                return Err(PhaseError {
                    phase: "bubbles",
                    reason: format!(
                        "the checkpoint {} fines and the scene {}: resume with the scene it was written with",
                        if mine.is_some() { "has no" } else { "has" },
                        if mine.is_some() { "has" } else { "has none" }
                    ),
                });
            }
        }
        if saved.sources.len() != self.sources.len() {
            return Err(PhaseError {
                phase: "bubbles",
                reason: format!(
                    "the checkpoint has {} bubble sources, the scene {}",
                    saved.sources.len(),
                    self.sources.len()
                ),
            });
        }
        self.bubbles = saved.bubbles;
        self.next_id = saved.next_id;
        self.ledger = saved.ledger;
        self.counts = saved.counts;
        self.contacts = saved.contacts.into_iter().collect();
        self.lifetimes.set_word_pos(saved.lifetime_words);
        self.last_h = saved.smoothing_length;
        let (marked, n) = saved.at_surface;
        self.at_surface = vec![false; n];
        for a in marked {
            if let Some(m) = self.at_surface.get_mut(a as usize) {
                *m = true;
            }
        }
        for (s, st) in self.sources.iter_mut().zip(saved.sources) {
            s.restore(st);
        }
        self.shares = saved.shares;
        // One list per share again (a count that does not add up leaves
        // them short, and the first drift finds the shares anew).
        let mut flat = saved.share_ids.into_iter();
        self.share_ids = self
            .shares
            .iter()
            .map(|s| flat.by_ref().take(s.weights.len()).collect())
            .collect();
        if flat.next().is_some() {
            self.share_ids.clear();
        }
        self.share_origin = saved.share_origin;
        self.shares_fresh = saved.shares_fresh;
        self.marks_due = saved.marks_due;
        self.marks_kept = saved.marks_kept;
        self.growth = saved.growth;
        self.sites = saved.sites;
        self.sites_drawn = saved.sites_drawn;
        self.breakup_count = saved.breakup_count;
        self.verify_shares = true;
        self.checked_order = None;
        self.remark.clear();
        self.remark_all = self.marks_due;
        Ok(())
    }

    fn table(&self, _ctx: &StepContext<D>) -> Option<PhaseTable> {
        let axes = ["x", "y", "z"];
        let mut columns = vec!["id".to_owned()];
        columns.extend((0..D).map(|a| format!("{} [m]", axes[a])));
        columns.extend((0..D).map(|a| format!("v{} [m/s]", axes[a])));
        columns.extend((0..D).map(|a| format!("slip_{} [m/s]", axes[a])));
        columns.extend(
            [
                "diameter [m]",
                "moles [mol]",
                "state (0 submerged, 1 foam, 2 held)",
                "age [s]",
                "pressure [Pa]",
                "temperature [K]",
            ]
            .map(str::to_owned),
        );
        let rows = self
            .bubbles
            .iter()
            .map(|b| {
                let mut r = vec![b.id as Real];
                r.extend(b.position.iter());
                r.extend(b.velocity.iter());
                r.extend(b.slip.iter());
                r.extend([
                    2.0 * b.radius,
                    b.moles,
                    b.state.code(),
                    b.age,
                    b.pressure,
                    b.temperature,
                ]);
                r
            })
            .collect();
        Some(PhaseTable { columns, rows })
    }

    fn diagnostics(&self, ctx: &StepContext<D>) -> Vec<(String, Real)> {
        // This process's bubbles and flows, combined by the scheme's
        // reduction, so the closure holds over every rank.
        let r = |x: Real| ctx.reduction.sum(&[x]);
        let in_bubbles = r(self.in_bubbles());
        let mut l = self.ledger;
        for flow in [&mut l.injected, &mut l.vented, &mut l.from_continuum] {
            *flow = r(*flow);
        }
        let (absorbed, nucleated) = (r(self.growth.absorbed), r(self.growth.nucleated));
        let mut out = vec![
            ("bubble_gas_injected [mol]".into(), l.injected),
            ("bubble_gas_in_bubbles [mol]".into(), in_bubbles),
            ("bubble_gas_vented [mol]".into(), l.vented),
            (
                "bubble_gas_ledger_error [mol]".into(),
                l.injected + absorbed + nucleated + l.from_continuum - in_bubbles - l.vented,
            ),
            ("bubble_volume_capped [m^3]".into(), r(self.fraction_capped)),
        ];
        if self.config.mass_transfer {
            out.insert(1, ("bubble_gas_absorbed [mol]".into(), absorbed));
        }
        if self.config.from_continuum.is_some() {
            out.insert(
                1,
                ("bubble_gas_from_continuum [mol]".into(), l.from_continuum),
            );
        }
        if self.config.nucleation.is_some() {
            out.insert(2, ("bubble_gas_nucleated [mol]".into(), nucleated));
        }
        out
    }

    fn summary(&self, _ctx: &StepContext<D>) -> Vec<(String, Real)> {
        let foam: Vec<&Bubble<D>> = self
            .bubbles
            .iter()
            .filter(|b| b.state == BubbleState::Foam)
            .collect();
        let up = -self.gravity.normalize();
        let thickness = if foam.is_empty() {
            0.0
        } else {
            let top = foam
                .iter()
                .map(|b| b.position.dot(&up) + b.radius)
                .fold(Real::MIN, Real::max);
            let bottom = foam
                .iter()
                .map(|b| b.position.dot(&up) - b.radius)
                .fold(Real::MAX, Real::min);
            top - bottom
        };
        let n = self.bubbles.len();
        let mean_d = if n > 0 {
            self.bubbles.iter().map(|b| 2.0 * b.radius).sum::<Real>() / n as Real
        } else {
            0.0
        };
        let max_d = self
            .bubbles
            .iter()
            .map(|b| 2.0 * b.radius)
            .fold(0.0, Real::max);
        let volume: Real = self
            .bubbles
            .iter()
            .map(|b| Space::<D>::ball_volume(b.radius))
            .sum();
        let mut out: Vec<(String, Real)> = vec![
            ("submerged".into(), (n - foam.len()) as Real),
            ("in_foam".into(), foam.len() as Real),
            ("mean_diameter [m]".into(), mean_d),
            ("max_diameter [m]".into(), max_d),
            ("foam_thickness [m]".into(), thickness),
            ("volume [m^3]".into(), volume),
            ("coalescences".into(), self.counts.coalescences as Real),
            ("splits".into(), self.counts.splits as Real),
            ("bursts".into(), self.counts.bursts as Real),
            ("births".into(), self.counts.births as Real),
            ("handovers".into(), self.counts.handovers as Real),
            ("dissolutions".into(), self.growth.dissolutions as Real),
            ("nucleations".into(), self.growth.nucleations as Real),
            ("breakups".into(), self.breakup_count as Real),
            ("detachments".into(), self.growth.detachments as Real),
            (
                "attached".into(),
                self.bubbles
                    .iter()
                    .filter(|b| b.state == BubbleState::Attached)
                    .count() as Real,
            ),
        ];
        if let Some(f) = &self.fines {
            let c = f.counts();
            out.extend([
                ("fines_riding".into(), f.riding() as Real),
                ("fine_encounters".into(), c.encounters as Real),
                ("fine_attachments".into(), c.attachments as Real),
                ("fine_releases".into(), c.releases as Real),
            ]);
            if self.config.nucleation.as_ref().is_some_and(|n| n.on_fines) {
                out.push(("fine_nucleations".into(), c.nucleations as Real));
            }
        }
        out
    }

    fn member_series(&self, _ctx: &StepContext<D>) -> Vec<(&'static str, PhaseTable)> {
        self.fines
            .as_ref()
            .map(|f| vec![("fines", f.table())])
            .unwrap_or_default()
    }

    fn discs(&self, ctx: &StepContext<D>) -> Vec<sph_fluid::Disc<D>> {
        use sph_fluid::{Disc, DiscLook};
        let mut discs: Vec<Disc<D>> = self
            .bubbles
            .iter()
            .map(|b| Disc {
                position: b.position,
                radius: b.radius,
                look: match b.state {
                    BubbleState::Foam => DiscLook::Foam,
                    _ => DiscLook::Bubble,
                },
            })
            .collect();
        if let Some(f) = &self.fines {
            // A fine is far below the spacing: drawn at least a fifth of it.
            let dot = (0.5 * f.config().diameter).max(0.2 * ctx.config.spacing);
            discs.extend(f.fines().iter().map(|f| Disc {
                position: f.position,
                radius: dot,
                look: if f.carrier.is_some() {
                    DiscLook::RidingFine
                } else {
                    DiscLook::Fine
                },
            }));
        }
        discs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::share::{Share, particle_grid, share_at, support_of};

    #[test]
    fn a_broken_bubble_gives_two_equal_daughters_along_its_stretch_at_its_velocity() {
        let config = BubbleConfig::default();
        let mut ph = BubblePhase::<3>::new(config, Vec::new(), Vector::<3>::zeros(), 2800.0, 0.3);
        let v = Vector::<3>::new(0.1, -0.2, 0.3);
        let id = ph.add_bubble(Vector::<3>::zeros(), v, 0.005, 1773.0, 1e5, true);
        let (n, momentum) = (ph.bubbles[0].moles, v * ph.bubbles[0].moles);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        ph.bubbles[0].liquid_sampled = true;
        ph.breakups.push((id, n, [h, h, 0.0]));
        ph.break_up();
        assert_eq!(ph.bubbles.len(), 2);
        // Each daughter's liquid is sampled afresh before its path rate.
        assert!(ph.bubbles.iter().all(|b| !b.liquid_sampled));
        assert_eq!(ph.breakup_count, 1);
        let (a, b) = (&ph.bubbles[0], &ph.bubbles[1]);
        assert!((a.moles + b.moles - n).abs() < 1e-18 && a.moles == b.moles);
        let m = a.velocity * a.moles + b.velocity * b.moles;
        assert!((m - momentum).norm() < 1e-15 * momentum.norm());
        let apart = (a.position - b.position).normalize();
        assert!((apart.dot(&Vector::<3>::new(h, h, 0.0)).abs() - 1.0).abs() < 1e-12);
        assert!((a.radius / (0.005 / Real::cbrt(2.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_path_rate_is_the_acceleration_between_two_drifts_less_the_push() {
        // The scheme's step (sph-fluid system.rs): v_half = v + a dt/2 with
        // a from the last evaluation, the drift, a new evaluation a' (the
        // bubbles' push in it), v = v_half + a' dt/2. Two drifts' half-step
        // velocities give the evaluation between them, whatever the steps.
        let accelerations = [1.0, -2.0, 0.5, 3.0, -1.5].map(|x| Vector::<2>::new(x, 0.3 * x));
        let steps = [1e-4, 1.3e-4, 0.8e-4, 1.1e-4, 0.9e-4];
        let push = Vector::<2>::new(0.2, -0.1);
        let mut v = Vector::<2>::new(0.1, 0.0);
        let mut last = Vector::<2>::zeros();
        let mut before: Option<(Vector<2>, Real, Vector<2>)> = None;
        for (k, (&a, &dt)) in accelerations.iter().zip(&steps).enumerate() {
            let half = v + last * (0.5 * dt);
            // What the exchange sees after the drift: the predicted velocity.
            let predicted = half + last * (0.5 * dt);
            if let Some((seen_before, dt_before, predicted_before)) = before {
                let rate = path_rate_of(&half, &seen_before, dt_before, dt, &push);
                assert!((rate - (last - push)).norm() < 1e-9, "step {k}: {rate:?}");
                // The predicted velocities' rate would not do: it carries
                // (1 + r/2) of the last acceleration less r/2 of the one
                // before (r the ratio of the steps).
                let off = (predicted - predicted_before) / dt - last;
                assert!(off.norm() > 0.1, "step {k}: {off:?}");
            }
            before = Some((half, dt, predicted));
            v = half + a * (0.5 * dt);
            last = a;
        }
    }

    #[test]
    fn the_share_curl_of_a_linear_shear_is_its_vorticity() {
        // u = (gamma y, 0) on a 2D lattice: omega_z = -gamma.
        let (n, dx, gamma) = (40, 0.005, 3.0);
        let mut p = Particles::<2>::default();
        for i in 0..n {
            for j in 0..n {
                let x = Vector::<2>::new((i as Real + 0.5) * dx, (j as Real + 0.5) * dx);
                let v = Vector::<2>::new(gamma * x[1], 0.0);
                p.push(
                    ParticleKind::Fluid,
                    0,
                    2800.0 * dx * dx,
                    x,
                    v,
                    2800.0,
                    Vector::<2>::zeros(),
                );
            }
        }
        let d = Domain::<2>::new(
            Vector::<2>::zeros(),
            Vector::<2>::repeat(n as Real * dx),
            [false; 2],
        )
        .unwrap();
        let hk = 2.0 * 1.3 * dx;
        let grid = particle_grid(&p, &d, support_of(hk));
        let mut s = Share::default();
        let mut b = Bubble::<2>::new(1, Vector::<2>::new(0.1013, 0.0987), 0.004, 1773.0, 1e5);
        share_at(&p, &grid, &d, &b.position, hk, &mut s);
        let mean = s.weights.iter().fold(Vector::<2>::zeros(), |acc, &(a, w)| {
            acc + p.velocity[a as usize] * w
        });
        b.velocity = mean;
        let w = vorticity_at(&p, &d, &b, &s, &mean, hk);
        assert!((w[2] / -gamma - 1.0).abs() < 0.01, "{w:?}");
        assert!(w[0] == 0.0 && w[1] == 0.0);
    }
}
