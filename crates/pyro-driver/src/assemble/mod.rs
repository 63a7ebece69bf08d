//! Turns a validated scene into a `Scheme`: the particles (`particles`),
//! then one line per model the scene names, built from that model's own
//! config. New and resumed runs take the same path: a resumed run builds
//! the same models, swaps in the checkpoint's fluid, and each model
//! restores its saved state (a model without its state, or a state without
//! its model, is an error, never an empty start).

pub mod particles;

use crate::SceneDim;
use crate::scene::{LoadedScene, SceneError};
#[cfg(feature = "bubbles")]
use bubbles_dem::BubblePhase;
#[cfg(feature = "gas")]
use gas_continuum::GasTransport;
#[cfg(feature = "pellets")]
use rigid_pellets::PelletPhase;
use sph_fluid::heat::ConductionEq7;
use sph_fluid::{FluidSystem, ParticleKind, Particles, Real, Scheme};
use sph_kernels::Space;

/// Per-particle field holding the pellet number (1, 2, ...; 0: not a pellet).
pub const BODY_FIELD: sph_fluid::FieldId = sph_fluid::fields::BODY;

/// A pellet's rigid body (none exist without the `pellets` feature).
#[cfg(feature = "pellets")]
pub type Body<const D: usize> = rigid_pellets::RigidBody<D>;
/// A pellet's rigid body (none exist without the `pellets` feature).
#[cfg(not(feature = "pellets"))]
pub type Body<const D: usize> = std::convert::Infallible;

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
    Space<D>: SceneDim<D>,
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
    Space<D>: SceneDim<D>,
{
    let Built {
        mut fluid,
        tags,
        bodies,
    } = particles::build::<D>(s)?;
    let mut transports = Transports::of(s, &fluid);
    if saved.is_none() {
        transports.initialise(s, &mut fluid, &tags, &bodies);
    }
    #[cfg(feature = "pellets")]
    let pellets = pellets_of(s, bodies, &fluid);
    #[cfg(not(feature = "pellets"))]
    let _ = bodies;
    let (fluid, states) = match saved {
        Some(saved) => (saved.fluid, Some((saved.transports, saved.phases))),
        None => (fluid, None),
    };
    let resumed = states.is_some();
    transports.check_resumed(&fluid, resumed)?;
    if resumed {
        check_free_slip_marks(s, &fluid.particles, &tags)?;
    }
    let fluid = guarded(s, fluid, resumed)?;
    let mut forces = FluidSystem::standard_forces(&fluid.config);
    if let Some(b) = buoyancy_of(s, fluid.config.gravity)? {
        forces.push(Box::new(b));
    }
    let scheme = Scheme::new(fluid, forces);
    let (mut scheme, solutes) = transports.add_to(s, scheme, resumed);
    // The bubbles before the pellets: a pellet sums the bubbles' contact
    // reactions on its particles into its force in the same step.
    #[cfg(feature = "bubbles")]
    if let Some(b) = bubbles_of(s, &scheme.fluid) {
        #[cfg(feature = "gas")]
        let b = match solutes.filter(|_| b.config().mass_transfer) {
            Some(laws) => b.with_solutes(Box::new(laws), scheme.fluid.config.materials.len()),
            None => b,
        };
        scheme = scheme.with_phase(Box::new(b));
    }
    #[cfg(not(all(feature = "gas", feature = "bubbles")))]
    let _ = solutes;
    #[cfg(feature = "pellets")]
    if let Some(p) = pellets {
        scheme = scheme.with_phase(Box::new(p));
    }
    if let Some((transports, phases)) = states {
        restore(&mut scheme, &transports, &phases)?;
    }
    Ok(scheme)
}

/// The dissolved gas's laws, which growing bubbles read (none without it).
#[cfg(feature = "gas")]
type Solutes = Option<gas_continuum::SoluteTable>;
/// The dissolved gas's laws, which growing bubbles read (none without it).
#[cfg(not(feature = "gas"))]
type Solutes = Option<std::convert::Infallible>;

/// The scalar transports a scene names, built from their configs before
/// the scheme exists: their initial fields go onto the new particles.
struct Transports<const D: usize> {
    conduction: Option<ConductionEq7>,
    #[cfg(feature = "gas")]
    gas: Option<GasTransport<D>>,
    #[cfg(feature = "gas")]
    dissolved: Option<gas_continuum::DissolvedGas>,
}

