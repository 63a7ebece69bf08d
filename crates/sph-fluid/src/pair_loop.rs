//! Neighbour-loop groups: pair terms that walk the same neighbour list in
//! one pass (the equation groups of PySPH).
//!
//! Continuity (eq 3), the pressure gradient and the viscous term (eq 4) each
//! sum over particle a's neighbours. Walked one after the other they load
//! every pair's index, both positions and r_ab three times; fused, once.
//! A `PairTerm` is one such sum split into four parts (what it reads of a
//! neighbour b, of particle a, what it adds for each pair, what it writes
//! at the end), so that a group of terms, a tuple, runs them side by side
//! inside one loop.
//! The group is statically dispatched (each term inlines into the loop);
//! only the list of groups a scheme runs is dynamic (`NeighbourLoop` is a
//! `ForceContributor`).
//!
//! Each term keeps its own accumulator and writes in the group's order, so
//! a fused group gives the same bits as its terms run one by one.
//!
//! What a pair reads of its neighbour b is gathered once per step into one
//! record per particle (`NeighbourState` and each term's own
//! `PairTerm::Neighbour`), so a pair loads one contiguous record instead of
//! a dozen arrays, each with its own bounds check. Counted by cachegrind on
//! the 2D dam break's first 120 steps, the fused loop fell from ~300 to ~215
//! instructions a pair, with the same bits (docs/performance.md).

use crate::{
    ActsOn, ForceContributor, ParticleKind, Real, Role, StepContext, StiffUpdate, Vector, role,
};
use rayon::prelude::*;

/// What every term may read of a neighbour b: its entry of the step's
/// neighbour table.
#[derive(Clone, Copy, Debug)]
pub struct NeighbourState<const D: usize> {
    /// r_b, m.
    pub position: Vector<D>,
    /// v_b (a wall's: the Adami extrapolation), m/s.
    pub velocity: Vector<D>,
    /// m_b, kg (per unit depth in 2D).
    pub mass: Real,
    /// rho_b, kg/m^3.
    pub density: Real,
    /// Its material.
    pub material: u16,
    /// What it is.
    pub kind: ParticleKind,
}

impl<const D: usize> NeighbourState<D> {
    /// Particle b's state.
    #[inline(always)]
    pub fn of(p: &crate::Particles<D>, b: usize) -> Self {
        Self {
            position: p.position[b],
            velocity: p.velocity[b],
            mass: p.mass[b],
            density: p.density[b],
            material: p.material[b],
            kind: p.kind[b],
        }
    }
}

/// One pair (a, b) of particle a's neighbour list, as every term sees it.
#[derive(Clone, Copy, Debug)]
pub struct Pair<'n, const D: usize> {
    /// The neighbour b.
    pub b: usize,
    /// r_ab = r_a - r_b (minimum image), m.
    pub r: Vector<D>,
    /// F(|r_ab|) with grad_a W_ab = r_ab F, 1/m^(D+2).
    pub grad_factor: Real,
    /// b's state.
    pub state: &'n NeighbourState<D>,
}

/// Where a term writes particle a's rates.
pub struct ParticleRates<'o, const D: usize> {
    /// dv_a/dt, m/s^2 (the group adds to it).
    pub acceleration: &'o mut Vector<D>,
    /// d(rho_a)/dt, kg/(m^3 s).
    pub density_rate: &'o mut Real,
}

