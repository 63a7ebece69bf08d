//! The one place the driver turns a scene's run-time dimension into the
//! compile-time `D` every physics crate is generic over.

/// `dispatch!(dim, D => expr)`: evaluates `expr` with the const `D` = 2 or 3
/// (a validated scene's dimension is one of the two).
macro_rules! dispatch {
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

pub(crate) use dispatch;

/// What the driver needs of a dimension: with pellets, parry's shape
/// queries (`rigid_pellets::ShapeDim`); without, nothing.
#[cfg(feature = "pellets")]
pub trait SceneDim<const D: usize>: rigid_pellets::ShapeDim<D> {}
#[cfg(feature = "pellets")]
impl<const D: usize, T: rigid_pellets::ShapeDim<D>> SceneDim<D> for T {}

/// What the driver needs of a dimension: with pellets, parry's shape
/// queries (`rigid_pellets::ShapeDim`); without, nothing.
#[cfg(not(feature = "pellets"))]
pub trait SceneDim<const D: usize> {}
#[cfg(not(feature = "pellets"))]
impl<const D: usize> SceneDim<D> for sph_kernels::Space<D> {}
