//! Continuity, paper eq 3: d(rho_a)/dt = sum_b m_b (v_a - v_b) . grad_a W_ab,
//! with an optional density-diffusion term (delta-SPH) for smoother pressure.
//!
//! Boundary neighbours enter with their prescribed wall velocity, so a fluid
//! particle approaching a wall compresses and is pushed back by pressure.

use crate::pair_loop::{Pair, PairTerm, ParticleRates};
use crate::{ActsOn, ParticleKind, Real, StepContext, TaitEos5, Vector};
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
        out.fill(0.0);
        crate::pair_loop::run_pair_term(self, ctx, &mut [], out);
    }
}

/// What continuity computes once per step.
pub struct ContinuitySetup<'c> {
    delta: Real,
    hydrostatic: bool,
    eta2: Real,
    eps: Option<&'c [Real]>,
    eos: Vec<TaitEos5>,
}

/// What continuity reads of a neighbour b, once per particle, not per pair.
#[derive(Clone, Copy, Debug)]
pub struct ContinuityNeighbour<const D: usize> {
    /// The velocity b moves with: a wall's own, not its extrapolation, m/s.
    velocity: Vector<D>,
    /// Its volume m/rho, m^3 (0 where no diffusion reads it).
    volume: Real,
    /// Its liquid's density, kg/m^3 (0 where no diffusion reads it).
    liquid: Real,
    /// Its weighing density, kg/m^3 (0 where no hydrostatic part reads it).
    weight: Real,
}

/// Particle a's part of the continuity sums.
pub struct ContinuityLocal<const D: usize> {
    va: Vector<D>,
    material: u16,
    liquid: Real,
    weight: Real,
    sum: Real,
    diffusion: Real,
}

impl<const D: usize> Default for ContinuityNeighbour<D> {
    fn default() -> Self {
        Self {
            velocity: Vector::<D>::zeros(),
            volume: 0.0,
            liquid: 0.0,
            weight: 0.0,
        }
    }
}

impl ContinuitySetup<'_> {
    /// The diffusion's per-particle densities of particle a: (liquid,
    /// weighing), 0 where no term reads them.
    #[inline(always)]
    fn densities<const D: usize>(&self, ctx: &StepContext<D>, a: usize) -> (Real, Real) {
        if self.delta <= 0.0 {
            return (0.0, 0.0);
        }
        let p = ctx.particles;
        let liquid = crate::liquid_density(p.density[a], self.eps, a);
        // The weighing density only for the hydrostatic part (Fourtakas).
        let weight = if self.hydrostatic {
            let rho0 = ctx.config.materials[p.material[a] as usize].density;
            crate::weight_density(p.density[a], self.eps, a, rho0)
        } else {
            0.0
        };
        (liquid, weight)
    }
}

impl<const D: usize> PairTerm<D> for ContinuityEq3 {
    type Setup<'c> = ContinuitySetup<'c>;
    type Local = ContinuityLocal<D>;
    type Neighbour = ContinuityNeighbour<D>;

