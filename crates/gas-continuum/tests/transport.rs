//! The gas transport on small baths (debug-fast sizes): conservation,
//! bounds, the uniform rise through a flat surface, the hydrostatic slip.

// The checks walk several per-particle arrays by index.
#![allow(clippy::needless_range_loop)]

use gas_continuum::ideal_gas::{molar_volume, moles_for_fraction};
use gas_continuum::transport::lattice_flux_factor;
use gas_continuum::{ConstantSlip, GasTransport, LinearDrag};
use proptest::prelude::*;
use sph_fluid::setup::{add_fluid_block, add_tank};
use sph_fluid::*;
use sph_kernels::{CubicSpline, Domain, KernelKind};

fn slag() -> Material {
    Material {
        name: "slag".into(),
        density: 2800.0,
        viscosity: 0.1,
        sound_speed: 20.0,
        gamma: 7.0,
        background_pressure: 0.0,
        cavitation_pressure: None,
    }
}

const DX: Real = 0.01;

/// A 2D bath `w` x `depth` in a tank (closed lid when `closed`), hydrostatic, at rest.
fn bath(w: Real, depth: Real, closed: bool) -> FluidSystem<2> {
    let g = Vector::<2>::new(0.0, -9.81);
    let mat = slag();
    let eos = TaitEos5::new(&mat);
    let mut p = Particles::<2>::default();
    let lo = Vector::<2>::zeros();
    let hi = Vector::<2>::new(w, depth);
    add_fluid_block(
        &mut p,
        &lo,
        &hi,
        DX,
        0,
        &eos,
        Vector::<2>::zeros(),
        Some((g, depth)),
    );
    let open = (!closed).then_some(1);
    // Walls rise above the bath (as in a real tank): gas must not vent
    // sideways over a wall top level with the surface.
    let top = if closed {
        hi
    } else {
        Vector::<2>::new(w, depth + 0.05)
    };
    add_tank(
        &mut p,
        &lo,
        &top,
        DX,
        3,
        [false, false],
        open,
        0,
        mat.density,
    );
    let domain = Domain::<2>::new(
        Vector::<2>::new(-0.1, -0.1),
        Vector::<2>::new(w + 0.1, depth + 0.2),
        [false, false],
    )
    .unwrap();
    let config = FluidConfig {
        kernel: KernelKind::CubicSpline,
        spacing: DX,
        smoothing_length: 1.3 * DX,
        domain,
        gravity: g,
        materials: vec![mat],
        limits: TimeStepLimits::default(),
        density_diffusion: DensityDiffusion::default(),
        wall_condition: WallCondition::NoSlip,
        viscous_factor: 4.6,
        resort_interval: 0,
        max_density_deviation: 0.2,
        shifting: None,
        hydrostatic_split: None,
        flow: true,
        viscous_operator: Default::default(),
    };
    let mut fluid = FluidSystem::new(config.clone(), p).unwrap();
    let forces = FluidSystem::standard_forces(&config);
    fluid.initialise(&forces).unwrap();
    fluid
}

fn transport(
    fluid: &FluidSystem<2>,
    closure: Box<dyn gas_continuum::DragClosure<2>>,
) -> GasTransport<2> {
    let c = &fluid.config;
    GasTransport::new(
        closure,
        &c.materials,
        c.kernel,
        c.spacing,
        c.smoothing_length,
    )
}

#[test]
fn lattice_flux_factor_tends_to_one() {
    let k13 = lattice_flux_factor::<CubicSpline, 2>(1.3);
    let k3 = lattice_flux_factor::<CubicSpline, 2>(3.0);
    assert!((k3 - 1.0).abs() < 2e-3, "{k3}");
    assert!((k13 - 1.0).abs() < 0.05, "{k13}");
    let k3d = lattice_flux_factor::<CubicSpline, 3>(2.0);
    assert!((k3d - 1.0).abs() < 1e-2, "{k3d}");
}

#[test]
fn hydrostatic_slip_rises_at_the_drag_balance_speed() {
    // eq 11 with H = rho g / (0.5 m/s): gas put in one deep particle moves
    // its centroid up by u dt in one step (kappa makes the pair sum exact
    // on the lattice) and not sideways.
    let fluid = bath(0.3, 0.2, false);
    let ctx = fluid.context();
    let mut t = transport(
        &fluid,
        Box::new(LinearDrag::for_rise_speed(2800.0, 9.81, 0.5)),
    );
    // The SPH gradient of the hydrostatic bath (first-order consistent).
    t.sph_pressure_gradient = true;
    let p = &fluid.particles;
    let centre = Vector::<2>::new(0.155, 0.095);
    let a0 = (0..p.len())
        .filter(|&a| p.kind[a] == ParticleKind::Fluid)
        .min_by(|&a, &b| {
            let da = (p.position[a] - centre).norm();
            let db = (p.position[b] - centre).norm();
            da.total_cmp(&db)
        })
        .unwrap();
    let mut n = vec![0.0; p.len()];
    n[a0] = 1e-3;
    let dt = 1e-3;
    t.integrate(&ctx, &mut n, dt);
    let mut c = Vector::<2>::zeros();
    for a in 0..p.len() {
        c += (p.position[a] - p.position[a0]) * n[a];
    }
    let rise = c / 1e-3;
    assert!(rise[0].abs() < 1e-9, "sideways {:?}", rise);
    // The hydrostatic lattice is compressed by rho g z / (rho c^2) ~ 0.3 %.
    assert!(
        (rise[1] / (0.5 * dt) - 1.0).abs() < 0.01,
        "rise {:e}",
        rise[1]
    );
}

