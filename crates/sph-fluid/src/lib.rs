//! A weakly-compressible SPH fluid (the paper's eq 3-5) with boundary-particle
//! walls, periodic axes and an adaptive second-order integrator.
//!
//! Each equation is one small unit in its own file: `ContinuityEq3`,
//! `PressureGradientEq4`, `ClearyViscosityEq4`, `TaitEos5`, `Gravity`,
//! `AdamiWalls`. The seams the other physics crates plug into
//! (`ForceContributor`, `ScalarTransport`, `DiscretePhase`) are in `seams`;
//! the `Scheme` owns the fluid and the models and holds the only `step`;
//! every global quantity passes through its `Reduction`.

pub mod config;
pub mod continuity;
pub mod diagnostics;
pub mod eos;
pub mod error;
pub mod fields;
pub mod gas_fraction;
pub mod gravity;
pub mod heat;
pub mod hydrostatic;
pub mod material;
pub mod pair_loop;
pub mod particles;
pub mod pressure;
pub mod reduction;
pub mod scalar_fields;
pub mod scheme;
pub mod seams;
pub mod setup;
pub mod shifting;
pub mod solids;
pub mod solutes;
pub mod system;
pub mod timestep;
pub mod viscosity;
pub mod viscosity_isotropic;
pub mod viscosity_morris;
pub mod walls;

pub use config::ConfigError;
pub use continuity::{ContinuityEq3, DensityDiffusion, DiffusionKind};
pub use diagnostics::Diagnostics;
pub use eos::TaitEos5;
pub use error::FluidError;
pub use fields::FieldId;
pub use gas_fraction::{
    GasForm, gas_fraction_part, other_gas_fraction_part, set_gas_fraction_part,
    take_gas_fraction_part,
};
pub use gravity::Gravity;
pub use hydrostatic::{HydrostaticReference, HydrostaticSplit};
pub use material::Material;
pub use pair_loop::{NeighbourLoop, NeighbourState, Pair, PairTerm, ParticleRates};
pub use particles::{ParticleKind, Particles};
pub use pressure::PressureGradientEq4;
pub use reduction::{Reduction, ReversedOrder, SingleProcess, TwoIdenticalRanks};
pub use scalar_fields::{ScalarField, ScalarFields};
pub use scheme::{Scheme, SchemeError};
pub use seams::{
    ActsOn, Disc, DiscLook, DiscretePhase, Exchange, ForceContributor, GAS_FRACTION_FIELD,
    GAS_MOLES_FIELD, PhaseError, PhaseTable, Role, ScalarTransport, StepContext, StiffUpdate,
    VISCOSITY_FIELD, Viscosities, liquid_density, role, weight_density,
};
pub use shifting::ParticleShifting;
pub use solids::{SolidContact, SolidsQuery, WallBoxes};
pub use solutes::SoluteLaws;
pub use system::{FluidConfig, FluidSystem, ViscousOperator, WallCondition};
pub use timestep::{Limiter, TimeStepLimits};
pub use viscosity::ClearyViscosityEq4;
pub use viscosity_isotropic::IsotropicClearyViscosity;
pub use viscosity_morris::MorrisViscosity;
pub use walls::AdamiWalls;

pub use sph_kernels::{Real, Vector};

/// Molar gas constant R, J/(mol K): the one value every model's ideal gas uses.
pub const GAS_CONSTANT: Real = 8.314_462_618;
