//! The scheme: the fluid plus the lists of forces, scalar transports and
//! discrete phases a run is made of, and the only `step` (operator
//! splitting, one step of size dt):
//!
//! 1. the fluid's first half kick and drift (`FluidSystem::kick_drift`);
//!    each phase places the SPH particles it owns (`DiscretePhase::drift`);
//! 2. the neighbour search, eq 5 and the walls (`FluidSystem::prepare`),
//!    the density rate (eq 3) and every force (eq 4 and the others);
//! 3. each phase reads the rates and hands the fluid its forces and
//!    sources (`DiscretePhase::exchange`);
//! 4. the fluid's closing kick, the implicit part of stiff forces, shifting;
//! 5. every scalar transport integrates its field over dt (sub-cycling if
//!    stiff), then takes the phases' sources for its field; derived fields
//!    (temperature, gas fraction) are refreshed;
//! 6. each phase completes its step (`DiscretePhase::advance`);
//! 7. the clock, the state check and the next step: the minimum over the
//!    fluid's limits and every model's own, through the scheme's
//!    `Reduction`.
//!
//! With the flow off (`FluidConfig::flow = false`) only 3, 5 and 6 run, on
//! the particles' fixed positions.
//!
//! Only what a run names is in the lists: a pure-fluid scheme carries no
//! scalar fields, transports or phases, and pays for none.

use crate::reduction::Reduction;
use crate::{
    DiscretePhase, Exchange, FieldId, FluidError, FluidSystem, ForceContributor, PhaseError, Real,
    ScalarTransport,
};
use std::any::Any;
use std::sync::Arc;

