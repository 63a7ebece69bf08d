//! Why a run stopped: instabilities are diagnosed, not written out as garbage.

use crate::Real;

#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FluidError {
    #[error(
        "time step {dt:.3e} s fell below the floor {floor:.3e} s at t = {time:.6} s (step {step}); \
         limited by {limiter}. The flow is going unstable (or the floor is set too high)"
    )]
    TimeStepBelowFloor {
        dt: Real,
        floor: Real,
        limiter: &'static str,
        time: Real,
        step: u64,
    },
    #[error(
        "particle {id} has a non-finite {field} at t = {time:.6} s (step {step}): the run went unstable"
    )]
    NonFinite {
        id: u64,
        field: &'static str,
        time: Real,
        step: u64,
    },
    #[error(
        "particle {id} left the domain at t = {time:.6} s (step {step}), position {position}: \
         the walls leaked or the domain is too small"
    )]
    LeftDomain {
        id: u64,
        position: String,
        time: Real,
        step: u64,
    },
    #[error(
        "particle {id} density deviates {deviation:.1} % from its reference at t = {time:.6} s (step {step}): \
         the weakly-compressible model broke down (raise the sound speed or lower the time-step number)"
    )]
    DensityBlowUp {
        id: u64,
        deviation: Real,
        time: Real,
        step: u64,
    },
    #[error("invalid fluid set-up: {0}")]
    Setup(String),
}
