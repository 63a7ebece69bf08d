//! Cleary's viscous term of eq 4 with a pair weight that makes it isotropic
//! on the particles' arrangement (`viscous_operator = "cleary_isotropic"`).
//!
//! Why. For a quadratic velocity field, eq 4's pair sum answers through the
//! fourth moment M = sum_b V_b g_ab s s s s, g = F / (r^2 + eta^2),
//! s = r_b - r_a, V_b = m_b / rho_b. In the continuum
//! M = -1/(D + 2) (dd + dd + dd) and xi = D + 2 is exact. On a square or
//! cubic lattice M carries an extra part in sum_i e_i^4, which vanishes for
//! shear along a lattice axis (where `lattice_viscous_factor` calibrates
//! xi) and is largest along a diagonal: at h = 1.3 dx (cubic spline, 2D)
//! shear at 45 degrees comes out 32 % too viscous, and a flow that shears
//! in every direction, round a turning body, 12-14 % (docs/references.md,
//! the circular Couette case; `scripts/lattice_viscosity.py`).
//!
//! The fix. Each pair's term is multiplied by
//!   w_ab = 1 + 1/2 (K_a + K_b) :: e e e e,    e = r_ab / |r_ab|,
//! where K_a, a fully symmetric fourth-order tensor (5 coefficients in 2D,
//! 15 in 3D), is solved for particle a from its neighbours so that its
//! weighted fourth moment sum_b V_b g (1 + K_a :: eeee) s s s s is the
//! continuum's; xi = D + 2. The moments sum_b V_b g s s s s are particle
//! a's own, and so is the matrix of the linear system for K, whose entries
//! are eighth moments sum_b V_b g s^8 / r^4: 9 distinct sums a pair in 2D,
//! 45 in 3D (of the 15 x 15 matrix's 225 entries; `octic_tables`). Where a's
//! matrix is singular (too few neighbours to see the 5 or 15 directions),
//! the initial lattice's is used, scaled by the ratio of a's radial moment
//! sum_b V_b g r^4 to the lattice's. Under disorder a lattice matrix leaves
//! an error in K that grows with the disorder (below: about second order);
//! measured in this code
//! on jittered lattices (h = 1.3 dx, +-0.1 dx per axis, the mean over the
//! interior of a quadratic shear's answer; test
//! `under_disorder_the_mean_shear_answer_keeps_most_of_the_correction`), a's
//! own matrix is unbiased: 1.001 / 1.002 on axis and diagonal in 2D (eq 4
//! 1.012 / 1.305), 1.004 / 1.003 / 1.003 on axis, face and body diagonals in
//! 3D (eq 4 1.009 / 1.250 / 1.172). Until 2026-12-24 3D used the lattice's
//! matrix everywhere (a first attempt at its own, accumulating 120 of its
//! 225 entries a pair, cost 3-6x eq 4's walk): 0.976 / 0.964 / ~0.97, ~3 % too
//! little viscosity wherever the bath is disordered (9 % at +-0.2 dx). On
//! the lattice K_b = K_a and the operator answers any quadratic field exactly
//! (tested at 4 angles in 2D, along an axis and two diagonals in 3D; the
//! fourth moment is then the isotropic tensor, so every angle follows).
//! The weight is
//! symmetric in a and b and even in e, so the pair force stays central and
//! antisymmetric: momentum and angular momentum are conserved pairwise, as
//! with eq 4 (Morris's isotropic operator breaks the latter).
//!
//! Guards. (i) Where a particle's support is cut (a free surface, a
//! free-slip wall), its moments are not a bulk's and the solved K is large
//! (weights up to 2.4 on a lattice's top row): K is faded to zero as the
//! completeness -1/D sum_b V_b F r^2 (1 in a full support) falls from
//! `FULL` to `CUT`. (ii) Under disorder the weights spread (0.13-2.7 at
//! +-0.25 dx jitter on a lattice): each pair weight is clamped to
//! [`W_MIN`, `W_MAX`]. (iii) A solid particle (wall, body) has no K of its
//! own: its pairs take the fluid partner's, w = 1 + K_fluid :: eeee, the
//! same from either side of the pair. (iv) A particle whose own matrix is
//! singular takes the lattice's (above). Where the lattice's system is
//! singular (h too small for the kernel to see the 5 or 15 directions) the
//! weighting is off for the whole run: every weight is 1.
//!
//! Cost: one more walk of the neighbour list per rate evaluation (16 sums a
//! pair in 2D: 5 fourth and 9 eighth moments, the radial moment and the
//! completeness; 62 in 3D: 15 and 45), and a 5x5 or 15x15 Cholesky solve
//! per fluid particle. With viscous heating on, the dissipation
//! (heat/conduction.rs) computes the weights again: a second walk.
//!
//! Step limit: eq 4's at xi = D + 2, i.e. nu itself, where the calibrated
//! eq 4 uses 1.155 nu (2D, h = 1.3 dx), both the diffusion number's and 0.8
//! of the stable step of eq 4's fastest lattice mode
//! (`viscosity::VISCOUS_STABILITY`). The weighted operator's own fastest
//! lattice mode (K solved on the lattice, weights clamped; a script's sums
//! over a 17^D grid of wavevectors) decays at 0.964, 1.006 and 0.972 of
//! eq 4's at xi = D + 2 (cubic spline 2D at 1.3 dx, Wendland C2 2D at 2 dx,
//! cubic spline 3D at 1.3 dx), inside the 0.8 margin; the older remark that
//! the checkerboard is the fastest mode was wrong (it is k = (pi, 0)).
//! Under disorder the clamp bounds a pair's weight by 2.5, and no run so
//! far has gone unstable (the 2D dam break ran to T* = 3 with the front
//! within 0.004 of eq 4's).
//! Stiff particles keep eq 4's unweighted point-implicit update
//! (`ClearyViscosityEq4::implicit_update`): they are nearly rigid, where
//! the viscous anisotropy does not matter.

