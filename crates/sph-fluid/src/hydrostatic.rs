//! The hydrostatic split of the pressure term (docs/references.md,
//! "Hydrostatic split").
//!
//! Why: the symmetric pressure term of eq 4 is not zeroth-order
//! consistent. Its error, -2 p_a / rho_a^2 sum_b m_b grad_a W_ab, pushes a
//! particle towards an even spacing with a strength proportional to the
//! absolute pressure, so a deep bath behaves like a particle crystal whose
//! shear stiffness grows with depth: a body that must push the bath aside
//! slowly meets a yield stress of the order of a per cent of rho g depth.
//! Measured (near-neutral disc, D 15 mm, rho 2000 in 2800, mu 0.3, D/dx 8):
//! its mean rise speed over 0.15-0.3 s fell from 0.04 to 0.02 to 0.003 m/s
//! with its depth 0.07, 0.17 and 0.37 m, against 0.19 m/s from its drag.
//!
//! What: the pair term acts on p' = p - p_ref only and every particle gets
//! the reference's gradient analytically, -grad p_ref / rho_a, so the total
//! is unchanged in the continuum while the crystal's stiffness scales with
//! p', which is small in a bath near rest. The reference is the weight of a
//! column of density theta rho_min (rho_min the lightest fluid material's
//! reference density) below the lowest point of the free surface z_s,
//!   p_ref = theta rho_min |g| F(z_s - z),
//! with z the height against gravity and F a ramp, s = z_s - z:
//!   F = 0 above z_s, F = s below z_s - L, and between (t = s / L)
//!   F = L (5 t^3 - 5 t^4 + t^6), F' = 15 t^2 - 20 t^3 + 6 t^5.
//! F and F' are continuous and F'' vanishes at both ends (C2), so the
//! reference is smooth where the kernel meets it, and the surface layer
//! (the top 2 h, where kernels are truncated and F is below 7 % of s;
//! 5.5 % with the ramp of before) keeps nearly the standard form. F'
//! overshoots to 1.55 near t = 0.62 so that F(L) = L: below the ramp the
//! whole column theta rho_min g s is taken out, with no deficit. F(s) <= s
//! throughout (the largest deficit, 0.21 L, near t = 0.35), and the
//! bath's weighing density is at least
//! theta rho_min (theta < 1 leaves room for gas, a hot fluid's buoyancy
//! and the bath's pressure dips), so p' >= 0 wherever the bath is near
//! hydrostatic and nothing is put in tension. The SPH gradient of p_ref
//! errs by about sigma^2 / 2 times its third derivative, of the order of
//! theta rho g (h / L)^2 max |F'''| / 10 with max |F'''| = 30: with
//! L = 16 h about 1 % of rho g in the ramp, and nothing below it.
//!
//! Before 2026-12-25 the ramp was F' = 3 t^2 - 2 t^3 over 8 h, which ends
//! at F = s - L/2: 4 h of the column (5.2 dx at h = 1.3 dx) stayed in p'
//! at every depth below it, more than the 2 % that theta = 0.98 leaves
//! in any bath shallower than 260 dx, and it stiffened the arrangement as
//! the column does. Measured against it (temporary builds, then this
//! code): a free-surface film down a 0.004 slope at h = 1.3 dx
//! (validation `inclined_film_2d`) 61 % -> 19 % off; the open heated
//! bath's Nusselt number 22.8 % -> 15.5 % low; the bubbles' force on a
//! plate 5.0 % -> 0.27 % off, a bubbly column's rise 5.5 % -> 1.8 %; at
//! a cost in the gassy baths' levels (the swelling level 0.02 % -> 2.9 %,
//! the hand-over's vented rate 0.29 % -> 1.3 %; tolerances 5 %). The
//! near-neutral 3D pellet of the full ladder (D/dx 8, h = 1.3 dx) rises
//! 6.6 % slow instead of 26.5 %, the light one 3.1 % instead of 12.2 %.
//! Where a body sits inside the ramp it costs: the light 3D pellet at
//! D/dx 5, timed 20 to 10 dx below the surface, 20.6 % slow instead of
//! 16.2 %, and a two-way bubble in 3D (18 to 10 dx below) +5.7 % fast
//! instead of +1.9 % (in 2D, below the ramp, +6.6 % instead of +16.4 %).
//! The
//! same overshooting profile over 8 h (its SPH error five times the old
//! ramp's) broke three quick rows.
//! A scene whose free surface reaches the floor (a collapsing column) has
//! z_s at the floor and runs the standard form.
//!
//! A closed, full box has no free surface; its level is its highest fluid
//! particle. There is no surface below which p' must stay >= 0, and the
//! uniform offset (`with_offset`, the smallest p - p_ref) keeps it so
//! anyway, so the reference there is the whole column of the lightest
//! fluid, rho_min g (theta = 1 whatever the fraction), linear through the
//! box and on into the walls above its top particle: no ramp. Both the
//! 10 % left by theta = 0.9 (0.1 rho g H at the floor of a box H deep)
//! and the ramp's departure from the column under the lid (up to
//! 4 theta rho g h with the ramp of then) had stayed in p' and stiffened
//! the arrangement as the column does. In the differentially heated cavity
//! (validation `natural_convection_cavity_2d`, Ra 1e4, L/dx 30,
//! h = 1.3 dx, g = 71 m/s^2) the mean Nusselt number went
//! from 1.856 with theta = 0.9 and the ramp to 2.082 without the ramp and
//! 2.140 with theta = 1 as well (de Vahl Davis: 2.243); before the split
//! reached closed boxes at all it was 1.27.
//!
//! A rigid body's particles get the same analytic term: summed over the
//! body it is -integral of grad p_ref over the body's volume below z_s,
//! which is exactly the reference's force on the wetted surface because
//! p_ref vanishes at and above z_s (the part of a floating body that is
//! below z_s is wetted all round; in a closed box a body is wetted all
//! round and the same holds). Momentum: the pair part still conserves
//! it pairwise; the analytic part is an external field like gravity, whose
//! reaction the walls no longer carry through pair forces.

