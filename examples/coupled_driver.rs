//! A reacting pellet in a hot bath, composed in code from the physics
//! crates alone: `sph-fluid` (the bath, heat and the scheme),
//! `rigid-pellets` (the pellet, its contacts and its surface reaction) and
//! `gas-continuum` (the CO it makes, carried by the bath and vented at the
//! surface). No scene file, no CLI, no `pyro-driver`.
//!
//! A cold (298 K) carbon-bearing disc sits in a 1773 K slag bath; it heats,
//! reacts (FeO + C -> Fe + CO, with the illustrative rate of the paper
//! scenes) and its gas rises. The program prints the pellet's temperature,
//! its reacted fraction and the gas ledger, and exits non-zero if the
//! ledger does not close (generated = in the bath + vented) or the pellet
//! did not heat.
//!
//! Run: `cargo run --release -p pyro-examples --bin coupled_driver`

use gas_continuum::{GasConfig, GasTransport};
use rigid_pellets::{
    PelletPhase, PelletSpec, RateLaw, Reaction, ShapeSpec, insert_pellets, place_pellet,
};
use sph_fluid::heat::{HeatConfig, TEMPERATURE, ThermalMaterial};
use sph_fluid::setup::{add_fluid_block, add_tank};
use sph_fluid::{
    DensityDiffusion, FluidConfig, FluidSystem, Material, ParticleKind, Particles, Real, Scheme,
    TaitEos5, TimeStepLimits, Vector, WallCondition,
};
use sph_kernels::{CubicSpline, Domain, KernelKind};

const DX: Real = 0.004; // m
const RATIO: Real = 2.0; // h / dx
const BATH_T: Real = 1773.0; // K
const PELLET_T: Real = 298.0; // K

fn material(name: &str, density: Real, viscosity: Real) -> Material {
    Material {
        name: name.into(),
        density,
        viscosity,
        sound_speed: 15.0,
        gamma: 7.0,
        background_pressure: 0.0,
        cavitation_pressure: Some(0.0),
    }
}

/// The bath (material 0) in an open steel-walled tank (material 2), with
/// room above the surface.
fn bath(materials: &[Material]) -> (Particles<2>, Domain<2>) {
    let (width, depth, height) = (0.12, 0.08, 0.12);
    let mut p = Particles::<2>::default();
    let g = Vector::<2>::new(0.0, -9.81);
    add_fluid_block(
        &mut p,
        &Vector::<2>::zeros(),
        &Vector::<2>::new(width, depth),
        DX,
        0,
        &TaitEos5::new(&materials[0]),
        Vector::<2>::zeros(),
        Some((g, depth)),
    );
    let layers = (2.0 * RATIO - 1e-9).ceil() as usize;
    let rho0 = materials[0].density;
    let (lo, hi) = (Vector::<2>::zeros(), Vector::<2>::new(width, height));
    add_tank(&mut p, &lo, &hi, DX, layers, [false; 2], Some(1), 2, rho0);
    let pad = Vector::<2>::repeat(2.0 * RATIO * DX + DX);
    let domain = Domain::new(lo - pad, hi + pad, [false; 2]).expect("a valid domain");
    (p, domain)
}

fn config(domain: Domain<2>, materials: Vec<Material>) -> FluidConfig<2> {
    FluidConfig {
        kernel: KernelKind::CubicSpline,
        spacing: DX,
        smoothing_length: RATIO * DX,
        domain,
        gravity: Vector::<2>::new(0.0, -9.81),
        materials,
        limits: TimeStepLimits {
            cfl: 0.4,
            ..TimeStepLimits::default()
        },
        density_diffusion: DensityDiffusion {
            kind: sph_fluid::DiffusionKind::Fourtakas,
            delta: 0.1,
        },
        wall_condition: WallCondition::NoSlip,
        viscous_factor: sph_fluid::viscosity::lattice_viscous_factor::<CubicSpline, 2>(RATIO),
        viscous_operator: Default::default(),
        resort_interval: 25,
        max_density_deviation: 0.2,
        shifting: None,
        hydrostatic_split: None,
        flow: true,
    }
}

