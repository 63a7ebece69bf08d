//! The scene's particles: fluid blocks, tank, walls and pellets on one
//! lattice, with the per-particle tags the models' initial fields need.

use crate::SceneDim;
use crate::scene::{LoadedScene, SceneError};
use sph_fluid::setup::{add_fluid_block, add_tank, add_wall_block};
use sph_fluid::{
    FluidConfig, FluidSystem, Material, ParticleKind, Particles, Real, TaitEos5, TimeStepLimits,
    Vector,
};
use sph_kernels::{Domain, Space, with_kernel};

pub(crate) fn vec_d<const D: usize>(v: &[f64]) -> Vector<D> {
    Vector::<D>::from_iterator(v.iter().copied())
}

/// Per-particle values the models start from (in particle order).
#[derive(Default)]
pub struct InitialTags {
    /// Initial (or held) temperature, K; NaN for insulated walls and
    /// scenes without heat.
    pub temperature: Vec<Real>,
    /// Whether the particle's enthalpy evolves (fluid, pellets, conducting solids).
    pub evolving: Vec<bool>,
    /// Prescribed wall heat flux into the fluid, W/m^2.
    pub wall_heat_flux: Vec<Real>,
    /// Initial gas volume fraction, 1.
    pub gas_fraction: Vec<Real>,
    /// Initial dissolved gas, mol/m^3 of liquid.
    pub dissolved_gas: Vec<Real>,
    /// Initial solid fraction on a pure substance's melting jump, 1 (NaN:
    /// from the temperature).
    pub solid_fraction: Vec<Real>,
    /// Whether the particle belongs to a free-slip `[[wall]]` of a no-slip
    /// scene.
    pub free_slip: Vec<bool>,
}

impl InitialTags {
    fn push(&mut self, n: usize, t: Option<Real>, evolving: bool, q: Option<Real>, eps: Real) {
        let t = t.unwrap_or(Real::NAN);
        self.temperature.extend(std::iter::repeat_n(t, n));
        self.evolving.extend(std::iter::repeat_n(evolving, n));
        self.wall_heat_flux
            .extend(std::iter::repeat_n(q.unwrap_or(0.0), n));
        self.gas_fraction.extend(std::iter::repeat_n(eps, n));
        self.dissolved_gas.extend(std::iter::repeat_n(0.0, n));
        self.solid_fraction
            .extend(std::iter::repeat_n(Real::NAN, n));
        self.free_slip.extend(std::iter::repeat_n(false, n));
    }

    /// Keeps the entries `kept` (old indices, in order).
    #[cfg_attr(not(feature = "pellets"), allow(dead_code))]
    fn select(&mut self, kept: &[u32]) {
        fn pick<T: Copy>(v: &mut Vec<T>, kept: &[u32]) {
            let old = std::mem::take(v);
            *v = kept.iter().map(|&i| old[i as usize]).collect();
        }
        pick(&mut self.temperature, kept);
        pick(&mut self.evolving, kept);
        pick(&mut self.wall_heat_flux, kept);
        pick(&mut self.gas_fraction, kept);
        pick(&mut self.dissolved_gas, kept);
        pick(&mut self.solid_fraction, kept);
        pick(&mut self.free_slip, kept);
    }
}

/// A scene's particles as built, before any model is attached.
pub struct Built<const D: usize>
where
    Space<D>: SceneDim<D>,
{
    /// The fluid with every particle.
    pub fluid: FluidSystem<D>,
    /// What the models' initial fields start from.
    pub tags: InitialTags,
    /// The pellets' rigid bodies (their particles are in `fluid`).
    pub bodies: Vec<super::Body<D>>,
}

fn material_id(s: &LoadedScene, name: &str) -> u16 {
    s.scene
        .materials
        .iter()
        .position(|m| m.name == name)
        .unwrap_or(0) as u16
}

