//! Global measures of the fluid, for diagnostics.csv and the validation cases.

use crate::{ParticleKind, Particles, Real, Reduction, Vector};
use rayon::prelude::*;

/// One chunk's (kinetic energy, mass, momentum, max speed, max density
/// deviation, fluid particles).
type Partial<const D: usize> = (Real, Real, Vector<D>, Real, Real, usize);

/// Global measures over the fluid particles at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics<const D: usize> {
    /// Number of fluid particles.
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
    /// Sums over fluid particles in fixed chunks (reproducible for any
    /// thread count), combined by `reduction`.
    pub fn measure(p: &Particles<D>, rho0: &[Real], reduction: &dyn Reduction) -> Self {
        use crate::reduction::CHUNK;
        let per: Vec<Partial<D>> = (0..p.len().div_ceil(CHUNK))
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
        let column = |f: &dyn Fn(&Partial<D>) -> Real| per.iter().map(f).collect::<Vec<Real>>();
        let fold_max =
            |f: &dyn Fn(&Partial<D>) -> Real| reduction.max(per.iter().map(f).fold(0.0, Real::max));
        Self {
            fluid_particles: reduction.sum(&column(&|c| c.5 as Real)) as usize,
            kinetic_energy: reduction.sum(&column(&|c| c.0)),
            mass: reduction.sum(&column(&|c| c.1)),
            momentum: Vector::<D>::from_fn(|k, _| reduction.sum(&column(&|c| c.2[k]))),
            max_speed: fold_max(&|c| c.3),
            max_density_deviation: fold_max(&|c| c.4),
        }
    }
}
