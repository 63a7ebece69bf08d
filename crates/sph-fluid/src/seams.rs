//! The traits at the seams between the fluid core and the physics that plug
//! into it (docs/architecture.md). Contributors read a `StepContext` and write only their
//! own output slots, so they compose by summation and run in parallel without
//! locks.

use crate::{FieldId, FluidConfig, Particles, Real, Reduction, Vector};
use sph_kernels::{Domain, NeighbourList};
use std::any::Any;

/// Read-only view of the fluid at the point where rates are evaluated.
pub struct StepContext<'a, const D: usize> {
    /// Every SPH particle: fluid, walls and rigid-body particles.
    pub particles: &'a Particles<D>,
    /// The pairs within the kernel support at the current positions.
    pub neighbours: &'a NeighbourList,
    /// The fluid model of the run.
    pub config: &'a FluidConfig<D>,
    /// Simulated time, s.
    pub time: Real,
    /// The step being taken, s.
    pub dt: Real,
    /// How a global quantity (a total, a minimum) is combined over the
    /// whole domain: every model's sums over particles go through it.
    pub reduction: &'a dyn Reduction,
    /// The hydrostatic reference of the pressure term, when the split is on
    /// and there is gravity (hydrostatic.rs).
    pub hydrostatic: Option<crate::HydrostaticReference<D>>,
    /// How many times this process's fluid has reordered its particles
    /// since it was built or resumed: a model that keeps particle indices
    /// between steps finds them anew when it changes (0 after a resume, so
    /// such a model checks its indices once then).
    pub order_epoch: u64,
}

impl<'a, const D: usize> StepContext<'a, D> {
    /// The domain the particles live in.
    pub fn domain(&self) -> &Domain<D> {
        &self.config.domain
    }

    /// r_ab = r_a - r_b (minimum image on periodic axes), m.
    #[inline(always)]
    pub fn r_ab(&self, a: usize, b: usize) -> Vector<D> {
        self.config
            .domain
            .displacement(&self.particles.position[a], &self.particles.position[b])
    }

    /// Smoothing length h, m.
    pub fn h(&self) -> Real {
        self.config.smoothing_length
    }

    /// The materials that fluid particles are made of (not wall-only ones).
    pub fn fluid_materials(&self) -> impl Iterator<Item = &crate::Material> {
        let p = self.particles;
        let mut used = vec![false; self.config.materials.len()];
        for a in 0..p.len() {
            if p.kind[a] == crate::ParticleKind::Fluid {
                used[p.material[a] as usize] = true;
            }
        }
        self.config
            .materials
            .iter()
            .zip(used)
            .filter(|(_, u)| *u)
            .map(|(m, _)| m)
    }

    /// Per-particle dynamic viscosity: the `viscosity` field when a model
    /// sets one (solidification), else the material's.
    pub fn viscosities(&self) -> Viscosities<'a> {
        Viscosities {
            field: self.particles.scalar(VISCOSITY_FIELD),
            materials: &self.config.materials,
            material: &self.particles.material,
            free_slip: self.particles.scalar(crate::fields::FREE_SLIP_WALL),
        }
    }
}

/// Name of the optional per-particle viscosity field, Pa s.
pub const VISCOSITY_FIELD: FieldId = crate::fields::VISCOSITY;

/// Gas carried by each bath particle, mol (per metre in 2D): the conserved
/// field of the continuum gas model, and where a reaction puts its gas.
pub const GAS_MOLES_FIELD: FieldId = crate::fields::GAS_MOLES;

/// Gas volume fraction eps of each bath particle, derived from
/// `GAS_MOLES_FIELD`. When present, the equation of state acts on the
/// liquid's own density rho/(1 - eps) (eq 10: the bath swells with its gas).
pub const GAS_FRACTION_FIELD: FieldId = crate::fields::GAS_FRACTION;

/// The liquid density rho/(1 - eps) of particle a, kg/m^3, given the
/// optional gas-fraction field.
#[inline(always)]
pub fn liquid_density(density: Real, gas_fraction: Option<&[Real]>, a: usize) -> Real {
    match gas_fraction {
        Some(eps) => density / (1.0 - eps[a]),
        None => density,
    }
}

/// The density of particle a that weighs, kg/m^3: its mixture density
/// rho, less the compression of its liquid past rho0, min(rho, (1 - eps)
/// rho0). Weakly-compressible SPH compresses a bath under its own head by
/// d rho / rho0 = g s / c0^2 (1 % at the floor at c0 = 10 sqrt(g H)), where
/// a real melt compresses by ~1e-6: that numerical compression carries no
/// weight, so the bath's hydrostatic gradient is rho0 g, and a pellet of
/// the bath's density floats neutrally at any depth. (Weighing it, the
/// neutral ball of the `pellet_neutral` case drifted 0.18 dx in 1 s; not
/// weighing it, 0.08 dx; the case's bound is 0.1 dx.) An expanded
/// particle, a splash, weighs its whole mass and falls at g.
#[inline(always)]
pub fn weight_density(density: Real, gas_fraction: Option<&[Real]>, a: usize, rho0: Real) -> Real {
    let liquid_share = gas_fraction.map_or(1.0, |eps| 1.0 - eps[a]);
    density.min(liquid_share * rho0)
}

