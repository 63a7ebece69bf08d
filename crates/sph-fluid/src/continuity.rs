//! Continuity, paper eq 3: d(rho_a)/dt = sum_b m_b (v_a - v_b) . grad_a W_ab,
//! with an optional density-diffusion term (delta-SPH) for smoother pressure.
//!
//! Boundary neighbours enter with their prescribed wall velocity, so a fluid
//! particle approaching a wall compresses and is pushed back by pressure.

use crate::{ParticleKind, Real, StepContext, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Density diffusion D_a added to eq 3, fluid-fluid pairs of one material:
/// D_a = 2 delta h c0 sum_b (m_b/rho_b) psi_ab F_ab r_ab^2 / (r_ab^2 + eta^2),
/// where grad_a W_ab = r_ab F_ab and psi_ab is the density difference
/// rho_a - rho_b (Molteni & Colagrossi 2009) or that difference less its
/// hydrostatic part (Fourtakas et al. 2019), which keeps a still, stratified
/// bath from diffusing towards uniform density. The term is antisymmetric
/// only in pairs with equal m/rho.
///
/// On by default (Fourtakas, delta = 0.1): without it a bath at rest does
/// not stay at rest. Particles on a Cartesian lattice under an absolute
/// pressure p are an unstable equilibrium of the symmetric pressure term
/// (eq 4): a displacement grows at a rate ~ sqrt(p / rho) / h, independent
/// of the time step (measured in a periodic box without walls or gravity:
/// 22/s at p = 1 kPa, 48/s at 5 kPa, the same at half the step; at p = 0
/// nothing grows). In a bath the hydrostatic pressure plays p; the
/// energy the lattice releases finds no particle-scale dissipation (a
/// physical viscosity is far too small at dx), and in a still water bath
/// it grew until the run stopped at 1.5 s. Diffusing the density noise
/// breaks the feedback from displacement to pressure: the same bath decays
/// to an rms speed of 6e-4 m/s by 13 s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusion {
    /// Which psi_ab the term uses, or none.
    #[serde(default)]
    pub kind: DiffusionKind,
    /// delta, dimensionless (0.1 is usual).
    #[serde(default = "default_delta")]
    pub delta: Real,
}

fn default_delta() -> Real {
    0.1
}

impl Default for DensityDiffusion {
    fn default() -> Self {
        Self {
            kind: DiffusionKind::default(),
            delta: default_delta(),
        }
    }
}

impl DensityDiffusion {
    /// Plain eq 3, no diffusion.
    pub const NONE: Self = Self {
        kind: DiffusionKind::None,
        delta: 0.0,
    };
}

/// The density-diffusion variant of `DensityDiffusion`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DiffusionKind {
    /// No density diffusion: plain eq 3.
    None,
    /// psi_ab = rho_a - rho_b (Molteni & Colagrossi 2009).
    MolteniColagrossi,
    /// psi_ab less its hydrostatic part (Fourtakas et al. 2019): the default.
    #[default]
    Fourtakas,
}

/// The continuity equation, eq 3, with optional density diffusion.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContinuityEq3 {
    /// The density-diffusion term added to eq 3.
    pub diffusion: DensityDiffusion,
}

impl ContinuityEq3 {
    /// d(rho)/dt, kg/(m^3 s), for every fluid particle into `out` (boundary: 0).
    pub fn density_rate<const D: usize>(&self, ctx: &StepContext<D>, out: &mut [Real]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let cfg = ctx.config;
        let eta2 = cfg.eta2();
        let (delta, hydrostatic) = match self.diffusion.kind {
            DiffusionKind::None => (0.0, false),
            DiffusionKind::MolteniColagrossi => (self.diffusion.delta, false),
            DiffusionKind::Fourtakas => (self.diffusion.delta, true),
        };
        // With gas, diffusion smooths the liquid's density rho/(1 - eps),
        // not the mixture's, which must differ between gassy and clear bath.
        let eps = p.scalar(crate::GAS_FRACTION_FIELD);
        let liquid = |a: usize| crate::liquid_density(p.density[a], eps, a);
        out.par_iter_mut().enumerate().for_each(|(a, out_a)| {
            *out_a = 0.0;
            if p.kind[a] != ParticleKind::Fluid {
                return;
            }
            let va = p.velocity[a];
            let mut sum = 0.0;
            let mut diffusion = 0.0;
            let mat_a = &cfg.materials[p.material[a] as usize];
            let pairs = nl.of(a);
            for k in 0..pairs.len() {
                let b = pairs.index[k] as usize;
                let r = ctx.r_ab(a, b);
                let vb = match p.kind[b] {
                    ParticleKind::Fluid => p.velocity[b],
                    ParticleKind::Boundary | ParticleKind::Rigid => p.wall_velocity[b],
                };
                sum += p.mass[b] * (va - vb).dot(&r) * pairs.grad_factor[k];
                if delta > 0.0 && p.kind[b] == ParticleKind::Fluid && p.material[b] == p.material[a]
                {
                    let mut psi = liquid(a) - liquid(b);
                    if hydrostatic {
                        psi += hydrostatic_density_difference(
                            mat_a.density,
                            mat_a.sound_speed,
                            &cfg.gravity,
                            &r,
                        );
                    }
                    let r2 = r.norm_squared();
                    diffusion +=
                        p.mass[b] / p.density[b] * psi * pairs.grad_factor[k] * r2 / (r2 + eta2);
                }
            }
            let to_mixture = eps.map_or(1.0, |e| 1.0 - e[a]);
            *out_a = sum
                + 2.0 * delta * cfg.smoothing_length * mat_a.sound_speed * diffusion * to_mixture;
        });
    }
}

/// rho_b^H - rho_a^H for a bath in hydrostatic balance under `g`: the
/// pressure difference p_b - p_a = -rho0 g . r_ab mapped through eq 5,
/// linearised (d rho / d p = 1 / c0^2 at rho0). Across one kernel support the
/// dropped term is O((rho0 g 2h / P0)^2), far below round-off of the density.
#[inline(always)]
fn hydrostatic_density_difference<const D: usize>(
    rho0: Real,
    c0: Real,
    g: &Vector<D>,
    r_ab: &Vector<D>,
) -> Real {
    -rho0 * g.dot(r_ab) / (c0 * c0)
}
