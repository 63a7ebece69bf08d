//! Physical validation of a parsed scene: the shared keys, each model's own
//! `validate` (its errors prefixed with its section), and the checks that
//! span models.

use super::{LoadedScene, ProbeQuantity, SceneError};
use sph_fluid::ConfigError;
use sph_fluid::WallCondition;

/// A model's `ConfigError`, its key under `section`, as a scene error.
fn model_error(s: &LoadedScene, section: &str) -> impl Fn(ConfigError) -> SceneError {
    move |e| {
        let e = if section.is_empty() {
            e
        } else {
            e.within(section)
        };
        s.invalid(&e.key, e.reason)
    }
}

fn finite_positive(s: &LoadedScene, key: &str, v: f64, what: &str) -> Result<(), SceneError> {
    sph_fluid::config::finite_positive(key, v, what).map_err(model_error(s, ""))
}

fn vector(s: &LoadedScene, key: &str, v: &[f64]) -> Result<(), SceneError> {
    sph_fluid::config::vector(key, v, s.scene.dimension).map_err(model_error(s, ""))
}

fn boxed(s: &LoadedScene, key: &str, lo: &[f64], hi: &[f64]) -> Result<(), SceneError> {
    sph_fluid::config::boxed(key, lo, hi, s.scene.dimension).map_err(model_error(s, ""))
}

fn material_known(s: &LoadedScene, key: &str, name: &str) -> Result<(), SceneError> {
    if s.scene.materials.iter().any(|m| m.name == name) {
        Ok(())
    } else {
        let known: Vec<&str> = s.scene.materials.iter().map(|m| m.name.as_str()).collect();
        Err(s.invalid(
            key,
            format!("unknown material `{name}`; defined: {known:?}"),
        ))
    }
}

/// Every check that does not need the particles built: the shared keys
/// section by section, then each model's.
pub fn validate(s: &LoadedScene) -> Result<(), SceneError> {
    validate_particles_and_physics(s)?;
    validate_time(s)?;
    validate_output(s)?;
    validate_materials(s)?;
    validate_blocks_and_walls(s)?;
    validate_heat(s)?;
    validate_domain(s)?;
    validate_probes(s)?;
    validate_pellets(s)?;
    super::sizes::validate(s)?;
    validate_gas(s)?;
    #[cfg(feature = "gas")]
    validate_dissolved_gas(s)?;
    validate_reaction(s)?;
    validate_bubbles(s)?;
    validate_snapshots(s)
}

/// `[bubbles]` and `[[bubble_source]]`.
#[cfg(feature = "bubbles")]
fn validate_bubbles(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let Some(bubbles) = &sc.bubbles else {
        if !sc.bubble_sources.is_empty() {
            return Err(s.invalid(
                "bubble_source",
                "a [[bubble_source]] needs the [bubbles] model",
            ));
        }
        return Ok(());
    };
    bubbles.validate().map_err(model_error(s, "bubbles"))?;
    if let Some(fines) = &bubbles.fines {
        fines
            .validate(sc.dimension)
            .map_err(model_error(s, "bubbles.fines"))?;
    }
    // The bath's smallest extent: no bubble is born larger.
    let smallest = sc
        .fluid_blocks
        .iter()
        .flat_map(|b| b.lo.iter().zip(&b.hi).map(|(l, h)| h - l))
        .fold(f64::INFINITY, f64::min);
    for (i, src) in sc.bubble_sources.iter().enumerate() {
        src.validate(sc.dimension)
            .map_err(model_error(s, &format!("bubble_source[{i}]")))?;
        if !(src.diameter >= bubbles.min_diameter && src.diameter < smallest) {
            return Err(s.invalid(
                &format!("bubble_source[{i}].diameter"),
                format!(
                    "{} m must lie between bubbles.min_diameter ({} m) and the bath's smallest extent ({smallest} m)",
                    src.diameter, bubbles.min_diameter
                ),
            ));
        }
    }
    if sc.gas.is_some() {
        validate_both_gas_models(s, bubbles)?;
    } else if bubbles.from_continuum.is_some() {
        return Err(s.invalid(
            "bubbles.from_continuum",
            "the bubbles take their gas from the continuum gas model: add [gas]",
        ));
    }
    if bubbles.two_way && sc.physics.shifting.is_some() {
        return Err(s.invalid(
            "physics.shifting",
            "particle shifting would pack the particles that carry bubbles' volume back to \
             the liquid's spacing; it cannot run with two-way [bubbles]",
        ));
    }
    if bubbles.mass_transfer {
        validate_mass_transfer(s)?;
    }
    Ok(())
}

/// The continuum gas and the bubbles in one bath: one gas, at one ambient
/// pressure and (without [heat]) one temperature, so a mole handed from
/// one to the other keeps its volume.
#[cfg(all(feature = "bubbles", feature = "gas"))]
fn validate_both_gas_models(
    s: &LoadedScene,
    bubbles: &bubbles_dem::BubbleConfig,
) -> Result<(), SceneError> {
    let Some(gas) = &s.scene.gas else {
        return Ok(());
    };
    if bubbles.ambient_pressure != gas.ambient_pressure {
        return Err(s.invalid(
            "bubbles.ambient_pressure",
            format!(
                "{} Pa differs from gas.ambient_pressure ({} Pa): one bath has one pressure above it",
                bubbles.ambient_pressure, gas.ambient_pressure
            ),
        ));
    }
    if let (None, Some(tb), Some(tg)) = (&s.scene.heat, bubbles.temperature, gas.temperature)
        && tb != tg
    {
        return Err(s.invalid(
            "bubbles.temperature",
            format!(
                "{tb} K differs from gas.temperature ({tg} K): leave it out and the bubbles take the gas's"
            ),
        ));
    }
    if bubbles.from_continuum.is_some() && bubbles.max_fraction <= gas.max_fraction {
        return Err(s.invalid(
            "bubbles.max_fraction",
            format!(
                "{} must exceed gas.max_fraction ({}): the hand-over's bubbles are born where the \
                 continuum fills the bath to its cap, and would find no room",
                bubbles.max_fraction, gas.max_fraction
            ),
        ));
    }
    Ok(())
}

#[cfg(all(feature = "bubbles", not(feature = "gas")))]
fn validate_both_gas_models(
    _s: &LoadedScene,
    _bubbles: &bubbles_dem::BubbleConfig,
) -> Result<(), SceneError> {
    Ok(())
}

