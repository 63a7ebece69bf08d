//! Cell-grid neighbour search (cell edge >= the search reach, counting sort
//! by cell) and the per-step pair list with the kernel already evaluated.
//!
//! The search is a Verlet list: the grid finds each particle's candidates
//! within the support plus a skin, and every step keeps those of them inside
//! the support, until some particle has moved half the skin since the
//! candidates were found (then no pair can have entered the support unseen).
//!
//! The pair list is in CSR form: the neighbours of particle `a` are
//! `index[offsets[a]..offsets[a + 1]]` in ascending index. The order depends
//! on the positions only, not on when the candidates were found, so every
//! gather loop sums in the same order on any thread count, with any skin, and
//! a resumed run is the straight run bit for bit.

use crate::{Domain, Kernel, KernelShape, Real, Vector};
use rayon::prelude::*;

/// Uniform grid of cells no smaller than the kernel support.
#[derive(Clone, Debug, Default)]
pub struct CellGrid<const D: usize> {
    lo: Vec<Real>,
    inv_cell: Vec<Real>,
    dims: Vec<usize>,
    periodic: Vec<bool>,
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    cell_start: Vec<u32>,
    /// Particle indices ordered by cell (stable within a cell).
    sorted: Vec<u32>,
    particle_cell: Vec<u32>,
}

impl<const D: usize> CellGrid<D> {
    /// A grid over `domain` with cells of at least `support` along each axis.
    /// Periodic axes are divided evenly so the cells tile the period.
    pub fn new(domain: &Domain<D>, support: Real) -> Self {
        let mut lo = vec![0.0; D];
        let mut inv_cell = vec![0.0; D];
        let mut dims = vec![1; D];
        let mut periodic = vec![false; D];
        for axis in 0..D {
            let len = domain.hi[axis] - domain.lo[axis];
            let n = ((len / support).floor() as usize).max(1);
            lo[axis] = domain.lo[axis];
            dims[axis] = n;
            inv_cell[axis] = n as Real / len;
            periodic[axis] = domain.is_periodic(axis);
        }
        Self {
            lo,
            inv_cell,
            dims,
            periodic,
            ..Default::default()
        }
    }

    /// The shortest cell edge, m: the farthest reach a 3^D stencil sees.
    /// A bounded axis of one cell is left out: that cell is the whole axis.
    pub fn cell_edge(&self) -> Real {
        (0..D)
            .filter(|&a| self.periodic[a] || self.dims[a] > 1)
            .map(|a| 1.0 / self.inv_cell[a])
            .fold(Real::INFINITY, Real::min)
    }

    /// Total number of cells in the grid.
    pub fn cell_count(&self) -> usize {
        self.dims.iter().product()
    }

