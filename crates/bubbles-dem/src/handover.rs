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

use crate::bubble::{Newborn, moles_in};
use sph_fluid::heat::conduction::TEMPERATURE;
use sph_fluid::{ParticleKind, Particles, Real, Vector};
use sph_kernels::{Domain, NeighbourList};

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

/// Where the held gas is and what it is at.
pub struct HeldGas<'a, const D: usize> {
    /// The bath particles.
    pub particles: &'a Particles<D>,
    /// Their neighbours.
    pub neighbours: &'a NeighbourList,
    /// The domain (periodic axes).
    pub domain: &'a Domain<D>,
    /// Moles held beyond each particle's capacity (`GAS_EXCESS`).
    pub excess: &'a [Real],
    /// The gas temperature without a heat model, K.
    pub temperature: Option<Real>,
    /// The pressure above the bath, Pa.
    pub ambient: Real,
    /// The step, s.
    pub dt: Real,
}

/// The bubbles the held gas makes this step, and the sink rate each
/// particle's continuum gas takes for them, mol/s (both empty when no
/// particle holds excess).
pub fn hand_over<const D: usize>(
    held: &HeldGas<D>,
    config: &FromContinuumConfig,
) -> (Vec<Newborn<D>>, Vec<Real>) {
    let &HeldGas {
        particles: p,
        neighbours: nl,
        domain,
        excess,
        temperature,
        ambient,
        dt,
    } = held;
    let holds = |a: usize| p.kind[a] == ParticleKind::Fluid && excess[a] > 0.0;
    let mut order: Vec<usize> = (0..p.len()).filter(|&a| holds(a)).collect();
    if order.is_empty() {
        return (Vec::new(), Vec::new());
    }
    // Most excess first; ties by particle id, so the draw does not depend
    // on the particles' storage order.
    order.sort_by(|&a, &b| excess[b].total_cmp(&excess[a]).then(p.id[a].cmp(&p.id[b])));
    let field = p.scalar(TEMPERATURE);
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
        let moles = moles_in::<D>(0.5 * config.diameter, t, pressure);
        if !(moles > 0.0 && MAX_TAKE * total >= moles) {
            continue;
        }
        let mut offset = Vector::<D>::zeros();
        let mut velocity = Vector::<D>::zeros();
        for &b in &pocket {
            let w = excess[b] / total;
            offset += domain.displacement(&p.position[b], &p.position[a]) * w;
            velocity += p.velocity[b] * w;
            sink[b] -= moles * w / dt;
            drawn[b] = true;
        }
        let mut centre = p.position[a] + offset;
        domain.wrap(&mut centre);
        births.push(Newborn {
            centre,
            velocity,
            temperature: t,
            pressure,
            moles,
        });
    }
    (births, sink)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::{CellGrid, Kernel, WendlandC2};

    const DX: Real = 0.0025;
    const T: Real = 1773.0;
    const P0: Real = 101_325.0;

    /// A still 2D lattice 12 x 12 at zero gauge pressure, and its pairs.
    fn lattice() -> (Particles<2>, Domain<2>, NeighbourList) {
        let n = 12;
        let mut p = Particles::<2>::default();
        for i in 0..n {
            for j in 0..n {
                let x = Vector::<2>::new((i as Real + 0.5) * DX, (j as Real + 0.5) * DX);
                let v = Vector::<2>::new(0.1, -0.2);
                p.push(
                    ParticleKind::Fluid,
                    0,
                    2800.0 * DX * DX,
                    x,
                    v,
                    2800.0,
                    Vector::<2>::zeros(),
                );
            }
        }
        let d = Domain::<2>::new(
            Vector::<2>::zeros(),
            Vector::<2>::repeat(n as Real * DX),
            [false; 2],
        )
        .unwrap();
        let kernel = Kernel::<WendlandC2, 2>::new(2.0 * DX);
        let mut grid = CellGrid::new(&d, kernel.support());
        grid.bin(&p.position);
        let mut nl = NeighbourList::default();
        nl.build(&grid, &d, &kernel, &p.position);
        (p, d, nl)
    }

    fn held<'a>(
        p: &'a Particles<2>,
        d: &'a Domain<2>,
        nl: &'a NeighbourList,
        excess: &'a [Real],
    ) -> HeldGas<'a, 2> {
        HeldGas {
            particles: p,
            neighbours: nl,
            domain: d,
            excess,
            temperature: Some(T),
            ambient: P0,
            dt: 1e-4,
        }
    }

    #[test]
    fn a_pocket_with_twice_a_bubble_makes_one_at_its_weighted_centre_from_its_own_gas() {
        let (p, d, nl) = lattice();
        let config = FromContinuumConfig { diameter: 0.005 };
        let one = moles_in::<2>(0.0025, T, P0);
        // Two neighbours, 3:1, holding 2.2 bubbles between them.
        let (a, b) = (5 * 12 + 5, 5 * 12 + 6);
        let mut excess = vec![0.0; p.len()];
        excess[a] = 0.75 * 2.2 * one;
        excess[b] = 0.25 * 2.2 * one;
        let (births, sink) = hand_over(&held(&p, &d, &nl, &excess), &config);
        assert_eq!(births.len(), 1);
        let born = &births[0];
        assert!((born.moles / one - 1.0).abs() < 1e-12);
        let centre = p.position[a] * 0.75 + p.position[b] * 0.25;
        assert!(
            (born.centre - centre).norm() < 1e-12 * DX,
            "{:?}",
            born.centre
        );
        assert!((born.velocity - p.velocity[a]).norm() < 1e-12);
        // The sink is the bubble's moles, in proportion to the excess.
        let taken: Real = sink.iter().map(|r| -r * 1e-4).sum();
        assert!((taken / one - 1.0).abs() < 1e-12);
        assert!((sink[a] / sink[b] - 3.0).abs() < 1e-9);
        assert!(
            sink.iter()
                .enumerate()
                .all(|(k, &r)| r == 0.0 || k == a || k == b)
        );
    }

    #[test]
    fn a_pocket_under_twice_a_bubble_waits_and_takes_nothing() {
        let (p, d, nl) = lattice();
        let config = FromContinuumConfig { diameter: 0.005 };
        let one = moles_in::<2>(0.0025, T, P0);
        let mut excess = vec![0.0; p.len()];
        excess[5 * 12 + 5] = 1.9 * one;
        let (births, sink) = hand_over(&held(&p, &d, &nl, &excess), &config);
        assert!(births.is_empty());
        assert!(sink.iter().all(|&r| r == 0.0));
        // No excess anywhere: nothing is even allocated.
        let none = vec![0.0; p.len()];
        let (births, sink) = hand_over(&held(&p, &d, &nl, &none), &config);
        assert!(births.is_empty() && sink.is_empty());
    }

    #[test]
    fn far_apart_pockets_each_make_a_bubble_and_none_draws_twice() {
        let (p, d, nl) = lattice();
        let config = FromContinuumConfig { diameter: 0.005 };
        let one = moles_in::<2>(0.0025, T, P0);
        let mut excess = vec![0.0; p.len()];
        excess[2 * 12 + 2] = 3.0 * one;
        excess[9 * 12 + 9] = 2.5 * one;
        // A neighbour of the first, drawn with it.
        excess[2 * 12 + 3] = 0.5 * one;
        let (births, sink) = hand_over(&held(&p, &d, &nl, &excess), &config);
        assert_eq!(births.len(), 2);
        for (k, &r) in sink.iter().enumerate() {
            assert!(-r * 1e-4 <= MAX_TAKE * excess[k] * (1.0 + 1e-12));
        }
    }

    #[test]
    fn a_diameter_under_the_smallest_bubble_is_refused_by_key() {
        let e = FromContinuumConfig { diameter: 1e-4 }
            .validate(5e-4)
            .unwrap_err();
        assert_eq!(e.key, "diameter");
        assert!(
            FromContinuumConfig { diameter: 5e-3 }
                .validate(5e-4)
                .is_ok()
        );
        assert!(
            FromContinuumConfig {
                diameter: Real::NAN
            }
            .validate(5e-4)
            .is_err()
        );
    }
}
