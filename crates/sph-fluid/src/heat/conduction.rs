//! Heat conduction, paper eq 7 (Cleary & Monaghan 1999):
//! dH_a/dt = sum_b 4 m_b k_a k_b / (rho_a rho_b (k_a + k_b)) T_ab
//!           (r_ab . grad_a W_ab) / (r_ab^2 + eta^2),
//! with the enthalpy H per unit mass evolved and T recovered from it per
//! material (`EnthalpyCurve`). The harmonic-mean conductivity keeps the flux
//! continuous across materials of very different k. The pair term is
//! antisymmetric in m_a dH_a, so total enthalpy changes only through walls
//! held at a temperature: insulated walls (the default) take no part.
//!
//! Walls: insulated ones (temperature NaN) take no part; walls held at a
//! temperature (enthalpy NaN, temperature set) exchange heat but keep their
//! temperature, and show the bath the mirror image of its own temperature
//! about theirs (`seen_temperatures`), so that the wall's face, not its
//! deepest layer, is where the bath meets it; conducting solids (enthalpy
//! finite: a cold block standing in the bath) evolve their enthalpy like
//! the fluid, so they heat up and the ledger counts them.
//!
//! Solidification feeds back on the flow: `update_derived` sets each
//! particle's viscosity to mu_melt R^{f_s} (R = `solid_viscosity_ratio`,
//! log-linear: 1e5 gives 316x at half solid and a near-rigid shell at f_s = 1);
//! the viscous force treats the particles this makes stiff implicitly.
//!
//! The explicit limit is dt <= 0.1 rho c h^2 / k. Where it falls below the
//! flow step, `integrate` sub-cycles conduction on the frozen particle
//! positions instead of shortening the flow step, up to `MAX_SUBSTEPS`
//! sub-steps; beyond that the flow step shortens.

use super::enthalpy::{EnthalpyCurve, ThermalMaterial, table};
use crate::{
    FieldId, ParticleKind, Particles, Real, ScalarTransport, StepContext, VISCOSITY_FIELD,
};
use rayon::prelude::*;

/// The evolved field: enthalpy per unit mass H, J/kg.
pub const ENTHALPY: FieldId = crate::fields::ENTHALPY;
/// Name of the temperature field T, K (on walls: the held temperature, NaN: insulated).
pub const TEMPERATURE: FieldId = crate::fields::TEMPERATURE;
/// Name of the solid-fraction field f_s, dimensionless (0 melt, 1 solid).
pub const SOLID_FRACTION: FieldId = crate::fields::SOLID_FRACTION;
/// Prescribed heat flux into the fluid of wall particles, W/m^2 (absent or 0: none).
pub const WALL_HEAT_FLUX: FieldId = crate::fields::WALL_HEAT_FLUX;

/// Most conduction sub-steps in one flow step (beyond it the flow step
/// shortens).
pub const MAX_SUBSTEPS: usize = 200;

/// Eq 7 on the enthalpy field.
#[derive(Clone, Debug)]
pub struct ConductionEq7 {
    /// Per material (indexed like the fluid's material table).
    pub materials: Vec<ThermalMaterial>,
    curves: Vec<EnthalpyCurve>,
    /// eta = eta_factor h in the denominator (0.1: eta^2 = 0.01 h^2).
    pub eta_factor: Real,
    /// Sub-cycle when the conduction limit is below the flow step; else the
    /// conduction limit joins the flow step's minimum.
    pub sub_cycle: bool,
    /// Coefficient of the explicit limit (0.1).
    pub diffusion_number: Real,
    /// Melt viscosity per material, Pa s (the base of the solidification law).
    pub melt_viscosity: Vec<Real>,
    /// Add the viscous dissipation of Cleary's term to dH/dt (Monaghan 2005):
    /// Phi_a = -1/2 sum_b m_b xi mu_ab (v_ab . r_ab)^2 F_ab / (rho_a rho_b (r^2 + eta^2)) >= 0,
    /// exactly the kinetic energy the viscous pair force removes.
    pub viscous_heating: bool,
    /// Sub-steps of the last `integrate` (0: none yet).
    pub last_substeps: usize,
}

