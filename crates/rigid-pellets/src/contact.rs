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
//! Stiffness: k = 50 M_max |g| / dx per pair, so the heaviest pellet resting
//! on a single pair compresses it by 2 % of dx, and piles of a few pellets
//! stay well inside one spacing. Damping from a restitution e for a pair
//! carrying its share m* = M_min / n_face of the lightest body (n_face =
//! N^((D-1)/D) particles on a face): c = -2 beta sqrt(m* k), beta = ln e /
//! sqrt(ln^2 e + pi^2) (REFERENCE.md, DEM contacts).

use serde::{Deserialize, Serialize};
use sph_fluid::{Real, Vector};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoftContact {
    /// Pairs closer than this touch, m.
    pub distance: Real,
    /// N/m per pair (N/m per metre in 2D).
    pub stiffness: Real,
    /// N s/m per pair.
    pub damping: Real,
    /// The stable step of the stiffest body-level contact, s.
    pub max_dt: Real,
}

impl SoftContact {
    /// See the module comment. `masses`: the bodies', kg; `counts`: their
    /// particle numbers; `g`: |gravity| (a floor of 1 m/s^2 keeps contacts
    /// stiff without gravity), m/s^2.
    pub fn for_bodies<const D: usize>(
        dx: Real,
        masses: &[Real],
        counts: &[usize],
        g: Real,
        restitution: Real,
    ) -> Self {
        let m_max = masses.iter().copied().fold(0.0, Real::max);
        let m_min = masses.iter().copied().fold(Real::INFINITY, Real::min);
        let n_face = counts
            .iter()
            .map(|&n| (n as Real).powf((D as Real - 1.0) / D as Real))
            .fold(1.0, Real::max);
        let distance = 2.0 * dx;
        let stiffness = 50.0 * m_max * g.max(1.0) / dx;
        let m_pair = m_min / n_face;
        let ln_e = restitution.clamp(1e-6, 1.0).ln();
        let beta = ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt();
        let damping = -2.0 * beta * (m_pair * stiffness).sqrt();
        // All face pairs of the lightest body in contact at once:
        // omega^2 = n_face k / M_min; a twentieth of its period (2 pi / omega).
        let omega = (n_face * stiffness / m_min).sqrt();
        Self {
            distance,
            stiffness,
            damping,
            max_dt: if omega.is_finite() && omega > 0.0 {
                std::f64::consts::TAU / omega / 20.0
            } else {
                Real::INFINITY
            },
        }
    }

    /// Force on particle a from b, N; zero when apart.
    #[inline(always)]
    pub fn pair_force<const D: usize>(&self, r_ab: &Vector<D>, v_ab: &Vector<D>) -> Vector<D> {
        let r = r_ab.norm();
        if r >= self.distance || r <= 0.0 {
            return Vector::<D>::zeros();
        }
        let n = r_ab / r;
        // The plain linear spring-dashpot: at the end of a contact the
        // dashpot may pull slightly; clamping it would raise the restitution
        // above e (by 10 % at e = 0.5).
        n * (self.stiffness * (self.distance - r) - self.damping * v_ab.dot(&n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_force_is_antisymmetric_and_repulsive() {
        let c = SoftContact::for_bodies::<2>(0.01, &[1.0, 2.0], &[100, 100], 9.81, 0.5);
        let r = Vector::<2>::new(0.006, 0.002);
        let v = Vector::<2>::new(-0.1, 0.05);
        let fa = c.pair_force(&r, &v);
        let fb = c.pair_force(&(-r), &(-v));
        assert!((fa + fb).norm() < 1e-12 * fa.norm());
        assert!(fa.dot(&r) > 0.0);
        assert_eq!(
            c.pair_force(&Vector::<2>::new(0.021, 0.0), &v),
            Vector::<2>::zeros()
        );
    }

    /// A body bouncing on one pair returns with restitution e (REFERENCE.md):
    /// integrate m x'' = f(x) with the pair's own mass share.
    #[test]
    fn restitution_of_one_pair_collision() {
        let e = 0.5;
        let c = SoftContact::for_bodies::<2>(0.01, &[1.0], &[1], 9.81, e);
        let m = 1.0;
        let (mut x, mut v) = (0.0201, -0.2);
        let dt = 1e-6;
        let mut a = c.pair_force(&Vector::<2>::new(0.0, x), &Vector::<2>::new(0.0, v))[1] / m;
        for _ in 0..200_000 {
            v += 0.5 * dt * a;
            x += dt * v;
            a = c.pair_force(&Vector::<2>::new(0.0, x), &Vector::<2>::new(0.0, v))[1] / m;
            v += 0.5 * dt * a;
            if x > 0.0202 {
                break;
            }
        }
        // Velocity Verlet with ~10^4 steps per contact: within 0.5 %.
        assert!((v / 0.2 - e).abs() < 0.005 * e, "{}", v / 0.2);
    }
}
