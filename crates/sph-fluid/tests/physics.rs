//! Small end-to-end checks of the fluid core (debug-fast sizes).

use sph_fluid::setup::{add_fluid_block, add_tank};
use sph_fluid::*;
use sph_kernels::{Domain, KernelKind};

fn water(c0: Real, mu: Real) -> Material {
    Material {
        name: "water".into(),
        density: 1000.0,
        viscosity: mu,
        sound_speed: c0,
        gamma: 7.0,
        background_pressure: 0.0,
        cavitation_pressure: None,
    }
}

fn config<const D: usize>(
    domain: Domain<D>,
    dx: Real,
    g: Vector<D>,
    mat: Material,
) -> FluidConfig<D> {
    FluidConfig {
        kernel: KernelKind::CubicSpline,
        spacing: dx,
        smoothing_length: 1.3 * dx,
        domain,
        gravity: g,
        materials: vec![mat],
        limits: TimeStepLimits::default(),
        density_diffusion: DensityDiffusion::default(),
        wall_condition: WallCondition::NoSlip,
        viscous_factor: (D + 2) as Real,
        resort_interval: 10,
        max_density_deviation: 0.2,
        shifting: None,
        hydrostatic_split: None,
        flow: true,
        viscous_operator: Default::default(),
    }
}

#[test]
fn periodic_box_conserves_momentum_to_round_off() {
    let dx = 0.05;
    let domain =
        Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, true]).unwrap();
    let cfg = config(domain, dx, Vector::<2>::zeros(), water(10.0, 1.0));
    let eos = TaitEos5::new(&cfg.materials[0]);
    let mut p = Particles::<2>::default();
    add_fluid_block(
        &mut p,
        &Vector::<2>::zeros(),
        &Vector::<2>::repeat(1.0),
        dx,
        0,
        &eos,
        Vector::<2>::zeros(),
        None,
    );
    // Deterministic pseudo-random velocities and densities.
    for a in 0..p.len() {
        let s = (a as Real * 12.9898).sin() * 43758.5453;
        let t = (a as Real * 78.233).sin() * 12345.678;
        p.velocity[a] = Vector::<2>::new(s.fract(), t.fract());
        p.density[a] = 1000.0 * (1.0 + 0.005 * (s * 3.0).fract());
    }
    let fluid = FluidSystem::new(cfg.clone(), p).unwrap();
    let mut scheme = Scheme::new(fluid, FluidSystem::standard_forces(&cfg));
    scheme.initialise().unwrap();
    let p0 = scheme.fluid.diagnostics().momentum;
    let scale: Real = scheme
        .fluid
        .particles
        .mass
        .iter()
        .zip(&scheme.fluid.particles.velocity)
        .map(|(m, v)| m * v.norm())
        .sum();
    for _ in 0..50 {
        scheme.step().unwrap();
    }
    let p1 = scheme.fluid.diagnostics().momentum;
    assert!(
        (p1 - p0).norm() < 1e-13 * scale,
        "momentum drift {:e} of scale {scale:e}",
        (p1 - p0).norm()
    );
}

#[test]
fn hydrostatic_tank_stays_put() {
    let dx = 0.02;
    let (w, h): (Real, Real) = (0.2, 0.2);
    let g = Vector::<2>::new(0.0, -9.81);
    let c0 = 10.0 * (2.0 * 9.81 * h).sqrt();
    let domain = Domain::<2>::new(
        Vector::<2>::new(-0.1, -0.1),
        Vector::<2>::new(w + 0.1, 0.4),
        [false, false],
    )
    .unwrap();
    let cfg = config(domain, dx, g, water(c0, 1e-2));
    let p = still_tank(&cfg, g, 0.35);
    let fluid = FluidSystem::new(cfg.clone(), p).unwrap();
    let mut scheme = Scheme::new(fluid, FluidSystem::standard_forces(&cfg));
    scheme.initialise().unwrap();
    scheme.run_until(0.3).unwrap();
    let fluid = &scheme.fluid;
    let p = &fluid.particles;
    let mut bottom = vec![];
    for a in 0..p.len() {
        if p.kind[a] == ParticleKind::Fluid {
            assert!(
                p.position[a][1] > 0.0,
                "fluid particle {} crossed the floor",
                p.id[a]
            );
            if p.position[a][1] < dx {
                bottom.push(p.pressure[a]);
            }
        }
    }
    let mean = bottom.iter().sum::<Real>() / bottom.len() as Real;
    let expect = 1000.0 * 9.81 * (h - 0.5 * dx);
    assert!(
        (mean / expect - 1.0).abs() < 0.05,
        "bottom-row pressure {mean} vs {expect}"
    );
    assert!(fluid.diagnostics().max_speed < 0.05 * (9.81 * h).sqrt());
}

