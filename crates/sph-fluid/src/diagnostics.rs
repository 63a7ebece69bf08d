//! Global measures of the fluid, for diagnostics.csv and the validation cases.

use crate::{ParticleKind, Particles, Real, Vector};
use rayon::prelude::*;

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics<const D: usize> {
    pub fluid_particles: usize,
    /// J (per metre of depth in 2D)
    pub kinetic_energy: Real,
    /// kg
    pub mass: Real,
    /// kg m/s
    pub momentum: Vector<D>,
    /// m/s
    pub max_speed: Real,
    /// max |rho / rho0 - 1|
    pub max_density_deviation: Real,
}

impl<const D: usize> Diagnostics<D> {
    /// Sums over fluid particles in a fixed order (reproducible).
    pub fn measure(p: &Particles<D>, rho0: &[Real]) -> Self {
        // Fixed chunks summed in order: the totals do not depend on the thread count.
        const CHUNK: usize = 4096;
        let per: Vec<(Real, Real, Vector<D>, Real, Real, usize)> = (0..p.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut acc = (0.0, 0.0, Vector::<D>::zeros(), 0.0, 0.0, 0usize);
                for a in c * CHUNK..((c + 1) * CHUNK).min(p.len()) {
                    if p.kind[a] == ParticleKind::Fluid {
                        let m = p.mass[a];
                        let v = p.velocity[a];
                        acc.0 += 0.5 * m * v.norm_squared();
                        acc.1 += m;
                        acc.2 += v * m;
                        acc.3 = Real::max(acc.3, v.norm());
                        let r0 = rho0[p.material[a] as usize];
                        acc.4 = Real::max(acc.4, (p.density[a] / r0 - 1.0).abs());
                        acc.5 += 1;
                    }
                }
                acc
            })
            .collect();
        let mut d = Self {
            fluid_particles: 0,
            kinetic_energy: 0.0,
            mass: 0.0,
            momentum: Vector::<D>::zeros(),
            max_speed: 0.0,
            max_density_deviation: 0.0,
        };
        for (ke, m, mom, vmax, dev, n) in per {
            d.kinetic_energy += ke;
            d.mass += m;
            d.momentum += mom;
            d.max_speed = d.max_speed.max(vmax);
            d.max_density_deviation = d.max_density_deviation.max(dev);
            d.fluid_particles += n;
        }
        d
    }
}
