//! SPH building blocks shared by every physics crate: the scalar and vector
//! aliases, the 2D/3D dimension trait, smoothing kernels (paper eq 1-2) and the
//! cell-grid neighbour search with periodic axes.

pub mod dim;
pub mod domain;
pub mod kernel;
pub mod neighbours;
pub mod special;

pub use dim::{Dim, Space, by_dimension};
pub use domain::{Domain, DomainError};
pub use kernel::{
    CubicSpline, Kernel, KernelKind, KernelShape, WendlandC2, lattice_offsets, lattice_sum,
};
pub use neighbours::{CellGrid, NeighbourList, Pairs};

/// The project's floating-point type. Kept behind one alias so an `f32` build
/// stays possible; validation and gamma = 7 pressures need `f64`.
pub type Real = f64;

/// A D-dimensional vector of `Real`.
pub type Vector<const D: usize> = nalgebra::SVector<Real, D>;