use crate::pair_loop::{Pair, PairTerm, ParticleRates};
use crate::viscosity::{ViscousLocal, ViscousSetup, add_pair, viscous_acts_on};
use crate::{ActsOn, ClearyViscosityEq4, ParticleKind, Real, StepContext, StiffUpdate, Vector};
use rayon::prelude::*;

/// The coefficients of a quartic form K :: eeee on the monomials of
/// `quartic_exponents` (the first 5 in 2D, all 15 in 3D).
pub type QuarticForm = [Real; 15];

/// Completeness -1/D sum_b V_b F r^2 above which K is used in full.
pub const FULL: Real = 0.95;
/// Completeness below which K is off (a cut support).
pub const CUT: Real = 0.85;
/// Smallest pair weight.
pub const W_MIN: Real = 0.25;
/// Largest pair weight.
pub const W_MAX: Real = 2.5;

/// Exponents (x, y, z) of the quartic monomials x^i y^j z^k, i + j + k = 4.
const EXPONENTS_2D: [[usize; 3]; 5] = [[4, 0, 0], [3, 1, 0], [2, 2, 0], [1, 3, 0], [0, 4, 0]];
const EXPONENTS_3D: [[usize; 3]; 15] = [
    [4, 0, 0],
    [3, 1, 0],
    [3, 0, 1],
    [2, 2, 0],
    [2, 1, 1],
    [2, 0, 2],
    [1, 3, 0],
    [1, 2, 1],
    [1, 1, 2],
    [1, 0, 3],
    [0, 4, 0],
    [0, 3, 1],
    [0, 2, 2],
    [0, 1, 3],
    [0, 0, 4],
];

/// The quartic monomials of D dimensions, as exponents (x, y, z).
pub fn quartic_exponents<const D: usize>() -> &'static [[usize; 3]] {
    match D {
        2 => &EXPONENTS_2D,
        3 => &EXPONENTS_3D,
        _ => panic!("the isotropic viscous weight is defined in 2D and 3D, not {D}D"),
    }
}

/// How many quartic monomials D dimensions have.
#[inline(always)]
const fn terms<const D: usize>() -> usize {
    if D == 2 { 5 } else { 15 }
}

