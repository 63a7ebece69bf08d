//! The velocity a bubble's own coupling induces in the bath at the bubble,
//! so that the drag sees the undisturbed liquid.
//!
//! Two-way coupled, the bath around bubble k feels -(F_D + F_AM): the
//! mixture carries F_p, the reaction hands back -(F_p + F_D + F_AM)
//! (phase.rs). Spread by the share's kernel W (smoothing length H) that
//! force drives a flow whose share-weighted average at the bubble, u_self,
//! is what the interpolated liquid velocity u~ holds beyond the undisturbed
//! one: u* = u~ - u_self. A rising 10 mm bubble in slag spread over 13 mm
//! would otherwise see its liquid move up at about its own slip and rise
//! at whatever speed the share's width allows.
//!
//! The model (the regularised Oseen flow; the idea of Balachandar, Liu and
//! Lakhote 2019 and Ireland and Desjardins 2017, derived here for our
//! kernel): linearise the bath's momentum about the liquid far from the
//! bubble, in the frame of the forcing, which moves at U = v - u* through
//! it; the steady solution in Fourier space is
//!
//!   u^(k) = (I - k k / k^2) F W^(k) / (mu k^2 - i rho U.k),
//!
//! and averaging it with the same weights gives, for F along U,
//!
//!   u_self = F / (mu H) * Phi_3(Re_H)  (3D),   u_self = F / mu * Phi_2(Re_H)  (2D, F per metre),
//!   Phi_3(Re) = 1/(4 pi^2) int W^(kappa)^2 J_3(Re/kappa) dkappa,
//!   Phi_2(Re) = 1/(4 pi^2) int W^(kappa)^2 J_2(Re/kappa) dkappa / kappa,
//!   J_3(q) = int_-1^1 (1 - c^2)/(1 + q^2 c^2) dc,  J_2(q) = 2 pi (sqrt(1 + q^2) - 1)/q^2,
//!
//! with Re_H = rho |U| H / mu and kappa = k H. At Re_H -> 0 in 3D it is the
//! regularised Stokeslet, u_self = F <<1/r>> / (6 pi mu) (<<.>> the
//! double average over the kernel; a Gaussian of width s gives Maxey and
//! Patel's 1/(6 pi mu sqrt(pi) s)); the Oseen term takes the induced flow
//! downstream as the bubble outruns it. In 2D the Stokes limit does not
//! exist (Stokes's paradox); the Oseen length mu/(rho U) is capped at the
//! domain's size. The inertia of the bubble's own acceleration (F_AM) is
//! left out: the correction is the steady one, and the terminal speed the
//! validation measures is steady.
//!
//! The bubble's volume also displaces the liquid: its gas fraction eps_k
//! moves with it, and the liquid's continuity, d eps/dt = div u_l to first
//! order, makes a potential backflow u_d = -(grad grad psi) . (v - u*) with
//! lap psi = eps_k. Averaged with a radial kernel about the bubble,
//! grad grad psi averages to I <eps_k> / D, so
//!
//!   u_d = -(<eps_k> / D) (v - u*),
//!
//! <eps_k> the bubble's own gas fraction interpolated at its centre
//! (`displacement_coupling`). Both parts are linear in the slip s = u* - v:
//! u~ - v = s (1 - c), c = beta G - <eps_k> / D.

use sph_fluid::Real;
use sph_kernels::{Dim, KernelShape, Space, WendlandC2, by_dimension};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Points of the table in log10(Re_H).
const TABLE_POINTS: usize = 161;
/// The table's range of log10(Re_H): below it the 3D value is Stokes's and
/// the 2D one is the domain's floor; above it the induced flow is swept
/// downstream and the correction is under 1e-4 of the Stokes one.
const LOG_RE_MIN: Real = -6.0;
const LOG_RE_MAX: Real = 6.0;
/// The quadrature's wavenumbers kappa = k H, log-spaced (the kernel's
/// transform is below 1e-8 of its peak past kappa = 60).
const LOG_KAPPA_MIN: Real = -8.0;
const LOG_KAPPA_MAX: Real = 2.0;
const KAPPA_POINTS: usize = 1200;

/// The induced velocity per unit force in D dimensions, as a table of
/// Phi(Re_H).
#[derive(Clone, Debug)]
pub struct SelfInducedMobility<const D: usize> {
    /// Phi at log10(Re_H) on the table's grid.
    phi: Vec<Real>,
}

