//! Pressure part of the momentum equation, paper eq 4:
//! dv_a/dt = - sum_b m_b (P_a / rho_a^2 + P_b / rho_b^2) grad_a W_ab.
//! The symmetric form conserves linear momentum pairwise.
//!
//! Rigid-body particles get the same sum over their fluid neighbours only:
//! m_b times it is exactly minus what the fluid receives from b, so the body
//! feels the reaction of the force it exerts (buoyancy and form drag).

use crate::{ForceContributor, ParticleKind, StepContext, Vector};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, Default)]
pub struct PressureGradientEq4;

impl<const D: usize> ForceContributor<D> for PressureGradientEq4 {
    fn name(&self) -> &'static str {
        "pressure"
    }

    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
            let rigid = match p.kind[a] {
                ParticleKind::Fluid => false,
                ParticleKind::Rigid => true,
                ParticleKind::Boundary => return,
            };
            let pa = p.pressure[a] / (p.density[a] * p.density[a]);
            let mut sum = Vector::<D>::zeros();
            let pairs = nl.of(a);
            for k in 0..pairs.len() {
                let b = pairs.index[k] as usize;
                if rigid && p.kind[b] != ParticleKind::Fluid {
                    continue;
                }
                let pb = p.pressure[b] / (p.density[b] * p.density[b]);
                sum += ctx.r_ab(a, b) * (p.mass[b] * (pa + pb) * pairs.grad_factor[k]);
            }
            *acc_a -= sum;
        });
    }
}
