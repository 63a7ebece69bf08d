//! Turns a validated scene into a `Composition`: particles, materials and
//! exactly the models the scene names.

use crate::composition::Composition;
use crate::scene::{LoadedScene, SceneError};
use rigid_pellets::ShapeDim;
use sph_fluid::heat::{ConductionEq7, ENTHALPY, TEMPERATURE, ThermalMaterial};
use sph_fluid::setup::{add_fluid_block, add_tank, add_wall_block};
use sph_fluid::{
    FluidConfig, FluidSystem, Material, ParticleKind, Particles, Real, TaitEos5, TimeStepLimits,
    Vector,
};
use sph_kernels::{Domain, Space, with_kernel};

fn vec_d<const D: usize>(v: &[f64]) -> Vector<D> {
    Vector::<D>::from_iterator(v.iter().copied())
}

/// The fluid configuration and particles of a scene.
pub fn fluid_system<const D: usize>(s: &LoadedScene) -> Result<FluidSystem<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    fluid_and_temperatures::<D>(s).map(|(f, ..)| f)
}

/// The fluid, each particle's initial (or held) temperature, K (NaN for
/// insulated walls and scenes without heat), whether its enthalpy evolves,
/// the prescribed wall heat flux, the pellets' bodies, and each particle's
/// initial gas fraction.
type FluidAndThermal<const D: usize> = (
    FluidSystem<D>,
    Vec<Real>,
    Vec<bool>,
    Vec<Real>,
    Vec<rigid_pellets::RigidBody<D>>,
    Vec<Real>,
);

