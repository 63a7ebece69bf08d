//! The simulation box: bounds, periodic axes and the minimum-image convention.

use crate::{Real, Vector};
use serde::{Deserialize, Serialize};

/// Why a simulation box was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DomainError {
    /// An axis has an upper bound not above its lower bound (or a NaN bound).
    #[error("domain axis {axis}: upper bound {hi} must exceed lower bound {lo}")]
    Empty {
        /// Index of the offending axis.
        axis: usize,
        /// Lower bound on that axis, m.
        lo: Real,
        /// Upper bound on that axis, m.
        hi: Real,
    },
    #[error(
        "periodic axis {axis}: period {period} m holds fewer than 3 cells of the kernel support {support} m; \
         widen the domain along this axis to at least {min} m"
    )]
    /// A periodic axis is shorter than three kernel supports, so the cell grid
    /// would let a particle meet the same neighbour twice.
    PeriodTooShort {
        /// Index of the periodic axis.
        axis: usize,
        /// Period of the axis, m.
        period: Real,
        /// Kernel support radius 2h, m.
        support: Real,
        /// Smallest period the axis needs (three supports), m.
        min: Real,
    },
}

/// An axis-aligned box, periodic or bounded per axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain<const D: usize> {
    /// Lower corner, m.
    pub lo: Vector<D>,
    /// Upper corner, m.
    pub hi: Vector<D>,
    /// Bit `i` set when axis `i` is periodic with period `hi[i] - lo[i]`.
    periodic_mask: u8,
}

impl<const D: usize> Domain<D> {
    /// Builds the box from its lower and upper corners, m, and which axes are
    /// periodic; fails when an axis is empty.
    pub fn new(lo: Vector<D>, hi: Vector<D>, periodic: [bool; D]) -> Result<Self, DomainError> {
        for axis in 0..D {
            if hi[axis] <= lo[axis] || hi[axis].is_nan() || lo[axis].is_nan() {
                return Err(DomainError::Empty {
                    axis,
                    lo: lo[axis],
                    hi: hi[axis],
                });
            }
        }
        let periodic_mask = periodic
            .iter()
            .enumerate()
            .fold(0u8, |m, (i, &p)| if p { m | (1 << i) } else { m });
        Ok(Self {
            lo,
            hi,
            periodic_mask,
        })
    }

    /// True when `axis` is periodic.
    #[inline(always)]
    pub fn is_periodic(&self, axis: usize) -> bool {
        self.periodic_mask & (1 << axis) != 0
    }

    /// True when at least one axis is periodic.
    pub fn any_periodic(&self) -> bool {
        self.periodic_mask != 0
    }

    /// Box edge lengths, m.
    pub fn extent(&self) -> Vector<D> {
        self.hi - self.lo
    }

    /// Checks that periodic axes can carry the cell grid for `support` without
    /// a particle meeting the same neighbour twice.
    pub fn check_support(&self, support: Real) -> Result<(), DomainError> {
        for axis in 0..D {
            let period = self.hi[axis] - self.lo[axis];
            if self.is_periodic(axis) && period < 3.0 * support {
                return Err(DomainError::PeriodTooShort {
                    axis,
                    period,
                    support,
                    min: 3.0 * support,
                });
            }
        }
        Ok(())
    }

    /// r_a - r_b under the minimum-image convention on periodic axes.
    #[inline(always)]
    pub fn displacement(&self, xa: &Vector<D>, xb: &Vector<D>) -> Vector<D> {
        let mut r = xa - xb;
        if self.periodic_mask != 0 {
            for axis in 0..D {
                if self.is_periodic(axis) {
                    let period = self.hi[axis] - self.lo[axis];
                    if r[axis] > 0.5 * period {
                        r[axis] -= period;
                    } else if r[axis] < -0.5 * period {
                        r[axis] += period;
                    }
                }
            }
        }
        r
    }

    /// Maps a position back into the box along periodic axes.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vector<D>) {
        if self.periodic_mask == 0 {
            return;
        }
        for axis in 0..D {
            if self.is_periodic(axis) {
                let period = self.hi[axis] - self.lo[axis];
                if x[axis] < self.lo[axis] || x[axis] >= self.hi[axis] {
                    x[axis] = self.lo[axis] + (x[axis] - self.lo[axis]).rem_euclid(period);
                    // rem_euclid can round up to exactly `period`.
                    if x[axis] >= self.hi[axis] {
                        x[axis] = self.lo[axis];
                    }
                }
            }
        }
    }

    /// True when `x` lies inside the box on every bounded axis.
    #[inline(always)]
    pub fn contains(&self, x: &Vector<D>) -> bool {
        (0..D).all(|axis| {
            self.is_periodic(axis) || (x[axis] >= self.lo[axis] && x[axis] <= self.hi[axis])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_and_wrap() {
        let d = Domain::<2>::new(
            Vector::<2>::new(0.0, 0.0),
            Vector::<2>::new(1.0, 1.0),
            [true, false],
        )
        .unwrap();
        let r = d.displacement(&Vector::<2>::new(0.95, 0.5), &Vector::<2>::new(0.05, 0.2));
        assert!((r[0] + 0.1).abs() < 1e-14 && (r[1] - 0.3).abs() < 1e-14);
        let mut x = Vector::<2>::new(1.25, 1.5);
        d.wrap(&mut x);
        assert!((x[0] - 0.25).abs() < 1e-14 && x[1] == 1.5);
        assert!(!d.contains(&x));
        assert!(d.check_support(0.4).is_err());
        assert!(d.check_support(0.3).is_ok());
    }
}
