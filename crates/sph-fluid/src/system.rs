//! The fluid system and its integrator: kick-drift-kick leapfrog (velocity
//! Verlet) with the density kicked alongside the velocity.
//!
//! One step of size dt from state n (rates a_n, D_n known):
//!   v' = v_n + dt/2 a_n,  rho' = rho_n + dt/2 D_n,  x_{n+1} = x_n + dt v'
//!   rates a_{n+1}, D_{n+1} at x_{n+1}, predicted v' + dt/2 a_n, rho' + dt/2 D_n
//!   v_{n+1} = v' + dt/2 a_{n+1},  rho_{n+1} = rho' + dt/2 D_{n+1}
//! One rate evaluation per step; second order in dt for the conservative
//! (pressure, gravity) part. The state after a step (with its rates and the
//! next dt) is all a checkpoint needs to continue bit for bit.

use crate::timestep::{self, Limiter, TimeStepLimits};
use crate::{
    AdamiWalls, ContinuityEq3, DensityDiffusion, FluidError, ForceContributor, Material,
    NeighbourLoop, ParticleKind, Particles, Real, Reduction, StepContext, TaitEos5, Vector,
    particles::permute_vec,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_kernels::{CellGrid, Domain, Kernel, KernelKind, NeighbourList, with_kernel};

/// How walls act on the flow tangentially.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallCondition {
    /// Fluid at the wall moves with the wall (viscous term with ghost velocity).
    #[default]
    NoSlip,
    /// No tangential stress from the wall (pressure only).
    FreeSlip,
}

/// Which discrete viscous operator eq 4 uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousOperator {
    /// Cleary's term, the paper's (`ClearyViscosityEq4`).
    #[default]
    Cleary,
    /// Morris et al. (1997), isotropic on a lattice (`MorrisViscosity`).
    Morris,
    /// Cleary's term with a per-pair weight that makes its fourth moment
    /// isotropic on the particles' arrangement (`IsotropicClearyViscosity`).
    ClearyIsotropic,
}

/// Everything that defines the fluid model of a run; fixed during the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidConfig<const D: usize> {
    /// The smoothing kernel W (eq 1-2).
    pub kernel: KernelKind,
    /// Initial particle spacing dx, m.
    pub spacing: Real,
    /// Smoothing length h, m.
    pub smoothing_length: Real,
    /// The simulation box.
    pub domain: Domain<D>,
    /// m/s^2
    pub gravity: Vector<D>,
    /// The material table, indexed by `Particles::material`.
    pub materials: Vec<Material>,
    /// Coefficients and bounds of the adaptive time step.
    pub limits: TimeStepLimits,
    /// The density-diffusion term of eq 3.
    pub density_diffusion: DensityDiffusion,
    /// How walls act on the flow tangentially. In a no-slip scene the
    /// particles marked by `fields::FREE_SLIP_WALL` are free-slip all the same.
    pub wall_condition: WallCondition,
    /// The viscous operator's factor: Cleary's xi (eq 4) or Morris's xi_M.
    pub viscous_factor: Real,
    /// Which discrete viscous operator eq 4 uses.
    #[serde(default)]
    pub viscous_operator: ViscousOperator,
    /// Re-sort particle storage by cell every this many steps (0: never).
    pub resort_interval: u64,
    /// Stop when a fluid particle's |rho/rho0 - 1| exceeds this.
    pub max_density_deviation: Real,
    /// Particle shifting after each step (off when `None`).
    #[serde(default)]
    pub shifting: Option<crate::ParticleShifting>,
    /// The hydrostatic split of the pressure term (hydrostatic.rs; off
    /// when `None`).
    #[serde(default)]
    pub hydrostatic_split: Option<crate::HydrostaticSplit>,
    /// Solve the flow. Off: particles stay where they are and only scalar
    /// transports (conduction) advance; the step is then set by `dt_max` and
    /// the models' own limits.
    #[serde(default = "yes")]
    pub flow: bool,
}

fn yes() -> bool {
    true
}

impl<const D: usize> FluidConfig<D> {
    /// eta^2 = 0.01 h^2, the singularity guard of the viscous and diffusion terms, m^2.
    pub fn eta2(&self) -> Real {
        0.01 * self.smoothing_length * self.smoothing_length
    }

    /// Kernel support radius 2h, m.
    pub fn support(&self) -> Real {
        2.0 * self.smoothing_length
    }
}

