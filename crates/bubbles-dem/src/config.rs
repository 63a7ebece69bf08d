//! The bubble model's configuration (`[bubbles]` and `[[bubble_source]]`
//! in a scene): defaults written once, units, and range checks whose
//! errors name the key.

use crate::drag::{DragLaw, SwarmCorrection};
use serde::{Deserialize, Serialize};
use sph_fluid::Real;
use sph_fluid::config::{
    ConfigError, boxed, finite_non_negative, finite_positive, in_open_unit, vector,
};

/// How long a foam bubble lives before it bursts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LifetimeDistribution {
    /// Exponential with mean `foam_lifetime` (the default: bursting as a
    /// memoryless event, so a foam fed at rate R holds R tau bubbles).
    #[default]
    Exponential,
    /// Every bubble lives exactly `foam_lifetime`.
    Fixed,
}

/// `[bubbles.nucleation]`: bubbles born from gas cavities on the solid
/// surfaces the bath wets (nucleation.rs).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NucleationConfig {
    /// Mouth radius r_c of the surfaces' gas cavities, m: a bubble is born
    /// with it, and its Laplace pressure sets the supersaturation a site
    /// needs (1e-4).
    #[serde(default = "default_cavity_radius")]
    pub cavity_radius: Real,
    /// Active cavities per area of wetted solid surface, 1/m^2 (per
    /// length in 2D, 1/m).
    pub site_density: Real,
    /// The gas's contact angle on the solid, degrees: it sets the Fritz
    /// detachment diameter (90).
    #[serde(default = "default_contact_angle")]
    pub contact_angle: Real,
    /// Sites on the walls (the tank and `[[wall]]`s).
    #[serde(default = "yes")]
    pub on_walls: bool,
    /// Sites on the pellets.
    #[serde(default = "yes")]
    pub on_pellets: bool,
    /// Every free fine a site too (`[bubbles.fines]`): its bubble, free at
    /// once, carries it off (fines.rs).
    #[serde(default)]
    pub on_fines: bool,
}

fn default_cavity_radius() -> Real {
    1e-4
}
fn default_contact_angle() -> Real {
    90.0
}

impl NucleationConfig {
    /// Range checks; keys relative to `[bubbles.nucleation]`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite_positive(
            "cavity_radius",
            self.cavity_radius,
            "the cavity mouth radius (m)",
        )?;
        finite_positive(
            "site_density",
            self.site_density,
            "the site density (1/m^2, 1/m in 2D)",
        )?;
        if !(self.contact_angle.is_finite()
            && self.contact_angle > 0.0
            && self.contact_angle < 180.0)
        {
            return Err(ConfigError::new(
                "contact_angle",
                format!("must lie in (0, 180) degrees, got {}", self.contact_angle),
            ));
        }
        if !(self.on_walls || self.on_pellets || self.on_fines) {
            return Err(ConfigError::new(
                "on_walls",
                "with `on_pellets` and `on_fines` also false there is no surface to nucleate on"
                    .to_owned(),
            ));
        }
        Ok(())
    }
}

