//! Smoothing kernels W(r, h) with support radius 2h (paper eq 1-2).
//!
//! A kernel is a zero-sized shape type (`KernelShape`) chosen once per run and
//! passed as a type parameter, so the compiler inlines it into the neighbour
//! loop; `Kernel<K, D>` adds the smoothing length and the dimension's
//! normalisation.

use crate::{Real, Vector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::marker::PhantomData;

/// The dimensionless shape f(q), q = r/h, of a kernel with support q < 2:
/// W(r, h) = sigma_D / h^D f(r/h).
pub trait KernelShape: Copy + Send + Sync + 'static {
    /// Name used in scene files and output headers.
    const NAME: &'static str;
    /// Support radius in units of h.
    const SUPPORT: Real = 2.0;
    /// f(q) for q >= 0; zero for q >= SUPPORT.
    fn f(q: Real) -> Real;
    /// df/dq for q >= 0; zero for q >= SUPPORT.
    fn df(q: Real) -> Real;
    /// (df/dq) / q for q >= 0, finite at q = 0 (df ~ -c q there); zero for
    /// q >= SUPPORT. Written out per shape, so the pair loop needs no division.
    fn df_over_q(q: Real) -> Real;
    /// Normalisation sigma_d such that the integral of W over R^d is 1.
    fn sigma(d: usize) -> Real;
}

/// Cubic B-spline M4 (Monaghan & Lattanzio 1985): C2, support 2h. The paper's kernel.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl KernelShape for CubicSpline {
    const NAME: &'static str = "cubic_spline";
    // The B-spline form f = (2 - q)_+^3 / 4 - (1 - q)_+^3 has no branch, so
    // the pair loop does not stall on which shell a neighbour falls in.
    #[inline(always)]
    fn f(q: Real) -> Real {
        let t2 = (2.0 - q).max(0.0);
        let t1 = (1.0 - q).max(0.0);
        0.25 * t2 * t2 * t2 - t1 * t1 * t1
    }
    #[inline(always)]
    fn df(q: Real) -> Real {
        let t2 = (2.0 - q).max(0.0);
        let t1 = (1.0 - q).max(0.0);
        3.0 * t1 * t1 - 0.75 * t2 * t2
    }
    #[inline(always)]
    fn df_over_q(q: Real) -> Real {
        // Both shells evaluated and one selected: the inner form is exact at
        // q = 0, where the outer one divides by zero (and is not chosen).
        let t2 = (2.0 - q).max(0.0);
        let inner = -3.0 + 2.25 * q;
        let outer = -0.75 * t2 * t2 / q;
        if q < 1.0 { inner } else { outer }
    }
    fn sigma(d: usize) -> Real {
        match d {
            1 => 2.0 / 3.0,
            2 => 10.0 / (7.0 * PI),
            _ => 1.0 / PI,
        }
    }
}

/// Wendland C2 (Wendland 1995) with support 2h: f = (1 - q/2)^4 (2q + 1).
/// Positive-definite Fourier transform, so no pairing instability at large h/dx.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl KernelShape for WendlandC2 {
    const NAME: &'static str = "wendland_c2";
    #[inline(always)]
    fn f(q: Real) -> Real {
        let s = (1.0 - 0.5 * q).max(0.0);
        let s2 = s * s;
        s2 * s2 * (2.0 * q + 1.0)
    }
    #[inline(always)]
    fn df(q: Real) -> Real {
        let s = (1.0 - 0.5 * q).max(0.0);
        -5.0 * q * s * s * s
    }
    #[inline(always)]
    fn df_over_q(q: Real) -> Real {
        let s = (1.0 - 0.5 * q).max(0.0);
        -5.0 * s * s * s
    }
    fn sigma(d: usize) -> Real {
        match d {
            1 => 3.0 / 4.0,
            2 => 7.0 / (4.0 * PI),
            _ => 21.0 / (16.0 * PI),
        }
    }
}

/// Which kernel a scene asks for; the driver turns it into a type parameter once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Cubic B-spline M4, the paper's kernel.
    #[default]
    CubicSpline,
    /// Wendland C2, free of the pairing instability.
    WendlandC2,
}

impl KernelKind {
    /// Name of the kernel as written in scene files.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => CubicSpline::NAME,
            KernelKind::WendlandC2 => WendlandC2::NAME,
        }
    }
}