/// Bubbles that grow from the dissolved gas need it, and a saturation law
/// for the bath they grow in.
#[cfg(all(feature = "bubbles", feature = "gas"))]
fn validate_mass_transfer(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if sc.dissolved_gas.is_none() {
        return Err(s.invalid(
            "bubbles.mass_transfer",
            "bubbles grow from the gas dissolved in the bath: add the [dissolved_gas] model",
        ));
    }
    let with_law = |name: &str| {
        sc.materials
            .iter()
            .find(|m| m.name == name)
            .is_some_and(|m| m.solute.solubility.is_some())
    };
    if !sc.fluid_blocks.iter().any(|b| with_law(&b.material)) {
        return Err(s.invalid(
            "bubbles.mass_transfer",
            "no [[fluid_block]]'s material has a `solubility`: without a saturation law a \
             bubble neither grows nor dissolves",
        ));
    }
    let nucleating = sc.bubbles.as_ref().is_some_and(|b| b.nucleation.is_some());
    if nucleating
        && sc.heat.is_none()
        && sc.bubbles.as_ref().is_some_and(|b| b.temperature.is_none())
    {
        return Err(s.invalid(
            "bubbles.temperature",
            "a bubble born on a surface needs the gas temperature: give it, or a [heat] model",
        ));
    }
    Ok(())
}

#[cfg(all(feature = "bubbles", not(feature = "gas")))]
fn validate_mass_transfer(s: &LoadedScene) -> Result<(), SceneError> {
    Err(not_built(s, "bubbles.mass_transfer", "gas"))
}

#[cfg(not(feature = "bubbles"))]
fn validate_bubbles(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if sc.bubbles.is_some() {
        return Err(not_built(s, "bubbles", "bubbles"));
    }
    if !sc.bubble_sources.is_empty() {
        return Err(not_built(s, "bubble_source", "bubbles"));
    }
    Ok(())
}

/// `dimension`, `name`, `[particles]` and `[physics]`.
fn validate_particles_and_physics(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if sc.dimension != 2 && sc.dimension != 3 {
        return Err(s.invalid("dimension", format!("must be 2 or 3, got {}", sc.dimension)));
    }
    // The name is a folder under out/: it must stay there.
    let name = sc.name.trim();
    if name.is_empty()
        || name == "."
        || name == ".."
        || sc.name.contains(['/', '\\'])
        || sc.name.chars().any(char::is_control)
    {
        return Err(s.invalid(
            "name",
            "must be a non-empty name without path separators or control characters, not `.` or `..`",
        ));
    }
    let dx = sc.particles.spacing;
    finite_positive(s, "particles.spacing", dx, "the particle spacing")?;
    let ratio = sc.particles.smoothing_ratio;
    if !(ratio.is_finite() && (1.0..=3.0).contains(&ratio)) {
        return Err(s.invalid(
            "particles.smoothing_ratio",
            format!("h/dx must lie in [1, 3], got {ratio}"),
        ));
    }
    if let Some(g) = &sc.physics.gravity {
        vector(s, "physics.gravity", g)?;
    }
    if let Some(xi) = sc.physics.viscous_factor {
        finite_positive(s, "physics.viscous_factor", xi, "the viscous factor")?;
    }
    let delta = sc.physics.density_diffusion.delta;
    if !(delta.is_finite() && (0.0..=1.0).contains(&delta)) {
        return Err(s.invalid(
            "physics.density_diffusion.delta",
            format!("must lie in [0, 1], got {delta}"),
        ));
    }
    if let Some(split) = sc.physics.hydrostatic_split.map(|h| h.fraction)
        && !(split.is_finite() && (0.0..=1.0).contains(&split))
    {
        return Err(s.invalid(
            "physics.hydrostatic_split.fraction",
            format!("must lie in [0, 1] (0: off), got {split}"),
        ));
    }
    if let Some(sh) = &sc.physics.shifting {
        finite_positive(
            s,
            "physics.shifting.coefficient",
            sh.coefficient,
            "the shifting coefficient",
        )?;
        if !(sh.free_surface_threshold.is_finite()
            && (0.0..=1.0).contains(&sh.free_surface_threshold))
        {
            return Err(s.invalid(
                "physics.shifting.free_surface_threshold",
                "must lie in [0, 1]",
            ));
        }
    }
    Ok(())
}

/// `[time]`.
fn validate_time(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let t = &sc.time;
    finite_positive(s, "time.end", t.end, "the end time")?;
    finite_positive(s, "time.cfl", t.cfl, "the Courant number")?;
    if t.cfl > 1.0 {
        return Err(s.invalid(
            "time.cfl",
            format!("a Courant number above 1 is unstable, got {}", t.cfl),
        ));
    }
    finite_positive(
        s,
        "time.viscous_number",
        t.viscous_number,
        "the viscous number",
    )?;
    finite_positive(s, "time.force_number", t.force_number, "the force number")?;
    finite_positive(s, "time.dt_min", t.dt_min, "the time-step floor")?;
    if let Some(m) = t.dt_max {
        finite_positive(s, "time.dt_max", m, "the time-step ceiling")?;
        if m < t.dt_min {
            return Err(s.invalid(
                "time.dt_max",
                "the ceiling is below the floor `time.dt_min`",
            ));
        }
    }
    finite_positive(
        s,
        "time.max_density_deviation",
        t.max_density_deviation,
        "the density-deviation limit",
    )?;
    Ok(())
}

/// `[output]`'s intervals.
fn validate_output(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let o = &sc.output;
    for (key, v) in [
        ("output.interval", o.interval),
        ("output.checkpoint_interval", o.checkpoint_interval),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(s.invalid(
                key,
                format!("must be zero or a positive time in s, got {v}"),
            ));
        }
    }
    if let Some(v) = o.diagnostics_interval
        && !(v.is_finite() && v >= 0.0)
    {
        return Err(s.invalid(
            "output.diagnostics_interval",
            format!("must be zero or positive, got {v}"),
        ));
    }
    Ok(())
}

/// `[[material]]`: the fluid keys (each model checks its own).
fn validate_materials(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if sc.materials.is_empty() {
        return Err(s.invalid("material", "at least one [[material]] is required"));
    }
    for (i, m) in sc.materials.iter().enumerate() {
        let k = |f: &str| format!("material[{i}].{f}");
        finite_positive(s, &k("density"), m.density, "density")?;
        finite_positive(s, &k("sound_speed"), m.sound_speed, "the sound speed")?;
        finite_positive(s, &k("gamma"), m.gamma, "the Tait exponent")?;
        if !(m.viscosity.is_finite() && m.viscosity >= 0.0) {
            return Err(s.invalid(
                &k("viscosity"),
                format!("must be zero or positive (Pa s), got {}", m.viscosity),
            ));
        }
        if !(m.background_pressure.is_finite() && m.background_pressure >= 0.0) {
            return Err(s.invalid(
                &k("background_pressure"),
                format!(
                    "must be zero or positive (Pa), got {}",
                    m.background_pressure
                ),
            ));
        }
        if let Some(c) = m.cavitation_pressure
            && !c.is_finite()
        {
            return Err(s.invalid(
                &k("cavitation_pressure"),
                format!("must be a finite pressure in Pa, got {c}"),
            ));
        }
        if sc.materials[..i].iter().any(|o| o.name == m.name) {
            return Err(s.invalid(
                &k("name"),
                format!("material `{}` is defined twice", m.name),
            ));
        }
    }
    Ok(())
}

