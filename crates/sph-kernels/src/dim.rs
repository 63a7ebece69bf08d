//! What differs between 2D and 3D lives here and nowhere else: the facts
//! every layer shares (`Dim`). The rigid-body facts (`rigid_pellets::RigidDim`:
//! orientation, inertia) and the geometry queries (`rigid_pellets::ShapeDim`,
//! parry's 2D or 3D crate) extend it, implemented for the same `Space<D>`.
//!
//! `Dim` holds for every `Space<D>` (D = 1, 2, 3: for any other D its
//! `NAME`, which every formula names, fails to compile), so code generic over a bare `const D: usize`
//! reads a fact as `Space::<D>::sphere_area(r)` without a bound. This file
//! is the one place that branches on D: elsewhere a difference
//! between 2D and 3D is a named fact of `Dim`, or `by_dimension`.

use crate::Real;
use std::f64::consts::PI;

/// Marker type carrying the spatial dimension as a const generic.
#[derive(Clone, Copy, Debug, Default)]
pub struct Space<const D: usize>;

/// Dimension-specific facts, for `Space<D>`.
pub trait Dim: Copy + Send + Sync + 'static {
    /// Number of spatial dimensions.
    const D: usize;
    /// Name for messages and file headers.
    const NAME: &'static str;
    /// Components of a rotation (a rotation vector, an angular velocity):
    /// 1 in 2D (an angle about the normal), 3 in 3D.
    const ROTATIONS: usize;
    /// Lattice sites within 1.5 dx of a site: 8 in 2D (4 edges, 4
    /// corners), 18 in 3D (6 faces, 12 edges).
    const NEAR_SITES: usize;
    /// True when diffusion into or out of a ball held at a fixed
    /// concentration in an unbounded medium reaches a steady flux: in 3D
    /// the sphere's capacitance 4 pi r (flux 4 pi r D dC), approached as
    /// 1 + r / sqrt(pi D t) (Epstein and Plesset 1950); in 2D a disc's
    /// flux decays as 1 / ln t without end, so no steady state, no
    /// transient excess over it and no image capacitance exist.
    const STEADY_DIFFUSION_TO_BALL: bool;
    /// Volume of a cell of side `dx` (area in 2D), m^D.
    fn cell_volume(dx: Real) -> Real {
        dx.powi(Self::D as i32)
    }
    /// Volume of the D-ball of radius `r` (area of a disc in 2D: per unit
    /// depth, the volume of a cylinder).
    fn ball_volume(r: Real) -> Real;
    /// Radius of the D-ball of volume `v` (the inverse of `ball_volume`).
    fn ball_radius(v: Real) -> Real;
    /// Area a ball of radius `r` presents to a flow: pi r^2 in 3D, its
    /// diameter 2 r in 2D (per unit depth).
    fn cross_section(r: Real) -> Real;
    /// Surface of the D-ball of radius `r`, d(ball_volume)/dr (the
    /// perimeter of a disc in 2D, per unit depth the area of a cylinder).
    fn sphere_area(r: Real) -> Real;
    /// Number of neighbour cells in the search stencil (3^D).
    fn stencil_size() -> usize {
        3usize.pow(Self::D as u32)
    }
    /// What a flat picture of the particles shows: its two axes, and the
    /// axis it cuts a slab across, if any (in 3D `view_axis`, default y;
    /// in 2D the whole plane, no cut).
    fn section_axes(view_axis: Option<usize>) -> ([usize; 2], Option<usize>);
}