/// `[bubbles]`: discrete bubbles.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BubbleConfig {
    /// Drag closure: `tomiyama` (slightly contaminated, default) or `schiller_naumann`.
    #[serde(default)]
    pub drag: DragLaw,
    /// Swarm correction of the drag for the local bubble fraction:
    /// `rusche_issa` (default) or `none`.
    #[serde(default)]
    pub swarm: SwarmCorrection,
    /// Added-mass coefficient C_A, 1 (0.5: a sphere).
    #[serde(default = "default_added_mass")]
    pub added_mass_coefficient: Real,
    /// Gas-liquid surface tension sigma, N/m (0.45: slag).
    #[serde(default = "default_surface_tension")]
    pub surface_tension: Real,
    /// Molar mass of the gas, kg/mol (0.028: CO).
    #[serde(default = "default_molar_mass")]
    pub molar_mass: Real,
    /// Pressure above the bath, Pa.
    #[serde(default = "default_ambient_pressure")]
    pub ambient_pressure: Real,
    /// The gas temperature without a heat model, K (with one: the bath's
    /// temperature at the bubble).
    #[serde(default)]
    pub temperature: Option<Real>,
    /// Restitution e of bubble contacts, 1.
    #[serde(default = "default_restitution")]
    pub restitution: Real,
    /// Overrides the contact stiffness, N/m (per metre in 2D). Default:
    /// the bubbles' own Laplace stiffness (contact.rs).
    #[serde(default)]
    pub contact_stiffness: Option<Real>,
    /// Pairs in contact longer than their film-drainage time coalesce.
    #[serde(default = "yes")]
    pub coalescence: bool,
    /// Initial film thickness h0 of the drainage law, m.
    #[serde(default = "default_film_initial")]
    pub film_initial: Real,
    /// Rupture film thickness hf of the drainage law, m.
    #[serde(default = "default_film_rupture")]
    pub film_rupture: Real,
    /// Collisions energetic enough to create a split's surface split a bubble.
    #[serde(default = "yes")]
    pub split: bool,
    /// Smallest bubble diameter a split may make, m.
    #[serde(default = "default_min_diameter")]
    pub min_diameter: Real,
    /// A bubble joins the foam when the bath's kernel sum at its centre
    /// falls below this, 1 (1: deep in the bath; ~0.5: centre on the surface).
    #[serde(default = "default_foam_threshold")]
    pub foam_threshold: Real,
    /// The submerged share at which a foam bubble rests on the bath, 1.
    #[serde(default = "default_rest_fraction")]
    pub foam_rest_fraction: Real,
    /// Mean lifetime tau of a foam bubble before it bursts, s (0.72: the
    /// Zhang-Fruehan foam index of slag at d = 10 mm).
    #[serde(default = "default_lifetime")]
    pub foam_lifetime: Real,
    /// `exponential` (default) or `fixed`.
    #[serde(default)]
    pub lifetime_distribution: LifetimeDistribution,
    /// Foam bubbles cohere while their gap is below this share of their
    /// reduced radius, 1.
    #[serde(default = "default_cohesion_range")]
    pub foam_cohesion_range: Real,
    /// The bubble's share of the bath is spread with smoothing length
    /// `share_smoothing` x max(h, r), 1 (>= 1). At 2 (the default) an 8 mm
    /// bubble at dx = 5 mm puts at most ~0.08 into a particle's gas
    /// fraction, and changes it at ~1/s as it rises; at 1 the peaks were 4x
    /// that and the 2D bubble scene's bath broke down at 0.15 s (a particle
    /// compressed 20 % by a fraction rising faster than it could swell).
    #[serde(default = "default_share_smoothing")]
    pub share_smoothing: Real,
    /// Largest gas fraction a bath particle takes from bubbles, 1.
    #[serde(default = "default_max_fraction")]
    pub max_fraction: Real,
    /// Fastest rise of a bath particle's gas fraction as a new bubble's
    /// share is phased in, 1/s.
    #[serde(default = "default_swelling_rate")]
    pub swelling_rate: Real,
    /// Bubbles act on the bath (their volume and forces); `false`: one-way.
    #[serde(default = "yes")]
    pub two_way: bool,
    /// The shear lift of Tomiyama et al. (2002) on submerged bubbles
    /// (lift.rs), from the vorticity over the bubble's share.
    #[serde(default)]
    pub lift: bool,
    /// Two-way, the drag sees the liquid's velocity less the flow the
    /// bubble's own reaction and volume induce at it, by the regularised
    /// Oseen model of self_induced.rs. Off by default: measured, the model
    /// over-corrects (3D, 10 mm in slag: -6.6 % and -3.0 % from Tomiyama at
    /// shares 2 and 3, against +1.9 % and +0.7 % uncorrected).
    #[serde(default)]
    pub self_induced_correction: bool,
    /// Submerged bubbles grow from the bath's dissolved gas, or dissolve
    /// into it (growth.rs); needs `[dissolved_gas]` and a material with a
    /// solubility law.
    #[serde(default)]
    pub mass_transfer: bool,
    /// `[bubbles.nucleation]`: bubbles born on the solid surfaces from the
    /// dissolved gas (nucleation.rs); needs `mass_transfer`.
    #[serde(default)]
    pub nucleation: Option<NucleationConfig>,
    /// `[bubbles.breakup]`: bubbles break in high shear (breakup.rs).
    #[serde(default)]
    pub breakup: Option<crate::breakup::BreakupConfig>,
    /// `[bubbles.from_continuum]`: the continuum gas held beyond the
    /// largest gas fraction becomes bubbles (handover.rs); needs `[gas]`.
    #[serde(default)]
    pub from_continuum: Option<crate::handover::FromContinuumConfig>,
    /// `[bubbles.fines]`: fine solids the bath carries and the bubbles
    /// float (fines.rs); none: no fines.
    #[serde(default)]
    pub fines: Option<crate::fines::FinesConfig>,
    /// Seed of the foam's lifetimes, the nucleation sites and the fines'
    /// placement and attachments, 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_added_mass() -> Real {
    0.5
}
fn default_surface_tension() -> Real {
    0.45
}
fn default_molar_mass() -> Real {
    0.028
}
fn default_ambient_pressure() -> Real {
    101_325.0
}
fn default_restitution() -> Real {
    0.5
}
fn yes() -> bool {
    true
}
fn default_share_smoothing() -> Real {
    2.0
}
fn default_film_initial() -> Real {
    1e-4
}
fn default_film_rupture() -> Real {
    1e-8
}
fn default_min_diameter() -> Real {
    1e-3
}
fn default_foam_threshold() -> Real {
    0.6
}
fn default_rest_fraction() -> Real {
    0.5
}
fn default_lifetime() -> Real {
    0.72
}
fn default_cohesion_range() -> Real {
    0.1
}
fn default_max_fraction() -> Real {
    0.5
}
fn default_swelling_rate() -> Real {
    10.0
}
fn default_seed() -> u64 {
    1
}