/// The quartic monomials of r, in the order of `quartic_exponents`, m^4
/// (written out: this runs once a pair).
#[inline(always)]
fn quartic_monomials<const D: usize>(r: &Vector<D>) -> QuarticForm {
    let (x, y) = (r[0], r[1]);
    let (x2, y2) = (x * x, y * y);
    if D == 2 {
        let mut q = [0.0; 15];
        q[..5].copy_from_slice(&[x2 * x2, x2 * x * y, x2 * y2, x * y * y2, y2 * y2]);
        q
    } else {
        let z = r[D - 1];
        let z2 = z * z;
        [
            x2 * x2,
            x2 * x * y,
            x2 * x * z,
            x2 * y2,
            x2 * y * z,
            x2 * z2,
            x * y2 * y,
            x * y2 * z,
            x * y * z2,
            x * z2 * z,
            y2 * y2,
            y2 * y * z,
            y2 * z2,
            y * z2 * z,
            z2 * z2,
        ]
    }
}

/// Where the octic monomial x^a y^b z^c, a + b + c = 8, sits among the 45
/// (a descending, then b, as `EXPONENTS_3D` orders the quartics).
const fn octic_index(a: usize, b: usize) -> usize {
    (8 - a) * (9 - a) / 2 + (8 - a - b)
}

/// The 3D system's octic tables: for each of the 45 octic monomials one
/// pair (i, j) of quartics whose product it is, and for each pair (i, j) the
/// octic its product is (the matrix entry M_ij, which holds 45 distinct
/// sums among its 225).
const fn octic_tables() -> ([(usize, usize); 45], [[usize; 15]; 15]) {
    let mut representative = [(usize::MAX, 0); 45];
    let mut entry = [[0; 15]; 15];
    let mut i = 0;
    while i < 15 {
        let mut j = 0;
        while j < 15 {
            let (ei, ej) = (EXPONENTS_3D[i], EXPONENTS_3D[j]);
            let k = octic_index(ei[0] + ej[0], ei[1] + ej[1]);
            entry[i][j] = k;
            if representative[k].0 == usize::MAX {
                representative[k] = (i, j);
            }
            j += 1;
        }
        i += 1;
    }
    (representative, entry)
}

const OCTIC_3D: ([(usize, usize); 45], [[usize; 15]; 15]) = octic_tables();

/// The 9 octic monomials x^(8-j) y^j of a 2D r from its quartics `m`.
#[inline(always)]
fn octic_products_2d(m: &QuarticForm) -> [Real; 9] {
    [
        m[0] * m[0],
        m[0] * m[1],
        m[0] * m[2],
        m[0] * m[3],
        m[0] * m[4],
        m[1] * m[4],
        m[2] * m[4],
        m[3] * m[4],
        m[4] * m[4],
    ]
}

/// The 45 octic monomials of a 3D r from its quartics `m`, each as the
/// product `OCTIC_3D.0` names, written out so the indices are constants (a
/// loop over the table cost ~2x the walk; test
/// `the_octic_tables_give_each_of_the_45_monomials`).
#[inline(always)]
#[rustfmt::skip]
fn octic_products_3d(m: &QuarticForm) -> [Real; 45] {
    [
        m[0] * m[0], m[0] * m[1], m[0] * m[2], m[0] * m[3], m[0] * m[4],
        m[0] * m[5], m[0] * m[6], m[0] * m[7], m[0] * m[8], m[0] * m[9],
        m[0] * m[10], m[0] * m[11], m[0] * m[12], m[0] * m[13], m[0] * m[14],
        m[1] * m[10], m[1] * m[11], m[1] * m[12], m[1] * m[13], m[1] * m[14],
        m[2] * m[14],
        m[3] * m[10], m[3] * m[11], m[3] * m[12], m[3] * m[13], m[3] * m[14],
        m[4] * m[14], m[5] * m[14],
        m[6] * m[10], m[6] * m[11], m[6] * m[12], m[6] * m[13], m[6] * m[14],
        m[7] * m[14], m[8] * m[14], m[9] * m[14],
        m[10] * m[10], m[10] * m[11], m[10] * m[12], m[10] * m[13], m[10] * m[14],
        m[11] * m[14], m[12] * m[14], m[13] * m[14], m[14] * m[14],
    ]
}

/// The continuum's fourth moment on the monomial (i, j, k):
/// -1/(D + 2) (i-1)!! (j-1)!! (k-1)!! when all are even, else 0.
fn isotropic_moment<const D: usize>(e: &[usize; 3]) -> Real {
    if e.iter().any(|k| k % 2 == 1) {
        return 0.0;
    }
    let double_factorial = |k: usize| if k == 4 { 3.0 } else { 1.0 };
    -e.iter().map(|&k| double_factorial(k)).product::<Real>() / (D + 2) as Real
}