fn materials(s: &LoadedScene) -> Vec<Material> {
    s.scene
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
        .collect()
}

/// The material whose flow mass walls and pellets carry: the bath's (the
/// first fluid block's), whatever solid they are made of. A steel tank's
/// particles weighing 7800 dx^D would press on the bath (and buoy a
/// pellet) 33 % harder than the bath's own particles.
fn bath_material(s: &LoadedScene) -> u16 {
    let sc = &s.scene;
    sc.fluid_blocks
        .first()
        .map(|b| b.material.as_str())
        .or(sc.tank.as_ref().and_then(|t| t.material.as_deref()))
        .map(|n| material_id(s, n))
        .unwrap_or(0)
}

fn gravity<const D: usize>(s: &LoadedScene) -> Vector<D> {
    s.scene
        .physics
        .gravity
        .as_deref()
        .map(vec_d::<D>)
        .unwrap_or_else(Vector::<D>::zeros)
}

pub(super) fn periodic<const D: usize>(s: &LoadedScene) -> [bool; D] {
    std::array::from_fn(|a| {
        s.scene
            .domain
            .as_ref()
            .and_then(|d| d.periodic.get(a).copied())
            .unwrap_or(false)
    })
}

/// A block's initial gas fraction (none without the gas model).
fn block_gas_fraction(b: &crate::scene::FluidBlockSpec) -> Real {
    #[cfg(feature = "gas")]
    return b.gas.gas_fraction.unwrap_or(0.0);
    #[cfg(not(feature = "gas"))]
    {
        let _ = b;
        0.0
    }
}

/// The fluid blocks, each at hydrostatic density below its top when asked.
fn add_blocks<const D: usize>(
    s: &LoadedScene,
    particles: &mut Particles<D>,
    tags: &mut InitialTags,
    eos: &[TaitEos5],
    gravity: &Vector<D>,
) {
    let dx = s.scene.particles.spacing;
    for b in &s.scene.fluid_blocks {
        let (lo, hi) = (vec_d::<D>(&b.lo), vec_d::<D>(&b.hi));
        let m = material_id(s, &b.material);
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
            (*gravity, corners.fold(Real::NEG_INFINITY, Real::max))
        });
        // A gassy block is a mixture: its liquid carries the mixture's
        // weight, a head of (1 - eps0) rho0 g depth, and each particle's
        // liquid mass and density are (1 - eps0) of the pure liquid's in the
        // same volume, so its liquid is at the bath's pressure and the level
        // holds the gas. The pressure is set with it: the gas's first volume
        // fraction is taken at the particle's pressure, as its moles were
        // (gas_continuum's initial_moles); at zero the gas at depth came out
        // 1.6 % too large, its liquid over-compressed, and a still 60 mm bath
        // at eps0 0.29 started with 6.8 kPa at its floor (the mixture's
        // weight is 1.1 kPa) and sloshed.
        let eps0 = block_gas_fraction(b);
        let hydro = hydro.map(|(g, top)| (g * (1.0 - eps0), top));
        let n = add_fluid_block(
            particles,
            &lo,
            &hi,
            dx,
            m,
            &eos[m as usize],
            velocity,
            hydro,
        );
        if eps0 > 0.0 {
            let from = particles.len() - n;
            for a in from..particles.len() {
                particles.pressure[a] = eos[m as usize].pressure(particles.density[a]);
                particles.mass[a] *= 1.0 - eps0;
                particles.density[a] *= 1.0 - eps0;
            }
        }
        tags.push(n, b.heat.temperature, true, None, eps0);
        #[cfg(feature = "gas")]
        if let Some(c) = b.gas.dissolved_gas {
            let len = tags.dissolved_gas.len();
            tags.dissolved_gas[len - n..].fill(c);
        }
        if let Some(fs) = b.heat.solid_fraction {
            let len = tags.solid_fraction.len();
            tags.solid_fraction[len - n..].fill(fs);
        }
    }
}