use crate::{ParticleKind, Particles, Real, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sph_kernels::NeighbourList;

/// Kernel sum below which a fluid particle is on the free surface.
const FREE_SURFACE: Real = 0.85;
/// The ramp length L in smoothing lengths (module documentation).
const RAMP: Real = 16.0;

/// The reference pressure field of one step (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydrostaticReference<const D: usize> {
    /// theta rho_min g, Pa/m (a vector along gravity).
    weight: Vector<D>,
    /// |weight|, Pa/m.
    weight_norm: Real,
    /// rho_min g, Pa/m: the closed box's column (theta = 1).
    full_weight: Vector<D>,
    /// Unit vector against gravity.
    up: Vector<D>,
    /// Ramp length L, m.
    ramp: Real,
    /// Height of the lowest free-surface particle, m (infinite: none),
    /// on this rank until `with_levels` gives the whole domain's.
    surface: Real,
    /// Height of the highest fluid particle, m (as `surface`).
    top: Real,
    /// A uniform pressure added to the reference, Pa (closed boxes only:
    /// `with_offset`).
    offset: Real,
}

/// The `physics.hydrostatic_split` setting.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydrostaticSplit {
    /// theta: the fraction of the lightest fluid's reference weight taken
    /// out of the pair term (`Default`: 0.98, room for a 2 % dip below the
    /// column; the driver lowers it to 1 - the gas models' cap in a gassy
    /// bath and by a hot bath's lightening; a closed, full box takes out
    /// the whole column whatever it is). Required in a scene's table: an
    /// empty table would otherwise stand for 0.98 and pass over the
    /// driver's gassy default.
    pub fraction: Real,
}

/// 0.98: measured (2026-12-25, the quick ladder and the full ladder's
/// near-neutral 3D pellet) against the 0.9 of before: the 2D light
/// pellet's rise-speed error 6.3 -> 5.4 %, the 3D near-neutral pellet's
/// 36.8 % (measured 2026-12-24) -> 26.5 %, `hydrostatic_2d`'s floor
/// pressure 0.39 -> 0.31 %, every other quick row within its tolerance;
/// at 1 (no margin) the force of the bubbles under a plate was 10.3 % off
/// (tolerance 10 %) against 5.0 % at 0.98 and 5.9 % at 0.9: the pair term
/// then pulls where the bath's pressure dips below the column. (All with
/// the ramp of before; with the 16 h ramp the plate's force is 0.27 %
/// off at 0.98.)
fn default_fraction() -> Real {
    0.98
}

impl Default for HydrostaticSplit {
    fn default() -> Self {
        Self {
            fraction: default_fraction(),
        }
    }
}

