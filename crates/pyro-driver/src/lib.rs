//! The driver: scene files, the operator-splitting composition of fluid,
//! forces, scalar transports and discrete phases, outputs and checkpoints.
//! The `pyro` binary is a thin CLI over this library.

pub mod bench;
pub mod build;
pub mod checkpoint;
pub mod composition;
pub mod output;
pub mod pellets;
pub mod probes;
pub mod run;
pub mod scene;
pub mod validate;

pub use composition::Composition;
pub use scene::{LoadedScene, Scene, SceneError};
