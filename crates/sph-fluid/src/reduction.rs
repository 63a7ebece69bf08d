//! Global quantities through one seam. Every number that depends on all the
//! particles at once (the step's minimum over the limits, the largest
//! speed, the diagnostics' totals, a model's ledger) is combined by a
//! `Reduction`; models never loop over "all particles" for a global on
//! their own. A single process combines in order (`SingleProcess`); a
//! domain-decomposed run, where each rank holds one region's particles and
//! a halo of its neighbours', replaces it by one that also combines across
//! ranks (an MPI all-reduce), and nothing else in the models changes.
//!
//! Sums take the partial sums of fixed chunks of particles (computed in
//! parallel, each chunk in index order), not one pre-added number, so the
//! order in which partials are combined is the reduction's choice: that is
//! what differs between a single process and many ranks, and what
//! `ReversedOrder` exercises in the tests.

use crate::Real;

/// How global quantities are combined over the whole domain.
pub trait Reduction: Send + Sync + std::fmt::Debug {
    /// The total of partial sums computed here.
    fn sum(&self, parts: &[Real]) -> Real;
    /// The smallest over the domain of `local`, this process's minimum.
    fn min(&self, local: Real) -> Real;
    /// The largest over the domain of `local`, this process's maximum.
    fn max(&self, local: Real) -> Real;
}

/// One process holds every particle: partials are added in order.
#[derive(Clone, Copy, Debug, Default)]
pub struct SingleProcess;

impl Reduction for SingleProcess {
    fn sum(&self, parts: &[Real]) -> Real {
        parts.iter().fold(0.0, |s, x| s + x)
    }
    fn min(&self, local: Real) -> Real {
        local
    }
    fn max(&self, local: Real) -> Real {
        local
    }
}

/// Combines partial sums last to first: what a different rank layout does
/// to a sum. Results may differ from `SingleProcess` in round-off only;
/// the tests hold the models to that.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReversedOrder;

impl Reduction for ReversedOrder {
    fn sum(&self, parts: &[Real]) -> Real {
        parts.iter().rev().fold(0.0, |s, x| s + x)
    }
    fn min(&self, local: Real) -> Real {
        local
    }
    fn max(&self, local: Real) -> Real {
        local
    }
}

/// Two ranks holding the same particles: every sum doubles, minima and
/// maxima stay. For the tests: a total that bypasses the reduction does
/// not double.
#[derive(Clone, Copy, Debug, Default)]
pub struct TwoIdenticalRanks;

impl Reduction for TwoIdenticalRanks {
    fn sum(&self, parts: &[Real]) -> Real {
        2.0 * SingleProcess.sum(parts)
    }
    fn min(&self, local: Real) -> Real {
        local
    }
    fn max(&self, local: Real) -> Real {
        local
    }
}

/// Particles per partial sum: fixed, so totals do not depend on the
/// thread count.
pub const CHUNK: usize = 4096;

/// Partial sums of `f(a)` over fixed chunks of `0..n`, in chunk order
/// (each chunk summed in index order, chunks in parallel).
pub fn chunk_sums(n: usize, f: impl Fn(usize) -> Real + Sync) -> Vec<Real> {
    use rayon::prelude::*;
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            (c * CHUNK..((c + 1) * CHUNK).min(n))
                .map(&f)
                .fold(0.0, |s, x| s + x)
        })
        .collect()
}

/// Partial sums of a per-particle field over the fluid particles only
/// (a model's stock: gas in the bath, dissolved gas), as `chunk_sums`.
pub fn fluid_chunk_sums<const D: usize>(p: &crate::Particles<D>, values: &[Real]) -> Vec<Real> {
    chunk_sums(p.len(), |a| if p.is_fluid(a) { values[a] } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_agree_to_round_off() {
        let parts: Vec<Real> = (0..1000).map(|i| 1.0 / (1.0 + i as Real)).collect();
        let a = SingleProcess.sum(&parts);
        let b = ReversedOrder.sum(&parts);
        assert!((a - b).abs() <= 1e-14 * a.abs(), "{a} {b}");
        assert_eq!(SingleProcess.min(2.0), ReversedOrder.min(2.0));
    }

    #[test]
    fn chunk_sums_cover_every_index_once() {
        let n = 3 * CHUNK + 17;
        let parts = chunk_sums(n, |_| 1.0);
        assert_eq!(parts.len(), 4);
        assert_eq!(SingleProcess.sum(&parts), n as Real);
    }
}