impl<const D: usize> HydrostaticReference<D> {
    /// The reference for the current particles: `None` without gravity or
    /// fluid. Without a free surface (a closed, full box) the level is the
    /// highest fluid particle.
    /// `self_weight` is W(0); `lightest` the smallest reference density of
    /// the fluid materials, kg/m^3.
    pub fn find(
        split: &HydrostaticSplit,
        gravity: Vector<D>,
        particles: &Particles<D>,
        neighbours: &NeighbourList,
        self_weight: Real,
        lightest: Real,
        h: Real,
    ) -> Option<Self> {
        let g = gravity.norm();
        if g == 0.0 || split.fraction <= 0.0 {
            return None;
        }
        let up = -gravity / g;
        let p = particles;
        // (lowest free-surface height, highest fluid height)
        let (surface, top) = (0..p.len())
            .into_par_iter()
            .filter(|&a| p.kind[a] == ParticleKind::Fluid)
            .map(|a| {
                let mut sum = p.mass[a] / p.density[a] * self_weight;
                let pairs = neighbours.of(a);
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    sum += p.mass[b] / p.density[b] * pairs.w[k];
                }
                let z = up.dot(&p.position[a]);
                (
                    if sum < FREE_SURFACE {
                        z
                    } else {
                        Real::INFINITY
                    },
                    z,
                )
            })
            .reduce(
                || (Real::INFINITY, Real::NEG_INFINITY),
                |x, y| (x.0.min(y.0), x.1.max(y.1)),
            );
        let weight = gravity * (split.fraction * lightest);
        top.is_finite().then(|| Self {
            weight,
            weight_norm: weight.norm(),
            full_weight: gravity * lightest,
            up,
            ramp: RAMP * h,
            surface,
            top,
            offset: 0.0,
        })
    }

    /// This rank's (lowest free-surface height, highest fluid height), m:
    /// a decomposed domain combines them over the ranks (min, max) and
    /// hands them back to `with_levels`.
    pub fn levels(&self) -> (Real, Real) {
        (self.surface, self.top)
    }

    /// The reference with the level from the whole domain's lowest
    /// free-surface height `surface` (infinite: there is none) and highest
    /// fluid height `top`: a closed, full box has no free surface, and its
    /// reference hangs from the highest fluid particle, where the pressure
    /// is lowest.
    pub fn with_levels(self, surface: Real, top: Real) -> Self {
        Self {
            surface,
            top,
            ..self
        }
    }

    /// Whether the domain has a free surface (else it is a closed, full box).
    pub fn has_free_surface(&self) -> bool {
        self.surface.is_finite()
    }

    /// The reference raised by a uniform `offset`, Pa. A closed, full box
    /// keeps whatever mean pressure its mass and volume give it on top of
    /// the hydrostatic column (the weakly-compressible bath's density
    /// errors times c0^2); a uniform pressure drives no flow but stiffens
    /// the particle arrangement as the hydrostatic part does, so the split
    /// takes it out too. The offset is the smallest p - p_ref over the
    /// fluid (negative where the bath weighs less than the column), so p'
    /// stays >= 0.
    pub fn with_offset(self, offset: Real) -> Self {
        Self { offset, ..self }
    }

    /// The level the column hangs from, m: the lowest free-surface
    /// particle, or in a closed, full box the highest fluid particle.
    pub fn level(&self) -> Real {
        if self.surface.is_finite() {
            self.surface
        } else {
            self.top
        }
    }

    /// (p_ref, grad p_ref) at `x`, Pa and Pa/m.
    #[inline(always)]
    pub fn at(&self, x: &Vector<D>) -> (Real, Vector<D>) {
        let s = self.level() - self.up.dot(x);
        if !self.surface.is_finite() {
            // A closed, full box: the whole column, linear through the
            // box and on into its walls (module documentation).
            let column = -self.full_weight.dot(&self.up);
            return (column * s + self.offset, self.full_weight);
        }
        if s <= 0.0 {
            return (self.offset, Vector::<D>::zeros());
        }
        let (f, slope) = if s >= self.ramp {
            (s, 1.0)
        } else {
            let t = s / self.ramp;
            (
                self.ramp * t * t * t * (5.0 - 5.0 * t + t * t * t),
                t * t * (15.0 - 20.0 * t + 6.0 * t * t * t),
            )
        };
        (self.weight_norm * f + self.offset, self.weight * slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> HydrostaticReference<2> {
        HydrostaticReference {
            weight: Vector::<2>::new(0.0, -9.81 * 900.0),
            weight_norm: 9.81 * 900.0,
            full_weight: Vector::<2>::new(0.0, -9.81 * 1000.0),
            up: Vector::<2>::new(0.0, 1.0),
            ramp: 0.1,
            surface: 1.0,
            top: 1.2,
            offset: 0.0,
        }
    }

    #[test]
    fn the_ramp_is_continuous_and_its_slope_is_the_derivative() {
        let r = reference();
        let mut z: Real = 0.7;
        while z < 1.1 {
            let x = Vector::<2>::new(0.3, z);
            let e = 1e-6;
            let (p_up, _) = r.at(&Vector::<2>::new(0.3, z + e));
            let (p_dn, _) = r.at(&Vector::<2>::new(0.3, z - e));
            let (_, grad) = r.at(&x);
            let numeric = (p_up - p_dn) / (2.0 * e);
            assert!(
                (numeric - grad[1]).abs() < 1e-3,
                "z {z}: {numeric} vs {}",
                grad[1]
            );
            z += 0.0137;
        }
        // Zero at and above the level; below the ramp the whole column of
        // theta rho_min, its slope the full hydrostatic one.
        assert_eq!(r.at(&Vector::<2>::new(0.0, 1.05)).0, 0.0);
        let (p, g) = r.at(&Vector::<2>::new(0.0, 0.5));
        assert!((p - 900.0 * 9.81 * 0.5).abs() < 1e-9);
        assert_eq!(g, Vector::<2>::new(0.0, -9.81 * 900.0));
        // The value and the slope meet across both ends of the ramp (the
        // level at 1.0, the ramp's foot at 0.9): F(L) = L, no deficit left.
        for z in [1.0, 0.9] {
            let (above, below) = (
                r.at(&Vector::<2>::new(0.0, z + 1e-9)),
                r.at(&Vector::<2>::new(0.0, z - 1e-9)),
            );
            assert!((above.0 - below.0).abs() < 1e-4, "z {z}: p jumps");
            assert!((above.1 - below.1).norm() < 1e-2, "z {z}: slope jumps");
        }
        assert!((r.at(&Vector::<2>::new(0.0, 0.9)).0 - 900.0 * 9.81 * 0.1).abs() < 1e-6);
        // C2 at both ends: the slope's own slope vanishes there.
        let slope = |z: Real| r.at(&Vector::<2>::new(0.0, z)).1[1];
        let e = 1e-7;
        for z in [1.0 - 1e-6, 0.9 + 1e-6] {
            let curvature = (slope(z + e) - slope(z - e)) / (2.0 * e);
            assert!(
                curvature.abs() < 1e-2 * 9.81 * 900.0 / 0.1,
                "z {z}: {curvature}"
            );
        }
    }

    #[test]
    fn a_closed_box_hangs_from_its_top_and_an_offset_is_uniform() {
        let r = reference().with_levels(Real::INFINITY, 1.2);
        assert!(!r.has_free_surface());
        assert_eq!(r.level(), 1.2);
        let o = r.with_offset(250.0);
        for z in [0.3, 1.15, 1.3] {
            let x = Vector::<2>::new(0.0, z);
            let ((p0, g0), (p1, g1)) = (r.at(&x), o.at(&x));
            assert!((p1 - p0 - 250.0).abs() < 1e-9 && g0 == g1, "z {z}");
        }
        let s = reference().with_levels(0.9, 1.2);
        assert!(s.has_free_surface() && s.level() == 0.9);
    }

    #[test]
    fn a_closed_box_takes_out_the_whole_column_linear_into_its_lid() {
        // No ramp and theta = 1: rho_min g (top - z) at every height, above
        // the top particle too (the lid's wall particles).
        let r = reference()
            .with_levels(Real::INFINITY, 1.2)
            .with_offset(40.0);
        for z in [0.0, 0.6, 1.15, 1.2, 1.25, 1.3] {
            let (p, grad) = r.at(&Vector::<2>::new(0.1, z));
            assert!(
                (p - (1000.0 * 9.81 * (1.2 - z) + 40.0)).abs() < 1e-9,
                "z {z}: {p}"
            );
            assert_eq!(grad, Vector::<2>::new(0.0, -9810.0), "z {z}");
        }
    }

    #[test]
    fn the_reference_never_exceeds_the_column_above_the_level() {
        // F(s) <= s: p_ref <= theta rho g (z_s - z), so p' >= 0 in a bath
        // at rest whose weighing density is at least theta rho_min.
        let r = reference();
        for k in 0..200 {
            let z = 1.0 - k as Real * 0.004;
            let (p, _) = r.at(&Vector::<2>::new(0.0, z));
            assert!(p <= 900.0 * 9.81 * (1.0 - z) + 1e-9);
        }
    }
}
