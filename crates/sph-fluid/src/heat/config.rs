//! The heat model's configuration (`[heat]` in a scene): the keys of eq 7
//! with their defaults, and the per-material thermal properties it needs.

use super::conduction::ConductionEq7;
use super::enthalpy::ThermalMaterial;
use crate::Real;
use crate::config::{ConfigError, finite_positive};
use serde::{Deserialize, Serialize};

/// Heat transfer with latent heat (eq 7-8); off when a run has none.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeatConfig {
    /// eta = eta_factor h in eq 7's denominator (0.1: eta^2 = 0.01 h^2), 1.
    #[serde(default = "default_eta_factor")]
    pub eta_factor: Real,
    /// Sub-cycle conduction when its explicit limit is below the flow step
    /// (else the conduction limit joins the flow step's minimum).
    #[serde(default = "yes")]
    pub sub_cycle: bool,
    /// Heat the fluid by the viscous dissipation of eq 4's viscous term.
    #[serde(default)]
    pub viscous_heating: bool,
}

fn default_eta_factor() -> Real {
    0.1
}

fn yes() -> bool {
    true
}

impl Default for HeatConfig {
    fn default() -> Self {
        Self {
            eta_factor: default_eta_factor(),
            sub_cycle: true,
            viscous_heating: false,
        }
    }
}

/// mu(solid) / mu(melt) when a material gives none but has a latent heat:
/// enough for a frozen shell to act as a near-rigid layer.
pub const DEFAULT_SOLID_VISCOSITY_RATIO: Real = 1e5;

impl HeatConfig {
    /// Range checks of the section's own keys.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite_positive("eta_factor", self.eta_factor, "eta_factor")
    }

    /// Eq 7 with these settings over `materials` (indexed like the fluid's
    /// material table) whose melt viscosities are `melt_viscosity`, Pa s.
    pub fn conduction(
        &self,
        materials: Vec<ThermalMaterial>,
        melt_viscosity: Vec<Real>,
    ) -> ConductionEq7 {
        let mut c = ConductionEq7::new(materials, melt_viscosity, self.eta_factor, self.sub_cycle);
        c.viscous_heating = self.viscous_heating;
        c
    }
}

impl ThermalMaterial {
    /// A material from its property tables, `(T, value)` nodes (one node:
    /// constant), with the solidification viscosity ratio defaulting to
    /// `DEFAULT_SOLID_VISCOSITY_RATIO` when it has a latent heat, else 1.
    pub fn from_properties(
        conductivity: Vec<(Real, Real)>,
        heat_capacity: Vec<(Real, Real)>,
        latent_heat: Real,
        solidus: Option<Real>,
        liquidus: Option<Real>,
        solid_viscosity_ratio: Option<Real>,
    ) -> Self {
        Self {
            conductivity,
            heat_capacity,
            latent_heat,
            solidus: solidus.unwrap_or(0.0),
            liquidus: liquidus.unwrap_or(0.0),
            solid_viscosity_ratio: solid_viscosity_ratio.unwrap_or(if latent_heat > 0.0 {
                DEFAULT_SOLID_VISCOSITY_RATIO
            } else {
                1.0
            }),
        }
    }
}

impl ConductionEq7 {
    /// The heat fields of a new run: `temperature` (K, NaN where a wall is
    /// insulated), the enthalpy from it where it evolves (`evolving`: fluid,
    /// pellets and conducting solids; NaN on walls held at a temperature or
    /// insulated), and the walls' prescribed heat flux, W/m^2, when any is
    /// non-zero.
    pub fn set_initial_fields<const D: usize>(
        &self,
        p: &mut crate::Particles<D>,
        temperature: &[Real],
        evolving: &[bool],
        wall_heat_flux: Vec<Real>,
    ) {
        use super::conduction::{ENTHALPY, TEMPERATURE, WALL_HEAT_FLUX};
        let ti = p.add_scalar(TEMPERATURE);
        p.scalars[ti].values.copy_from_slice(temperature);
        let hi = p.add_scalar(ENTHALPY.0);
        let enthalpy: Vec<Real> = temperature
            .iter()
            .enumerate()
            .map(|(a, &t)| match (p.kind[a], evolving[a]) {
                (crate::ParticleKind::Boundary, false) => Real::NAN,
                _ => self.curve(p.material[a] as usize).enthalpy(t),
            })
            .collect();
        p.scalars[hi].values = enthalpy;
        if wall_heat_flux.iter().any(|&q| q != 0.0) {
            let fi = p.add_scalar(WALL_HEAT_FLUX);
            p.scalars[fi].values = wall_heat_flux;
        }
    }
}
