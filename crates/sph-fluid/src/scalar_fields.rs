//! The optional per-particle scalars a run's models add (enthalpy, gas
//! moles, ...), found by their `FieldId` through a table of slots: a model
//! asks for a field once per step or per particle loop, and the answer is an
//! index, not a search by name.

use crate::Real;
use crate::fields::{COUNT, FieldId};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One optional scalar carried by every particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScalarField {
    /// Which field of the vocabulary (fixed once added); written as
    /// `name`, the key it has always had.
    #[serde(rename = "name")]
    id: FieldId,
    /// One value per particle, in the field's unit (`FieldId::unit`).
    pub values: Vec<Real>,
}

impl ScalarField {
    /// Which field it is.
    pub fn id(&self) -> FieldId {
        self.id
    }
    /// Its name (VTU frames, snapshots).
    pub fn name(&self) -> &'static str {
        self.id.name()
    }
}

/// No slot.
const ABSENT: u8 = u8::MAX;
// Every index of a field fits its slot.
const _: () = assert!(COUNT < ABSENT as usize);

/// The scalars of a run in the order the models added them (the order of
/// the VTU arrays), with each field's slot.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarFields {
    fields: Vec<ScalarField>,
    /// slot[id] = the field's index in `fields`, or `ABSENT`.
    slot: [u8; COUNT],
}

impl Default for ScalarFields {
    fn default() -> Self {
        Self {
            fields: Vec::new(),
            slot: [ABSENT; COUNT],
        }
    }
}

impl ScalarFields {
    /// Number of fields carried.
    pub fn len(&self) -> usize {
        self.fields.len()
    }

    /// True when no model added a field (a pure-fluid scene).
    pub fn is_empty(&self) -> bool {
        self.fields.is_empty()
    }

    /// The index of `id` among the fields, if carried.
    #[inline(always)]
    pub fn position(&self, id: FieldId) -> Option<usize> {
        let s = self.slot[id.index()];
        (s != ABSENT).then_some(s as usize)
    }

    /// Field `id`, if carried.
    #[inline(always)]
    pub fn get(&self, id: FieldId) -> Option<&ScalarField> {
        self.position(id).map(|i| &self.fields[i])
    }

    /// The values of field `id`, mutable, if carried.
    pub fn get_mut(&mut self, id: FieldId) -> Option<&mut Vec<Real>> {
        self.position(id).map(|i| &mut self.fields[i].values)
    }

    /// The values of the field at index `i`, mutable. Only the values are
    /// handed out mutably: a field's id, and so the slot table, stay fixed.
    pub fn values_mut(&mut self, i: usize) -> &mut Vec<Real> {
        &mut self.fields[i].values
    }

    /// Adds field `id` with `values` unless carried already; returns its index.
    pub fn add(&mut self, id: FieldId, values: impl FnOnce() -> Vec<Real>) -> usize {
        if let Some(i) = self.position(id) {
            return i;
        }
        self.slot[id.index()] = self.fields.len() as u8;
        self.fields.push(ScalarField {
            id,
            values: values(),
        });
        self.fields.len() - 1
    }

    /// The fields, in the order they were added.
    pub fn iter(&self) -> std::slice::Iter<'_, ScalarField> {
        self.fields.iter()
    }

    /// Every field's values, mutable, in order.
    pub fn values_iter_mut(&mut self) -> impl Iterator<Item = &mut Vec<Real>> {
        self.fields.iter_mut().map(|f| &mut f.values)
    }

    /// The first field added, if any.
    pub fn first(&self) -> Option<&ScalarField> {
        self.fields.first()
    }
}

impl std::ops::Index<usize> for ScalarFields {
    type Output = ScalarField;
    fn index(&self, i: usize) -> &ScalarField {
        &self.fields[i]
    }
}

impl<'a> IntoIterator for &'a ScalarFields {
    type Item = &'a ScalarField;
    type IntoIter = std::slice::Iter<'a, ScalarField>;
    fn into_iter(self) -> Self::IntoIter {
        self.fields.iter()
    }
}

/// Written as the list of (name, values), as before the slots existed, so
/// checkpoints keep their format.
impl Serialize for ScalarFields {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.fields.serialize(s)
    }
}

/// Read back with the slots rebuilt; a field named twice is a corrupt file.
impl<'de> Deserialize<'de> for ScalarFields {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        let fields = Vec::<ScalarField>::deserialize(d)?;
        let mut out = Self::default();
        for f in fields {
            if out.position(f.id).is_some() {
                return Err(serde::de::Error::custom(format!(
                    "particle field `{}` appears twice",
                    f.id
                )));
            }
            let values = f.values;
            out.add(f.id, || values);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{ENTHALPY, GAS_MOLES, TEMPERATURE};

    #[test]
    fn slots_find_the_fields_in_any_order() {
        let mut s = ScalarFields::default();
        assert_eq!(s.add(GAS_MOLES, || vec![1.0]), 0);
        assert_eq!(s.add(ENTHALPY, || vec![2.0]), 1);
        assert_eq!(s.add(GAS_MOLES, || vec![9.0]), 0, "added once");
        assert_eq!(s.get(ENTHALPY).map(|f| f.values[0]), Some(2.0));
        assert_eq!(s.get(GAS_MOLES).map(|f| f.values[0]), Some(1.0));
        assert!(s.get(TEMPERATURE).is_none());
        let names: Vec<&str> = s.iter().map(|f| f.name()).collect();
        assert_eq!(names, ["gas_moles", "enthalpy"]);
    }

    #[test]
    fn round_trips_and_refuses_a_field_named_twice() {
        let mut s = ScalarFields::default();
        s.add(TEMPERATURE, || vec![300.0, 301.0]);
        s.add(ENTHALPY, || vec![1.0, 2.0]);
        let json = serde_json::to_string(&s).unwrap();
        let back: ScalarFields = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.position(ENTHALPY), Some(1));
        let twice = r#"[{"name":"enthalpy","values":[1.0]},{"name":"enthalpy","values":[2.0]}]"#;
        let err = serde_json::from_str::<ScalarFields>(twice).unwrap_err();
        assert!(
            err.to_string().contains("`enthalpy` appears twice"),
            "{err}"
        );
        let unknown = r#"[{"name":"entalpy","values":[1.0]}]"#;
        let err = serde_json::from_str::<ScalarFields>(unknown).unwrap_err();
        assert!(
            err.to_string().contains("unknown particle field `entalpy`"),
            "{err}"
        );
    }
}