fn main() {
    let materials = vec![
        material("slag", 5860.0, 0.5),
        material("pellet", 5860.0, 0.0),
        material("steel", 7800.0, 0.0),
    ];
    let (mut particles, domain) = bath(&materials);
    let spec = PelletSpec::<2> {
        shape: ShapeSpec::Ball { radius: 0.012 },
        position: Vector::<2>::new(0.06, 0.04),
        rotation: vec![0.0],
        velocity: Vector::<2>::zeros(),
        angular_velocity: vec![0.0],
        density: materials[1].density,
        prescribed: false,
        pinned: false,
    };
    let placed = place_pellet(&spec, DX, &Vector::<2>::zeros()).expect("a valid pellet");
    let bath_mass = materials[0].density * DX * DX;
    let inserted = insert_pellets(&mut particles, vec![(placed, 1)], DX, bath_mass, 5860.0)
        .expect("the pellet fits in the bath");
    let fluid = FluidSystem::new(config(domain, materials.clone()), particles).expect("set-up");

    // Heat: every particle's temperature; the tank is insulated (NaN).
    let thermal = vec![
        ThermalMaterial::from_properties(
            vec![(0.0, 53.0)],
            vec![(0.0, 241.0)],
            0.0,
            None,
            None,
            None,
        ),
        ThermalMaterial::from_properties(
            vec![(0.0, 19.0)],
            vec![(0.0, 1434.0)],
            0.0,
            None,
            None,
            None,
        ),
        ThermalMaterial::from_properties(
            vec![(0.0, 30.0)],
            vec![(0.0, 500.0)],
            0.0,
            None,
            None,
            None,
        ),
    ];
    let conduction = HeatConfig::default().conduction(thermal, vec![0.5, 0.0, 0.0]);
    let mut fluid = fluid;
    let p = &fluid.particles;
    let temperature: Vec<Real> = (0..p.len())
        .map(|a| match p.kind[a] {
            ParticleKind::Fluid => BATH_T,
            ParticleKind::Rigid => PELLET_T,
            ParticleKind::Boundary => Real::NAN,
        })
        .collect();
    let evolving: Vec<bool> = p
        .kind
        .iter()
        .map(|&k| k != ParticleKind::Boundary)
        .collect();
    let n = p.len();
    conduction.set_initial_fields(
        &mut fluid.particles,
        &temperature,
        &[],
        &evolving,
        vec![0.0; n],
    );

    // The pellet and its reaction: the carbothermic preset with the paper
    // scenes' illustrative rate (fast at the few hundred K the surface reaches).
    let mut reaction = Reaction::carbothermic();
    reaction.law = RateLaw::Arrhenius {
        pre_exponential: 2.5e4,
        activation_energy: 60e3,
    };
    let pellets = PelletPhase::new(inserted.bodies, fluid.config.gravity, DX, 0.5)
        .with_reaction::<CubicSpline>(reaction, vec![true], RATIO);
    // The gas: the defaults (drag balance, 1 m/s rise in a still bath).
    let gas = GasConfig::default().transport(&fluid.config, 5860.0, &[]);

    let forces = FluidSystem::standard_forces(&fluid.config);
    let mut scheme = Scheme::new(fluid, forces)
        .with_transport(Box::new(conduction))
        .with_transport(Box::new(gas))
        .with_phase(Box::new(pellets));
    if let Err(e) = scheme.initialise() {
        eprintln!("cannot start: {e}");
        std::process::exit(1);
    }
    println!("  t [s]  pellet T [K]  reacted [%]  gas: made / in bath / vented [mol/m]");
    let mut next = 0.0;
    let end = 0.4;
    while scheme.fluid.time < end {
        if let Err(e) = scheme.step() {
            eprintln!("stopped: {e}");
            std::process::exit(1);
        }
        if scheme.fluid.time >= next {
            report(&scheme);
            next += 0.05;
        }
    }
    let (t_pellet, generated, error) = report(&scheme);
    let closes = error.abs() <= 1e-9 * generated.max(1e-300);
    let heated = t_pellet > PELLET_T + 20.0;
    println!(
        "ledger error {error:.2e} mol/m ({}); pellet mean temperature rose {:.0} K ({})",
        if closes { "closes" } else { "DOES NOT CLOSE" },
        t_pellet - PELLET_T,
        if heated { "heated" } else { "DID NOT HEAT" }
    );
    if !(closes && heated && generated > 0.0) {
        std::process::exit(1);
    }
}

/// Prints one line; returns the pellet's mean temperature, K, the gas
/// generated, mol/m, and the ledger's error, mol/m.
fn report(scheme: &Scheme<2>) -> (Real, Real, Real) {
    let p = &scheme.fluid.particles;
    let t = p.scalar(TEMPERATURE).expect("the heat model's field");
    let rigid: Vec<usize> = (0..p.len())
        .filter(|&a| p.kind[a] == ParticleKind::Rigid)
        .collect();
    let t_pellet = rigid.iter().map(|&a| t[a]).sum::<Real>() / rigid.len() as Real;
    let reacted = scheme
        .get::<PelletPhase<2>>()
        .and_then(|ph| ph.reaction.as_ref())
        .map_or(0.0, |r| r.reacted_fraction(0));
    let gas = scheme.get::<GasTransport<2>>().expect("the gas model");
    let in_bath: Real = p
        .scalar(sph_fluid::GAS_MOLES_FIELD)
        .map_or(0.0, |n| n.iter().sum());
    let l = gas.ledger;
    println!(
        "{:7.3}  {t_pellet:12.1}  {:11.3}  {:.3e} / {:.3e} / {:.3e}",
        scheme.fluid.time,
        100.0 * reacted,
        l.generated,
        in_bath,
        l.vented
    );
    (t_pellet, l.generated, l.generated - in_bath - l.vented)
}
