//! Moles to volume and volume fraction (the "mol -> m^3 at the local
//! temperature and pressure" of the reaction's gas).

use sph_fluid::Real;

pub use sph_fluid::GAS_CONSTANT;

/// Volume of one mole of ideal gas at `temperature` (K) and absolute
/// `pressure` (Pa), m^3/mol.
#[inline(always)]
pub fn molar_volume(temperature: Real, pressure: Real) -> Real {
    GAS_CONSTANT * temperature / pressure
}

/// eps = V_g / (V_g + V_l): the paper's eps_a = V_a / (V_a + m_a/rho_a).
#[inline(always)]
pub fn volume_fraction(gas_volume: Real, liquid_volume: Real) -> Real {
    if gas_volume <= 0.0 {
        0.0
    } else {
        gas_volume / (gas_volume + liquid_volume)
    }
}

/// The moles that bring `liquid_volume` (m^3) to gas fraction `eps` at
/// `molar_volume` (m^3/mol).
#[inline(always)]
pub fn moles_for_fraction(eps: Real, liquid_volume: Real, molar_volume: Real) -> Real {
    eps / (1.0 - eps) * liquid_volume / molar_volume
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_mole_at_reference_conditions() {
        // docs/references.md: 0.154 m^3/mol at 1873 K and 1 atm.
        let v = molar_volume(1873.0, 101_325.0);
        assert!((v - 0.1537).abs() < 1e-3, "{v}");
        // 22.4 L at 273.15 K.
        assert!((molar_volume(273.15, 101_325.0) - 0.022_414).abs() < 1e-5);
    }

    #[test]
    fn fraction_and_moles_invert() {
        let (vl, vm) = (2e-6, 0.15);
        for eps in [0.0, 0.01, 0.25, 0.6] {
            let n = moles_for_fraction(eps, vl, vm);
            assert!((volume_fraction(n * vm, vl) - eps).abs() < 1e-14);
        }
    }
}
