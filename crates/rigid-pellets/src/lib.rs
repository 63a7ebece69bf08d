//! Reactive pellets as rigid assemblies of SPH particles (the paper's pellet
//! model; docs/references.md): parry shapes sampled on the bath's lattice
//! (`geometry`, `sampling`), Newton-Euler motion (`body`, `dim`), soft
//! contacts on the particles (`contact`), and the `DiscretePhase` that
//! couples them to the fluid (`phase`). No drag law: buoyancy and drag come
//! from the pressure and viscous forces on the pellets' particles.

pub mod body;
pub mod config;
pub mod contact;
pub mod dim;
pub mod geometry;
pub mod insert;
pub mod keys;
pub mod packing;
pub mod phase;
pub mod reaction;
pub mod sampling;
pub mod shell;

pub use body::RigidBody;
pub use config::{PelletConfig, RateLawKind, ReactionConfig, ReactionPreset};
pub use contact::SoftContact;
pub use dim::RigidDim;
pub use geometry::{CompoundPart, GeometryError, MassProperties, ShapeDim, ShapeSpec, parse_obj};
pub use insert::{InsertError, Inserted, insert_pellets};
pub use packing::{PelletSpec, PlacedPellet, place_pellet, random_packing};
pub use phase::PelletPhase;
pub use reaction::{PelletReaction, RateLaw, Reaction};
