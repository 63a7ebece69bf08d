//! The isotropic Cleary operator (`viscosity_isotropic`) on lattices and
//! disordered clouds: exact for a quadratic shear at every angle where
//! Cleary's calibrated operator is not, and pairwise conserving.

use proptest::prelude::*;
use sph_fluid::viscosity_isotropic::{
    CUT, FULL, LatticeSystem, W_MAX, W_MIN, isotropic_weights, pair_weight,
};
use sph_fluid::*;
use sph_kernels::{Domain, KernelKind};

const RHO: Real = 1000.0;
const MU: Real = 2.0;

fn material() -> Material {
    Material {
        name: "bath".into(),
        density: RHO,
        viscosity: MU,
        sound_speed: 10.0,
        gamma: 7.0,
        background_pressure: 0.0,
        cavitation_pressure: None,
    }
}

/// A block of (2 half + 1)^D fluid particles at spacing 1 centred on the
/// origin (jittered by up to `jitter` dx from `seed`: `disorder`), with
/// velocities from `field`, in a closed box with room around it.
fn block<const D: usize>(
    half: i32,
    h_over_dx: Real,
    kernel: KernelKind,
    operator: ViscousOperator,
    factor: Real,
    (jitter, seed): (Real, u64),
    field: impl Fn(&Vector<D>) -> Vector<D>,
) -> FluidSystem<D> {
    let span = half as Real + 5.0 * h_over_dx;
    let domain = Domain::<D>::new(
        Vector::<D>::repeat(-span),
        Vector::<D>::repeat(span),
        [false; D],
    )
    .unwrap();
    let cfg = FluidConfig {
        kernel,
        spacing: 1.0,
        smoothing_length: h_over_dx,
        domain,
        gravity: Vector::<D>::zeros(),
        materials: vec![material()],
        limits: TimeStepLimits::default(),
        density_diffusion: DensityDiffusion::default(),
        wall_condition: WallCondition::NoSlip,
        viscous_factor: factor,
        resort_interval: 0,
        max_density_deviation: 0.2,
        shifting: None,
        hydrostatic_split: None,
        flow: true,
        viscous_operator: operator,
    };
    let mut p = Particles::<D>::default();
    let side = (2 * half + 1) as usize;
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
    };
    for k in 0..side.pow(D as u32) {
        let mut x = Vector::<D>::zeros();
        let mut rest = k;
        for d in 0..D {
            x[d] = (rest % side) as Real - half as Real;
            rest /= side;
        }
        if jitter > 0.0 {
            for d in 0..D {
                x[d] += jitter * uniform();
            }
        }
        p.push(
            ParticleKind::Fluid,
            0,
            RHO,
            x,
            field(&x),
            RHO,
            Vector::<D>::zeros(),
        );
    }
    let mut fluid = FluidSystem::new(cfg, p).unwrap();
    fluid.prepare();
    fluid
}

/// The viscous acceleration of every particle.
fn viscous_accelerations<const D: usize>(fluid: &FluidSystem<D>) -> Vec<Vector<D>> {
    let ctx = fluid.context();
    let mut acc = vec![Vector::<D>::zeros(); ctx.particles.len()];
    let walls_no_slip = true;
    let factor = fluid.config.viscous_factor;
    match fluid.config.viscous_operator {
        ViscousOperator::ClearyIsotropic => {
            IsotropicClearyViscosity::new(&fluid.config, factor, walls_no_slip)
                .add_accelerations(&ctx, &mut acc)
        }
        ViscousOperator::Cleary => ClearyViscosityEq4 {
            factor,
            walls_no_slip,
        }
        .add_accelerations(&ctx, &mut acc),
        ViscousOperator::Morris => unreachable!(),
    }
    acc
}

/// The particle at the origin.
fn centre_of<const D: usize>(fluid: &FluidSystem<D>) -> usize {
    fluid
        .particles
        .position
        .iter()
        .position(|x| x.norm() < 1e-9)
        .unwrap()
}