/// Calls `$body` with the type alias `$K` bound to the shape named by `$kind`.
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $K:ident => $body:expr) => {
        match $kind {
            $crate::KernelKind::CubicSpline => {
                type $K = $crate::CubicSpline;
                $body
            }
            $crate::KernelKind::WendlandC2 => {
                type $K = $crate::WendlandC2;
                $body
            }
        }
    };
}

/// A kernel shape at smoothing length h in D dimensions.
#[derive(Clone, Copy, Debug)]
pub struct Kernel<K: KernelShape, const D: usize> {
    /// Smoothing length, m.
    pub h: Real,
    inv_h: Real,
    /// sigma_D / h^D
    norm: Real,
    _shape: PhantomData<K>,
}

impl<K: KernelShape, const D: usize> Kernel<K, D> {
    /// The kernel at smoothing length h, m; panics unless h > 0.
    pub fn new(h: Real) -> Self {
        assert!(h > 0.0, "smoothing length must be positive");
        let inv_h = 1.0 / h;
        Self {
            h,
            inv_h,
            norm: K::sigma(D) * inv_h.powi(D as i32),
            _shape: PhantomData,
        }
    }

    /// Support radius (2h), m.
    #[inline(always)]
    pub fn support(&self) -> Real {
        K::SUPPORT * self.h
    }

    /// W(r), 1/m^D.
    #[inline(always)]
    pub fn w(&self, r: Real) -> Real {
        self.norm * K::f(r * self.inv_h)
    }

    /// dW/dr, 1/m^(D+1).
    #[inline(always)]
    pub fn dw_dr(&self, r: Real) -> Real {
        self.norm * self.inv_h * K::df(r * self.inv_h)
    }

    /// F(r) = (dW/dr) / r, so that grad_a W_ab = r_ab F(|r_ab|). Finite at r -> 0
    /// for both shapes (df ~ -q near 0).
    #[inline(always)]
    pub fn grad_factor(&self, r: Real) -> Real {
        self.norm * self.inv_h * self.inv_h * K::df_over_q(r * self.inv_h)
    }

    /// grad_a W(r_a - r_b) given r_ab = r_a - r_b.
    #[inline(always)]
    pub fn grad(&self, r_ab: &Vector<D>) -> Vector<D> {
        let r = r_ab.norm();
        r_ab * self.grad_factor(r)
    }
}

/// The unit lattice offsets s != 0 within the support, each with the
/// kernel's gradient factor F(|s|), the kernel at h = `h_over_dx` in units
/// of dx: what lattice calibrations sum over.
pub fn lattice_offsets<K: KernelShape, const D: usize>(h_over_dx: Real) -> Vec<(Vector<D>, Real)> {
    let kernel = Kernel::<K, D>::new(h_over_dx);
    let reach = kernel.support().ceil() as i64;
    let side = (2 * reach + 1) as usize;
    let mut offsets = Vec::new();
    for code in 0..side.pow(D as u32) {
        let mut s = Vector::<D>::zeros();
        let mut c = code;
        for a in 0..D {
            s[a] = ((c % side) as i64 - reach) as Real;
            c /= side;
        }
        let r = s.norm();
        if r > 0.0 && r < kernel.support() {
            offsets.push((s, kernel.grad_factor(r)));
        }
    }
    offsets
}