/// The Verlet skin as a fraction of the kernel support: the neighbour
/// search finds candidates within (1 + skin) of the support and is repeated
/// only once some particle has moved half the skin. The pairs (and so every
/// result) do not depend on it; the cost does (docs/performance.md).
pub const NEIGHBOUR_SKIN: Real = 0.2;

/// The most neighbour cells a domain may have (two 8-byte entries each).
pub const MAX_CELLS: usize = 1 << 31;

/// Scratch that is derived from the state and rebuilt after a restart.
#[derive(Clone, Debug, Default)]
struct Work<const D: usize> {
    grid: CellGrid<D>,
    neighbours: NeighbourList,
    v_half: Vec<Vector<D>>,
    rho_half: Vec<Real>,
    eos: Vec<TaitEos5>,
    hydrostatic: Option<crate::HydrostaticReference<D>>,
    ready: bool,
    /// Leave the pairs of two wall particles out of the neighbour list
    /// (`FluidSystem::set_wall_wall_pairs`).
    without_wall_wall_pairs: bool,
    /// The fixed solids that fluid particles must not enter
    /// (`FluidSystem::set_solid_walls`).
    solid_walls: crate::WallBoxes<D>,
    /// Re-sorts since the build or the resume (`StepContext::order_epoch`).
    order_epoch: u64,
}

/// The fluid's full state. Serialisable: a checkpoint is this plus the driver's own state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FluidSystem<const D: usize> {
    /// The fluid model, fixed during the run.
    pub config: FluidConfig<D>,
    /// Every particle's state.
    pub particles: Particles<D>,
    /// dv/dt at the last evaluation, m/s^2.
    pub acceleration: Vec<Vector<D>>,
    /// d(rho)/dt at the last evaluation, kg/(m^3 s).
    pub density_rate: Vec<Real>,
    /// s
    pub time: Real,
    /// Number of steps taken.
    pub step: u64,
    /// The next step's size, s.
    pub dt: Real,
    /// Which criterion set `dt`.
    pub limiter: Limiter,
    /// Particles whose viscous update was implicit in the last step.
    #[serde(default)]
    pub stiff_particles: usize,
    /// Steps the explicit viscous limit of every particle would have taken so far.
    #[serde(default)]
    pub explicit_viscous_steps: Real,
    /// Fluid particles the wall guard has put back (`set_solid_walls`).
    #[serde(default)]
    guard_moves: u64,
    /// The farthest the guard has moved one, m.
    #[serde(default)]
    guard_depth: Real,
    #[serde(skip)]
    work: Work<D>,
    /// How global quantities are combined (`reduction.rs`); not state.
    #[serde(skip, default = "single_process")]
    reduction: std::sync::Arc<dyn Reduction>,
}

fn single_process() -> std::sync::Arc<dyn Reduction> {
    std::sync::Arc::new(crate::SingleProcess)
}

impl<const D: usize> FluidSystem<D> {
    /// Validates the set-up. Call `initialise` before stepping.
    pub fn new(config: FluidConfig<D>, particles: Particles<D>) -> Result<Self, FluidError> {
        config
            .domain
            .check_support(config.support())
            .map_err(|e| FluidError::Setup(e.to_string()))?;
        if config.materials.is_empty() {
            return Err(FluidError::Setup("no materials".into()));
        }
        // The neighbour grid's size in checked arithmetic: a product that
        // wrapped would silently leave every particle without neighbours.
        let cells = (0..D).try_fold(1usize, |n, axis| {
            let len = config.domain.hi[axis] - config.domain.lo[axis];
            let per = (len / config.support()).floor();
            if per.is_finite() && per < 1e12 {
                n.checked_mul((per as usize).max(1))
            } else {
                None
            }
        });
        if cells.is_none_or(|n| n > MAX_CELLS) {
            return Err(FluidError::Setup(format!(
                "the domain needs more than {MAX_CELLS} neighbour cells of {} m: a coarser spacing or a smaller domain",
                config.support()
            )));
        }
        if let Some(a) = particles
            .material
            .iter()
            .position(|&m| m as usize >= config.materials.len())
        {
            return Err(FluidError::Setup(format!(
                "particle {} uses material {} but only {} are defined",
                particles.id[a],
                particles.material[a],
                config.materials.len()
            )));
        }
        let n = particles.len();
        let mut s = Self {
            config,
            particles,
            acceleration: vec![Vector::<D>::zeros(); n],
            density_rate: vec![0.0; n],
            time: 0.0,
            step: 0,
            dt: 0.0,
            limiter: Limiter::Acoustic,
            stiff_particles: 0,
            explicit_viscous_steps: 0.0,
            guard_moves: 0,
            guard_depth: 0.0,
            work: Work::default(),
            reduction: single_process(),
        };
        s.ensure_work();
        Ok(s)
    }