    #[inline(always)]
    fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for axis in 0..D {
            let f = ((x[axis] - self.lo[axis]) * self.inv_cell[axis]).floor();
            // Particles a hair outside a bounded box share the edge cell; the
            // driver stops runs whose particles really leave the domain.
            c[axis] = (f.max(0.0) as usize).min(self.dims[axis] - 1);
        }
        c
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for axis in (0..D).rev() {
            idx = idx * self.dims[axis] + c[axis];
        }
        idx
    }

    /// Bins the particles by cell with a counting sort.
    pub fn bin(&mut self, x: &[Vector<D>]) {
        let ncell = self.cell_count();
        let mut cells = std::mem::take(&mut self.particle_cell);
        cells.resize(x.len(), 0);
        cells
            .par_iter_mut()
            .zip(x.par_iter())
            .for_each(|(c, xi)| *c = self.linear(&self.coords(xi)) as u32);
        self.particle_cell = cells;
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.particle_cell {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let mut next = self.cell_start.clone();
        self.sorted.clear();
        self.sorted.resize(x.len(), 0);
        for (i, &c) in self.particle_cell.iter().enumerate() {
            let slot = &mut next[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Particle indices ordered by cell: a permutation for re-sorting storage.
    pub fn sorted_order(&self) -> &[u32] {
        &self.sorted
    }

    /// Calls `visit(b)` for every particle in the 3^D cells around `x`, in a fixed order.
    #[inline(always)]
    pub fn for_each_candidate(&self, x: &Vector<D>, mut visit: impl FnMut(usize)) {
        self.for_each_candidate_run(x, |run| {
            for &b in run {
                visit(b as usize);
            }
        });
    }

    /// Calls `visit` with runs of particle indices covering the 3^D cells
    /// around `x`: the cells adjacent along axis 0 are consecutive in the
    /// cell order, so each row of the stencil is one contiguous run.
    #[inline(always)]
    pub fn for_each_candidate_run(&self, x: &Vector<D>, mut visit: impl FnMut(&[u32])) {
        let centre = self.coords(x);
        let (rows, nrows) = self.axis0_runs(centre[0]);
        let stencil = 3usize.pow(D as u32 - 1);
        'rows: for k in 0..stencil {
            let mut code = k;
            let mut c = centre;
            for axis in 1..D {
                let off = code % 3;
                code /= 3;
                let n = self.dims[axis] as isize;
                if self.periodic[axis] && ((n == 1 && off != 1) || (n == 2 && off == 2)) {
                    // A periodic axis of one or two cells would revisit a cell.
                    continue 'rows;
                }
                let mut ci = centre[axis] as isize + off as isize - 1;
                if ci < 0 || ci >= n {
                    if !self.periodic[axis] {
                        continue 'rows;
                    }
                    ci = ci.rem_euclid(n);
                }
                c[axis] = ci as usize;
            }
            for &(lo, hi) in &rows[..nrows] {
                c[0] = lo;
                let first = self.linear(&c);
                let last = first + (hi - lo);
                let run = self.cell_start[first] as usize..self.cell_start[last + 1] as usize;
                visit(&self.sorted[run]);
            }
        }
    }

    /// The inclusive cell ranges along axis 0 around cell `c0`, each cell once.
    #[inline(always)]
    fn axis0_runs(&self, c0: usize) -> ([(usize, usize); 2], usize) {
        let n = self.dims[0];
        if self.periodic[0] {
            if n <= 3 {
                ([(0, n - 1), (0, 0)], 1)
            } else if c0 == 0 {
                ([(n - 1, n - 1), (0, 1)], 2)
            } else if c0 == n - 1 {
                ([(n - 2, n - 1), (0, 0)], 2)
            } else {
                ([(c0 - 1, c0 + 1), (0, 0)], 1)
            }
        } else {
            ([(c0.saturating_sub(1), (c0 + 1).min(n - 1)), (0, 0)], 1)
        }
    }
}

/// The pairs within the kernel support, with W and grad factor F = W'/r
/// stored so that force loops do not re-evaluate the kernel. Stored in
/// blocks of `BLOCK` consecutive particles, each filled by one task and kept
/// between steps, so a rebuild neither allocates nor concatenates.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    blocks: Vec<PairBlock>,
    particles: usize,
    /// Each particle's candidates, within `reach` of it at `anchor`.
    candidates: Vec<CandidateBlock>,
    /// Positions when the candidates were found, D numbers a particle.
    anchor: Vec<Real>,
    /// Support plus skin when the candidates were found, m.
    reach: Real,
    /// Candidate searches so far (a diagnostic: each costs a grid walk).
    searches: u64,
}

#[derive(Clone, Debug, Default)]
struct CandidateBlock {
    /// Local CSR offsets, one more than the block's particles.
    offsets: Vec<u32>,
    /// Ascending within each particle.
    index: Vec<u32>,
}

#[derive(Clone, Debug, Default)]
struct PairBlock {
    /// Local CSR offsets, one more than the block's particles.
    offsets: Vec<u32>,
    index: Vec<u32>,
    w: Vec<Real>,
    grad_factor: Vec<Real>,
    /// One particle's kept candidates with their r^2, reused between particles.
    scratch: (Vec<u32>, Vec<Real>),
}

/// The neighbours of one particle: parallel slices.
#[derive(Clone, Copy, Debug)]
pub struct Pairs<'a> {
    /// Neighbour particle index b of each pair (a, b), self excluded.
    pub index: &'a [u32],
    /// W(|r_ab|), 1/m^D.
    pub w: &'a [Real],
    /// F(|r_ab|) with grad_a W_ab = r_ab F, 1/m^(D+2).
    pub grad_factor: &'a [Real],
}

