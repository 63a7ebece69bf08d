//! One bubble's state, and its size from its gas by the ideal gas law.

use serde::{Deserialize, Serialize};
use sph_fluid::{GAS_CONSTANT, Real, Vector};
use sph_kernels::{Dim, Space};

/// Where a bubble is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BubbleState {
    /// In the bath.
    Submerged,
    /// At the free surface, in the foam: it bursts when its lifetime ends.
    Foam,
    /// Held on the solid where it nucleated, until it reaches its
    /// detachment diameter (nucleation.rs).
    Attached,
}

impl BubbleState {
    /// 0 submerged, 1 foam, 2 attached (for the tables and frames).
    pub fn code(self) -> Real {
        match self {
            BubbleState::Submerged => 0.0,
            BubbleState::Foam => 1.0,
            BubbleState::Attached => 2.0,
        }
    }

    /// In the bath, rising or held: its share is whole, it exchanges gas.
    pub fn in_bath(self) -> bool {
        !matches!(self, BubbleState::Foam)
    }
}

/// A bubble due at the next advance, its gas already taken from the bath
/// (by nucleation or the hand-over).
#[derive(Clone, Debug, PartialEq)]
pub struct Newborn<const D: usize> {
    /// m.
    pub centre: Vector<D>,
    /// m/s.
    pub velocity: Vector<D>,
    /// Gas temperature, K.
    pub temperature: Real,
    /// Absolute pressure of the liquid, Pa.
    pub pressure: Real,
    /// mol (per metre in 2D).
    pub moles: Real,
}

/// A spherical bubble (a cylinder of unit depth in 2D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bubble<const D: usize> {
    /// Stable identity, never reused.
    pub id: u64,
    /// Centre, m.
    pub position: Vector<D>,
    /// m/s.
    pub velocity: Vector<D>,
    /// dv/dt of the last evaluation, m/s^2: the half kicks use it.
    pub acceleration: Vector<D>,
    /// Gas, mol (per metre of depth in 2D).
    pub moles: Real,
    /// Radius at the local pressure and temperature, m.
    pub radius: Real,
    /// Submerged or in the foam.
    pub state: BubbleState,
    /// Time since birth, s.
    pub age: Real,
    /// Time since joining the foam, s.
    pub foam_age: Real,
    /// The lifetime drawn on joining the foam, s (infinite while submerged).
    pub lifetime: Real,
    /// The share of its volume phased into the bath so far, 1 (0 at birth).
    pub share: Real,
    /// The liquid's acceleration at the bubble, time-filtered, m/s^2.
    pub liquid_acceleration: Vector<D>,
    /// Absolute pressure of the liquid at the bubble, time-filtered, Pa.
    pub pressure: Real,
    /// Gas temperature, K.
    pub temperature: Real,
    /// The bath's kernel sum at the centre: ~1 submerged, ~0.5 on the surface, 1.
    pub kernel_sum: Real,
    /// Liquid density at the bubble of the last evaluation, kg/m^3.
    pub liquid_density: Real,
    /// Some bath particle lay within the share's support at the last
    /// evaluation: the liquid's forces act only then.
    pub wetted: bool,
    /// The liquid's velocity interpolated at the bubble (its own induced
    /// flow included) at the last evaluation, m/s.
    pub liquid_velocity: Vector<D>,
    /// Two-way: the bath's half-step velocity interpolated at the bubble
    /// at the last drift, m/s.
    pub liquid_half_velocity: Vector<D>,
    /// The size of the step that drift began, s.
    pub half_step: Real,
    /// `liquid_half_velocity` was sampled on this bubble's path (false at
    /// birth, after a merge or a split): the rate of change along the path
    /// needs two samples.
    pub liquid_sampled: bool,
    /// The acceleration every bubble's reaction gave the bath at the last
    /// exchange, interpolated at this bubble, m/s^2 (zero one-way).
    pub bath_push: Vector<D>,
    /// The slip the drag acted on, u* - v with u* the undisturbed liquid
    /// (self_induced.rs), m/s.
    pub slip: Vector<D>,
}

/// The volume that `moles` of ideal gas fill at `temperature` (K) and
/// absolute `pressure` (Pa), m^3 (per metre in 2D).
pub fn gas_volume(moles: Real, temperature: Real, pressure: Real) -> Real {
    moles * GAS_CONSTANT * temperature / pressure
}

/// The moles in a bubble of radius r (m) at `temperature` and `pressure`.
pub fn moles_in<const D: usize>(radius: Real, temperature: Real, pressure: Real) -> Real {
    Space::<D>::ball_volume(radius) * pressure / (GAS_CONSTANT * temperature)
}

impl<const D: usize> Bubble<D> {
    /// A new submerged bubble of radius r (m) at rest at `position`, its gas
    /// set by the ideal gas law at `temperature` (K) and `pressure` (Pa).
    pub fn new(
        id: u64,
        position: Vector<D>,
        radius: Real,
        temperature: Real,
        pressure: Real,
    ) -> Self {
        Self {
            id,
            position,
            velocity: Vector::<D>::zeros(),
            acceleration: Vector::<D>::zeros(),
            moles: moles_in::<D>(radius, temperature, pressure),
            radius,
            state: BubbleState::Submerged,
            age: 0.0,
            foam_age: 0.0,
            lifetime: Real::INFINITY,
            share: 0.0,
            liquid_acceleration: Vector::<D>::zeros(),
            pressure,
            temperature,
            kernel_sum: 1.0,
            liquid_density: 0.0,
            wetted: false,
            liquid_velocity: Vector::<D>::zeros(),
            liquid_half_velocity: Vector::<D>::zeros(),
            half_step: 0.0,
            liquid_sampled: false,
            bath_push: Vector::<D>::zeros(),
            slip: Vector::<D>::zeros(),
        }
    }

    /// V, m^3 (per metre in 2D).
    pub fn volume(&self) -> Real {
        Space::<D>::ball_volume(self.radius)
    }

    /// Resizes the bubble to its gas at its pressure and temperature.
    pub fn resize(&mut self) {
        self.radius =
            Space::<D>::ball_radius(gas_volume(self.moles, self.temperature, self.pressure));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bubble_expands_as_the_pressure_falls_and_the_gas_heats() {
        let mut b = Bubble::<3>::new(1, Vector::<3>::zeros(), 0.005, 1773.0, 2.0e5);
        b.resize();
        assert!((b.radius / 0.005 - 1.0).abs() < 1e-12);
        b.pressure = 1.0e5;
        b.resize();
        assert!((b.radius / 0.005 - Real::cbrt(2.0)).abs() < 1e-12);
        b.temperature *= 2.0;
        b.resize();
        assert!((b.radius / 0.005 - Real::cbrt(4.0)).abs() < 1e-12);
        let mut c = Bubble::<2>::new(2, Vector::<2>::zeros(), 0.005, 1773.0, 2.0e5);
        c.pressure = 1.0e5;
        c.resize();
        assert!((c.radius / 0.005 - Real::sqrt(2.0)).abs() < 1e-12);
    }
}
