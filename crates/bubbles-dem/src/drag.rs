//! Drag on a bubble: a closure for the drag coefficient C_D(Re, Eo), a
//! swarm correction for the local bubble fraction, and the force
//! F_D = 1/2 rho_l C_D A |u_s| u_s on the slip u_s = u* - v (the
//! undisturbed liquid's velocity less the bubble's).
//!
//! In 2D a bubble is a cylinder of unit depth: its projected area per
//! metre is its diameter, and the sphere's C_D(Re, Eo) is applied to it
//! unchanged. That is a choice (a cylinder's own C_D differs); the 2D
//! validation compares with the terminal speed of this same 2D law.

use serde::{Deserialize, Serialize};
use sph_fluid::Real;
use sph_kernels::{Dim, Space};

/// The drag coefficient of a bubble as a function of its Reynolds number
/// Re = rho_l |u_s| d / mu and Eotvos number Eo = (rho_l - rho_g) g d^2 / sigma.
pub trait DragClosure: Send + Sync {
    /// The closure's name, for `run.json`.
    fn name(&self) -> &'static str;
    /// C_D, 1.
    fn drag_coefficient(&self, reynolds: Real, eotvos: Real) -> Real;
}

/// Tomiyama et al. (1998), slightly contaminated system:
/// C_D = max(min(24/Re (1 + 0.15 Re^0.687), 72/Re), 8/3 Eo/(Eo + 4)).
#[derive(Clone, Copy, Debug, Default)]
pub struct Tomiyama;

impl DragClosure for Tomiyama {
    fn name(&self) -> &'static str {
        "tomiyama"
    }

    fn drag_coefficient(&self, reynolds: Real, eotvos: Real) -> Real {
        let re = reynolds.max(Real::MIN_POSITIVE);
        let viscous = (24.0 / re * (1.0 + 0.15 * re.powf(0.687))).min(72.0 / re);
        viscous.max(8.0 / 3.0 * eotvos / (eotvos + 4.0))
    }
}

/// Schiller and Naumann (1933), a rigid sphere:
/// C_D = 24/Re (1 + 0.15 Re^0.687) below Re = 1000, 0.44 above.
#[derive(Clone, Copy, Debug, Default)]
pub struct SchillerNaumann;

impl DragClosure for SchillerNaumann {
    fn name(&self) -> &'static str {
        "schiller_naumann"
    }

    fn drag_coefficient(&self, reynolds: Real, _eotvos: Real) -> Real {
        let re = reynolds.max(Real::MIN_POSITIVE);
        if re < 1000.0 {
            24.0 / re * (1.0 + 0.15 * re.powf(0.687))
        } else {
            0.44
        }
    }
}

/// The drag law a scene names (`bubbles.drag`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DragLaw {
    /// `Tomiyama` (the default: bubbles in a real melt are contaminated).
    #[default]
    Tomiyama,
    /// `SchillerNaumann`.
    SchillerNaumann,
}

impl DragLaw {
    /// The closure.
    pub fn closure(self) -> &'static dyn DragClosure {
        match self {
            DragLaw::Tomiyama => &Tomiyama,
            DragLaw::SchillerNaumann => &SchillerNaumann,
        }
    }
}

/// How the drag of a bubble among others grows with the local bubble
/// fraction alpha (`bubbles.swarm`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwarmCorrection {
    /// Rusche and Issa (2000): C_D / C_D,single = exp(3.64 alpha) + alpha^0.864,
    /// fitted to bubble swarms up to alpha ~ 0.3 (the default).
    #[default]
    RuscheIssa,
    /// A single bubble's drag whatever the loading.
    None,
}

impl SwarmCorrection {
    /// The factor on C_D at bubble fraction `alpha`, 1.
    pub fn factor(self, alpha: Real) -> Real {
        match self {
            SwarmCorrection::RuscheIssa => {
                let a = alpha.clamp(0.0, 1.0);
                (3.64 * a).exp() + a.powf(0.864)
            }
            SwarmCorrection::None => 1.0,
        }
    }
}

/// The liquid around a bubble, as the drag sees it.
#[derive(Clone, Copy, Debug)]
pub struct Liquid {
    /// rho_l, kg/m^3.
    pub density: Real,
    /// mu, Pa s.
    pub viscosity: Real,
    /// sigma, N/m.
    pub surface_tension: Real,
    /// |g|, m/s^2 (for Eo).
    pub gravity: Real,
}