/// The operator's answer at the centre of a lattice to the shear
/// u = n_par (n_perp . x)^2 (divergence-free, nu lap u = 2 nu n_par), over
/// the exact value: (along n_par, across).
fn shear_ratio<const D: usize>(
    h_over_dx: Real,
    kernel: KernelKind,
    operator: ViscousOperator,
    n_par: Vector<D>,
    n_perp: Vector<D>,
) -> (Real, Real) {
    let factor = match operator {
        ViscousOperator::Cleary => sph_kernels::with_kernel!(kernel, K => {
            sph_fluid::viscosity::lattice_viscous_factor::<K, D>(h_over_dx)
        }),
        _ => (D + 2) as Real,
    };
    // The centre's neighbours' neighbours must have full supports too.
    let half = (4.0 * h_over_dx).ceil() as i32 + 2;
    let fluid = block::<D>(half, h_over_dx, kernel, operator, factor, (0.0, 0), |x| {
        n_par * n_perp.dot(x).powi(2)
    });
    let centre = centre_of(&fluid);
    let a = viscous_accelerations(&fluid)[centre];
    let exact = 2.0 * MU / RHO;
    (a.dot(&n_par) / exact, a.dot(&n_perp) / exact)
}

#[test]
fn a_quadratic_shear_is_exact_at_every_angle_on_a_square_lattice() {
    for (h, kernel) in [
        (1.3, KernelKind::CubicSpline),
        (2.0, KernelKind::CubicSpline),
        (2.0, KernelKind::WendlandC2),
    ] {
        let mut cleary_45 = 0.0;
        for degrees in [0.0, 22.5, 45.0, 71.0] {
            let t = Real::to_radians(degrees);
            let n_par = Vector::<2>::new(t.cos(), t.sin());
            let n_perp = Vector::<2>::new(-t.sin(), t.cos());
            let (along, across) =
                shear_ratio(h, kernel, ViscousOperator::ClearyIsotropic, n_par, n_perp);
            assert!(
                (along - 1.0).abs() < 1e-9 && across.abs() < 1e-9,
                "h = {h} dx, {kernel:?}, {degrees} degrees: {along} ({across})"
            );
            if degrees == 45.0 && kernel == KernelKind::CubicSpline {
                cleary_45 = shear_ratio(h, kernel, ViscousOperator::Cleary, n_par, n_perp).0;
            }
        }
        // The calibrated operator this one replaces is 32 % (h = 1.3 dx)
        // and 4.7 % (2 dx) too viscous at 45 degrees: the test can tell.
        if kernel == KernelKind::CubicSpline {
            let expected = if h == 1.3 { 1.316 } else { 1.047 };
            assert!((cleary_45 - expected).abs() < 0.002, "h = {h}: {cleary_45}");
        }
    }
}

/// Shear directions on a cubic lattice, (n_par, n_perp): along an axis,
/// a face diagonal and a body diagonal.
fn cubic_directions() -> [(Vector<3>, Vector<3>); 3] {
    let s2 = Real::sqrt(0.5);
    let s3 = Real::sqrt(1.0 / 3.0);
    [
        (
            Vector::<3>::new(1.0, 0.0, 0.0),
            Vector::<3>::new(0.0, 1.0, 0.0),
        ),
        (
            Vector::<3>::new(s2, s2, 0.0),
            Vector::<3>::new(-s2, s2, 0.0),
        ),
        (Vector::<3>::new(s3, s3, s3), Vector::<3>::new(s2, -s2, 0.0)),
    ]
}

#[test]
fn a_quadratic_shear_is_exact_along_axes_and_diagonals_of_a_cubic_lattice() {
    let cases = cubic_directions()
        .into_iter()
        .zip([1.0, 1.255, 1.170])
        .map(|((n_par, n_perp), c)| (n_par, n_perp, c));
    for (n_par, n_perp, cleary_expected) in cases {
        let kernel = KernelKind::CubicSpline;
        let (along, across) =
            shear_ratio(1.3, kernel, ViscousOperator::ClearyIsotropic, n_par, n_perp);
        assert!(
            (along - 1.0).abs() < 1e-9 && across.abs() < 1e-9,
            "{n_par:?}: {along} ({across})"
        );
        let cleary = shear_ratio(1.3, kernel, ViscousOperator::Cleary, n_par, n_perp).0;
        assert!(
            (cleary - cleary_expected).abs() < 0.002,
            "{n_par:?}: {cleary}"
        );
    }
}

#[test]
fn the_weights_fade_where_the_support_is_cut() {
    // A 2D block: the centre has a full support, its corner particle a
    // quarter of one.
    let fluid = block::<2>(
        8,
        1.3,
        KernelKind::CubicSpline,
        ViscousOperator::ClearyIsotropic,
        4.0,
        (0.0, 0),
        |_| Vector::<2>::zeros(),
    );
    let ctx = fluid.context();
    let k = isotropic_weights(&ctx, true, &LatticeSystem::of(&fluid.config).unwrap());
    let x = &fluid.particles.position;
    let at = |p: Vector<2>| x.iter().position(|y| (y - p).norm() < 1e-9).unwrap();
    let centre = at(Vector::<2>::zeros());
    let corner = at(Vector::<2>::new(8.0, 8.0));
    let edge = at(Vector::<2>::new(0.0, 8.0));
    assert!(k[centre].iter().any(|&c| c != 0.0), "the bulk is weighted");
    assert_eq!(k[corner], [0.0; 15], "a cut support (completeness < {CUT})");
    assert_eq!(k[edge], [0.0; 15], "a free surface");
}