fn fluid_and_temperatures<const D: usize>(s: &LoadedScene) -> Result<FluidAndThermal<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    let sc = &s.scene;
    assert_eq!(sc.dimension, D, "scene dimension dispatch");
    let dx = sc.particles.spacing;
    let h = sc.particles.smoothing_ratio * dx;
    let support = 2.0 * h;
    let materials: Vec<Material> = sc
        .materials
        .iter()
        .map(|m| Material {
            name: m.name.clone(),
            density: m.density,
            viscosity: m.viscosity,
            sound_speed: m.sound_speed,
            gamma: m.gamma,
            background_pressure: m.background_pressure,
            cavitation_pressure: m.cavitation_pressure,
        })
        .collect();
    let mat_id = |name: &str| {
        sc.materials
            .iter()
            .position(|m| m.name == name)
            .unwrap_or(0) as u16
    };
    let eos: Vec<TaitEos5> = materials.iter().map(TaitEos5::new).collect();
    // Walls and pellets carry the flow mass of the bath they hold (the first
    // fluid block's material), whatever solid they are made of: a steel
    // tank's particles weighing 7800 dx^D would press on the bath (and
    // buoy a pellet) 33 % harder than the bath's own particles.
    let bath = sc
        .fluid_blocks
        .first()
        .map(|b| b.material.as_str())
        .or(sc.tank.as_ref().and_then(|t| t.material.as_deref()))
        .map(mat_id)
        .unwrap_or(0);
    let wall_rho0 = materials[bath as usize].density;
    let gravity = sc
        .physics
        .gravity
        .as_deref()
        .map(vec_d::<D>)
        .unwrap_or_else(Vector::<D>::zeros);
    let periodic: [bool; D] = std::array::from_fn(|a| {
        sc.domain
            .as_ref()
            .and_then(|d| d.periodic.get(a).copied())
            .unwrap_or(false)
    });
    let layers = sc
        .tank
        .as_ref()
        .and_then(|t| t.layers)
        .unwrap_or_else(|| (support / dx - 1e-9).ceil() as usize);

    let mut particles = Particles::<D>::default();
    let mut temperature: Vec<Real> = Vec::new();
    let mut conducting: Vec<bool> = Vec::new();
    let mut flux: Vec<Real> = Vec::new();
    let mut gas_fraction: Vec<Real> = Vec::new();
    let mut tag = |n: usize, t: Option<Real>, c: bool, q: Option<Real>, eps: Real| {
        temperature.extend(std::iter::repeat_n(t.unwrap_or(Real::NAN), n));
        conducting.extend(std::iter::repeat_n(c, n));
        flux.extend(std::iter::repeat_n(q.unwrap_or(0.0), n));
        gas_fraction.extend(std::iter::repeat_n(eps, n));
    };
    for b in &sc.fluid_blocks {
        let (lo, hi) = (vec_d::<D>(&b.lo), vec_d::<D>(&b.hi));
        let m = mat_id(&b.material);
        let velocity = b
            .velocity
            .as_deref()
            .map(vec_d::<D>)
            .unwrap_or_else(Vector::<D>::zeros);
        let hydro = (b.hydrostatic && gravity.norm() > 0.0).then(|| {
            let up = -gravity / gravity.norm();
            // The block's top along "up": the free surface the density is balanced against.
            let corners = (0..1usize << D).map(|c| {
                let x = Vector::<D>::from_fn(|a, _| if c & (1 << a) != 0 { hi[a] } else { lo[a] });
                x.dot(&up)
            });
            (gravity, corners.fold(Real::NEG_INFINITY, Real::max))
        });
        let n = add_fluid_block(
            &mut particles,
            &lo,
            &hi,
            dx,
            m,
            &eos[m as usize],
            velocity,
            hydro,
        );
        // A gassy block is a mixture: each particle's liquid mass and
        // density are (1 - eps0) of the pure liquid's in the same volume,
        // so its liquid is at the bath's pressure and the level holds the gas.
        let eps0 = b.gas_fraction.unwrap_or(0.0);
        if eps0 > 0.0 {
            let from = particles.len() - n;
            for a in from..particles.len() {
                particles.mass[a] *= 1.0 - eps0;
                particles.density[a] *= 1.0 - eps0;
            }
        }
        tag(n, b.temperature, true, None, eps0);
    }
    if let Some(t) = &sc.tank {
        let m = t.material.as_deref().map(mat_id).unwrap_or(0);
        let up_axis = (gravity.norm() > 0.0).then(|| gravity.iamax());
        let open = if t.open_top { up_axis } else { None };
        let n = add_tank(
            &mut particles,
            &vec_d::<D>(&t.lo),
            &vec_d::<D>(&t.hi),
            dx,
            layers,
            periodic,
            open,
            m,
            wall_rho0,
        );
        tag(n, t.temperature, t.conducting, None, 0.0);
    }
    for w in &sc.walls {
        let m = w.material.as_deref().map(mat_id).unwrap_or(0);
        let velocity = w
            .velocity
            .as_deref()
            .map(vec_d::<D>)
            .unwrap_or_else(Vector::<D>::zeros);
        let n = add_wall_block(
            &mut particles,
            &vec_d::<D>(&w.lo),
            &vec_d::<D>(&w.hi),
            dx,
            m,
            wall_rho0,
            velocity,
        );
        tag(n, w.temperature, w.conducting, w.heat_flux, 0.0);
    }
    // Pellets displace the bath on the first fluid block's lattice.
    let origin = sc
        .fluid_blocks
        .first()
        .map(|b| vec_d::<D>(&b.lo))
        .unwrap_or_else(Vector::<D>::zeros);
    let placed = crate::pellets::add_pellets::<D>(
        s,
        &mut particles,
        &origin,
        wall_rho0 * dx.powi(D as i32),
        wall_rho0,
    )?;
    let keep = |v: &mut Vec<_>| {
        let old = std::mem::take(v);
        *v = placed.kept.iter().map(|&i| old[i as usize]).collect();
    };
    keep(&mut temperature);
    keep(&mut flux);
    keep(&mut gas_fraction);
    let old = std::mem::take(&mut conducting);
    conducting = placed.kept.iter().map(|&i| old[i as usize]).collect();
    for &(n, t) in &placed.added {
        // Pellets carry their own enthalpy: they heat up in the bath.
        temperature.extend(std::iter::repeat_n(t.unwrap_or(Real::NAN), n));
        conducting.extend(std::iter::repeat_n(true, n));
        flux.extend(std::iter::repeat_n(0.0, n));
        gas_fraction.extend(std::iter::repeat_n(0.0, n));
    }
    let bodies = placed.bodies;
    if particles.is_empty() {
        return Err(s.invalid(
            "fluid_block",
            "the blocks hold no particles at this spacing",
        ));
    }
    // The domain: as given, or the particles' bounding box padded by a support
    // (and, above an open tank, room for splashes of the fluid's height).
    let domain = match &sc.domain {
        Some(d) => Domain::new(vec_d::<D>(&d.lo), vec_d::<D>(&d.hi), periodic),
        None => {
            let mut lo = Vector::<D>::repeat(Real::INFINITY);
            let mut hi = Vector::<D>::repeat(Real::NEG_INFINITY);
            for x in &particles.position {
                lo = lo.inf(x);
                hi = hi.sup(x);
            }
            let pad = Vector::<D>::repeat(support + dx);
            let mut hi = hi + pad;
            if let Some(t) = &sc.tank
                && t.open_top
                && gravity.norm() > 0.0
            {
                let axis = gravity.iamax();
                hi[axis] += hi[axis] - lo[axis];
            }
            Domain::new(lo - pad, hi, periodic)
        }
    }
    .map_err(|e| s.invalid("domain", e.to_string()))?;
    if let Some(a) = particles.position.iter().position(|x| !domain.contains(x)) {
        return Err(s.invalid(
            "domain",
            format!(
                "particle at {:?} (from the blocks, tank or walls) lies outside the domain",
                particles.position[a].as_slice()
            ),
        ));
    }
    let t = &sc.time;
    let config = FluidConfig {
        kernel: sc.particles.kernel,
        spacing: dx,
        smoothing_length: h,
        domain,
        gravity,
        materials,
        limits: TimeStepLimits {
            cfl: t.cfl,
            viscous_number: t.viscous_number,
            force_number: t.force_number,
            dt_min: t.dt_min,
            dt_max: t.dt_max.unwrap_or(Real::INFINITY),
        },
        density_diffusion: sc.physics.density_diffusion,
        wall_condition: sc.physics.wall_condition,
        viscous_factor: sc.physics.viscous_factor.unwrap_or_else(|| {
            let ratio = sc.particles.smoothing_ratio;
            with_kernel!(sc.particles.kernel, K => match sc.physics.viscous_operator {
                sph_fluid::ViscousOperator::Cleary => sph_fluid::viscosity::lattice_viscous_factor::<K, D>(ratio),
                sph_fluid::ViscousOperator::Morris => sph_fluid::viscosity_morris::lattice_morris_factor::<K, D>(ratio),
            })
        }),
        viscous_operator: sc.physics.viscous_operator,
        resort_interval: sc.particles.resort_interval,
        max_density_deviation: t.max_density_deviation,
        shifting: sc.physics.shifting,
        flow: sc.physics.flow,
    };
    let fluid =
        FluidSystem::new(config, particles).map_err(|e| s.invalid("domain", e.to_string()))?;
    Ok((fluid, temperature, conducting, flux, bodies, gas_fraction))
}

