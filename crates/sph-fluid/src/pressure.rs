//! Pressure part of the momentum equation, paper eq 4:
//! dv_a/dt = - sum_b m_b (P_a / rho_a^2 + P_b / rho_b^2) grad_a W_ab.
//! The symmetric form conserves linear momentum pairwise.
//!
//! Acts on fluid and bodies (`ActsOn::FluidAndBodies`): a rigid-body
//! particle gets the same sum over its fluid neighbours only, the reaction
//! of the force it exerts (buoyancy and form drag; `seams::role`).
//!
//! Walls never pull: the wall's pressure is clamped at >= 0 (`AdamiWalls`),
//! and in a fluid-wall pair so is the fluid's. A fluid particle under
//! tension (a drop left on a pellet above the surface, rho < rho0) would
//! otherwise be sucked into the wall: measured, it sinks to 0.45 dx of the
//! pellet's particles and the run stops on its density.
//!
//! With `physics.hydrostatic_split` the pair term acts on p - p_ref and the
//! reference's gradient is added analytically (hydrostatic.rs).

use crate::pair_loop::{Pair, PairTerm, ParticleRates};
use crate::{ActsOn, Real, Role, StepContext, Vector, role};

/// The pressure gradient of eq 4, in its symmetric form.
#[derive(Clone, Copy, Debug, Default)]
pub struct PressureGradientEq4;

crate::pair_term_force!(PressureGradientEq4);

/// Particle a's part of the pressure sum.
pub struct PressureLocal<const D: usize> {
    rigid: bool,
    /// (p_a - p_ref,a) / rho_a^2, Pa m^6/kg^2.
    pa: Real,
    /// The same with p_a clamped at 0 (a pair with a solid).
    pa_clamped: Real,
    /// -grad p_ref at a, Pa/m.
    grad_ref: Vector<D>,
    sum: Vector<D>,
}

impl<const D: usize> PairTerm<D> for PressureGradientEq4 {
    type Setup<'c> = ();
    type Local = PressureLocal<D>;
    /// (p_b - p_ref,b) / rho_b^2, Pa m^6/kg^2: once per particle, not once
    /// per pair.
    type Neighbour = Real;

    fn names(&self) -> Vec<&'static str> {
        vec!["pressure"]
    }

    fn acts_on(&self) -> ActsOn {
        ActsOn::FluidAndBodies
    }

    fn setup<'c>(&self, _: &StepContext<'c, D>) -> Self::Setup<'c> {}

    #[inline(always)]
    fn neighbour(&self, ctx: &StepContext<D>, _: &(), b: usize) -> Real {
        // p' = p - p_ref and -grad p_ref / rho_a (hydrostatic.rs); without
        // the split p_ref = 0 and this is eq 4 as printed.
        let p = ctx.particles;
        let ref_b = ctx.hydrostatic.map_or(0.0, |r| r.at(&p.position[b]).0);
        (p.pressure[b] - ref_b) / (p.density[b] * p.density[b])
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, _: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        let p = ctx.particles;
        let role = role(PairTerm::<D>::acts_on(self), p.kind[a])?;
        let rigid = role == Role::Body;
        let (ref_a, grad_ref) = match &ctx.hydrostatic {
            Some(r) => r.at(&p.position[a]),
            None => (0.0, Vector::<D>::zeros()),
        };
        let inv_a = 1.0 / (p.density[a] * p.density[a]);
        Some(PressureLocal {
            rigid,
            pa: (p.pressure[a] - ref_a) * inv_a,
            pa_clamped: (p.pressure[a].max(0.0) - ref_a) * inv_a,
            grad_ref,
            sum: Vector::<D>::zeros(),
        })
    }

    #[inline(always)]
    fn pair(
        &self,
        ctx: &StepContext<D>,
        _: &(),
        _: usize,
        l: &mut Self::Local,
        pair: &Pair<D>,
        reduced_b: &Real,
    ) {
        let p = ctx.particles;
        let b = pair.b;
        // A body's solid neighbours never reach here (`Role::Body`: the
        // loop leaves them out).
        let b_solid = pair.state.kind.is_solid();
        // A fluid-solid pair has no tension (see the module comment): the
        // clamp is on the absolute pressure.
        let pa = if b_solid { l.pa_clamped } else { l.pa };
        let pb = if l.rigid {
            // The fluid's tension is clamped here (the module comment): the
            // rare case pays its own division.
            let ref_b = ctx.hydrostatic.map_or(0.0, |r| r.at(&p.position[b]).0);
            (p.pressure[b].max(0.0) - ref_b) / (p.density[b] * p.density[b])
        } else {
            *reduced_b
        };
        l.sum += pair.r * (pair.state.mass * (pa + pb) * pair.grad_factor);
    }

    #[inline(always)]
    fn end(
        &self,
        ctx: &StepContext<D>,
        _: &Self::Setup<'_>,
        a: usize,
        l: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        *out.acceleration -= l.sum + l.grad_ref / ctx.particles.density[a];
    }
}