impl Pairs<'_> {
    /// Number of neighbours.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True when the particle has no neighbours.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
}

const BLOCK: usize = 256;

/// Writes each candidate and its r^2 (from `dist2` of its position) into
/// the scratch, advancing past it only when it is inside the support
/// (r^2 < `support2`); returns how many were kept. No branch on the test.
#[inline(always)]
fn keep_inside<const D: usize>(
    x: &[Vector<D>],
    cands: &[u32],
    support2: Real,
    (si, sr2): (&mut [u32], &mut [Real]),
    dist2: impl Fn(&Vector<D>) -> Real,
) -> usize {
    let mut n = 0;
    for &b in cands {
        let r2 = dist2(&x[b as usize]);
        si[n] = b;
        sr2[n] = r2;
        n += usize::from(r2 < support2);
    }
    n
}

impl NeighbourList {
    /// Finds the candidates and the pairs for positions `x` binned in `grid`,
    /// with no skin: the candidates are the pairs.
    pub fn build<K: KernelShape, const D: usize>(
        &mut self,
        grid: &CellGrid<D>,
        domain: &Domain<D>,
        kernel: &Kernel<K, D>,
        x: &[Vector<D>],
    ) {
        self.find_candidates(grid, domain, x, kernel.support());
        self.refresh(domain, kernel, x);
    }

    /// Whether the candidates must be found anew before `refresh` for
    /// positions `x` and kernel support `support`: none yet, another
    /// particle count, or a particle that moved more than half the skin since.
    pub fn needs_candidates<const D: usize>(
        &self,
        domain: &Domain<D>,
        x: &[Vector<D>],
        support: Real,
    ) -> bool {
        if self.anchor.len() != x.len() * D || self.reach < support {
            return true;
        }
        let half_skin = 0.5 * (self.reach - support);
        let limit2 = half_skin * half_skin;
        x.par_iter()
            .zip(self.anchor.par_chunks_exact(D))
            .any(|(xa, at)| {
                let at = Vector::<D>::from_column_slice(at);
                // A NaN position asks for a search too.
                let d2 = domain.displacement(xa, &at).norm_squared();
                d2 > limit2 || d2.is_nan()
            })
    }

    /// Forgets the candidates (the particles were re-ordered or replaced).
    pub fn invalidate(&mut self) {
        self.anchor.clear();
    }

    /// Finds every particle's candidates within `reach` (the support plus
    /// the skin) in `grid`, which holds `x` binned in cells no shorter than
    /// `reach`.
    pub fn find_candidates<const D: usize>(
        &mut self,
        grid: &CellGrid<D>,
        domain: &Domain<D>,
        x: &[Vector<D>],
        reach: Real,
    ) {
        self.find_candidates_except(grid, domain, x, reach, |_| false);
    }

