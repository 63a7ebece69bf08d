//! Body force on the fluid: the g term of eq 4.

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
        acc.par_iter_mut()
            .zip(ctx.particles.kind.par_iter())
            .for_each(|(a, &k)| {
                if role(acts_on, k).is_some() {
                    *a += self.g;
                }
            });
    }

    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<crate::Real> {
        // Force criterion dt <= 0.25 sqrt(h / |f|) for the body force alone.
        let g = self.g.norm();
        (g > 0.0).then(|| 0.25 * (ctx.h() / g).sqrt())
    }
}
