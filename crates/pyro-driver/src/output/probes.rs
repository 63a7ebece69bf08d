//! Scene-defined probes: point values interpolated from the fluid (Shepard
//! normalised SPH interpolation, eq 1 divided by the kernel sum) and fronts.

use crate::scene::{ProbeQuantity, ProbeSpec};
use sph_fluid::{FluidSystem, ParticleKind, Real, Vector};
use sph_kernels::{Kernel, with_kernel};

/// The probe's current value (NaN where a point probe has no fluid in reach).
pub fn evaluate<const D: usize>(fluid: &FluidSystem<D>, probe: &ProbeSpec) -> Real {
    let p = &fluid.particles;
    match probe.quantity {
        ProbeQuantity::Front => {
            let axis = probe.axis.unwrap_or(0);
            (0..p.len())
                .filter(|&a| p.kind[a] == ParticleKind::Fluid)
                .map(|a| p.position[a][axis])
                .fold(Real::NEG_INFINITY, Real::max)
        }
        q => {
            let at = Vector::<D>::from_iterator(probe.position.clone().unwrap_or_default());
            let field = |a: usize| match q {
                ProbeQuantity::Pressure => p.pressure[a],
                ProbeQuantity::Density => p.density[a],
                _ => p.velocity[a][probe.axis.unwrap_or(0)],
            };
            shepard(fluid, &at, field)
        }
    }
}

/// sum_f (m_f/rho_f) A_f W / sum_f (m_f/rho_f) W over fluid particles.
pub fn shepard<const D: usize>(
    fluid: &FluidSystem<D>,
    at: &Vector<D>,
    field: impl Fn(usize) -> Real,
) -> Real {
    let p = &fluid.particles;
    let cfg = &fluid.config;
    with_kernel!(cfg.kernel, K => {
        let kernel = Kernel::<K, D>::new(cfg.smoothing_length);
        let (mut num, mut den) = (0.0, 0.0);
        for a in 0..p.len() {
            if p.kind[a] != ParticleKind::Fluid {
                continue;
            }
            let r = cfg.domain.displacement(at, &p.position[a]).norm();
            if r < kernel.support() {
                let vw = p.mass[a] / p.density[a] * kernel.w(r);
                num += vw * field(a);
                den += vw;
            }
        }
        if den > 0.0 { num / den } else { Real::NAN }
    })
}
