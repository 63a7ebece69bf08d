//! What differs between 2D and 3D lives here and nowhere else: the facts
//! every layer shares (`Dim`). The rigid-body facts (`rigid_pellets::RigidDim`:
//! orientation, inertia) and the geometry queries (`rigid_pellets::ShapeDim`,
//! parry's 2D or 3D crate) extend it, implemented for the same `Space<D>`.

use crate::Real;

/// Marker type carrying the spatial dimension as a const generic.
#[derive(Clone, Copy, Debug, Default)]
pub struct Space<const D: usize>;

/// Dimension-specific facts. Implemented for `Space<2>` and `Space<3>`.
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
    /// Volume of a cell of side `dx` (area in 2D), m^D.
    fn cell_volume(dx: Real) -> Real {
        dx.powi(Self::D as i32)
    }
    /// Volume of the D-ball of radius `r` (area of a disc in 2D).
    fn ball_volume(r: Real) -> Real;
    /// Number of neighbour cells in the search stencil (3^D).
    fn stencil_size() -> usize {
        3usize.pow(Self::D as u32)
    }
}

impl Dim for Space<2> {
    const D: usize = 2;
    const NAME: &'static str = "2D";
    const ROTATIONS: usize = 1;
    const NEAR_SITES: usize = 8;
    fn ball_volume(r: Real) -> Real {
        std::f64::consts::PI * r * r
    }
}

impl Dim for Space<3> {
    const D: usize = 3;
    const NAME: &'static str = "3D";
    const ROTATIONS: usize = 3;
    const NEAR_SITES: usize = 18;
    fn ball_volume(r: Real) -> Real {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
}
