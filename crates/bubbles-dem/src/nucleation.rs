//! Bubbles born on the solid surfaces from the dissolved gas (behaviours 8
//! and 9 of the paper's list), held there until they detach.
//!
//! **Where and when.** Gas-liquid nucleation on a smooth surface or in the
//! bulk (classical theory) needs a supersaturation of hundreds at slag's
//! surface tension and does not happen; bubbles are born instead from gas
//! already trapped in the surface's cavities (type IV nucleation, Jones,
//! Evans & Galvin 1999). A cavity of mouth radius r_c releases a bubble
//! when the bath around it can feed a bubble of that radius,
//!
//!   C > C_sat(p_l + (D - 1) sigma / r_c, T),
//!
//! a supersaturation threshold of (D - 1) sigma / (r_c p_l) for a Henry
//! gas (1e-4 m in slag at 1 atm: 0.089). The sites are the solid particles
//! of the surface the bath wets at the start (walls, pellets), each one a
//! site with probability N_s dx^(D-1) for a site density N_s (per m^2,
//! per m in 2D), drawn once with the phase's seed; a pellet's sites move
//! with it. The new bubble, of radius r_c, takes its gas from the
//! particles around it with its share's weights (none gives more than
//! half of what it holds, or the site waits).
//!
//! **How often.** A site holds one bubble at a time. The bubble grows by
//! mass transfer at the rate the local dissolved gas sets (growth.rs) and
//! detaches at the Fritz diameter,
//!
//!   d_F = 0.0208 theta sqrt(sigma / (g (rho_l - rho_g)))
//!
//! (Fritz 1935; theta the contact angle in degrees): 7.6 mm for slag at
//! 90 degrees. Then the site may nucleate again. The frequency per site is
//! the inverse of the growth time, so the dissolved gas available sets
//! the rate. Without gravity nothing detaches.
//!
//! **Held.** An attached bubble sits on its site's outward normal, its
//! surface on the solid's (dx/2 beyond the particle), and moves with it.
//! The liquid's forces on it (pressure gradient, drag, added mass) go, with
//! its contacts, to the site's particle: a pellet carrying bubbles is
//! lifted by them (flotation), while the bath takes the liquid's reaction
//! as from any bubble.

use crate::bubble::{Bubble, BubbleState};
use serde::{Deserialize, Serialize};
use sph_fluid::{ParticleKind, Particles, Real, Vector};
use sph_kernels::{Domain, NeighbourList};
use std::collections::HashSet;

/// A cavity on a solid surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Site<const D: usize> {
    /// The solid particle's id.
    pub particle: u64,
    /// Where that particle was in the particle arrays at the last lookup.
    pub index: usize,
    /// The unit normal out of the solid there, at the last lookup.
    pub normal: Vector<D>,
    /// The bubble held there, by id.
    pub bubble: Option<u64>,
}

/// The Fritz detachment diameter, m, at contact angle `theta` (degrees),
/// surface tension `sigma` (N/m), gravity `g` (m/s^2) and density
/// difference `delta_rho` (kg/m^3); infinite without gravity.
pub fn fritz_diameter(theta: Real, sigma: Real, g: Real, delta_rho: Real) -> Real {
    if g * delta_rho <= 0.0 {
        return Real::INFINITY;
    }
    0.0208 * theta * (sigma / (g * delta_rho)).sqrt()
}

/// The solid particles of the wetted surface: of an allowed kind, with a
/// fluid neighbour nearer than 1.5 dx (the first layer only: the deeper
/// layers of a wall see fluid too, within the support).
pub fn surface_particles<const D: usize>(
    p: &Particles<D>,
    neighbours: &NeighbourList,
    domain: &Domain<D>,
    spacing: Real,
    walls: bool,
    pellets: bool,
) -> Vec<usize> {
    let reach = (1.5 * spacing).powi(2);
    (0..p.len())
        .filter(|&a| match p.kind[a] {
            ParticleKind::Boundary => walls,
            ParticleKind::Rigid => pellets,
            ParticleKind::Fluid => false,
        })
        .filter(|&a| {
            let pairs = neighbours.of(a);
            (0..pairs.len()).any(|k| {
                let b = pairs.index[k] as usize;
                p.kind[b] == ParticleKind::Fluid
                    && domain
                        .displacement(&p.position[a], &p.position[b])
                        .norm_squared()
                        < reach
            })
        })
        .collect()
}

/// Unit normal out of the solid at its particle a: toward the mean of
/// its fluid neighbours within 1.5 dx (zero if none).
pub fn outward_normal<const D: usize>(
    p: &Particles<D>,
    neighbours: &NeighbourList,
    domain: &Domain<D>,
    spacing: Real,
    a: usize,
) -> Vector<D> {
    let reach = (1.5 * spacing).powi(2);
    let pairs = neighbours.of(a);
    let mut sum = Vector::<D>::zeros();
    for k in 0..pairs.len() {
        let b = pairs.index[k] as usize;
        if p.kind[b] == ParticleKind::Fluid {
            let r = domain.displacement(&p.position[b], &p.position[a]);
            if r.norm_squared() < reach {
                sum += r;
            }
        }
    }
    let n = sum.norm();
    if n > 0.0 { sum / n } else { sum }
}

