//! Cleary's viscous term of the momentum equation, paper eq 4 (Cleary 1998;
//! Monaghan 2005):
//! dv_a/dt += sum_b m_b xi / (rho_a rho_b) 4 mu_a mu_b / (mu_a + mu_b)
//!            (v_ab . r_ab) / (r_ab^2 + eta^2) grad_a W_ab,
//! with eta^2 = 0.01 h^2. The continuum-consistent factor is xi = D + 2
//! (PHYSICS.md); Cleary's 4.96333 (2D) is a lattice calibration.
//! The pair term is antisymmetric, so momentum is conserved pairwise.

use crate::{ForceContributor, ParticleKind, Real, StepContext, Vector};
use rayon::prelude::*;
use sph_kernels::{Kernel, KernelShape};

#[derive(Clone, Copy, Debug)]
pub struct ClearyViscosityEq4 {
    /// xi, dimensionless.
    pub factor: Real,
    /// Include wall particles (no-slip walls); false gives free-slip walls.
    pub walls_no_slip: bool,
}

impl<const D: usize> ForceContributor<D> for ClearyViscosityEq4 {
    fn name(&self) -> &'static str {
        "viscosity"
    }

    fn add_accelerations(&self, ctx: &StepContext<D>, acc: &mut [Vector<D>]) {
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let mats = &ctx.config.materials;
        let eta2 = ctx.config.eta2();
        acc.par_iter_mut().enumerate().for_each(|(a, acc_a)| {
            if p.kind[a] != ParticleKind::Fluid {
                return;
            }
            let mu_a = mats[p.material[a] as usize].viscosity;
            let mut sum = Vector::<D>::zeros();
            let pairs = nl.of(a);
            for k in 0..pairs.len() {
                let b = pairs.index[k] as usize;
                if !self.walls_no_slip && p.kind[b] == ParticleKind::Boundary {
                    continue;
                }
                let mu_b = mats[p.material[b] as usize].viscosity;
                let mu_sum = mu_a + mu_b;
                if mu_sum <= 0.0 {
                    continue;
                }
                let r = ctx.r_ab(a, b);
                let v_ab = p.velocity[a] - p.velocity[b];
                let mu_pair = 4.0 * mu_a * mu_b / mu_sum;
                let s = p.mass[b] * mu_pair * v_ab.dot(&r)
                    / (p.density[a] * p.density[b] * (r.norm_squared() + eta2));
                sum += r * (s * pairs.grad_factor[k]);
            }
            *acc_a += sum * self.factor;
        });
    }

    fn max_stable_dt(&self, ctx: &StepContext<D>) -> Option<Real> {
        // Morris et al. (1997): dt <= 0.125 h^2 / nu.
        let nu = ctx
            .config
            .materials
            .iter()
            .map(|m| m.kinematic_viscosity())
            .fold(0.0, Real::max);
        let h = ctx.h();
        // The operator's effective viscosity scales with xi / (D + 2).
        let nu_eff = nu * self.factor / (D + 2) as Real;
        (nu > 0.0).then(|| ctx.config.limits.viscous_number * h * h / nu_eff)
    }
}

/// The viscous factor xi that makes the discrete operator exact for simple
/// shear u_x(y) on the initial square/cubic lattice at this h/dx.
///
/// For u = u(y) x, the pair sum of eq 4 gives
/// a_x = -xi nu u'' sum_b V_b s_x^2 s_y^2 F(s) / (s^2 + eta^2),
/// s = r_b - r_a, V_b = dx^D, F = W'(s)/s. In the continuum the sum is
/// -1/(D + 2) (hence xi = D + 2); on a lattice it is a quadrature of that
/// integral whose error does not shrink with dx at fixed h/dx. At h = 1.3 dx
/// (cubic spline, 2D) it gives xi = 4.62: D + 2 = 4 makes the fluid 13 %
/// too inviscid, which the Poiseuille and Couette cases measure; Cleary's
/// 4.96333 is this calibration at a different h/dx.
pub fn lattice_viscous_factor<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    let kernel = Kernel::<K, D>::new(h_over_dx);
    let reach = (kernel.support()).ceil() as i64;
    let eta2 = 0.01 * h_over_dx * h_over_dx;
    let side = (2 * reach + 1) as usize;
    let mut sum = 0.0;
    for code in 0..side.pow(D as u32) {
        let mut s = Vector::<D>::zeros();
        let mut c = code;
        for a in 0..D {
            s[a] = ((c % side) as i64 - reach) as Real;
            c /= side;
        }
        let r2 = s.norm_squared();
        let r = r2.sqrt();
        if r == 0.0 || r >= kernel.support() {
            continue;
        }
        sum += s[0] * s[0] * s[1] * s[1] * kernel.grad_factor(r) / (r2 + eta2);
    }
    -1.0 / sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::{CubicSpline, WendlandC2};

    #[test]
    fn lattice_factor_tends_to_continuum_value() {
        // Near D + 2 at large h/dx (a fine quadrature; eta^2 = 0.01 h^2 adds ~1 %),
        // and above it at the usual h = 1.3 dx (PHYSICS.md: ~4.6 in 2D).
        let xi = lattice_viscous_factor::<CubicSpline, 2>(1.3);
        assert!((4.4..4.8).contains(&xi), "{xi}");
        let xi_fine = lattice_viscous_factor::<CubicSpline, 2>(3.0);
        assert!((xi_fine - 4.0).abs() < 0.1, "{xi_fine}");
        let xi3 = lattice_viscous_factor::<WendlandC2, 3>(3.0);
        assert!((xi3 - 5.0).abs() < 0.15, "{xi3}");
    }
}
