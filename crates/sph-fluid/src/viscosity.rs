//! Cleary's viscous term of the momentum equation, paper eq 4 (Cleary 1998;
//! Monaghan 2005):
//! dv_a/dt += sum_b m_b xi / (rho_a rho_b) 4 mu_a mu_b / (mu_a + mu_b)
//!            (v_ab . r_ab) / (r_ab^2 + eta^2) grad_a W_ab,
//! with eta^2 = 0.01 h^2. The continuum-consistent factor is xi = D + 2
//! (docs/references.md); Cleary's 4.96333 (2D) is a lattice calibration.
//! The pair term is antisymmetric, so momentum is conserved pairwise.
//! A wall or rigid-body particle has no viscosity of its own: a pair with
//! one takes the fluid's (mu_ab = 2 mu_fluid). Rigid-body particles get the
//! pair sum over their fluid neighbours (the reaction on the body).
//!
//! Stiff particles: where a model raises a particle's viscosity (a
//! solidifying bath, 1e4-1e6 times the melt's) so far that the explicit
//! limit kappa / nu_a (`explicit_kappa`) falls below the step, that particle's own viscous
//! update is point-implicit instead: with a_a = -sum_b C_ab (v_a - v_b),
//! C_ab = -m_b xi mu_ab F_ab r_ab r_ab^T / (rho_a rho_b (r^2 + eta^2)) >= 0,
//! it solves (I + dt sum_b C_ab) v_a' = v_a + dt sum_b C_ab v_b with the
//! neighbours' velocities of the kick. A Jacobi-type update of a diagonally
//! dominant operator: stable for any dt, exact for the rigid motions it
//! should leave alone, first order for the stiff modes it damps. The
//! neighbours keep their explicit term, whose pair viscosity
//! 4 mu_a mu_b / (mu_a + mu_b) <= 4 min(mu_a, mu_b) stays bounded by theirs.

use crate::pair_loop::{Pair, PairTerm, ParticleRates};
use crate::{ActsOn, ParticleKind, Real, Role, StepContext, StiffUpdate, Vector, role};
use nalgebra::SMatrix;
use rayon::prelude::*;
use sph_kernels::KernelShape;

/// Cleary's viscous term of eq 4, point-implicit for stiff particles.
#[derive(Clone, Copy, Debug)]
pub struct ClearyViscosityEq4 {
    /// xi, dimensionless.
    pub factor: Real,
    /// Include wall particles (no-slip walls); false gives free-slip walls.
    pub walls_no_slip: bool,
}

/// The viscosities (mu_a, mu_b) of pair a-b, Pa s, or `None` when the pair
/// exerts no viscous force: a wall or rigid particle takes its fluid
/// partner's viscosity; free-slip solids take no part (and a body's solid
/// neighbours never reach here: the pair loop leaves them out).
/// `rigid`: a is a rigid-body particle summing the reaction on it.
#[inline(always)]
pub(crate) fn pair_viscosities<const D: usize>(
    p: &crate::Particles<D>,
    mu: &crate::Viscosities,
    walls_no_slip: bool,
    a: usize,
    b: usize,
    rigid: bool,
) -> Option<(Real, Real)> {
    pair_mu(
        mu.get(a),
        mu.of_neighbour(b),
        p.kind[b].is_solid(),
        walls_no_slip,
        rigid,
    )
}

/// `pair_viscosities` from a's and b's own viscosities, Pa s.
#[inline(always)]
pub(crate) fn pair_mu(
    mu_a: Real,
    mu_b: Real,
    b_solid: bool,
    walls_no_slip: bool,
    rigid: bool,
) -> Option<(Real, Real)> {
    if rigid {
        // A body's neighbours here are fluid (`Role::Body`: the pair loop
        // leaves its solid ones out).
        debug_assert!(!b_solid, "a body's solid neighbour in a viscous pair");
        return Some((mu_b, mu_b));
    }
    if b_solid {
        // A free-slip wall: every wall in a free-slip scene, or this one
        // (`NO_VISCOUS_PAIR`, a `[[wall]]` of its own condition).
        if !walls_no_slip || mu_b < 0.0 {
            return None;
        }
        return Some((mu_a, mu_a));
    }
    Some((mu_a, mu_b))
}