/// The lattice's side of the system for K (module comment): the Cholesky
/// factor of -sum_b V_b g q q^T, q = quartic monomials / r^2, over the
/// initial square or cubic lattice, and its radial moment -sum_b V_b g r^4
/// (dimensionless: lengths in dx).
#[derive(Clone, Debug)]
pub struct LatticeSystem {
    factor: Box<[[Real; 15]; 15]>,
    radial: Real,
}

impl LatticeSystem {
    /// The system for `config`'s kernel and h / dx in D dimensions; `None`
    /// when the lattice gives a singular one (h too small for the kernel to
    /// see a quartic's 5 or 15 directions).
    pub fn of<const D: usize>(config: &crate::FluidConfig<D>) -> Option<Self> {
        let h = config.smoothing_length / config.spacing;
        sph_kernels::with_kernel!(config.kernel, K => Self::for_kernel::<K, D>(h))
    }

    fn for_kernel<K: sph_kernels::KernelShape, const D: usize>(h_over_dx: Real) -> Option<Self> {
        let eta2 = 0.01 * h_over_dx * h_over_dx;
        let n = terms::<D>();
        let mut m = [[0.0; 15]; 15];
        let mut radial = 0.0;
        for (s, f) in sph_kernels::lattice_offsets::<K, D>(h_over_dx) {
            let r2 = s.norm_squared();
            let g = f / (r2 + eta2);
            radial -= g * r2 * r2;
            let q = quartic_monomials::<D>(&s);
            for i in 0..n {
                for j in 0..n {
                    m[i][j] -= g * q[i] * q[j] / (r2 * r2);
                }
            }
        }
        cholesky_factor(&mut m, n).then(|| Self {
            factor: Box::new(m),
            radial,
        })
    }
}

/// Each particle's K of the module comment (zeros for solid particles),
/// from the neighbours its viscous sum walks.
pub fn isotropic_weights<const D: usize>(
    ctx: &StepContext<D>,
    walls_no_slip: bool,
    lattice: &LatticeSystem,
) -> Vec<QuarticForm> {
    let p = ctx.particles;
    let nl = ctx.neighbours;
    let eta2 = ctx.config.eta2();
    let n_terms = terms::<D>();
    let domain = &ctx.config.domain;
    let mu = ctx.viscosities();
    // What a pair reads of b, gathered once: position, volume m / rho (0
    // for a solid the sum leaves out: every wall in a free-slip scene, a
    // free-slip wall's particles in a no-slip one).
    let table: Vec<(Vector<D>, Real)> = (0..p.len())
        .into_par_iter()
        .map(|b| {
            let volume = if p.kind[b].is_solid() && (!walls_no_slip || mu.free_slip(b)) {
                0.0
            } else {
                p.mass[b] / p.density[b]
            };
            (p.position[b], volume)
        })
        .collect();
    (0..p.len())
        .into_par_iter()
        .map(|a| {
            if p.kind[a] != ParticleKind::Fluid {
                return [0.0; 15];
            }
            // moments[i] = sum V g monomial_i; radial = -sum V g r^4;
            // octic: the eighth moments sum V g x^a y^b z^c / r^4 (in 2D
            // the first 9, octic[j] for x^(8-j) y^j; in 3D the 45 of
            // `octic_index`).
            let mut moments = [0.0; 15];
            let mut octic = [0.0; 45];
            let mut radial = 0.0;
            let mut completeness = 0.0;
            let pairs = nl.of(a);
            let xa = p.position[a];
            for (&b, &f) in pairs.index.iter().zip(pairs.grad_factor) {
                let (xb, volume) = table[b as usize];
                let r = domain.displacement(&xa, &xb);
                let r2 = r.norm_squared();
                if r2 == 0.0 {
                    // Coincident particles: no direction (and 0 / 0 below).
                    continue;
                }
                let vf = volume * f;
                let vg = vf / (r2 + eta2);
                completeness -= vf * r2;
                radial -= vg * r2 * r2;
                let m = quartic_monomials::<D>(&r);
                let vg_r4 = vg / (r2 * r2);
                if D == 2 {
                    add_scaled::<5>(&mut moments, vg, &m);
                    add_octic(&mut octic, vg_r4, &octic_products_2d(&m));
                } else {
                    add_scaled::<15>(&mut moments, vg, &m);
                    add_octic(&mut octic, vg_r4, &octic_products_3d(&m));
                }
            }
            let fade = ((completeness / D as Real - CUT) / (FULL - CUT)).clamp(0.0, 1.0);
            if fade == 0.0 || radial <= 0.0 {
                return [0.0; 15];
            }
            // M K = moments - target, M minus a's own eighth moments; where
            // those are singular, the lattice's scaled by the radial moments.
            let mut rhs = [0.0; 15];
            for (i, e) in quartic_exponents::<D>().iter().enumerate() {
                rhs[i] = moments[i] - isotropic_moment::<D>(e);
            }
            let mut own = [[0.0; 15]; 15];
            for (i, row) in own.iter_mut().take(n_terms).enumerate() {
                for (j, x) in row.iter_mut().take(n_terms).enumerate() {
                    *x = -octic[if D == 2 { i + j } else { OCTIC_3D.1[i][j] }];
                }
            }
            let scale = if cholesky_factor(&mut own, n_terms) {
                cholesky_solve(&own, &mut rhs, n_terms);
                fade
            } else {
                cholesky_solve(&lattice.factor, &mut rhs, n_terms);
                fade * lattice.radial / radial
            };
            rhs.map(|x| x * scale)
        })
        .collect()
}