/// The reduction seam (`reduction.rs`): a run whose global sums combine
/// their partials in reversed order (what another rank layout does) takes
/// exactly the same steps (minima and maxima do not depend on the order)
/// and reports the same totals to round-off.
#[test]
fn reversed_reduction_changes_totals_only_in_round_off() {
    let dx = 0.01;
    let (w, h) = (0.7, 0.7); // 4,900 fluid particles: two partial sums
    let lo = Vector::<2>::repeat(-0.05);
    let hi = Vector::<2>::new(1.5, 1.0);
    let domain = Domain::<2>::new(lo, hi, [false, false]).unwrap();
    let g = Vector::<2>::new(0.0, -9.81);
    let cfg = config(domain, dx, g, water(40.0, 1e-3));
    let make = |r: std::sync::Arc<dyn Reduction>| {
        let eos = TaitEos5::new(&cfg.materials[0]);
        let mut p = Particles::<2>::default();
        let corner = Vector::<2>::new(w, h);
        add_fluid_block(
            &mut p,
            &Vector::<2>::zeros(),
            &corner,
            dx,
            0,
            &eos,
            Vector::<2>::zeros(),
            Some((g, h)),
        );
        let tank_hi = Vector::<2>::new(1.4, 0.9);
        add_tank(
            &mut p,
            &Vector::<2>::zeros(),
            &tank_hi,
            dx,
            3,
            [false; 2],
            Some(1),
            0,
            1000.0,
        );
        let fluid = FluidSystem::new(cfg.clone(), p).unwrap();
        let mut s = Scheme::new(fluid, FluidSystem::standard_forces(&cfg)).with_reduction(r);
        s.initialise().unwrap();
        for _ in 0..30 {
            s.step().unwrap();
        }
        s
    };
    let a = make(std::sync::Arc::new(SingleProcess));
    let b = make(std::sync::Arc::new(ReversedOrder));
    assert_eq!(a.fluid.step, b.fluid.step);
    assert_eq!(a.fluid.time.to_bits(), b.fluid.time.to_bits());
    assert!(a.fluid.particles.position == b.fluid.particles.position);
    let (da, db) = (a.fluid.diagnostics(), b.fluid.diagnostics());
    assert!(
        da.fluid_particles > reduction::CHUNK,
        "needs several partial sums"
    );
    assert_eq!(da.fluid_particles, db.fluid_particles);
    for (x, y) in [
        (da.kinetic_energy, db.kinetic_energy),
        (da.mass, db.mass),
        (da.momentum.norm(), db.momentum.norm()),
    ] {
        assert!((x - y).abs() <= 1e-12 * x.abs(), "{x} vs {y}");
    }
    assert_eq!(da.max_speed, db.max_speed);
    // And the totals do go through the seam: a reduction that doubles every
    // sum (two identical ranks) doubles the reported mass.
    let mut c = a;
    c.fluid
        .set_reduction(std::sync::Arc::new(TwoIdenticalRanks));
    let dc = c.fluid.diagnostics();
    assert_eq!(dc.mass, 2.0 * da.mass);
    assert_eq!(dc.fluid_particles, 2 * da.fluid_particles);
}