crate::pair_term_force!(ClearyViscosityEq4);

/// Adds eq 4's pair term to a's sum (without xi), times the pair weight
/// `weight(b_solid)` (1 for eq 4 itself: the product is exact, so eq 4's
/// bits do not change; `viscosity_isotropic`'s weight otherwise).
#[inline(always)]
pub(crate) fn add_pair<const D: usize>(
    l: &mut ViscousLocal<D>,
    pair: &Pair<D>,
    mu_b: Real,
    walls_no_slip: bool,
    eta2: Real,
    weight: impl FnOnce(bool) -> Real,
) {
    let nb = pair.state;
    let b_solid = nb.kind.is_solid();
    let Some((mu_a, mu_b)) = pair_mu(l.mu, mu_b, b_solid, walls_no_slip, l.rigid) else {
        return;
    };
    let mu_sum = mu_a + mu_b;
    if mu_sum <= 0.0 {
        return;
    }
    let r = pair.r;
    let v_ab = l.velocity - nb.velocity;
    // mu_ab = 4 mu_a mu_b / (mu_a + mu_b), its division shared with the
    // rest of the term's.
    let f = weight(b_solid) * nb.mass * 4.0 * mu_a * mu_b * v_ab.dot(&r)
        / (mu_sum * l.density * nb.density * (r.norm_squared() + eta2));
    l.sum += r * (f * pair.grad_factor);
}

/// What a viscous term acts on: a body feels the bath's viscous reaction
/// where its surface is no-slip.
pub(crate) fn viscous_acts_on(walls_no_slip: bool) -> ActsOn {
    if walls_no_slip {
        ActsOn::FluidAndBodies
    } else {
        ActsOn::Fluid
    }
}

/// What a viscous term computes once per step.
#[derive(Clone, Copy)]
pub struct ViscousSetup<'c> {
    pub(crate) mu: crate::Viscosities<'c>,
    pub(crate) eta2: Real,
    /// Kinematic viscosity above which a particle is stiff, m^2/s.
    pub(crate) stiff_nu: Real,
}

/// Particle a's part of a viscous sum.
pub struct ViscousLocal<const D: usize> {
    pub(crate) rigid: bool,
    /// mu_a, Pa s.
    pub(crate) mu: Real,
    /// rho_a, kg/m^3.
    pub(crate) density: Real,
    /// v_a, m/s.
    pub(crate) velocity: Vector<D>,
    pub(crate) sum: Vector<D>,
}

impl<const D: usize> ViscousLocal<D> {
    /// Particle a's state, with viscosity `mu`, Pa s (both viscous terms).
    #[inline(always)]
    pub(crate) fn of(ctx: &StepContext<D>, a: usize, rigid: bool, mu: Real) -> Self {
        Self {
            rigid,
            mu,
            density: ctx.particles.density[a],
            velocity: ctx.particles.velocity[a],
            sum: Vector::<D>::zeros(),
        }
    }
}

impl<const D: usize> PairTerm<D> for ClearyViscosityEq4 {
    type Setup<'c> = ViscousSetup<'c>;
    type Local = ViscousLocal<D>;
    /// mu_b, Pa s.
    type Neighbour = Real;

