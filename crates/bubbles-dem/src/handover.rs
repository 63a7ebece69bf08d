//! Continuum to discrete (`[bubbles.from_continuum]`): the continuum gas a
//! bath particle holds beyond its capacity at the largest gas fraction
//! (gas-continuum's transport publishes it as `GAS_EXCESS`) becomes
//! discrete bubbles of a documented diameter, so the gas keeps moving.
//!
//! Without it that gas is held: it cannot swell its particle further nor
//! flow into neighbours already full, and piles up where the gas is made
//! faster than the continuum's slip can carry it (under floating pellets,
//! at a lance). A real bath does not hold it either: past a gas fraction of
//! ~0.3 a dispersion of small bubbles coalesces into larger ones, which
//! rise on their own (the bubbly-to-churn transition, Taitel, Bornea and
//! Dukler 1980). The diameter of those bubbles is the model's parameter;
//! the continuum's closure stands for the small ones.
//!
//! Rule: each step, from the particle holding the most excess down, a
//! particle and the bath neighbours in its support that hold excess (and
//! were not drawn on this step) form a pocket. When half the pocket's
//! excess fills a bubble of the diameter at the particle's pressure and
//! temperature, the bubble is born at the pocket's excess-weighted centre
//! with its excess-weighted velocity, and its moles leave the pocket's
//! particles in proportion to their excess (a sink handed to the
//! continuum, so both ledgers see the same moles). Taking at most half
//! keeps the sink within the moles a particle still holds when the
//! continuum's transport has moved some on before it takes the sink; what
//! a take would overdraw is counted apart (`gas_overdrawn`).

use crate::bubble::moles_in;
use sph_fluid::heat::conduction::TEMPERATURE;
use sph_fluid::{ParticleKind, Real, StepContext, Vector};

/// The share of a pocket's excess one bubble may take, 1.
pub const MAX_TAKE: Real = 0.5;

/// `[bubbles.from_continuum]`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FromContinuumConfig {
    /// Diameter of the bubbles the held gas becomes, m (at the liquid's
    /// pressure and temperature where it is born).
    pub diameter: Real,
}

impl FromContinuumConfig {
    /// Range checks; keys relative to `[bubbles.from_continuum]`.
    pub fn validate(&self, min_diameter: Real) -> Result<(), sph_fluid::ConfigError> {
        if !(self.diameter.is_finite() && self.diameter >= min_diameter) {
            return Err(sph_fluid::ConfigError::new(
                "diameter",
                format!(
                    "must be a finite diameter (m) of at least bubbles.min_diameter ({min_diameter} m), got {}",
                    self.diameter
                ),
            ));
        }
        Ok(())
    }
}

/// A bubble made of held continuum gas, due at the next advance.
#[derive(Clone, Debug, PartialEq)]
pub struct HandOverBirth<const D: usize> {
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

/// The bubbles the held gas `excess` (mol per particle) makes this step,
/// and the sink rate each particle's continuum gas takes for them, mol/s
/// (empty when no particle holds excess). `temperature` is the gas's
/// without a heat model, K; `ambient` the pressure above the bath, Pa.
pub fn hand_over<const D: usize>(
    ctx: &StepContext<D>,
    excess: &[Real],
    config: &FromContinuumConfig,
    temperature: Option<Real>,
    ambient: Real,
) -> (Vec<HandOverBirth<D>>, Vec<Real>) {
    let p = ctx.particles;
    let holds = |a: usize| p.kind[a] == ParticleKind::Fluid && excess[a] > 0.0;
    let mut order: Vec<usize> = (0..p.len()).filter(|&a| holds(a)).collect();
    if order.is_empty() {
        return (Vec::new(), Vec::new());
    }
    // Most excess first; ties by index, so the draw is reproducible.
    order.sort_by(|&a, &b| excess[b].total_cmp(&excess[a]).then(a.cmp(&b)));
    let field = p.scalar(TEMPERATURE);
    let domain = ctx.domain();
    let nl = ctx.neighbours;
    let mut drawn = vec![false; p.len()];
    let mut sink = vec![0.0; p.len()];
    let mut births = Vec::new();
    let mut pocket = Vec::new();
    for a in order {
        if drawn[a] {
            continue;
        }
        pocket.clear();
        pocket.push(a);
        let pairs = nl.of(a);
        for k in 0..pairs.len() {
            let b = pairs.index[k] as usize;
            if holds(b) && !drawn[b] {
                pocket.push(b);
            }
        }
        let total: Real = pocket.iter().map(|&b| excess[b]).sum();
        let t = match (field, temperature) {
            (Some(t), _) => t[a],
            (None, Some(t)) => t,
            (None, None) => continue,
        };
        let pressure = ambient + p.pressure[a].max(0.0);
        let moles = moles_in(0.5 * config.diameter, t, pressure, D);
        if !(moles > 0.0 && MAX_TAKE * total >= moles) {
            continue;
        }
        let mut offset = Vector::<D>::zeros();
        let mut velocity = Vector::<D>::zeros();
        for &b in &pocket {
            let w = excess[b] / total;
            offset += domain.displacement(&p.position[b], &p.position[a]) * w;
            velocity += p.velocity[b] * w;
            sink[b] -= moles * w / ctx.dt;
            drawn[b] = true;
        }
        let mut centre = p.position[a] + offset;
        domain.wrap(&mut centre);
        births.push(HandOverBirth {
            centre,
            velocity,
            temperature: t,
            pressure,
            moles,
        });
    }
    (births, sink)
}