/// One sum over particle a's neighbours, in four parts, so that terms
/// walking the same list share one loop (module documentation).
pub trait PairTerm<const D: usize>: Send + Sync {
    /// What the term computes once per step before the loop (a threshold,
    /// the materials' EOS), borrowing from the step's context; what it
    /// reads of each neighbour belongs in `Neighbour`.
    type Setup<'c>: Sync;
    /// The term's state for one particle a: what it read of a, and its sums.
    type Local;
    /// What the term reads of a neighbour b beyond its `NeighbourState`,
    /// computed once per particle per step (`neighbour`).
    type Neighbour: Copy + Default + Send + Sync;
    /// The names of the terms, in order (`run.json`'s model list).
    fn names(&self) -> Vec<&'static str>;
    /// Which particles the term acts on (the union, for a group).
    fn acts_on(&self) -> ActsOn;
    /// The step's set-up.
    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c>;
    /// Particle b's entry of the term's neighbour table.
    fn neighbour(&self, ctx: &StepContext<D>, setup: &Self::Setup<'_>, b: usize)
    -> Self::Neighbour;
    /// Particle a's state, or `None` when the term does not act on a. The
    /// loop calls it only for the particles its group acts on (`role` of
    /// the group's `acts_on`), and hands a rigid-body particle only its
    /// fluid neighbours (`Role::Body`). A term that acts on fewer particles
    /// than its group (continuity, fluid only, beside pressure) still
    /// refuses the others here.
    fn begin(&self, ctx: &StepContext<D>, setup: &Self::Setup<'_>, a: usize)
    -> Option<Self::Local>;
    /// Adds pair (a, b)'s share; `nb` is b's entry of the neighbour table.
    fn pair(
        &self,
        ctx: &StepContext<D>,
        setup: &Self::Setup<'_>,
        a: usize,
        local: &mut Self::Local,
        pair: &Pair<D>,
        nb: &Self::Neighbour,
    );
    /// Writes a's result.
    fn end(
        &self,
        ctx: &StepContext<D>,
        setup: &Self::Setup<'_>,
        a: usize,
        local: Self::Local,
        out: &mut ParticleRates<D>,
    );
    /// True when the term computes the density rate (continuity).
    fn writes_density_rate(&self) -> bool {
        false
    }
    /// The step limits of the terms, (name, s).
    fn step_limits(&self, _ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        Vec::new()
    }
    /// A stiff term's implicit update (`ForceContributor::stiff_update`).
    fn stiff_update(&self, _ctx: &StepContext<D>) -> StiffUpdate<D> {
        StiffUpdate::default()
    }
}

/// Runs `term` over every particle: adds to `acc` and writes the density
/// rate where the term computes one. Either buffer may be empty (one per
/// particle otherwise): a term that writes only the density rate needs no
/// accelerations, a force group without continuity no density rate.
pub fn run_pair_term<const D: usize, T: PairTerm<D>>(
    term: &T,
    ctx: &StepContext<D>,
    acc: &mut [Vector<D>],
    density_rate: &mut [Real],
) {
    let setup = term.setup(ctx);
    let nl = ctx.neighbours;
    let p = ctx.particles;
    let n = p.len();
    let domain = &ctx.config.domain;
    let table: Vec<(NeighbourState<D>, T::Neighbour)> = (0..n)
        .into_par_iter()
        .map(|b| (NeighbourState::of(p, b), term.neighbour(ctx, &setup, b)))
        .collect();
    let acts_on = term.acts_on();
    let one = |a: usize, acceleration: &mut Vector<D>, density_rate: &mut Real| {
        // The one rule of which particles a force acts on (`seams::role`),
        // applied here for every term of the group.
        let Some(role) = role(acts_on, p.kind[a]) else {
            return;
        };
        let Some(mut local) = term.begin(ctx, &setup, a) else {
            return;
        };
        let pairs = nl.of(a);
        let xa = p.position[a];
        let mut visit = |b: usize, grad_factor: Real| {
            let (state, nb) = &table[b];
            let pair = Pair {
                b,
                r: domain.displacement(&xa, &state.position),
                grad_factor,
                state,
            };
            term.pair(ctx, &setup, a, &mut local, &pair, nb);
        };
        let neighbours = pairs.index.iter().zip(pairs.grad_factor);
        match role {
            Role::Fluid => neighbours.for_each(|(&b, &f)| visit(b as usize, f)),
            // A body sums over its fluid neighbours only: the reaction of
            // the fluid on it; solid-solid pairs belong to the contact model.
            Role::Body => neighbours
                .filter(|&(&b, _)| !table[b as usize].0.kind.is_solid())
                .for_each(|(&b, &f)| visit(b as usize, f)),
        }
        let mut out = ParticleRates {
            acceleration,
            density_rate,
        };
        term.end(ctx, &setup, a, local, &mut out);
    };
    match (acc.len() == n, density_rate.len() == n) {
        (true, true) => acc
            .par_iter_mut()
            .zip(density_rate.par_iter_mut())
            .enumerate()
            .for_each(|(a, (acc_a, rho_a))| one(a, acc_a, rho_a)),
        (true, false) => {
            assert!(
                !term.writes_density_rate(),
                "a continuity term needs a density-rate buffer"
            );
            acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
                let mut unused = 0.0;
                one(a, acc_a, &mut unused);
            });
        }
        (false, true) => density_rate
            .par_iter_mut()
            .enumerate()
            .for_each(|(a, rho_a)| {
                let mut unused = Vector::<D>::zeros();
                one(a, &mut unused, rho_a);
            }),
        (false, false) => panic!("run_pair_term: neither buffer has one entry per particle"),
    }
}

