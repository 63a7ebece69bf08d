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
    let eos = TaitEos5::new(&cfg.materials[0]);
    let mut p = Particles::<2>::default();
    let lo = Vector::<2>::zeros();
    add_fluid_block(
        &mut p,
        &lo,
        &Vector::<2>::new(w, h),
        dx,
        0,
        &eos,
        Vector::<2>::zeros(),
        Some((g, h)),
    );
    add_tank(
        &mut p,
        &lo,
        &Vector::<2>::new(w, 0.35),
        dx,
        3,
        [false, false],
        Some(1),
        0,
        1000.0,
    );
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