/// mu(solid) / mu(melt) when a scene gives none: enough for a frozen shell
/// to act as a near-rigid layer (the 1e4-1e6 of the stiffness).
pub const DEFAULT_SOLID_VISCOSITY_RATIO: Real = 1e5;

/// The thermal materials of a validated scene with [heat].
fn thermal_materials(s: &LoadedScene) -> Vec<ThermalMaterial> {
    s.scene
        .materials
        .iter()
        .map(|m| ThermalMaterial {
            conductivity: m
                .conductivity
                .as_ref()
                .map(|p| p.nodes())
                .unwrap_or_default(),
            heat_capacity: m
                .heat_capacity
                .as_ref()
                .map(|p| p.nodes())
                .unwrap_or_default(),
            latent_heat: m.latent_heat,
            solidus: m.solidus.unwrap_or(0.0),
            liquidus: m.liquidus.unwrap_or(0.0),
            solid_viscosity_ratio: m.solid_viscosity_ratio.unwrap_or(if m.latent_heat > 0.0 {
                DEFAULT_SOLID_VISCOSITY_RATIO
            } else {
                1.0
            }),
        })
        .collect()
}

/// The models a scene names, for a fluid whose particles already carry
/// their fields (a checkpoint): the standard forces, the transports and
/// the phases restored from their saved states (name, bytes).
pub fn reattach<const D: usize>(
    s: &LoadedScene,
    fluid: FluidSystem<D>,
    phases: &[(String, Vec<u8>)],
    transports: &[(String, Vec<u8>)],
) -> Result<Composition<D>, String>
where
    Space<D>: ShapeDim<D>,
{
    let forces = FluidSystem::standard_forces(&fluid.config);
    let gas = gas_of::<D>(s, &fluid.config);
    let mut sim = Composition::new(fluid, forces);
    if let Some(c) = conduction_of(s) {
        sim = sim.with_transport(Box::new(c));
    }
    if let Some(g) = gas {
        if sim
            .fluid
            .particles
            .scalar(sph_fluid::GAS_MOLES_FIELD)
            .is_none()
        {
            return Err("the scene has [gas] but the checkpoint's particles carry no gas".into());
        }
        sim = sim.with_transport(Box::new(g));
    }
    for t in &mut sim.transports {
        if let Some((_, bytes)) = transports.iter().find(|(name, _)| name == t.field().0) {
            t.load_state(bytes)?;
        }
    }
    let has_pellets = !s.scene.pellets.is_empty() || !s.scene.pellet_packings.is_empty();
    let saved = phases.iter().find(|(name, _)| name == "pellets");
    match (has_pellets, saved) {
        (true, Some((_, bytes))) => {
            let phase =
                rigid_pellets::PelletPhase::<D>::from_state(bytes).map_err(|e| e.to_string())?;
            sim = sim.with_phase(Box::new(phase));
        }
        (true, None) => return Err("the scene has pellets but the checkpoint holds none".into()),
        (false, Some(_)) => {
            return Err("the checkpoint holds pellets the scene does not have".into());
        }
        (false, None) => {}
    }
    Ok(sim)
}