/// The box a `[[wall]]` block's particles fill: `lo` plus whole spacings
/// (`setup::lattice`), up to `hi`.
pub(super) fn wall_cells<const D: usize>(
    lo: &[Real],
    hi: &[Real],
    dx: Real,
) -> (Vector<D>, Vector<D>) {
    let lo = vec_d::<D>(lo);
    let hi = Vector::<D>::from_fn(|a, _| lo[a] + ((hi[a] - lo[a]) / dx + 1e-9).floor() * dx);
    (lo, hi)
}

/// The tank's wall thickness in particles (`TankSpec::layers_or_default`).
pub(super) fn tank_layers(s: &LoadedScene, t: &crate::scene::TankSpec) -> usize {
    t.layers_or_default(s.scene.particles.smoothing_ratio)
}

/// The tank and the wall blocks, of the bath's flow mass.
fn add_walls<const D: usize>(
    s: &LoadedScene,
    particles: &mut Particles<D>,
    tags: &mut InitialTags,
    wall_rho0: Real,
    gravity: &Vector<D>,
) {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    if let Some(t) = &sc.tank {
        let layers = tank_layers(s, t);
        let m = t.material.as_deref().map_or(0, |n| material_id(s, n));
        let up_axis = (gravity.norm() > 0.0).then(|| gravity.iamax());
        let open = if t.open_top { up_axis } else { None };
        let n = add_tank(
            particles,
            &vec_d::<D>(&t.lo),
            &vec_d::<D>(&t.hi),
            dx,
            layers,
            periodic::<D>(s),
            open,
            m,
            wall_rho0,
        );
        tags.push(n, t.heat.temperature, t.heat.conducting, None, 0.0);
    }
    for w in &sc.walls {
        let m = w.material.as_deref().map_or(0, |n| material_id(s, n));
        let velocity = w
            .velocity
            .as_deref()
            .map(vec_d::<D>)
            .unwrap_or_else(Vector::<D>::zeros);
        let n = add_wall_block(
            particles,
            &vec_d::<D>(&w.lo),
            &vec_d::<D>(&w.hi),
            dx,
            m,
            wall_rho0,
            velocity,
        );
        tags.push(
            n,
            w.heat.temperature,
            w.heat.conducting,
            w.heat.heat_flux,
            0.0,
        );
        if w.wall_condition == Some(sph_fluid::WallCondition::FreeSlip) {
            let all = tags.free_slip.len();
            tags.free_slip[all - n..].fill(true);
        }
    }
    displace_fluid_by_walls(s, particles, tags);
}

/// A `[[wall]]` displaces the fluid blocks it overlaps, as a pellet does:
/// the fluid particles whose centres lie inside its box are left out (they
/// sat on the wall's own lattice sites before 2026-12-24, a second particle
/// on each, and the wall guard would now pile them onto the faces).
fn displace_fluid_by_walls<const D: usize>(
    s: &LoadedScene,
    particles: &mut Particles<D>,
    tags: &mut InitialTags,
) {
    let dx = s.scene.particles.spacing;
    let boxes: Vec<(Vector<D>, Vector<D>)> = s
        .scene
        .walls
        .iter()
        .map(|w| wall_cells::<D>(&w.lo, &w.hi, dx))
        .collect();
    let inside = |x: &Vector<D>| {
        boxes
            .iter()
            .any(|(lo, hi)| (0..D).all(|a| lo[a] < x[a] && x[a] < hi[a]))
    };
    let kept: Vec<u32> = (0..particles.len())
        .filter(|&a| !(particles.kind[a] == ParticleKind::Fluid && inside(&particles.position[a])))
        .map(|a| a as u32)
        .collect();
    if kept.len() < particles.len() {
        particles.select(&kept);
        tags.select(&kept);
    }
}