    /// `find_candidates`, leaving out the pairs of two particles that are
    /// both `inert`: pairs no model reads (two wall particles of a scene
    /// whose walls only mirror the fluid), which would otherwise be
    /// refreshed every step. The list stays symmetric.
    pub fn find_candidates_except<const D: usize, F: Fn(usize) -> bool + Sync>(
        &mut self,
        grid: &CellGrid<D>,
        domain: &Domain<D>,
        x: &[Vector<D>],
        reach: Real,
        inert: F,
    ) {
        assert!(
            grid.cell_edge() >= reach * (1.0 - 1e-12),
            "the grid's cells ({} m) are shorter than the search reach ({reach} m)",
            grid.cell_edge()
        );
        let reach2 = reach * reach;
        let nblocks = x.len().div_ceil(BLOCK);
        self.candidates.resize_with(nblocks, Default::default);
        self.candidates
            .par_iter_mut()
            .enumerate()
            .for_each(|(bi, blk)| {
                let start = bi * BLOCK;
                let end = (start + BLOCK).min(x.len());
                blk.offsets.clear();
                blk.index.clear();
                blk.offsets.push(0);
                for (a, xa) in x.iter().enumerate().take(end).skip(start) {
                    let first = blk.index.len();
                    let a_inert = inert(a);
                    grid.for_each_candidate_run(xa, |run| {
                        for &b in run {
                            // The cheap test first: a wall particle's
                            // candidates are mostly walls.
                            if b as usize != a
                                && !(a_inert && inert(b as usize))
                                && domain.displacement(xa, &x[b as usize]).norm_squared() < reach2
                            {
                                blk.index.push(b);
                            }
                        }
                    });
                    blk.index[first..].sort_unstable();
                    blk.offsets.push(blk.index.len() as u32);
                }
            });
        self.anchor.clear();
        self.anchor
            .extend(x.iter().flat_map(|xa| xa.iter().copied()));
        self.reach = reach;
        self.searches += 1;
    }

    /// How many times the candidates have been searched for in the grid
    /// (the Verlet list's rebuilds; `refresh` runs every step).
    pub fn searches(&self) -> u64 {
        self.searches
    }

    /// This step's pairs: the candidates inside the kernel's support at `x`,
    /// with W and F evaluated.
    pub fn refresh<K: KernelShape, const D: usize>(
        &mut self,
        domain: &Domain<D>,
        kernel: &Kernel<K, D>,
        x: &[Vector<D>],
    ) {
        assert_eq!(
            self.anchor.len(),
            x.len() * D,
            "the candidates were found for another particle set"
        );
        let support2 = kernel.support() * kernel.support();
        self.blocks
            .resize_with(self.candidates.len(), Default::default);
        self.particles = x.len();
        self.blocks
            .par_iter_mut()
            .zip(self.candidates.par_iter())
            .enumerate()
            .for_each(|(bi, (blk, cand))| {
                let start = bi * BLOCK;
                blk.offsets.clear();
                blk.index.clear();
                blk.w.clear();
                blk.grad_factor.clear();
                blk.offsets.push(0);
                // One particle's candidates inside the support are kept by
                // index with their r^2 in a scratch sized for the most of
                // them (no capacity check, no branch: each candidate is
                // written and the count advances only when it is inside).
                // The kernel is then evaluated over the kept ones alone, in
                // loops over contiguous r^2 (the one for W is vectorised);
                // with the skin a third of the candidates are outside and
                // cost no square root or division.
                let most = cand
                    .offsets
                    .windows(2)
                    .map(|s| (s[1] - s[0]) as usize)
                    .max()
                    .unwrap_or(0);
                let (mut si, mut sr2) = std::mem::take(&mut blk.scratch);
                si.resize(most, 0);
                sr2.resize(most, 0.0);
                // The domain's periodicity is tested once, not per candidate
                // (measured: ~5 instructions fewer a candidate).
                let periodic = domain.any_periodic();
                for (local, span) in cand.offsets.windows(2).enumerate() {
                    let xa = &x[start + local];
                    let cands = &cand.index[span[0] as usize..span[1] as usize];
                    let n = if periodic {
                        keep_inside(x, cands, support2, (&mut si[..], &mut sr2[..]), |xb| {
                            domain.displacement(xa, xb).norm_squared()
                        })
                    } else {
                        keep_inside(x, cands, support2, (&mut si[..], &mut sr2[..]), |xb| {
                            (xa - xb).norm_squared()
                        })
                    };
                    let first = blk.index.len();
                    blk.index.extend_from_slice(&si[..n]);
                    blk.w.resize(first + n, 0.0);
                    blk.grad_factor.resize(first + n, 0.0);
                    for (w, &r2) in blk.w[first..].iter_mut().zip(&sr2[..n]) {
                        *w = kernel.w(r2.sqrt());
                    }
                    for (f, &r2) in blk.grad_factor[first..].iter_mut().zip(&sr2[..n]) {
                        *f = kernel.grad_factor(r2.sqrt());
                    }
                    blk.offsets.push(blk.index.len() as u32);
                }
                blk.scratch = (si, sr2);
            });
    }