/// The centre's K when every particle's volume is scaled by `s` (density
/// RHO / s), and the centre's completeness -1/D sum V F r^2, computed here
/// from the neighbour list.
fn centre_weights_at_volume_scale<const D: usize>(
    fluid: &mut FluidSystem<D>,
    centre: usize,
    s: Real,
) -> ([Real; 15], Real) {
    fluid
        .particles
        .density
        .iter_mut()
        .for_each(|rho| *rho = RHO / s);
    let ctx = fluid.context();
    let k = isotropic_weights(&ctx, true, &LatticeSystem::of(&fluid.config).unwrap());
    let pairs = ctx.neighbours.of(centre);
    let mut completeness = 0.0;
    for j in 0..pairs.len() {
        let b = pairs.index[j] as usize;
        let volume = ctx.particles.mass[b] / ctx.particles.density[b];
        completeness -= volume * pairs.grad_factor[j] * ctx.r_ab(centre, b).norm_squared();
    }
    (k[centre], completeness / D as Real)
}

/// Between `CUT` and `FULL` the weights fade linearly in the completeness.
/// Scaling every volume by s scales the moments, the matrix and the
/// completeness by s, so the unfaded K is A - B / s (M K = s m - t with
/// each particle's own matrix M, in 2D and 3D):
/// two scales with full weight give A and B, and every faded scale must be
/// fade(completeness) (A - B / s). A step, a ramp in another variable or
/// one of another shape would miss by the fade's error.
fn fade_is_linear_in_the_completeness<const D: usize>(half: i32) {
    let mut fluid = block::<D>(
        half,
        1.3,
        KernelKind::CubicSpline,
        ViscousOperator::ClearyIsotropic,
        (D + 2) as Real,
        (0.0, 0),
        |_| Vector::<D>::zeros(),
    );
    let centre = centre_of(&fluid);
    let (_, c1) = centre_weights_at_volume_scale(&mut fluid, centre, 1.0);
    // Two scales above FULL: K = A - B / s there.
    let (s1, s2) = (1.0 / c1, 0.97 / c1);
    let (k1, _) = centre_weights_at_volume_scale(&mut fluid, centre, s1);
    let (k2, _) = centre_weights_at_volume_scale(&mut fluid, centre, s2);
    let mut b = [0.0; 15];
    let mut a = [0.0; 15];
    for i in 0..15 {
        b[i] = (k1[i] - k2[i]) / (1.0 / s2 - 1.0 / s1);
        a[i] = k1[i] + b[i] / s1;
    }
    let size = k1.iter().map(|x| x.abs()).fold(0.0, Real::max);
    assert!(size > 1e-3, "{D}D: the lattice's K is not small: {k1:?}");
    for target in [0.99, 0.94, 0.92, 0.90, 0.87, 0.86, 0.84, 0.80] {
        let s = target / c1;
        let (k, completeness) = centre_weights_at_volume_scale(&mut fluid, centre, s);
        assert!((completeness - target).abs() < 1e-12, "{completeness}");
        let fade = ((completeness - CUT) / (FULL - CUT)).clamp(0.0, 1.0);
        for i in 0..15 {
            let expected = fade * (a[i] - b[i] / s);
            assert!(
                (k[i] - expected).abs() <= 1e-9 * size,
                "{D}D, completeness {target}: K[{i}] = {} against {expected}",
                k[i]
            );
        }
    }
}

#[test]
fn the_fade_is_linear_in_the_completeness_between_cut_and_full() {
    fade_is_linear_in_the_completeness::<2>(8);
    fade_is_linear_in_the_completeness::<3>(4);
}