/// The domain: as given, or the particles' bounding box padded by a
/// support (and, above an open tank, room for splashes of the fluid's height).
fn domain<const D: usize>(
    s: &LoadedScene,
    particles: &Particles<D>,
    gravity: &Vector<D>,
) -> Result<Domain<D>, SceneError> {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    let support = 2.0 * sc.particles.smoothing_ratio * dx;
    let domain = match &sc.domain {
        Some(d) => Domain::new(vec_d::<D>(&d.lo), vec_d::<D>(&d.hi), periodic::<D>(s)),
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
            Domain::new(lo - pad, hi, periodic::<D>(s))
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
    Ok(domain)
}

/// The hydrostatic split's fraction theta: the scene's, or by default
/// `sph_fluid::HydrostaticSplit::default()`'s 0.98 lowered to 1 - the
/// largest gas fraction the scene's models may write into the bath (the
/// continuum's `gas.max_fraction`; with two-way bubbles their
/// `bubbles.max_fraction`, which bounds both together), whichever is
/// smaller, then times 1 - the largest beta (T - T_ref) with thermal
/// buoyancy (`thermal_lightening`): a hot, gassy column weighs
/// (1 - eps)(1 - beta dT) of a cold, gas-free one, and the hot bath keeps
/// the default's room for dips too.
/// Why: the split leaves p - p_ref >= 0 only under columns that weigh at
/// least theta rho_min g; a gassy (or hot) column weighs less, p - p_ref
/// falls below zero, the pair term pulls and the floor's wall rows draw
/// fluid in (docs/references.md, "Hydrostatic split": a gassy bath's
/// put-backs fell 37,397 -> 10,041 at 0.5).
pub fn split_fraction(s: &LoadedScene) -> Real {
    if let Some(split) = s.scene.physics.hydrostatic_split {
        return split.fraction;
    }
    #[allow(unused_mut)]
    let mut cap: Real = 0.0;
    #[cfg(feature = "gas")]
    if let Some(g) = &s.scene.gas {
        cap = cap.max(g.max_fraction);
    }
    #[cfg(feature = "bubbles")]
    if let Some(b) = s.scene.bubbles.as_ref().filter(|b| b.two_way) {
        cap = cap.max(b.max_fraction);
    }
    sph_fluid::HydrostaticSplit::default()
        .fraction
        .min(1.0 - cap)
        * (1.0 - thermal_lightening(s))
}

/// The largest share of its weight thermal buoyancy can take from a fluid
/// particle: beta (T - T_ref) for the most expanding material and the
/// hottest temperature the scene gives (a fluid block's, a wall's or the
/// tank's, a pellet's), 0 without thermal buoyancy. Heat that takes the
/// bath above all of them (a wall's prescribed flux, viscous heating, a
/// reaction's) is not counted: such a scene sets the fraction itself.
fn thermal_lightening(s: &LoadedScene) -> Real {
    let sc = &s.scene;
    let Some(t_ref) = sc.heat.as_ref().and_then(|h| h.reference_temperature) else {
        return 0.0;
    };
    let beta = sc
        .materials
        .iter()
        .filter_map(|m| m.heat.thermal_expansion)
        .fold(0.0, Real::max);
    let walls = sc
        .walls
        .iter()
        .map(|w| &w.heat)
        .chain(sc.tank.iter().map(|t| &t.heat))
        .filter_map(|h| h.temperature);
    let blocks = sc.fluid_blocks.iter().filter_map(|b| b.heat.temperature);
    #[allow(unused_mut)]
    let mut hottest = walls.chain(blocks).fold(Real::NEG_INFINITY, Real::max);
    #[cfg(feature = "pellets")]
    {
        let pellets = sc.pellets.iter().map(|p| p.heat.temperature);
        let packings = sc.pellet_packings.iter().map(|p| p.heat.temperature);
        hottest = pellets.chain(packings).flatten().fold(hottest, Real::max);
    }
    (beta * (hottest - t_ref)).max(0.0)
}

/// The fluid model of a scene over `domain`.
fn fluid_config<const D: usize>(
    s: &LoadedScene,
    domain: Domain<D>,
    gravity: Vector<D>,
    materials: Vec<Material>,
) -> FluidConfig<D> {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    let ratio = sc.particles.smoothing_ratio;
    let t = &sc.time;
    FluidConfig {
        kernel: sc.particles.kernel(),
        spacing: dx,
        smoothing_length: ratio * dx,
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
            with_kernel!(sc.particles.kernel(), K => match sc.physics.viscous_operator {
                sph_fluid::ViscousOperator::Cleary => sph_fluid::viscosity::lattice_viscous_factor::<K, D>(ratio),
                sph_fluid::ViscousOperator::Morris => sph_fluid::viscosity_morris::lattice_morris_factor::<K, D>(ratio),
                // The pair weight makes the operator exact at xi = D + 2.
                sph_fluid::ViscousOperator::ClearyIsotropic => (D + 2) as f64,
            })
        }),
        viscous_operator: sc.physics.viscous_operator,
        resort_interval: sc.particles.resort_interval,
        max_density_deviation: t.max_density_deviation,
        shifting: sc.physics.shifting,
        hydrostatic_split: {
            let fraction = split_fraction(s);
            (fraction > 0.0).then_some(sph_fluid::HydrostaticSplit { fraction })
        },
        flow: sc.physics.flow,
    }
}