/// Replaces the leading n x n block of a symmetric matrix by its lower
/// Cholesky factor; false when the block is not positive definite to
/// working precision.
#[allow(clippy::needless_range_loop)] // index form reads as the algorithm
fn cholesky_factor(m: &mut [[Real; 15]; 15], n: usize) -> bool {
    let scale = (0..n).map(|i| m[i][i]).fold(0.0, Real::max);
    if scale <= 0.0 || !scale.is_finite() {
        return false;
    }
    for j in 0..n {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        if d <= 1e-12 * scale {
            return false;
        }
        let d = d.sqrt();
        m[j][j] = d;
        for i in j + 1..n {
            let mut s = m[i][j];
            for k in 0..j {
                s -= m[i][k] * m[j][k];
            }
            m[i][j] = s / d;
        }
    }
    true
}

/// Solves L L^T x = b in place (x into b) with the factor of
/// `cholesky_factor`.
#[allow(clippy::needless_range_loop)]
fn cholesky_solve(l: &[[Real; 15]; 15], b: &mut [Real; 15], n: usize) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * b[k];
        }
        b[i] = s / l[i][i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k][i] * b[k];
        }
        b[i] = s / l[i][i];
    }
}

/// The weight w_ab of pair (a, b), given r_ab, clamped; `a_solid`: a is a
/// body particle summing the reaction (it takes b's K), `b_solid`: b is a
/// wall or body particle (the pair takes a's).
#[inline(always)]
pub fn pair_weight<const D: usize>(
    k: &[QuarticForm],
    a: usize,
    b: usize,
    a_solid: bool,
    b_solid: bool,
    r: &Vector<D>,
) -> Real {
    weight::<D>(&k[a], &k[b], a_solid, b_solid, r)
}

/// octic[..N] += s p (a fixed length the compiler unrolls).
#[inline(always)]
fn add_octic<const N: usize>(octic: &mut [Real; 45], s: Real, p: &[Real; N]) {
    for (o, q) in octic[..N].iter_mut().zip(p) {
        *o += s * q;
    }
}

/// sum += s m over the first N terms (a fixed length the compiler
/// unrolls and vectorises).
#[inline(always)]
fn add_scaled<const N: usize>(sum: &mut QuarticForm, s: Real, m: &QuarticForm) {
    for (x, m) in sum[..N].iter_mut().zip(&m[..N]) {
        *x += s * m;
    }
}

/// k . m over the first N terms.
#[inline(always)]
fn dot<const N: usize>(k: &QuarticForm, m: &QuarticForm) -> Real {
    let mut p = [0.0; N];
    for ((p, k), m) in p.iter_mut().zip(&k[..N]).zip(&m[..N]) {
        *p = k * m;
    }
    p.iter().sum()
}