impl<const D: usize> Transports<D>
where
    Space<D>: SceneDim<D>,
{
    fn of(s: &LoadedScene, fluid: &FluidSystem<D>) -> Self {
        #[cfg(feature = "gas")]
        #[cfg_attr(not(feature = "bubbles"), allow(unused_mut))]
        let mut gas = gas_of::<D>(s, fluid);
        // The bubbles take the continuum's held gas (handover.rs).
        #[cfg(all(feature = "gas", feature = "bubbles"))]
        if let Some(g) = &mut gas {
            g.hand_over = s
                .scene
                .bubbles
                .as_ref()
                .is_some_and(|b| b.from_continuum.is_some());
        }
        #[cfg(not(feature = "gas"))]
        let _ = fluid;
        Self {
            conduction: conduction_of(s),
            #[cfg(feature = "gas")]
            gas,
            #[cfg(feature = "gas")]
            dissolved: dissolved_of(s, fluid),
        }
    }

    /// A new run's initial fields: each model's, and the pellet numbers.
    fn initialise(
        &mut self,
        s: &LoadedScene,
        fluid: &mut FluidSystem<D>,
        tags: &InitialTags,
        bodies: &[Body<D>],
    ) {
        set_initial_fields(fluid, tags, self.conduction.as_ref());
        set_free_slip_field(s, fluid, tags);
        #[cfg(feature = "gas")]
        if let Some(g) = &mut self.gas {
            let moles = g.initial_moles(&fluid.particles, &fluid.config, &tags.gas_fraction);
            g.ledger.initial = GasTransport::in_bath(&fluid.particles, &moles);
            fluid
                .particles
                .set_scalar(sph_fluid::GAS_MOLES_FIELD, moles);
        }
        #[cfg(feature = "gas")]
        if let Some(d) = &mut self.dissolved {
            let moles = d.moles_for(&fluid.particles, &tags.gas_fraction, |a| {
                tags.dissolved_gas[a]
            });
            let p = &mut fluid.particles;
            p.set_scalar(gas_continuum::dissolved::DISSOLVED_GAS_FIELD, moles);
            d.ledger.initial = gas_continuum::DissolvedGas::total(p);
            sph_fluid::ScalarTransport::<D>::update_derived(&*d, p);
        }
        #[cfg(feature = "pellets")]
        set_body_field(fluid, bodies);
        #[cfg(not(feature = "pellets"))]
        let _ = bodies;
        // Two-way bubbles put their volume into the gas fraction (beside
        // the continuum gas, into their part of it: `add_to`).
        #[cfg(feature = "bubbles")]
        if s.scene.bubbles.as_ref().is_some_and(|b| b.two_way) && s.scene.gas.is_none() {
            fluid.particles.add_scalar(sph_fluid::GAS_FRACTION_FIELD);
        }
        #[cfg(not(feature = "bubbles"))]
        let _ = s;
    }

    /// A resumed run's particles must carry the fields its transports evolve.
    fn check_resumed(&self, fluid: &FluidSystem<D>, resumed: bool) -> Result<(), AssembleError> {
        #[cfg(feature = "gas")]
        for (named, field, section) in [
            (self.gas.is_some(), sph_fluid::GAS_MOLES_FIELD, "[gas]"),
            (
                self.dissolved.is_some(),
                gas_continuum::dissolved::DISSOLVED_GAS_FIELD,
                "[dissolved_gas]",
            ),
        ] {
            if resumed && named && fluid.particles.scalar(field).is_none() {
                return Err(AssembleError::State(format!(
                    "the scene has {section} but the checkpoint's particles carry no `{field}`"
                )));
            }
        }
        #[cfg(not(feature = "gas"))]
        let _ = (fluid, resumed);
        Ok(())
    }

    /// The transports into the scheme, in the order they integrate: heat,
    /// gas, dissolved gas. Returns the dissolved gas's laws for the bubbles.
    fn add_to(self, s: &LoadedScene, mut scheme: Scheme<D>, resumed: bool) -> (Scheme<D>, Solutes) {
        if let Some(c) = self.conduction {
            scheme = scheme.with_transport(Box::new(c));
        }
        #[cfg(feature = "gas")]
        if let Some(g) = self.gas {
            scheme = scheme.with_transport(Box::new(g));
        }
        // Beside two-way bubbles each gas model owns a part of the gas
        // fraction (sph_fluid::gas_fraction): the continuum's starts as the
        // fraction its transport just wrote, the bubbles' at zero.
        #[cfg(all(feature = "gas", feature = "bubbles"))]
        if !resumed && s.scene.gas.is_some() && s.scene.bubbles.as_ref().is_some_and(|b| b.two_way)
        {
            let p = &mut scheme.fluid.particles;
            let eps = p
                .scalar(sph_fluid::GAS_FRACTION_FIELD)
                .map_or_else(|| vec![0.0; p.len()], <[Real]>::to_vec);
            p.add_scalar(sph_fluid::fields::GAS_FRACTION_CONTINUUM);
            p.add_scalar(sph_fluid::fields::GAS_FRACTION_BUBBLES);
            sph_fluid::set_gas_fraction_part(p, sph_fluid::GasForm::Continuum, eps);
        }
        #[cfg(not(all(feature = "gas", feature = "bubbles")))]
        let _ = (s, resumed);
        #[cfg(feature = "gas")]
        let solutes = self.dissolved.as_ref().map(|d| d.laws());
        #[cfg(not(feature = "gas"))]
        let solutes = None;
        #[cfg(feature = "gas")]
        if let Some(d) = self.dissolved {
            scheme = scheme.with_transport(Box::new(d));
        }
        (scheme, solutes)
    }
}