    /// Number of particles the list was built for.
    pub fn particles(&self) -> usize {
        self.particles
    }

    /// Total number of directed pairs.
    pub fn pairs(&self) -> usize {
        self.blocks.iter().map(|b| b.index.len()).sum()
    }

    /// Particle `a`'s neighbours.
    #[inline(always)]
    pub fn of(&self, a: usize) -> Pairs<'_> {
        let blk = &self.blocks[a / BLOCK];
        let local = a % BLOCK;
        let range = blk.offsets[local] as usize..blk.offsets[local + 1] as usize;
        Pairs {
            index: &blk.index[range.clone()],
            w: &blk.w[range.clone()],
            grad_factor: &blk.grad_factor[range],
        }
    }

    /// Heap bytes held by the list.
    pub fn heap_bytes(&self) -> usize {
        let pairs: usize = self
            .blocks
            .iter()
            .map(|b| {
                b.offsets.capacity() * 4
                    + b.index.capacity() * 4
                    + (b.w.capacity() + b.grad_factor.capacity()) * 8
            })
            .sum();
        let candidates: usize = self
            .candidates
            .iter()
            .map(|b| (b.offsets.capacity() + b.index.capacity()) * 4)
            .sum();
        pairs + candidates + self.anchor.capacity() * std::mem::size_of::<Real>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CubicSpline;
    use proptest::prelude::*;

    fn brute_force<const D: usize>(
        domain: &Domain<D>,
        support: Real,
        x: &[Vector<D>],
    ) -> Vec<Vec<usize>> {
        (0..x.len())
            .map(|a| {
                let mut n: Vec<usize> = (0..x.len())
                    .filter(|&b| b != a && domain.displacement(&x[a], &x[b]).norm() < support)
                    .collect();
                n.sort();
                n
            })
            .collect()
    }

    fn cloud<const D: usize>(seed: u64, n: usize, domain: &Domain<D>) -> Vec<Vector<D>> {
        // A small LCG: the test needs reproducible, not good, randomness.
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as Real / (1u64 << 53) as Real
        };
        (0..n)
            .map(|_| {
                let mut v = Vector::<D>::zeros();
                for axis in 0..D {
                    v[axis] = domain.lo[axis] + next() * (domain.hi[axis] - domain.lo[axis]);
                }
                v
            })
            .collect()
    }

    /// The box [-0.3, 1.1]^D the search tests scatter their clouds in.
    fn test_box<const D: usize>(periodic: [bool; D]) -> Domain<D> {
        Domain::<D>::new(
            Vector::<D>::repeat(-0.3),
            Vector::<D>::repeat(1.1),
            periodic,
        )
        .unwrap()
    }

    fn check<const D: usize>(seed: u64, n: usize, h: Real, periodic: [bool; D]) {
        let domain = test_box(periodic);
        let kernel = Kernel::<CubicSpline, D>::new(h);
        let x = cloud(seed, n, &domain);
        let mut grid = CellGrid::new(&domain, kernel.support());
        grid.bin(&x);
        let mut list = NeighbourList::default();
        list.build(&grid, &domain, &kernel, &x);
        let reference = brute_force(&domain, kernel.support(), &x);
        for (a, expect) in reference.iter().enumerate() {
            let mut got: Vec<usize> = list.of(a).index.iter().map(|&b| b as usize).collect();
            got.sort();
            assert_eq!(&got, expect, "particle {a}");
        }
    }

    /// Leaving out the pairs of two inert particles (every third one here)
    /// drops exactly those pairs: the rest, with W and F, are the full list's.
    /// Returns how many pairs were dropped.
    fn except_drops_only_inert_pairs<const D: usize>(seed: u64, n: usize, h: Real) -> usize {
        let domain = test_box([false; D]);
        let kernel = Kernel::<CubicSpline, D>::new(h);
        let x = cloud(seed, n, &domain);
        let mut grid = CellGrid::new(&domain, kernel.support());
        grid.bin(&x);
        let mut full = NeighbourList::default();
        full.build(&grid, &domain, &kernel, &x);
        let inert = |a: usize| a.is_multiple_of(3);
        let mut kept = NeighbourList::default();
        kept.find_candidates_except(&grid, &domain, &x, kernel.support(), inert);
        kept.refresh(&domain, &kernel, &x);
        let mut dropped = 0;
        for a in 0..n {
            let (f, k) = (full.of(a), kept.of(a));
            let expect: Vec<usize> = (0..f.len())
                .filter(|&i| !(inert(a) && inert(f.index[i] as usize)))
                .collect();
            dropped += f.len() - expect.len();
            assert_eq!(k.len(), expect.len(), "particle {a}");
            for (j, &i) in expect.iter().enumerate() {
                assert_eq!(
                    (k.index[j], k.w[j], k.grad_factor[j]),
                    (f.index[i], f.w[i], f.grad_factor[i])
                );
            }
        }
        dropped
    }

    /// A sparse random cloud may have no two inert particles within reach
    /// (50 particles in 3D at h = 0.05 expect 0.2 such pairs), so the
    /// property test cannot require a drop; these dense clouds must drop some.
    #[test]
    fn dense_clouds_drop_inert_pairs() {
        assert!(except_drops_only_inert_pairs::<2>(7, 300, 0.2) > 0);
        assert!(except_drops_only_inert_pairs::<3>(7, 300, 0.2) > 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn inert_pairs_are_left_out(seed in 0u64..1000, n in 1usize..300, h in 0.05f64..0.3,
                                    three in any::<bool>()) {
            if three {
                except_drops_only_inert_pairs::<3>(seed, n, h);
            } else {
                except_drops_only_inert_pairs::<2>(seed, n, h);
            }
        }

        #[test]
        fn search_equals_brute_force_2d(seed in 0u64..1000, n in 1usize..300, h in 0.02f64..0.3,
                                        px in any::<bool>(), py in any::<bool>()) {
            check::<2>(seed, n, h, [px, py]);
        }

        #[test]
        fn search_equals_brute_force_3d(seed in 0u64..1000, n in 1usize..300, h in 0.05f64..0.3,
                                        px in any::<bool>(), pz in any::<bool>()) {
            check::<3>(seed, n, h, [px, false, pz]);
        }
    }

    /// Moves a cloud in small random steps, keeping the candidates while the
    /// skin allows: every step's pairs (index, W and F) equal a fresh build's.
    fn verlet_matches_fresh<const D: usize>(seed: u64, n: usize, h: Real, periodic: [bool; D]) {
        let domain = test_box(periodic);
        let kernel = Kernel::<CubicSpline, D>::new(h);
        let support = kernel.support();
        let reach = 1.2 * support;
        let mut x = cloud(seed, n, &domain);
        let kicks = cloud(seed + 1, n, &domain);
        let mut kept_grid = CellGrid::new(&domain, reach);
        let mut kept = NeighbourList::default();
        let mut searches = 0;
        for step in 0..12 {
            if kept.needs_candidates(&domain, &x, support) {
                kept_grid.bin(&x);
                kept.find_candidates(&kept_grid, &domain, &x, reach);
                searches += 1;
            }
            kept.refresh(&domain, &kernel, &x);
            let mut grid = CellGrid::new(&domain, support);
            grid.bin(&x);
            let mut fresh = NeighbourList::default();
            fresh.build(&grid, &domain, &kernel, &x);
            for a in 0..x.len() {
                let (k, f) = (kept.of(a), fresh.of(a));
                assert_eq!(k.index, f.index, "step {step}, particle {a}");
                assert_eq!(k.w, f.w);
                assert_eq!(k.grad_factor, f.grad_factor);
            }
            // Steps of up to 3 % of the support, wrapped into a periodic box.
            for (xa, kick) in x.iter_mut().zip(&kicks) {
                for axis in 0..D {
                    let u = (kick[axis] - domain.lo[axis]) / (domain.hi[axis] - domain.lo[axis]);
                    xa[axis] += (u - 0.5) * 0.06 * support * (1.0 + step as Real % 3.0);
                    xa[axis] = xa[axis].clamp(domain.lo[axis], domain.hi[axis] - 1e-12);
                }
                domain.wrap(xa);
            }
        }
        assert!(searches < 12, "the skin saved no search");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        #[test]
        fn kept_candidates_give_the_fresh_pairs_2d(seed in 0u64..1000, n in 1usize..300,
                                                  h in 0.02f64..0.3, px in any::<bool>()) {
            verlet_matches_fresh::<2>(seed, n, h, [px, false]);
        }

        #[test]
        fn kept_candidates_give_the_fresh_pairs_3d(seed in 0u64..1000, n in 1usize..200,
                                                  h in 0.05f64..0.3, pz in any::<bool>()) {
            verlet_matches_fresh::<3>(seed, n, h, [false, true, pz]);
        }
    }

    #[test]
    fn list_is_deterministic_and_symmetric() {
        let domain =
            Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, true]).unwrap();
        let kernel = Kernel::<CubicSpline, 2>::new(0.05);
        let x = cloud(7, 2000, &domain);
        let mut grid = CellGrid::new(&domain, kernel.support());
        grid.bin(&x);
        let mut a = NeighbourList::default();
        let mut b = NeighbourList::default();
        a.build(&grid, &domain, &kernel, &x);
        b.build(&grid, &domain, &kernel, &x);
        for p in 0..x.len() {
            assert_eq!(a.of(p).index, b.of(p).index);
        }
        // (a, b) present implies (b, a) present with the same W.
        for p in 0..x.len() {
            let n = a.of(p);
            for k in 0..n.len() {
                let back = a.of(n.index[k] as usize);
                let m = back
                    .index
                    .iter()
                    .position(|&m| m as usize == p)
                    .expect("symmetric pair");
                assert_eq!(n.w[k], back.w[m]);
            }
        }
    }

    #[test]
    fn lattice_partition_of_unity() {
        // Shepard sum m/rho W over a lattice = sum dx^D W. It is not exactly 1: the
        // lattice sum is a quadrature of the kernel integral, with an error that
        // depends on h/dx (M4 at h = 1.3 dx: 5e-5 in 2D, 2.7e-3 in 3D; Wendland C2
        // at h = 2 dx: ~1e-3). A wrong sigma or a missed stencil cell errs by 10 %+.
        fn sum<K: KernelShape, const D: usize>(ratio: Real) -> Real {
            let dx = 0.1;
            let n: usize = 20;
            let domain = Domain::<D>::new(
                Vector::<D>::zeros(),
                Vector::<D>::repeat(n as Real * dx),
                [true; D],
            )
            .unwrap();
            let kernel = Kernel::<K, D>::new(ratio * dx);
            let total = n.pow(D as u32);
            let x: Vec<Vector<D>> = (0..total)
                .map(|i| {
                    let mut v = Vector::<D>::zeros();
                    let mut code = i;
                    for axis in 0..D {
                        v[axis] = ((code % n) as Real + 0.5) * dx;
                        code /= n;
                    }
                    v
                })
                .collect();
            let mut grid = CellGrid::new(&domain, kernel.support());
            grid.bin(&x);
            let mut list = NeighbourList::default();
            list.build(&grid, &domain, &kernel, &x);
            let vol = dx.powi(D as i32);
            let a = total / 2;
            vol * (kernel.w(0.0) + list.of(a).w.iter().sum::<Real>())
        }
        for (got, tol) in [
            (sum::<CubicSpline, 2>(1.3), 1e-4),
            (sum::<CubicSpline, 3>(1.3), 4e-3),
            (sum::<CubicSpline, 2>(2.0), 1e-4),
            (sum::<WendlandC2Alias, 2>(2.0), 2e-3),
            (sum::<WendlandC2Alias, 3>(2.0), 2e-3),
        ] {
            assert!(
                (got - 1.0).abs() < tol,
                "lattice sum {got}, tolerance {tol}"
            );
        }
    }
    type WendlandC2Alias = crate::WendlandC2;
}