/// Where a bubble of radius r held at solid particle a sits: on the
/// outward normal, its surface on the solid's (dx/2 beyond the particle).
pub fn held_centre<const D: usize>(
    p: &Particles<D>,
    a: usize,
    normal: &Vector<D>,
    spacing: Real,
    radius: Real,
) -> Vector<D> {
    p.position[a] + normal * (0.5 * spacing + radius)
}

/// Finds particles by id: at the cached index while it still holds the
/// particle (between re-sorts), else through a map of every id built at
/// the first miss and kept for the finder's life, so a re-sort costs one
/// pass over the particles, not one per site.
pub struct ParticleFinder<'a, const D: usize> {
    particles: &'a Particles<D>,
    by_id: Option<Vec<u32>>,
}

impl<'a, const D: usize> ParticleFinder<'a, D> {
    /// A finder over `particles`.
    pub fn new(particles: &'a Particles<D>) -> Self {
        Self {
            particles,
            by_id: None,
        }
    }

    /// The index of the particle with `id` (`cached`: where it was).
    pub fn find(&mut self, id: u64, cached: usize) -> Option<usize> {
        let p = self.particles;
        if p.id.get(cached) == Some(&id) {
            return Some(cached);
        }
        let map = self.by_id.get_or_insert_with(|| {
            let top = p.id.iter().copied().max().map_or(0, |m| m as usize + 1);
            let mut map = vec![u32::MAX; top];
            for (a, &i) in p.id.iter().enumerate() {
                map[i as usize] = a as u32;
            }
            map
        });
        map.get(id as usize)
            .copied()
            .filter(|&a| a != u32::MAX)
            .map(|a| a as usize)
    }
}

/// Frees the sites whose bubble is gone or no longer attached, and lets
/// go of attached bubbles no site holds (a split's second daughter).
pub fn reconcile<const D: usize>(sites: &mut [Site<D>], bubbles: &mut [Bubble<D>]) {
    let attached: HashSet<u64> = bubbles
        .iter()
        .filter(|b| b.state == BubbleState::Attached)
        .map(|b| b.id)
        .collect();
    for s in sites.iter_mut() {
        if s.bubble.is_some_and(|id| !attached.contains(&id)) {
            s.bubble = None;
        }
    }
    let held: HashSet<u64> = sites.iter().filter_map(|s| s.bubble).collect();
    for b in bubbles.iter_mut() {
        if b.state == BubbleState::Attached && !held.contains(&b.id) {
            b.state = BubbleState::Submerged;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fritz_diameter_of_slag() {
        // 0.0208 * 90 * sqrt(0.45 / (9.81 * 2800)) = 7.58 mm.
        let d = fritz_diameter(90.0, 0.45, 9.81, 2800.0);
        assert!((d - 7.577e-3).abs() < 1e-6, "{d}");
        assert!(fritz_diameter(90.0, 0.45, 0.0, 2800.0).is_infinite());
    }

    #[test]
    fn sites_and_bubbles_are_reconciled() {
        let mut b = Bubble::<2>::new(7, Vector::<2>::zeros(), 1e-3, 1773.0, 1e5);
        b.state = BubbleState::Attached;
        let mut orphan = b.clone();
        orphan.id = 8;
        let mut bubbles = vec![b, orphan];
        let mut sites = vec![
            Site {
                particle: 1,
                index: 0,
                normal: Vector::<2>::zeros(),
                bubble: Some(7),
            },
            Site {
                particle: 2,
                index: 1,
                normal: Vector::<2>::zeros(),
                bubble: Some(9),
            },
        ];
        reconcile(&mut sites, &mut bubbles);
        assert_eq!(sites[0].bubble, Some(7));
        assert_eq!(sites[1].bubble, None, "bubble 9 is gone");
        assert_eq!(bubbles[0].state, BubbleState::Attached);
        assert_eq!(bubbles[1].state, BubbleState::Submerged, "no site holds 8");
        // A held bubble that detached frees its site.
        bubbles[0].state = BubbleState::Submerged;
        reconcile(&mut sites, &mut bubbles);
        assert_eq!(sites[0].bubble, None);
    }

    #[test]
    fn the_finder_follows_a_re_sort_and_misses_what_is_gone() {
        let mut p = Particles::<2>::default();
        let zero = Vector::<2>::zeros();
        for _ in 0..5 {
            p.push(
                sph_fluid::ParticleKind::Fluid,
                0,
                1.0,
                zero,
                zero,
                1.0,
                zero,
            );
        }
        // Re-sorted: ids 4, 3, 2, 1, 0; id 2 then dropped.
        p.id = vec![4, 3, 1, 0];
        let mut f = ParticleFinder::new(&p);
        assert_eq!(f.find(3, 1), Some(1), "the cached index still holds it");
        assert_eq!(f.find(0, 0), Some(3));
        assert_eq!(f.find(4, 2), Some(0));
        assert_eq!(f.find(2, 2), None);
        assert_eq!(f.find(99, 0), None);
    }
}
