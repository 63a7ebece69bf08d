//! Morris, Fox & Zhu (1997) viscous term, an alternative to Cleary's eq 4:
//! dv_a/dt += xi_M sum_b m_b (mu_a + mu_b) / (rho_a rho_b)
//!            (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) v_ab.
//! It approximates nu lap(v) alone, with no grad(div v) part, so on a square
//! or cubic lattice its discrete Laplacian is isotropic (the moment
//! sum s_x^2 F is the same on every axis). Cleary's form needs the fourth
//! moments sum s_x^4 F / s^2 = 3 sum s_x^2 s_y^2 F / s^2, which the lattice
//! misses by 21 % at h = 1.3 dx (3 % at 2 dx): it diffuses stretching flows
//! (Taylor-Green) faster than shear. The pair force is along v_ab, so linear
//! momentum is conserved pairwise; angular momentum only approximately.
//! It has no implicit treatment of stiff (solidifying) particles yet: use
//! Cleary's operator for freezing scenes.

use crate::pair_loop::{Pair, PairTerm, ParticleRates};
use crate::viscosity::{ViscousLocal, ViscousSetup};
use crate::{ActsOn, Real, Role, StepContext, role};
use sph_kernels::KernelShape;

/// The viscous term of Morris, Fox & Zhu (1997).
#[derive(Clone, Copy, Debug)]
pub struct MorrisViscosity {
    /// Lattice calibration xi_M (1 in the continuum).
    pub factor: Real,
    /// Include wall particles (no-slip walls); false gives free-slip walls.
    pub walls_no_slip: bool,
}

crate::pair_term_force!(MorrisViscosity);

impl<const D: usize> PairTerm<D> for MorrisViscosity {
    type Setup<'c> = ViscousSetup<'c>;
    type Local = ViscousLocal<D>;
    /// mu_b, Pa s.
    type Neighbour = Real;

    fn names(&self) -> Vec<&'static str> {
        vec!["viscosity"]
    }

    fn acts_on(&self) -> ActsOn {
        crate::viscosity::viscous_acts_on(self.walls_no_slip)
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        ViscousSetup {
            mu: ctx.viscosities(),
            eta2: ctx.config.eta2(),
            stiff_nu: Real::INFINITY,
        }
    }

    #[inline(always)]
    fn neighbour(&self, _: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Real {
        s.mu.of_neighbour(b)
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        let role = role(PairTerm::<D>::acts_on(self), ctx.particles.kind[a])?;
        Some(ViscousLocal::of(ctx, a, role == Role::Body, s.mu.get(a)))
    }

    #[inline(always)]
    fn pair(
        &self,
        _: &StepContext<D>,
        s: &Self::Setup<'_>,
        _: usize,
        l: &mut Self::Local,
        pair: &Pair<D>,
        mu_b: &Real,
    ) {
        let nb = pair.state;
        // Walls and rigid particles take the fluid's viscosity.
        let Some((mu_a, mu_b)) =
            crate::viscosity::pair_mu(l.mu, *mu_b, nb.kind.is_solid(), self.walls_no_slip, l.rigid)
        else {
            return;
        };
        let r2 = pair.r.norm_squared();
        let f = nb.mass * (mu_a + mu_b) * r2 * pair.grad_factor
            / (l.density * nb.density * (r2 + s.eta2));
        l.sum += (l.velocity - nb.velocity) * f;
    }

    #[inline(always)]
    fn end(
        &self,
        _: &StepContext<D>,
        _: &Self::Setup<'_>,
        _: usize,
        l: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        *out.acceleration += l.sum * self.factor;
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        let nu = ctx
            .fluid_materials()
            .map(|m| m.kinematic_viscosity())
            .fold(0.0, Real::max);
        let h = ctx.h();
        (nu > 0.0)
            .then(|| {
                (
                    "viscosity",
                    ctx.config.limits.viscous_number * h * h / (nu * self.factor),
                )
            })
            .into_iter()
            .collect()
    }
}

/// xi_M making the Morris operator exact for u_x(y) on the initial lattice:
/// a_x = xi_M nu u'' sum_b V_b s_y^2 F s^2 / (s^2 + eta^2) (dx = 1 units), so
/// xi_M = -1 / that sum (the continuum sum is -1).
pub fn lattice_morris_factor<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    let eta2 = 0.01 * h_over_dx * h_over_dx;
    -1.0 / sph_kernels::lattice_sum::<K, D>(h_over_dx, |s, f| {
        let r2 = s.norm_squared();
        s[1] * s[1] * f * r2 / (r2 + eta2)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::CubicSpline;

    #[test]
    fn morris_factor_is_near_one() {
        let xi = lattice_morris_factor::<CubicSpline, 2>(1.3);
        assert!((xi - 1.0).abs() < 0.1, "{xi}");
        let xi3 = lattice_morris_factor::<CubicSpline, 3>(2.0);
        assert!((xi3 - 1.0).abs() < 0.05, "{xi3}");
    }
}