    fn names(&self) -> Vec<&'static str> {
        vec!["continuity"]
    }

    fn acts_on(&self) -> ActsOn {
        ActsOn::Fluid
    }

    fn writes_density_rate(&self) -> bool {
        true
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        let (delta, hydrostatic) = match self.diffusion.kind {
            DiffusionKind::None => (0.0, false),
            DiffusionKind::MolteniColagrossi => (self.diffusion.delta, false),
            DiffusionKind::Fourtakas => (self.diffusion.delta, true),
        };
        let cfg = ctx.config;
        ContinuitySetup {
            delta,
            hydrostatic,
            eta2: cfg.eta2(),
            // With gas, diffusion smooths the liquid's density
            // rho/(1 - eps), not the mixture's, which must differ between
            // gassy and clear bath.
            eps: ctx.particles.scalar(crate::GAS_FRACTION_FIELD),
            eos: cfg.materials.iter().map(TaitEos5::new).collect(),
        }
    }

    #[inline(always)]
    fn neighbour(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Self::Neighbour {
        let p = ctx.particles;
        let (liquid, weight) = s.densities(ctx, b);
        ContinuityNeighbour {
            velocity: match p.kind[b] {
                ParticleKind::Fluid => p.velocity[b],
                ParticleKind::Boundary | ParticleKind::Rigid => p.wall_velocity[b],
            },
            volume: if s.delta > 0.0 {
                p.mass[b] / p.density[b]
            } else {
                0.0
            },
            liquid,
            weight,
        }
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        let p = ctx.particles;
        (p.kind[a] == ParticleKind::Fluid).then(|| {
            let (liquid, weight) = s.densities(ctx, a);
            ContinuityLocal {
                va: p.velocity[a],
                material: p.material[a],
                liquid,
                weight,
                sum: 0.0,
                diffusion: 0.0,
            }
        })
    }

    #[inline(always)]
    fn pair(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        _: usize,
        l: &mut Self::Local,
        pair: &Pair<D>,
        nb: &Self::Neighbour,
    ) {
        let state = pair.state;
        let r = pair.r;
        l.sum += state.mass * (l.va - nb.velocity).dot(&r) * pair.grad_factor;
        if s.delta > 0.0 && state.kind == ParticleKind::Fluid && state.material == l.material {
            let r2 = r.norm_squared();
            let psi = l.liquid - nb.liquid;
            let weight = nb.volume * pair.grad_factor * r2;
            l.diffusion += if s.hydrostatic {
                // psi + dp_H / c^2 over (r^2 + eta^2), as one division
                // (`hydrostatic_pressure_difference`).
                let (dp, c2) = hydrostatic_pressure_difference(
                    &s.eos[l.material as usize],
                    0.5 * (l.liquid + nb.liquid),
                    0.5 * (l.weight + nb.weight),
                    &ctx.config.gravity,
                    &r,
                );
                weight * (psi * c2 + dp) / (c2 * (r2 + s.eta2))
            } else {
                weight * psi / (r2 + s.eta2)
            };
        }
    }

    #[inline(always)]
    fn end(
        &self,
        ctx: &StepContext<D>,
        s: &Self::Setup<'_>,
        a: usize,
        l: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        let cfg = ctx.config;
        let mat_a = &cfg.materials[ctx.particles.material[a] as usize];
        let to_mixture = s.eps.map_or(1.0, |e| 1.0 - e[a]);
        *out.density_rate = l.sum
            + 2.0 * s.delta * cfg.smoothing_length * mat_a.sound_speed * l.diffusion * to_mixture;
    }
}