impl ConductionEq7 {
    /// Eq 7 for these thermal materials and melt viscosities (Pa s), one per
    /// material, with eta = `eta_factor` h; `sub_cycle` as the field.
    pub fn new(
        materials: Vec<ThermalMaterial>,
        melt_viscosity: Vec<Real>,
        eta_factor: Real,
        sub_cycle: bool,
    ) -> Self {
        let curves = materials.iter().map(EnthalpyCurve::new).collect();
        Self {
            materials,
            curves,
            eta_factor,
            sub_cycle,
            diffusion_number: 0.1,
            melt_viscosity,
            viscous_heating: false,
            last_substeps: 0,
        }
    }

    /// Whether any material's viscosity depends on its solid fraction.
    fn solidification_viscosity(&self) -> bool {
        self.materials
            .iter()
            .any(|m| m.latent_heat > 0.0 && m.solid_viscosity_ratio != 1.0)
    }

    /// The H(T) curve of material `m`.
    pub fn curve(&self, m: usize) -> &EnthalpyCurve {
        &self.curves[m]
    }

    /// Temperature of every particle: from H for evolved particles, the
    /// fixed value (or NaN: insulated) for walls.
    fn temperatures<const D: usize>(&self, p: &Particles<D>, enthalpy: &[Real]) -> Vec<Real> {
        let walls = p.scalar(TEMPERATURE);
        (0..p.len())
            .into_par_iter()
            .map(|a| {
                // Evolving enthalpy (fluid, conducting solids): T from H, so a
                // sub-cycled solid's temperature follows its enthalpy.
                if enthalpy[a].is_finite() {
                    self.curves[p.material[a] as usize]
                        .temperature(enthalpy[a])
                        .0
                } else {
                    walls.map_or(Real::NAN, |t| t[a])
                }
            })
            .collect()
    }

    /// The temperature each particle shows its neighbours in eq 7: its own,
    /// except that a wall held at T_w shows the mirror image of the bath
    /// about it, 2 T_w - T~ with T~ the kernel average (Shepard) of the
    /// evolving particles around it: the no-slip ghost velocity of Adami et
    /// al. (2012) applied to the temperature. Held at T_w itself, every
    /// layer of a wall pins its neighbours to T_w although the deeper
    /// layers lie beyond the wall's face, and the face acts as a thermal
    /// resistance: in steady conduction across a box of L = 30 dx (cubic
    /// spline, h = 1.3 dx) the bath's gradient came out 3.6 % below
    /// dT / L, as if each wall were 0.56 dx further away; with the mirror,
    /// 0.05 % (scripts/wall_temperature.py). A wall with no evolving
    /// neighbour keeps T_w. The average takes every evolving neighbour
    /// (a pellet's particles too), and a wall thin enough to have bath on
    /// both sides shows both one image: hold walls at least a support
    /// thick. The image's weights are negative, so a bath next to a held
    /// wall could overshoot T_w where a plain held wall could not;
    /// `heat_held_walls` checks that it does not.
    /// `None` when no wall is held (every particle shows its own).
    fn seen_temperatures<const D: usize>(
        &self,
        ctx: &StepContext<D>,
        h: &[Real],
        t: &[Real],
    ) -> Option<Vec<Real>> {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let held = |a: usize| !h[a].is_finite() && !t[a].is_nan();
        if !(0..p.len()).into_par_iter().any(held) {
            return None;
        }
        let seen = (0..p.len())
            .into_par_iter()
            .map(|a| {
                if !held(a) {
                    return t[a];
                }
                let pairs = nl.of(a);
                let (mut sum, mut weight) = (0.0, 0.0);
                for (&b, &w) in pairs.index.iter().zip(pairs.w) {
                    if h[b as usize].is_finite() {
                        sum += w * t[b as usize];
                        weight += w;
                    }
                }
                if weight > 0.0 {
                    2.0 * t[a] - sum / weight
                } else {
                    t[a]
                }
            })
            .collect();
        Some(seen)
    }

