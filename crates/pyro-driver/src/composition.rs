//! Operator splitting over a list of force contributors, scalar transports
//! and discrete phases (DESIGN.md, "One step"). Only what a scene names is in
//! the lists: a pure-fluid scene carries no scalar fields, transports or phases.

use sph_fluid::{
    DiscretePhase, Exchange, FluidError, FluidSystem, ForceContributor, PhaseError, Real,
    ScalarTransport,
};

#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum StepError {
    #[error(transparent)]
    Fluid(#[from] FluidError),
    #[error(transparent)]
    Phase(#[from] PhaseError),
    #[error("scalar field `{0}` is missing from the particles")]
    MissingField(&'static str),
}

/// A simulation assembled from parts. Build one from a scene
/// (`build::composition`) or by hand from `sph-fluid` pieces.
pub struct Composition<const D: usize> {
    pub fluid: FluidSystem<D>,
    pub forces: Vec<Box<dyn ForceContributor<D>>>,
    pub transports: Vec<Box<dyn ScalarTransport<D>>>,
    pub phases: Vec<Box<dyn DiscretePhase<D>>>,
    /// Sub-steps the stiffest transport took in the last step (1: none).
    pub last_substeps: usize,
}

impl<const D: usize> Composition<D> {
    pub fn new(fluid: FluidSystem<D>, forces: Vec<Box<dyn ForceContributor<D>>>) -> Self {
        Self {
            fluid,
            forces,
            transports: Vec::new(),
            phases: Vec::new(),
            last_substeps: 0,
        }
    }

    pub fn with_transport(mut self, t: Box<dyn ScalarTransport<D>>) -> Self {
        self.fluid.particles.add_scalar(t.field().0);
        t.update_derived(&mut self.fluid.particles);
        self.transports.push(t);
        self
    }

    pub fn with_phase(mut self, p: Box<dyn DiscretePhase<D>>) -> Self {
        self.phases.push(p);
        self
    }

    /// Names of every model this composition runs, in step order.
    pub fn models(&self) -> Vec<String> {
        let mut names = vec!["continuity".to_owned()];
        names.extend(self.forces.iter().map(|f| f.name().to_owned()));
        names.extend(self.transports.iter().map(|t| t.field().0.to_owned()));
        names.extend(self.phases.iter().map(|p| p.name().to_owned()));
        names
    }

    /// Evaluates the initial rates and the first step size.
    pub fn initialise(&mut self) -> Result<(), StepError> {
        for t in &self.transports {
            t.update_derived(&mut self.fluid.particles);
        }
        self.fluid.initialise(&self.forces)?;
        // The phases read the initial rates, so their first half kick has them.
        for phase in &mut self.phases {
            let mut ex = Exchange::<D>::default();
            phase.exchange(&self.fluid.context(), &self.fluid.acceleration, &mut ex);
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

    /// Step limits of the transports and phases, (name, s).
    fn model_limits(&self) -> Vec<(String, Real)> {
        let mut extra: Vec<(String, Real)> = Vec::new();
        let ctx = self.fluid.context();
        for t in &self.transports {
            if let Some(dt) = t.max_stable_dt(&ctx) {
                extra.push((t.field().0.to_owned(), dt));
            }
        }
        for p in &self.phases {
            if let Some(dt) = p.max_stable_dt() {
                extra.push((p.name().to_owned(), dt));
            }
        }
        extra
    }

    /// One step: fluid kick-drift, neighbours and walls, rates from every
    /// force and phase exchange, the closing kick, then the scalars (each
    /// integrating itself over the step, sub-cycling if stiff) and phases.
    /// With the flow switched off (`FluidConfig::flow`), only the scalars
    /// and phases advance, on the particles' fixed positions.
    pub fn step(&mut self) -> Result<(), StepError> {
        let dt = self.fluid.dt;
        let flow = self.fluid.config.flow;
        if flow {
            self.fluid.kick_drift();
            let domain = self.fluid.config.domain.clone();
            for phase in &mut self.phases {
                phase.drift(&mut self.fluid.particles, &domain, dt);
            }
            self.fluid.prepare();
            self.fluid.compute_rates(&self.forces);
        } else {
            self.fluid.ensure_neighbours();
        }
        let mut sources: Vec<(&'static str, Vec<Real>)> = Vec::new();
        for phase in &mut self.phases {
            let mut ex = Exchange::<D>::default();
            phase.exchange(&self.fluid.context(), &self.fluid.acceleration, &mut ex);
            if flow && !ex.acceleration.is_empty() {
                self.fluid.add_acceleration(&ex.acceleration);
            }
            sources.extend(ex.scalar_sources.into_iter().map(|(f, v)| (f.0, v)));
        }
        if flow {
            self.fluid.kick();
            self.fluid.stiff_updates(&self.forces);
            self.fluid.shift();
        }
        let mut substeps = 0;
        for t in &mut self.transports {
            let field = t.field().0;
            let i = field_index(&self.fluid, field)?;
            let mut values = std::mem::take(&mut self.fluid.particles.scalars[i].values);
            substeps = substeps.max(t.integrate(&self.fluid.context(), &mut values, dt));
            self.fluid.particles.scalars[i].values = values;
        }
        self.last_substeps = substeps;
        for (field, rate) in &sources {
            let i = field_index(&self.fluid, field)?;
            let mut values = std::mem::take(&mut self.fluid.particles.scalars[i].values);
            match self.transports.iter_mut().find(|t| t.field().0 == *field) {
                // The field's own transport takes them (a bounded field spills).
                Some(t) => t.accept_sources(&self.fluid.context(), &mut values, rate, dt),
                None => values.iter_mut().zip(rate).for_each(|(v, r)| *v += dt * r),
            }
            self.fluid.particles.scalars[i].values = values;
        }
        for t in &self.transports {
            t.update_derived(&mut self.fluid.particles);
        }
        for phase in &mut self.phases {
            phase.advance(&self.fluid.context(), dt)?;
        }
        let extra = self.model_limits();
        self.fluid.finish_step(&self.forces, &extra)?;
        Ok(())
    }
}

fn field_index<const D: usize>(
    fluid: &FluidSystem<D>,
    field: &'static str,
) -> Result<usize, StepError> {
    fluid
        .particles
        .scalars
        .iter()
        .position(|s| s.name == field)
        .ok_or(StepError::MissingField(field))
}