/// See `StepContext::viscosities`.
#[derive(Clone, Copy)]
pub struct Viscosities<'a> {
    field: Option<&'a [Real]>,
    materials: &'a [crate::Material],
    material: &'a [u16],
    /// 1 on free-slip wall particles (`fields::FREE_SLIP_WALL`), if any.
    free_slip: Option<&'a [Real]>,
}

/// What `Viscosities::of_neighbour` gives for a free-slip wall's particle:
/// no viscosity is negative, so the viscous terms read it as "no pair".
pub const NO_VISCOUS_PAIR: Real = -1.0;

impl Viscosities<'_> {
    /// Pa s
    #[inline(always)]
    pub fn get(&self, a: usize) -> Real {
        match self.field {
            Some(f) => f[a],
            None => self.materials[self.material[a] as usize].viscosity,
        }
    }

    /// mu_b as a viscous pair term's neighbour b sees it: `NO_VISCOUS_PAIR`
    /// on a free-slip wall's particle (a scene's `[[wall]]` with
    /// `wall_condition = "free_slip"`), which exerts no viscous stress.
    #[inline(always)]
    pub fn of_neighbour(&self, b: usize) -> Real {
        match self.free_slip {
            Some(s) if s[b] > 0.0 => NO_VISCOUS_PAIR,
            _ => self.get(b),
        }
    }

    /// True when particle b is a free-slip wall's.
    #[inline(always)]
    pub fn free_slip(&self, b: usize) -> bool {
        self.free_slip.is_some_and(|s| s[b] > 0.0)
    }

    /// True when a model raised some particle's viscosity above its material's.
    pub fn varies(&self) -> bool {
        self.field.is_some()
    }
}

/// What a stiff force integrated implicitly this step.
#[derive(Clone, Debug, Default)]
pub struct StiffUpdate<const D: usize> {
    /// (particle, new velocity) for the particles updated implicitly.
    pub velocities: Vec<(usize, Vector<D>)>,
    /// The explicit limit this force would impose with every particle explicit, s.
    pub explicit_limit: Option<Real>,
}

/// Which particles a force is evaluated on (`ForceContributor::acts_on`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActsOn {
    /// Fluid particles only (a body force such as gravity).
    Fluid,
    /// Fluid particles, and rigid-body particles as the reaction of the
    /// fluid on them (`Role::Body`): pressure and viscosity.
    FluidAndBodies,
}

/// How a force treats particle a (`role`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A fluid particle: the force's full sum over its neighbours.
    Fluid,
    /// A rigid-body particle: the pair sum over its *fluid* neighbours only.
    /// m_a times it is exactly minus what those fluid particles receive from
    /// a, so the body feels the reaction of the force it exerts (buoyancy,
    /// drag, torque); solid-solid pairs belong to the contact model.
    Body,
}

/// The one rule of which particles a force acts on, and how: fluid
/// particles always; rigid-body particles only for a force that declares
/// `ActsOn::FluidAndBodies`, as the reaction of the fluid on the body;
/// wall particles never (walls take their state from the fluid, `walls.rs`).
#[inline(always)]
pub fn role(acts_on: ActsOn, kind: crate::ParticleKind) -> Option<Role> {
    match (kind, acts_on) {
        (crate::ParticleKind::Fluid, _) => Some(Role::Fluid),
        (crate::ParticleKind::Rigid, ActsOn::FluidAndBodies) => Some(Role::Body),
        _ => None,
    }
}

