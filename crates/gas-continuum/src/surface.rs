//! The free surface, from the kernel-sum deficit: a bath particle whose
//! Shepard sum S_a = sum_b V_b W_ab (self, bath, walls and pellets
//! included) falls below a threshold has part of its support empty. Walls
//! and pellets fill the support like bath does, so only a free surface
//! (or a splash) shows a deficit.
//!
//! The empty part of the support also gives the direction out of the bath:
//! m_a = -sum_b V_b grad_a W_ab (all neighbours), the kernel gradient the
//! missing neighbours would contribute. Gas vents through it (transport.rs).

use sph_fluid::Real;

/// Shepard sum below which a particle is at the free surface. On a
/// settled lattice (cubic spline, h = 1.3 dx) the top layer sums to ~0.7
/// and the second to ~0.97; bath below a kernel support sums to 1 within
/// a few per cent in moving flows.
pub const DEFAULT_SURFACE_THRESHOLD: Real = 0.9;

/// True when the kernel sum marks a free-surface particle.
#[inline(always)]
pub fn is_free_surface(shepard: Real, threshold: Real) -> bool {
    shepard < threshold
}
