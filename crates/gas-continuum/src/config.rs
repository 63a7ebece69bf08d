//! The continuum gas model's configuration (`[gas]` and `[[gas_source]]`
//! in a scene), its defaults and range checks, and the transport and
//! initial moles it builds.

use crate::ideal_gas::{molar_volume, moles_for_fraction};
use crate::surface::DEFAULT_SURFACE_THRESHOLD;
use crate::{ConstantSlip, DragClosure, FixedSource, GasTransport, LinearDrag};
use serde::{Deserialize, Serialize};
use sph_fluid::config::{ConfigError, boxed, finite_positive, in_open_unit};
use sph_fluid::{FluidConfig, ParticleKind, Particles, Real, TaitEos5, Vector};

/// Which pressure gradient eq 11 sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureGradientKind {
    /// The mixture's hydrostatic gradient rho g (the default: see `transport`).
    #[default]
    Hydrostatic,
    /// The bath's SPH pressure gradient (eq 11 literally).
    Sph,
}

/// How the gas's slip relative to the liquid is closed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipClosureKind {
    /// Eq 11: v_slip = -grad P / H.
    #[default]
    DragBalance,
    /// A fixed speed against gravity.
    ConstantSlip,
}

/// `[gas]`: the continuum gas model (eq 9-12).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GasConfig {
    /// The slip closure.
    #[serde(default)]
    pub closure: SlipClosureKind,
    /// The slip in a still bath, m/s (sets H = rho g / rise_speed for the drag balance).
    #[serde(default = "default_rise_speed")]
    pub rise_speed: Real,
    /// The drag balance's pressure gradient: the mixture's hydrostatic
    /// rho g (default) or the bath's SPH pressure gradient.
    #[serde(default)]
    pub pressure_gradient: PressureGradientKind,
    /// H, kg/(m^3 s): overrides `rise_speed` for the drag balance.
    #[serde(default)]
    pub drag_coefficient: Option<Real>,
    /// Pressure above the bath, Pa.
    #[serde(default = "default_ambient_pressure")]
    pub ambient_pressure: Real,
    /// The gas temperature without a heat model, K.
    #[serde(default)]
    pub temperature: Option<Real>,
    /// Largest gas fraction a particle takes in, 1 (0.3: beyond it a bubbly
    /// bath turns churn-turbulent, and a weakly-compressible particle would
    /// have to swell past 1.4x its liquid volume).
    #[serde(default = "default_max_fraction")]
    pub max_fraction: Real,
    /// Gas at the free surface leaves the bath.
    #[serde(default = "yes")]
    pub vent: bool,
    /// Kernel sum below which a particle is at the free surface, 1.
    #[serde(default = "default_surface_threshold")]
    pub surface_threshold: Real,
    /// The slip follows the drag balance with this lag, s, filtering the
    /// bath's acoustic pressure noise (0: instantaneous).
    #[serde(default = "default_slip_relaxation")]
    pub slip_relaxation_time: Real,
    /// The fastest the bath's volume follows its gas fraction, 1/s.
    #[serde(default = "default_swelling_rate")]
    pub swelling_rate: Real,
}

fn default_swelling_rate() -> Real {
    10.0
}
fn default_slip_relaxation() -> Real {
    0.01
}
fn default_rise_speed() -> Real {
    1.0
}
/// One atmosphere, Pa: the ambient pressure of both gas models.
pub(crate) fn default_ambient_pressure() -> Real {
    101_325.0
}
fn default_max_fraction() -> Real {
    0.3
}
fn default_surface_threshold() -> Real {
    DEFAULT_SURFACE_THRESHOLD
}
fn yes() -> bool {
    true
}

impl Default for GasConfig {
    fn default() -> Self {
        Self {
            closure: SlipClosureKind::default(),
            rise_speed: default_rise_speed(),
            pressure_gradient: PressureGradientKind::default(),
            drag_coefficient: None,
            ambient_pressure: default_ambient_pressure(),
            temperature: None,
            max_fraction: default_max_fraction(),
            vent: true,
            surface_threshold: default_surface_threshold(),
            slip_relaxation_time: default_slip_relaxation(),
            swelling_rate: default_swelling_rate(),
        }
    }
}

/// The gas model's key in a `[[fluid_block]]` table.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BlockGasKeys {
    /// Initial gas volume fraction, 1: the block is a mixture whose liquid
    /// is at the bath's pressure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gas_fraction: Option<Real>,
    /// Initial dissolved gas, mol/m^3 of liquid (the [dissolved_gas] model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dissolved_gas: Option<Real>,
}

/// `[[gas_source]]`: gas injected into the bath particles inside a box.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GasSourceConfig {
    /// Lower corner, m.
    pub lo: Vec<Real>,
    /// Upper corner, m.
    pub hi: Vec<Real>,
    /// mol/s (per metre in 2D)
    pub rate: Real,
    /// Start time, s.
    #[serde(default)]
    pub start: Real,
    /// End time, s (absent: never).
    #[serde(default)]
    pub end: Option<Real>,
}