impl<const D: usize> SelfInducedMobility<D> {
    /// The table for the Wendland C2 share, built once a process for each
    /// dimension (~0.1 s in 2D, where the transform is a Bessel one).
    pub fn wendland() -> Self {
        static TABLES: [OnceLock<Vec<Real>>; 2] = [OnceLock::new(), OnceLock::new()];
        let phi = TABLES[by_dimension::<D, _>(0, 1)]
            .get_or_init(|| Self::for_profile(WendlandC2::f, WendlandC2::SUPPORT).phi);
        Self { phi: phi.clone() }
    }

    /// The table for a radial kernel profile `f(q)` (q = r / H, zero past
    /// `support`), normalised here.
    pub fn for_profile(f: impl Fn(Real) -> Real, support: Real) -> Self {
        let transform = radial_transform::<D>(&f, support);
        let step = (LOG_RE_MAX - LOG_RE_MIN) / (TABLE_POINTS - 1) as Real;
        let phi = (0..TABLE_POINTS)
            .map(|i| {
                let re = Real::powf(10.0, LOG_RE_MIN + step * i as Real);
                mobility::<D>(&transform, re)
            })
            .collect();
        Self { phi }
    }

    /// Phi(Re_H), 1: Re_H below the table's range is clamped to it.
    pub fn phi(&self, reynolds: Real) -> Real {
        let x = reynolds.max(Real::MIN_POSITIVE).log10();
        let step = (LOG_RE_MAX - LOG_RE_MIN) / (TABLE_POINTS - 1) as Real;
        let s = ((x - LOG_RE_MIN) / step).clamp(0.0, (TABLE_POINTS - 1) as Real);
        let i = (s.floor() as usize).min(TABLE_POINTS - 2);
        let t = s - i as Real;
        // Phi falls as a power of Re at both ends: interpolate its log.
        let (a, b) = (self.phi[i].ln(), self.phi[i + 1].ln());
        (a + (b - a) * t).exp()
    }

    /// The induced velocity per unit of the force the bath feels, m/s per
    /// N (per N/m in 2D), for a forcing moving at `speed` (m/s) through a
    /// liquid of `density` and `viscosity` with the share's smoothing
    /// length `h_share` (m); in 2D `extent` (m), the domain's largest size,
    /// caps the Oseen length.
    pub fn per_force(
        &self,
        speed: Real,
        density: Real,
        viscosity: Real,
        h_share: Real,
        extent: Real,
    ) -> Real {
        let re = density * speed * h_share / viscosity;
        // 2D: no Stokes limit, the Oseen length capped at the domain's
        // size; the 2D Phi is per unit force per metre, hence no 1/H.
        let (re, length) = by_dimension::<D, _>((re.max(h_share / extent), 1.0), (re, h_share));
        self.phi(re) / (viscosity * length)
    }
}

/// The displacement backflow's share of the slip, <eps_k> / D (module
/// doc), to subtract from the drag's beta G.
pub fn displacement_coupling<const D: usize>(own_fraction: Real) -> Real {
    own_fraction / D as Real
}

