//! The dissolved-gas model's configuration: the `[dissolved_gas]` section,
//! each `[[material]]`'s `gas_diffusivity` and `solubility`, and each
//! `[[fluid_block]]`'s initial `dissolved_gas` concentration (mol/m^3 of
//! liquid; in `BlockGasKeys`), with their range checks.

use crate::config::default_ambient_pressure;
use crate::dissolved::{DissolvedGas, Solubility, Solute};
use serde::{Deserialize, Serialize};
use sph_fluid::config::{ConfigError, finite_positive};
use sph_fluid::{Material, Real};

/// `[dissolved_gas]`: gas dissolved in the bath (diffusion and solubility).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DissolvedGasConfig {
    /// Pressure above the bath, Pa (the saturation law's gas pressure is
    /// this plus the liquid's gauge pressure).
    #[serde(default = "default_ambient_pressure")]
    pub ambient_pressure: Real,
    /// The temperature of the solubility law without [heat], K.
    #[serde(default)]
    pub temperature: Option<Real>,
}

impl Default for DissolvedGasConfig {
    fn default() -> Self {
        Self {
            ambient_pressure: default_ambient_pressure(),
            temperature: None,
        }
    }
}

/// The dissolved-gas model's keys in a `[[material]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct MaterialSoluteKeys {
    /// D of the dissolved gas in this material, m^2/s (absent or 0: it
    /// does not move through it). Real melts: ~1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gas_diffusivity: Option<Real>,
    /// The saturation law, `{ law = "henry" | "sieverts", constant = K_ref,
    /// reference_temperature = K, dissolution_enthalpy = J/mol }`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solubility: Option<Solubility>,
}

impl MaterialSoluteKeys {
    /// Whether any key is given.
    pub fn any(&self) -> bool {
        self.gas_diffusivity.is_some() || self.solubility.is_some()
    }

    /// Range checks; keys relative to the material's table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(d) = self.gas_diffusivity
            && !(d.is_finite() && d >= 0.0)
        {
            return Err(ConfigError::new(
                "gas_diffusivity",
                format!("must be >= 0 m^2/s, got {d}"),
            ));
        }
        if let Some(s) = &self.solubility {
            finite_positive("solubility.constant", s.constant, "K_ref")?;
            if !s.dissolution_enthalpy.is_finite() {
                return Err(ConfigError::new(
                    "solubility.dissolution_enthalpy",
                    format!("must be finite (J/mol), got {}", s.dissolution_enthalpy),
                ));
            }
            match s.reference_temperature {
                Some(t) => {
                    finite_positive("solubility.reference_temperature", t, "a temperature (K)")?
                }
                None if s.dissolution_enthalpy != 0.0 => {
                    return Err(ConfigError::new(
                        "solubility.reference_temperature",
                        "a dissolution enthalpy needs the temperature (K) where K = constant",
                    ));
                }
                None => {}
            }
        }
        Ok(())
    }

    /// The material's solute.
    pub fn solute(&self) -> Solute {
        Solute {
            diffusivity: self.gas_diffusivity.unwrap_or(0.0),
            solubility: self.solubility,
        }
    }
}

impl DissolvedGasConfig {
    /// Range checks of the section's keys. `with_heat`: the particles carry
    /// a temperature; else a solubility law needs `temperature`.
    pub fn validate(&self, with_heat: bool, any_solubility: bool) -> Result<(), ConfigError> {
        finite_positive(
            "ambient_pressure",
            self.ambient_pressure,
            "the ambient pressure (Pa)",
        )?;
        match (self.temperature, with_heat) {
            (Some(_), true) => Err(ConfigError::new(
                "temperature",
                "with [heat] the solubility takes each particle's temperature: leave this key out",
            )),
            (Some(_), false) if !any_solubility => Err(ConfigError::new(
                "temperature",
                "only a material's `solubility` uses this temperature, and none has one",
            )),
            (Some(t), false) => finite_positive("temperature", t, "a temperature (K)"),
            (None, false) if any_solubility => Err(ConfigError::new(
                "temperature",
                "without [heat], a solubility law needs the bath's `temperature` (K)",
            )),
            _ => Ok(()),
        }
    }

    /// The transport for the fluid `materials` and their keys (same order).
    pub fn transport(&self, materials: &[Material], keys: &[MaterialSoluteKeys]) -> DissolvedGas {
        let mut t = DissolvedGas::new(materials, keys.iter().map(|k| k.solute()).collect());
        t.ambient_pressure = self.ambient_pressure;
        t.temperature = self.temperature.unwrap_or(Real::NAN);
        t
    }

    /// Checks an initial concentration given for a block, mol/m^3.
    pub fn validate_concentration(c: Real) -> Result<(), String> {
        if c.is_finite() && c >= 0.0 {
            Ok(())
        } else {
            Err(format!("must be >= 0 mol/m^3 of liquid, got {c}"))
        }
    }
}
