//! Thermal buoyancy in the Boussinesq approximation: a fluid particle of a
//! material with expansion coefficient beta feels the body force
//! -beta (T - T_ref) g on top of gravity, so a bath chilled by cold pellets
//! sinks beside them and a heated wall drives natural convection.
//!
//! Why Boussinesq and not a temperature-dependent reference density in the
//! equation of state: with rho0(T) a particle of fixed mass would have to
//! change its volume, the pressure would carry the thermal density change
//! (beta dT ~ 1e-2) on top of the weakly-compressible bath's own numerical
//! compression (g H / c0^2 ~ 1e-2, the same size), and the density
//! diffusion would have to act on rho / rho0(T) or erase the stratification.
//! The body force leaves mass, density and the equation of state alone; it
//! holds while beta dT << 1 (slag: beta ~ 1e-4 /K, 500 K of chill: 5 %).
//! The walls' and pellets' pressure extrapolation (walls.rs) still uses g
//! alone, an error of beta dT in the wall pressure's hydrostatic part.

use super::conduction::TEMPERATURE;
use crate::{ForceContributor, Real, StepContext, Vector, role};
use rayon::prelude::*;

/// The Boussinesq body force -beta (T - T_ref) g on fluid particles.
#[derive(Clone, Debug, PartialEq)]
pub struct ThermalBuoyancy<const D: usize> {
    /// Gravitational acceleration, m/s^2.
    pub g: Vector<D>,
    /// Volumetric thermal expansion coefficient beta per material, 1/K.
    pub expansion: Vec<Real>,
    /// The temperature at which the materials have their `density`, K.
    pub reference_temperature: Real,
}

impl<const D: usize> ThermalBuoyancy<D> {
    /// `None` when no material expands or there is no gravity: a scene
    /// without the model pays nothing for it.
    pub fn new(g: Vector<D>, expansion: Vec<Real>, reference_temperature: Real) -> Option<Self> {
        (g.norm() > 0.0 && expansion.iter().any(|&b| b != 0.0)).then_some(Self {
            g,
            expansion,
            reference_temperature,
        })
    }
}

impl<const D: usize> ForceContributor<D> for ThermalBuoyancy<D> {
    fn name(&self) -> &'static str {
        "thermal_buoyancy"
    }

    /// A per-particle force: it reads no pairs.
    fn reads_wall_wall_pairs(&self, _: &crate::Particles<D>) -> bool {
        false
    }

    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let acts_on = self.acts_on();
        let p = ctx.particles;
        let Some(t) = p.scalar(TEMPERATURE) else {
            return;
        };
        let eps = p.scalar(crate::GAS_FRACTION_FIELD);
        let materials = &ctx.config.materials;
        acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
            if role(acts_on, p.kind[a]).is_none() {
                return;
            }
            let m = p.material[a] as usize;
            let beta = self.expansion[m];
            if beta == 0.0 {
                return;
            }
            // On the same weighing density as gravity (gravity.rs).
            let rho = p.density[a];
            let w = crate::weight_density(rho, eps, a, materials[m].density) / rho;
            *acc_a -= self.g * (beta * (t[a] - self.reference_temperature) * w);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_expansion_or_no_gravity_builds_nothing() {
        let g = Vector::<2>::new(0.0, -9.81);
        assert!(ThermalBuoyancy::new(g, vec![0.0, 0.0], 300.0).is_none());
        assert!(ThermalBuoyancy::new(Vector::<2>::zeros(), vec![1e-4], 300.0).is_none());
        assert!(ThermalBuoyancy::new(g, vec![0.0, 1e-4], 300.0).is_some());
    }
}
