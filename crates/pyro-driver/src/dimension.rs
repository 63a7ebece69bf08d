//! What the driver asks of a dimension. A scene's run-time dimension
//! becomes the compile-time `D` through `sph_kernels::with_dimension!`
//! (here `dispatch!`).

pub(crate) use sph_kernels::with_dimension as dispatch;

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