/// A group of pair terms as one force: one walk of the neighbour list per
/// step for all of them (`FluidSystem::standard_forces` builds continuity,
/// pressure and viscosity as one).
pub struct NeighbourLoop<T> {
    /// The group's terms (a tuple, run in its order).
    pub terms: T,
}

impl<T> NeighbourLoop<T> {
    /// The group of `terms`.
    pub fn new(terms: T) -> Self {
        Self { terms }
    }
}

impl<const D: usize, T: PairTerm<D> + 'static> ForceContributor<D> for NeighbourLoop<T> {
    fn name(&self) -> &'static str {
        "neighbour loop"
    }

    fn members(&self) -> Vec<&'static str> {
        self.terms.names()
    }

    fn acts_on(&self) -> ActsOn {
        self.terms.acts_on()
    }

    /// The accelerations alone: a group with continuity computes its
    /// density rate into a scratch buffer and drops it (`add_rates` keeps it).
    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let mut density_rate = if self.terms.writes_density_rate() {
            vec![0.0; acc.len()]
        } else {
            Vec::new()
        };
        run_pair_term(&self.terms, ctx, acc, &mut density_rate);
    }

    fn writes_density_rate(&self) -> bool {
        self.terms.writes_density_rate()
    }

    /// The fluid's pair terms read wall particles only as neighbours of
    /// fluid or body particles.
    fn reads_wall_wall_pairs(&self, _: &crate::Particles<D>) -> bool {
        false
    }

    fn add_rates(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>], density_rate: &mut [Real]) {
        run_pair_term(&self.terms, ctx, acc, density_rate);
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        self.terms.step_limits(ctx)
    }

    fn stiff_update(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        self.terms.stiff_update(ctx)
    }
}

/// The union of what two terms act on.
fn union(a: ActsOn, b: ActsOn) -> ActsOn {
    if a == ActsOn::FluidAndBodies || b == ActsOn::FluidAndBodies {
        ActsOn::FluidAndBodies
    } else {
        ActsOn::Fluid
    }
}

/// Two terms in one loop, the first's result written first.
impl<const D: usize, A: PairTerm<D>, B: PairTerm<D>> PairTerm<D> for (A, B) {
    type Setup<'c> = (A::Setup<'c>, B::Setup<'c>);
    type Local = (Option<A::Local>, Option<B::Local>);
    type Neighbour = (A::Neighbour, B::Neighbour);

    fn names(&self) -> Vec<&'static str> {
        let mut n = self.0.names();
        n.extend(self.1.names());
        n
    }

    fn acts_on(&self) -> ActsOn {
        union(self.0.acts_on(), self.1.acts_on())
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        (self.0.setup(ctx), self.1.setup(ctx))
    }

    #[inline(always)]
    fn neighbour(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Self::Neighbour {
        (
            self.0.neighbour(ctx, &s.0, b),
            self.1.neighbour(ctx, &s.1, b),
        )
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        let local = (self.0.begin(ctx, &s.0, a), self.1.begin(ctx, &s.1, a));
        (local.0.is_some() || local.1.is_some()).then_some(local)
    }

    #[inline(always)]
    fn pair(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        a: usize,
        local: &mut Self::Local,
        pair: &Pair<D>,
        nb: &Self::Neighbour,
    ) {
        if let Some(l) = &mut local.0 {
            self.0.pair(ctx, &s.0, a, l, pair, &nb.0);
        }
        if let Some(l) = &mut local.1 {
            self.1.pair(ctx, &s.1, a, l, pair, &nb.1);
        }
    }

    #[inline(always)]
    fn end(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        a: usize,
        local: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        if let Some(l) = local.0 {
            self.0.end(ctx, &s.0, a, l, out);
        }
        if let Some(l) = local.1 {
            self.1.end(ctx, &s.1, a, l, out);
        }
    }

    fn writes_density_rate(&self) -> bool {
        self.0.writes_density_rate() || self.1.writes_density_rate()
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        let mut l = self.0.step_limits(ctx);
        l.extend(self.1.step_limits(ctx));
        l
    }

    fn stiff_update(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        let mut u = self.0.stiff_update(ctx);
        let v = self.1.stiff_update(ctx);
        u.velocities.extend(v.velocities);
        u.explicit_limit = match (u.explicit_limit, v.explicit_limit) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        u
    }
}