    fn names(&self) -> Vec<&'static str> {
        vec!["viscosity"]
    }

    fn acts_on(&self) -> ActsOn {
        viscous_acts_on(self.walls_no_slip)
    }

    fn setup<'c>(&self, ctx: &StepContext<'c, D>) -> Self::Setup<'c> {
        ViscousSetup {
            mu: ctx.viscosities(),
            eta2: ctx.config.eta2(),
            stiff_nu: self.stiff_threshold::<D>(ctx),
        }
    }

    #[inline(always)]
    fn neighbour(&self, _: &StepContext<D>, s: &Self::Setup<'_>, b: usize) -> Real {
        s.mu.of_neighbour(b)
    }

    #[inline(always)]
    fn begin(&self, ctx: &StepContext<D>, s: &Self::Setup<'_>, a: usize) -> Option<Self::Local> {
        let role = role(PairTerm::<D>::acts_on(self), ctx.particles.kind[a])?;
        let rigid = role == Role::Body;
        let mu = s.mu.get(a);
        if !rigid && self.is_stiff(ctx, mu, a, s.stiff_nu) {
            return None;
        }
        Some(ViscousLocal::of(ctx, a, rigid, mu))
    }

    #[inline(always)]
    fn pair(
        &self,
        _: &StepContext<D>,
        s: &Self::Setup<'_>,
        _: usize,
        l: &mut Self::Local,
        pair: &Pair<D>,
        mu_b: &Real,
    ) {
        add_pair(l, pair, *mu_b, self.walls_no_slip, s.eta2, |_| 1.0);
    }

    #[inline(always)]
    fn end(
        &self,
        _: &StepContext<D>,
        _: &Self::Setup<'_>,
        _: usize,
        l: Self::Local,
        out: &mut ParticleRates<D>,
    ) {
        *out.acceleration += l.sum * self.factor;
    }

    fn step_limits(&self, ctx: &StepContext<D>) -> Vec<(&'static str, Real)> {
        self.max_stable_dt(ctx)
            .map(|dt| ("viscosity", dt))
            .into_iter()
            .collect()
    }

    fn stiff_update(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        self.implicit_update(ctx)
    }
}

impl ClearyViscosityEq4 {
    /// The explicit limit dt <= kappa / nu_max, s (None: no viscosity;
    /// `explicit_kappa`).
    pub fn max_stable_dt<const D: usize>(&self, ctx: &StepContext<D>) -> Option<Real> {
        let nu = ctx
            .fluid_materials()
            .map(|m| m.kinematic_viscosity())
            .fold(0.0, Real::max);
        (nu > 0.0).then(|| self.explicit_kappa(ctx) / nu)
    }

    /// kappa of the explicit step dt <= kappa / nu, m^2: the smaller of
    /// the diffusion number's, `viscous_number` h^2 (D + 2) / xi (Morris et
    /// al. 1997 give dt <= 0.125 h^2 / nu; the operator's effective
    /// viscosity scales with xi / (D + 2)), and `VISCOUS_STABILITY` of the
    /// operator's stable step on the initial lattice, dx^2 / (xi
    /// `lattice_viscous_rate`). The scheme evaluates the viscous force with
    /// the predicted velocity v + a dt (scheme.rs), which for a mode
    /// decaying at rate lambda is stable for lambda dt < 1 only (not 2, as
    /// explicit Euler): with the diffusion number alone, Wendland C2 at
    /// h = 2 dx ran at lambda dt = 1.05 and a still bath beside a no-slip
    /// wall blew up (the `pellet_torque_2d` rows' outer bath; the cubic
    /// spline at 1.3 dx ran at 0.99).
    pub(crate) fn explicit_kappa<const D: usize>(&self, ctx: &StepContext<D>) -> Real {
        let h = ctx.h();
        let dx = ctx.config.spacing;
        let number = ctx.config.limits.viscous_number * h * h * (D + 2) as Real / self.factor;
        let rate = fastest_viscous_rate::<D>(ctx.config.kernel, h / dx);
        if rate > 0.0 {
            number.min(VISCOUS_STABILITY * dx * dx / (self.factor * rate))
        } else {
            number
        }
    }