/// |F_D| / |u_s|, kg/s (per metre in 2D): the drag force is this times the
/// slip. `swarm` is the swarm factor on C_D. The bubble's projected area
/// is `Dim::cross_section` (pi r^2 in 3D, 2 r per metre in 2D).
pub fn drag_per_slip<const D: usize>(
    closure: &dyn DragClosure,
    liquid: &Liquid,
    radius: Real,
    slip_speed: Real,
    swarm: Real,
) -> Real {
    // At zero slip C_D ~ 1/Re and C_D u stays finite: take its limit from
    // a vanishing speed (1 nm/s) instead of 0 * infinity.
    let slip_speed = slip_speed.max(1e-9);
    let d = 2.0 * radius;
    let re = liquid.density * slip_speed * d / liquid.viscosity;
    let eo = liquid.density * liquid.gravity * d * d / liquid.surface_tension;
    let cd = closure.drag_coefficient(re, eo) * swarm;
    0.5 * liquid.density * cd * Space::<D>::cross_section(radius) * slip_speed
}

/// The terminal rise speed of a single bubble in still liquid, m/s: the
/// speed at which drag balances buoyancy rho_l g V (the gas's own weight
/// neglected), by bisection.
pub fn terminal_speed<const D: usize>(
    closure: &dyn DragClosure,
    liquid: &Liquid,
    radius: Real,
) -> Real {
    loaded_terminal_speed::<D>(closure, liquid, radius, 0.0)
}

/// The terminal rise speed of a bubble carrying a `load` (N, downward: the
/// weight less buoyancy of the fines riding it), m/s; below the buoyancy.
pub fn loaded_terminal_speed<const D: usize>(
    closure: &dyn DragClosure,
    liquid: &Liquid,
    radius: Real,
    load: Real,
) -> Real {
    let buoyancy = liquid.density * liquid.gravity * Space::<D>::ball_volume(radius) - load;
    let excess = |u: Real| buoyancy - drag_per_slip::<D>(closure, liquid, radius, u, 1.0) * u;
    let (mut lo, mut hi) = (0.0, 1.0);
    while excess(hi) > 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slag() -> Liquid {
        Liquid {
            density: 2800.0,
            viscosity: 0.3,
            surface_tension: 0.45,
            gravity: 9.81,
        }
    }

    #[test]
    fn tomiyama_terminal_speeds_in_slag_match_the_reference() {
        // Reference values: d = 10 mm 0.228 m/s, 20 mm 0.338, 50 mm 0.502.
        for (d, u) in [(0.01, 0.228), (0.02, 0.338), (0.05, 0.502)] {
            let got = terminal_speed::<3>(&Tomiyama, &slag(), d / 2.0);
            assert!((got - u).abs() < 0.0015, "d {d}: {got} vs {u}");
        }
    }

    #[test]
    fn tomiyama_in_water_for_a_5_mm_bubble() {
        let water = Liquid {
            density: 998.0,
            viscosity: 1.0e-3,
            surface_tension: 0.072,
            gravity: 9.81,
        };
        let got = terminal_speed::<3>(&Tomiyama, &water, 0.0025);
        assert!((got - 0.231).abs() < 0.003, "{got}");
    }

    #[test]
    fn schiller_naumann_reduces_to_stokes_at_small_reynolds_number() {
        let l = slag();
        let r = 2.0e-4;
        let stokes = l.density * l.gravity * (2.0 * r as Real).powi(2) / (18.0 * l.viscosity);
        let got = terminal_speed::<3>(&SchillerNaumann, &l, r);
        // Re = 3e-3 here: Stokes drag times (1 + 0.15 Re^0.687) = 1.0028.
        let re = l.density * got * 2.0 * r / l.viscosity;
        let correction = 1.0 + 0.15 * re.powf(0.687);
        assert!(
            (got * correction / stokes - 1.0).abs() < 1e-9,
            "{got} vs {stokes}"
        );
        assert!((got / stokes - 1.0).abs() < 3e-3);
    }

    #[test]
    fn drag_at_zero_slip_is_the_stokes_limit() {
        let l = slag();
        let beta = drag_per_slip::<3>(&Tomiyama, &l, 0.005, 0.0, 1.0);
        let stokes = 6.0 * std::f64::consts::PI * l.viscosity * 0.005;
        // Re ~ 1e-7 at the 1 nm/s floor: 0.15 Re^0.687 ~ 2e-6.
        assert!((beta / stokes - 1.0).abs() < 1e-5, "{beta} vs {stokes}");
    }

    #[test]
    fn the_swarm_factor_is_one_for_a_single_bubble_and_grows_with_loading() {
        assert_eq!(SwarmCorrection::RuscheIssa.factor(0.0), 1.0);
        let f = SwarmCorrection::RuscheIssa.factor(0.1);
        assert!((f - ((0.364 as Real).exp() + (0.1 as Real).powf(0.864))).abs() < 1e-15);
        assert!(SwarmCorrection::RuscheIssa.factor(0.2) > f);
        assert_eq!(SwarmCorrection::None.factor(0.3), 1.0);
    }
}