    /// The standard rates of eq 3 and 4: continuity, pressure and the
    /// viscous term in one neighbour loop (`pair_loop`), then gravity.
    pub fn standard_forces(config: &FluidConfig<D>) -> Vec<Box<dyn ForceContributor<D>>> {
        let continuity = ContinuityEq3 {
            diffusion: config.density_diffusion,
        };
        let pressure = crate::PressureGradientEq4;
        let viscous = config.materials.iter().any(|m| m.viscosity > 0.0);
        let walls_no_slip = config.wall_condition == WallCondition::NoSlip;
        let factor = config.viscous_factor;
        let group: Box<dyn ForceContributor<D>> = match (viscous, config.viscous_operator) {
            (false, _) => Box::new(NeighbourLoop::new((
                continuity,
                (pressure, None::<crate::ClearyViscosityEq4>),
            ))),
            (true, ViscousOperator::Cleary) => Box::new(NeighbourLoop::new((
                continuity,
                (
                    pressure,
                    Some(crate::ClearyViscosityEq4 {
                        factor,
                        walls_no_slip,
                    }),
                ),
            ))),
            (true, ViscousOperator::Morris) => Box::new(NeighbourLoop::new((
                continuity,
                (
                    pressure,
                    Some(crate::MorrisViscosity {
                        factor,
                        walls_no_slip,
                    }),
                ),
            ))),
            (true, ViscousOperator::ClearyIsotropic) => Box::new(NeighbourLoop::new((
                continuity,
                (
                    pressure,
                    Some(crate::IsotropicClearyViscosity::new(
                        config,
                        factor,
                        walls_no_slip,
                    )),
                ),
            ))),
        };
        let mut forces = vec![group];
        if config.gravity.norm() > 0.0 {
            forces.push(Box::new(crate::Gravity { g: config.gravity }));
        }
        forces
    }

    fn ensure_work(&mut self) {
        if self.work.ready {
            return;
        }
        self.work.eos = self.config.materials.iter().map(TaitEos5::new).collect();
        self.work.grid = CellGrid::new(&self.config.domain, self.search_reach());
        self.work.ready = true;
    }

    /// Evaluates rates at the initial state and chooses the first step.
    pub fn initialise(
        &mut self,
        forces: &[Box<dyn ForceContributor<D>>],
    ) -> Result<(), FluidError> {
        self.ensure_work();
        self.update_pressure();
        self.prepare();
        self.compute_rates(forces);
        self.choose_dt(forces, &[])
    }

    /// Fluid pressure from eq 5 at the current densities; with a gas
    /// fraction eps on the particles, eq 5 acts on the liquid's own density
    /// rho/(1 - eps), so a gassy particle expands until its liquid is back
    /// at the bath's pressure (eq 10: the bath swells).
    pub fn update_pressure(&mut self) {
        let eos = &self.work.eos;
        let p = &mut self.particles;
        let eps = p
            .scalars
            .get(crate::GAS_FRACTION_FIELD)
            .map(|s| s.values.as_slice());
        p.pressure
            .par_iter_mut()
            .enumerate()
            .zip(p.density.par_iter())
            .zip(p.kind.par_iter().zip(p.material.par_iter()))
            .for_each(|(((a, pr), &rho), (&k, &m))| {
                if k == ParticleKind::Fluid {
                    *pr = eos[m as usize].pressure(crate::liquid_density(rho, eps, a));
                }
            });
    }

