//! The one vocabulary of the per-particle fields the models share: each
//! field's name (as it appears in the VTU frames and snapshots) and its
//! unit. A model adds its field to the particles only when a run uses the
//! model; these names are how the others find it.

/// A per-particle scalar field of the shared vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The name on the particles, in the VTU frames and in scene keys.
    pub name: &'static str,
    /// SI unit of the values (`1`: dimensionless).
    pub unit: &'static str,
    /// What it is, for `run.json` and the docs.
    pub meaning: &'static str,
    /// The model that carries it (`heat`, `gas`, `pellets`).
    pub model: &'static str,
}

/// Specific enthalpy H, J/kg: the heat model's conserved field (eq 7-8).
pub const ENTHALPY: Field = Field {
    name: "enthalpy",
    unit: "J/kg",
    meaning: "specific enthalpy (NaN on walls held at a temperature or insulated)",
    model: "heat",
};
/// Temperature T, K, derived from the enthalpy.
pub const TEMPERATURE: Field = Field {
    name: "temperature",
    unit: "K",
    meaning: "temperature (NaN on insulated walls)",
    model: "heat",
};
/// Solid fraction f_s, 1, derived from the enthalpy.
pub const SOLID_FRACTION: Field = Field {
    name: "solid_fraction",
    unit: "1",
    meaning: "solid fraction",
    model: "heat",
};
/// Dynamic viscosity of a particle where a model sets it (solidification), Pa s.
pub const VISCOSITY: Field = Field {
    name: "viscosity",
    unit: "Pa s",
    meaning: "dynamic viscosity mu_melt R^f_s",
    model: "heat",
};
/// Prescribed heat flux of wall particles into the fluid, W/m^2.
pub const WALL_HEAT_FLUX: Field = Field {
    name: "wall_heat_flux",
    unit: "W/m^2",
    meaning: "prescribed heat flux into the fluid",
    model: "heat",
};
/// Gas carried by a bath particle, mol (per metre of depth in 2D): the
/// continuum gas model's conserved field, and where a reaction puts its gas.
pub const GAS_MOLES: Field = Field {
    name: "gas_moles",
    unit: "mol",
    meaning: "gas carried (per metre of depth in 2D)",
    model: "gas",
};
/// Gas volume fraction eps, 1: the fraction the equation of state sees.
pub const GAS_FRACTION: Field = Field {
    name: "gas_fraction",
    unit: "1",
    meaning: "gas volume fraction",
    model: "gas",
};
/// The continuum gas's part of the gas fraction, 1: present only when both
/// gas models run (gas_fraction.rs).
pub const GAS_FRACTION_CONTINUUM: Field = Field {
    name: "gas_fraction_continuum",
    unit: "1",
    meaning: "gas volume fraction of the continuum gas",
    model: "gas",
};
/// The discrete bubbles' part of the gas fraction, 1: present only when
/// both gas models run (gas_fraction.rs).
pub const GAS_FRACTION_BUBBLES: Field = Field {
    name: "gas_fraction_bubbles",
    unit: "1",
    meaning: "gas volume fraction of the discrete bubbles",
    model: "bubbles",
};
/// Continuum gas held in a bath particle beyond its capacity at the
/// largest gas fraction, mol (per metre of depth in 2D): what the hand-over
/// makes into bubbles (present only with `[bubbles.from_continuum]`).
pub const GAS_EXCESS: Field = Field {
    name: "gas_excess",
    unit: "mol",
    meaning: "continuum gas held beyond the largest gas fraction (per metre of depth in 2D)",
    model: "gas",
};
/// Gas dissolved in a bath particle's liquid, mol (per metre of depth in
/// 2D): the dissolved-gas model's conserved field.
pub const DISSOLVED_GAS: Field = Field {
    name: "dissolved_gas",
    unit: "mol",
    meaning: "dissolved gas carried (per metre of depth in 2D)",
    model: "dissolved_gas",
};
/// Concentration of the dissolved gas in a particle's liquid, mol/m^3.
pub const DISSOLVED_CONCENTRATION: Field = Field {
    name: "dissolved_concentration",
    unit: "mol/m^3",
    meaning: "dissolved gas per volume of liquid",
    model: "dissolved_gas",
};
/// C / C_sat - 1 of the dissolved gas, 1 (0 without a solubility law).
pub const SUPERSATURATION: Field = Field {
    name: "supersaturation",
    unit: "1",
    meaning: "dissolved concentration over saturation, less 1",
    model: "dissolved_gas",
};
/// The pellet a particle belongs to (1, 2, ...; 0: none).
pub const BODY: Field = Field {
    name: "body",
    unit: "1",
    meaning: "pellet number (0: not a pellet's)",
    model: "pellets",
};

/// Every field of the vocabulary.
pub const ALL: &[Field] = &[
    ENTHALPY,
    TEMPERATURE,
    SOLID_FRACTION,
    VISCOSITY,
    WALL_HEAT_FLUX,
    GAS_MOLES,
    GAS_FRACTION,
    GAS_FRACTION_CONTINUUM,
    GAS_FRACTION_BUBBLES,
    GAS_EXCESS,
    DISSOLVED_GAS,
    DISSOLVED_CONCENTRATION,
    SUPERSATURATION,
    BODY,
];

/// The vocabulary's entry for `name`, if it has one.
pub fn find(name: &str) -> Option<&'static Field> {
    ALL.iter().find(|f| f.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_found() {
        for (i, f) in ALL.iter().enumerate() {
            assert!(
                ALL[..i].iter().all(|g| g.name != f.name),
                "{} twice",
                f.name
            );
            assert_eq!(find(f.name), Some(f));
            assert!(!f.unit.is_empty());
        }
        assert_eq!(find("no_such_field"), None);
    }
}
