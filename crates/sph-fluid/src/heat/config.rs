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
    /// The temperature at which the materials have their `density`, K:
    /// the reference of thermal buoyancy (buoyancy.rs); required when a
    /// material has a `thermal_expansion`.
    #[serde(default)]
    pub reference_temperature: Option<Real>,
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
            reference_temperature: None,
        }
    }
}

/// mu(solid) / mu(melt) when a material gives none but has a latent heat:
/// enough for a frozen shell to act as a near-rigid layer.
pub const DEFAULT_SOLID_VISCOSITY_RATIO: Real = 1e5;

impl HeatConfig {
    /// Range checks of the section's own keys.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite_positive("eta_factor", self.eta_factor, "eta_factor")?;
        if let Some(t) = self.reference_temperature {
            finite_positive("reference_temperature", t, "the reference temperature (K)")?;
        }
        Ok(())
    }

    /// Thermal buoyancy over `materials` (the fluid's material table), or
    /// `None` when no material expands or there is no gravity. A material
    /// that expands with no `reference_temperature` is an error.
    pub fn buoyancy<const D: usize>(
        &self,
        materials: &[MaterialHeatKeys],
        gravity: crate::Vector<D>,
    ) -> Result<Option<super::ThermalBuoyancy<D>>, ConfigError> {
        let expansion: Vec<Real> = materials
            .iter()
            .map(|m| m.thermal_expansion.unwrap_or(0.0))
            .collect();
        if expansion.iter().all(|&b| b == 0.0) {
            return Ok(None);
        }
        let Some(t_ref) = self.reference_temperature else {
            return Err(ConfigError::new(
                "reference_temperature",
                "a material with `thermal_expansion` needs the temperature at which it has its \
                 `density` (K)",
            ));
        };
        Ok(super::ThermalBuoyancy::new(gravity, expansion, t_ref))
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
    /// `solid_fraction`: per particle, the solid fraction on a pure
    /// substance's melting jump (NaN: from the temperature, solid at the
    /// melting point).
    pub fn set_initial_fields<const D: usize>(
        &self,
        p: &mut crate::Particles<D>,
        temperature: &[Real],
        solid_fraction: &[Real],
        evolving: &[bool],
        wall_heat_flux: Vec<Real>,
    ) {
        use super::conduction::{ENTHALPY, TEMPERATURE, WALL_HEAT_FLUX};
        let ti = p.add_scalar(TEMPERATURE);
        p.scalars.values_mut(ti).copy_from_slice(temperature);
        let hi = p.add_scalar(ENTHALPY);
        let enthalpy: Vec<Real> = temperature
            .iter()
            .enumerate()
            .map(|(a, &t)| match (p.kind[a], evolving[a]) {
                (crate::ParticleKind::Boundary, false) => Real::NAN,
                _ => {
                    let curve = self.curve(p.material[a] as usize);
                    match solid_fraction.get(a) {
                        Some(&fs) if fs.is_finite() => curve.enthalpy_at(t, fs),
                        _ => curve.enthalpy(t),
                    }
                }
            })
            .collect();
        *p.scalars.values_mut(hi) = enthalpy;
        if wall_heat_flux.iter().any(|&q| q != 0.0) {
            p.set_scalar(WALL_HEAT_FLUX, wall_heat_flux);
        }
    }
}

/// A property constant in temperature, or `[[T, value], ...]` with T
/// ascending (K), linear between the nodes and constant beyond them.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Property {
    /// The same value at every temperature.
    Constant(Real),
    /// `[T, value]` nodes, T in K ascending.
    Table(Vec<[Real; 2]>),
}

impl Property {
    /// The `(T, value)` nodes (a constant is one node).
    pub fn nodes(&self) -> Vec<(Real, Real)> {
        match self {
            Property::Constant(v) => vec![(0.0, *v)],
            Property::Table(t) => t.iter().map(|&[a, b]| (a, b)).collect(),
        }
    }

