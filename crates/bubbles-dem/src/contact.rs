//! Soft-sphere contacts: a linear spring-dashpot on the overlap delta,
//! F_n = (k_n delta + eta_n d(delta)/dt) n while delta > 0 (and, between
//! foam bubbles, which cohere, within a small gap), with
//!
//!   beta = ln e / sqrt(ln^2 e + pi^2),  eta_n = -2 beta sqrt(m* k_n),
//!   t_c = pi / sqrt(k_n/m* - (eta_n / 2 m*)^2),
//!
//! e the restitution and m* the pair's reduced effective mass (each
//! bubble's added mass C_A rho_l V: its gas is negligible).
//!
//! The stiffness is the bubbles' own, not a numerical knob, because the
//! contact time it gives decides coalescence. Two bubbles pressed together
//! by delta flatten over a disc of radius a with a^2 ~ 2 R* delta (R* the
//! reduced radius r_i r_j / (r_i + r_j)), across which the Laplace excess
//! sigma (1/r_i + 1/r_j) = sigma / R* pushes them apart:
//! F = pi a^2 sigma / R* = 2 pi sigma delta, so k_n = 2 pi sigma (3D,
//! N/m), whatever the sizes. In 2D (cylinders of unit depth) the flat is a
//! strip of width 2a and F/L = 2 sigma sqrt(2 delta / R*), a law of
//! exponent 1/2; the linear spring takes its secant at delta = R*/8,
//! k_n = 8 sigma / R* (N/m per metre). A wall is a bubble of infinite
//! radius: R* = r.

use serde::{Deserialize, Serialize};
use sph_fluid::Real;
use sph_kernels::by_dimension;
use std::f64::consts::PI;

/// beta of the damping, from the restitution e in (0, 1].
pub fn damping_ratio(restitution: Real) -> Real {
    let l = restitution.ln();
    l / (l * l + PI * PI).sqrt()
}

/// A linear spring-dashpot between two spheres (or a sphere and a wall).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpringDashpot {
    /// k_n, N/m (per metre in 2D).
    pub stiffness: Real,
    /// eta_n, kg/s (per metre in 2D).
    pub damping: Real,
}

impl SpringDashpot {
    /// The spring k and the dashpot that gives restitution e at reduced
    /// mass m* (kg).
    pub fn new(stiffness: Real, restitution: Real, reduced_mass: Real) -> Self {
        let damping = -2.0 * damping_ratio(restitution) * (reduced_mass * stiffness).sqrt();
        Self { stiffness, damping }
    }

    /// The normal force along n on the sphere, N, at overlap `delta` (m)
    /// and normal approach speed `approach` (m/s, > 0 closing).
    pub fn force(&self, delta: Real, approach: Real) -> Real {
        self.stiffness * delta + self.damping * approach
    }

    /// The contact time t_c of a free collision at reduced mass m*, s.
    pub fn contact_time(&self, reduced_mass: Real) -> Real {
        let w2 = self.stiffness / reduced_mass - (self.damping / (2.0 * reduced_mass)).powi(2);
        PI / w2.max(0.0).sqrt()
    }
}

/// The bubbles' own contact stiffness, N/m (per metre in 2D): 2 pi sigma
/// in 3D, 8 sigma / R* in 2D (module docs), at surface tension sigma (N/m)
/// and reduced radius R* (m).
pub fn laplace_stiffness<const D: usize>(surface_tension: Real, reduced_radius: Real) -> Real {
    by_dimension::<D, _>(
        8.0 * surface_tension / reduced_radius,
        2.0 * PI * surface_tension,
    )
}

/// r_i r_j / (r_i + r_j), m.
pub fn reduced(a: Real, b: Real) -> Real {
    a * b / (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_collision_has_its_damping_and_contact_time() {
        // m* = 1, k = 1e5, e = 0.5 -> eta = 136.26, t_c = 1.0174e-2 s.
        let c = SpringDashpot::new(1.0e5, 0.5, 1.0);
        assert!((c.damping - 136.26).abs() < 0.01, "{}", c.damping);
        assert!((c.contact_time(1.0) - 1.0174e-2).abs() < 1e-6);
    }

    #[test]
    fn an_integrated_head_on_collision_returns_the_restitution() {
        // Two unit masses (m* = 1/2) meet at 1 m/s relative speed; the
        // velocity-Verlet integration at t_c/200 of the linear law.
        let m = 1.0;
        let mstar = 0.5 * m;
        let c = SpringDashpot::new(1.0e5, 0.5, mstar);
        let tc = c.contact_time(mstar);
        let dt = tc / 2000.0;
        let (mut x, mut v) = (0.0_f64, 1.0_f64); // overlap and approach speed
        let (mut t, mut a) = (0.0, 0.0);
        while x >= 0.0 {
            v += 0.5 * dt * a;
            x += dt * v;
            a = -c.force(x, v) / mstar;
            v += 0.5 * dt * a;
            t += dt;
        }
        assert!((-v - 0.5).abs() < 2e-3, "restitution {}", -v);
        assert!((t / tc - 1.0).abs() < 2e-3, "contact time {t} vs {tc}");
    }

    #[test]
    fn stiffness_from_surface_tension() {
        assert!((laplace_stiffness::<3>(0.45, 0.0025) - 2.0 * PI * 0.45).abs() < 1e-15);
        assert!((laplace_stiffness::<2>(0.45, 0.0025) - 1440.0).abs() < 1e-9);
    }
}