    /// dH/dt into `out` for enthalpies `h`, J/(kg s).
    fn rate_of<const D: usize>(&self, ctx: &StepContext<D>, h: &[Real], out: &mut [Real]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let t = self.temperatures(p, h);
        let mirrored = self.seen_temperatures(ctx, h, &t);
        let seen = mirrored.as_deref().unwrap_or(&t);
        let eta2 = (self.eta_factor * ctx.h()).powi(2);
        let k_of = |a: usize| table(&self.materials[p.material[a] as usize].conductivity, t[a]);
        let flux = p.scalar(WALL_HEAT_FLUX);
        let isotropic = ctx.config.viscous_operator == crate::ViscousOperator::ClearyIsotropic;
        let lattice = (self.viscous_heating && isotropic)
            .then(|| crate::viscosity_isotropic::LatticeSystem::of(ctx.config))
            .flatten();
        let pair_weights = match &lattice {
            Some(lattice) => {
                let no_slip = ctx.config.wall_condition == crate::WallCondition::NoSlip;
                crate::viscosity_isotropic::isotropic_weights(ctx, no_slip, lattice)
            }
            None => Vec::new(),
        };
        out.par_iter_mut().enumerate().for_each(|(a, out_a)| {
            *out_a = 0.0;
            if !h[a].is_finite() {
                return;
            }
            let ka = k_of(a);
            let mut sum = 0.0;
            let pairs = nl.of(a);
            for k in 0..pairs.len() {
                let b = pairs.index[k] as usize;
                if t[b].is_nan() {
                    continue;
                }
                let kb = k_of(b);
                // Volumes m/rho: the bath's flow mass and density for walls too.
                if ka + kb <= 0.0 {
                    continue;
                }
                let r2 = ctx.r_ab(a, b).norm_squared();
                sum += volume(ctx, b) * 4.0 * ka * kb / (ka + kb)
                    * (t[a] - seen[b])
                    * pairs.grad_factor[k]
                    * r2
                    / (r2 + eta2);
            }
            *out_a = sum / thermal_density(ctx, a);
            if let Some(q) = flux {
                *out_a += wall_flux_heating(ctx, q, a) / p.mass[a];
            }
            if self.viscous_heating && p.kind[a] == ParticleKind::Fluid {
                *out_a += viscous_dissipation(ctx, &pair_weights, a);
            }
        });
    }

    /// The explicit conduction limit 0.1 rho c h^2 / k over the materials present, s.
    pub fn explicit_limit<const D: usize>(&self, ctx: &StepContext<D>) -> Real {
        let h = ctx.h();
        self.materials
            .iter()
            .zip(&ctx.config.materials)
            .map(|(m, fluid)| {
                let c_min = m
                    .heat_capacity
                    .iter()
                    .map(|&(_, c)| c)
                    .fold(Real::INFINITY, Real::min);
                let k_max = m.conductivity.iter().map(|&(_, k)| k).fold(0.0, Real::max);
                if k_max > 0.0 {
                    self.diffusion_number * fluid.density * c_min * h * h / k_max
                } else {
                    Real::INFINITY
                }
            })
            .fold(Real::INFINITY, Real::min)
    }
}

/// Power a prescribed-flux wall delivers to fluid particle a, W (per metre
/// in 2D): Q_a = 2 V_a |sum_w q_w V_w grad_a W_aw|. Summed over the fluid,
/// sum_w V_w grad W_aw is a smoothed surface delta whose normal integral is
/// 1/2 at a flat wall (the wall holds half of a surface particle's kernel),
/// hence the 2: the total is q A to the lattice quadrature error.
fn wall_flux_heating<const D: usize>(ctx: &StepContext<D>, q: &[Real], a: usize) -> Real {
    let p = ctx.particles;
    if p.kind[a] != ParticleKind::Fluid {
        return 0.0;
    }
    let pairs = ctx.neighbours.of(a);
    let mut g = crate::Vector::<D>::zeros();
    for k in 0..pairs.len() {
        let b = pairs.index[k] as usize;
        if p.kind[b].is_solid() && q[b] != 0.0 && q[b].is_finite() {
            g += ctx.r_ab(a, b) * (q[b] * volume(ctx, b) * pairs.grad_factor[k]);
        }
    }
    2.0 * volume(ctx, a) * g.norm()
}

