//! Gas dissolved in the bath (behaviour 10 of the paper's list): a second
//! diffusion equation on the SPH particles, dC/dt = div(D grad C) in the
//! liquid, advected with it (the particles carry it).
//!
//! Each particle carries moles n_a (`DISSOLVED_GAS_FIELD`), so the total is
//! conserved to round-off; its concentration in its liquid is
//! C_a = n_a / V_l,a with V_l = (1 - eps) m / rho (mol/m^3 of liquid). The
//! pair form is the heat model's (Cleary & Monaghan 1999, eq 7) with the
//! harmonic-mean diffusivity, in moles:
//!
//! dn_a/dt = V_a sum_b V_b 4 D_a D_b / (D_a + D_b) (C_a - C_b) F_ab r_ab^2 / (r_ab^2 + eta^2),
//!
//! V = m/rho, grad_a W_ab = r_ab F_ab. Each pair term is the exact negative
//! of its mirror, so the moles only move between particles. Only fluid
//! particles of a material with a diffusivity take part: walls and pellets
//! neither take nor give dissolved gas (their surfaces are impermeable).
//!
//! A material's solubility law (`Solubility`) sets the saturation
//! concentration at the particle's liquid pressure and temperature, and
//! with it the supersaturation C/C_sat - 1 that growth and nucleation will
//! read. Real diffusivities (~1e-9 m^2/s) give an explicit limit
//! 0.1 h^2/D of hours: never stiff.

use crate::ideal_gas::GAS_CONSTANT as R_GAS;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_fluid::Reduction;
use sph_fluid::heat::TEMPERATURE;
use sph_fluid::{
    FieldId, GAS_FRACTION_FIELD, Material, ParticleKind, Particles, Real, ScalarTransport,
    StepContext, TaitEos5,
};

/// The evolved field: dissolved gas carried by a particle, mol (per metre in 2D).
pub const DISSOLVED_GAS_FIELD: FieldId = sph_fluid::fields::DISSOLVED_GAS;
/// Derived: the concentration in the particle's liquid, mol/m^3.
pub const DISSOLVED_CONCENTRATION_FIELD: FieldId = sph_fluid::fields::DISSOLVED_CONCENTRATION;
/// Derived: C / C_sat - 1 (0 where the material has no solubility law).
pub const SUPERSATURATION_FIELD: FieldId = sph_fluid::fields::SUPERSATURATION;

/// How the saturation concentration depends on the gas pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolubilityLaw {
    /// C_sat = K p: a gas that dissolves as molecules (CO2, CO in slag).
    Henry,
    /// C_sat = K sqrt(p): a diatomic gas that dissolves as atoms (N2, H2 in
    /// liquid iron).
    Sieverts,
}

/// A material's solubility: C_sat(T, p) = K(T) p (Henry) or K(T) sqrt(p)
/// (Sieverts), with the van 't Hoff temperature dependence
/// K(T) = K_ref exp(-dH/R (1/T - 1/T_ref)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solubility {
    /// Henry or Sieverts.
    pub law: SolubilityLaw,
    /// K_ref: mol/(m^3 Pa) (Henry) or mol/(m^3 Pa^0.5) (Sieverts).
    pub constant: Real,
    /// T_ref, K, where K = K_ref (needed with an enthalpy).
    #[serde(default)]
    pub reference_temperature: Option<Real>,
    /// dH of dissolution, J/mol (> 0: more soluble when hotter; 0: K fixed).
    #[serde(default)]
    pub dissolution_enthalpy: Real,
}

impl Solubility {
    /// The saturation concentration at temperature `t`, K, and gas
    /// pressure `p`, Pa: mol/m^3 of liquid.
    pub fn saturation(&self, t: Real, p: Real) -> Real {
        let k = match self.reference_temperature {
            Some(t_ref) if self.dissolution_enthalpy != 0.0 => {
                self.constant * (-self.dissolution_enthalpy / R_GAS * (1.0 / t - 1.0 / t_ref)).exp()
            }
            _ => self.constant,
        };
        let p = p.max(0.0);
        match self.law {
            SolubilityLaw::Henry => k * p,
            SolubilityLaw::Sieverts => k * p.sqrt(),
        }
    }
}