/// rho_b^H - rho_a^H of the liquid for a bath in hydrostatic balance under
/// `g`: the pressure difference p_b - p_a = -rho_w g . r_ab (rho_w the
/// pair's mean weighing density, `weight_density`: the mixture's, without
/// its numerical compression) mapped through eq 5 at the pair's mean liquid
/// density, d rho = d p / c(rho)^2 with c^2 = c0^2 (rho/rho0)^(gamma - 1).
/// The error is third order in the pair distance.
///
/// Not linearised about rho0: c^2 grows with depth, and with d rho / d p =
/// 1 / c0^2 the term drives the density towards a profile whose pressure
/// gradient is (rho/rho0)^(gamma - 1) rho0 g, too steep by 6 % at the floor
/// of a 0.3 m slag bath with c0 = 17 m/s (rho/rho0 = 1.01). Measured with the
/// linearised form there: the still bath's pressure at mid-depth 1.44 % and
/// at the floor 2.8 % above rho0 g (H - z), as that profile predicts
/// (1.46 % and 3.2 %); the `still_bath` validation case.
///
/// Returned as (p_b - p_a, c^2), Pa and m^2/s^2, so the pair loop divides
/// once for the whole diffusion term.
#[inline(always)]
fn hydrostatic_pressure_difference<const D: usize>(
    eos: &TaitEos5,
    liquid_density: Real,
    weight_density: Real,
    g: &Vector<D>,
    r_ab: &Vector<D>,
) -> (Real, Real) {
    (
        -weight_density * g.dot(r_ab),
        eos.sound_speed_squared(liquid_density),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::add_fluid_block;
    use crate::{FluidConfig, FluidSystem, Material, Particles, TimeStepLimits, WallCondition};
    use sph_kernels::{Domain, KernelKind};

    /// A column at rest whose densities are eq 5 at p = rho0 g s, the
    /// hydrostatic profile of a bath whose weight is rho0 g (periodic across,
    /// c0 so low that rho/rho0 reaches 1.09 at the floor), gets no density
    /// diffusion in its interior. Linearised about rho0, the reference would
    /// leave the profile's curvature, d^2 rho / ds^2 = (1 - gamma)
    /// (d rho / ds)^2 / rho with depth s, and the term would act like
    /// 2 delta h c0 times it.
    #[test]
    fn fourtakas_term_vanishes_on_the_exact_hydrostatic_profile() {
        let (dx, width, depth, c0, g) = (0.01, 0.1, 0.3, 5.0, 9.81);
        let material = Material {
            name: "bath".into(),
            density: 1000.0,
            viscosity: 0.0,
            sound_speed: c0,
            gamma: 7.0,
            background_pressure: 0.0,
            cavitation_pressure: None,
        };
        let domain = Domain::<2>::new(
            Vector::<2>::new(0.0, -0.1),
            Vector::<2>::new(width, depth + 0.1),
            [true, false],
        )
        .unwrap();
        let gravity = Vector::<2>::new(0.0, -g);
        let config = FluidConfig {
            kernel: KernelKind::CubicSpline,
            spacing: dx,
            smoothing_length: 1.3 * dx,
            domain,
            gravity,
            materials: vec![material.clone()],
            limits: TimeStepLimits::default(),
            density_diffusion: DensityDiffusion::default(),
            wall_condition: WallCondition::NoSlip,
            viscous_factor: 4.0,
            resort_interval: 0,
            max_density_deviation: 0.2,
            shifting: None,
            hydrostatic_split: None,
            flow: true,
            viscous_operator: Default::default(),
        };
        let eos = TaitEos5::new(&material);
        let mut particles = Particles::<2>::default();
        add_fluid_block(
            &mut particles,
            &Vector::<2>::zeros(),
            &Vector::<2>::new(width, depth),
            dx,
            0,
            &eos,
            Vector::<2>::zeros(),
            Some((gravity, depth)),
        );
        let mut fluid = FluidSystem::new(config, particles).unwrap();
        fluid.update_pressure();
        fluid.ensure_neighbours();
        let ctx = fluid.context();
        let mut rate = vec![0.0; ctx.particles.len()];
        ContinuityEq3 {
            diffusion: DensityDiffusion::default(),
        }
        .density_rate(&ctx, &mut rate);
        let h = ctx.config.smoothing_length;
        let support = 2.0 * h;
        let mut checked = 0;
        for (a, x) in ctx.particles.position.iter().enumerate() {
            if x[1] < support || x[1] > depth - support {
                continue;
            }
            let rho = ctx.particles.density[a];
            let slope = 1000.0 * g / eos.sound_speed_squared(rho);
            let curvature = (1.0 - 7.0) * slope * slope / rho;
            let linearised = 2.0 * 0.1 * h * c0 * curvature.abs();
            assert!(
                rate[a].abs() < 0.01 * linearised,
                "diffusion {:e} at z = {:.3} (the linearised reference: ~{linearised:e})",
                rate[a],
                x[1]
            );
            checked += 1;
        }
        assert!(checked > 100);
    }
}