/// Heating of particle a by the viscous term in use, J/(kg s): minus the
/// work of the viscous pair forces, shared equally by the pair. Cleary:
/// -1/2 sum_b m_b xi mu_ab (v_ab . r_ab)^2 F / (rho_a rho_b (r^2 + eta^2));
/// Morris: -1/2 sum_b m_b xi_M (mu_a + mu_b) |v_ab|^2 r^2 F / (rho_a rho_b (r^2 + eta^2));
/// the isotropic Cleary operator: Cleary's with each pair's weight w_ab
/// (`viscosity_isotropic`; `weights` holds the K of every particle, empty
/// for the other operators). Free-slip walls exert no viscous force, so they heat nothing. (Particles
/// under the implicit stiff update are heated by the explicit formula: an
/// approximation of what the implicit step removes.)
fn viscous_dissipation<const D: usize>(
    ctx: &StepContext<D>,
    weights: &[crate::viscosity_isotropic::QuarticForm],
    a: usize,
) -> Real {
    let p = ctx.particles;
    let mu = ctx.viscosities();
    let eta2 = ctx.config.eta2();
    let pairs = ctx.neighbours.of(a);
    let mu_a = mu.get(a);
    let free_slip = ctx.config.wall_condition == crate::WallCondition::FreeSlip;
    let morris = ctx.config.viscous_operator == crate::ViscousOperator::Morris;
    let mut sum = 0.0;
    for k in 0..pairs.len() {
        let b = pairs.index[k] as usize;
        let wall = p.kind[b].is_solid();
        if wall && (free_slip || mu.free_slip(b)) {
            continue;
        }
        let mu_b = if wall { mu_a } else { mu.get(b) };
        if mu_a + mu_b <= 0.0 {
            continue;
        }
        let r = ctx.r_ab(a, b);
        let r2 = r.norm_squared();
        let v = p.velocity[a] - p.velocity[b];
        let work = if morris {
            (mu_a + mu_b) * v.norm_squared() * r2
        } else {
            let w = if weights.is_empty() {
                1.0
            } else {
                crate::viscosity_isotropic::pair_weight(weights, a, b, false, wall, &r)
            };
            w * 4.0 * mu_a * mu_b / (mu_a + mu_b) * v.dot(&r).powi(2)
        };
        sum +=
            p.mass[b] * work * pairs.grad_factor[k] / (p.density[a] * p.density[b] * (r2 + eta2));
    }
    -0.5 * ctx.config.viscous_factor * sum
}

/// A particle's volume in eq 7, m^D: m/rho for fluid, the lattice cell
/// dx^D for walls (fixed, so a conducting solid's heat capacity is too).
#[inline(always)]
pub fn volume<const D: usize>(ctx: &StepContext<D>, a: usize) -> Real {
    let p = ctx.particles;
    match p.kind[a] {
        ParticleKind::Boundary | ParticleKind::Rigid => ctx.config.spacing.powi(D as i32),
        _ => p.mass[a] / p.density[a],
    }
}

/// The density that holds a particle's heat, kg/m^3: the SPH density for
/// fluid, the solid's own reference density for a conducting wall (whose
/// SPH density is the bath's, for the flow). With the volumes of `volume`
/// the pair term V_a V_b K_ab T_ab F_ab is symmetric, so the ledger
/// sum_a rho_th,a V_a H_a is conserved to round-off.
#[inline(always)]
pub fn thermal_density<const D: usize>(ctx: &StepContext<D>, a: usize) -> Real {
    let p = ctx.particles;
    match p.kind[a] {
        ParticleKind::Boundary | ParticleKind::Rigid => {
            ctx.config.materials[p.material[a] as usize].density
        }
        _ => p.density[a],
    }
}

/// Mass holding particle a's heat, kg (per metre in 2D): rho_th,a V_a.
pub fn thermal_mass<const D: usize>(
    p: &Particles<D>,
    materials: &[crate::Material],
    spacing: Real,
    a: usize,
) -> Real {
    match p.kind[a] {
        ParticleKind::Boundary | ParticleKind::Rigid => {
            materials[p.material[a] as usize].density * spacing.powi(D as i32)
        }
        _ => p.mass[a],
    }
}

impl<const D: usize> ScalarTransport<D> for ConductionEq7 {
    fn field(&self) -> FieldId {
        ENTHALPY
    }

    /// Only a conducting wall (a wall particle whose enthalpy evolves)
    /// sums over its wall neighbours; walls held at a temperature or
    /// insulated are read from the fluid's side only.
    fn reads_wall_wall_pairs(&self, p: &Particles<D>) -> bool {
        let Some(h) = p.scalar(ENTHALPY) else {
            return false;
        };
        (0..p.len())
            .into_par_iter()
            .any(|a| p.kind[a] == ParticleKind::Boundary && h[a].is_finite())
    }

    fn rate(&self, ctx: &StepContext<D>, out: &mut [Real]) {
        let h = ctx.particles.scalar(ENTHALPY).unwrap_or(&[]);
        self.rate_of(ctx, h, out);
    }

