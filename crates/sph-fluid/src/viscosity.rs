//! Cleary's viscous term of the momentum equation, paper eq 4 (Cleary 1998;
//! Monaghan 2005):
//! dv_a/dt += sum_b m_b xi / (rho_a rho_b) 4 mu_a mu_b / (mu_a + mu_b)
//!            (v_ab . r_ab) / (r_ab^2 + eta^2) grad_a W_ab,
//! with eta^2 = 0.01 h^2. The continuum-consistent factor is xi = D + 2
//! (PHYSICS.md); Cleary's 4.96333 (2D) is a lattice calibration.
//! The pair term is antisymmetric, so momentum is conserved pairwise.

use crate::{ForceContributor, ParticleKind, Real, StepContext, Vector};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug)]
pub struct ClearyViscosityEq4 {
    /// xi, dimensionless.
    pub factor: Real,
    /// Include wall particles (no-slip walls); false gives free-slip walls.
    pub walls_no_slip: bool,
}

impl<const D: usize> ForceContributor<D> for ClearyViscosityEq4 {
    fn name(&self) -> &'static str {
        "viscosity"
    }

    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let mats = &ctx.config.materials;
        let eta2 = ctx.config.eta2();
        acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
            if p.kind[a] != ParticleKind::Fluid {
                return;
            }
            let mu_a = mats[p.material[a] as usize].viscosity;
            let mut sum = Vector::<D>::zeros();
            for k in nl.range(a) {
                let b = nl.index[k] as usize;
                if !self.walls_no_slip && p.kind[b] == ParticleKind::Boundary {
                    continue;
                }
                let mu_b = mats[p.material[b] as usize].viscosity;
                let mu_sum = mu_a + mu_b;
                if mu_sum <= 0.0 {
                    continue;
                }
                let r = ctx.r_ab(a, b);
                let v_ab = p.velocity[a] - p.velocity[b];
                let mu_pair = 4.0 * mu_a * mu_b / mu_sum;
                let s = p.mass[b] * mu_pair * v_ab.dot(&r)
                    / (p.density[a] * p.density[b] * (r.norm_squared() + eta2));
                sum += r * (s * nl.grad_factor[k]);
            }
            *acc_a += sum * self.factor;
        });
    }

    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<Real> {
        // Morris et al. (1997): dt <= 0.125 h^2 / nu.
        let nu = ctx
            .config
            .materials
            .iter()
            .map(|m| m.kinematic_viscosity())
            .fold(0.0, Real::max);
        let h = ctx.h();
        (nu > 0.0).then(|| ctx.config.limits.viscous_number * h * h / nu)
    }
}