/// The continuum gas transport as the scene configures it, or None without [gas].
fn gas_of<const D: usize>(
    s: &LoadedScene,
    config: &FluidConfig<D>,
) -> Option<gas_continuum::GasTransport<D>> {
    use crate::scene::SlipClosureKind;
    let spec = s.scene.gas.as_ref()?;
    let bath = s
        .scene
        .fluid_blocks
        .first()
        .and_then(|b| config.materials.iter().find(|m| m.name == b.material))
        .map_or(config.materials[0].density, |m| m.density);
    let g = config.gravity.norm();
    let closure: Box<dyn gas_continuum::DragClosure<D>> = match spec.closure {
        SlipClosureKind::DragBalance => Box::new(gas_continuum::LinearDrag {
            coefficient: spec.drag_coefficient.unwrap_or(bath * g / spec.rise_speed),
        }),
        SlipClosureKind::ConstantSlip => Box::new(gas_continuum::ConstantSlip {
            speed: spec.rise_speed,
        }),
    };
    let mut t = gas_continuum::GasTransport::new(
        closure,
        &config.materials,
        config.kernel,
        config.spacing,
        config.smoothing_length,
    );
    t.ambient_pressure = spec.ambient_pressure;
    t.temperature = spec.temperature.unwrap_or(Real::NAN);
    t.max_fraction = spec.max_fraction;
    t.vent = spec.vent;
    t.surface_threshold = spec.surface_threshold;
    t.slip_relaxation_time = spec.slip_relaxation_time;
    t.sph_pressure_gradient = spec.pressure_gradient == crate::scene::PressureGradientKind::Sph;
    t.swelling_rate = spec.swelling_rate;
    t.sources = s
        .scene
        .gas_sources
        .iter()
        .map(|src| gas_continuum::FixedSource {
            lo: vec_d::<D>(&src.lo),
            hi: vec_d::<D>(&src.hi),
            rate: src.rate,
            start: src.start,
            end: src.end.unwrap_or(Real::INFINITY),
        })
        .collect();
    Some(t)
}

