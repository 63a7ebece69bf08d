//! The pellet model's configuration: `[pellets]` (contact settings) and
//! `[reaction]` (the surface reaction), their defaults and range checks.

use crate::{RateLaw, Reaction};
use serde::{Deserialize, Serialize};
use sph_fluid::Real;
use sph_fluid::config::{ConfigError, finite_positive};

/// `[pellets]`: settings shared by every pellet.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelletConfig {
    /// Coefficient of restitution of pellet-pellet and pellet-wall contacts, 1.
    #[serde(default = "default_restitution")]
    pub restitution: Real,
}

fn default_restitution() -> Real {
    0.5
}

impl Default for PelletConfig {
    fn default() -> Self {
        Self {
            restitution: default_restitution(),
        }
    }
}

impl PelletConfig {
    /// Range checks.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let e = self.restitution;
        if e.is_finite() && e > 0.0 && e <= 1.0 {
            Ok(())
        } else {
            Err(ConfigError::new(
                "restitution",
                format!("must lie in (0, 1], got {e}"),
            ))
        }
    }
}

/// A reaction's starting values, overridden key by key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReactionPreset {
    /// FeO + C -> Fe + CO (`Reaction::carbothermic`).
    Carbothermic,
}

/// Which rate law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RateLawKind {
    /// r = A exp(-E / (R T)) per unit wetted surface.
    Arrhenius,
    /// dn/dt = -k n.
    FirstOrder,
}

/// `[reaction]`: the pellets' surface reaction.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReactionConfig {
    /// Start from a preset's values; the keys below override them.
    #[serde(default)]
    pub preset: Option<ReactionPreset>,
    /// The rate law (arrhenius with a preset when absent).
    #[serde(default)]
    pub law: Option<RateLawKind>,
    /// A, mol/(m^2 s) (arrhenius).
    #[serde(default)]
    pub pre_exponential: Option<Real>,
    /// E, J/mol (arrhenius).
    #[serde(default)]
    pub activation_energy: Option<Real>,
    /// k, 1/s (first_order).
    #[serde(default)]
    pub rate_constant: Option<Real>,
    /// J per mol of reactant, positive when endothermic.
    #[serde(default)]
    pub enthalpy: Option<Real>,
    /// mol of gas per mol of reactant.
    #[serde(default)]
    pub gas_yield: Option<Real>,
    /// mol of reactant per m^3 of pellet.
    #[serde(default)]
    pub reactant_density: Option<Real>,
    /// kg leaving the pellet per mol of gas released (the gas's molar mass).
    #[serde(default)]
    pub gas_molar_mass: Option<Real>,
    /// Pellet materials that react (default: every pellet's).
    #[serde(default)]
    pub materials: Option<Vec<String>>,
    /// Share of the gas made that dissolves in the bath beside the pellet
    /// (needs [dissolved_gas]); the rest is released as gas. 1, default 0.
    #[serde(default)]
    pub dissolved_fraction: Option<Real>,
}

impl ReactionConfig {
    /// The law in force: `law`, or arrhenius with a preset.
    pub fn rate_law(&self) -> Result<RateLawKind, ConfigError> {
        match (self.law, self.preset) {
            (Some(l), _) => Ok(l),
            (None, Some(_)) => Ok(RateLawKind::Arrhenius),
            (None, None) => Err(ConfigError::new(
                "law",
                "give `law` (arrhenius or first_order) or a `preset`",
            )),
        }
    }

