//! The gas fraction when both gas models run: the continuum gas and the
//! discrete bubbles each own a part, and the equation of state sees their
//! sum (`GAS_FRACTION_FIELD`, eq 10).
//!
//! Each model lags its own part (a weakly-compressible particle swells at
//! a bounded rate) and caps it, so each reads back the part it wrote, not
//! the sum. A scene with one gas model has no part fields: that model's
//! part is the gas fraction itself, and it pays for nothing else. The
//! assembly adds both part fields when both models run; their presence is
//! the switch.

use crate::fields::{FieldId, GAS_FRACTION, GAS_FRACTION_BUBBLES, GAS_FRACTION_CONTINUUM};
use crate::{Particles, Real};

/// The gas model a part of the gas fraction belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GasForm {
    /// The continuum gas (gas-continuum).
    Continuum,
    /// The discrete bubbles (bubbles-dem).
    Bubbles,
}

impl GasForm {
    fn own(self) -> FieldId {
        match self {
            GasForm::Continuum => GAS_FRACTION_CONTINUUM,
            GasForm::Bubbles => GAS_FRACTION_BUBBLES,
        }
    }

    fn other(self) -> FieldId {
        match self {
            GasForm::Continuum => GAS_FRACTION_BUBBLES,
            GasForm::Bubbles => GAS_FRACTION_CONTINUUM,
        }
    }
}

/// True when both gas models share the gas fraction.
pub fn gas_fraction_shared<const D: usize>(p: &Particles<D>) -> bool {
    p.scalar(GAS_FRACTION_CONTINUUM).is_some() && p.scalar(GAS_FRACTION_BUBBLES).is_some()
}

/// The part of the gas fraction `form` wrote last: its own field when the
/// two models share, else the gas fraction (None before the first write).
pub fn gas_fraction_part<const D: usize>(p: &Particles<D>, form: GasForm) -> Option<&[Real]> {
    if gas_fraction_shared(p) {
        p.scalar(form.own())
    } else {
        p.scalar(GAS_FRACTION)
    }
}

/// The other model's part where the two share (None: `form` runs alone).
pub fn other_gas_fraction_part<const D: usize>(p: &Particles<D>, form: GasForm) -> Option<&[Real]> {
    if gas_fraction_shared(p) {
        p.scalar(form.other())
    } else {
        None
    }
}

/// Takes `form`'s part out of its field (zeros where none was written),
/// to be written back with `set_gas_fraction_part`.
pub fn take_gas_fraction_part<const D: usize>(p: &mut Particles<D>, form: GasForm) -> Vec<Real> {
    let name = if gas_fraction_shared(p) {
        form.own()
    } else {
        GAS_FRACTION
    };
    let i = p.add_scalar(name);
    let part = std::mem::take(p.scalars.values_mut(i));
    if part.len() == p.len() {
        part
    } else {
        vec![0.0; p.len()]
    }
}

/// Writes `form`'s part of the gas fraction and the sum the equation of
/// state sees.
pub fn set_gas_fraction_part<const D: usize>(p: &mut Particles<D>, form: GasForm, part: Vec<Real>) {
    if !gas_fraction_shared(p) {
        p.set_scalar(GAS_FRACTION, part);
        return;
    }
    let total: Vec<Real> = match p.scalar(form.other()) {
        Some(other) => part.iter().zip(other).map(|(a, b)| a + b).collect(),
        None => part.clone(),
    };
    p.set_scalar(form.own(), part);
    p.set_scalar(GAS_FRACTION, total);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ParticleKind, Vector};

    fn particles(n: usize) -> Particles<2> {
        let mut p = Particles::<2>::default();
        for _ in 0..n {
            let zero = Vector::<2>::zeros();
            p.push(ParticleKind::Fluid, 0, 1.0, zero, zero, 1.0, zero);
        }
        p
    }

    #[test]
    fn one_model_writes_the_gas_fraction_itself() {
        let mut p = particles(2);
        set_gas_fraction_part(&mut p, GasForm::Bubbles, vec![0.1, 0.2]);
        assert_eq!(p.scalar(GAS_FRACTION), Some(&[0.1, 0.2][..]));
        assert_eq!(
            gas_fraction_part(&p, GasForm::Bubbles),
            Some(&[0.1, 0.2][..])
        );
        assert!(p.scalar(GAS_FRACTION_BUBBLES).is_none());
        assert!(other_gas_fraction_part(&p, GasForm::Bubbles).is_none());
    }

    #[test]
    fn two_models_each_read_their_part_and_the_bath_sees_the_sum() {
        let mut p = particles(2);
        p.add_scalar(GAS_FRACTION_CONTINUUM);
        p.add_scalar(GAS_FRACTION_BUBBLES);
        set_gas_fraction_part(&mut p, GasForm::Continuum, vec![0.1, 0.0]);
        set_gas_fraction_part(&mut p, GasForm::Bubbles, vec![0.05, 0.2]);
        assert_eq!(
            gas_fraction_part(&p, GasForm::Continuum),
            Some(&[0.1, 0.0][..])
        );
        assert_eq!(
            gas_fraction_part(&p, GasForm::Bubbles),
            Some(&[0.05, 0.2][..])
        );
        assert_eq!(
            other_gas_fraction_part(&p, GasForm::Bubbles),
            Some(&[0.1, 0.0][..])
        );
        let eps = p.scalar(GAS_FRACTION).unwrap();
        assert!((eps[0] - 0.15).abs() < 1e-15 && (eps[1] - 0.2).abs() < 1e-15);
        // The later write of one part keeps the other's.
        set_gas_fraction_part(&mut p, GasForm::Continuum, vec![0.0, 0.0]);
        assert_eq!(p.scalar(GAS_FRACTION), Some(&[0.05, 0.2][..]));
    }
}