impl<const D: usize> Dim for Space<D> {
    const D: usize = D;
    const NAME: &'static str = match D {
        1 => "1D",
        2 => "2D",
        3 => "3D",
        _ => panic!("a space has 1, 2 or 3 dimensions"),
    };
    const ROTATIONS: usize = match D {
        2 => 1,
        3 => 3,
        _ => panic!("rotations exist in 2D and 3D"),
    };
    const NEAR_SITES: usize = match D {
        2 => 8,
        3 => 18,
        _ => panic!("the lattice is 2D or 3D"),
    };
    const STEADY_DIFFUSION_TO_BALL: bool = D >= 3;

    fn ball_volume(r: Real) -> Real {
        match D {
            1 => 2.0 * r,
            2 => PI * r * r,
            3 => 4.0 / 3.0 * PI * r.powi(3),
            _ => unreachable!("{}", Self::NAME),
        }
    }

    fn ball_radius(v: Real) -> Real {
        match D {
            1 => 0.5 * v,
            2 => (v / PI).sqrt(),
            3 => (3.0 * v / (4.0 * PI)).cbrt(),
            _ => unreachable!("{}", Self::NAME),
        }
    }

    fn cross_section(r: Real) -> Real {
        match D {
            2 => 2.0 * r,
            3 => PI * r * r,
            _ => unreachable!("{}", Self::NAME),
        }
    }

    fn sphere_area(r: Real) -> Real {
        match D {
            1 => 2.0,
            2 => 2.0 * PI * r,
            3 => 4.0 * PI * r * r,
            _ => unreachable!("{}", Self::NAME),
        }
    }

    fn section_axes(view_axis: Option<usize>) -> ([usize; 2], Option<usize>) {
        if D == 2 {
            return ([0, 1], None);
        }
        let cut = view_axis.unwrap_or(1);
        let mut shown = (0..3).filter(|&k| k != cut);
        let u = shown.next().unwrap_or(0);
        ([u, shown.next().unwrap_or(2)], Some(cut))
    }
}

/// `with_dimension!(dim, D => expr)`: evaluates `expr` with the const `D` =
/// 2 or 3 for a run-time dimension `dim` (a validated scene's, 2 or 3;
/// anything else is taken as 3). The one place a run-time dimension
/// becomes the compile-time `D` every physics crate is generic over.
#[macro_export]
macro_rules! with_dimension {
    ($dim:expr, $d:ident => $body:expr) => {
        match $dim {
            2 => {
                const $d: usize = 2;
                $body
            }
            _ => {
                const $d: usize = 3;
                $body
            }
        }
    };
}

/// `two` in 2D, `three` in 3D: for values that differ by dimension without
/// being a fact of `Dim` (a validation case's name, its tank, its ladder).
pub fn by_dimension<const D: usize, T>(two: T, three: T) -> T {
    if D == 2 { two } else { three }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The surface is the volume's derivative, by central differences.
    #[test]
    fn sphere_area_is_the_derivative_of_the_ball_volume() {
        fn check<const D: usize>() {
            let (r, e) = (0.3, 1e-6);
            let dv = (Space::<D>::ball_volume(r + e) - Space::<D>::ball_volume(r - e)) / (2.0 * e);
            let a = Space::<D>::sphere_area(r);
            assert!(
                (dv - a).abs() < 1e-8 * a,
                "{}: {dv} vs {a}",
                Space::<D>::NAME
            );
        }
        check::<1>();
        check::<2>();
        check::<3>();
    }

    #[test]
    fn ball_radius_inverts_ball_volume() {
        fn check<const D: usize>() {
            let r = 0.0123;
            let back = Space::<D>::ball_radius(Space::<D>::ball_volume(r));
            assert!((back / r - 1.0).abs() < 1e-14, "{}", Space::<D>::NAME);
        }
        check::<1>();
        check::<2>();
        check::<3>();
        assert_eq!(Space::<2>::cross_section(0.5), 1.0);
        assert!((Space::<3>::cross_section(1.0) - PI).abs() < 1e-15);
    }

    #[test]
    fn facts_of_the_plane_and_of_space() {
        assert_eq!(Space::<2>::section_axes(Some(2)), ([0, 1], None));
        assert_eq!(Space::<3>::section_axes(None), ([0, 2], Some(1)));
        assert_eq!(Space::<3>::section_axes(Some(0)), ([1, 2], Some(0)));
        assert_eq!(Space::<3>::stencil_size(), 27);
        assert_eq!(Space::<2>::cell_volume(0.5), 0.25);
        const { assert!(Space::<3>::STEADY_DIFFUSION_TO_BALL && !Space::<2>::STEADY_DIFFUSION_TO_BALL) };
        assert_eq!(by_dimension::<2, _>("a", "b"), "a");
        assert_eq!(by_dimension::<3, _>("a", "b"), "b");
    }
}
