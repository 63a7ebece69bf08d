//! Adaptive time step (Monaghan 1992; Morris et al. 1997):
//! dt = min(C_cfl h / (c0 + |v|max), the viscous term's own limit (C_visc h^2 / nu, and at
//! most 0.8 of Cleary's operator's stable step), C_f sqrt(h / |a|max), phase limits),
//! with a floor below which the run stops with a diagnosis.

use crate::Real;
use serde::{Deserialize, Serialize};

/// The largest Courant number `cfl` at which the explicit step was measured
/// stable: the still water bath of the docs (dx = 10 mm, c0 = 20 m/s) holds
/// 3 s at 0.5 and stops at 0.24 s at 0.6 and at 0.024 s at 1.0 (its density
/// blows up). A run that breaks down past it names `time.cfl` as the cause.
pub const STABLE_CFL: Real = 0.5;

/// The coefficients and bounds of the adaptive time step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeStepLimits {
    /// Courant number on the sound speed (0.25).
    pub cfl: Real,
    /// Viscous diffusion number (0.0625). Morris et al.'s 0.125 assumes a
    /// forward-Euler stability region (lambda dt <= 2). Our kick-drift-kick
    /// evaluates viscosity at the predicted velocity v_n + dt a_n; for
    /// dv/dt = -lambda v its amplification matrix [[1 - z/2, (1 - z)/2], [-z, -z]]
    /// (z = lambda dt, state (v, dt a)) is stable only for z <= 1, so the
    /// number is halved. Measured: Poiseuille at 10 particles across grows
    /// unstable at 0.125 and is stable at 0.06.
    pub viscous_number: Real,
    /// Force number (0.25).
    pub force_number: Real,
    /// Floor, s: a step below it stops the run.
    pub dt_min: Real,
    /// Ceiling, s.
    pub dt_max: Real,
}

impl Default for TimeStepLimits {
    fn default() -> Self {
        Self {
            cfl: 0.25,
            viscous_number: 0.0625,
            force_number: 0.25,
            dt_min: 1e-9,
            dt_max: Real::INFINITY,
        }
    }
}

/// Which criterion set the step.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Limiter {
    /// The acoustic (CFL) limit C_cfl h / (c0 + |v|max).
    #[default]
    Acoustic,
    /// The force limit C_f sqrt(h / |a|max).
    Force,
    /// The ceiling `dt_max`.
    Ceiling,
    /// A contributor's or phase's own limit, by name.
    Other(String),
}

impl Limiter {
    /// Short name, as written in the `dt_limiter` column of diagnostics.csv.
    pub fn name(&self) -> &str {
        match self {
            Limiter::Acoustic => "acoustic",
            Limiter::Force => "force",
            Limiter::Ceiling => "ceiling",
            Limiter::Other(s) => s,
        }
    }
}

/// The smallest of the candidate steps and what set it. A NaN candidate
/// wins at once, so the caller's floor check stops the run on it.
pub fn choose(candidates: impl IntoIterator<Item = (Limiter, Real)>) -> (Limiter, Real) {
    let mut best = (Limiter::Ceiling, Real::INFINITY);
    for (limiter, dt) in candidates {
        if dt.is_nan() {
            return (limiter, dt);
        }
        if dt < best.1 {
            best = (limiter, dt);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smallest_wins_and_nan_is_not_ignored() {
        let (l, dt) = choose([(Limiter::Acoustic, 2.0), (Limiter::Force, 1.0)]);
        assert_eq!((l, dt), (Limiter::Force, 1.0));
        let (_, dt) = choose([(Limiter::Acoustic, 2.0), (Limiter::Force, Real::NAN)]);
        assert!(dt.is_nan());
    }
}