/// A material's dissolved-gas properties.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Solute {
    /// D, m^2/s (0: the gas does not move through this material).
    pub diffusivity: Real,
    /// The saturation law (None: no saturation, no supersaturation).
    pub solubility: Option<Solubility>,
}

/// The materials' solutes as another phase reads them (growing bubbles):
/// a copy of the transport's table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoluteTable(pub Vec<Solute>);

impl sph_fluid::SoluteLaws for SoluteTable {
    fn saturation(&self, material: usize, temperature: Real, pressure: Real) -> Option<Real> {
        let law = self.0.get(material)?.solubility?;
        Some(law.saturation(temperature, pressure))
    }

    fn diffusivity(&self, material: usize) -> Real {
        self.0.get(material).map_or(0.0, |s| s.diffusivity)
    }
}

/// The dissolved-gas transport.
#[derive(Clone, Debug)]
pub struct DissolvedGas {
    /// Per material, indexed like the fluid's material table.
    pub solutes: Vec<Solute>,
    eos: Vec<TaitEos5>,
    background: Vec<Real>,
    /// Pressure above the bath, Pa: the gas pressure of the saturation law
    /// is this plus the liquid's gauge pressure.
    pub ambient_pressure: Real,
    /// The temperature without a heat model, K (NaN: read the field).
    pub temperature: Real,
    /// eta = eta_factor h in the pair denominator (0.1, as conduction).
    pub eta_factor: Real,
    /// Coefficient of the explicit limit dt <= c h^2 / D (0.1).
    pub diffusion_number: Real,
    /// The ledger: moles at the start and fed in since (by a reaction).
    pub ledger: DissolvedLedger,
}

/// The dissolved gas's ledger, mol (per metre in 2D): total = initial + fed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DissolvedLedger {
    /// Dissolved at the start of the run.
    pub initial: Real,
    /// Handed in by other models since (reactions; growth takes it out).
    pub fed: Real,
}

impl DissolvedGas {
    /// The transport for these fluid materials and their solutes.
    pub fn new(materials: &[Material], solutes: Vec<Solute>) -> Self {
        Self {
            solutes,
            eos: materials.iter().map(TaitEos5::new).collect(),
            background: materials.iter().map(|m| m.background_pressure).collect(),
            ambient_pressure: crate::config::default_ambient_pressure(),
            temperature: Real::NAN,
            eta_factor: 0.1,
            diffusion_number: 0.1,
            ledger: DissolvedLedger::default(),
        }
    }

    /// The solutes for a phase that exchanges gas with this one.
    pub fn laws(&self) -> SoluteTable {
        SoluteTable(self.solutes.clone())
    }

    /// The liquid volume of particle a, m^3 (per metre in 2D).
    fn liquid_volume<const D: usize>(p: &Particles<D>, eps: Option<&[Real]>, a: usize) -> Real {
        let liquid_share = eps.map_or(1.0, |e| 1.0 - e[a]);
        liquid_share * p.mass[a] / p.density[a]
    }

    fn carries<const D: usize>(&self, p: &Particles<D>, a: usize) -> bool {
        p.kind[a] == ParticleKind::Fluid && self.solutes[p.material[a] as usize].diffusivity > 0.0
    }

    /// C_a = n_a / V_l,a, mol/m^3 of liquid (0 where no gas is carried).
    fn concentration<const D: usize>(
        &self,
        p: &Particles<D>,
        eps: Option<&[Real]>,
        n: &[Real],
        a: usize,
    ) -> Real {
        if self.carries(p, a) {
            n[a] / Self::liquid_volume(p, eps, a)
        } else {
            0.0
        }
    }

    /// The saturation concentration at particle a, mol/m^3 (NaN: no law).
    pub fn saturation_at<const D: usize>(
        &self,
        p: &Particles<D>,
        eps: Option<&[Real]>,
        temperature: Option<&[Real]>,
        a: usize,
    ) -> Real {
        let m = p.material[a] as usize;
        let Some(law) = self.solutes[m].solubility else {
            return Real::NAN;
        };
        let rho_l = sph_fluid::liquid_density(p.density[a], eps, a);
        let gauge = self.eos[m].pressure(rho_l) - self.background[m];
        let t = temperature.map_or(self.temperature, |t| t[a]);
        law.saturation(t, self.ambient_pressure + gauge)
    }

