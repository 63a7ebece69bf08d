//! The driver: scene files, the assembly of a `Scheme` from a scene (one
//! line per model the scene names), the run loop with its outputs and
//! checkpoints. The `pyro` binary is a thin CLI over this library. The
//! physics and the step itself live in the physics crates
//! (`sph_fluid::Scheme`); a custom driver needs none of this crate.

pub mod assemble;
pub mod bench;
pub mod checkpoint;
pub mod compiled;
mod dimension;
pub mod gas_ledger;
pub mod output;
#[cfg(feature = "pellets")]
pub mod pellets;
pub mod run;
pub mod scene;

pub use dimension::SceneDim;
pub use scene::{LoadedScene, Scene, SceneError};
pub use sph_fluid::{Scheme, SchemeError};