#[test]
fn uniform_gas_is_steady_inside_and_vents_at_eps_u_a() {
    let fluid = bath(0.3, 0.1, false);
    let ctx = fluid.context();
    let mut t = transport(&fluid, Box::new(ConstantSlip { speed: 1.0 }));
    t.temperature = 1773.0;
    let p = &fluid.particles;
    let eps0 = 0.05;
    let n: Vec<Real> = (0..p.len())
        .map(|a| {
            if p.kind[a] != ParticleKind::Fluid {
                return 0.0;
            }
            let vl = p.mass[a] / 2800.0;
            // The same eps in every particle at its own pressure.
            moles_for_fraction(eps0, vl, molar_volume(1773.0, 101_325.0 + p.pressure[a]))
        })
        .collect();
    let mut after = n.clone();
    let dt = 1e-4;
    t.integrate(&ctx, &mut after, dt);
    // The particles were not swollen (their mixture volume is their liquid
    // volume), so the gas per mixture volume is eps0 / (1 - eps0); it vents
    // at that times u A per metre of width, in moles at the surface's
    // pressure. The two wall-side columns carry less flux (no pairs into
    // the walls): -1.7 % in this 30-column tank.
    let surface_molar = molar_volume(1773.0, 101_325.0);
    let expected = eps0 / (1.0 - eps0) * 1.0 * 0.3 / surface_molar * dt;
    let err = (t.ledger.vented / expected - 1.0).abs();
    assert!(
        err < 0.025,
        "vented {:e} expected {:e} ({err})",
        t.ledger.vented,
        expected
    );
    // Deep particles are unchanged to the depth-driven gradient of moles
    // (hydrostatic pressure compresses the gas below): bounded by u dt / H grad.
    let total0: Real = n.iter().sum();
    let total1: Real = after.iter().sum();
    assert!(((total0 - total1) - t.ledger.vented).abs() < 1e-12 * total0);
}