/// `[[fluid_block]]`, `[tank]` and `[[wall]]` geometry.
fn validate_blocks_and_walls(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    if sc.fluid_blocks.is_empty() && sc.pellets.is_empty() && sc.pellet_packings.is_empty() {
        return Err(s.invalid(
            "fluid_block",
            "at least one [[fluid_block]] (or, for a scene of pellets alone, a [[pellet]]) is required",
        ));
    }
    for (i, b) in sc.fluid_blocks.iter().enumerate() {
        let key = format!("fluid_block[{i}]");
        boxed(s, &key, &b.lo, &b.hi)?;
        material_known(s, &format!("{key}.material"), &b.material)?;
        if let Some(v) = &b.velocity {
            vector(s, &format!("{key}.velocity"), v)?;
        }
        if (0..sc.dimension).any(|a| b.hi[a] - b.lo[a] < dx) {
            return Err(s.invalid(
                &format!("{key}.hi"),
                format!("the block is thinner than one particle spacing ({dx} m)"),
            ));
        }
    }
    if let Some(tk) = &sc.tank {
        boxed(s, "tank", &tk.lo, &tk.hi)?;
        if let Some(m) = &tk.material {
            material_known(s, "tank.material", m)?;
        }
        if tk.layers == Some(0) {
            return Err(s.invalid("tank.layers", "a wall needs at least one layer"));
        }
        for (i, b) in sc.fluid_blocks.iter().enumerate() {
            if (0..sc.dimension).any(|a| b.lo[a] < tk.lo[a] - 1e-12 || b.hi[a] > tk.hi[a] + 1e-12) {
                return Err(s.invalid(
                    &format!("fluid_block[{i}].lo"),
                    "the fluid block reaches outside the tank",
                ));
            }
        }
    }
    for (i, w) in sc.walls.iter().enumerate() {
        let key = format!("wall[{i}]");
        boxed(s, &key, &w.lo, &w.hi)?;
        if let Some(v) = &w.velocity {
            vector(s, &format!("{key}.velocity"), v)?;
        }
        if let Some(m) = &w.material {
            material_known(s, &format!("{key}.material"), m)?;
        }
        if w.wall_condition == Some(WallCondition::NoSlip)
            && sc.physics.wall_condition == WallCondition::FreeSlip
        {
            return Err(s.invalid(
                &format!("{key}.wall_condition"),
                "a no-slip wall in a scene whose `physics.wall_condition` is \"free_slip\" is not \
                 supported: make the scene no-slip and give the free-slip walls \
                 `wall_condition = \"free_slip\"`",
            ));
        }
    }
    Ok(())
}

/// `physics.flow`, `[domain]` and what holds the fluid.
fn validate_domain(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    let ratio = sc.particles.smoothing_ratio;
    if !sc.physics.flow && sc.time.dt_max.is_none() {
        return Err(s.invalid(
            "time.dt_max",
            "a scene with `physics.flow = false` needs `time.dt_max` (the step, s)",
        ));
    }
    let periodic_any = sc
        .domain
        .as_ref()
        .is_some_and(|d| d.periodic.iter().any(|&p| p));
    if let Some(d) = &sc.domain {
        boxed(s, "domain", &d.lo, &d.hi)?;
        if !d.periodic.is_empty() && d.periodic.len() != sc.dimension {
            return Err(s.invalid(
                "domain.periodic",
                format!("expected {} flags, got {}", sc.dimension, d.periodic.len()),
            ));
        }
        let support = 2.0 * ratio * dx;
        for (a, &p) in d.periodic.iter().enumerate() {
            if p && d.hi[a] - d.lo[a] < 3.0 * support {
                return Err(s.invalid(
                    "domain.hi",
                    format!(
                        "periodic axis {a} is {} m long; it must hold at least three kernel supports ({} m)",
                        d.hi[a] - d.lo[a],
                        3.0 * support
                    ),
                ));
            }
        }
        for (i, b) in sc.fluid_blocks.iter().enumerate() {
            if (0..sc.dimension).any(|a| b.lo[a] < d.lo[a] - 1e-12 || b.hi[a] > d.hi[a] + 1e-12) {
                return Err(s.invalid(
                    &format!("fluid_block[{i}].lo"),
                    "the fluid block reaches outside the domain",
                ));
            }
        }
    } else if periodic_any {
        unreachable!("periodic flags live in [domain]");
    }
    if sc.tank.is_none()
        && sc.walls.is_empty()
        && !periodic_any
        && sc
            .physics
            .gravity
            .as_ref()
            .is_some_and(|g| g.iter().any(|&x| x != 0.0))
    {
        return Err(s.invalid(
            "tank",
            "a scene with gravity needs a [tank], [[wall]]s or periodic axes to hold the fluid",
        ));
    }
    Ok(())
}

/// `[[probe]]`.
fn validate_probes(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    for (i, p) in sc.probes.iter().enumerate() {
        let key = format!("probe[{i}]");
        match p.quantity {
            ProbeQuantity::Front => {
                if p.axis.is_none_or(|a| a >= sc.dimension) {
                    return Err(s.invalid(
                        &format!("{key}.axis"),
                        "a `front` probe needs `axis` (0 = x)",
                    ));
                }
            }
            q => {
                let Some(pos) = &p.position else {
                    return Err(s.invalid(
                        &format!("{key}.position"),
                        format!("a `{q:?}` probe needs `position`"),
                    ));
                };
                vector(s, &format!("{key}.position"), pos)?;
                if q == ProbeQuantity::Velocity && p.axis.is_none_or(|a| a >= sc.dimension) {
                    return Err(s.invalid(
                        &format!("{key}.axis"),
                        "a `velocity` probe needs the component `axis`",
                    ));
                }
            }
        }
        if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
            return Err(s.invalid(
                &format!("{key}.name"),
                "a probe name must be non-empty with no commas or quotes",
            ));
        }
    }
    Ok(())
}