/// The viscous forces of a jittered cloud with walls and a body in it.
fn disordered<const D: usize>(seed: u64, jitter: Real) -> (FluidSystem<D>, Vec<Vector<D>>) {
    let mut fluid = block::<D>(
        if D == 2 { 6 } else { 3 },
        1.3,
        KernelKind::CubicSpline,
        ViscousOperator::ClearyIsotropic,
        (D + 2) as Real,
        (jitter, seed),
        |x| {
            let mut v = Vector::<D>::zeros();
            v[0] = (1.3 * x[1]).sin() + 0.2 * x[0];
            v[1] = (0.7 * x[0]).cos() - 0.1 * x[1] * x[1];
            v
        },
    );
    // A row of wall particles and a few body particles among the fluid.
    let p = &mut fluid.particles;
    for a in 0..p.len() {
        if p.position[a][1] < -(if D == 2 { 5.0 } else { 2.0 }) {
            p.kind[a] = ParticleKind::Boundary;
        } else if a % 11 == 0 {
            p.kind[a] = ParticleKind::Rigid;
        }
        if p.kind[a].is_solid() {
            p.wall_velocity[a] = p.velocity[a];
        }
    }
    fluid.prepare();
    let acc = viscous_accelerations(&fluid);
    (fluid, acc)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The weight is symmetric and even, so the pair forces are equal and
    /// opposite and along r_ab: the fluid's and the body's momentum and
    /// angular momentum change by nothing but round-off (walls are outside
    /// the sum: they take no reaction, so only fluid-fluid, fluid-body and
    /// body-fluid pairs count, and a wall's pairs are left out of both).
    #[test]
    fn pair_forces_conserve_momentum_and_angular_momentum(seed in 0u64..1000, jitter in 0.0..0.3) {
        let (fluid, acc) = disordered::<2>(seed, jitter);
        let p = &fluid.particles;
        let (mut momentum, mut torque, mut scale) = (Vector::<2>::zeros(), 0.0, 0.0);
        // Wall-fluid pairs act on the fluid only; remove them by taking the
        // fluid's force from its wall neighbours out of the total.
        let ctx = fluid.context();
        let k = isotropic_weights(&ctx, true, &LatticeSystem::of(&fluid.config).unwrap());
        for (a, acc_a) in acc.iter().enumerate() {
            if p.kind[a] == ParticleKind::Boundary {
                continue;
            }
            let mut f = acc_a * p.mass[a];
            if p.kind[a] == ParticleKind::Fluid {
                let pairs = ctx.neighbours.of(a);
                for j in 0..pairs.len() {
                    let b = pairs.index[j] as usize;
                    if p.kind[b] != ParticleKind::Boundary {
                        continue;
                    }
                    let r = ctx.r_ab(a, b);
                    let w = pair_weight(&k, a, b, false, true, &r);
                    let v = p.velocity[a] - p.velocity[b];
                    let c = fluid.config.viscous_factor * w * p.mass[b] * 2.0 * MU * v.dot(&r)
                        / (p.density[a] * p.density[b] * (r.norm_squared() + ctx.config.eta2()));
                    f -= r * (c * pairs.grad_factor[j]) * p.mass[a];
                }
            }
            momentum += f;
            let x = p.position[a];
            torque += x[0] * f[1] - x[1] * f[0];
            scale += f.norm() * (1.0 + x.norm());
        }
        prop_assert!(scale > 0.0);
        prop_assert!(momentum.norm() < 1e-12 * scale, "{momentum:?} of {scale}");
        prop_assert!(torque.abs() < 1e-12 * scale, "{torque} of {scale}");
    }

    /// Every pair weight is finite (the clamp's range guards NaN, which it
    /// would pass through) and the same from either side of the pair (3D,
    /// with walls and a body), and the disorder makes some weights other
    /// than 1.
    #[test]
    fn weights_are_finite_and_the_same_from_either_side(seed in 0u64..1000, jitter in 0.0..0.35) {
        let (fluid, _) = disordered::<3>(seed, jitter);
        let ctx = fluid.context();
        let k = isotropic_weights(&ctx, true, &LatticeSystem::of(&fluid.config).unwrap());
        let p = &fluid.particles;
        let mut weighted = 0;
        for a in 0..p.len() {
            let pairs = ctx.neighbours.of(a);
            for j in 0..pairs.len() {
                let b = pairs.index[j] as usize;
                let r = ctx.r_ab(a, b);
                let w = pair_weight(&k, a, b, p.kind[a].is_solid(), p.kind[b].is_solid(), &r);
                prop_assert!((W_MIN..=W_MAX).contains(&w), "{w}");
                if (w - 1.0).abs() > 1e-3 {
                    weighted += 1;
                }
                let w_ba = pair_weight(&k, b, a, p.kind[b].is_solid(), p.kind[a].is_solid(), &(-r));
                prop_assert_eq!(w, w_ba);
            }
        }
        prop_assert!(weighted > 0, "no pair was weighted");
    }
}