fn pseudo(a: usize, salt: Real) -> Real {
    ((a as Real * 12.9898 + salt).sin() * 43758.5453)
        .fract()
        .abs()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// Closed box, no source, no vent: total gas is unchanged to round-off
    /// whatever the gas distribution and the bath's velocities; no particle
    /// goes negative or past eps_max.
    #[test]
    fn closed_box_conserves_and_bounds(salt in 0.0..100.0f64, speed in 0.01..5.0f64, dt in 1e-5..5e-3f64) {
        let mut fluid = bath(0.12, 0.08, true);
        for a in 0..fluid.particles.len() {
            if fluid.particles.kind[a] == ParticleKind::Fluid {
                fluid.particles.velocity[a] = Vector::<2>::new(pseudo(a, salt) - 0.5, pseudo(a, 2.0 * salt) - 0.5);
            }
        }
        let ctx = fluid.context();
        let mut t = transport(&fluid, Box::new(LinearDrag::for_rise_speed(2800.0, 9.81, speed)));
        t.vent = false;
        t.max_fraction = 0.3;
        let p = &fluid.particles;
        let mut n: Vec<Real> = (0..p.len())
            .map(|a| if p.kind[a] == ParticleKind::Fluid {
                moles_for_fraction(0.29 * pseudo(a, 3.0 * salt), p.mass[a] / 2800.0, molar_volume(1773.0, 101_325.0 + p.pressure[a]))
            } else { 0.0 })
            .collect();
        let before: Real = n.iter().sum();
        t.integrate(&ctx, &mut n, dt);
        let after: Real = n.iter().sum();
        prop_assert!((after - before).abs() <= 1e-13 * before, "{before:e} -> {after:e}");
        // (fractions() clamps at eps_max: check the moles against the capacity.)
        let cap = |a: usize| moles_for_fraction(0.3, p.mass[a] / 2800.0, molar_volume(1773.0, 101_325.0 + p.pressure[a]));
        for a in 0..p.len() {
            prop_assert!(n[a] >= 0.0);
            prop_assert!(n[a] <= cap(a) * (1.0 + 1e-9), "over capacity at {a}: {} > {}", n[a], cap(a));
        }
    }

    /// A source into a nearly full particle spills to its neighbours:
    /// nothing is lost and no particle ends over eps_max.
    #[test]
    fn sources_spill_without_loss(salt in 0.0..100.0f64, amount in 0.0..50.0f64) {
        let fluid = bath(0.12, 0.08, true);
        let ctx = fluid.context();
        let mut t = transport(&fluid, Box::new(ConstantSlip { speed: 1.0 }));
        t.max_fraction = 0.25;
        let p = &fluid.particles;
        let cap = |a: usize| moles_for_fraction(0.25, p.mass[a] / 2800.0, molar_volume(1773.0, 101_325.0 + p.pressure[a]));
        let mut n: Vec<Real> = (0..p.len())
            .map(|a| if p.kind[a] == ParticleKind::Fluid { 0.5 * cap(a) * pseudo(a, salt) } else { 0.0 })
            .collect();
        let target = (0..p.len()).find(|&a| p.kind[a] == ParticleKind::Fluid && (p.position[a] - Vector::<2>::new(0.065, 0.045)).norm() < 0.6 * DX).unwrap();
        let mut rate = vec![0.0; p.len()];
        rate[target] = amount * cap(target);
        let before: Real = n.iter().sum();
        t.accept_sources(&ctx, &mut n, &rate, 1.0);
        let after: Real = n.iter().sum();
        prop_assert!((after - before - rate[target]).abs() <= 1e-12 * after.max(1e-30));
        prop_assert!((t.ledger.generated - rate[target]).abs() <= 1e-15 * rate[target].max(1e-30));
        // A single spill pass reaches one kernel support; a huge source can
        // stay partly held in its particle, but nowhere else is over.
        for a in 0..p.len() {
            if a != target && p.kind[a] == ParticleKind::Fluid {
                prop_assert!(n[a] <= cap(a) * (1.0 + 1e-9), "over capacity at {a}");
            }
        }
    }
}

/// The gas's diagnostics go through the scheme's reduction: combined in
/// reversed order (another rank layout) they agree to round-off, over more
/// than one partial sum; over two ranks of the same particles the totals
/// double and the ledger still closes.
#[test]
fn gas_totals_go_through_the_reduction() {
    let mut fluid = bath(0.7, 0.7, false);
    let fluid_count = (0..fluid.particles.len())
        .filter(|&a| fluid.particles.kind[a] == ParticleKind::Fluid)
        .count();
    assert!(
        fluid_count > reduction::CHUNK,
        "{fluid_count} in one partial"
    );
    let mut t = transport(&fluid, Box::new(ConstantSlip { speed: 0.1 }));
    t.temperature = 1773.0;
    let p = &fluid.particles;
    // Uneven moles, so that the order of the partials matters to round-off.
    let n: Vec<Real> = (0..p.len())
        .map(|a| {
            if p.is_fluid(a) {
                1e-6 * (1.0 + pseudo(a, 0.3))
            } else {
                0.0
            }
        })
        .collect();
    t.ledger.initial = GasTransport::in_bath(p, &n);
    fluid.particles.set_scalar(GAS_MOLES_FIELD, n.clone());
    let in_order = t.diagnostics(&fluid.context());
    fluid.set_reduction(std::sync::Arc::new(ReversedOrder));
    let reversed = t.diagnostics(&fluid.context());
    fluid.set_reduction(std::sync::Arc::new(TwoIdenticalRanks));
    let doubled = t.diagnostics(&fluid.context());
    let direct: Real = n.iter().sum();
    let get = |d: &[(String, Real)], key: &str| d.iter().find(|(k, _)| k == key).unwrap().1;
    for ((name, a), (_, b)) in in_order.iter().zip(&reversed) {
        assert!(
            (a - b).abs() <= 1e-13 * a.abs().max(1e-300),
            "{name}: {a} vs {b}"
        );
    }
    let bath = get(&in_order, "gas_in_bath [mol]");
    assert!((bath / direct - 1.0).abs() < 1e-13, "{bath} vs {direct}");
    for key in ["gas_in_bath [mol]", "gas_volume [m^3]"] {
        let (one, two) = (get(&in_order, key), get(&doubled, key));
        assert!(
            one > 0.0 && (two / one - 2.0).abs() < 1e-13,
            "{key}: {one} then {two}"
        );
    }
    // The ledger's flows are reduced with the stock, so it closes on any
    // number of ranks.
    for d in [&in_order, &reversed, &doubled] {
        let error = get(d, "gas_ledger_error [mol]");
        assert!(error.abs() < 1e-13 * bath, "ledger error {error} of {bath}");
    }
}