    /// The point-implicit update of the stiff particles (module comment).
    pub fn implicit_update<const D: usize>(&self, ctx: &StepContext<D>) -> StiffUpdate<D> {
        let mu = ctx.viscosities();
        if !mu.varies() {
            return StiffUpdate::default();
        }
        let p = ctx.particles;
        let nl = ctx.neighbours;
        let eta2 = ctx.config.eta2();
        let dt = ctx.dt;
        let stiff_nu = self.stiff_threshold::<D>(ctx);
        let fluid = |a: usize| p.kind[a] == ParticleKind::Fluid;
        let nu_max = (0..p.len())
            .into_par_iter()
            .filter(|&a| fluid(a))
            .map(|a| mu.get(a) / p.density[a])
            .reduce(|| 0.0, Real::max);
        let explicit_limit = (nu_max > 0.0).then(|| self.explicit_kappa(ctx) / nu_max);
        let velocities = (0..p.len())
            .into_par_iter()
            .filter(|&a| fluid(a) && self.is_stiff(ctx, mu.get(a), a, stiff_nu))
            .map(|a| {
                let mu_a = mu.get(a);
                let mut lhs = SMatrix::<Real, D, D>::identity();
                let mut rhs = p.velocity[a];
                let pairs = nl.of(a);
                for k in 0..pairs.len() {
                    let b = pairs.index[k] as usize;
                    let Some((_, mu_b)) = pair_viscosities(p, &mu, self.walls_no_slip, a, b, false)
                    else {
                        continue;
                    };
                    if mu_a + mu_b <= 0.0 {
                        continue;
                    }
                    let r = ctx.r_ab(a, b);
                    let c = -p.mass[b] * self.factor * 4.0 * mu_a * mu_b / (mu_a + mu_b)
                        * pairs.grad_factor[k]
                        / (p.density[a] * p.density[b] * (r.norm_squared() + eta2));
                    let cab = r * r.transpose() * (c * dt);
                    lhs += cab;
                    rhs += cab * p.velocity[b];
                }
                let v = solve_spd(lhs, rhs);
                (a, v)
            })
            .collect();
        StiffUpdate {
            velocities,
            explicit_limit,
        }
    }
}