/// The operator's answer to the shear of `shear_ratio` at the interior
/// particles of jittered lattices (one per seed), over the exact value
/// (along n_par): their mean.
fn jittered_shear_ratio<const D: usize>(
    operator: ViscousOperator,
    n_par: Vector<D>,
    n_perp: Vector<D>,
    jitter: Real,
    seeds: std::ops::Range<u64>,
) -> Real {
    let h = 1.3;
    let factor = match operator {
        ViscousOperator::Cleary => {
            sph_fluid::viscosity::lattice_viscous_factor::<sph_kernels::CubicSpline, D>(h)
        }
        _ => (D + 2) as Real,
    };
    // Interior: the particle's neighbours' neighbours have full supports.
    let half = (4.0 * h).ceil() as i32 + 2;
    let inner = half as Real - 4.0 * h - 0.5;
    let exact = 2.0 * MU / RHO;
    let mut ratios = Vec::new();
    for seed in seeds {
        let fluid = block::<D>(
            half,
            h,
            KernelKind::CubicSpline,
            operator,
            factor,
            (jitter, seed),
            |x| n_par * n_perp.dot(x).powi(2),
        );
        let acc = viscous_accelerations(&fluid);
        for (x, a) in fluid.particles.position.iter().zip(&acc) {
            if x.amax() < inner {
                ratios.push(a.dot(&n_par) / exact);
            }
        }
    }
    ratios.iter().sum::<Real>() / ratios.len() as Real
}

/// Under disorder (each particle moved by up to +-0.1 dx per axis), the
/// mean answer over many particles to a quadratic shear, with each
/// particle's own eighth moments: unbiased in 2D (measured 1.001 along an
/// axis, 1.002 on the diagonal, over 16 clouds; eq 4 1.012 / 1.305) and in
/// 3D (1.004 axis, 1.003 face and body diagonals, over 8 clouds; eq 4
/// 1.009 / 1.250 / 1.172). Until 2026-12-24 the 3D operator used the
/// lattice's matrix scaled by the radial moment: 0.976 / 0.964 / ~0.97
/// over the same 8 clouds, ~3 % too inviscid in every direction (second
/// order in the disorder: 0.7 % at +-0.05 dx, 9 % at +-0.2), which this
/// test now fails. The tolerances: in 2D three standard errors of the mean
/// (sd ~0.21 over ~400 particles: 3 %, if the particles were independent;
/// neighbours share partners, so the real error is somewhat larger); in 3D
/// three standard errors of the mean over clouds (the single clouds' means
/// scatter by sd 0.024 along the axis, 0.012-0.013 on the diagonals: 2.5 %
/// over 8). The per-particle scatter (sd 0.16-0.22) is disorder's own and
/// about eq 4's.
#[test]
fn under_disorder_the_mean_shear_answer_keeps_most_of_the_correction() {
    let s2 = Real::sqrt(0.5);
    for (n_par, n_perp, cleary_min) in [
        (Vector::<2>::new(1.0, 0.0), Vector::<2>::new(0.0, 1.0), 0.98),
        (Vector::<2>::new(s2, s2), Vector::<2>::new(-s2, s2), 1.25),
    ] {
        mean_answer_under_disorder::<2>(n_par, n_perp, 0..16, 0.03, cleary_min);
    }
    for ((n_par, n_perp), cleary_min) in cubic_directions().into_iter().zip([0.98, 1.2, 1.12]) {
        mean_answer_under_disorder::<3>(n_par, n_perp, 0..8, 0.025, cleary_min);
    }
}

/// At +-0.1 dx of disorder over `seeds`' clouds: the isotropic operator's
/// mean within `tolerance` of exact, eq 4's above `cleary_min`.
fn mean_answer_under_disorder<const D: usize>(
    n_par: Vector<D>,
    n_perp: Vector<D>,
    seeds: std::ops::Range<u64>,
    tolerance: Real,
    cleary_min: Real,
) {
    let jitter = 0.1;
    let iso = jittered_shear_ratio::<D>(
        ViscousOperator::ClearyIsotropic,
        n_par,
        n_perp,
        jitter,
        seeds.clone(),
    );
    assert!((iso - 1.0).abs() < tolerance, "{D}D {n_par:?}: {iso}");
    let cleary = jittered_shear_ratio::<D>(ViscousOperator::Cleary, n_par, n_perp, jitter, seeds);
    assert!(cleary > cleary_min, "{D}D {n_par:?}: eq 4 {cleary}");
}
