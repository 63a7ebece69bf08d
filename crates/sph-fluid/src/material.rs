//! Per-material constants, selected per particle by its material id.

use crate::Real;
use serde::{Deserialize, Serialize};

/// A fluid (or wall) material of the weakly-compressible model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Name by which scenes refer to the material.
    pub name: String,
    /// Reference density rho0, kg/m^3.
    pub density: Real,
    /// Dynamic viscosity mu, Pa s.
    pub viscosity: Real,
    /// Numerical sound speed c0, m/s (>= 10x the largest flow speed: Mach <= 0.1).
    pub sound_speed: Real,
    /// Tait exponent gamma (7 for liquids, eq 5).
    pub gamma: Real,
    /// Background pressure p_b added to eq 5, Pa. Zero for free-surface
    /// flows; a positive p_b in a closed or periodic domain keeps pressures
    /// positive and so suppresses the tensile instability (particle clumping).
    #[serde(default)]
    pub background_pressure: Real,
    /// The lowest pressure the liquid sustains, Pa (`None`: any tension).
    /// At 0, a free-surface bath has no tension at all: no clumping of
    /// particles stretched apart (the tensile instability), at the cost of
    /// a slightly looser free surface.
    #[serde(default)]
    pub cavitation_pressure: Option<Real>,
}

impl Material {
    /// Kinematic viscosity nu = mu / rho0, m^2/s.
    pub fn kinematic_viscosity(&self) -> Real {
        self.viscosity / self.density
    }
}
