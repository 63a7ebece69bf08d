//! Why a run stopped: instabilities are diagnosed, not written out as garbage.

use crate::Real;

/// Why the fluid refused a set-up or stopped a run.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FluidError {
    #[error(
        "time step {dt:.3e} s fell below the floor {floor:.3e} s at t = {time:.6} s (step {step}); \
         limited by {limiter}. The flow is going unstable (or the floor is set too high)"
    )]
    /// The adaptive time step fell below the floor `dt_min`.
    TimeStepBelowFloor {
        /// The step the limits asked for, s.
        dt: Real,
        /// The floor it fell below, s.
        floor: Real,
        /// The criterion that set the step, in words.
        limiter: String,
        /// Simulated time, s.
        time: Real,
        /// Step number.
        step: u64,
    },
    #[error(
        "particle {id} has a non-finite {field} at t = {time:.6} s (step {step}): the run went unstable"
    )]
    /// A fluid particle's position, velocity or density became NaN or infinite.
    NonFinite {
        /// Stable identity of the particle.
        id: u64,
        /// Which field is not finite (`position`, `velocity`, `density`,
        /// `pressure`, or a model's field such as `enthalpy`).
        field: String,
        /// Simulated time, s.
        time: Real,
        /// Step number.
        step: u64,
    },
    #[error(
        "particle {id} left the domain at t = {time:.6} s (step {step}), position {position}: \
         the walls leaked or the domain is too small"
    )]
    /// A fluid particle left the domain along a bounded axis.
    LeftDomain {
        /// Stable identity of the particle.
        id: u64,
        /// Its position, m, formatted for the message.
        position: String,
        /// Simulated time, s.
        time: Real,
        /// Step number.
        step: u64,
    },
    #[error(
        "particle {id} density deviates {deviation:.1} % from its reference at t = {time:.6} s (step {step}): \
         the weakly-compressible model broke down ({advice})"
    )]
    /// A fluid particle's |rho/rho0 - 1| exceeded `max_density_deviation`.
    DensityBlowUp {
        /// Stable identity of the particle.
        id: u64,
        /// 100 |rho/rho0 - 1| of the liquid, per cent.
        deviation: Real,
        /// Simulated time, s.
        time: Real,
        /// Step number.
        step: u64,
        /// What to change: the Courant number when it is past
        /// `STABLE_CFL`, else the sound speed or the step's numbers.
        advice: String,
    },
    /// The set-up is inconsistent (no materials, an undefined material, a
    /// periodic axis too short for the kernel, nothing limiting the step).
    #[error("invalid fluid set-up: {0}")]
    Setup(String),
}
