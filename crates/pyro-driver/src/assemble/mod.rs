//! Turns a validated scene into a `Scheme`: the particles (`particles`),
//! then one line per model the scene names, built from that model's own
//! config. New and resumed runs take the same path: a resumed run builds
//! the same models, swaps in the checkpoint's fluid, and each model
//! restores its saved state (a model without its state, or a state without
//! its model, is an error, never an empty start).

pub mod particles;

use crate::scene::{LoadedScene, SceneError};
use gas_continuum::GasTransport;
use rigid_pellets::{PelletPhase, RigidBody, ShapeDim};
use sph_fluid::heat::{ConductionEq7, ThermalMaterial};
use sph_fluid::{FluidSystem, ParticleKind, Real, Scheme};
use sph_kernels::{Space, with_kernel};

pub use particles::{Built, InitialTags};

/// The saved part of a run: the fluid and each model's state, by name.
pub struct Saved<const D: usize> {
    /// The fluid's full state.
    pub fluid: FluidSystem<D>,
    /// Each discrete phase's state, by phase name.
    pub phases: Vec<(String, Vec<u8>)>,
    /// Each scalar transport's state, by field name.
    pub transports: Vec<(String, Vec<u8>)>,
}

/// Why a scheme could not be assembled.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// The scene is wrong (a pellet in a wall, a shape parry refuses, ...).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The checkpoint does not fit the scene.
    #[error("{0}")]
    State(String),
}

/// The models a scene names, on a fresh run's particles (not initialised):
/// what `pyro check` and the validation cases build.
pub fn scheme<const D: usize>(s: &LoadedScene) -> Result<Scheme<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    match assemble::<D>(s, None) {
        Ok(scheme) => Ok(scheme),
        Err(AssembleError::Scene(e)) => Err(e),
        Err(AssembleError::State(reason)) => Err(s.invalid("", reason)),
    }
}

/// The one assembly path. `saved: None`, a new run: the particles get each
/// model's initial fields. `Some`: a resumed run: the checkpoint's fluid
/// replaces the new particles and every model restores its state.
pub fn assemble<const D: usize>(
    s: &LoadedScene,
    saved: Option<Saved<D>>,
) -> Result<Scheme<D>, AssembleError>
where
    Space<D>: ShapeDim<D>,
{
    let Built {
        mut fluid,
        tags,
        bodies,
    } = particles::build::<D>(s)?;
    let conduction = conduction_of(s);
    let gas = gas_of::<D>(s, &fluid);
    if saved.is_none() {
        set_initial_fields(
            &mut fluid,
            &tags,
            &bodies,
            conduction.as_ref(),
            gas.as_ref(),
        );
    }
    let pellets = pellets_of(s, bodies, &fluid);
    let (fluid, states) = match saved {
        Some(saved) => (saved.fluid, Some((saved.transports, saved.phases))),
        None => (fluid, None),
    };
    if states.is_some()
        && gas.is_some()
        && fluid.particles.scalar(sph_fluid::GAS_MOLES_FIELD).is_none()
    {
        return Err(AssembleError::State(
            "the scene has [gas] but the checkpoint's particles carry no gas".into(),
        ));
    }
    let forces = FluidSystem::standard_forces(&fluid.config);
    let mut scheme = Scheme::new(fluid, forces);
    if let Some(c) = conduction {
        scheme = scheme.with_transport(Box::new(c));
    }
    if let Some(g) = gas {
        scheme = scheme.with_transport(Box::new(g));
    }
    if let Some(p) = pellets {
        scheme = scheme.with_phase(Box::new(p));
    }
    if let Some((transports, phases)) = states {
        restore(&mut scheme, &transports, &phases)?;
    }
    Ok(scheme)
}

/// Each model's saved state into it; every state must find its model and
/// every stateful model its state.
fn restore<const D: usize>(
    scheme: &mut Scheme<D>,
    transports: &[(String, Vec<u8>)],
    phases: &[(String, Vec<u8>)],
) -> Result<(), AssembleError> {
    let state = AssembleError::State;
    for t in &mut scheme.transports {
        let name = t.field().0;
        match transports.iter().find(|(n, _)| n == name) {
            Some((_, bytes)) => t.load_state(bytes).map_err(state)?,
            None => {
                return Err(state(format!(
                    "the scene's `{name}` model has no saved state in the checkpoint"
                )));
            }
        }
    }
    for (name, _) in transports {
        if !scheme.transports.iter().any(|t| t.field().0 == name) {
            return Err(state(format!(
                "the checkpoint holds `{name}` state the scene has no model for"
            )));
        }
    }
    for p in &mut scheme.phases {
        let name = p.name();
        match phases.iter().find(|(n, _)| n == name) {
            Some((_, bytes)) => p.load_state(bytes).map_err(|e| state(e.to_string()))?,
            None => {
                return Err(state(format!(
                    "the scene has {name} but the checkpoint holds none"
                )));
            }
        }
    }
    for (name, _) in phases {
        if !scheme.phases.iter().any(|p| p.name() == name) {
            return Err(state(format!(
                "the checkpoint holds {name} the scene does not have"
            )));
        }
    }
    Ok(())
}