/// The pellets' reaction as the scene gives it (a preset overridden key by key).
fn reaction_of(s: &LoadedScene) -> Option<rigid_pellets::Reaction> {
    use crate::scene::RateLawKind;
    use rigid_pellets::{RateLaw, Reaction};
    let r = s.scene.reaction.as_ref()?;
    let mut out = match r.preset {
        Some(crate::scene::ReactionPreset::Carbothermic) => Reaction::carbothermic(),
        None => Reaction {
            law: RateLaw::FirstOrder { rate_constant: 0.0 },
            enthalpy: 0.0,
            gas_yield: 1.0,
            reactant_density: 0.0,
        },
    };
    let (a0, e0) = match out.law {
        RateLaw::Arrhenius {
            pre_exponential,
            activation_energy,
        } => (pre_exponential, activation_energy),
        _ => (0.0, 0.0),
    };
    let law = r.law.unwrap_or(RateLawKind::Arrhenius);
    out.law = match law {
        RateLawKind::Arrhenius => RateLaw::Arrhenius {
            pre_exponential: r.pre_exponential.unwrap_or(a0),
            activation_energy: r.activation_energy.unwrap_or(e0),
        },
        RateLawKind::FirstOrder => RateLaw::FirstOrder {
            rate_constant: r.rate_constant.unwrap_or(0.0),
        },
    };
    if let Some(h) = r.enthalpy {
        out.enthalpy = h;
    }
    if let Some(y) = r.gas_yield {
        out.gas_yield = y;
    }
    if let Some(n) = r.reactant_density {
        out.reactant_density = n;
    }
    Some(out)
}

/// Eq 7 as the scene configures it, or None without [heat].
fn conduction_of(s: &LoadedScene) -> Option<ConductionEq7> {
    let heat = s.scene.heat.as_ref()?;
    let melt_viscosity = s.scene.materials.iter().map(|m| m.viscosity).collect();
    let mut conduction = ConductionEq7::new(
        thermal_materials(s),
        melt_viscosity,
        heat.eta_factor,
        heat.sub_cycle,
    );
    conduction.viscous_heating = heat.viscous_heating;
    Some(conduction)
}