    /// Range checks of the section's own keys (whether pellets and a
    /// temperature exist is the scene's to check).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(f) = self.dissolved_fraction
            && !(0.0..=1.0).contains(&f)
        {
            return Err(ConfigError::new(
                "dissolved_fraction",
                format!("must lie in [0, 1], got {f}"),
            ));
        }
        let preset = self.preset.is_some();
        match self.rate_law()? {
            RateLawKind::Arrhenius => {
                if self.rate_constant.is_some() {
                    return Err(ConfigError::new(
                        "rate_constant",
                        "an arrhenius law takes pre_exponential and activation_energy, not rate_constant",
                    ));
                }
                for (key, v) in [
                    ("pre_exponential", self.pre_exponential),
                    ("activation_energy", self.activation_energy),
                ] {
                    match v {
                        Some(v) => finite_positive(key, v, key)?,
                        None if !preset => {
                            return Err(ConfigError::new(
                                key,
                                format!("an arrhenius law needs `{key}`"),
                            ));
                        }
                        None => {}
                    }
                }
            }
            RateLawKind::FirstOrder => match self.rate_constant {
                Some(k) => finite_positive("rate_constant", k, "the rate constant (1/s)")?,
                None => {
                    return Err(ConfigError::new(
                        "rate_constant",
                        "a first_order law needs `rate_constant` (1/s)",
                    ));
                }
            },
        }
        if let Some(h) = self.enthalpy
            && !h.is_finite()
        {
            return Err(ConfigError::new("enthalpy", "must be finite (J/mol)"));
        }
        if let Some(y) = self.gas_yield
            && !(y.is_finite() && y >= 0.0)
        {
            return Err(ConfigError::new(
                "gas_yield",
                format!("must be >= 0, got {y}"),
            ));
        }
        if let Some(m) = self.gas_molar_mass
            && !(m.is_finite() && (0.0..1.0).contains(&m))
        {
            // The heaviest gases are well under 1 kg/mol (UF6: 0.352).
            return Err(ConfigError::new(
                "gas_molar_mass",
                format!("must lie in [0, 1) kg/mol, got {m}"),
            ));
        }
        match self.reactant_density {
            Some(n) => finite_positive("reactant_density", n, "the reactant density (mol/m^3)")?,
            None if !preset => {
                return Err(ConfigError::new(
                    "reactant_density",
                    "needs `reactant_density` (mol/m^3) without a preset",
                ));
            }
            None => {}
        }
        Ok(())
    }

    /// The reaction: the preset's values (or zeros), overridden key by key.
    pub fn reaction(&self) -> Reaction {
        let mut out = match self.preset {
            Some(ReactionPreset::Carbothermic) => Reaction::carbothermic(),
            None => Reaction {
                law: RateLaw::FirstOrder { rate_constant: 0.0 },
                enthalpy: 0.0,
                gas_yield: 1.0,
                reactant_density: 0.0,
                gas_molar_mass: 0.0,
            },
        };
        let (a0, e0) = match out.law {
            RateLaw::Arrhenius {
                pre_exponential,
                activation_energy,
            } => (pre_exponential, activation_energy),
            _ => (0.0, 0.0),
        };
        out.law = match self.law.unwrap_or(RateLawKind::Arrhenius) {
            RateLawKind::Arrhenius => RateLaw::Arrhenius {
                pre_exponential: self.pre_exponential.unwrap_or(a0),
                activation_energy: self.activation_energy.unwrap_or(e0),
            },
            RateLawKind::FirstOrder => RateLaw::FirstOrder {
                rate_constant: self.rate_constant.unwrap_or(0.0),
            },
        };
        if let Some(h) = self.enthalpy {
            out.enthalpy = h;
        }
        if let Some(y) = self.gas_yield {
            out.gas_yield = y;
        }
        if let Some(n) = self.reactant_density {
            out.reactant_density = n;
        }
        if let Some(m) = self.gas_molar_mass {
            out.gas_molar_mass = m;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_is_overridden_key_by_key() {
        let c = ReactionConfig {
            preset: Some(ReactionPreset::Carbothermic),
            law: None,
            pre_exponential: Some(2.0),
            activation_energy: None,
            rate_constant: None,
            enthalpy: None,
            gas_yield: Some(0.5),
            reactant_density: None,
            gas_molar_mass: None,
            materials: None,
            dissolved_fraction: None,
        };
        c.validate().unwrap();
        let r = c.reaction();
        let base = Reaction::carbothermic();
        assert_eq!(r.gas_yield, 0.5);
        assert_eq!(r.enthalpy, base.enthalpy);
        match (r.law, base.law) {
            (
                RateLaw::Arrhenius {
                    pre_exponential,
                    activation_energy,
                },
                RateLaw::Arrhenius {
                    activation_energy: e0,
                    ..
                },
            ) => assert_eq!((pre_exponential, activation_energy), (2.0, e0)),
            _ => panic!("arrhenius expected"),
        }
    }

    #[test]
    fn first_order_needs_its_constant() {
        let mut c: ReactionConfig = toml_free("first_order");
        assert_eq!(c.validate().unwrap_err().key, "rate_constant");
        c.rate_constant = Some(0.1);
        c.reactant_density = Some(1.0);
        c.validate().unwrap();
        assert!(PelletConfig { restitution: 1.5 }.validate().is_err());
    }

    fn toml_free(law: &str) -> ReactionConfig {
        ReactionConfig {
            preset: None,
            law: Some(if law == "first_order" {
                RateLawKind::FirstOrder
            } else {
                RateLawKind::Arrhenius
            }),
            pre_exponential: None,
            activation_energy: None,
            rate_constant: None,
            enthalpy: None,
            gas_yield: None,
            reactant_density: None,
            gas_molar_mass: None,
            materials: None,
            dissolved_fraction: None,
        }
    }
}
