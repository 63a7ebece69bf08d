//! Body force on the fluid: the g term of eq 4, on the particle's weighing
//! density (`weight_density`): rho_w / rho g, so that the numerical
//! compression of the weakly-compressible bath carries no weight.

use crate::{ForceContributor, StepContext, Vector, role};
use rayon::prelude::*;

/// Uniform body acceleration g, m/s^2, on fluid particles.
#[derive(Clone, Copy, Debug)]
pub struct Gravity<const D: usize> {
    /// Gravitational acceleration g, m/s^2.
    pub g: Vector<D>,
}

impl<const D: usize> ForceContributor<D> for Gravity<D> {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let acts_on = self.acts_on();
        let p = ctx.particles;
        let eps = p.scalar(crate::GAS_FRACTION_FIELD);
        let materials = &ctx.config.materials;
        acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
            if role(acts_on, p.kind[a]).is_some() {
                let rho = p.density[a];
                let rho0 = materials[p.material[a] as usize].density;
                *acc_a += self.g * (crate::weight_density(rho, eps, a, rho0) / rho);
            }
        });
    }

    fn reads_wall_wall_pairs(&self, _: &crate::Particles<D>) -> bool {
        false
    }

    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<crate::Real> {
        // Force criterion dt <= 0.25 sqrt(h / |f|) for the body force alone.
        let g = self.g.norm();
        (g > 0.0).then(|| 0.25 * (ctx.h() / g).sqrt())
    }
}
