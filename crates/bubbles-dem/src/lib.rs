//! Discrete bubbles (DEM) in the SPH bath, two-way coupled in the mixture
//! form: each bubble rises under the liquid's pressure-gradient force
//! against drag and its added-mass inertia, touches bubbles and solids
//! through soft contacts stiff as its surface tension, coalesces when a
//! contact outlasts its film's drainage, splits in energetic collisions,
//! joins the foam at the free surface and bursts there after a lifetime.
//! Its volume joins the bath's gas fraction, and the bath takes the
//! reaction of its forces (phase.rs).
//!
//! Depends on `sph-kernels` and `sph-fluid` only: solids reach it through
//! `sph_fluid::SolidsQuery`.

pub mod breakup;
pub mod bubble;
pub mod config;
pub mod contact;
pub mod drag;
pub mod events;
pub mod fines;
pub mod grid;
pub mod growth;
pub mod handover;
pub mod lift;
pub mod nucleation;
pub mod phase;
pub mod self_induced;
pub mod share;
pub mod source;

pub use breakup::BreakupConfig;
pub use bubble::{Bubble, BubbleState};
pub use config::{BubbleConfig, BubbleSourceConfig, LifetimeDistribution, NucleationConfig};
pub use contact::SpringDashpot;
pub use drag::{
    DragClosure, DragLaw, Liquid, SchillerNaumann, SwarmCorrection, Tomiyama, terminal_speed,
};
pub use fines::{Fine, FineCounts, FinesConfig};
pub use handover::FromContinuumConfig;
pub use phase::{BubbleLedger, BubblePhase, EventCounts};
pub use source::BubbleSource;