    /// The explicit limit, or with sub-cycling `MAX_SUBSTEPS` of it: a
    /// stiffer bath shortens the flow step instead of sub-cycling without
    /// end, and a degenerate one (a heat capacity near zero) stops at the
    /// step floor naming this model.
    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<Real> {
        let limit = self.explicit_limit(ctx);
        Some(if self.sub_cycle {
            MAX_SUBSTEPS as Real * limit
        } else {
            limit
        })
    }

    fn integrate(&mut self, ctx: &StepContext<D>, values: &mut [Real], dt: Real) -> usize {
        let limit = self.explicit_limit(ctx);
        // At most MAX_SUBSTEPS: the step itself is kept to that many limits
        // (`max_stable_dt`); the cap guards a limit that fell within the step.
        let n = if self.sub_cycle {
            ((dt / limit).ceil().max(1.0) as usize).min(MAX_SUBSTEPS)
        } else {
            1
        };
        let sub = dt / n as Real;
        let mut rate = vec![0.0; values.len()];
        for _ in 0..n {
            self.rate_of(ctx, values, &mut rate);
            values
                .par_iter_mut()
                .zip(rate.par_iter())
                .for_each(|(v, r)| *v += sub * r);
        }
        self.last_substeps = n;
        n
    }

    /// The heat ledger: `thermal_energy`, the total enthalpy sum m H over
    /// particles whose enthalpy evolves (fluid and conducting solids), J
    /// (per metre in 2D); `frozen_mass`, sum m f_s over fluid of materials
    /// with a latent heat, kg; the last step's conduction sub-steps; and the
    /// fluid's temperature range, K.
    fn diagnostics(&self, ctx: &StepContext<D>) -> Vec<(String, Real)> {
        let p = ctx.particles;
        let r = ctx.reduction;
        let (Some(h), Some(fs), Some(t)) = (
            p.scalar(ENTHALPY),
            p.scalar(SOLID_FRACTION),
            p.scalar(TEMPERATURE),
        ) else {
            return Vec::new();
        };
        let materials = &ctx.config.materials;
        let spacing = ctx.config.spacing;
        // Walls held at a temperature or insulated carry no evolving enthalpy.
        let energy = crate::reduction::chunk_sums(p.len(), |a| {
            if h[a].is_finite() {
                thermal_mass(p, materials, spacing, a) * h[a]
            } else {
                0.0
            }
        });
        let frozen = crate::reduction::chunk_sums(p.len(), |a| {
            let melts = self.materials[p.material[a] as usize].latent_heat > 0.0;
            if h[a].is_finite() && p.kind[a] == ParticleKind::Fluid && melts {
                p.mass[a] * fs[a]
            } else {
                0.0
            }
        });
        let (lo, hi) = (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), a| {
                (lo.min(t[a]), hi.max(t[a]))
            });
        vec![
            ("thermal_energy".into(), r.sum(&energy)),
            ("frozen_mass".into(), r.sum(&frozen)),
            ("conduction_substeps".into(), self.last_substeps as Real),
            ("fluid_temperature_min".into(), r.min(lo)),
            ("fluid_temperature_max".into(), r.max(hi)),
        ]
    }

    fn update_derived(&self, particles: &mut Particles<D>) {
        let Some(hi) = particles.scalars.position(ENTHALPY) else {
            return;
        };
        let ti = particles.add_scalar(TEMPERATURE);
        let fi = particles.add_scalar(SOLID_FRACTION);
        let derived: Vec<(Real, Real)> = (0..particles.len())
            .into_par_iter()
            .map(|a| {
                let h = particles.scalars[hi].values[a];
                if h.is_finite() {
                    self.curves[particles.material[a] as usize].temperature(h)
                } else {
                    (particles.scalars[ti].values[a], 0.0)
                }
            })
            .collect();
        for (a, &(t, fs)) in derived.iter().enumerate() {
            particles.scalars.values_mut(ti)[a] = t;
            particles.scalars.values_mut(fi)[a] = fs;
        }
        if self.solidification_viscosity() {
            let vi = particles.add_scalar(VISCOSITY_FIELD);
            for (a, &(_, fs)) in derived.iter().enumerate() {
                let m = particles.material[a] as usize;
                let ratio = self.materials[m].solid_viscosity_ratio;
                particles.scalars.values_mut(vi)[a] = self.melt_viscosity[m] * ratio.powf(fs);
            }
        }
    }
}