/// The one rule of which particles a force acts on (`seams::role`), and
/// what the standard forces declare.
#[test]
fn forces_declare_what_they_act_on() {
    use ParticleKind::*;
    assert_eq!(role(ActsOn::Fluid, Fluid), Some(Role::Fluid));
    assert_eq!(role(ActsOn::Fluid, Rigid), None);
    assert_eq!(role(ActsOn::FluidAndBodies, Rigid), Some(Role::Body));
    assert_eq!(role(ActsOn::FluidAndBodies, Boundary), None);
    let f = |force: &dyn ForceContributor<2>| force.acts_on();
    assert_eq!(f(&PressureGradientEq4), ActsOn::FluidAndBodies);
    assert_eq!(
        f(&Gravity {
            g: Vector::<2>::zeros()
        }),
        ActsOn::Fluid
    );
    let cleary = |walls_no_slip| ClearyViscosityEq4 {
        factor: 4.0,
        walls_no_slip,
    };
    assert_eq!(f(&cleary(true)), ActsOn::FluidAndBodies);
    assert_eq!(f(&cleary(false)), ActsOn::Fluid);
}

/// The neighbour loop of `standard_forces` (continuity, pressure and the
/// viscous term in one walk of the list) gives the same bits as the three
/// terms run one after the other, for fluid, wall and rigid-body particles,
/// with the hydrostatic split and a gas fraction on: each term keeps its own
/// sums and writes in the same order.
#[test]
fn fused_neighbour_loop_matches_its_terms_bit_for_bit() {
    for operator in [
        ViscousOperator::Cleary,
        ViscousOperator::Morris,
        ViscousOperator::ClearyIsotropic,
    ] {
        let (mut cfg, g) = still_tank_config(1e-2);
        cfg.viscous_operator = operator;
        cfg.hydrostatic_split = Some(HydrostaticSplit::default());
        let mut p = still_tank(&cfg, g, 0.3);
        let mut eps = vec![0.0; p.len()];
        for (a, eps_a) in eps.iter_mut().enumerate() {
            let s = (a as Real * 12.9898).sin() * 43758.5453;
            if p.kind[a] == ParticleKind::Fluid {
                p.velocity[a] = Vector::<2>::new(s.fract(), (3.0 * s).fract()) * 0.1;
                p.density[a] *= 1.0 + 0.002 * (7.0 * s).fract();
                *eps_a = 0.05 * (5.0 * s).fract().abs();
                // A few fluid particles become a body's.
                if a % 17 == 0 {
                    p.kind[a] = ParticleKind::Rigid;
                    p.wall_velocity[a] = Vector::<2>::new(0.01, -0.02);
                }
            }
        }
        p.set_scalar(GAS_FRACTION_FIELD, eps);
        let mut fluid = FluidSystem::new(cfg.clone(), p).unwrap();
        fluid.update_pressure();
        fluid.prepare();
        let ctx = fluid.context();
        let n = ctx.particles.len();
        let forces = FluidSystem::standard_forces(&cfg);
        assert!(forces[0].writes_density_rate());
        assert_eq!(forces[0].members(), ["continuity", "pressure", "viscosity"]);
        let (mut acc, mut drho) = (vec![Vector::<2>::zeros(); n], vec![0.0; n]);
        forces[0].add_rates(&ctx, &mut acc, &mut drho);
        // The accelerations alone (the density rate computed and dropped).
        let mut acc_only = vec![Vector::<2>::zeros(); n];
        forces[0].add_accelerations(&ctx, &mut acc_only);
        assert_eq!(acc_only, acc);

        let (mut acc1, mut drho1) = (vec![Vector::<2>::zeros(); n], vec![0.0; n]);
        ContinuityEq3 {
            diffusion: cfg.density_diffusion,
        }
        .density_rate(&ctx, &mut drho1);
        PressureGradientEq4.add_accelerations(&ctx, &mut acc1);
        let walls_no_slip = true;
        match operator {
            ViscousOperator::Cleary => ClearyViscosityEq4 {
                factor: cfg.viscous_factor,
                walls_no_slip,
            }
            .add_accelerations(&ctx, &mut acc1),
            ViscousOperator::Morris => MorrisViscosity {
                factor: cfg.viscous_factor,
                walls_no_slip,
            }
            .add_accelerations(&ctx, &mut acc1),
            ViscousOperator::ClearyIsotropic => {
                IsotropicClearyViscosity::new(&cfg, cfg.viscous_factor, walls_no_slip)
                    .add_accelerations(&ctx, &mut acc1)
            }
        }
        assert!(ctx.hydrostatic.is_some(), "the split is on");
        let moving = acc.iter().filter(|x| x.norm() > 0.0).count();
        assert!(moving > n / 3, "{moving} of {n} particles accelerated");
        for a in 0..n {
            assert_eq!(
                acc[a], acc1[a],
                "acceleration of {a} ({:?})",
                ctx.particles.kind[a]
            );
            assert_eq!(drho[a], drho1[a], "density rate of {a}");
        }
    }
}