/// The undisturbed slip speed |s| from the interpolated one |s~| (m/s),
/// given the coupling c(|s|) = u_disturbance / |s| along the slip:
/// |s~| = |s| (1 - c(|s|)). c falls with |s| (the Oseen sweep outgrows the
/// drag's rise), so x (1 - c(x)) grows, and for c(|s~|) < 1 the root lies
/// between |s~| and |s~| / (1 - c(|s~|)); regula falsi with the Illinois
/// modification finds it in a handful of drag evaluations. Where
/// c(|s~|) >= 1 (a share narrower than the bubble, far outside the
/// defaults) the bracket is widened by doubling.
pub fn undisturbed_slip(interpolated: Real, coupling: impl Fn(Real) -> Real) -> Real {
    if interpolated <= 0.0 {
        return 0.0;
    }
    let residual = |x: Real| x * (1.0 - coupling(x)) - interpolated;
    let c0 = coupling(interpolated);
    let other = if c0 < 0.99 {
        interpolated / (1.0 - c0)
    } else {
        2.0 * interpolated
    };
    let (mut lo, mut hi) = (interpolated.min(other), interpolated.max(other));
    let (mut f_lo, mut f_hi) = (residual(lo), residual(hi));
    for _ in 0..60 {
        if f_hi >= 0.0 {
            break;
        }
        lo = hi;
        f_lo = f_hi;
        hi *= 2.0;
        f_hi = residual(hi);
    }
    for _ in 0..60 {
        if f_lo <= 0.0 {
            break;
        }
        hi = lo;
        f_hi = f_lo;
        lo *= 0.5;
        f_lo = residual(lo);
    }
    if f_lo > 0.0 || f_hi < 0.0 {
        return interpolated;
    }
    let mut side = 0;
    for _ in 0..60 {
        let x = if f_hi > f_lo {
            (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        } else {
            0.5 * (lo + hi)
        };
        let f = residual(x);
        if f.abs() <= 1e-12 * interpolated || (hi - lo) <= 1e-12 * hi {
            return x;
        }
        if f < 0.0 {
            lo = x;
            f_lo = f;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = x;
            f_hi = f;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (lo + hi)
}

/// The kernel's transform W^(kappa) (W^(0) = 1) on the log-spaced
/// wavenumbers, as (kappa, W^).
fn radial_transform<const D: usize>(f: &impl Fn(Real) -> Real, support: Real) -> Vec<(Real, Real)> {
    // Midpoint rule in r: the profile is smooth to its support's edge.
    const R_POINTS: usize = 400;
    let dr = support / R_POINTS as Real;
    let radii: Vec<(Real, Real)> = (0..R_POINTS)
        .map(|i| {
            let r = (i as Real + 0.5) * dr;
            (r, f(r))
        })
        .collect();
    let shell = |r: Real| Space::<D>::sphere_area(r) * dr;
    // The D-dimensional transform of a radial profile: sin(x)/x in 3D,
    // the Bessel J_0(x) in 2D.
    let angular = by_dimension::<D, fn(Real) -> Real>(bessel_j0, sinc);
    let norm: Real = radii.iter().map(|&(r, w)| w * shell(r)).sum();
    let step = (LOG_KAPPA_MAX - LOG_KAPPA_MIN) / (KAPPA_POINTS - 1) as Real;
    (0..KAPPA_POINTS)
        .map(|i| {
            let kappa = Real::powf(10.0, LOG_KAPPA_MIN + step * i as Real);
            let sum: Real = radii
                .iter()
                .map(|&(r, w)| {
                    let x = kappa * r;
                    w * angular(x) * shell(r)
                })
                .sum();
            (kappa, sum / norm)
        })
        .collect()
}

/// Phi(Re) by the trapezoidal rule in ln kappa.
fn mobility<const D: usize>(transform: &[(Real, Real)], re: Real) -> Real {
    // d kappa = kappa d(ln kappa); the 2D integrand carries 1/kappa.
    // (w^2 is multiplied first, as the table has always been computed.)
    let integrand = by_dimension::<D, fn(Real, Real, Real) -> Real>(
        |ww, q, _| ww * oseen_2d(q),
        |ww, q, kappa| ww * oseen_3d(q) * kappa,
    );
    let integrand = |&(kappa, w): &(Real, Real)| integrand(w * w, re / kappa, kappa);
    let values: Vec<Real> = transform.iter().map(integrand).collect();
    let dln =
        (LOG_KAPPA_MAX - LOG_KAPPA_MIN) / (KAPPA_POINTS - 1) as Real * std::f64::consts::LN_10;
    let inner: Real = values[1..values.len() - 1].iter().sum();
    let total = (inner + 0.5 * (values[0] + values[values.len() - 1])) * dln;
    total / (4.0 * PI * PI)
}

/// J_3(q) = int_-1^1 (1 - c^2)/(1 + q^2 c^2) dc.
fn oseen_3d(q: Real) -> Real {
    if q < 1e-3 {
        let q2 = q * q;
        4.0 / 3.0 - 4.0 / 15.0 * q2
    } else {
        let q2 = q * q;
        (1.0 + 1.0 / q2) * 2.0 * q.atan() / q - 2.0 / q2
    }
}

/// J_2(q) = int_0^2pi sin^2 t / (1 + q^2 cos^2 t) dt.
fn oseen_2d(q: Real) -> Real {
    let q2 = q * q;
    if q < 1e-4 {
        PI * (1.0 - 0.25 * q2)
    } else {
        // (sqrt(1 + q^2) - 1)/q^2 written without the cancellation.
        2.0 * PI / ((1.0 + q2).sqrt() + 1.0)
    }
}

fn sinc(x: Real) -> Real {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// J0(x) = 1/pi int_0^pi cos(x sin t) dt, by the midpoint rule (spectrally
/// accurate for this periodic integrand while the points outnumber x).
fn bessel_j0(x: Real) -> Real {
    let n = 48 + (2.0 * x.abs()) as usize;
    let dt = PI / n as Real;
    (0..n)
        .map(|i| (x * ((i as Real + 0.5) * dt).sin()).cos())
        .sum::<Real>()
        / n as Real
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j0_matches_tabulated_values() {
        // Abramowitz and Stegun, table 9.1.
        assert!((bessel_j0(1.0) - 0.765_197_686_6).abs() < 1e-9);
        assert!((bessel_j0(5.0) + 0.177_596_771_3).abs() < 1e-9);
        assert!((bessel_j0(20.0) - 0.167_024_664_3).abs() < 1e-9);
    }

    #[test]
    fn a_gaussian_blob_in_stokes_flow_moves_as_maxey_and_patel_say() {
        // Width s = 1 (H = 1): u = F / (6 pi mu sqrt(pi) s) at Re -> 0.
        let table = SelfInducedMobility::<3>::for_profile(|q| (-0.5 * q * q).exp(), 12.0);
        let expected = 1.0 / (6.0 * PI * PI.sqrt());
        let got = table.phi(1e-8);
        assert!((got / expected - 1.0).abs() < 1e-4, "{got} vs {expected}");
    }

    #[test]
    fn the_stokes_limit_is_the_kernels_mean_inverse_distance() {
        // <<1/r>> of the Wendland kernel by the shell theorem, in real
        // space (independent of the Fourier route): the potential of the
        // kernel at radius r is 4 pi (int_0^r w s^2 ds / r + int_r^inf w s ds).
        let n = 4000;
        let dr = WendlandC2::SUPPORT / n as Real;
        let r: Vec<Real> = (0..n).map(|i| (i as Real + 0.5) * dr).collect();
        let w: Vec<Real> = r.iter().map(|&r| WendlandC2::f(r)).collect();
        let norm: Real = r
            .iter()
            .zip(&w)
            .map(|(r, w)| 4.0 * PI * r * r * w * dr)
            .sum();
        let mut inner = 0.0;
        let outer_total: Real = r.iter().zip(&w).map(|(r, w)| r * w * dr).sum();
        let mut outer = outer_total;
        let mut mean = 0.0;
        for i in 0..n {
            inner += w[i] * r[i] * r[i] * dr * 0.5;
            outer -= w[i] * r[i] * dr * 0.5;
            let potential = 4.0 * PI * (inner / r[i] + outer) / norm;
            mean += w[i] / norm * potential * 4.0 * PI * r[i] * r[i] * dr;
            inner += w[i] * r[i] * r[i] * dr * 0.5;
            outer -= w[i] * r[i] * dr * 0.5;
        }
        let expected = mean / (6.0 * PI);
        let got = SelfInducedMobility::<3>::wendland().phi(1e-8);
        assert!((got / expected - 1.0).abs() < 1e-3, "{got} vs {expected}");
    }

    #[test]
    fn the_induced_flow_falls_as_the_forcing_outruns_it() {
        fn check<const D: usize>() {
            let table = SelfInducedMobility::<D>::wendland();
            let mut last = Real::INFINITY;
            for i in -5..6 {
                let phi = table.phi(Real::powf(10.0, i as Real));
                assert!(phi > 0.0 && phi < last, "{D}D Re 1e{i}: {phi} after {last}");
                last = phi;
            }
        }
        check::<2>();
        check::<3>();
    }

    #[test]
    fn the_2d_flow_grows_as_the_log_of_the_oseen_length() {
        // Stokes's paradox: Phi_2 ~ ln(1/Re)/(4 pi) as Re -> 0.
        let table = SelfInducedMobility::<2>::wendland();
        let slope = (table.phi(1e-5) - table.phi(1e-4)) / std::f64::consts::LN_10;
        assert!(
            (slope * 4.0 * PI - 1.0).abs() < 1e-2,
            "{}",
            slope * 4.0 * PI
        );
    }

    #[test]
    fn the_undisturbed_slip_inverts_the_induced_flow() {
        // A coupling that falls with the slip, as the drag's does.
        // A coupling that falls with the slip, as the drag's does, less a
        // displacement backflow that can make it negative.
        for backflow in [0.0, 0.3] {
            let coupling = |x: Real| 0.6 / (1.0 + 3.0 * x) - backflow;
            for s in [1e-4, 0.01, 0.2, 3.0] {
                let seen = s * (1.0 - coupling(s));
                let got = undisturbed_slip(seen, coupling);
                assert!((got / s - 1.0).abs() < 1e-10, "{got} vs {s}");
            }
            assert_eq!(undisturbed_slip(0.0, coupling), 0.0);
        }
    }
}