/// [gas], [[gas_source]] and the blocks' `gas_fraction`.
#[cfg(feature = "gas")]
fn validate_gas(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let Some(gas) = &sc.gas else {
        if !sc.gas_sources.is_empty() {
            return Err(s.invalid("gas_source", "a [[gas_source]] needs the [gas] model"));
        }
        if let Some(i) = sc
            .fluid_blocks
            .iter()
            .position(|b| b.gas.gas_fraction.is_some())
        {
            return Err(s.invalid(
                &format!("fluid_block[{i}].gas_fraction"),
                "an initial gas fraction needs the [gas] model",
            ));
        }
        return Ok(());
    };
    gas.validate(sc.heat.is_some())
        .map_err(model_error(s, "gas"))?;
    let g = sc.physics.gravity.as_deref().unwrap_or(&[]);
    if !g.iter().any(|&x| x != 0.0) {
        return Err(s.invalid(
            "physics.gravity",
            "the gas model needs gravity: the gas slips upward against it",
        ));
    }
    if sc.physics.shifting.is_some() {
        return Err(s.invalid(
            "physics.shifting",
            "particle shifting would pack gassy (swollen) particles back to the liquid's spacing; it cannot run with [gas]",
        ));
    }
    for (i, b) in sc.fluid_blocks.iter().enumerate() {
        if let Some(e) = b.gas.gas_fraction {
            gas.validate_fraction(e)
                .map_err(|reason| s.invalid(&format!("fluid_block[{i}].gas_fraction"), reason))?;
        }
    }
    for (i, src) in sc.gas_sources.iter().enumerate() {
        src.validate(sc.dimension)
            .map_err(model_error(s, &format!("gas_source[{i}]")))?;
    }
    Ok(())
}

/// [reaction]: a rate law with its constants, on pellets that exist.
#[cfg(feature = "pellets")]
fn validate_reaction(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let Some(r) = &sc.reaction else {
        return Ok(());
    };
    if sc.pellets.is_empty() && sc.pellet_packings.is_empty() {
        return Err(s.invalid(
            "reaction",
            "a [reaction] needs pellets ([[pellet]] or [[pellet_packing]])",
        ));
    }
    r.validate().map_err(model_error(s, "reaction"))?;
    if r.rate_law().ok() == Some(rigid_pellets::RateLawKind::Arrhenius) && sc.heat.is_none() {
        return Err(s.invalid(
            "reaction",
            "an arrhenius rate needs the pellets' temperature: add [heat]",
        ));
    }
    if let Some(ms) = &r.materials {
        for (i, m) in ms.iter().enumerate() {
            material_known(s, &format!("reaction.materials[{i}]"), m)?;
        }
    }
    if r.dissolved_fraction.is_some_and(|f| f > 0.0) && sc.dissolved_gas.is_none() {
        return Err(s.invalid(
            "reaction.dissolved_fraction",
            "gas dissolved in the bath needs the [dissolved_gas] model",
        ));
    }
    Ok(())
}

/// Pellet keys that need no geometry (shapes and overlaps are checked when
/// the particles are built, also by `pyro check`).
#[cfg(feature = "pellets")]
fn validate_pellets(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    // A pellet's temperature is needed with [heat] and ignored without.
    let temperature = |key: &str, t: &sph_fluid::heat::InitialTemperatureKeys| match sc.heat {
        Some(_) => t.validate(true, "pellet").map_err(model_error(s, key)),
        None => Ok(()),
    };
    // Each entry's own keys are the model's (`rigid_pellets::keys`); the
    // material and the temperature span tables.
    let dim = sc.dimension;
    for (i, p) in sc.pellets.iter().enumerate() {
        let key = format!("pellet[{i}]");
        p.validate(dim).map_err(model_error(s, &key))?;
        material_known(s, &format!("{key}.material"), &p.material)?;
        temperature(&key, &p.heat)?;
    }
    for (i, p) in sc.pellet_packings.iter().enumerate() {
        let key = format!("pellet_packing[{i}]");
        p.validate(dim).map_err(model_error(s, &key))?;
        material_known(s, &format!("{key}.material"), &p.material)?;
        temperature(&key, &p.heat)?;
    }
    if let Some(set) = &sc.pellet_settings {
        set.validate().map_err(model_error(s, "pellets"))?;
    }
    Ok(())
}

/// Whether the scene's bubbles are two-way and take the continuum's held
/// gas (both false without the bubble model built).
#[cfg(feature = "bubbles")]
fn bubble_fields(s: &LoadedScene) -> (bool, bool) {
    s.scene
        .bubbles
        .as_ref()
        .map_or((false, false), |b| (b.two_way, b.from_continuum.is_some()))
}

#[cfg(not(feature = "bubbles"))]
fn bubble_fields(_s: &LoadedScene) -> (bool, bool) {
    (false, false)
}

/// Whether some `[[wall]]` is free-slip in a no-slip scene (the
/// `free_slip_wall` field marks its particles).
pub(crate) fn free_slip_walls(sc: &super::Scene) -> bool {
    sc.physics.wall_condition == WallCondition::NoSlip
        && sc
            .walls
            .iter()
            .any(|w| w.wall_condition == Some(WallCondition::FreeSlip))
}