    /// First half kick and the drift; leaves the predicted velocity and density in place.
    pub fn kick_drift(&mut self) {
        self.ensure_work();
        let dt = self.dt;
        let half = 0.5 * dt;
        let n = self.particles.len();
        self.work.v_half.resize(n, Vector::<D>::zeros());
        self.work.rho_half.resize(n, 0.0);
        let domain = &self.config.domain;
        let p = &mut self.particles;
        let acc = &self.acceleration;
        let drho = &self.density_rate;
        (
            &mut p.position,
            &mut p.velocity,
            &mut p.density,
            &mut self.work.v_half,
            &mut self.work.rho_half,
        )
            .into_par_iter()
            .zip((&p.kind, &p.wall_velocity, acc, drho))
            .for_each(|((x, v, rho, vh, rh), (&kind, vw, a, d))| match kind {
                ParticleKind::Fluid => {
                    *vh = *v + a * half;
                    *rh = *rho + d * half;
                    *x += *vh * dt;
                    domain.wrap(x);
                    *v = *vh + a * half;
                    *rho = *rh + d * half;
                }
                // Rigid particles are placed by their body's phase.
                ParticleKind::Rigid => {}
                ParticleKind::Boundary => {
                    if vw.norm_squared() > 0.0 {
                        *x += vw * dt;
                        domain.wrap(x);
                    }
                }
            });
        self.guard_walls();
    }