/// (k_a + k_b) . m over the first N terms.
#[inline(always)]
fn mean_dot<const N: usize>(k_a: &QuarticForm, k_b: &QuarticForm, m: &QuarticForm) -> Real {
    let mut p = [0.0; N];
    for (((p, a), b), m) in p.iter_mut().zip(&k_a[..N]).zip(&k_b[..N]).zip(&m[..N]) {
        *p = (a + b) * m;
    }
    p.iter().sum()
}

/// `pair_weight` from a's and b's K.
#[inline(always)]
fn weight<const D: usize>(
    k_a: &QuarticForm,
    k_b: &QuarticForm,
    a_solid: bool,
    b_solid: bool,
    r: &Vector<D>,
) -> Real {
    let m = quartic_monomials::<D>(r);
    let form = match (a_solid || b_solid, D == 2) {
        (true, true) => dot::<5>(if a_solid { k_b } else { k_a }, &m),
        (true, false) => dot::<15>(if a_solid { k_b } else { k_a }, &m),
        (false, true) => 0.5 * mean_dot::<5>(k_a, k_b, &m),
        (false, false) => 0.5 * mean_dot::<15>(k_a, k_b, &m),
    };
    let r2 = r.norm_squared();
    (1.0 + form / (r2 * r2)).clamp(W_MIN, W_MAX)
}

/// Eq 4's term with the pair weight of the module comment, xi = D + 2.
#[derive(Clone, Debug)]
pub struct IsotropicClearyViscosity {
    /// xi, dimensionless (at D + 2 the weighted operator is exact for
    /// quadratic fields on the lattice).
    pub factor: Real,
    /// Include wall particles (no-slip walls); false gives free-slip walls.
    pub walls_no_slip: bool,
    /// The lattice's matrix of the system for K; `None` leaves every
    /// weight at 1 (eq 4 at this factor).
    lattice: Option<LatticeSystem>,
}

impl IsotropicClearyViscosity {
    /// The term for `config`'s kernel and h / dx.
    pub fn new<const D: usize>(
        config: &crate::FluidConfig<D>,
        factor: Real,
        walls_no_slip: bool,
    ) -> Self {
        Self {
            factor,
            walls_no_slip,
            lattice: LatticeSystem::of(config),
        }
    }

    /// The unweighted operator with the same factor: its step limit, its
    /// stiff particles and their implicit update.
    fn unweighted(&self) -> ClearyViscosityEq4 {
        ClearyViscosityEq4 {
            factor: self.factor,
            walls_no_slip: self.walls_no_slip,
        }
    }
}

crate::pair_term_force!(IsotropicClearyViscosity);

/// The step's set-up of the weighted term.
pub struct IsotropicSetup<'c> {
    viscous: ViscousSetup<'c>,
    /// Each particle's K.
    weights: Vec<QuarticForm>,
}

impl<const D: usize> PairTerm<D> for IsotropicClearyViscosity {
    type Setup<'c> = IsotropicSetup<'c>;
    /// a's viscous sum and its K.
    type Local = (ViscousLocal<D>, QuarticForm);
    /// mu_b, Pa s, and b's K.
    type Neighbour = (Real, QuarticForm);