/// Why a step (or the scheme's set-up) stopped.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SchemeError {
    /// The fluid failed: a non-finite value, a particle out of the domain,
    /// a density blow-up or a step under its floor.
    #[error(transparent)]
    Fluid(#[from] FluidError),
    /// A discrete phase failed.
    #[error(transparent)]
    Phase(#[from] PhaseError),
    /// A transport or a phase's source names a field the particles lack.
    #[error("scalar field `{0}` is missing from the particles")]
    MissingField(&'static str),
}

/// A simulation assembled from parts: the fluid and the models acting on
/// it, stepped in the fixed order of the module documentation.
pub struct Scheme<const D: usize> {
    /// The fluid's state, configuration and integrator.
    pub fluid: FluidSystem<D>,
    /// Forces summed into dv/dt, in order.
    pub forces: Vec<Box<dyn ForceContributor<D>>>,
    /// Scalar fields evolved after the flow, in order.
    pub transports: Vec<Box<dyn ScalarTransport<D>>>,
    /// Lagrangian phases (pellets, bubbles), in order.
    pub phases: Vec<Box<dyn DiscretePhase<D>>>,
    /// Sub-steps the stiffest transport took in the last step (1: none;
    /// each transport reports its own in its diagnostics).
    pub last_substeps: usize,
    /// Wall time each transport and each phase has taken in `step` so
    /// far, s, by position in its list: where a scene's models spend its
    /// step (`pyro profile`). A clock read costs tens of ns, a model's step
    /// thousands of times that.
    transport_seconds: Vec<Real>,
    phase_seconds: Vec<Real>,
}

impl<const D: usize> Scheme<D> {
    /// The fluid with `forces` (usually `FluidSystem::standard_forces`), no
    /// transports or phases yet, combining global quantities as the fluid
    /// does (`SingleProcess` unless set).
    pub fn new(fluid: FluidSystem<D>, forces: Vec<Box<dyn ForceContributor<D>>>) -> Self {
        Self {
            fluid,
            forces,
            transports: Vec::new(),
            phases: Vec::new(),
            last_substeps: 0,
            transport_seconds: Vec::new(),
            phase_seconds: Vec::new(),
        }
    }

    /// Adds a scalar transport; its field is added to the particles if
    /// missing (zeros) and its derived fields are refreshed.
    pub fn with_transport(mut self, t: Box<dyn ScalarTransport<D>>) -> Self {
        self.fluid.particles.add_scalar(t.field());
        t.update_derived(&mut self.fluid.particles);
        self.transports.push(t);
        self
    }

    /// Adds a discrete phase.
    pub fn with_phase(mut self, p: Box<dyn DiscretePhase<D>>) -> Self {
        self.phases.push(p);
        self
    }

    /// Replaces how global quantities are combined (a domain-decomposed run
    /// combines them across ranks; `reduction.rs`).
    pub fn with_reduction(mut self, r: Arc<dyn Reduction>) -> Self {
        self.fluid.set_reduction(r);
        self
    }

    /// The reduction global quantities pass through.
    pub fn reduction(&self) -> &dyn Reduction {
        self.fluid.reduction()
    }

    /// The first model of type `T` (a force, transport or phase), for
    /// reading its state: `scheme.get::<PelletPhase<2>>()`.
    pub fn get<T: Any>(&self) -> Option<&T> {
        let phases = self.phases.iter().map(|p| p.as_ref() as &dyn Any);
        let transports = self.transports.iter().map(|t| t.as_ref() as &dyn Any);
        let forces = self.forces.iter().map(|f| f.as_ref() as &dyn Any);
        phases
            .chain(transports)
            .chain(forces)
            .find_map(|m| m.downcast_ref::<T>())
    }

    /// Mutable access to the first model of type `T`.
    pub fn get_mut<T: Any>(&mut self) -> Option<&mut T> {
        if let Some(i) = self
            .phases
            .iter()
            .position(|p| (p.as_ref() as &dyn Any).is::<T>())
        {
            return (self.phases[i].as_mut() as &mut dyn Any).downcast_mut::<T>();
        }
        if let Some(i) = self
            .transports
            .iter()
            .position(|t| (t.as_ref() as &dyn Any).is::<T>())
        {
            return (self.transports[i].as_mut() as &mut dyn Any).downcast_mut::<T>();
        }
        let i = self
            .forces
            .iter()
            .position(|f| (f.as_ref() as &dyn Any).is::<T>())?;
        (self.forces[i].as_mut() as &mut dyn Any).downcast_mut::<T>()
    }

    /// Names of every model this scheme runs, in step order.
    pub fn models(&self) -> Vec<String> {
        let mut names = Vec::new();
        if !self.forces.iter().any(|f| f.writes_density_rate()) {
            names.push("continuity".to_owned());
        }
        names.extend(
            self.forces
                .iter()
                .flat_map(|f| f.members())
                .map(str::to_owned),
        );
        names.extend(self.transports.iter().map(|t| t.field().name().to_owned()));
        names.extend(self.phases.iter().map(|p| p.name().to_owned()));
        names
    }

    /// Whether some model reads pairs of two wall particles.
    fn reads_wall_wall_pairs(&self) -> bool {
        let particles = &self.fluid.particles;
        self.forces
            .iter()
            .any(|f| f.reads_wall_wall_pairs(particles))
            || self
                .transports
                .iter()
                .any(|t| t.reads_wall_wall_pairs(particles))
            || self
                .phases
                .iter()
                .any(|p| p.reads_wall_wall_pairs(particles))
    }

    /// Evaluates the initial rates and the first step size.
    pub fn initialise(&mut self) -> Result<(), SchemeError> {
        let keep = self.reads_wall_wall_pairs();
        self.fluid.set_wall_wall_pairs(keep);
        for t in &self.transports {
            t.update_derived(&mut self.fluid.particles);
        }
        self.fluid.initialise(&self.forces)?;
        // The phases read the initial rates, so their first half kick has
        // them; what they hand back joins the fluid's, so its first half
        // kick has that too (bubbles' reactions: momentum balances from
        // the first step).
        let flow = self.fluid.config.flow;
        for phase in &mut self.phases {
            let mut ex = Exchange::<D>::default();
            phase.exchange(&self.fluid.context(), &self.fluid.acceleration, &mut ex);
            if flow && !ex.acceleration.is_empty() {
                self.fluid.add_acceleration(&ex.acceleration);
            }
        }
        let extra = self.model_limits();
        self.fluid.choose_step(&self.forces, &extra)?;
        Ok(())
    }

    /// The transports' and phases' named totals (ledgers), in model order.
    pub fn model_diagnostics(&self) -> Vec<(String, Real)> {
        let ctx = self.fluid.context();
        let mut out = Vec::new();
        for t in &self.transports {
            out.extend(t.diagnostics(&ctx));
        }
        for p in &self.phases {
            out.extend(p.diagnostics(&ctx));
        }
        out
    }

    /// Step limits of the transports and phases, (name, s), each already
    /// combined over the whole domain by the reduction.
    fn model_limits(&self) -> Vec<(String, Real)> {
        let mut extra: Vec<(String, Real)> = Vec::new();
        let ctx = self.fluid.context();
        for t in &self.transports {
            if let Some(dt) = t.max_stable_dt(&ctx) {
                extra.push((t.field().name().to_owned(), self.fluid.reduction().min(dt)));
            }
        }
        for p in &self.phases {
            if let Some(dt) = p.max_stable_dt() {
                extra.push((p.name().to_owned(), self.fluid.reduction().min(dt)));
            }
        }
        extra
    }

    /// One step of size `fluid.dt` (module documentation).
    pub fn step(&mut self) -> Result<(), SchemeError> {
        let dt = self.fluid.dt;
        let flow = self.fluid.config.flow;
        self.transport_seconds.resize(self.transports.len(), 0.0);
        self.phase_seconds.resize(self.phases.len(), 0.0);
        let mut clock = Clock::default();
        // The lists are public: a model added since the last step counts.
        let keep = self.reads_wall_wall_pairs();
        self.fluid.set_wall_wall_pairs(keep);
        if flow {
            self.fluid.kick_drift();
            let domain = self.fluid.config.domain.clone();
            let (particles, half_velocity) = self.fluid.particles_and_half_velocities();
            for (k, phase) in self.phases.iter_mut().enumerate() {
                clock.start();
                phase.drift(particles, half_velocity, &domain, dt);
                clock.add_to(&mut self.phase_seconds[k]);
            }
            self.fluid.prepare();
            self.fluid.compute_rates(&self.forces);
        } else {
            self.fluid.ensure_neighbours();
        }
        let mut sources: Vec<(FieldId, Vec<Real>)> = Vec::new();
        for (k, phase) in self.phases.iter_mut().enumerate() {
            clock.start();
            let mut ex = Exchange::<D>::default();
            phase.exchange(&self.fluid.context(), &self.fluid.acceleration, &mut ex);
            clock.add_to(&mut self.phase_seconds[k]);
            if flow && !ex.acceleration.is_empty() {
                self.fluid.add_acceleration(&ex.acceleration);
            }
            sources.extend(ex.scalar_sources);
        }
        if flow {
            self.fluid.kick();
            self.fluid.stiff_updates(&self.forces);
            self.fluid.shift();
        }
        let mut substeps = 0;
        for (k, t) in self.transports.iter_mut().enumerate() {
            clock.start();
            let i = field_index(&self.fluid, t.field())?;
            let mut values = std::mem::take(self.fluid.particles.scalars.values_mut(i));
            substeps = substeps.max(t.integrate(&self.fluid.context(), &mut values, dt));
            *self.fluid.particles.scalars.values_mut(i) = values;
            clock.add_to(&mut self.transport_seconds[k]);
        }
        self.last_substeps = substeps;
        for (field, rate) in &sources {
            let i = field_index(&self.fluid, *field)?;
            let mut values = std::mem::take(self.fluid.particles.scalars.values_mut(i));
            clock.start();
            match self.transports.iter_mut().position(|t| t.field() == *field) {
                // The field's own transport takes them (a bounded field spills).
                Some(k) => {
                    self.transports[k].accept_sources(&self.fluid.context(), &mut values, rate, dt);
                    clock.add_to(&mut self.transport_seconds[k]);
                }
                None => values.iter_mut().zip(rate).for_each(|(v, r)| *v += dt * r),
            }
            *self.fluid.particles.scalars.values_mut(i) = values;
        }
        for (k, t) in self.transports.iter().enumerate() {
            clock.start();
            t.update_derived(&mut self.fluid.particles);
            clock.add_to(&mut self.transport_seconds[k]);
        }
        for (k, phase) in self.phases.iter_mut().enumerate() {
            clock.start();
            phase.advance(&self.fluid.context(), dt)?;
            clock.add_to(&mut self.phase_seconds[k]);
        }
        let extra = self.model_limits();
        self.fluid.finish_step(&self.forces, &extra)?;
        Ok(())
    }

    /// Wall time each transport (named by its field) and each phase has
    /// taken in `step` so far, s, in model order.
    pub fn model_seconds(&self) -> Vec<(String, Real)> {
        let seconds = |v: &[Real], k: usize| v.get(k).copied().unwrap_or(0.0);
        let transports = self.transports.iter().enumerate().map(|(k, t)| {
            (
                format!("transport: {}", t.field().name()),
                seconds(&self.transport_seconds, k),
            )
        });
        let phases = self.phases.iter().enumerate().map(|(k, p)| {
            (
                format!("phase: {}", p.name()),
                seconds(&self.phase_seconds, k),
            )
        });
        transports.chain(phases).collect()
    }

    /// Steps until the fluid's clock reaches `t`, s.
    pub fn run_until(&mut self, t: Real) -> Result<(), SchemeError> {
        while self.fluid.time < t {
            self.step()?;
        }
        Ok(())
    }
}

/// A stopwatch for `Scheme::step`'s models.
#[derive(Default)]
struct Clock(Option<std::time::Instant>);

impl Clock {
    fn start(&mut self) {
        self.0 = Some(std::time::Instant::now());
    }

    fn add_to(&mut self, total: &mut Real) {
        if let Some(t) = self.0.take() {
            *total += t.elapsed().as_secs_f64();
        }
    }
}

fn field_index<const D: usize>(
    fluid: &FluidSystem<D>,
    field: FieldId,
) -> Result<usize, SchemeError> {
    fluid
        .particles
        .scalars
        .position(field)
        .ok_or(SchemeError::MissingField(field.name()))
}
