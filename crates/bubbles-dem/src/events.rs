//! What a collision can do besides bouncing: coalesce, or split a bubble.
//!
//! Coalescence in the DEM form of Darmana et al. (2005): a pair in contact
//! coalesces once it has stayed in contact longer than the time its film
//! takes to drain (Prince and Blanch 1990),
//!
//!   t_drain = sqrt(r_eq^3 rho_l / (16 sigma)) ln(h0 / hf),
//!   r_eq = (1/d_i + 1/d_j)^-1,
//!
//! h0 = 1e-4 m and hf = 1e-8 m the initial and rupture film thicknesses. A
//! pair that separates sooner has bounced.
//!
//! Splitting: a collision whose kinetic energy of normal approach,
//! 1/2 m* v_n^2 (m* the reduced added mass), exceeds the surface energy a
//! split creates breaks a bubble in two of equal volume. For a sphere of
//! radius r the daughters have radius r / 2^(1/3) and the surface grows by
//! 4 pi r^2 (2^(1/3) - 1); for a cylinder of unit depth (2D) the daughters
//! have radius r / sqrt 2 and the perimeter grows by 2 pi r (sqrt 2 - 1).

use sph_fluid::Real;
use sph_kernels::by_dimension;
use std::f64::consts::PI;

/// Film thicknesses of the drainage law, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Film {
    /// h0, m.
    pub initial: Real,
    /// hf, m.
    pub rupture: Real,
}

/// Prince and Blanch's film-drainage time of a pair of radii r_i, r_j (m)
/// in liquid of density rho_l and surface tension sigma, s.
pub fn drainage_time(
    radius_i: Real,
    radius_j: Real,
    density: Real,
    surface_tension: Real,
    film: Film,
) -> Real {
    let r_eq = 1.0 / (1.0 / (2.0 * radius_i) + 1.0 / (2.0 * radius_j));
    (r_eq.powi(3) * density / (16.0 * surface_tension)).sqrt() * (film.initial / film.rupture).ln()
}

/// The surface energy a split into two equal daughters creates, J (per
/// metre in 2D).
/// The parent's surface times 2^(1/D) - 1: the daughters' radius is
/// r / 2^(1/D) (`daughter_radius`), so their two surfaces sum to
/// 2^(1/D) times the parent's.
pub fn split_energy<const D: usize>(radius: Real, surface_tension: Real) -> Real {
    let (r, s) = (radius, surface_tension);
    by_dimension::<D, _>(
        s * 2.0 * PI * r * (Real::sqrt(2.0) - 1.0),
        s * 4.0 * PI * r * r * (Real::cbrt(2.0) - 1.0),
    )
}

/// The radius of each of the two equal daughters, r / 2^(1/D), m.
pub fn daughter_radius<const D: usize>(radius: Real) -> Real {
    radius / by_dimension::<D, _>(Real::sqrt(2.0), Real::cbrt(2.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::{Dim, Space};

    #[test]
    fn drainage_time_of_two_10_mm_bubbles_in_slag() {
        // r_eq = 5 mm: sqrt(1.25e-7 * 2800 / 7.2) ln(1e4) = 0.0642 s.
        let t = drainage_time(
            0.005,
            0.005,
            2800.0,
            0.45,
            Film {
                initial: 1e-4,
                rupture: 1e-8,
            },
        );
        assert!((t - 0.06422).abs() < 1e-4, "{t}");
    }

    #[test]
    fn daughters_keep_the_volume_and_add_the_split_energy_of_surface() {
        fn check<const D: usize>() {
            let r = 0.004;
            let rd = daughter_radius::<D>(r);
            let v = 2.0 * Space::<D>::ball_volume(rd);
            assert!((v / Space::<D>::ball_volume(r) - 1.0).abs() < 1e-14);
            // The surfaces written out: 2 pi r in 2D, 4 pi r^2 in 3D.
            let area = |r: Real| by_dimension::<D, _>(2.0 * PI * r, 4.0 * PI * r * r);
            let (surface, grown) = (area(r), 2.0 * area(rd));
            let e = split_energy::<D>(r, 0.45);
            assert!(((grown - surface) * 0.45 / e - 1.0).abs() < 1e-12);
        }
        check::<2>();
        check::<3>();
    }
}
