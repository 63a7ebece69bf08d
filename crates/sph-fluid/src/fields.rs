//! The one vocabulary of the per-particle fields the models share: each
//! field's id, its name (as it appears in the VTU frames and snapshots) and
//! its unit. A model adds its field to the particles only when a run uses
//! the model; the id is how the others find it (`Particles::scalar`, an
//! index, not a search by name).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A per-particle scalar field of the shared vocabulary: an index into
/// `ALL`. Stored by its name (checkpoints), so the numbering may change
/// between versions without changing the files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FieldId(u8);

/// What the vocabulary says of one field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// Its id (its place in `ALL`).
    pub id: FieldId,
    /// The name on the particles, in the VTU frames and in scene keys.
    pub name: &'static str,
    /// SI unit of the values (`1`: dimensionless).
    pub unit: &'static str,
    /// What it is, for `run.json` and the docs.
    pub meaning: &'static str,
    /// The model that carries it (`heat`, `gas`, `pellets`).
    pub model: &'static str,
}

impl FieldId {
    /// The vocabulary's entry.
    pub const fn describe(self) -> &'static Field {
        &ALL[self.0 as usize]
    }
    /// The field's name (VTU frames, snapshots, scene keys).
    pub const fn name(self) -> &'static str {
        self.describe().name
    }
    /// The SI unit of its values.
    pub const fn unit(self) -> &'static str {
        self.describe().unit
    }
    /// The field named `name`, if the vocabulary has one.
    pub fn from_name(name: &str) -> Option<Self> {
        find(name).map(|f| f.id)
    }
    /// Its place in `ALL`, 0..COUNT.
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for FieldId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Written as its name, so a checkpoint does not depend on the numbering.
impl Serialize for FieldId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for FieldId {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        let name = String::deserialize(d)?;
        Self::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown particle field `{name}`")))
    }
}

/// Specific enthalpy H, J/kg: the heat model's conserved field (eq 7-8).
pub const ENTHALPY: FieldId = FieldId(0);
/// Temperature T, K, derived from the enthalpy.
pub const TEMPERATURE: FieldId = FieldId(1);
/// Solid fraction f_s, 1, derived from the enthalpy.
pub const SOLID_FRACTION: FieldId = FieldId(2);
/// Dynamic viscosity of a particle where a model sets it (solidification), Pa s.
pub const VISCOSITY: FieldId = FieldId(3);
/// Prescribed heat flux of wall particles into the fluid, W/m^2.
pub const WALL_HEAT_FLUX: FieldId = FieldId(4);
/// Gas carried by a bath particle, mol (per metre of depth in 2D): the
/// continuum gas model's conserved field, and where a reaction puts its gas.
pub const GAS_MOLES: FieldId = FieldId(5);
/// Gas volume fraction eps, 1: the fraction the equation of state sees.
pub const GAS_FRACTION: FieldId = FieldId(6);
/// The continuum gas's part of the gas fraction, 1: present only when both
/// gas models run (gas_fraction.rs).
pub const GAS_FRACTION_CONTINUUM: FieldId = FieldId(7);
/// The discrete bubbles' part of the gas fraction, 1: present only when
/// both gas models run (gas_fraction.rs).
pub const GAS_FRACTION_BUBBLES: FieldId = FieldId(8);
/// Continuum gas held in a bath particle beyond its capacity at the
/// largest gas fraction, mol (per metre of depth in 2D): what the hand-over
/// makes into bubbles (present only with `[bubbles.from_continuum]`).
pub const GAS_EXCESS: FieldId = FieldId(9);
/// Gas dissolved in a bath particle's liquid, mol (per metre of depth in
/// 2D): the dissolved-gas model's conserved field.
pub const DISSOLVED_GAS: FieldId = FieldId(10);
/// Concentration of the dissolved gas in a particle's liquid, mol/m^3.
pub const DISSOLVED_CONCENTRATION: FieldId = FieldId(11);
/// C / C_sat - 1 of the dissolved gas, 1 (0 without a solubility law).
pub const SUPERSATURATION: FieldId = FieldId(12);
/// The pellet a particle belongs to (1, 2, ...; 0: none).
pub const BODY: FieldId = FieldId(13);
/// 1 on the particles of a free-slip wall in a no-slip scene, 0 on every
/// other particle; present only when some wall is free-slip (viscosity.rs).
pub const FREE_SLIP_WALL: FieldId = FieldId(14);

/// How many fields the vocabulary has.
pub const COUNT: usize = 15;

/// Every field of the vocabulary, in id order.
pub const ALL: &[Field; COUNT] = &[
    Field {
        id: ENTHALPY,
        name: "enthalpy",
        unit: "J/kg",
        meaning: "specific enthalpy (NaN on walls held at a temperature or insulated)",
        model: "heat",
    },
    Field {
        id: TEMPERATURE,
        name: "temperature",
        unit: "K",
        meaning: "temperature (NaN on insulated walls)",
        model: "heat",
    },
    Field {
        id: SOLID_FRACTION,
        name: "solid_fraction",
        unit: "1",
        meaning: "solid fraction",
        model: "heat",
    },
    Field {
        id: VISCOSITY,
        name: "viscosity",
        unit: "Pa s",
        meaning: "dynamic viscosity mu_melt R^f_s",
        model: "heat",
    },
    Field {
        id: WALL_HEAT_FLUX,
        name: "wall_heat_flux",
        unit: "W/m^2",
        meaning: "prescribed heat flux into the fluid",
        model: "heat",
    },
    Field {
        id: GAS_MOLES,
        name: "gas_moles",
        unit: "mol",
        meaning: "gas carried (per metre of depth in 2D)",
        model: "gas",
    },
    Field {
        id: GAS_FRACTION,
        name: "gas_fraction",
        unit: "1",
        meaning: "gas volume fraction",
        model: "gas",
    },
    Field {
        id: GAS_FRACTION_CONTINUUM,
        name: "gas_fraction_continuum",
        unit: "1",
        meaning: "gas volume fraction of the continuum gas",
        model: "gas",
    },
    Field {
        id: GAS_FRACTION_BUBBLES,
        name: "gas_fraction_bubbles",
        unit: "1",
        meaning: "gas volume fraction of the discrete bubbles",
        model: "bubbles",
    },
    Field {
        id: GAS_EXCESS,
        name: "gas_excess",
        unit: "mol",
        meaning: "continuum gas held beyond the largest gas fraction (per metre of depth in 2D)",
        model: "gas",
    },
    Field {
        id: DISSOLVED_GAS,
        name: "dissolved_gas",
        unit: "mol",
        meaning: "dissolved gas carried (per metre of depth in 2D)",
        model: "dissolved_gas",
    },
    Field {
        id: DISSOLVED_CONCENTRATION,
        name: "dissolved_concentration",
        unit: "mol/m^3",
        meaning: "dissolved gas per volume of liquid",
        model: "dissolved_gas",
    },
    Field {
        id: SUPERSATURATION,
        name: "supersaturation",
        unit: "1",
        meaning: "dissolved concentration over saturation, less 1",
        model: "dissolved_gas",
    },
    Field {
        id: BODY,
        name: "body",
        unit: "1",
        meaning: "pellet number (0: not a pellet's)",
        model: "pellets",
    },
    Field {
        id: FREE_SLIP_WALL,
        name: "free_slip_wall",
        unit: "1",
        meaning: "1 on a free-slip wall's particles",
        model: "free_slip_walls",
    },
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
            assert_eq!(f.id.index(), i, "{} out of place", f.name);
            assert_eq!(FieldId::from_name(f.name), Some(f.id));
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