    /// Puts fluid particles that the drift carried into a solid wall back
    /// onto its face, their velocity into it removed (`set_solid_walls`).
    fn guard_walls(&mut self) {
        let walls = &self.work.solid_walls;
        if walls.boxes.is_empty() {
            return;
        }
        let p = &mut self.particles;
        let (moved, deepest) = (&mut p.position, &mut p.velocity, &mut self.work.v_half)
            .into_par_iter()
            .zip(&p.kind)
            .map(|((x, v, vh), &kind)| {
                if kind != ParticleKind::Fluid {
                    return (0, 0.0);
                }
                let before = *x;
                let put_back = walls.push_out(x, |n| {
                    for u in [&mut *v, &mut *vh] {
                        let into = u.dot(n);
                        if into < 0.0 {
                            *u -= n * into;
                        }
                    }
                });
                (u64::from(put_back), (*x - before).norm())
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1)));
        self.guard_moves += moved;
        self.guard_depth = self.guard_depth.max(deepest);
    }

    /// The particles and their half-step velocities (valid between
    /// `kick_drift` and `kick`), for a phase that moves fluid particles.
    pub fn particles_and_half_velocities(&mut self) -> (&mut Particles<D>, &mut [Vector<D>]) {
        let n = self.particles.len();
        self.work.v_half.resize(n, Vector::<D>::zeros());
        (&mut self.particles, &mut self.work.v_half)
    }

    /// Re-sorts when due, rebuilds the neighbour list, applies eq 5 and the walls.
    pub fn prepare(&mut self) {
        self.ensure_work();
        let interval = self.config.resort_interval;
        if interval > 0 && self.step.is_multiple_of(interval) && self.step > 0 {
            self.resort();
        }
        let reach = self.search_reach();
        let cfg = &self.config;
        let x = &self.particles.position;
        let list = &mut self.work.neighbours;
        if list.needs_candidates(&cfg.domain, x, cfg.support()) {
            self.work.grid.bin(x);
            if self.work.without_wall_wall_pairs {
                let kind = &self.particles.kind;
                list.find_candidates_except(&self.work.grid, &cfg.domain, x, reach, |a| {
                    kind[a] == ParticleKind::Boundary
                });
            } else {
                list.find_candidates(&self.work.grid, &cfg.domain, x, reach);
            }
        }
        with_kernel!(cfg.kernel, K => {
            let kernel = Kernel::<K, D>::new(cfg.smoothing_length);
            list.refresh(&cfg.domain, &kernel, x);
        });
        self.update_pressure();
        let states = {
            let ctx = self.context();
            AdamiWalls.update(&ctx, &self.work.eos)
        };
        let cell = self.config.spacing.powi(D as i32);
        AdamiWalls::apply(&mut self.particles, &states, cell);
        self.work.hydrostatic = self.find_hydrostatic_reference();
    }

    /// This step's hydrostatic reference, if the split is on (hydrostatic.rs).
    fn find_hydrostatic_reference(&self) -> Option<crate::HydrostaticReference<D>> {
        let split = self.config.hydrostatic_split?;
        let p = &self.particles;
        let materials = &self.config.materials;
        let lightest = (0..p.len())
            .into_par_iter()
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .map(|a| materials[p.material[a] as usize].density)
            .reduce(|| Real::INFINITY, Real::min);
        let lightest = self.reduction.min(lightest);
        if !lightest.is_finite() {
            return None;
        }
        let cfg = &self.config;
        let self_weight =
            with_kernel!(cfg.kernel, K => Kernel::<K, D>::new(cfg.smoothing_length).w(0.0));
        // The column stands along gravity's non-periodic components only:
        // along a periodic axis (a channel driven by a body force) the
        // pressure is periodic and walls, not a pressure gradient, carry
        // the force.
        let mut column = cfg.gravity;
        for axis in 0..D {
            if cfg.domain.is_periodic(axis) {
                column[axis] = 0.0;
            }
        }
        let local = crate::HydrostaticReference::find(
            &split,
            column,
            p,
            &self.work.neighbours,
            self_weight,
            lightest,
            cfg.smoothing_length,
        );
        // Every rank must use one level: the lowest surface anywhere, or,
        // with none, the highest fluid particle anywhere.
        let (surface, top) = local.map_or((Real::INFINITY, Real::NEG_INFINITY), |r| r.levels());
        let (surface, top) = (self.reduction.min(surface), self.reduction.max(top));
        let reference = local.map(|r| r.with_levels(surface, top));
        if surface.is_finite() {
            return reference;
        }
        // A closed box: take out its uniform pressure too (hydrostatic.rs).
        // Every rank joins the reduction (the decision above is global).
        let lowest = reference.map_or(Real::INFINITY, |r| {
            (0..p.len())
                .into_par_iter()
                .filter(|&a| p.kind[a] == ParticleKind::Fluid)
                .map(|a| p.pressure[a] - r.at(&p.position[a]).0)
                .reduce(|| Real::INFINITY, Real::min)
        });
        let lowest = self.reduction.min(lowest);
        // Negative where the bath weighs less than the column (gas, a hot
        // top): the offset is what keeps p' >= 0 in a closed box, which
        // takes out the whole column whatever the fraction.
        let offset = if lowest.is_finite() { lowest } else { 0.0 };
        reference.map(|r| r.with_offset(offset))
    }

    /// Whether the neighbour list holds the pairs of two wall particles.
    /// Walls that only mirror the fluid (Adami et al.) read their fluid
    /// neighbours alone, and no fluid equation reads a wall-wall pair; a
    /// model that does (conduction inside a wall) needs them. Without them
    /// a tank's walls cost the list a third of its pairs in 2D. The
    /// `Scheme` asks its models; on its own a fluid keeps them.
    pub fn set_wall_wall_pairs(&mut self, keep: bool) {
        if self.work.without_wall_wall_pairs == keep {
            self.work.without_wall_wall_pairs = !keep;
            self.work.neighbours.invalidate();
        }
    }

    /// The fixed solid boxes (a tank's walls, fixed `[[wall]]` blocks) whose
    /// inside no fluid particle may enter: the guard of `kick_drift`. The
    /// walls' particles repel the fluid by their pressure alone (Adami et
    /// al.), and a particle that has crossed into a wall sets the pressure
    /// of the wall particles around it itself, so nothing pushes it back:
    /// with the bubbles' reaction on it a bath leaked through its floor.
    /// The guard puts a particle found inside a box back onto the box's
    /// face and takes away its velocity into the box (a perfectly
    /// inelastic wall; a still bath or the dam break never meets it, its
    /// particles keeping about dx / 2 from the face). Not state: the
    /// assembly sets it on new and resumed runs alike. Moving walls are not
    /// boxes here.
    pub fn set_solid_walls(&mut self, walls: crate::WallBoxes<D>) {
        self.work.solid_walls = walls;
    }

    /// Fluid particles the wall guard has put back in the run so far
    /// (`set_solid_walls`; kept across a checkpoint).
    pub fn wall_guard_moves(&self) -> u64 {
        self.guard_moves
    }

    /// The farthest the wall guard has moved one fluid particle back in
    /// the run so far, m (kept across a checkpoint): a particle resting on
    /// a wall's face is put back by a hair each step, one breaking through
    /// by a fraction of the spacing.
    pub fn wall_guard_depth(&self) -> Real {
        self.guard_depth
    }

    /// How far the neighbour search looks: the support plus the Verlet skin.
    fn search_reach(&self) -> Real {
        self.config.support() * (1.0 + NEIGHBOUR_SKIN)
    }

    /// Builds the neighbour list if it is missing (a state restored from a
    /// checkpoint with the flow off, where `prepare` never runs). Never re-sorts.
    pub fn ensure_neighbours(&mut self) {
        self.ensure_work();
        // Also after an invalidation (`set_wall_wall_pairs`: a model that
        // reads wall-wall pairs joined a run with the flow off).
        let support = self.config.support();
        if self.work.neighbours.particles() == self.particles.len()
            && !self.work.neighbours.needs_candidates(
                &self.config.domain,
                &self.particles.position,
                support,
            )
        {
            return;
        }
        self.work.grid.bin(&self.particles.position);
        let cfg = &self.config;
        with_kernel!(cfg.kernel, K => {
            let kernel = Kernel::<K, D>::new(cfg.smoothing_length);
            self.work.neighbours.build(&self.work.grid, &cfg.domain, &kernel, &self.particles.position);
        });
    }

    /// Sorts storage by cell so neighbours sit close in memory.
    fn resort(&mut self) {
        self.work.grid.bin(&self.particles.position);
        let order = self.work.grid.sorted_order().to_vec();
        self.particles.permute(&order);
        self.work.order_epoch += 1;
        self.work.neighbours.invalidate();
        permute_vec(&mut self.acceleration, &order);
        permute_vec(&mut self.density_rate, &order);
        if self.work.v_half.len() == order.len() {
            permute_vec(&mut self.work.v_half, &order);
            permute_vec(&mut self.work.rho_half, &order);
        }
    }

    /// The read-only view force contributors see.
    pub fn context(&self) -> StepContext<'_, D> {
        StepContext {
            particles: &self.particles,
            neighbours: &self.work.neighbours,
            config: &self.config,
            time: self.time,
            dt: self.dt,
            reduction: self.reduction.as_ref(),
            hydrostatic: self.work.hydrostatic,
            order_epoch: self.work.order_epoch,
        }
    }

    /// Combines this system's global quantities with `r` from now on.
    pub fn set_reduction(&mut self, r: std::sync::Arc<dyn Reduction>) {
        self.reduction = r;
    }

    /// The reduction global quantities pass through.
    pub fn reduction(&self) -> &dyn Reduction {
        self.reduction.as_ref()
    }

    /// Density rate (eq 3) and accelerations (every contributor, summed in
    /// order). Continuity runs on its own only when no force's neighbour
    /// loop includes it (a hand-made force list).
    pub fn compute_rates(&mut self, forces: &[Box<dyn ForceContributor<D>>]) {
        let n = self.particles.len();
        let mut acc = std::mem::take(&mut self.acceleration);
        let mut drho = std::mem::take(&mut self.density_rate);
        acc.clear();
        acc.resize(n, Vector::<D>::zeros());
        drho.clear();
        drho.resize(n, 0.0);
        {
            let ctx = self.context();
            if !forces.iter().any(|f| f.writes_density_rate()) {
                ContinuityEq3 {
                    diffusion: self.config.density_diffusion,
                }
                .density_rate(&ctx, &mut drho);
            }
            for f in forces {
                f.add_rates(&ctx, &mut acc, &mut drho);
            }
        }
        self.acceleration = acc;
        self.density_rate = drho;
    }

    /// Adds an acceleration buffer (e.g. from a discrete phase) to the rates.
    pub fn add_acceleration(&mut self, extra: &[Vector<D>]) {
        self.acceleration
            .par_iter_mut()
            .zip(extra.par_iter())
            .for_each(|(a, e)| *a += e);
    }

    /// Moves fluid particles by the shifting displacement, if enabled. Uses
    /// the neighbour list of this step's evaluation (the positions are the same).
    pub fn shift(&mut self) {
        let Some(shifting) = self.config.shifting else {
            return;
        };
        let self_weight = with_kernel!(self.config.kernel, K => Kernel::<K, D>::new(self.config.smoothing_length).w(0.0));
        let shifts = shifting.displacements(&self.context(), self_weight);
        let domain = &self.config.domain;
        self.particles
            .position
            .par_iter_mut()
            .zip(shifts.par_iter())
            .for_each(|(x, s)| {
                *x += s;
                domain.wrap(x);
            });
    }

    /// Implicit updates of stiff forces (after the kick); returns how many
    /// particles were updated and the explicit limit they would have set, s.
    pub fn stiff_updates(
        &mut self,
        forces: &[Box<dyn ForceContributor<D>>],
    ) -> (usize, Option<Real>) {
        let mut count = 0;
        let mut limit: Option<Real> = None;
        for f in forces {
            let update = f.stiff_update(&self.context());
            count += update.velocities.len();
            if let Some(l) = update.explicit_limit {
                limit = Some(limit.map_or(l, |x: Real| x.min(l)));
            }
            for (a, v) in update.velocities {
                self.particles.velocity[a] = v;
            }
        }
        self.stiff_particles = count;
        if let Some(l) = limit {
            self.explicit_viscous_steps += self.dt / l;
        }
        (count, limit)
    }

    /// Second half kick.
    pub fn kick(&mut self) {
        let half = 0.5 * self.dt;
        let p = &mut self.particles;
        (&mut p.velocity, &mut p.density)
            .into_par_iter()
            .zip((&p.kind, &self.work.v_half, &self.work.rho_half))
            .zip((&self.acceleration, &self.density_rate))
            .for_each(|(((v, rho), (&kind, vh, rh)), (a, d))| {
                if kind == ParticleKind::Fluid {
                    *v = vh + a * half;
                    *rho = rh + d * half;
                }
            });
        self.update_pressure();
    }

    /// Advances the clock, checks the state and chooses the next step.
    /// `extra` carries other models' step limits (name, s).
    pub fn finish_step(
        &mut self,
        forces: &[Box<dyn ForceContributor<D>>],
        extra: &[(String, Real)],
    ) -> Result<(), FluidError> {
        self.time += self.dt;
        self.step += 1;
        self.check_state()?;
        self.choose_dt(forces, extra)
    }

    /// Chooses the next step from the flow's limits and `extra` (other models'), s.
    pub fn choose_step(
        &mut self,
        forces: &[Box<dyn ForceContributor<D>>],
        extra: &[(String, Real)],
    ) -> Result<(), FluidError> {
        self.choose_dt(forces, extra)
    }

    fn choose_dt(
        &mut self,
        forces: &[Box<dyn ForceContributor<D>>],
        extra: &[(String, Real)],
    ) -> Result<(), FluidError> {
        let p = &self.particles;
        let (v_max, a_max) = (0..p.len())
            .into_par_iter()
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .map(|a| (p.velocity[a].norm(), self.acceleration[a].norm()))
            .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)));
        let (v_max, a_max) = (self.reduction.max(v_max), self.reduction.max(a_max));
        // Only the materials of fluid particles: a wall material's (a steel
        // tank's) own sound speed does not set the fluid's step.
        let c_max = self
            .context()
            .fluid_materials()
            .map(|m| m.sound_speed)
            .fold(0.0, Real::max);
        let h = self.config.smoothing_length;
        let lim = &self.config.limits;
        let mut candidates = vec![(Limiter::Ceiling, lim.dt_max)];
        if self.config.flow {
            candidates.push((Limiter::Acoustic, lim.cfl * h / (c_max + v_max)));
        }
        if a_max > 0.0 && self.config.flow {
            candidates.push((Limiter::Force, lim.force_number * (h / a_max).sqrt()));
        }
        if self.config.flow {
            let ctx = self.context();
            for f in forces {
                for (name, dt) in f.step_limits(&ctx) {
                    let dt = self.reduction.min(dt);
                    candidates.push((Limiter::Other(name.to_owned()), dt));
                }
            }
        }
        for (name, dt) in extra {
            candidates.push((Limiter::Other(name.clone()), *dt));
        }
        let (limiter, dt) = timestep::choose(candidates);
        if dt.is_infinite() {
            return Err(FluidError::Setup(
                "no limit sets the time step: with the flow off, give `time.dt_max`".into(),
            ));
        }
        // NaN compares false: a NaN step also stops the run here.
        if dt.is_nan() || dt < lim.dt_min {
            return Err(FluidError::TimeStepBelowFloor {
                dt,
                floor: lim.dt_min,
                limiter: match &limiter {
                    Limiter::Acoustic => "the acoustic (CFL) limit".to_owned(),
                    Limiter::Force => "the force limit".to_owned(),
                    Limiter::Ceiling => "the ceiling".to_owned(),
                    Limiter::Other(name) => format!("the `{name}` model's own limit"),
                },
                time: self.time,
                step: self.step,
            });
        }
        self.dt = dt;
        self.limiter = limiter;
        Ok(())
    }

    /// Stops on NaN, escaped particles or a density blow-up.
    fn check_state(&self) -> Result<(), FluidError> {
        let p = &self.particles;
        let cfg = &self.config;
        let eps = p.scalar(crate::GAS_FRACTION_FIELD);
        // One pass over the particles: the flow's state of fluid particles,
        // and every model field of fluid and pellet particles.
        let fields_bad = |a: usize| p.scalars.iter().any(|f| !f.values[a].is_finite());
        let bad = (0..p.len()).into_par_iter().find_first(|&a| {
            match p.kind[a] {
                ParticleKind::Boundary => return false,
                ParticleKind::Rigid => return fields_bad(a),
                ParticleKind::Fluid if !p.pressure[a].is_finite() || fields_bad(a) => {
                    return true;
                }
                ParticleKind::Fluid => {}
            }
            let x = &p.position[a];
            let m = &cfg.materials[p.material[a] as usize];
            let finite = x.iter().all(|c| c.is_finite())
                && p.velocity[a].iter().all(|c| c.is_finite())
                && p.density[a].is_finite();
            let deviation = crate::liquid_density(p.density[a], eps, a) / m.density - 1.0;
            // Under a cavitation floor an expanded particle (a splash) is at
            // the floor pressure, not a failing compressible model.
            let expanded_ok = m.cavitation_pressure.is_some() && deviation < 0.0;
            !finite
                || !cfg.domain.contains(x)
                || (deviation.abs() > cfg.max_density_deviation && !expanded_ok)
        });
        let Some(a) = bad else {
            return Ok(());
        };
        if let Some(e) = self.non_finite_field(a) {
            return Err(e);
        }
        let (id, time, step) = (p.id[a], self.time, self.step);
        let x = &p.position[a];
        if !x.iter().all(|c| c.is_finite()) {
            return Err(FluidError::NonFinite {
                id,
                field: "position".into(),
                time,
                step,
            });
        }
        if !p.velocity[a].iter().all(|c| c.is_finite()) {
            return Err(FluidError::NonFinite {
                id,
                field: "velocity".into(),
                time,
                step,
            });
        }
        if !p.density[a].is_finite() {
            return Err(FluidError::NonFinite {
                id,
                field: "density".into(),
                time,
                step,
            });
        }
        if !cfg.domain.contains(x) {
            return Err(FluidError::LeftDomain {
                id,
                position: format!("{:?}", x.as_slice()),
                time,
                step,
            });
        }
        let rho0 = cfg.materials[p.material[a] as usize].density;
        let cfl = cfg.limits.cfl;
        let advice = if cfl > crate::timestep::STABLE_CFL {
            format!(
                "`time.cfl` = {cfl} is past its measured stable limit {}: lower it",
                crate::timestep::STABLE_CFL
            )
        } else {
            "raise the sound speed or lower the time-step number".to_owned()
        };
        Err(FluidError::DensityBlowUp {
            id,
            deviation: 100.0 * (crate::liquid_density(p.density[a], eps, a) / rho0 - 1.0).abs(),
            time,
            step,
            advice,
        })
    }

    /// The diagnosis for particle `a` if its pressure (fluid) or a model
    /// field (fluid or pellet) is not finite. Walls may hold NaN by design:
    /// an insulated wall's undefined temperature.
    fn non_finite_field(&self, a: usize) -> Option<FluidError> {
        let p = &self.particles;
        let field = if p.kind[a] == ParticleKind::Fluid && !p.pressure[a].is_finite() {
            "pressure".to_owned()
        } else {
            p.scalars
                .iter()
                .find(|f| !f.values[a].is_finite())?
                .name()
                .to_owned()
        };
        Some(FluidError::NonFinite {
            id: p.id[a],
            field,
            time: self.time,
            step: self.step,
        })
    }

    /// The neighbour list of the last evaluation.
    pub fn neighbours(&self) -> &NeighbourList {
        &self.work.neighbours
    }

    /// Reference densities per material, kg/m^3.
    pub fn reference_densities(&self) -> Vec<Real> {
        self.config.materials.iter().map(|m| m.density).collect()
    }

    /// Global measures of the fluid now (energy, mass, momentum, ...).
    pub fn diagnostics(&self) -> crate::Diagnostics<D> {
        crate::Diagnostics::measure(
            &self.particles,
            &self.reference_densities(),
            self.reduction.as_ref(),
        )
    }

    /// Heap bytes of state and scratch (for memory reports).
    pub fn heap_bytes(&self) -> usize {
        let v = std::mem::size_of::<Vector<D>>();
        self.particles.heap_bytes()
            + self.acceleration.capacity() * v
            + self.density_rate.capacity() * 8
            + self.work.neighbours.heap_bytes()
            + self.work.v_half.capacity() * v
            + self.work.rho_half.capacity() * 8
    }

    /// The domain the fluid lives in.
    pub fn domain(&self) -> &Domain<D> {
        &self.config.domain
    }
}
