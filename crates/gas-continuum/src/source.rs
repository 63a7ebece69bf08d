//! A fixed gas source: a molar rate injected into the bath particles inside
//! a box (a lance, a porous plug; the plume validation case).

use serde::{Deserialize, Serialize};
use sph_fluid::{ParticleKind, Particles, Real, Vector};

/// A molar gas rate shared by the bath particles inside a box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct FixedSource<const D: usize> {
    /// Lower corner of the box, m.
    pub lo: Vector<D>,
    /// Upper corner of the box, m.
    pub hi: Vector<D>,
    /// mol/s (per metre in 2D), shared equally by the bath particles inside.
    pub rate: Real,
    /// s: active from `start` to `end`.
    pub start: Real,
    /// End of the active interval (exclusive), s.
    pub end: Real,
}

impl<const D: usize> FixedSource<D> {
    /// Adds this source's rate per particle (mol/s) into `out`; returns
    /// the rate actually placed (0 when no bath particle is inside).
    pub fn add_rates(&self, p: &Particles<D>, time: Real, out: &mut [Real]) -> Real {
        if time < self.start || time >= self.end {
            return 0.0;
        }
        let inside: Vec<usize> = (0..p.len())
            .filter(|&a| {
                p.kind[a] == ParticleKind::Fluid
                    && (0..D).all(|i| (self.lo[i]..=self.hi[i]).contains(&p.position[a][i]))
            })
            .collect();
        if inside.is_empty() {
            return 0.0;
        }
        let each = self.rate / inside.len() as Real;
        for &a in &inside {
            out[a] += each;
        }
        each * inside.len() as Real
    }
}

/// Adds `dt` times the per-particle `rate` to the bath (fluid) particles'
/// `values` only, and returns what was added, mol: a model's sources and
/// its ledger see the same particles.
pub fn add_to_bath<const D: usize>(
    p: &Particles<D>,
    values: &mut [Real],
    rate: &[Real],
    dt: Real,
) -> Real {
    let mut total = 0.0;
    for a in 0..p.len() {
        if p.kind[a] == ParticleKind::Fluid {
            values[a] += dt * rate[a];
            total += dt * rate[a];
        }
    }
    total
}
