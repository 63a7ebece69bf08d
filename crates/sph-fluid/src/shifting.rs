//! Particle shifting (Lind et al. 2012, J. Comput. Phys. 231:1499; the
//! diffusion coefficient of Skillen et al. 2013): after each step a fluid
//! particle moves down the gradient of particle concentration,
//!   dr_a = -D grad C_a,  grad C_a = sum_b (m_b / rho_b) grad_a W_ab,
//!   D = A h U dt, U the largest fluid speed of the step,
//! which keeps the distribution near-uniform where plain SPH lets particles
//! string out along the streamlines of stagnation points (Taylor-Green).
//! The global U (as in Sun et al. 2017's delta+-SPH, D = CFL Ma (2h)^2) and
//! not the local speed: the disorder starts at the stagnation points, where
//! the local speed is zero.
//! Particles whose kernel sum sum_b (m_b/rho_b) W_ab falls below the
//! free-surface threshold are left alone: shifting them would push the
//! surface outwards. Off by default.

use crate::{ParticleKind, Real, StepContext, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particle shifting dr_a = -A h U dt grad C_a (Lind et al. 2012).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleShifting {
    /// A, dimensionless (default 25).
    #[serde(default = "default_coefficient")]
    pub coefficient: Real,
    /// Kernel-sum below which a particle counts as free surface and is not shifted.
    #[serde(default = "default_threshold")]
    pub free_surface_threshold: Real,
}

/// Calibrated on Taylor-Green at Re = 100, 50^2 particles (Wendland C2,
/// h = 2 dx, Morris viscosity): A = 2, 4, 10, 25, 50 leave KE/KE_exact at
/// t = 1 s at 0.45, 0.68, 0.94, 1.009, 1.015.
fn default_coefficient() -> Real {
    25.0
}
fn default_threshold() -> Real {
    0.9
}

impl ParticleShifting {
    /// The shift of every particle (zero for boundary and free-surface ones), m.
    /// The largest shift is capped at 0.1 dx per step so a violent step cannot scatter particles.
    pub fn displacements<const D: usize>(
        &self,
        ctx: &StepContext<D>,
        self_weight: Real,
    ) -> Vec<Vector<D>> {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let h = ctx.h();
        let dx = ctx.config.spacing;
        let cap = 0.1 * dx;
        let u_max = (0..p.len())
            .into_par_iter()
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .map(|a| p.velocity[a].norm())
            .reduce(|| 0.0, Real::max);
        let d = self.coefficient * h * u_max * ctx.dt;
        (0..p.len())
            .into_par_iter()
            .map(|a| {
                if p.kind[a] != ParticleKind::Fluid {
                    return Vector::<D>::zeros();
                }
                let mut grad = Vector::<D>::zeros();
                let mut sum = p.mass[a] / p.density[a] * self_weight;
                let pairs = nl.of(a);
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    let vol = p.mass[b] / p.density[b];
                    grad += ctx.r_ab(a, b) * (vol * pairs.grad_factor[k]);
                    sum += vol * pairs.w[k];
                }
                if sum < self.free_surface_threshold {
                    return Vector::<D>::zeros();
                }
                let shift = -grad * d;
                let n = shift.norm();
                if n > cap { shift * (cap / n) } else { shift }
            })
            .collect()
    }
}