/// A term that a scene may leave out (a fluid without viscosity): `None`
/// acts on no particle and costs one branch per particle.
impl<const D: usize, T: PairTerm<D>> PairTerm<D> for Option<T> {
    type Setup<'c> = Option<T::Setup<'c>>;
    type Local = T::Local;
    type Neighbour = T::Neighbour;

    fn names(&self) -> Vec<&'static str> {
        self.as_ref().map_or_else(Vec::new, |t| t.names())
    }

    fn acts_on(&self) -> ActsOn {
        self.as_ref().map_or(ActsOn::Fluid, |t| t.acts_on())
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        self.as_ref().map(|t| t.setup(ctx))
    }

    #[inline(always)]
    fn neighbour(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Self::Neighbour {
        match (self, s) {
            (Some(t), Some(s)) => t.neighbour(ctx, s, b),
            _ => T::Neighbour::default(),
        }
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        match (self, s) {
            (Some(t), Some(s)) => t.begin(ctx, s, a),
            _ => None,
        }
    }

    #[inline(always)]
    fn pair(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        a: usize,
        local: &mut Self::Local,
        pair: &Pair<D>,
        nb: &Self::Neighbour,
    ) {
        if let (Some(t), Some(s)) = (self, s) {
            t.pair(ctx, s, a, local, pair, nb);
        }
    }

    #[inline(always)]
    fn end(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        a: usize,
        local: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        if let (Some(t), Some(s)) = (self, s) {
            t.end(ctx, s, a, local, out);
        }
    }

    fn writes_density_rate(&self) -> bool {
        self.as_ref().is_some_and(|t| t.writes_density_rate())
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        self.as_ref().map_or_else(Vec::new, |t| t.step_limits(ctx))
    }

    fn stiff_update(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        self.as_ref()
            .map_or_else(StiffUpdate::default, |t| t.stiff_update(ctx))
    }
}

/// Implements `ForceContributor` for a single pair term through its own
/// loop (a force used on its own, outside a group).
#[macro_export]
macro_rules! pair_term_force {
    ($ty:ty) => {
        impl<const D: usize> $crate::ForceContributor<D> for $ty {
            fn name(&self) -> &'static str {
                $crate::pair_loop::PairTerm::<D>::names(self)[0]
            }
            fn acts_on(&self) -> $crate::ActsOn {
                $crate::pair_loop::PairTerm::<D>::acts_on(self)
            }
            fn reads_wall_wall_pairs(&self, _: &$crate::Particles<D>) -> bool {
                false
            }
            fn add_accelerations(
                &self,
                ctx: &$crate::StepContext<D>,
                acc: &mut [$crate::Vector<D>],
            ) {
                $crate::pair_loop::run_pair_term(self, ctx, acc, &mut []);
            }
            fn step_limits(
                &self,
                ctx: &$crate::StepContext<D>,
            ) -> Vec<(&'static str, $crate::Real)> {
                $crate::pair_loop::PairTerm::<D>::step_limits(self, ctx)
            }
            fn stiff_update(&self, ctx: &$crate::StepContext<D>) -> $crate::StiffUpdate<D> {
                $crate::pair_loop::PairTerm::<D>::stiff_update(self, ctx)
            }
        }
    };
}