/// Every particle of a validated scene, its fluid configuration, the
/// pellets' bodies and the tags for the models' initial fields.
pub fn build<const D: usize>(s: &LoadedScene) -> Result<Built<D>, SceneError>
where
    Space<D>: SceneDim<D>,
{
    let sc = &s.scene;
    assert_eq!(sc.dimension, D, "scene dimension dispatch");
    let materials = materials(s);
    let eos: Vec<TaitEos5> = materials.iter().map(TaitEos5::new).collect();
    let wall_rho0 = materials[bath_material(s) as usize].density;
    let gravity = gravity::<D>(s);
    let mut particles = Particles::<D>::default();
    let mut tags = InitialTags::default();
    add_blocks(s, &mut particles, &mut tags, &eos, &gravity);
    add_walls(s, &mut particles, &mut tags, wall_rho0, &gravity);
    #[cfg(feature = "pellets")]
    let bodies = {
        // Pellets displace the bath on the first fluid block's lattice.
        let origin = sc
            .fluid_blocks
            .first()
            .map(|b| vec_d::<D>(&b.lo))
            .unwrap_or_else(Vector::<D>::zeros);
        let dx = sc.particles.spacing;
        let placed = crate::pellets::add_pellets::<D>(
            s,
            &mut particles,
            &origin,
            wall_rho0 * dx.powi(D as i32),
            wall_rho0,
        )?;
        tags.select(&placed.kept);
        for &(n, t) in &placed.added {
            // Pellets carry their own enthalpy: they heat up in the bath.
            tags.push(n, t, true, None, 0.0);
        }
        placed.bodies
    };
    #[cfg(not(feature = "pellets"))]
    let bodies = Vec::new();
    if particles.is_empty() {
        return Err(s.invalid(
            "fluid_block",
            "the blocks hold no particles at this spacing",
        ));
    }
    let domain = domain(s, &particles, &gravity)?;
    let config = fluid_config(s, domain, gravity, materials);
    let fluid =
        FluidSystem::new(config, particles).map_err(|e| s.invalid("domain", e.to_string()))?;
    Ok(Built {
        fluid,
        tags,
        bodies,
    })
}

#[cfg(test)]
mod tests {
    use super::split_fraction;
    use crate::scene::{LoadedScene, MINIMAL_SCENE};
    use std::path::Path;

