//! Soft contact between pellets, and between pellets and walls, on the SPH
//! particles themselves: a pair of particles of two different solids (two
//! pellets, or a pellet and a wall) closer than d = 2 dx pushes apart with
//! a linear spring-dashpot along the line of centres,
//!   f_a = [k (d - r) - c (v_ab . n)] n,  n = r_ab / r,
//! so the sampled volumes (each particle a cell of side dx) stay a film of
//! one bath particle apart: the thinnest film the bath can resolve. (With
//! d = dx the last bath particle between two closing pellets is crushed
//! between two walls: measured, it is shot out at 1.5 m/s and the run stops
//! on its density.) The pair force is antisymmetric (momentum conserving)
//! and central. No tangential friction: the bath's viscosity acts
//! tangentially between close surfaces.
//!
//! Stiffness: k = 50 m |g| / dx per pair, m the lighter of the two bodies
//! (the pellet's own mass against a wall), so that body resting on a single
//! pair compresses it by 2 % of dx (a three-times heavier one by 6 %). With
//! k proportional to the mass, the contact frequency omega^2 = n_face k / m
//! is the same for every body (n_face = N^((D-1)/D) particles on a face of
//! the largest pellet), and so is the step it needs. Damping from a
//! restitution e for a pair carrying its share m / n_face of the body:
//! c = -2 beta sqrt(m k / n_face), beta = ln e / sqrt(ln^2 e + pi^2)
//! (docs/references.md, DEM contacts).

use serde::{Deserialize, Serialize};
use sph_fluid::{Real, Vector};

/// The linear spring-dashpot contact between particles of different solids.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoftContact {
    /// Pairs closer than this touch, m.
    pub distance: Real,
    /// k / m, 1/s^2.
    pub stiffness_per_mass: Real,
    /// Particles on a face of the largest pellet.
    pub n_face: Real,
    /// beta of the restitution (negative).
    pub beta: Real,
    /// The stable step of a body with all its face pairs in contact, s.
    pub max_dt: Real,
}

impl SoftContact {
    /// See the module comment. `counts`: the bodies' particle numbers;
    /// `g`: |gravity| (a floor of 1 m/s^2 keeps contacts stiff without
    /// gravity), m/s^2.
    pub fn for_bodies<const D: usize>(
        dx: Real,
        counts: &[usize],
        g: Real,
        restitution: Real,
    ) -> Self {
        let n_face = counts
            .iter()
            .map(|&n| (n as Real).powf((D as Real - 1.0) / D as Real))
            .fold(1.0, Real::max);
        let stiffness_per_mass = 50.0 * g.max(1.0) / dx;
        let ln_e = restitution.clamp(1e-6, 1.0).ln();
        let beta = ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt();
        // A twentieth of the period 2 pi / omega, omega^2 = n_face k / m.
        let omega = (n_face * stiffness_per_mass).sqrt();
        Self {
            distance: 2.0 * dx,
            stiffness_per_mass,
            n_face,
            beta,
            max_dt: std::f64::consts::TAU / omega / 20.0,
        }
    }

    /// Force on particle a from b, N, for a pair between bodies whose
    /// lighter one has mass `m` (kg); zero when apart.
    #[inline(always)]
    pub fn pair_force<const D: usize>(
        &self,
        r_ab: &Vector<D>,
        v_ab: &Vector<D>,
        m: Real,
    ) -> Vector<D> {
        let r = r_ab.norm();
        if r >= self.distance || r <= 0.0 {
            return Vector::<D>::zeros();
        }
        let n = r_ab / r;
        let k = self.stiffness_per_mass * m;
        let c = -2.0 * self.beta * (m * k / self.n_face).sqrt();
        // The plain linear spring-dashpot: at the end of a contact the
        // dashpot may pull slightly; clamping it would raise the restitution
        // above e (by 10 % at e = 0.5).
        n * (k * (self.distance - r) - c * v_ab.dot(&n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_force_is_antisymmetric_and_repulsive() {
        let c = SoftContact::for_bodies::<2>(0.01, &[100, 100], 9.81, 0.5);
        let r = Vector::<2>::new(0.006, 0.002);
        let v = Vector::<2>::new(-0.1, 0.05);
        let fa = c.pair_force(&r, &v, 1.0);
        let fb = c.pair_force(&(-r), &(-v), 1.0);
        assert!((fa + fb).norm() < 1e-12 * fa.norm());
        assert!(fa.dot(&r) > 0.0);
        assert_eq!(
            c.pair_force(&Vector::<2>::new(0.021, 0.0), &v, 1.0),
            Vector::<2>::zeros()
        );
    }

    /// A body bouncing on one pair returns with restitution e (docs/references.md):
    /// integrate m x'' = f(x) with the pair's own mass share.
    #[test]
    fn restitution_of_one_pair_collision() {
        let e = 0.5;
        let c = SoftContact::for_bodies::<2>(0.01, &[1], 9.81, e);
        let m = 1.0;
        let (mut x, mut v) = (0.0201, -0.2);
        let dt = 1e-6;
        let mut a = c.pair_force(&Vector::<2>::new(0.0, x), &Vector::<2>::new(0.0, v), m)[1] / m;
        for _ in 0..200_000 {
            v += 0.5 * dt * a;
            x += dt * v;
            a = c.pair_force(&Vector::<2>::new(0.0, x), &Vector::<2>::new(0.0, v), m)[1] / m;
            v += 0.5 * dt * a;
            if x > 0.0202 {
                break;
            }
        }
        // Velocity Verlet with ~10^4 steps per contact: within 0.5 %.
        assert!((v / 0.2 - e).abs() < 0.005 * e, "{}", v / 0.2);
    }
}