/// sum over the unit lattice offsets s != 0 within the support of
/// `term(s, F(|s|))`, with the kernel at h = `h_over_dx` in units of dx: the
/// discrete moments that calibrate operators to the lattice.
pub fn lattice_sum<K: KernelShape, const D: usize>(
    h_over_dx: Real,
    term: impl Fn(&Vector<D>, Real) -> Real,
) -> Real {
    lattice_offsets::<K, D>(h_over_dx)
        .iter()
        .map(|(s, f)| term(s, *f))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn radial_integral<K: KernelShape, const D: usize>(h: Real) -> Real {
        // Integral of W over R^D by the radial quadrature: surface measure x W.
        let k = Kernel::<K, D>::new(h);
        let n = 20_000;
        let dr = k.support() / n as Real;
        let surface = |r: Real| <crate::Space<D> as crate::Dim>::sphere_area(r);
        (0..n)
            .map(|i| {
                let r = (i as Real + 0.5) * dr;
                surface(r) * k.w(r) * dr
            })
            .sum()
    }

    #[test]
    fn grad_factor_has_its_limit_at_zero() {
        // df ~ -3 q (cubic) and -5 q (Wendland) near q = 0.
        let h = 0.1;
        let c = Kernel::<CubicSpline, 2>::new(h);
        let w = Kernel::<WendlandC2, 3>::new(h);
        assert_eq!(c.grad_factor(0.0), -3.0 * c.w(0.0) / h / h);
        assert_eq!(w.grad_factor(0.0), -5.0 * w.w(0.0) / h / h);
    }

    #[test]
    fn kernels_integrate_to_one() {
        for h in [0.01, 1.0, 3.7] {
            assert!((radial_integral::<CubicSpline, 1>(h) - 1.0).abs() < 1e-6);
            assert!((radial_integral::<CubicSpline, 2>(h) - 1.0).abs() < 1e-6);
            assert!((radial_integral::<CubicSpline, 3>(h) - 1.0).abs() < 1e-6);
            assert!((radial_integral::<WendlandC2, 1>(h) - 1.0).abs() < 1e-6);
            assert!((radial_integral::<WendlandC2, 2>(h) - 1.0).abs() < 1e-6);
            assert!((radial_integral::<WendlandC2, 3>(h) - 1.0).abs() < 1e-6);
        }
    }

    fn knots_continuous<K: KernelShape>() {
        // C2 at the spline knots q = 1 and q = 2: f, f' and f'' continuous.
        let e = 1e-7;
        for q in [1.0, 2.0] {
            assert!(
                (K::f(q - e) - K::f(q + e)).abs() < 1e-6,
                "{} f at {q}",
                K::NAME
            );
            assert!(
                (K::df(q - e) - K::df(q + e)).abs() < 1e-6,
                "{} f' at {q}",
                K::NAME
            );
            let d2 = |x: Real| (K::df(x + 1e-5) - K::df(x - 1e-5)) / 2e-5;
            assert!(
                (d2(q - 1e-4) - d2(q + 1e-4)).abs() < 1e-3,
                "{} f'' at {q}",
                K::NAME
            );
        }
    }

    #[test]
    fn kernels_are_c2_at_knots() {
        knots_continuous::<CubicSpline>();
        knots_continuous::<WendlandC2>();
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let k = Kernel::<CubicSpline, 2>::new(0.5);
        let kw = Kernel::<WendlandC2, 3>::new(0.5);
        for i in 1..100 {
            let r = i as Real * 0.0099;
            let fd = (k.w(r + 1e-7) - k.w(r - 1e-7)) / 2e-7;
            assert!((fd - k.dw_dr(r)).abs() < 1e-5 * (1.0 + fd.abs()));
            let fdw = (kw.w(r + 1e-7) - kw.w(r - 1e-7)) / 2e-7;
            assert!((fdw - kw.dw_dr(r)).abs() < 1e-5 * (1.0 + fdw.abs()));
        }
    }

    proptest! {
        #[test]
        fn zero_outside_support(q in 2.0f64..100.0, h in 1e-3f64..10.0) {
            let k = Kernel::<CubicSpline, 3>::new(h);
            prop_assert_eq!(k.w(q * h), 0.0);
            prop_assert_eq!(k.dw_dr(q * h), 0.0);
            let kw = Kernel::<WendlandC2, 2>::new(h);
            prop_assert_eq!(kw.w(q * h), 0.0);
            prop_assert_eq!(kw.grad_factor(q * h), 0.0);
        }

        #[test]
        fn df_over_q_is_df_divided_by_q(q in 1e-6f64..2.5) {
            for (got, want) in [
                (CubicSpline::df_over_q(q) * q, CubicSpline::df(q)),
                (WendlandC2::df_over_q(q) * q, WendlandC2::df(q)),
            ] {
                prop_assert!((got - want).abs() <= 1e-14 * (1.0 + want.abs()), "{got} vs {want} at q = {q}");
            }
        }

        #[test]
        fn gradient_is_antisymmetric(x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0) {
            let k = Kernel::<CubicSpline, 3>::new(0.4);
            let r = Vector::<3>::new(x, y, z);
            let gab = k.grad(&r);
            let gba = k.grad(&(-r));
            prop_assert!((gab + gba).norm() <= 1e-14 * (1.0 + gab.norm()));
            // grad points back to the centre (W decreases outwards).
            prop_assert!(gab.dot(&r) <= 0.0);
        }

        #[test]
        fn kernel_is_non_negative_and_monotone(q in 0.0f64..2.0) {
            prop_assert!(CubicSpline::f(q) >= 0.0 && CubicSpline::df(q) <= 0.0);
            prop_assert!(WendlandC2::f(q) >= 0.0 && WendlandC2::df(q) <= 0.0);
        }
    }
}