impl GasSourceConfig {
    /// Range checks; keys relative to the source's table.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        boxed("", &self.lo, &self.hi, dimension)?;
        if !(self.rate.is_finite() && self.rate >= 0.0) {
            return Err(ConfigError::new(
                "rate",
                format!("must be >= 0 mol/s, got {}", self.rate),
            ));
        }
        if !(self.start.is_finite() && self.start >= 0.0) {
            return Err(ConfigError::new(
                "start",
                format!("must be >= 0 s, got {}", self.start),
            ));
        }
        if let Some(e) = self.end
            && (e.is_nan() || e <= self.start)
        {
            return Err(ConfigError::new(
                "end",
                format!("must exceed start ({}), got {e}", self.start),
            ));
        }
        Ok(())
    }

    /// The source in `D` dimensions.
    pub fn source<const D: usize>(&self) -> FixedSource<D> {
        FixedSource {
            lo: Vector::<D>::from_iterator(self.lo.iter().copied()),
            hi: Vector::<D>::from_iterator(self.hi.iter().copied()),
            rate: self.rate,
            start: self.start,
            end: self.end.unwrap_or(Real::INFINITY),
        }
    }
}

impl GasConfig {
    /// Range checks of the section's own keys. `with_heat`: the particles
    /// carry a temperature (else `temperature` is required).
    pub fn validate(&self, with_heat: bool) -> Result<(), ConfigError> {
        finite_positive("rise_speed", self.rise_speed, "the rise speed (m/s)")?;
        if let Some(h) = self.drag_coefficient {
            finite_positive("drag_coefficient", h, "H (kg/(m^3 s))")?;
        }
        finite_positive(
            "ambient_pressure",
            self.ambient_pressure,
            "the ambient pressure (Pa)",
        )?;
        match (self.temperature, with_heat) {
            (Some(t), _) => finite_positive("temperature", t, "a temperature (K)")?,
            (None, false) => {
                return Err(ConfigError::new(
                    "temperature",
                    "without [heat], the gas needs a `temperature` (K) to turn moles into volume",
                ));
            }
            (None, true) => {}
        }
        in_open_unit("max_fraction", self.max_fraction)?;
        in_open_unit("surface_threshold", self.surface_threshold)?;
        finite_positive(
            "swelling_rate",
            self.swelling_rate,
            "the swelling rate (1/s)",
        )?;
        if !(self.slip_relaxation_time.is_finite() && self.slip_relaxation_time >= 0.0) {
            return Err(ConfigError::new(
                "slip_relaxation_time",
                format!("must be >= 0 s, got {}", self.slip_relaxation_time),
            ));
        }
        Ok(())
    }

    /// Checks an initial gas fraction given for a block of bath.
    pub fn validate_fraction(&self, eps: Real) -> Result<(), String> {
        if eps.is_finite() && (0.0..self.max_fraction).contains(&eps) {
            Ok(())
        } else {
            Err(format!(
                "must lie in [0, gas.max_fraction = {}), got {eps}",
                self.max_fraction
            ))
        }
    }

    /// The transport for a fluid `config` whose bath has reference density
    /// `bath_density`, kg/m^3, fed by `sources`.
    pub fn transport<const D: usize>(
        &self,
        config: &FluidConfig<D>,
        bath_density: Real,
        sources: &[GasSourceConfig],
    ) -> GasTransport<D> {
        let g = config.gravity.norm();
        let closure: Box<dyn DragClosure<D>> = match self.closure {
            SlipClosureKind::DragBalance => Box::new(LinearDrag {
                coefficient: self
                    .drag_coefficient
                    .unwrap_or(bath_density * g / self.rise_speed),
            }),
            SlipClosureKind::ConstantSlip => Box::new(ConstantSlip {
                speed: self.rise_speed,
            }),
        };
        let mut t = GasTransport::new(
            closure,
            &config.materials,
            config.kernel,
            config.spacing,
            config.smoothing_length,
        );
        t.ambient_pressure = self.ambient_pressure;
        t.temperature = self.temperature.unwrap_or(Real::NAN);
        t.max_fraction = self.max_fraction;
        t.vent = self.vent;
        t.surface_threshold = self.surface_threshold;
        t.slip_relaxation_time = self.slip_relaxation_time;
        t.sph_pressure_gradient = self.pressure_gradient == PressureGradientKind::Sph;
        t.swelling_rate = self.swelling_rate;
        t.sources = sources.iter().map(GasSourceConfig::source::<D>).collect();
        t
    }
}

impl<const D: usize> GasTransport<D> {
    /// The initial gas moles of each particle from its gas fraction `eps`
    /// (a mixture whose liquid is at the particle's pressure: see
    /// `fluid_block.gas_fraction`), at its pressure and temperature (the
    /// particles' temperature field, else the transport's `temperature`).
    pub fn initial_moles(
        &self,
        p: &Particles<D>,
        config: &FluidConfig<D>,
        eps: &[Real],
    ) -> Vec<Real> {
        let eos: Vec<TaitEos5> = config.materials.iter().map(TaitEos5::new).collect();
        let t_field = p.scalar(sph_fluid::heat::TEMPERATURE);
        (0..p.len())
            .map(|a| {
                if p.kind[a] != ParticleKind::Fluid || eps[a] <= 0.0 {
                    return 0.0;
                }
                let m = p.material[a] as usize;
                let rho_l = p.density[a] / (1.0 - eps[a]);
                let gauge = eos[m].pressure(rho_l) - config.materials[m].background_pressure;
                let t = t_field.map_or(self.temperature, |t| t[a]);
                let vm = molar_volume(
                    t,
                    (self.ambient_pressure + gauge).max(0.1 * self.ambient_pressure),
                );
                let vl = p.mass[a] / config.materials[m].density;
                moles_for_fraction(eps[a], vl, vm)
            })
            .collect()
    }
}