/// Adds to particle accelerations dv/dt, m/s^2 (pressure, viscosity, gravity,
/// gas buoyancy, bubble drag reaction, ...). Which particles it acts on it
/// declares (`acts_on`) and applies through `role`, the one rule for all
/// forces.
///
/// `Any` lets a `Scheme` hand out a model by its type (`Scheme::get`).
pub trait ForceContributor<const D: usize>: Any + Send + Sync {
    /// The force's name, for `run.json` and the step limiter.
    fn name(&self) -> &'static str;
    /// Which particles the force acts on; `role` turns it into each
    /// particle's treatment. The default: fluid particles only.
    fn acts_on(&self) -> ActsOn {
        ActsOn::Fluid
    }
    /// Adds this force's acceleration to `acc[a]` for the particles it acts
    /// on (`role(self.acts_on(), kind[a])`).
    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]);
    /// The largest step this force alone is stable for, s.
    fn max_stable_dt(&self, _ctx: &StepContext<D>) -> Option<Real> {
        None
    }
    /// The models this force is made of, in order: itself, or the terms of
    /// a neighbour-loop group (`pair_loop::NeighbourLoop`).
    fn members(&self) -> Vec<&'static str> {
        vec![self.name()]
    }
    /// Its step limits, (model, s): by default `max_stable_dt` under the
    /// force's name; a group gives each term's under the term's.
    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        self.max_stable_dt(ctx)
            .map(|dt| (self.name(), dt))
            .into_iter()
            .collect()
    }
    /// True for a group that computes the density rate (eq 3) in its loop;
    /// the fluid then runs no continuity of its own.
    fn writes_density_rate(&self) -> bool {
        false
    }
    /// True when the force reads pairs of two wall particles from the
    /// neighbour list (`FluidSystem::set_wall_wall_pairs`) for these
    /// particles. The default, true, is safe; a force that reads none says
    /// false.
    fn reads_wall_wall_pairs(&self, _particles: &Particles<D>) -> bool {
        true
    }
    /// Adds this force's accelerations and, for a group that computes it,
    /// writes the density rate, kg/(m^3 s) (zeroed by the caller). The
    /// default is `add_accelerations`.
    fn add_rates(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>], density_rate: &mut [Real]) {
        let _ = density_rate;
        self.add_accelerations(ctx, acc);
    }
    /// For a force that is stiff on some particles: their velocity update
    /// over `ctx.dt`, done implicitly after the kick (and left out of
    /// `add_accelerations`). The default has none.
    fn stiff_update(&self, _ctx: &StepContext<D>) -> StiffUpdate<D> {
        StiffUpdate::default()
    }
}

/// Evolves one scalar field carried by the particles (enthalpy, gas volume,
/// dissolved gas): d(phi)/dt from neighbours, plus sources.
pub trait ScalarTransport<const D: usize>: Any + Send + Sync {
    /// The field this transport evolves.
    fn field(&self) -> FieldId;
    /// d(phi)/dt per particle into `out` (zeroed by the caller).
    fn rate(&self, ctx: &StepContext<D>, out: &mut [Real]);
    /// The largest explicit step this transport is stable for, s. A stiff
    /// transport may sub-cycle or integrate itself implicitly instead.
    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<Real>;
    /// Advances `values` (this transport's field, taken out of the
    /// particles) by `dt`; returns the number of sub-steps taken. The default
    /// is one explicit Euler step with `rate`.
    fn integrate(&mut self, ctx: &StepContext<D>, values: &mut [Real], dt: Real) -> usize {
        let mut rate = vec![0.0; values.len()];
        self.rate(ctx, &mut rate);
        values.iter_mut().zip(&rate).for_each(|(v, r)| *v += dt * r);
        1
    }
    /// Adds the sources other models hand this field (`Exchange`), per
    /// particle `rate` over `dt`. The default adds them as they come; a
    /// bounded field may pass on what a full particle cannot take.
    fn accept_sources(
        &mut self,
        ctx: &StepContext<D>,
        values: &mut [Real],
        rate: &[Real],
        dt: Real,
    ) {
        let _ = ctx;
        values.iter_mut().zip(rate).for_each(|(v, r)| *v += dt * r);
    }
    /// True when the transport reads pairs of two wall particles (heat
    /// conducted inside a wall) for these particles; the default, true, is
    /// safe.
    fn reads_wall_wall_pairs(&self, _particles: &Particles<D>) -> bool {
        true
    }
    /// Refreshes fields derived from this one (temperature from enthalpy, ...).
    fn update_derived(&self, _particles: &mut Particles<D>) {}
    /// Named totals for `diagnostics.csv` (a ledger), evaluated on request.
    fn diagnostics(&self, _ctx: &StepContext<D>) -> Vec<(String, Real)> {
        Vec::new()
    }
    /// The transport's own evolving state (accumulated totals), for a checkpoint.
    fn save_state(&self) -> Result<Vec<u8>, String> {
        Ok(Vec::new())
    }
    /// Restores what `save_state` wrote.
    fn load_state(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

/// What a discrete phase hands back to the fluid in one step.
#[derive(Clone, Debug, Default)]
pub struct Exchange<const D: usize> {
    /// Extra acceleration on SPH particles, m/s^2 (empty when unused).
    pub acceleration: Vec<Vector<D>>,
    /// Sources per scalar field, (field, per-particle rate).
    pub scalar_sources: Vec<(FieldId, Vec<Real>)>,
}

/// A discrete phase failed its step or could not save or restore its state.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[error("{phase}: {reason}")]
pub struct PhaseError {
    /// Name of the phase that failed.
    pub phase: &'static str,
    /// What went wrong.
    pub reason: String,
}

/// One row per member of a phase (a pellet, a bubble), for a CSV table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PhaseTable {
    /// Column names, with units in brackets (`x [m]`).
    pub columns: Vec<String>,
    /// One row per member, in the columns' order and units.
    pub rows: Vec<Vec<Real>>,
}

/// What a phase's member looks like in a snapshot picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscLook {
    /// A bubble in the bath (submerged or attached): its cut through the
    /// picture's slab.
    Bubble,
    /// A bubble in the foam.
    Foam,
    /// A fine particle, drawn whole where it lies within the slab.
    Fine,
    /// A fine particle riding a bubble.
    RidingFine,
}