/// A snapshot field the run will carry: one of the fluid's own, or a model
/// field (`sph_fluid::fields`) of a model the scene has.
fn snapshot_field_known(s: &LoadedScene, field: &str) -> Result<(), SceneError> {
    use sph_fluid::fields;
    let sc = &s.scene;
    let own = ["speed", "pressure", "density", "kind", "material"];
    let (two_way_bubbles, hand_over) = bubble_fields(s);
    let has = |model: &str| match (model, field) {
        // The parts exist only where both gas models share the fraction.
        (_, "gas_fraction_continuum" | "gas_fraction_bubbles") => {
            sc.gas.is_some() && two_way_bubbles
        }
        (_, "gas_excess") => sc.gas.is_some() && hand_over,
        ("heat", _) => sc.heat.is_some(),
        ("gas", _) => sc.gas.is_some() || (field == "gas_fraction" && sc.bubbles.is_some()),
        ("pellets", _) => !sc.pellets.is_empty() || !sc.pellet_packings.is_empty(),
        ("dissolved_gas", _) => sc.dissolved_gas.is_some(),
        ("free_slip_walls", _) => free_slip_walls(sc),
        _ => false,
    };
    let model_field = fields::find(field);
    if own.contains(&field) || model_field.is_some_and(|f| has(f.model)) {
        return Ok(());
    }
    let needs = model_field.map_or(String::new(), |f| {
        format!(" (it needs the {} model)", f.model)
    });
    Err(s.invalid(
        "output.snapshots.field",
        format!(
            "this run carries no field `{field}`{needs}; fields: {}, and the models' ({})",
            own.join(", "),
            fields::ALL
                .iter()
                .map(|f| f.name)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ))
}

/// [dissolved_gas], the materials' `gas_diffusivity` and `solubility`, and
/// the blocks' `dissolved_gas`; none of them without the section.
#[cfg(feature = "gas")]
fn validate_dissolved_gas(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let Some(dg) = &sc.dissolved_gas else {
        return no_dissolved_gas_keys(s);
    };
    for (i, m) in sc.materials.iter().enumerate() {
        m.solute
            .validate()
            .map_err(model_error(s, &format!("material[{i}]")))?;
    }
    let any_solubility = sc.materials.iter().any(|m| m.solute.solubility.is_some());
    dg.validate(sc.heat.is_some(), any_solubility)
        .map_err(model_error(s, "dissolved_gas"))?;
    // Only a material with a diffusivity carries dissolved gas: a key that
    // gives gas to, or a law for, one without would be silently unused.
    let carries = |name: &str| {
        sc.materials
            .iter()
            .find(|m| m.name == name)
            .is_some_and(|m| m.solute.gas_diffusivity.is_some_and(|d| d > 0.0))
    };
    if let Some(i) = sc.materials.iter().position(|m| {
        m.solute.solubility.is_some() && !m.solute.gas_diffusivity.is_some_and(|d| d > 0.0)
    }) {
        return Err(s.invalid(
            &format!("material[{i}].solubility"),
            "a solubility needs the material's `gas_diffusivity` > 0 (a material without one carries no dissolved gas)",
        ));
    }
    if !sc.fluid_blocks.iter().any(|b| carries(&b.material)) {
        return Err(s.invalid(
            "dissolved_gas",
            "no [[fluid_block]]'s material has a `gas_diffusivity` > 0: the bath would carry no dissolved gas",
        ));
    }
    if let Some(i) = sc
        .fluid_blocks
        .iter()
        .position(|b| b.gas.dissolved_gas.is_some_and(|c| c > 0.0) && !carries(&b.material))
    {
        return Err(s.invalid(
            &format!("fluid_block[{i}].dissolved_gas"),
            "the block's material has no `gas_diffusivity` > 0, so it carries no dissolved gas",
        ));
    }
    // The reaction hands its dissolved share to every bath particle beside
    // a pellet: each block's material must carry it.
    #[cfg(feature = "pellets")]
    if sc
        .reaction
        .as_ref()
        .is_some_and(|r| r.dissolved_fraction.is_some_and(|f| f > 0.0))
        && let Some(i) = sc.fluid_blocks.iter().position(|b| !carries(&b.material))
    {
        return Err(s.invalid(
            "reaction.dissolved_fraction",
            format!(
                "fluid_block[{i}]'s material has no `gas_diffusivity` > 0: the dissolved gas put there would not be carried"
            ),
        ));
    }
    for (i, b) in sc.fluid_blocks.iter().enumerate() {
        if let Some(c) = b.gas.dissolved_gas {
            gas_continuum::DissolvedGasConfig::validate_concentration(c)
                .map_err(|reason| s.invalid(&format!("fluid_block[{i}].dissolved_gas"), reason))?;
        }
    }
    Ok(())
}

/// Without [dissolved_gas], no material or block may give a dissolved-gas
/// key (it would be silently unused).
#[cfg(feature = "gas")]
fn no_dissolved_gas_keys(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if let Some(i) = sc.materials.iter().position(|m| m.solute.any()) {
        let key = if sc.materials[i].solute.gas_diffusivity.is_some() {
            "gas_diffusivity"
        } else {
            "solubility"
        };
        return Err(s.invalid(
            &format!("material[{i}].{key}"),
            "a dissolved-gas property needs the [dissolved_gas] model",
        ));
    }
    if let Some(i) = sc
        .fluid_blocks
        .iter()
        .position(|b| b.gas.dissolved_gas.is_some())
    {
        return Err(s.invalid(
            &format!("fluid_block[{i}].dissolved_gas"),
            "an initial dissolved gas needs the [dissolved_gas] model",
        ));
    }
    Ok(())
}

/// A build without a model refuses the scene that names it.
#[cfg(not(all(feature = "gas", feature = "pellets", feature = "bubbles")))]
fn not_built(s: &LoadedScene, key: &str, feature: &str) -> SceneError {
    s.invalid(
        key,
        format!(
            "this pyro was built without the `{feature}` model (cargo feature `{feature}` of pyro-driver)"
        ),
    )
}

#[cfg(not(feature = "gas"))]
fn validate_gas(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if sc.gas.is_some() {
        return Err(not_built(s, "gas", "gas"));
    }
    if !sc.gas_sources.is_empty() {
        return Err(not_built(s, "gas_source", "gas"));
    }
    if let Some(i) = sc
        .fluid_blocks
        .iter()
        .position(|b| b.gas.gas_fraction.is_some())
    {
        return Err(not_built(
            s,
            &format!("fluid_block[{i}].gas_fraction"),
            "gas",
        ));
    }
    // The dissolved gas is the same feature's.
    if sc.dissolved_gas.is_some() {
        return Err(not_built(s, "dissolved_gas", "gas"));
    }
    if let Some(i) = sc.materials.iter().position(|m| m.solute.any()) {
        return Err(not_built(s, &format!("material[{i}]"), "gas"));
    }
    if let Some(i) = sc
        .fluid_blocks
        .iter()
        .position(|b| b.gas.dissolved_gas.is_some())
    {
        return Err(not_built(
            s,
            &format!("fluid_block[{i}].dissolved_gas"),
            "gas",
        ));
    }
    Ok(())
}

#[cfg(not(feature = "pellets"))]
fn validate_pellets(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    if !sc.pellets.is_empty() {
        return Err(not_built(s, "pellet", "pellets"));
    }
    if !sc.pellet_packings.is_empty() {
        return Err(not_built(s, "pellet_packing", "pellets"));
    }
    if sc.pellet_settings.is_some() {
        return Err(not_built(s, "pellets", "pellets"));
    }
    Ok(())
}

#[cfg(not(feature = "pellets"))]
fn validate_reaction(s: &LoadedScene) -> Result<(), SceneError> {
    match s.scene.reaction {
        Some(_) => Err(not_built(s, "reaction", "pellets")),
        None => Ok(()),
    }
}

fn validate_snapshots(s: &LoadedScene) -> Result<(), SceneError> {
    let Some(snap) = &s.scene.output.snapshots else {
        return Ok(());
    };
    if let Some(c) = &snap.colormap {
        c.parse::<crate::output::snapshot::Colormap>()
            .map_err(|e| s.invalid("output.snapshots.colormap", e.to_string()))?;
    }
    if snap.width == 0 || snap.width > 8192 {
        return Err(s.invalid(
            "output.snapshots.width",
            format!("must lie in 1..=8192 pixels, got {}", snap.width),
        ));
    }
    if let Some([a, b]) = snap.range
        && !(a.is_finite() && b.is_finite() && a < b)
    {
        return Err(s.invalid(
            "output.snapshots.range",
            format!("needs finite min < max, got [{a}, {b}]"),
        ));
    }
    if let Some(a) = snap.view_axis
        && (s.scene.dimension != 3 || a > 2)
    {
        return Err(s.invalid("output.snapshots.view_axis", "a 3D scene's axis: 0, 1 or 2"));
    }
    if let Some(field) = snap.field.as_deref() {
        snapshot_field_known(s, field)?;
    }
    if s.scene.heat.is_none() && snap.field.as_deref() == Some("temperature") {
        return Err(s.invalid("output.snapshots.field", "`temperature` needs [heat]"));
    }
    if s.scene.gas.is_none()
        && s.scene.bubbles.is_none()
        && snap.field.as_deref() == Some("gas_fraction")
    {
        return Err(s.invalid(
            "output.snapshots.field",
            "`gas_fraction` needs [gas] or [bubbles]",
        ));
    }
    Ok(())
}

/// Heat keys: the section's, each material's, block's and wall's (the
/// model's own checks, `sph_fluid::heat`), and none of them without [heat].
fn validate_heat(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let with_heat = sc.heat.is_some();
    for (i, b) in sc.fluid_blocks.iter().enumerate() {
        b.heat
            .validate(with_heat)
            .map_err(model_error(s, &format!("fluid_block[{i}]")))?;
    }
    let Some(h) = &sc.heat else {
        if let Some(i) = sc
            .materials
            .iter()
            .position(|m| m.heat.thermal_expansion.is_some())
        {
            return Err(s.invalid(
                &format!("material[{i}].thermal_expansion"),
                "thermal buoyancy needs the temperature: add [heat]",
            ));
        }
        return Ok(());
    };
    h.validate().map_err(model_error(s, "heat"))?;
    for (i, m) in sc.materials.iter().enumerate() {
        m.heat
            .validate()
            .map_err(model_error(s, &format!("material[{i}]")))?;
    }
    let keys: Vec<_> = sc.materials.iter().map(|m| m.heat.clone()).collect();
    h.buoyancy::<1>(&keys, sph_fluid::Vector::<1>::new(1.0))
        .map_err(model_error(s, "heat"))?;
    if let Some(t) = &sc.tank {
        if t.heat.heat_flux.is_some() {
            return Err(s.invalid(
                "tank.heat_flux",
                "a prescribed heat flux belongs to a [[wall]], not the [tank]",
            ));
        }
        t.heat.validate().map_err(model_error(s, "tank"))?;
    }
    for (i, w) in sc.walls.iter().enumerate() {
        w.heat
            .validate()
            .map_err(model_error(s, &format!("wall[{i}]")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The default wall: every layer a fluid particle dx/4 or more from the
    /// face reaches, (k - 1/4) dx < 2h; a layer given is kept.
    #[test]
    fn tank_walls_default_to_the_layers_the_fluid_reaches() {
        let tank: crate::scene::TankSpec =
            toml::from_str("lo = [0.0, 0.0]\nhi = [1.0, 1.0]").expect("a tank");
        assert_eq!(tank.layers_or_default(1.3), 2);
        assert_eq!(tank.layers_or_default(1.5), 3);
        assert_eq!(tank.layers_or_default(2.0), 4);
        assert_eq!(tank.layers_or_default(0.5), 1);
        let given: crate::scene::TankSpec =
            toml::from_str("lo = [0.0, 0.0]\nhi = [1.0, 1.0]\nlayers = 3").expect("a tank");
        assert_eq!(given.layers_or_default(1.3), 3);
    }

    use crate::scene::MINIMAL_SCENE as GOOD;

    fn err(src: &str) -> String {
        LoadedScene::from_str(src, Path::new("s.toml"))
            .unwrap_err()
            .to_string()
    }

    #[cfg(feature = "gas")]
    #[test]
    fn dissolved_gas_keys_are_checked_by_name() {
        let with = |extra: &str| {
            GOOD.replace(
                "sound_speed = 20.0",
                &format!("sound_speed = 20.0\n{extra}"),
            ) + "\n[dissolved_gas]\n"
        };
        let henry = "gas_diffusivity = 1e-9\nsolubility = { law = \"henry\", constant = 1e-4 }";
        let with_t = |extra: &str| with(extra) + "temperature = 1800.0\n";
        LoadedScene::from_str(&with("gas_diffusivity = 1e-9"), Path::new("s.toml")).unwrap();
        LoadedScene::from_str(&with_t(henry), Path::new("s.toml")).unwrap();
        let e = err(&GOOD.replace(
            "sound_speed = 20.0",
            "sound_speed = 20.0\ngas_diffusivity = 1e-9",
        ));
        assert!(
            e.contains("material[0].gas_diffusivity") && e.contains("[dissolved_gas]"),
            "{e}"
        );
        let e = err(&with("gas_diffusivity = -1.0"));
        assert!(e.contains("material[0].gas_diffusivity"), "{e}");
        let e = err(&with(""));
        assert!(
            e.contains("gas_diffusivity") && e.contains("no dissolved gas"),
            "{e}"
        );
        let e = err(&with_t("solubility = { law = \"henry\", constant = 1e-4 }"));
        assert!(
            e.contains("material[0].solubility") && e.contains("gas_diffusivity"),
            "{e}"
        );
        let e = err(&with_t(
            "gas_diffusivity = 1e-9\nsolubility = { law = \"henry\", constant = 1e-4, dissolution_enthalpy = 5e4 }",
        ));
        assert!(
            e.contains("material[0].solubility.reference_temperature"),
            "{e}"
        );
        let e = err(&with_t(
            "gas_diffusivity = 1e-9\nsolubility = { law = \"dalton\", constant = 1e-4 }",
        ));
        assert!(e.contains("dalton"), "{e}");
        let e = err(&with(henry));
        assert!(
            e.contains("dissolved_gas.temperature") && e.contains("needs"),
            "{e}"
        );
        let e = err(&with_t("gas_diffusivity = 1e-9"));
        assert!(
            e.contains("dissolved_gas.temperature") && e.contains("none has one"),
            "{e}"
        );
        let e = err(&with("gas_diffusivity = 1e-9")
            .replace("hi = [0.1, 0.1]", "hi = [0.1, 0.1]\ndissolved_gas = -2.0"));
        assert!(e.contains("fluid_block[0].dissolved_gas"), "{e}");
    }

    #[cfg(all(feature = "gas", feature = "bubbles"))]
    #[test]
    fn bubble_mass_transfer_needs_the_dissolved_gas_and_a_solubility() {
        let bubbles = "\n[bubbles]\nmass_transfer = true\ntemperature = 1800.0\n";
        let e = err(&(GOOD.to_owned() + bubbles));
        assert!(
            e.contains("bubbles.mass_transfer") && e.contains("[dissolved_gas]"),
            "{e}"
        );
        let with = |extra: &str| {
            GOOD.replace(
                "sound_speed = 20.0",
                &format!("sound_speed = 20.0\n{extra}"),
            ) + bubbles
                + "[dissolved_gas]\ntemperature = 1800.0\n"
        };
        let e = err(&with("gas_diffusivity = 1e-9").replace("temperature = 1800.0\n", ""));
        assert!(
            e.contains("bubbles.mass_transfer") && e.contains("solubility"),
            "{e}"
        );
        let henry = "gas_diffusivity = 1e-9\nsolubility = { law = \"henry\", constant = 1e-4 }";
        LoadedScene::from_str(&with(henry), Path::new("s.toml")).unwrap();
        // Nucleation needs mass transfer, and a gas temperature without [heat].
        let nucleating = "[bubbles.nucleation]\nsite_density = 100.0\n";
        let e = err(&(with(henry).replace("mass_transfer = true\n", "") + nucleating));
        assert!(
            e.contains("bubbles.nucleation") && e.contains("mass_transfer"),
            "{e}"
        );
        let e = err(&(with(henry)
            .replace("temperature = 1800.0\n[dissolved_gas]", "[dissolved_gas]")
            + nucleating));
        assert!(e.contains("bubbles.temperature"), "{e}");
        LoadedScene::from_str(&(with(henry) + nucleating), Path::new("s.toml")).unwrap();
    }

    #[cfg(all(feature = "gas", feature = "bubbles"))]
    #[test]
    fn both_gas_models_share_one_gas_and_the_hand_over_needs_the_continuum() {
        let handover =
            "\n[bubbles]\ntemperature = 1800.0\n[bubbles.from_continuum]\ndiameter = 0.005\n";
        let e = err(&(GOOD.to_owned() + handover));
        assert!(
            e.contains("bubbles.from_continuum") && e.contains("[gas]"),
            "{e}"
        );
        let gas = "\n[gas]\ntemperature = 1800.0\n";
        let good = GOOD.replace("[time]", "[physics]\ngravity = [0.0, -9.81]\n\n[time]");
        LoadedScene::from_str(&(good.clone() + gas + handover), Path::new("s.toml")).unwrap();
        let e = err(&(good.clone() + gas + &handover.replace("1800.0", "1700.0")));
        assert!(
            e.contains("bubbles.temperature") && e.contains("1800"),
            "{e}"
        );
        let e = err(&(good.clone()
            + gas
            + &handover.replace("[bubbles]\n", "[bubbles]\nambient_pressure = 2e5\n")));
        assert!(e.contains("bubbles.ambient_pressure"), "{e}");
        let e = err(&(good.clone() + gas + &handover.replace("0.005", "1e-5")));
        assert!(e.contains("bubbles.from_continuum.diameter"), "{e}");
        // The hand-over's bubbles need room where the continuum is full.
        let full = "\n[gas]\ntemperature = 1800.0\nmax_fraction = 0.5\n";
        let e = err(&(good.clone() + full + handover));
        assert!(e.contains("bubbles.max_fraction"), "{e}");
        // The fields of the hand-over and of the parts exist only with it.
        let snap = |f: &str| format!("\n[output.snapshots]\nfield = \"{f}\"\n");
        let e = err(&(good.clone() + gas + &snap("gas_excess")));
        assert!(e.contains("gas_excess"), "{e}");
        let e = err(&(good.clone() + gas + &snap("gas_fraction_bubbles")));
        assert!(e.contains("gas_fraction_bubbles"), "{e}");
        for f in [
            "gas_excess",
            "gas_fraction_bubbles",
            "gas_fraction_continuum",
        ] {
            LoadedScene::from_str(
                &(good.clone() + gas + handover + &snap(f)),
                Path::new("s.toml"),
            )
            .unwrap();
        }
    }

    #[test]
    fn good_scene_loads() {
        LoadedScene::from_str(GOOD, Path::new("s.toml")).unwrap();
    }

    #[test]
    fn unknown_key_names_key_and_line() {
        let e = err(&GOOD.replace("end = 0.1", "end = 0.1\nfinish = 2.0"));
        assert!(e.contains("finish") && e.contains("line 10"), "{e}");
    }

    #[test]
    fn unknown_key_in_a_shared_table_names_its_line() {
        let e = err(&GOOD.replace(
            "sound_speed = 20.0",
            "sound_speed = 20.0\nconductivty = 1.0",
        ));
        assert!(
            e.contains("s.toml:15") && e.contains("conductivty") && e.contains("line 11"),
            "{e}"
        );
    }

    #[test]
    fn negative_density_names_key_and_line() {
        let e = err(&GOOD.replace("density = 1000.0", "density = -1000.0"));
        assert!(
            e.contains("s.toml:13") && e.contains("material[0].density"),
            "{e}"
        );
    }

    #[test]
    fn wrong_vector_length_and_unknown_material() {
        let e = err(&GOOD.replace("hi = [0.1, 0.1]", "hi = [0.1, 0.1, 0.1]"));
        assert!(e.contains("fluid_block[0].hi") && e.contains(":19"), "{e}");
        let e = err(&GOOD.replace("material = \"water\"", "material = \"slag\""));
        assert!(
            e.contains("unknown material `slag`") && e.contains(":17"),
            "{e}"
        );
    }

    #[test]
    fn thermal_expansion_needs_heat_and_a_reference() {
        let heat = GOOD
            .replace(
                "sound_speed = 20.0",
                "sound_speed = 20.0\nconductivity = 1.0\nheat_capacity = 1.0\nthermal_expansion = 1e-4",
            )
            .replace("hi = [0.1, 0.1]", "hi = [0.1, 0.1]\ntemperature = 300.0");
        let e = err(&(heat.clone() + "\n[heat]\n"));
        assert!(e.contains("heat.reference_temperature"), "{e}");
        LoadedScene::from_str(
            &(heat.clone() + "\n[heat]\nreference_temperature = 300.0\n"),
            Path::new("s.toml"),
        )
        .unwrap();
        let e = err(&(heat.replace("1e-4", "0.5") + "\n[heat]\nreference_temperature = 300.0\n"));
        assert!(e.contains("material[0].thermal_expansion"), "{e}");
        let e = err(&GOOD.replace(
            "sound_speed = 20.0",
            "sound_speed = 20.0\nthermal_expansion = 1e-4",
        ));
        assert!(
            e.contains("material[0].thermal_expansion") && e.contains("[heat]"),
            "{e}"
        );
    }

    #[test]
    fn heat_walls_are_checked() {
        let heat = GOOD
            .replace(
                "sound_speed = 20.0",
                "sound_speed = 20.0\nconductivity = 1.0\nheat_capacity = 1.0",
            )
            .replace("hi = [0.1, 0.1]", "hi = [0.1, 0.1]\ntemperature = 300.0")
            + "\n[heat]\n";
        LoadedScene::from_str(&heat, Path::new("s.toml")).unwrap();
        let e =
            err(&(heat.clone()
                + "\n[[wall]]\nlo = [0.2, 0.0]\nhi = [0.25, 0.05]\nconducting = true\n"));
        assert!(e.contains("wall[0].conducting"), "{e}");
        let e = err(&(heat.clone()
            + "\n[[wall]]\nlo = [0.2, 0.0]\nhi = [0.25, 0.05]\ntemperature = 300.0\nheat_flux = 5.0\n"));
        assert!(e.contains("wall[0].heat_flux"), "{e}");
        let e = err(&GOOD.replace("hi = [0.1, 0.1]", "hi = [0.1, 0.1]\ntemperature = 300.0"));
        assert!(e.contains("needs a [heat] section"), "{e}");
        let e = err(&heat.replace(
            "temperature = 300.0",
            "temperature = 300.0\nsolid_fraction = 1.5",
        ));
        assert!(e.contains("fluid_block[0].solid_fraction"), "{e}");
        let melt = heat.replace(
            "temperature = 300.0",
            "temperature = 300.0\nsolid_fraction = 0.0",
        );
        LoadedScene::from_str(&melt, Path::new("s.toml")).unwrap();
    }

    #[test]
    fn hostile_values_are_refused_by_key() {
        for bad in ["name = \"..\"", "name = \"a\\u0000b\"", "name = \".\""] {
            let e = err(&GOOD.replace("name = \"t\"", bad));
            assert!(e.contains("`name`"), "{bad}: {e}");
        }
        let e = err(&GOOD.replace(
            "sound_speed = 20.0",
            "sound_speed = 20.0\ncavitation_pressure = inf",
        ));
        assert!(e.contains("material[0].cavitation_pressure"), "{e}");
        let e = err(&GOOD.replace(
            "sound_speed = 20.0",
            "sound_speed = 20.0\ncavitation_pressure = nan",
        ));
        assert!(e.contains("cavitation_pressure"), "{e}");
        #[cfg(feature = "pellets")]
        {
            let pellet = |extra: &str| {
                format!(
                    "{GOOD}\n[[pellet]]\nshape = {{ kind = \"ball\", radius = 0.01 }}\nposition = [0.05, 0.05]\nmaterial = \"water\"\n{extra}\n"
                )
            };
            let e = err(&pellet("rotation_deg = inf"));
            assert!(
                e.contains("pellet[0].rotation_deg") && e.contains("not finite"),
                "{e}"
            );
            let e = err(&pellet("angular_velocity = nan"));
            assert!(e.contains("pellet[0].angular_velocity"), "{e}");
            let e = err(&pellet("motion = \"spinning\""));
            assert!(e.contains("spinning") && e.contains("prescribed"), "{e}");
        }
        let e = err(&(GOOD.to_owned() + "\n[output.snapshots]\nfield = \"no_such_field\"\n"));
        assert!(
            e.contains("output.snapshots.field") && e.contains("no_such_field"),
            "{e}"
        );
        let e = err(&(GOOD.to_owned() + "\n[output.snapshots]\nfield = \"gas_moles\"\n"));
        assert!(e.contains("needs the gas model"), "{e}");
        let ok = GOOD.to_owned() + "\n[output.snapshots]\nfield = \"pressure\"\n";
        LoadedScene::from_str(&ok, Path::new("s.toml")).unwrap();
    }

    #[test]
    fn sizes_are_checked_before_allocation() {
        // 1e-7 m in a 0.1 m block: 1e12 particles.
        let e = err(&GOOD.replace("spacing = 0.01", "spacing = 1e-7"));
        assert!(
            e.contains("particles") && e.contains("max_particles"),
            "{e}"
        );
        let e = err(&GOOD.replace("spacing = 0.01", "spacing = 0.01\nmax_particles = 10.0"));
        assert!(e.contains("fluid_block[0]") || e.contains("tank"), "{e}");
        // The limit is for h = 1.3 dx: at h = 3 dx a particle has
        // (3 / 1.3)^2 = 5.3x the neighbours in 2D, and the same scene under
        // a limit it meets at h = 1.3 dx is refused (a 3D dam break at
        // h = 3 dx needed over 4 GB for its pairs with 2.4e5 particles).
        let small = GOOD.replace("spacing = 0.01", "spacing = 0.01\nmax_particles = 2000.0");
        LoadedScene::from_str(&small, Path::new("s.toml")).unwrap();
        let e = err(&small.replace("spacing = 0.01", "spacing = 0.01\nsmoothing_ratio = 3.0"));
        assert!(e.contains("at h = 3 dx"), "{e}");
        // A tank counts its walls, not its interior: 100 block sites and a
        // 30 x 20 tank's 275 wall sites (2 layers each side) fit 400; the
        // whole padded box (875) would not.
        let roomy = GOOD.replace("spacing = 0.01", "spacing = 0.01\nmax_particles = 400.0");
        LoadedScene::from_str(&roomy, Path::new("s.toml")).unwrap();
        let e = err(&GOOD.replace("spacing = 0.01", "spacing = 0.01\nmax_particles = 370.0"));
        assert!(e.contains("3.8e2 particles"), "{e}");
        #[cfg(feature = "pellets")]
        {
            // A huge packing count.
            let packing = format!(
                "{GOOD}\n[[pellet_packing]]\nshape = {{ kind = \"ball\", radius = 0.001 }}\ncount = 18446744073709551615\nlo = [0.0, 0.0]\nhi = [0.1, 0.1]\nmaterial = \"water\"\n"
            );
            let e = err(&packing);
            assert!(e.contains("pellet_packing[0].count"), "{e}");
        }
        // A domain whose cell grid would wrap.
        let domain = GOOD.replace(
            "[particles]",
            "[domain]\nlo = [-1e12, -1e12]\nhi = [1e12, 1e12]\n[particles]",
        );
        let e = err(&domain);
        assert!(e.contains("`domain`") && e.contains("cells"), "{e}");
    }

    #[test]
    fn missing_key_and_block_outside_tank() {
        let e = err(&GOOD.replace("spacing = 0.01", ""));
        assert!(e.contains("spacing"), "{e}");
        let e = err(&GOOD.replace("hi = [0.3, 0.2]", "hi = [0.05, 0.2]"));
        assert!(e.contains("outside the tank"), "{e}");
    }

    #[cfg(not(feature = "gas"))]
    #[test]
    fn gas_is_refused_by_name_without_its_feature() {
        let e = err(&(GOOD.to_owned() + "\n[gas]\ntemperature = 300.0\n"));
        assert!(e.contains("`gas`") && e.contains("cargo feature"), "{e}");
    }

    #[cfg(not(feature = "pellets"))]
    #[test]
    fn pellets_are_refused_by_name_without_their_feature() {
        let pellet = "\n[[pellet]]\nshape = { kind = \"ball\", radius = 0.01 }\nposition = [0.05, 0.05]\nmaterial = \"water\"\n";
        let e = err(&(GOOD.to_owned() + pellet));
        assert!(e.contains("pellet") && e.contains("cargo feature"), "{e}");
    }
}
