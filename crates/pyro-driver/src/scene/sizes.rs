//! How big a scene is, estimated from its keys before anything is
//! allocated: the particle count of every block, wall and pellet, and the
//! cell grid of the domain. A scene past the limits is refused with the key
//! that makes it so, instead of overflowing an allocation (or, worse,
//! wrapping the cell grid's size so that no particle finds a neighbour).

use super::{LoadedScene, SceneError};
#[cfg(feature = "pellets")]
use super::{ShapeKeys, ShapeKind};

/// Default of `particles.max_particles`.
pub const DEFAULT_MAX_PARTICLES: f64 = 1e7;

/// The smoothing ratio h/dx at which `particles.max_particles` applies as
/// written (the default's).
const REFERENCE_RATIO: f64 = 1.3;

/// The most cells the neighbour grid may have (8 bytes each, twice).
pub const MAX_CELLS: f64 = 1e8;

/// Pellets in one packing.
#[cfg(feature = "pellets")]
pub const MAX_PACKING: usize = 100_000;

/// Lattice sites in a box of sides `lo..hi` at spacing `dx` (each side
/// widened by `pad` sites), as f64 so nothing overflows.
fn sites(lo: &[f64], hi: &[f64], dx: f64, pad: f64) -> f64 {
    lo.iter()
        .zip(hi)
        .map(|(a, b)| ((b - a) / dx + 1e-9).floor().max(0.0) + pad)
        .product()
}

/// Lattice sites a pellet shape can cover at most: its bounding box's.
#[cfg(feature = "pellets")]
fn shape_sites(keys: &ShapeKeys, dx: f64, dim: usize) -> f64 {
    let cube = |half: f64| (2.0 * half / dx + 2.0).powi(dim as i32);
    match keys.kind {
        ShapeKind::Ball => keys.radius.map_or(0.0, |r| cube(r.abs())),
        ShapeKind::Cuboid => keys.half_extents.as_ref().map_or(0.0, |h| {
            h.iter().map(|e| 2.0 * e.abs() / dx + 2.0).product()
        }),
        ShapeKind::Polygon | ShapeKind::Polyhedron => keys.vertices.as_ref().map_or(0.0, |v| {
            let r = v
                .iter()
                .flat_map(|p| p.iter().map(|x| x.abs()))
                .fold(0.0, f64::max);
            cube(r)
        }),
        // The mesh's extent is in its file: `scale` bounds the growth.
        ShapeKind::Mesh => 0.0,
        ShapeKind::Compound => keys.parts.as_ref().map_or(0.0, |parts| {
            parts.iter().map(|p| shape_sites(p, dx, dim)).sum()
        }),
    }
}

/// The most particles the scene may make: `particles.max_particles` at
/// h = 1.3 dx. Memory goes with the pairs, and a particle has
/// (h / 1.3 dx)^D times as many neighbours at a larger h.
pub fn particle_limit(s: &LoadedScene) -> f64 {
    let p = &s.scene.particles;
    p.max_particles
        * (REFERENCE_RATIO / p.smoothing_ratio)
            .min(1.0)
            .powi(s.scene.dimension as i32)
}

