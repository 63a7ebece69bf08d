//! How a phase that exchanges gas with the bath's dissolved gas (bubbles
//! that grow or dissolve) learns each material's solubility and
//! diffusivity without knowing the model that carries the gas.

use crate::Real;

/// The dissolved gas's material laws, per material of the fluid's table.
pub trait SoluteLaws: Send + Sync {
    /// The saturation concentration of material `material` at temperature
    /// `temperature` (K) under gas pressure `pressure` (Pa), mol/m^3 of
    /// liquid; None where the material has no solubility law.
    fn saturation(&self, material: usize, temperature: Real, pressure: Real) -> Option<Real>;

    /// The gas's diffusivity in material `material`, m^2/s (0: the
    /// material carries no dissolved gas).
    fn diffusivity(&self, material: usize) -> Real;
}