// Every default from the serde attributes' functions, so each is written once.
impl Default for BubbleConfig {
    fn default() -> Self {
        BubbleConfig {
            drag: DragLaw::default(),
            swarm: SwarmCorrection::default(),
            added_mass_coefficient: default_added_mass(),
            surface_tension: default_surface_tension(),
            molar_mass: default_molar_mass(),
            ambient_pressure: default_ambient_pressure(),
            temperature: None,
            restitution: default_restitution(),
            contact_stiffness: None,
            coalescence: true,
            film_initial: default_film_initial(),
            film_rupture: default_film_rupture(),
            split: true,
            min_diameter: default_min_diameter(),
            foam_threshold: default_foam_threshold(),
            foam_rest_fraction: default_rest_fraction(),
            foam_lifetime: default_lifetime(),
            lifetime_distribution: LifetimeDistribution::default(),
            foam_cohesion_range: default_cohesion_range(),
            share_smoothing: default_share_smoothing(),
            max_fraction: default_max_fraction(),
            swelling_rate: default_swelling_rate(),
            two_way: true,
            lift: false,
            self_induced_correction: false,
            mass_transfer: false,
            nucleation: None,
            breakup: None,
            from_continuum: None,
            fines: None,
            seed: default_seed(),
        }
    }
}

impl BubbleConfig {
    /// Range checks; a key in the error is relative to `[bubbles]`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite_non_negative(
            "added_mass_coefficient",
            self.added_mass_coefficient,
            "the added-mass coefficient",
        )?;
        finite_positive(
            "surface_tension",
            self.surface_tension,
            "the surface tension (N/m)",
        )?;
        finite_positive("molar_mass", self.molar_mass, "the molar mass (kg/mol)")?;
        finite_positive(
            "ambient_pressure",
            self.ambient_pressure,
            "the ambient pressure (Pa)",
        )?;
        if let Some(t) = self.temperature {
            finite_positive("temperature", t, "the gas temperature (K)")?;
        }
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(ConfigError::new(
                "restitution",
                format!("must lie in (0, 1], got {}", self.restitution),
            ));
        }
        if let Some(k) = self.contact_stiffness {
            finite_positive("contact_stiffness", k, "the contact stiffness (N/m)")?;
        }
        finite_positive(
            "film_initial",
            self.film_initial,
            "the initial film thickness (m)",
        )?;
        finite_positive(
            "film_rupture",
            self.film_rupture,
            "the rupture film thickness (m)",
        )?;
        if self.film_rupture >= self.film_initial {
            return Err(ConfigError::new(
                "film_rupture",
                format!(
                    "the rupture thickness ({} m) must be below the initial one ({} m)",
                    self.film_rupture, self.film_initial
                ),
            ));
        }
        finite_positive(
            "min_diameter",
            self.min_diameter,
            "the smallest diameter (m)",
        )?;
        in_open_unit("foam_threshold", self.foam_threshold)?;
        in_open_unit("foam_rest_fraction", self.foam_rest_fraction)?;
        finite_positive("foam_lifetime", self.foam_lifetime, "the foam lifetime (s)")?;
        finite_non_negative(
            "foam_cohesion_range",
            self.foam_cohesion_range,
            "the cohesion range",
        )?;
        if !(self.share_smoothing.is_finite() && self.share_smoothing >= 1.0) {
            return Err(ConfigError::new(
                "share_smoothing",
                format!("must be at least 1, got {}", self.share_smoothing),
            ));
        }
        in_open_unit("max_fraction", self.max_fraction)?;
        finite_positive(
            "swelling_rate",
            self.swelling_rate,
            "the swelling rate (1/s)",
        )?;
        if let Some(b) = &self.breakup {
            b.validate().map_err(|e| e.within("breakup"))?;
        }
        if let Some(f) = &self.from_continuum {
            f.validate(self.min_diameter)
                .map_err(|e| e.within("from_continuum"))?;
        }
        if let Some(n) = &self.nucleation {
            n.validate().map_err(|e| e.within("nucleation"))?;
            if n.on_fines && self.fines.is_none() {
                return Err(ConfigError::new(
                    "nucleation.on_fines",
                    "there are no fines to nucleate on: add [bubbles.fines]".to_owned(),
                ));
            }
            if !self.mass_transfer {
                return Err(ConfigError::new(
                    "nucleation",
                    "a nucleated bubble grows by mass transfer: set `mass_transfer = true`"
                        .to_owned(),
                ));
            }
        }
        Ok(())
    }
}