    /// Positive values in `range` at temperatures >= 0 K that increase.
    pub fn validate(&self, key: &str, what: &str, range: (Real, Real)) -> Result<(), ConfigError> {
        let nodes = self.nodes();
        if nodes.is_empty() {
            return Err(ConfigError::new(key, format!("{what}: the table is empty")));
        }
        for (i, &(t, v)) in nodes.iter().enumerate() {
            if !(v.is_finite() && v > 0.0 && t.is_finite() && t >= 0.0) {
                return Err(ConfigError::new(
                    key,
                    format!("{what} must be positive at a temperature >= 0 K, got {v} at {t} K"),
                ));
            }
            if !(range.0..=range.1).contains(&v) {
                return Err(ConfigError::new(
                    key,
                    format!(
                        "{what} {v} at {t} K lies outside [{:e}, {:e}], the range of real materials",
                        range.0, range.1
                    ),
                ));
            }
            if i > 0 && t <= nodes[i - 1].0 {
                return Err(ConfigError::new(
                    key,
                    format!(
                        "{what} table temperatures must increase ({t} K after {} K)",
                        nodes[i - 1].0
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Conductivities a scene may give, W/(m K): up to 50x the best conductor
/// (diamond, ~2e3). A larger value is a typo, and would make conduction so
/// stiff that a run crawls or stops at the step floor. (A tiny one only
/// switches conduction off: validation cases use 1e-9.)
pub const CONDUCTIVITY_RANGE: (Real, Real) = (0.0, 1e5);

/// Specific heats a scene may give, J/(kg K) (hydrogen's ~1.4e4 is the
/// largest of any substance; non-dimensional test set-ups use 1).
pub const HEAT_CAPACITY_RANGE: (Real, Real) = (1e-3, 1e6);

/// The heat model's keys in a `[[material]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct MaterialHeatKeys {
    /// Conductivity k, W/(m K); required with heat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conductivity: Option<Property>,
    /// Specific heat c_p, J/(kg K); required with heat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heat_capacity: Option<Property>,
    /// Latent heat L, J/kg (0: no phase change).
    #[serde(default)]
    pub latent_heat: Real,
    /// Solidus temperature, K; required when `latent_heat` > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solidus: Option<Real>,
    /// Liquidus temperature, K; required when `latent_heat` > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub liquidus: Option<Real>,
    /// mu(fully solid) / mu(melt) of the law mu = mu_melt R^{f_s}, 1
    /// (`DEFAULT_SOLID_VISCOSITY_RATIO` with a latent heat, else 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solid_viscosity_ratio: Option<Real>,
    /// Volumetric thermal expansion coefficient beta, 1/K (thermal
    /// buoyancy, Boussinesq; absent: none). Slag ~1e-4, liquid iron ~1.2e-4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal_expansion: Option<Real>,
}

impl MaterialHeatKeys {
    /// Checks a material's keys for a run with heat; keys relative to the
    /// material's table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let Some(k) = &self.conductivity else {
            return Err(ConfigError::new(
                "",
                "with [heat], every material needs `conductivity` (W/(m K))",
            ));
        };
        k.validate("conductivity", "conductivity", CONDUCTIVITY_RANGE)?;
        let Some(cp) = &self.heat_capacity else {
            return Err(ConfigError::new(
                "",
                "with [heat], every material needs `heat_capacity` (J/(kg K))",
            ));
        };
        cp.validate("heat_capacity", "heat capacity", HEAT_CAPACITY_RANGE)?;
        let l = self.latent_heat;
        if !(l.is_finite() && l >= 0.0) {
            return Err(ConfigError::new(
                "latent_heat",
                format!("must be zero or positive (J/kg), got {l}"),
            ));
        }
        if l > 0.0 {
            let (Some(ts), Some(tl)) = (self.solidus, self.liquidus) else {
                return Err(ConfigError::new(
                    "latent_heat",
                    "a latent heat needs `solidus` and `liquidus` (K)",
                ));
            };
            if !(ts.is_finite() && ts > 0.0 && tl.is_finite() && tl >= ts) {
                return Err(ConfigError::new(
                    "liquidus",
                    format!("need 0 < solidus <= liquidus, got {ts} and {tl}"),
                ));
            }
        }
        if let Some(r) = self.solid_viscosity_ratio
            && !(r.is_finite() && r >= 1.0)
        {
            return Err(ConfigError::new(
                "solid_viscosity_ratio",
                format!("must be >= 1, got {r}"),
            ));
        }
        if let Some(b) = self.thermal_expansion
            && !(b.is_finite() && (0.0..0.1).contains(&b))
        {
            // 0.1 /K would double a density over 10 K: no liquid does that.
            return Err(ConfigError::new(
                "thermal_expansion",
                format!("must lie in [0, 0.1) 1/K, got {b}"),
            ));
        }
        Ok(())
    }

    /// The thermal material these keys describe (after `validate`).
    pub fn material(&self) -> ThermalMaterial {
        ThermalMaterial::from_properties(
            self.conductivity
                .as_ref()
                .map(Property::nodes)
                .unwrap_or_default(),
            self.heat_capacity
                .as_ref()
                .map(Property::nodes)
                .unwrap_or_default(),
            self.latent_heat,
            self.solidus,
            self.liquidus,
            self.solid_viscosity_ratio,
        )
    }
}

/// The heat model's key in a `[[fluid_block]]`, `[[pellet]]` or
/// `[[pellet_packing]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct InitialTemperatureKeys {
    /// Initial temperature, K; required with heat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<Real>,
}

impl InitialTemperatureKeys {
    /// With heat, the temperature is required and positive; without, it
    /// must be absent. `what` names the table in messages (`fluid block`).
    pub fn validate(&self, with_heat: bool, what: &str) -> Result<(), ConfigError> {
        match (self.temperature, with_heat) {
            (Some(t), true) if t.is_finite() && t > 0.0 => Ok(()),
            (Some(t), true) => Err(ConfigError::new(
                "temperature",
                format!("must be a positive temperature in K, got {t}"),
            )),
            (None, true) => Err(ConfigError::new(
                "",
                format!("with [heat], every {what} needs `temperature` (K)"),
            )),
            (Some(_), false) => Err(ConfigError::new(
                "temperature",
                "a temperature needs a [heat] section",
            )),
            (None, false) => Ok(()),
        }
    }
}

/// The heat model's keys in a `[[fluid_block]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BlockHeatKeys {
    /// Initial temperature, K; required with heat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<Real>,
    /// Initial solid fraction, 1, for a block started exactly at a pure
    /// substance's melting point (solid there by default: 1); elsewhere the
    /// solid fraction follows from the temperature.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solid_fraction: Option<Real>,
}

impl BlockHeatKeys {
    /// As `InitialTemperatureKeys::validate`, and a solid fraction in [0, 1]
    /// only with heat.
    pub fn validate(&self, with_heat: bool) -> Result<(), ConfigError> {
        InitialTemperatureKeys {
            temperature: self.temperature,
        }
        .validate(with_heat, "fluid block")?;
        match self.solid_fraction {
            Some(_) if !with_heat => Err(ConfigError::new(
                "solid_fraction",
                "a solid fraction needs a [heat] section",
            )),
            Some(f) if !(0.0..=1.0).contains(&f) => Err(ConfigError::new(
                "solid_fraction",
                format!("must lie in [0, 1], got {f}"),
            )),
            _ => Ok(()),
        }
    }
}

/// The heat model's keys in a `[tank]` or `[[wall]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct WallHeatKeys {
    /// Walls held at this temperature, K (or starting at it, with
    /// `conducting`); insulated when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temperature: Option<Real>,
    /// The walls are a solid that conducts and heats up (needs `temperature`).
    #[serde(default)]
    pub conducting: bool,
    /// Prescribed heat flux into the fluid, W/m^2 (`[[wall]]` only; not
    /// with `temperature`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heat_flux: Option<Real>,
}

impl WallHeatKeys {
    /// Checks a wall's keys; keys relative to the wall's table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(t) = self.temperature
            && !(t.is_finite() && t > 0.0)
        {
            return Err(ConfigError::new(
                "temperature",
                format!("must be a positive temperature in K, got {t}"),
            ));
        }
        if self.conducting && self.temperature.is_none() {
            return Err(ConfigError::new(
                "conducting",
                "a conducting solid needs its initial `temperature` (K)",
            ));
        }
        if let Some(q) = self.heat_flux {
            if !q.is_finite() {
                return Err(ConfigError::new(
                    "heat_flux",
                    format!("must be finite (W/m^2), got {q}"),
                ));
            }
            if self.temperature.is_some() {
                return Err(ConfigError::new(
                    "heat_flux",
                    "a wall has either `temperature` or `heat_flux`, not both",
                ));
            }
        }
        Ok(())
    }
}