/// Pairs of two wall particles leave the list when no model reads them and
/// come back when one asks, with the flow off too (where only
/// `ensure_neighbours` keeps the list).
#[test]
fn wall_wall_pairs_come_back_when_a_model_asks() {
    let (mut cfg, g) = still_tank_config(1e-3);
    cfg.flow = false;
    cfg.limits.dt_max = 1e-4;
    let p = still_tank(&cfg, g, 0.3);
    let mut fluid = FluidSystem::new(cfg.clone(), p).unwrap();
    let wall_pairs = |f: &FluidSystem<2>| {
        let p = &f.particles;
        (0..p.len())
            .filter(|&a| p.kind[a] == ParticleKind::Boundary)
            .map(|a| {
                let pairs = f.neighbours().of(a);
                (0..pairs.len())
                    .filter(|&k| p.kind[pairs.index[k] as usize] == ParticleKind::Boundary)
                    .count()
            })
            .sum::<usize>()
    };
    fluid.set_wall_wall_pairs(false);
    fluid
        .initialise(&FluidSystem::standard_forces(&cfg))
        .unwrap();
    assert_eq!(wall_pairs(&fluid), 0);
    let fluid_pairs = fluid.neighbours().pairs();
    fluid.set_wall_wall_pairs(true);
    fluid.ensure_neighbours();
    assert!(wall_pairs(&fluid) > 0);
    assert!(fluid.neighbours().pairs() > fluid_pairs);
}

/// A fluid particle that the drift carries into the floor is put back onto
/// the floor's face with its velocity into it removed and the tangential
/// one kept; without the guard it would end inside the wall.
#[test]
fn the_wall_guard_keeps_fluid_out_of_the_floor() {
    let (cfg, g) = still_tank_config(1e-3);
    let floor = WallBoxes {
        boxes: vec![(Vector::<2>::new(-1.0, -1.0), Vector::<2>::new(1.2, 0.0))],
    };
    let drift = |guard: bool| {
        let mut fluid = FluidSystem::new(cfg.clone(), still_tank(&cfg, g, 0.3)).unwrap();
        if guard {
            fluid.set_solid_walls(floor.clone());
        }
        fluid
            .initialise(&FluidSystem::standard_forces(&cfg))
            .unwrap();
        let p = &mut fluid.particles;
        let a = (0..p.len())
            .find(|&a| p.kind[a] == ParticleKind::Fluid)
            .unwrap();
        p.position[a] = Vector::<2>::new(0.1, 0.001);
        p.velocity[a] = Vector::<2>::new(0.2, -20.0);
        fluid.dt = 1e-4;
        fluid.kick_drift();
        (
            fluid.particles.position[a],
            fluid.particles.velocity[a],
            fluid.wall_guard_moves(),
            fluid.wall_guard_depth(),
        )
    };
    let (entered, _, moves, depth) = drift(false);
    assert!(
        entered[1] < -5e-4,
        "the control run does enter the wall: y = {}",
        entered[1]
    );
    assert_eq!((moves, depth), (0, 0.0));
    let (x, v, moves, depth) = drift(true);
    assert_eq!(x[1], 0.0);
    assert_eq!(v[1], 0.0);
    assert!((v[0] - 0.2).abs() < 0.01, "tangential speed kept: {}", v[0]);
    assert_eq!(moves, 1);
    // Put back from as deep as the control run went.
    assert!((depth + entered[1]).abs() < 1e-12, "{depth} {}", entered[1]);
}