    /// The tests' minimal scene with gravity; `fraction`'s keys follow
    /// its [physics] table.
    fn bath() -> String {
        format!("{MINIMAL_SCENE}[physics]\ngravity = [0.0, -9.81]\n")
    }

    fn fraction(extra: &str) -> f64 {
        let scene = LoadedScene::from_str(&format!("{}{extra}", bath()), Path::new("s.toml"))
            .expect("a valid scene");
        split_fraction(&scene)
    }

    /// 0.98 in a gas-free bath; 1 - the gas cap where the models may write
    /// more than 2 % gas; a scene's own fraction is kept.
    #[test]
    fn the_split_leaves_room_for_the_gas_the_models_may_write() {
        assert_eq!(fraction(""), 0.98);
        assert_eq!(fraction("hydrostatic_split = { fraction = 0.95 }\n"), 0.95);
        #[cfg(feature = "gas")]
        {
            let gas = "[gas]\ntemperature = 1773.0\n";
            assert!((fraction(gas) - 0.7).abs() < 1e-12);
            let capped = "[gas]\ntemperature = 1773.0\nmax_fraction = 0.01\n";
            assert_eq!(fraction(capped), 0.98);
            let small = "[gas]\ntemperature = 1773.0\nmax_fraction = 0.05\n";
            assert!((fraction(small) - 0.95).abs() < 1e-12);
            // A scene's own fraction is kept in a gassy bath too.
            assert_eq!(
                fraction(&format!("hydrostatic_split = {{ fraction = 0.9 }}\n{gas}")),
                0.9
            );
            assert_eq!(
                fraction(&format!("hydrostatic_split = {{ fraction = 0.0 }}\n{gas}")),
                0.0
            );
            #[cfg(feature = "bubbles")]
            {
                // The larger cap: two-way bubbles 0.5; one-way ones write none.
                assert!((fraction(&format!("{gas}[bubbles]\n")) - 0.5).abs() < 1e-12);
                let one_way = format!("{gas}[bubbles]\ntwo_way = false\n");
                assert!((fraction(&one_way) - 0.7).abs() < 1e-12);
            }
        }
        #[cfg(feature = "bubbles")]
        {
            assert!((fraction("[bubbles]\n") - 0.5).abs() < 1e-12);
            assert_eq!(fraction("[bubbles]\ntwo_way = false\n"), 0.98);
        }
    }

    /// A bath `beta` (T - T_ref) lighter where the scene is hottest keeps
    /// that much room below the column.
    #[test]
    fn the_split_leaves_room_for_the_lightest_hot_bath() {
        let scene = |block: f64, tank: &str| {
            let src = format!(
                "name = \"t\"\ndimension = 2\n[particles]\nspacing = 0.01\n\
                 [physics]\ngravity = [0.0, -9.81]\n[time]\nend = 0.1\n\
                 [heat]\nreference_temperature = 1000.0\n\
                 [[material]]\nname = \"slag\"\ndensity = 2800.0\nsound_speed = 20.0\n\
                 conductivity = 1.0\nheat_capacity = 1000.0\nthermal_expansion = 1e-4\n\
                 [[fluid_block]]\nmaterial = \"slag\"\nlo = [0.0, 0.0]\nhi = [0.1, 0.1]\n\
                 temperature = {block}\n\
                 [tank]\nlo = [0.0, 0.0]\nhi = [0.3, 0.2]\n{tank}"
            );
            split_fraction(
                &LoadedScene::from_str(&src, Path::new("s.toml")).expect("a valid scene"),
            )
        };
        // 100 K above the reference: 1 % lighter.
        assert!((scene(1100.0, "") - 0.98 * 0.99).abs() < 1e-12);
        // A tank held 500 K above it: 5 %.
        assert!((scene(1100.0, "temperature = 1500.0\n") - 0.98 * 0.95).abs() < 1e-12);
        // Colder than the reference: heavier, no room needed.
        assert_eq!(scene(900.0, ""), 0.98);
    }
}