/// A new run's fields: temperature and enthalpy (heat), gas moles (gas),
/// and the pellet number of each particle (pellets).
fn set_initial_fields<const D: usize>(
    fluid: &mut FluidSystem<D>,
    tags: &InitialTags,
    bodies: &[RigidBody<D>],
    conduction: Option<&ConductionEq7>,
    gas: Option<&GasTransport<D>>,
) where
    Space<D>: ShapeDim<D>,
{
    if let Some(c) = conduction {
        c.set_initial_fields(
            &mut fluid.particles,
            &tags.temperature,
            &tags.evolving,
            tags.wall_heat_flux.clone(),
        );
        // The gas below reads the temperature as the heat model derives it.
        sph_fluid::ScalarTransport::<D>::update_derived(c, &mut fluid.particles);
    }
    if let Some(g) = gas {
        let moles = g.initial_moles(&fluid.particles, &fluid.config, &tags.gas_fraction);
        let p = &mut fluid.particles;
        let i = p.add_scalar(sph_fluid::GAS_MOLES_FIELD);
        p.scalars[i].values = moles;
    }
    if !bodies.is_empty() {
        let p = &mut fluid.particles;
        let bi = p.add_scalar(crate::pellets::BODY_FIELD);
        for (k, b) in bodies.iter().enumerate() {
            for &id in &b.particle_ids {
                p.scalars[bi].values[id as usize] = (k + 1) as Real;
            }
        }
    }
}

/// Eq 7 as the scene configures it, or None without [heat].
fn conduction_of(s: &LoadedScene) -> Option<ConductionEq7> {
    let heat = s.scene.heat.as_ref()?;
    let thermal = s
        .scene
        .materials
        .iter()
        .map(|m| {
            ThermalMaterial::from_properties(
                m.conductivity
                    .as_ref()
                    .map(|p| p.nodes())
                    .unwrap_or_default(),
                m.heat_capacity
                    .as_ref()
                    .map(|p| p.nodes())
                    .unwrap_or_default(),
                m.latent_heat,
                m.solidus,
                m.liquidus,
                m.solid_viscosity_ratio,
            )
        })
        .collect();
    let melt_viscosity = s.scene.materials.iter().map(|m| m.viscosity).collect();
    Some(heat.conduction(thermal, melt_viscosity))
}

/// The continuum gas transport as the scene configures it, or None without [gas].
fn gas_of<const D: usize>(s: &LoadedScene, fluid: &FluidSystem<D>) -> Option<GasTransport<D>> {
    let spec = s.scene.gas.as_ref()?;
    let config = &fluid.config;
    let bath = s
        .scene
        .fluid_blocks
        .first()
        .and_then(|b| config.materials.iter().find(|m| m.name == b.material))
        .map_or(config.materials[0].density, |m| m.density);
    Some(spec.transport(config, bath, &s.scene.gas_sources))
}

/// The pellet phase (with its reaction) of a scene with pellets.
fn pellets_of<const D: usize>(
    s: &LoadedScene,
    bodies: Vec<RigidBody<D>>,
    fluid: &FluidSystem<D>,
) -> Option<PelletPhase<D>>
where
    Space<D>: ShapeDim<D>,
{
    if bodies.is_empty() {
        return None;
    }
    let sc = &s.scene;
    let restitution = sc.pellet_settings.clone().unwrap_or_default().restitution;
    let phase = PelletPhase::new(
        bodies,
        fluid.config.gravity,
        sc.particles.spacing,
        restitution,
    );
    let Some(r) = &sc.reaction else {
        return Some(phase);
    };
    let p = &fluid.particles;
    let reactive: Vec<bool> = phase
        .bodies
        .iter()
        .map(|b| {
            let m = &sc.materials[p.material[b.particle_ids[0] as usize] as usize].name;
            r.materials.as_ref().is_none_or(|ns| ns.contains(m))
        })
        .collect();
    let ratio = sc.particles.smoothing_ratio;
    Some(
        with_kernel!(sc.particles.kernel, K => phase.with_reaction::<K>(r.reaction(), reactive, ratio)),
    )
}

/// Builds the scene's particles and models without running them (`pyro
/// check`): a one-line summary, or the first error (a pellet overlapping a
/// wall, a shape parry refuses, ...).
pub fn summary(s: &LoadedScene) -> Result<String, SceneError> {
    fn go<const D: usize>(s: &LoadedScene) -> Result<String, SceneError>
    where
        Space<D>: ShapeDim<D>,
    {
        let sim = scheme::<D>(s)?;
        let p = &sim.fluid.particles;
        let count = |k: ParticleKind| p.kind.iter().filter(|&&x| x == k).count();
        let bodies = sim
            .get::<PelletPhase<D>>()
            .map_or(&[][..], |ph| &ph.bodies[..]);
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
    crate::dimension::dispatch!(s.scene.dimension, D => go::<D>(s))
}