/// Refuses a scene whose particles or cell grid would pass the limits,
/// naming the key responsible.
pub fn validate(s: &LoadedScene) -> Result<(), SceneError> {
    let sc = &s.scene;
    let dx = sc.particles.spacing;
    #[cfg(feature = "pellets")]
    let dim = sc.dimension;
    let limit = sc.particles.max_particles;
    if !(limit.is_finite() && limit >= 1.0) {
        return Err(s.invalid(
            "particles.max_particles",
            format!("must be a count of at least 1, got {limit}"),
        ));
    }
    let mut parts: Vec<(String, f64)> = Vec::new();
    for (i, b) in sc.fluid_blocks.iter().enumerate() {
        parts.push((format!("fluid_block[{i}]"), sites(&b.lo, &b.hi, dx, 0.0)));
    }
    if let Some(t) = &sc.tank {
        // Its walls: the padded box less the interior, which holds only
        // what the blocks put there (the whole box refused `pyro bench`'s
        // 1e6-particle dam break, 1e6 in a tank 8x its water's area, as
        // 1.1e7).
        let pad = 2.0 * t.layers_or_default(sc.particles.smoothing_ratio) as f64 + 1.0;
        let walls = sites(&t.lo, &t.hi, dx, pad) - sites(&t.lo, &t.hi, dx, 0.0);
        parts.push(("tank".into(), walls.max(0.0)));
    }
    for (i, w) in sc.walls.iter().enumerate() {
        parts.push((format!("wall[{i}]"), sites(&w.lo, &w.hi, dx, 1.0)));
    }
    // Without the pellets built, a scene with pellets is refused before.
    #[cfg(feature = "pellets")]
    for (i, p) in sc.pellets.iter().enumerate() {
        parts.push((format!("pellet[{i}].shape"), shape_sites(&p.shape, dx, dim)));
    }
    #[cfg(feature = "pellets")]
    for (i, p) in sc.pellet_packings.iter().enumerate() {
        let key = format!("pellet_packing[{i}]");
        if p.count > MAX_PACKING {
            return Err(s.invalid(
                &format!("{key}.count"),
                format!(
                    "{} pellets in one packing; the limit is {MAX_PACKING}",
                    p.count
                ),
            ));
        }
        let each = shape_sites(&p.shape, dx, dim);
        parts.push((format!("{key}.count"), p.count as f64 * each));
    }
    let ratio = sc.particles.smoothing_ratio;
    let limit_here = particle_limit(s);
    let total: f64 = parts.iter().map(|(_, n)| n).sum();
    if total > limit_here {
        let at_h = if limit_here < limit {
            format!(
                " at h = 1.3 dx, {limit_here:.1e} at h = {ratio} dx (each particle has \
                 {:.0}x the neighbours)",
                limit / limit_here
            )
        } else {
            String::new()
        };
        let (key, n) = parts
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .cloned()
            .unwrap_or(("particles.spacing".into(), total));
        return Err(s.invalid(
            &key,
            format!(
                "spacing {dx} m gives about {total:.1e} particles ({n:.1e} here); the limit is \
                 {limit:.1e} (`particles.max_particles` or `--max-particles`){at_h}"
            ),
        ));
    }
    cells(s, 2.0 * sc.particles.smoothing_ratio * dx)
}

/// The neighbour grid over the domain (given, or the blocks', tank's and
/// walls' extent padded as the assembly pads it).
fn cells(s: &LoadedScene, support: f64) -> Result<(), SceneError> {
    let sc = &s.scene;
    let dim = sc.dimension;
    let (lo, hi, key) = match &sc.domain {
        Some(d) => (d.lo.clone(), d.hi.clone(), "domain"),
        None => {
            let mut lo = vec![f64::INFINITY; dim];
            let mut hi = vec![f64::NEG_INFINITY; dim];
            let boxes = sc
                .fluid_blocks
                .iter()
                .map(|b| (&b.lo, &b.hi))
                .chain(sc.tank.iter().map(|t| (&t.lo, &t.hi)))
                .chain(sc.walls.iter().map(|w| (&w.lo, &w.hi)));
            for (l, h) in boxes {
                for a in 0..dim {
                    lo[a] = lo[a].min(l[a]);
                    hi[a] = hi[a].max(h[a]);
                }
            }
            // Twice the height above an open tank, as the assembly allows.
            for a in 0..dim {
                let len = hi[a] - lo[a];
                hi[a] += len + 4.0 * support;
            }
            (lo, hi, "particles.spacing")
        }
    };
    let n: f64 = lo
        .iter()
        .zip(&hi)
        .map(|(a, b)| ((b - a) / support).floor().max(1.0))
        .product();
    if n.is_finite() && n <= MAX_CELLS {
        return Ok(());
    }
    Err(s.invalid(
        key,
        format!(
            "the domain holds about {n:.1e} neighbour cells of {support} m (the kernel support); \
             the limit is {MAX_CELLS:.0e}: a coarser spacing or a smaller domain"
        ),
    ))
}