    fn names(&self) -> Vec<&'static str> {
        vec!["viscosity"]
    }

    fn acts_on(&self) -> ActsOn {
        viscous_acts_on(self.walls_no_slip)
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        IsotropicSetup {
            viscous: PairTerm::<D>::setup(&self.unweighted(), ctx),
            weights: match &self.lattice {
                Some(lattice) => isotropic_weights(ctx, self.walls_no_slip, lattice),
                None => vec![[0.0; 15]; ctx.particles.len()],
            },
        }
    }

    #[inline(always)]
    fn neighbour(&self, _: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Self::Neighbour {
        (s.viscous.mu.of_neighbour(b), s.weights[b])
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        PairTerm::<D>::begin(&self.unweighted(), ctx, &s.viscous, a).map(|l| (l, s.weights[a]))
    }

    #[inline(always)]
    fn pair(
        &self,
        _: &StepContext<D>,
        s: &Self::Setup<'_>,
        _: usize,
        (l, k_a): &mut Self::Local,
        pair: &Pair<D>,
        (mu_b, k_b): &Self::Neighbour,
    ) {
        let (rigid, r) = (l.rigid, pair.r);
        add_pair(
            l,
            pair,
            *mu_b,
            self.walls_no_slip,
            s.viscous.eta2,
            |b_solid| weight(k_a, k_b, rigid, b_solid, &r),
        );
    }

    #[inline(always)]
    fn end(
        &self,
        _: &StepContext<D>,
        _: &Self::Setup<'_>,
        _: usize,
        (l, _): Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        *out.acceleration += l.sum * self.factor;
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        PairTerm::<D>::step_limits(&self.unweighted(), ctx)
    }

    fn stiff_update(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        self.unweighted().implicit_update(ctx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_continuum_moments_are_the_isotropic_tensor() {
        // c (dd + dd + dd): xxxx = 3c, xxyy = c, xxxy = 0.
        assert_eq!(isotropic_moment::<2>(&[4, 0, 0]), -3.0 / 4.0);
        assert_eq!(isotropic_moment::<2>(&[2, 2, 0]), -1.0 / 4.0);
        assert_eq!(isotropic_moment::<2>(&[3, 1, 0]), 0.0);
        assert_eq!(isotropic_moment::<3>(&[2, 0, 2]), -1.0 / 5.0);
        assert_eq!(isotropic_moment::<3>(&[2, 1, 1]), 0.0);
        assert_eq!(quartic_exponents::<3>().len(), 15);
        assert!(
            quartic_exponents::<3>()
                .iter()
                .all(|e| e.iter().sum::<usize>() == 4)
        );
    }

    #[test]
    fn the_octic_tables_give_each_of_the_45_monomials() {
        let (representative, entry) = OCTIC_3D;
        let r = Vector::<3>::new(0.7, -1.3, 0.4);
        let m = quartic_monomials::<3>(&r);
        let mut seen = [0; 45];
        for (i, ei) in EXPONENTS_3D.iter().enumerate() {
            for (j, ej) in EXPONENTS_3D.iter().enumerate() {
                let e: Vec<i32> = (0..3).map(|d| (ei[d] + ej[d]) as i32).collect();
                let monomial = r[0].powi(e[0]) * r[1].powi(e[1]) * r[2].powi(e[2]);
                let k = entry[i][j];
                seen[k] += 1;
                let (p, q) = representative[k];
                assert!((m[i] * m[j] - monomial).abs() < 1e-14, "{i} {j}");
                assert!((m[p] * m[q] - monomial).abs() < 1e-14, "{i} {j}: {k}");
                assert_eq!(octic_products_3d(&m)[k], m[p] * m[q], "{k}");
            }
        }
        assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
        let r2 = Vector::<2>::new(0.7, -1.3);
        let products = octic_products_2d(&quartic_monomials::<2>(&r2));
        for (j, p) in products.iter().enumerate() {
            let monomial = r2[0].powi(8 - j as i32) * r2[1].powi(j as i32);
            assert!((p - monomial).abs() < 1e-14, "2D {j}");
        }
    }

    #[test]
    fn cholesky_solves_and_refuses_a_singular_matrix() {
        let mut m = [[0.0; 15]; 15];
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 15];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = a[i][j];
                b[i] += a[i][j] * x[j];
            }
        }
        assert!(cholesky_factor(&mut m, 3));
        cholesky_solve(&m, &mut b, 3);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{i}: {}", b[i]);
        }
        let mut s = [[0.0; 15]; 15];
        s[0][0] = 1.0;
        s[0][1] = 1.0;
        s[1][0] = 1.0;
        s[1][1] = 1.0;
        assert!(!cholesky_factor(&mut s, 2));
    }

    #[test]
    fn the_lattice_system_exists_at_the_usual_smoothing_lengths() {
        use sph_kernels::{CubicSpline, WendlandC2};
        for h in [1.2, 1.3, 1.5, 2.0] {
            assert!(
                LatticeSystem::for_kernel::<CubicSpline, 2>(h).is_some(),
                "{h}"
            );
            assert!(
                LatticeSystem::for_kernel::<WendlandC2, 3>(h).is_some(),
                "{h}"
            );
        }
    }
}