/// The full composition of a scene: the fluid with the standard forces of
/// eq 4, and nothing the scene does not name.
pub fn composition<const D: usize>(s: &LoadedScene) -> Result<Composition<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    let (mut fluid, temperature, conducting, flux, bodies, gas_fraction) =
        fluid_and_temperatures::<D>(s)?;
    let forces = FluidSystem::standard_forces(&fluid.config);
    let gravity = fluid.config.gravity;
    let mut sim = match conduction_of(s) {
        None => Composition::new(fluid, forces),
        Some(conduction) => {
            let p = &mut fluid.particles;
            let ti = p.add_scalar(TEMPERATURE);
            p.scalars[ti].values.copy_from_slice(&temperature);
            let hi = p.add_scalar(ENTHALPY.0);
            let enthalpy: Vec<Real> = temperature
                .iter()
                .enumerate()
                .map(|(a, &t)| match (p.kind[a], conducting[a]) {
                    (ParticleKind::Boundary, false) => Real::NAN,
                    _ => conduction.curve(p.material[a] as usize).enthalpy(t),
                })
                .collect();
            p.scalars[hi].values = enthalpy;
            if flux.iter().any(|&q| q != 0.0) {
                let fi = p.add_scalar(sph_fluid::heat::WALL_HEAT_FLUX);
                p.scalars[fi].values = flux;
            }
            Composition::new(fluid, forces).with_transport(Box::new(conduction))
        }
    };
    if let Some(gas) = gas_of::<D>(s, &sim.fluid.config) {
        // Initial moles from each block's gas fraction, at the particle's
        // hydrostatic pressure and temperature.
        let eos: Vec<TaitEos5> = sim
            .fluid
            .config
            .materials
            .iter()
            .map(TaitEos5::new)
            .collect();
        let p = &mut sim.fluid.particles;
        let t_field = p.scalar(TEMPERATURE).map(|t| t.to_vec());
        let moles: Vec<Real> = (0..p.len())
            .map(|a| {
                let eps = gas_fraction[a];
                if p.kind[a] != ParticleKind::Fluid || eps <= 0.0 {
                    return 0.0;
                }
                let m = p.material[a] as usize;
                let rho_l = p.density[a] / (1.0 - eps);
                let gauge =
                    eos[m].pressure(rho_l) - sim.fluid.config.materials[m].background_pressure;
                let t = t_field.as_ref().map_or(gas.temperature, |t| t[a]);
                let vm = gas_continuum::ideal_gas::molar_volume(
                    t,
                    (gas.ambient_pressure + gauge).max(0.1 * gas.ambient_pressure),
                );
                let vl = p.mass[a] / sim.fluid.config.materials[m].density;
                gas_continuum::ideal_gas::moles_for_fraction(eps, vl, vm)
            })
            .collect();
        let gi = p.add_scalar(sph_fluid::GAS_MOLES_FIELD);
        p.scalars[gi].values = moles;
        sim = sim.with_transport(Box::new(gas));
    }
    if !bodies.is_empty() {
        let p = &mut sim.fluid.particles;
        let bi = p.add_scalar(crate::pellets::BODY_FIELD);
        for (k, b) in bodies.iter().enumerate() {
            for &id in &b.particle_ids {
                p.scalars[bi].values[id as usize] = (k + 1) as Real;
            }
        }
        let mut phase = crate::pellets::phase(s, bodies, gravity);
        if let Some(reaction) = reaction_of(s) {
            let names = s.scene.reaction.as_ref().and_then(|r| r.materials.clone());
            let reactive: Vec<bool> = phase
                .bodies
                .iter()
                .map(|b| {
                    let m =
                        &s.scene.materials[p.material[b.particle_ids[0] as usize] as usize].name;
                    names.as_ref().is_none_or(|ns| ns.contains(m))
                })
                .collect();
            let ratio = s.scene.particles.smoothing_ratio;
            phase = with_kernel!(s.scene.particles.kernel, K => phase.with_reaction::<K>(reaction, reactive, ratio));
        }
        sim = sim.with_phase(Box::new(phase));
    }
    Ok(sim)
}

/// Builds the scene's particles and models without running them (`pyro
/// check`): a one-line summary, or the first error (a pellet overlapping a
/// wall, a shape parry refuses, ...).
pub fn summary(s: &LoadedScene) -> Result<String, SceneError> {
    fn go<const D: usize>(s: &LoadedScene) -> Result<String, SceneError>
    where
        Space<D>: ShapeDim<D>,
    {
        let sim = composition::<D>(s)?;
        let p = &sim.fluid.particles;
        let count = |k: ParticleKind| p.kind.iter().filter(|&&x| x == k).count();
        let bodies = sim
            .phases
            .iter()
            .find_map(|ph| rigid_pellets::PelletPhase::<D>::from_state(&ph.save_state()).ok())
            .map(|ph| ph.bodies)
            .unwrap_or_default();
        let mass_check = bodies
            .iter()
            .map(|b| (b.mass / b.exact_mass - 1.0).abs())
            .fold(None, |m: Option<Real>, e| Some(m.map_or(e, |m| m.max(e))))
            .map(|e| format!(" (sampled mass within {:.2} % of parry's exact)", 100.0 * e))
            .unwrap_or_default();
        Ok(format!(
            "{} particles: {} fluid, {} wall, {} in {} pellet(s){mass_check}; models: {}",
            p.len(),
            count(ParticleKind::Fluid),
            count(ParticleKind::Boundary),
            count(ParticleKind::Rigid),
            bodies.len(),
            sim.models().join(", ")
        ))
    }
    match s.scene.dimension {
        2 => go::<2>(s),
        _ => go::<3>(s),
    }
}