/// Solves m x = b for a symmetric positive-definite D x D matrix (here
/// I + a positive semi-definite sum) by Gaussian elimination without
/// pivoting, which SPD matrices do not need.
fn solve_spd<const D: usize>(mut m: SMatrix<Real, D, D>, mut b: Vector<D>) -> Vector<D> {
    for k in 0..D {
        for i in k + 1..D {
            let f = m[(i, k)] / m[(k, k)];
            for j in k..D {
                m[(i, j)] -= f * m[(k, j)];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = Vector::<D>::zeros();
    for i in (0..D).rev() {
        let mut s = b[i];
        for j in i + 1..D {
            s -= m[(i, j)] * x[j];
        }
        x[i] = s / m[(i, i)];
    }
    x
}

impl ClearyViscosityEq4 {
    /// Only where a model raised the viscosity (a `viscosity` field) can a
    /// particle be stiff: the step always honours the materials' own
    /// viscosities. Measured with rho0, as the step limit is, so a melt
    /// particle at the limit is never misread as stiff.
    #[inline(always)]
    fn is_stiff<const D: usize>(
        &self,
        ctx: &StepContext<D>,
        mu_a: Real,
        a: usize,
        stiff_nu: Real,
    ) -> bool {
        ctx.viscosities().varies()
            && mu_a / ctx.config.materials[ctx.particles.material[a] as usize].density > stiff_nu
    }

    /// Kinematic viscosity above which a particle is stiff at this step, m^2/s.
    fn stiff_threshold<const D: usize>(&self, ctx: &StepContext<D>) -> Real {
        if ctx.dt <= 0.0 {
            return Real::INFINITY;
        }
        self.explicit_kappa(ctx) / ctx.dt
    }
}

/// The fraction of the operator's stable step, 1 / (xi lambda_max), the
/// viscous limit keeps to: the margin covers disorder and the ghost
/// velocities of no-slip walls, which the lattice's modes do not see. The
/// `pellet_torque_2d` bath (Wendland C2, h = 2 dx) ran still at 0.9 and
/// 0.75 and blew up at 1.05.
pub const VISCOUS_STABILITY: Real = 0.8;

/// `lattice_viscous_rate` of `kernel` at `h_over_dx`, computed once per
/// (kernel, h / dx, D) and kept (the step limit asks for it every step).
fn fastest_viscous_rate<const D: usize>(kernel: sph_kernels::KernelKind, h_over_dx: Real) -> Real {
    use std::sync::{Mutex, OnceLock};
    type Known = Vec<(sph_kernels::KernelKind, u64, usize, Real)>;
    static KNOWN: OnceLock<Mutex<Known>> = OnceLock::new();
    let key = (kernel, h_over_dx.to_bits(), D);
    let known = KNOWN.get_or_init(|| Mutex::new(Vec::new()));
    if let Some(&(.., rate)) = known
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .iter()
        .find(|k| (k.0, k.1, k.2) == key)
    {
        return rate;
    }
    let rate = sph_kernels::with_kernel!(kernel, K => lattice_viscous_rate::<K, D>(h_over_dx));
    known
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .push((kernel, key.1, D, rate));
    rate
}

/// The fastest decay rate of eq 4's operator on a square or cubic lattice,
/// per unit factor xi, in nu / dx^2: a velocity mode u e^{i k.x} decays at
/// xi nu lambda(k), lambda(k) u = -2 sum_s f(s) (1 - cos k.s) (s . u) s /
/// (s^2 + eta^2) (s the lattice offsets in dx, f the kernel's gradient
/// factor); the largest eigenvalue over k in [0, pi]^D (the lattice's
/// symmetry gives the rest), on a grid refined once around its maximum.
/// Cubic spline at h = 1.3 dx in 2D: 2.33 (xi lambda = 10.8 at k = (pi, 0),
/// not the checkerboard's (pi, pi)).
pub fn lattice_viscous_rate<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    let eta2 = 0.01 * h_over_dx * h_over_dx;
    let offsets: Vec<(Vector<D>, Real)> = sph_kernels::lattice_offsets::<K, D>(h_over_dx)
        .into_iter()
        .map(|(s, f)| (s, f / (s.norm_squared() + eta2)))
        .collect();
    let rate = |k: &Vector<D>| {
        let mut m = SMatrix::<Real, D, D>::zeros();
        for (s, g) in &offsets {
            m += s * s.transpose() * (g * (1.0 - k.dot(s).cos()));
        }
        // Dynamic storage: the const-generic D has no eigen-solver bounds.
        let m = nalgebra::DMatrix::from_iterator(D, D, m.iter().copied());
        -2.0 * m.symmetric_eigenvalues().min()
    };
    let n = 16usize;
    let mut best = (0.0, Vector::<D>::zeros());
    let scan = |centre: &Vector<D>, step: Real, best: &mut (Real, Vector<D>)| {
        for code in 0..(n + 1).pow(D as u32) {
            let mut k = *centre;
            let mut c = code;
            for x in k.iter_mut() {
                *x = (*x + ((c % (n + 1)) as Real - n as Real / 2.0) * step)
                    .clamp(0.0, std::f64::consts::PI);
                c /= n + 1;
            }
            let r = rate(&k);
            if r > best.0 {
                *best = (r, k);
            }
        }
    };
    let pi = std::f64::consts::PI;
    scan(&Vector::<D>::repeat(pi / 2.0), pi / n as Real, &mut best);
    let centre = best.1;
    scan(&centre, pi / (n * n / 4) as Real, &mut best);
    best.0
}

/// The viscous factor xi that makes the discrete operator exact for simple
/// shear u_x(y) on the initial square/cubic lattice at this h/dx.
///
/// For u = u(y) x, the pair sum of eq 4 gives
/// a_x = -xi nu u'' sum_b V_b s_x^2 s_y^2 F(s) / (s^2 + eta^2),
/// s = r_b - r_a, V_b = dx^D, F = W'(s)/s. In the continuum the sum is
/// -1/(D + 2) (hence xi = D + 2); on a lattice it is a quadrature of that
/// integral whose error does not shrink with dx at fixed h/dx. At h = 1.3 dx
/// (cubic spline, 2D) it gives xi = 4.62: D + 2 = 4 makes the fluid 13 %
/// too inviscid, which the Poiseuille and Couette cases measure; Cleary's
/// 4.96333 is this calibration at a different h/dx.
pub fn lattice_viscous_factor<K: KernelShape, const D: usize>(h_over_dx: Real) -> Real {
    let eta2 = 0.01 * h_over_dx * h_over_dx;
    -1.0 / sph_kernels::lattice_sum::<K, D>(h_over_dx, |s, f| {
        s[0] * s[0] * s[1] * s[1] * f / (s.norm_squared() + eta2)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::{CubicSpline, WendlandC2};

    /// A free-slip wall's particle (`NO_VISCOUS_PAIR`) makes no viscous
    /// pair in a no-slip scene; a no-slip wall takes the fluid's viscosity
    /// and a body the fluid neighbour's, as before.
    #[test]
    fn a_free_slip_wall_makes_no_viscous_pair() {
        let no_pair = crate::seams::NO_VISCOUS_PAIR;
        assert_eq!(pair_mu(0.3, no_pair, true, true, false), None);
        assert_eq!(pair_mu(0.3, 0.0, true, true, false), Some((0.3, 0.3)));
        assert_eq!(pair_mu(0.3, 0.0, true, false, false), None);
        assert_eq!(pair_mu(0.3, 0.5, false, true, false), Some((0.3, 0.5)));
        assert_eq!(pair_mu(0.0, 0.5, false, true, true), Some((0.5, 0.5)));
    }

    #[test]
    fn spd_solve_matches_product() {
        let m = SMatrix::<Real, 3, 3>::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let x = Vector::<3>::new(1.0, -2.0, 0.5);
        let got = solve_spd(m, m * x);
        assert!((got - x).norm() < 1e-14);
    }

    #[test]
    fn the_fastest_lattice_mode_matches_the_independent_sums() {
        // xi lambda_max in nu / dx^2 from a separate script's sums over
        // k on a 17^D grid (cubic spline 2D h = 1.3 dx: 10.80 at (pi, 0);
        // Wendland C2 2D h = 2 dx: 4.41 near (2.36, 0); cubic 3D 1.3 dx:
        // 10.56 at (pi, 0, 0)); this code refines the grid, so it finds
        // the same or a little more.
        for (got, want) in [
            (
                lattice_viscous_factor::<CubicSpline, 2>(1.3)
                    * lattice_viscous_rate::<CubicSpline, 2>(1.3),
                10.80,
            ),
            (
                lattice_viscous_factor::<WendlandC2, 2>(2.0)
                    * lattice_viscous_rate::<WendlandC2, 2>(2.0),
                4.41,
            ),
            (
                lattice_viscous_factor::<CubicSpline, 3>(1.3)
                    * lattice_viscous_rate::<CubicSpline, 3>(1.3),
                10.56,
            ),
        ] {
            assert!(
                (got - want) / want > -0.005 && (got - want) / want < 0.03,
                "{got} vs {want}"
            );
        }
        // The diffusion number alone put Wendland C2 at h = 2 dx past the
        // scheme's bound lambda dt < 1: dt = 0.0625 h^2 (D + 2) / (xi nu),
        // lambda = xi rate nu / dx^2 (h = 2 dx, nu = dx = 1).
        let (xi, rate) = (
            lattice_viscous_factor::<WendlandC2, 2>(2.0),
            lattice_viscous_rate::<WendlandC2, 2>(2.0),
        );
        let dt = 0.0625 * 2.0 * 2.0 * 4.0 / xi;
        assert!(dt * xi * rate > 1.0, "{}", dt * xi * rate);
    }

    #[test]
    fn lattice_factor_tends_to_continuum_value() {
        // Near D + 2 at large h/dx (a fine quadrature; eta^2 = 0.01 h^2 adds ~1 %),
        // and above it at the usual h = 1.3 dx (~4.6 in 2D).
        let xi = lattice_viscous_factor::<CubicSpline, 2>(1.3);
        assert!((4.4..4.8).contains(&xi), "{xi}");
        let xi_fine = lattice_viscous_factor::<CubicSpline, 2>(3.0);
        assert!((xi_fine - 4.0).abs() < 0.1, "{xi_fine}");
        let xi3 = lattice_viscous_factor::<WendlandC2, 3>(3.0);
        assert!((xi3 - 5.0).abs() < 0.15, "{xi3}");
    }
}
