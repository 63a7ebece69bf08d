//! A uniform cell grid over the domain for "which points lie within r of
//! here" queries (the bath particles near a bubble, the bubbles near a
//! bubble), rebuilt each step by a counting sort. Periodic axes wrap.

use sph_fluid::{Real, Vector};
use sph_kernels::Domain;

/// Points binned into cubic cells of edge >= the largest query radius.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    edge: [Real; D],
    cells: [usize; D],
    start: Vec<u32>,
    items: Vec<u32>,
    /// Cells visited on each side of a point's own (1 or 2).
    reach: usize,
}

impl<const D: usize> Default for CellGrid<D> {
    fn default() -> Self {
        Self {
            origin: Vector::<D>::zeros(),
            edge: [1.0; D],
            cells: [1; D],
            start: Vec::new(),
            items: Vec::new(),
            reach: 1,
        }
    }
}

impl<const D: usize> CellGrid<D> {
    /// Bins `points` (only those `keep` accepts) into cells of edge `cell` (m).
    pub fn build(
        domain: &Domain<D>,
        cell: Real,
        points: &[Vector<D>],
        keep: impl Fn(usize) -> bool,
    ) -> Self {
        Self::build_with_reach(domain, cell, 1, points, keep)
    }

    /// As `build`, with cells of edge `radius / reach` (reach 1 or 2) and
    /// (2 reach + 1)^D of them visited: at reach 2 a query tests 5^D/27
    /// ~ 0.46 (3D; 25/36 ~ 0.69 in 2D) of the volume reach 1 does, for the
    /// points it finds within `radius`.
    pub fn build_with_reach(
        domain: &Domain<D>,
        radius: Real,
        reach: usize,
        points: &[Vector<D>],
        keep: impl Fn(usize) -> bool,
    ) -> Self {
        assert!((1..=2).contains(&reach), "reach {reach} is not 1 or 2");
        let mut cell = radius / reach as Real;
        // A bounded axis spans only the points (a few bubbles in a large
        // domain need few cells); a periodic one the whole period.
        let mut origin = domain.lo;
        let mut extent = domain.extent();
        for a in 0..D {
            if domain.is_periodic(a) {
                continue;
            }
            let (lo, hi) = (0..points.len())
                .filter(|&i| keep(i))
                .map(|i| points[i][a])
                .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, h), x| {
                    (l.min(x), h.max(x))
                });
            if lo <= hi {
                origin[a] = lo;
                extent[a] = hi - lo;
            }
        }
        // At most ~64 cells a point (and 4,096): tiny radii over a wide
        // cloud (near-zero bubbles) would ask for ~1e18. A coarser cell
        // still finds every point within `radius`.
        let limit = (64 * points.len()).max(4096) as Real;
        let count = |cell: Real| -> Real {
            (0..D)
                .map(|a| (extent[a] / cell).ceil().max(1.0) + 1.0)
                .product()
        };
        if cell.is_nan() || cell <= 0.0 || count(cell) > limit {
            let widest = extent.max().max(Real::MIN_POSITIVE);
            cell = cell.max(widest / limit);
            while count(cell) > limit {
                cell *= 2.0;
            }
        }
        let mut cells = [1usize; D];
        for a in 0..D {
            // A periodic axis needs whole cells to wrap; others get one spare.
            cells[a] = if domain.is_periodic(a) {
                ((extent[a] / cell).floor() as usize).max(1)
            } else {
                (extent[a] / cell).ceil() as usize + 1
            };
        }
        let mut edge = [cell; D];
        for a in 0..D {
            if domain.is_periodic(a) {
                edge[a] = extent[a] / cells[a] as Real;
            }
        }
        let mut grid = Self {
            origin,
            edge,
            cells,
            start: Vec::new(),
            items: Vec::new(),
            reach,
        };
        let n_cells: usize = cells.iter().product();
        let mut count = vec![0u32; n_cells + 1];
        let keys: Vec<Option<usize>> = (0..points.len())
            .map(|i| keep(i).then(|| grid.key(&points[i])))
            .collect();
        for k in keys.iter().flatten() {
            count[*k + 1] += 1;
        }
        for c in 0..n_cells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[n_cells] as usize];
        for (i, k) in keys.iter().enumerate() {
            if let Some(k) = k {
                items[fill[*k] as usize] = i as u32;
                fill[*k] += 1;
            }
        }
        grid.start = count;
        grid.items = items;
        grid
    }

    fn coords(&self, x: &Vector<D>) -> [i64; D] {
        let mut c = [0i64; D];
        for a in 0..D {
            let i = ((x[a] - self.origin[a]) / self.edge[a]).floor() as i64;
            c[a] = i.clamp(0, self.cells[a] as i64 - 1);
        }
        c
    }

    fn key(&self, x: &Vector<D>) -> usize {
        self.linear(&self.coords(x))
    }

    fn linear(&self, c: &[i64; D]) -> usize {
        let mut k = 0usize;
        for a in (0..D).rev() {
            k = k * self.cells[a] + c[a] as usize;
        }
        k
    }

    /// Calls `visit(i)` for every binned point in the cells within one cell
    /// of `x` (a superset of those within the cell edge of `x`), cell by
    /// cell with x fastest.
    pub fn for_each_near(&self, domain: &Domain<D>, x: &Vector<D>, mut visit: impl FnMut(usize)) {
        if self.start.is_empty() {
            return;
        }
        let centre = self.coords(x);
        let reach = self.reach as i64;
        let side = 2 * self.reach + 1;
        // The cells along x within reach are contiguous in the binning: a
        // row of them is one slice of `items` (visiting them one by one
        // cost 0.6 of a fine's bath sample).
        let rows = side.pow(D as u32 - 1);
        let n0 = self.cells[0] as i64;
        let mut seen: [i64; 25] = [-1; 25];
        for o in 0..rows {
            let mut c = centre;
            let mut rest = o;
            let mut valid = true;
            for (a, ca) in c.iter_mut().enumerate().skip(1) {
                let d = (rest % side) as i64 - reach;
                rest /= side;
                let n = self.cells[a] as i64;
                let mut v = *ca + d;
                if domain.is_periodic(a) {
                    v = v.rem_euclid(n);
                } else if v < 0 || v >= n {
                    valid = false;
                }
                *ca = v;
            }
            if !valid {
                continue;
            }
            c[0] = 0;
            let base = self.linear(&c) as i64;
            // A periodic axis of fewer than `side` cells meets a row twice.
            if seen[..o].contains(&base) {
                continue;
            }
            seen[o] = base;
            let mut slice = |lo: i64, hi: i64| {
                let (a, b) = ((base + lo) as usize, (base + hi) as usize + 1);
                for &i in &self.items[self.start[a] as usize..self.start[b] as usize] {
                    visit(i as usize);
                }
            };
            let (lo, hi) = (centre[0] - reach, centre[0] + reach);
            if !domain.is_periodic(0) {
                slice(lo.max(0), hi.min(n0 - 1));
            } else if n0 < side as i64 {
                // Every cell of the row, once, in the order the offsets
                // first reach them.
                let mut met = [false; 5];
                for v in lo..=hi {
                    let w = v.rem_euclid(n0);
                    if !met[w as usize] {
                        met[w as usize] = true;
                        slice(w, w);
                    }
                }
            } else if lo < 0 {
                slice(lo + n0, n0 - 1);
                slice(0, hi);
            } else if hi >= n0 {
                slice(lo, n0 - 1);
                slice(0, hi - n0);
            } else {
                slice(lo, hi);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vanishing_radius_over_a_wide_cloud_keeps_the_grid_small() {
        let domain = Domain::<2>::new(
            Vector::<2>::new(0.0, 0.0),
            Vector::<2>::new(1.0, 1.0),
            [false, false],
        )
        .unwrap();
        let points = vec![Vector::<2>::new(0.1, 0.1), Vector::<2>::new(0.9, 0.8)];
        for radius in [1e-20, 0.0] {
            let grid = CellGrid::build(&domain, radius, &points, |_| true);
            assert!(grid.cells.iter().product::<usize>() <= 4096 + 1);
            let mut found = Vec::new();
            grid.for_each_near(&domain, &points[0], |j| found.push(j));
            assert!(found.contains(&0), "a point finds itself");
        }
    }

    #[test]
    fn finds_every_point_within_the_cell_edge_across_a_periodic_axis() {
        let domain = Domain::<2>::new(
            Vector::<2>::new(0.0, 0.0),
            Vector::<2>::new(1.0, 0.5),
            [true, false],
        )
        .unwrap();
        let points: Vec<Vector<2>> = (0..400)
            .map(|i| Vector::<2>::new((i % 20) as Real / 20.0, (i / 20) as Real / 40.0))
            .collect();
        let r = 0.12;
        for reach in [1, 2] {
            let grid = CellGrid::build_with_reach(&domain, r, reach, &points, |_| true);
            for x in [Vector::<2>::new(0.01, 0.2), Vector::<2>::new(0.5, 0.49)] {
                let mut found = Vec::new();
                grid.for_each_near(&domain, &x, |i| found.push(i));
                for (i, p) in points.iter().enumerate() {
                    if domain.displacement(&x, p).norm() < r {
                        assert!(
                            found.contains(&i),
                            "reach {reach} missed point {i} near {x:?}"
                        );
                    }
                }
                found.sort_unstable();
                found.dedup();
                assert!(found.len() < points.len());
            }
        }
    }

    #[test]
    fn visits_each_point_once_on_short_periodic_axes_in_2d_and_3d() {
        // Periodic axes of 1 to 4 cells, where a reach-2 stencil wraps onto
        // itself: every point within reach is found, none twice.
        for (len, reach) in [(0.25, 2), (0.35, 2), (0.45, 2), (0.25, 1), (0.3, 1)] {
            let domain = Domain::<3>::new(
                Vector::<3>::zeros(),
                Vector::<3>::new(len, 1.0, len),
                [true, false, true],
            )
            .unwrap();
            let points: Vec<Vector<3>> = (0..300)
                .map(|i| {
                    let u = |k: usize| ((i * (2 * k + 7) * 37) % 101) as Real / 101.0;
                    Vector::<3>::new(u(0) * len, u(1), u(2) * len)
                })
                .collect();
            let r = 0.1;
            let grid = CellGrid::build_with_reach(&domain, r, reach, &points, |_| true);
            for x in [
                Vector::<3>::new(0.01, 0.5, 0.2),
                Vector::<3>::new(0.2, 0.95, 0.01),
            ] {
                let mut found = Vec::new();
                grid.for_each_near(&domain, &x, |i| found.push(i));
                let all = found.len();
                found.sort_unstable();
                found.dedup();
                assert_eq!(found.len(), all, "len {len} reach {reach}: a point twice");
                for (i, p) in points.iter().enumerate() {
                    if domain.displacement(&x, p).norm() < r {
                        assert!(found.binary_search(&i).is_ok(), "missed {i}");
                    }
                }
            }
        }
    }
}