    /// Moles of each particle holding concentration `c(a)` (mol/m^3 of its
    /// liquid) where it carries dissolved gas, zero elsewhere.
    pub fn moles_for<const D: usize>(
        &self,
        p: &Particles<D>,
        eps: &[Real],
        c: impl Fn(usize) -> Real,
    ) -> Vec<Real> {
        let eps = (!eps.is_empty()).then_some(eps);
        (0..p.len())
            .map(|a| {
                if self.carries(p, a) {
                    c(a) * Self::liquid_volume(p, eps, a)
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// Total dissolved gas over the fluid, mol.
    pub fn total<const D: usize>(p: &Particles<D>) -> Real {
        let Some(n) = p.scalar(DISSOLVED_GAS_FIELD) else {
            return 0.0;
        };
        sph_fluid::SingleProcess.sum(&Self::total_parts(p, n))
    }

    /// The partial sums of the dissolved moles over the bath particles
    /// (`sph_fluid::reduction::chunk_sums`), for a `Reduction` to combine.
    fn total_parts<const D: usize>(p: &Particles<D>, n: &[Real]) -> Vec<Real> {
        sph_fluid::reduction::fluid_chunk_sums(p, n)
    }
}

impl DissolvedGas {
    /// dn/dt into `out` for moles `n`, mol/s.
    fn rate_of<const D: usize>(&self, ctx: &StepContext<D>, n: &[Real], out: &mut [Real]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let eps = p.scalar(GAS_FRACTION_FIELD);
        let eta2 = (self.eta_factor * ctx.h()).powi(2);
        // Per particle once: its volume and its concentration.
        let volume: Vec<Real> = (0..p.len())
            .into_par_iter()
            .map(|a| p.mass[a] / p.density[a])
            .collect();
        let concentration: Vec<Real> = (0..p.len())
            .into_par_iter()
            .map(|a| self.concentration(p, eps, n, a))
            .collect();
        // 4 D_a D_b / (D_a + D_b) per pair of materials, once per call:
        // no division in the pair loop. Zero where either carries none.
        let nm = self.solutes.len();
        let pair_d: Vec<Real> = (0..nm * nm)
            .map(|k| {
                let (da, db) = (
                    self.solutes[k / nm].diffusivity,
                    self.solutes[k % nm].diffusivity,
                );
                if da > 0.0 && db > 0.0 {
                    4.0 * da * db / (da + db)
                } else {
                    0.0
                }
            })
            .collect();
        out.par_iter_mut().enumerate().for_each(|(a, out_a)| {
            if !self.carries(p, a) {
                return;
            }
            let row = &pair_d[p.material[a] as usize * nm..][..nm];
            let pairs = nl.of(a);
            let mut sum = 0.0;
            for k in 0..pairs.len() {
                let b = pairs.index[k] as usize;
                if p.kind[b] != ParticleKind::Fluid {
                    continue;
                }
                let d_ab = row[p.material[b] as usize];
                if d_ab <= 0.0 {
                    continue;
                }
                let r2 = ctx.r_ab(a, b).norm_squared();
                sum += volume[b]
                    * d_ab
                    * (concentration[a] - concentration[b])
                    * pairs.grad_factor[k]
                    * r2
                    / (r2 + eta2);
            }
            *out_a = volume[a] * sum;
        });
    }
}

impl<const D: usize> ScalarTransport<D> for DissolvedGas {
    fn field(&self) -> FieldId {
        DISSOLVED_GAS_FIELD
    }

    /// Reads wall particles only as neighbours of fluid particles.
    fn reads_wall_wall_pairs(&self, _: &sph_fluid::Particles<D>) -> bool {
        false
    }

    fn rate(&self, ctx: &StepContext<D>, out: &mut [Real]) {
        if let Some(n) = ctx.particles.scalar(DISSOLVED_GAS_FIELD) {
            self.rate_of(ctx, n, out);
        }
    }

    /// One explicit step: the field is out of the particles while it runs.
    fn integrate(&mut self, ctx: &StepContext<D>, values: &mut [Real], dt: Real) -> usize {
        let mut rate = vec![0.0; values.len()];
        self.rate_of(ctx, values, &mut rate);
        values
            .par_iter_mut()
            .zip(rate.par_iter())
            .for_each(|(v, r)| *v += dt * r);
        1
    }

    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<Real> {
        let d_max = self
            .solutes
            .iter()
            .map(|s| s.diffusivity)
            .fold(0.0, Real::max);
        (d_max > 0.0).then(|| self.diffusion_number * ctx.h() * ctx.h() / d_max)
    }

    /// The concentration and the supersaturation, for the frames and for
    /// the models that read them.
    fn update_derived(&self, p: &mut Particles<D>) {
        let Some(n) = p.scalar(DISSOLVED_GAS_FIELD) else {
            return;
        };
        let eps = p.scalar(GAS_FRACTION_FIELD);
        let temperature = p.scalar(TEMPERATURE);
        let (c, s): (Vec<Real>, Vec<Real>) = (0..p.len())
            .into_par_iter()
            .map(|a| {
                if !self.carries(p, a) {
                    return (0.0, 0.0);
                }
                let c = self.concentration(p, eps, n, a);
                let sat = self.saturation_at(p, eps, temperature, a);
                let s = if sat > 0.0 { c / sat - 1.0 } else { 0.0 };
                (c, s)
            })
            .unzip();
        for (name, values) in [
            (DISSOLVED_CONCENTRATION_FIELD, c),
            (SUPERSATURATION_FIELD, s),
        ] {
            p.set_scalar(name, values);
        }
    }

    /// Adds the sources, and what they hand in to the ledger.
    fn accept_sources(
        &mut self,
        ctx: &StepContext<D>,
        values: &mut [Real],
        rate: &[Real],
        dt: Real,
    ) {
        let fed = crate::source::add_to_bath(ctx.particles, values, rate, dt);
        // This process's share; the diagnostics reduce it.
        self.ledger.fed += fed;
    }

    fn diagnostics(&self, ctx: &StepContext<D>) -> Vec<(String, Real)> {
        let p = ctx.particles;
        let total = p
            .scalar(DISSOLVED_GAS_FIELD)
            .map_or(0.0, |n| ctx.reduction.sum(&Self::total_parts(p, n)));
        // The ledger holds this process's flows: reduced like the stock.
        let (initial, fed) = (
            ctx.reduction.sum(&[self.ledger.initial]),
            ctx.reduction.sum(&[self.ledger.fed]),
        );
        vec![
            ("dissolved_gas [mol]".into(), total),
            ("dissolved_fed [mol]".into(), fed),
            ("dissolved_ledger_error [mol]".into(), total - initial - fed),
        ]
    }

    fn save_state(&self) -> Result<Vec<u8>, String> {
        bincode::serde::encode_to_vec(self.ledger, bincode::config::standard())
            .map_err(|e| format!("dissolved-gas state not encodable: {e}"))
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let (ledger, _): (DissolvedLedger, usize) =
            bincode::serde::decode_from_slice(bytes, bincode::config::standard())
                .map_err(|e| format!("dissolved-gas state unreadable: {e}"))?;
        self.ledger = ledger;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn henry_and_sieverts_laws() {
        let henry = Solubility {
            law: SolubilityLaw::Henry,
            constant: 2e-4,
            reference_temperature: None,
            dissolution_enthalpy: 0.0,
        };
        assert!((henry.saturation(1800.0, 1e5) - 20.0).abs() < 1e-12);
        let sieverts = Solubility {
            law: SolubilityLaw::Sieverts,
            constant: 0.5,
            reference_temperature: Some(1873.0),
            dissolution_enthalpy: 0.0,
        };
        // Doubling the pressure raises C_sat by sqrt(2).
        let ratio = sieverts.saturation(1873.0, 2e5) / sieverts.saturation(1873.0, 1e5);
        assert!((ratio - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn van_t_hoff_temperature_dependence() {
        let law = Solubility {
            law: SolubilityLaw::Henry,
            constant: 1e-4,
            reference_temperature: Some(1800.0),
            dissolution_enthalpy: 50e3,
        };
        assert!((law.saturation(1800.0, 1e5) - 10.0).abs() < 1e-12);
        // ln(K2/K1) = -dH/R (1/T2 - 1/T1).
        let expect = 10.0 * (-50e3 / R_GAS * (1.0 / 1900.0 - 1.0 / 1800.0)).exp();
        assert!((law.saturation(1900.0, 1e5) - expect).abs() < 1e-12 * expect);
        assert!(
            law.saturation(1900.0, 1e5) > 10.0,
            "endothermic: more soluble hot"
        );
    }
}