/// `[[bubble_source]]`: bubbles injected at a point or in a box.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BubbleSourceConfig {
    /// A point source, m.
    #[serde(default)]
    pub position: Option<Vec<Real>>,
    /// Lower corner of a box source, m (bubbles born uniformly in it).
    #[serde(default)]
    pub lo: Option<Vec<Real>>,
    /// Upper corner of a box source, m.
    #[serde(default)]
    pub hi: Option<Vec<Real>>,
    /// Bubbles per second (per metre of depth in 2D), 1/s.
    #[serde(default)]
    pub bubbles_per_second: Option<Real>,
    /// Gas per second (per metre of depth in 2D), mol/s.
    #[serde(default)]
    pub moles_per_second: Option<Real>,
    /// Diameter at birth, m (the median when `diameter_log_sd` > 0).
    pub diameter: Real,
    /// Standard deviation of ln d of a log-normal diameter, 1 (0: all `diameter`).
    #[serde(default)]
    pub diameter_log_sd: Real,
    /// First time of injection, s.
    #[serde(default)]
    pub start: Real,
    /// Last time of injection, s (none: to the end).
    #[serde(default)]
    pub end: Option<Real>,
    /// Seed of the positions and diameters (none: the source's number).
    #[serde(default)]
    pub seed: Option<u64>,
}

impl BubbleSourceConfig {
    /// Range checks for a `dimension`-D scene; keys relative to the entry.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        match (&self.position, &self.lo, &self.hi) {
            (Some(p), None, None) => vector("position", p, dimension)?,
            (None, Some(lo), Some(hi)) => boxed("", lo, hi, dimension)?,
            _ => {
                return Err(ConfigError::new(
                    "position",
                    "give either `position` (a point source) or `lo` and `hi` (a box)",
                ));
            }
        }
        match (self.bubbles_per_second, self.moles_per_second) {
            (Some(r), None) => finite_positive("bubbles_per_second", r, "the bubble rate (1/s)")?,
            (None, Some(r)) => finite_positive("moles_per_second", r, "the gas rate (mol/s)")?,
            _ => {
                return Err(ConfigError::new(
                    "bubbles_per_second",
                    "give exactly one of `bubbles_per_second` and `moles_per_second`",
                ));
            }
        }
        finite_positive("diameter", self.diameter, "the diameter (m)")?;
        finite_non_negative(
            "diameter_log_sd",
            self.diameter_log_sd,
            "the spread of ln d",
        )?;
        if self.diameter_log_sd > 1.0 {
            return Err(ConfigError::new(
                "diameter_log_sd",
                format!(
                    "at most 1 (diameters spread over e^{{+-3}} = 20x either way), got {}",
                    self.diameter_log_sd
                ),
            ));
        }
        finite_non_negative("start", self.start, "the start time (s)")?;
        if let Some(end) = self.end
            && !(end.is_finite() && end > self.start)
        {
            return Err(ConfigError::new(
                "end",
                format!("must be after `start` ({} s), got {end}", self.start),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_name_their_key() {
        BubbleConfig::default().validate().unwrap();
        let c = BubbleConfig {
            restitution: 1.5,
            ..BubbleConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "restitution");
        let c = BubbleConfig {
            film_rupture: 1e-3,
            ..BubbleConfig::default()
        };
        assert_eq!(c.validate().unwrap_err().key, "film_rupture");
    }

    #[test]
    fn a_source_is_a_point_or_a_box_with_one_rate() {
        let mut s = BubbleSourceConfig {
            position: Some(vec![0.1, 0.0]),
            lo: None,
            hi: None,
            bubbles_per_second: Some(10.0),
            moles_per_second: None,
            diameter: 0.01,
            diameter_log_sd: 0.0,
            start: 0.0,
            end: None,
            seed: None,
        };
        s.validate(2).unwrap();
        assert_eq!(s.validate(3).unwrap_err().key, "position");
        s.moles_per_second = Some(1.0);
        assert_eq!(s.validate(2).unwrap_err().key, "bubbles_per_second");
        s.moles_per_second = None;
        s.end = Some(0.0);
        assert_eq!(s.validate(2).unwrap_err().key, "end");
    }
}