/// The fluid with its wall guard (`FluidSystem::set_solid_walls`), on new
/// and resumed runs; a new run's fluid may not start inside a wall.
fn guarded<const D: usize>(
    s: &LoadedScene,
    mut fluid: FluidSystem<D>,
    resumed: bool,
) -> Result<FluidSystem<D>, AssembleError> {
    let fixed = guard_boxes::<D>(s, fluid.config.gravity);
    // A restored state is the guard's own (format 7 on): not checked, as
    // a phase may have placed a particle on a face since.
    if !resumed {
        check_no_fluid_inside(s, &fluid, &fixed)?;
    }
    fluid.set_solid_walls(fixed);
    Ok(fluid)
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
        let name = t.field();
        match transports.iter().find(|(n, _)| n == name.name()) {
            Some((_, bytes)) => t.load_state(bytes).map_err(state)?,
            None => {
                return Err(state(format!(
                    "the scene's `{name}` model has no saved state in the checkpoint"
                )));
            }
        }
    }
    for (name, _) in transports {
        if !scheme.transports.iter().any(|t| t.field().name() == name) {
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

/// A new run's heat fields: temperature and enthalpy.
fn set_initial_fields<const D: usize>(
    fluid: &mut FluidSystem<D>,
    tags: &InitialTags,
    conduction: Option<&ConductionEq7>,
) {
    if let Some(c) = conduction {
        c.set_initial_fields(
            &mut fluid.particles,
            &tags.temperature,
            &tags.solid_fraction,
            &tags.evolving,
            tags.wall_heat_flux.clone(),
        );
        // The gas reads the temperature as the heat model derives it.
        sph_fluid::ScalarTransport::<D>::update_derived(c, &mut fluid.particles);
    }
}

/// 1 on the particles of the free-slip `[[wall]]`s of a no-slip scene
/// (`fields::FREE_SLIP_WALL`, read by the viscous terms); absent when the
/// scene has none (`scene::free_slip_walls`), so it pays nothing.
fn set_free_slip_field<const D: usize>(
    s: &LoadedScene,
    fluid: &mut FluidSystem<D>,
    tags: &InitialTags,
) {
    if !crate::scene::free_slip_walls(&s.scene) {
        return;
    }
    let values = tags
        .free_slip
        .iter()
        .map(|&f| if f { 1.0 } else { 0.0 })
        .collect();
    fluid
        .particles
        .set_scalar(sph_fluid::fields::FREE_SLIP_WALL, values);
}

/// A resumed run's walls keep the scene's conditions: the checkpoint's
/// marks (by particle id) must be the ones the scene gives now.
fn check_free_slip_marks<const D: usize>(
    s: &LoadedScene,
    p: &Particles<D>,
    tags: &InitialTags,
) -> Result<(), AssembleError> {
    let marks = p.scalar(sph_fluid::fields::FREE_SLIP_WALL);
    let same = match (crate::scene::free_slip_walls(&s.scene), marks) {
        (false, None) => true,
        (true, Some(m)) => (0..p.len()).all(|a| {
            let want = tags.free_slip.get(p.id[a] as usize).copied();
            want == Some(m[a] > 0.0)
        }),
        _ => false,
    };
    if same {
        Ok(())
    } else {
        Err(AssembleError::State(
            "the checkpoint's particles mark other walls free-slip than the scene's \
             `wall_condition`s do (a wall's condition changed since it was written)"
                .into(),
        ))
    }
}

/// The pellet number of each particle (`BODY_FIELD`).
#[cfg(feature = "pellets")]
fn set_body_field<const D: usize>(fluid: &mut FluidSystem<D>, bodies: &[Body<D>])
where
    Space<D>: SceneDim<D>,
{
    if bodies.is_empty() {
        return;
    }
    let p = &mut fluid.particles;
    let bi = p.add_scalar(BODY_FIELD);
    for (k, b) in bodies.iter().enumerate() {
        for &id in &b.particle_ids {
            p.scalars.values_mut(bi)[id as usize] = (k + 1) as Real;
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
        .map(|m| m.heat.material())
        .collect();
    let melt_viscosity = s.scene.materials.iter().map(|m| m.viscosity).collect();
    Some(heat.conduction(thermal, melt_viscosity))
}

/// Thermal buoyancy as the scene configures it, or None (no [heat], no
/// material that expands, or no gravity).
fn buoyancy_of<const D: usize>(
    s: &LoadedScene,
    gravity: sph_fluid::Vector<D>,
) -> Result<Option<sph_fluid::heat::ThermalBuoyancy<D>>, AssembleError> {
    let Some(heat) = s.scene.heat.as_ref() else {
        return Ok(None);
    };
    let keys: Vec<_> = s.scene.materials.iter().map(|m| m.heat.clone()).collect();
    heat.buoyancy(&keys, gravity)
        .map_err(|e| AssembleError::Scene(s.invalid(&format!("heat.{}", e.key), e.reason)))
}

/// The continuum gas transport as the scene configures it, or None without [gas].
#[cfg(feature = "gas")]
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

/// The dissolved-gas transport as the scene configures it, or None without
/// [dissolved_gas].
#[cfg(feature = "gas")]
fn dissolved_of<const D: usize>(
    s: &LoadedScene,
    fluid: &FluidSystem<D>,
) -> Option<gas_continuum::DissolvedGas> {
    let spec = s.scene.dissolved_gas.as_ref()?;
    let keys: Vec<_> = s.scene.materials.iter().map(|m| m.solute.clone()).collect();
    Some(spec.transport(&fluid.config.materials, &keys))
}

/// The bubble phase of a scene with [bubbles]: its sources, the bath's
/// density and viscosity (the first fluid block's material), and the
/// solids it must stay out of (the tank's walls and the [[wall]] boxes).
#[cfg(feature = "bubbles")]
fn bubbles_of<const D: usize>(s: &LoadedScene, fluid: &FluidSystem<D>) -> Option<BubblePhase<D>> {
    let sc = &s.scene;
    let config = sc.bubbles.clone()?;
    // Beside the continuum gas, one gas temperature (scene check).
    #[cfg(feature = "gas")]
    let config = match &sc.gas {
        Some(g) => bubbles_dem::BubbleConfig {
            temperature: config.temperature.or(g.temperature),
            ..config
        },
        None => config,
    };
    let fc = &fluid.config;
    let bath = sc
        .fluid_blocks
        .first()
        .and_then(|b| fc.materials.iter().find(|m| m.name == b.material))
        .unwrap_or(&fc.materials[0]);
    let phase = BubblePhase::new(
        config,
        sc.bubble_sources.clone(),
        fc.gravity,
        bath.density,
        bath.viscosity,
    );
    Some(phase.with_solids(Box::new(wall_boxes::<D>(s, fc.gravity))))
}

/// A new run's fluid particles all lie outside the fixed walls (the
/// `[[wall]]` blocks displaced theirs: `particles::add_walls`; the scene
/// check refuses a block outside the tank), so that the wall guard never
/// piles a block onto a face in the first step. A second line behind the
/// scene check.
fn check_no_fluid_inside<const D: usize>(
    s: &LoadedScene,
    fluid: &FluidSystem<D>,
    walls: &sph_fluid::WallBoxes<D>,
) -> Result<(), AssembleError> {
    let p = &fluid.particles;
    let inside = (0..p.len()).find(|&a| {
        p.kind[a] == sph_fluid::ParticleKind::Fluid
            && walls.push_out(&mut p.position[a].clone(), |_| {})
    });
    match inside {
        Some(a) => Err(AssembleError::Scene(s.invalid(
            "fluid_block",
            format!(
                "a fluid particle at {:?} lies inside the tank's walls: the blocks must stay within the tank's `lo` and `hi`",
                p.position[a].as_slice()
            ),
        ))),
        None => Ok(()),
    }
}

/// The scene's solid boxes for the bubbles: the tank's walls (slabs outside
/// its inner faces, the open top left out) and each `[[wall]]`.
#[cfg(feature = "bubbles")]
fn wall_boxes<const D: usize>(
    s: &LoadedScene,
    gravity: sph_fluid::Vector<D>,
) -> sph_fluid::WallBoxes<D> {
    use sph_fluid::Vector;
    let sc = &s.scene;
    let v = |x: &[f64]| Vector::<D>::from_fn(|a, _| x[a]);
    let mut boxes = Vec::new();
    if let Some(t) = &sc.tank {
        let (lo, hi) = (v(&t.lo), v(&t.hi));
        // Slabs as thick as the tank is large, so a centre inside one
        // leaves by the inner face.
        let big = (hi - lo).max() + 1.0;
        let (periodic, open) = tank_faces(s, t, &gravity);
        for a in (0..D).filter(|&a| !periodic[a]) {
            let (mut below_lo, mut below_hi) = (lo.add_scalar(-big), hi.add_scalar(big));
            below_hi[a] = lo[a];
            boxes.push((below_lo, below_hi));
            if open != Some(a) {
                below_lo = lo.add_scalar(-big);
                below_lo[a] = hi[a];
                boxes.push((below_lo, hi.add_scalar(big)));
            }
        }
    }
    for w in &sc.walls {
        boxes.push((v(&w.lo), v(&w.hi)));
    }
    sph_fluid::WallBoxes { boxes }
}

/// The tank's periodic axes and its open face (the `hi` face of gravity's
/// main axis, with `open_top`), as `particles::add_walls` builds them.
fn tank_faces<const D: usize>(
    s: &LoadedScene,
    t: &crate::scene::TankSpec,
    gravity: &sph_fluid::Vector<D>,
) -> ([bool; D], Option<usize>) {
    let up = (gravity.norm() > 0.0).then(|| gravity.iamax());
    (
        particles::periodic::<D>(s),
        if t.open_top { up } else { None },
    )
}

/// The solids the wall guard keeps fluid out of
/// (`FluidSystem::set_solid_walls`): exactly the cells of the tank's wall
/// particles (`setup::add_tank`: `layers` thick, none on a periodic axis,
/// the open top open) and of each fixed `[[wall]]` (its lattice: `lo` plus
/// whole spacings, so a block whose size is no multiple of dx is guarded
/// where its particles are). Only the walls' own cells: fluid that splashed
/// over an open tank's rim falls past the walls' outside as before.
fn guard_boxes<const D: usize>(
    s: &LoadedScene,
    gravity: sph_fluid::Vector<D>,
) -> sph_fluid::WallBoxes<D> {
    use sph_fluid::Vector;
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    let v = |x: &[f64]| Vector::<D>::from_fn(|a, _| x[a]);
    let mut boxes = Vec::new();
    if let Some(t) = &sc.tank {
        let (lo, hi) = (v(&t.lo), v(&t.hi));
        let thick = particles::tank_layers(s, t) as f64 * dx;
        let (periodic, open) = tank_faces(s, t, &gravity);
        // A periodic axis wraps: the slabs span it whole.
        let big = (hi - lo).max() + 1.0;
        let (mut outer_lo, mut outer_hi) = (lo, hi);
        for a in 0..D {
            if periodic[a] {
                outer_lo[a] -= big;
                outer_hi[a] += big;
            } else {
                outer_lo[a] -= thick;
                if open != Some(a) {
                    outer_hi[a] += thick;
                }
            }
        }
        for a in (0..D).filter(|&a| !periodic[a]) {
            let mut below = outer_hi;
            below[a] = lo[a];
            boxes.push((outer_lo, below));
            if open != Some(a) {
                let mut above = outer_lo;
                above[a] = hi[a];
                boxes.push((above, outer_hi));
            }
        }
    }
    for w in &sc.walls {
        let moving = w
            .velocity
            .as_ref()
            .is_some_and(|u| u.iter().any(|&c| c != 0.0));
        if !moving {
            boxes.push(particles::wall_cells::<D>(&w.lo, &w.hi, dx));
        }
    }
    sph_fluid::WallBoxes { boxes }
}

/// The pellet phase (with its reaction) of a scene with pellets.
#[cfg(feature = "pellets")]
fn pellets_of<const D: usize>(
    s: &LoadedScene,
    bodies: Vec<Body<D>>,
    fluid: &FluidSystem<D>,
) -> Option<PelletPhase<D>>
where
    Space<D>: SceneDim<D>,
{
    use sph_kernels::with_kernel;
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
    let phase = with_kernel!(sc.particles.kernel(), K => phase.with_reaction::<K>(r.reaction(), reactive, ratio))
        .with_dissolved_fraction(r.dissolved_fraction.unwrap_or(0.0));
    // With heat, the rate takes the interface temperature.
    if sc.heat.is_none() {
        return Some(phase);
    }
    let conductivity = sc
        .materials
        .iter()
        .map(|m| {
            m.heat
                .conductivity
                .as_ref()
                .map(|k| k.nodes())
                .unwrap_or_default()
        })
        .collect();
    Some(phase.with_conductivity(conductivity))
}

/// Builds the scene's particles and models without running them (`pyro
/// check`): a one-line summary, or the first error (a pellet overlapping a
/// wall, a shape parry refuses, ...).
pub fn summary(s: &LoadedScene) -> Result<String, SceneError> {
    fn go<const D: usize>(s: &LoadedScene) -> Result<String, SceneError>
    where
        Space<D>: SceneDim<D>,
    {
        let sim = scheme::<D>(s)?;
        let p = &sim.fluid.particles;
        let count = |k: ParticleKind| p.kind.iter().filter(|&&x| x == k).count();
        #[cfg(feature = "pellets")]
        let bodies = sim
            .get::<PelletPhase<D>>()
            .map_or(&[][..], |ph| &ph.bodies[..]);
        #[cfg(not(feature = "pellets"))]
        let bodies: &[(Real, Real)] = &[];
        let mass_check = bodies
            .iter()
            .map(body_mass_error)
            .fold(None, |m: Option<Real>, e| Some(m.map_or(e, |m| m.max(e))))
            .map(|e| format!(" (sampled mass within {:.2} % of parry's exact)", 100.0 * e))
            .unwrap_or_default();
        Ok(format!(
            "{} particles: {} fluid, {} wall, {} in {} pellet(s){mass_check}; kernel {} at h = {} dx; models: {}",
            p.len(),
            count(ParticleKind::Fluid),
            count(ParticleKind::Boundary),
            count(ParticleKind::Rigid),
            bodies.len(),
            serde_json::to_value(s.scene.particles.kernel())
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            s.scene.particles.smoothing_ratio,
            sim.models().join(", ")
        ))
    }
    crate::dimension::dispatch!(s.scene.dimension, D => go::<D>(s))
}

/// |sampled mass / parry's exact mass - 1| of a pellet.
#[cfg(feature = "pellets")]
fn body_mass_error<const D: usize>(b: &Body<D>) -> Real
where
    Space<D>: SceneDim<D>,
{
    (b.mass / b.exact_mass - 1.0).abs()
}

/// (sampled, exact) mass: no pellets exist in this build.
#[cfg(not(feature = "pellets"))]
fn body_mass_error(b: &(Real, Real)) -> Real {
    (b.0 / b.1 - 1.0).abs()
}