/// One member of a phase drawn as a disc in the snapshot pictures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc<const D: usize> {
    /// Centre, m.
    pub position: Vector<D>,
    /// Radius as drawn, m.
    pub radius: Real,
    /// How it is drawn.
    pub look: DiscLook,
}

/// A Lagrangian phase with its own state and sub-steps (rigid pellets, DEM
/// bubbles), coupled to the fluid through exchanged forces and sources.
///
/// Order within a step of size dt (`Scheme::step`): the fluid's first
/// half kick and drift, then `drift` (a phase that owns SPH particles places
/// them), the neighbour search and the rates (the fluid's force on the
/// phase's particles included), `exchange`, the fluid's closing kick and the
/// scalars, then `advance`.
pub trait DiscretePhase<const D: usize>: Any + Send + Sync {
    /// The phase's name (`pellets`): its checkpoint entry and its table's file name.
    fn name(&self) -> &'static str;
    /// First half of the step for a phase that carries SPH particles: move
    /// its own state to the end of the step and place its particles (their
    /// positions and `wall_velocity`) there. `half_velocity`: every
    /// particle's half-step velocity, from which the fluid's closing kick
    /// starts; a phase that carries fluid particles with it (a pellet's
    /// frozen shell) sets theirs, and their `velocity` for the rates. The
    /// default owns no particles.
    fn drift(
        &mut self,
        _particles: &mut Particles<D>,
        _half_velocity: &mut [Vector<D>],
        _domain: &Domain<D>,
        _dt: Real,
    ) {
    }
    /// Reads the rates at the new positions (`acceleration`: dv/dt of every
    /// SPH particle, m/s^2, the fluid's force on rigid-body particles
    /// included) and writes this phase's forces and sources on the fluid
    /// into `out`.
    fn exchange(&mut self, ctx: &StepContext<D>, acceleration: &[Vector<D>], out: &mut Exchange<D>);
    /// Completes the phase's step of size `dt`, s.
    fn advance(&mut self, ctx: &StepContext<D>, dt: Real) -> Result<(), PhaseError>;
    /// The largest step the phase is stable for, s (`None`: no limit).
    fn max_stable_dt(&self) -> Option<Real>;
    /// True when the phase reads pairs of two wall particles from the
    /// fluid's neighbour list; the default, true, is safe.
    fn reads_wall_wall_pairs(&self, _particles: &Particles<D>) -> bool {
        true
    }
    /// The phase's evolving state, for a checkpoint (empty: stateless).
    fn save_state(&self) -> Result<Vec<u8>, PhaseError> {
        Ok(Vec::new())
    }
    /// Restores what `save_state` wrote.
    fn load_state(&mut self, _bytes: &[u8]) -> Result<(), PhaseError> {
        Ok(())
    }
    /// Per-member records for output (`pellets.csv`); `None`: none.
    fn table(&self, _ctx: &StepContext<D>) -> Option<PhaseTable> {
        None
    }
    /// Further member tables with frame series of their own (the fines a
    /// bubble phase carries: `fines.pvd`), as (name, table); the set of
    /// names must not change over a run. Empty: none.
    fn member_series(&self, _ctx: &StepContext<D>) -> Vec<(&'static str, PhaseTable)> {
        Vec::new()
    }
    /// Named totals for `diagnostics.csv`, evaluated on request.
    fn diagnostics(&self, _ctx: &StepContext<D>) -> Vec<(String, Real)> {
        Vec::new()
    }
    /// The members the snapshot pictures draw as discs over the particles
    /// (bubbles, fines); empty: none (a pellet is drawn by its particles).
    fn discs(&self, _ctx: &StepContext<D>) -> Vec<Disc<D>> {
        Vec::new()
    }
    /// Named totals of the phase's population, written to their own file
    /// (`bubbles.csv`) at each diagnostics time; empty: none. A phase with
    /// a summary writes its per-member table to `<name>_members.csv`.
    fn summary(&self, _ctx: &StepContext<D>) -> Vec<(String, Real)> {
        Vec::new()
    }
}