/// Water of `viscosity` (Pa s) at dx = 0.02 m under gravity in a domain
/// around `still_tank`'s tank, and the gravity.
fn still_tank_config(viscosity: Real) -> (FluidConfig<2>, Vector<2>) {
    let g = Vector::<2>::new(0.0, -9.81);
    let domain = Domain::<2>::new(
        Vector::<2>::new(-0.1, -0.1),
        Vector::<2>::new(0.3, 0.4),
        [false, false],
    )
    .unwrap();
    (config(domain, 0.02, g, water(20.0, viscosity)), g)
}

/// A 0.2 m square bath at its hydrostatic density in an open 3-layer tank
/// `height` m high, at `cfg`'s spacing.
fn still_tank(cfg: &FluidConfig<2>, g: Vector<2>, height: Real) -> Particles<2> {
    let dx = cfg.spacing;
    let eos = TaitEos5::new(&cfg.materials[0]);
    let mut p = Particles::<2>::default();
    let lo = Vector::<2>::zeros();
    add_fluid_block(
        &mut p,
        &lo,
        &Vector::<2>::new(0.2, 0.2),
        dx,
        0,
        &eos,
        Vector::<2>::zeros(),
        Some((g, 0.2)),
    );
    add_tank(
        &mut p,
        &lo,
        &Vector::<2>::new(0.2, height),
        dx,
        3,
        [false, false],
        Some(1),
        0,
        1000.0,
    );
    p
}

/// A transport that only waits: `Scheme::model_seconds` must book its time
/// to it and not to the fluid.
struct Waits(std::time::Duration);

impl ScalarTransport<2> for Waits {
    fn field(&self) -> FieldId {
        fields::ENTHALPY
    }
    fn rate(&self, _ctx: &StepContext<2>, _out: &mut [Real]) {
        std::thread::sleep(self.0);
    }
    fn max_stable_dt(&self, _ctx: &StepContext<2>) -> Option<Real> {
        None
    }
}

#[test]
fn each_transport_is_timed_apart_from_the_fluid() {
    let dx = 0.1;
    let domain =
        Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, true]).unwrap();
    let cfg = config(domain, dx, Vector::<2>::zeros(), water(10.0, 1.0));
    let eos = TaitEos5::new(&cfg.materials[0]);
    let mut p = Particles::<2>::default();
    let (lo, hi) = (Vector::<2>::zeros(), Vector::<2>::repeat(1.0));
    add_fluid_block(&mut p, &lo, &hi, dx, 0, &eos, Vector::<2>::zeros(), None);
    p.add_scalar(fields::ENTHALPY);
    let fluid = FluidSystem::new(cfg.clone(), p).unwrap();
    let mut scheme = Scheme::new(fluid, FluidSystem::standard_forces(&cfg));
    let wait = std::time::Duration::from_millis(5);
    scheme.transports.push(Box::new(Waits(wait)));
    scheme.initialise().unwrap();
    let started = std::time::Instant::now();
    for _ in 0..4 {
        scheme.step().unwrap();
    }
    let whole = started.elapsed().as_secs_f64();
    let times = scheme.model_seconds();
    assert_eq!(times.len(), 1, "{times:?}");
    assert_eq!(times[0].0, "transport: enthalpy");
    // At least the four waits, and not more than the steps took.
    assert!(times[0].1 >= 4.0 * wait.as_secs_f64(), "{times:?}");
    assert!(times[0].1 <= whole, "{times:?} of {whole} s");
}
