//! The scene's pellets: shapes from `[[pellet]]` and `[[pellet_packing]]`
//! turned into rigid bodies whose particles join the particle set (the
//! bath's particles they cover removed), and the pellet phase that moves them.

use crate::scene::{LoadedScene, PelletMotion, PelletSceneSpec, SceneError, ShapeKeys, ShapeKind};
use rigid_pellets::{
    CompoundPart, InsertError, PelletSpec, PlacedPellet, RigidBody, ShapeDim, ShapeSpec,
    insert_pellets, parse_obj, place_pellet, random_packing,
};
use sph_fluid::{Particles, Real, Vector};
use sph_kernels::{Dim, Space};

pub use crate::assemble::BODY_FIELD;

fn vec_d<const D: usize>(v: &[f64]) -> Vector<D> {
    Vector::<D>::from_iterator(v.iter().copied())
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_radians()).collect()
}

/// The shape a scene describes under `key` (for messages).
pub fn shape_spec(
    s: &LoadedScene,
    keys: &ShapeKeys,
    key: &str,
    dim: usize,
) -> Result<ShapeSpec, SceneError> {
    let kind = format!("{:?}", keys.kind).to_lowercase();
    let need = |name: &str| s.invalid(&format!("{key}.{name}"), format!("a {kind} needs `{name}`"));
    use ShapeKind::*;
    keys.validate(dim)
        .map_err(|e| s.invalid(&format!("{key}.{}", e.key), e.reason))?;
    Ok(match keys.kind {
        Ball => ShapeSpec::Ball {
            radius: keys.radius.ok_or_else(|| need("radius"))?,
        },
        Cuboid => ShapeSpec::Cuboid {
            half_extents: keys
                .half_extents
                .clone()
                .ok_or_else(|| need("half_extents"))?,
        },
        Polygon | Polyhedron => ShapeSpec::Convex {
            vertices: keys.vertices.clone().ok_or_else(|| need("vertices"))?,
        },
        Mesh => mesh_spec(
            s,
            keys,
            key,
            dim,
            keys.file.as_ref().ok_or_else(|| need("file"))?,
        )?,
        Compound => {
            let parts = keys.parts.as_ref().ok_or_else(|| need("parts"))?;
            let mut out = Vec::with_capacity(parts.len());
            for (i, part) in parts.iter().enumerate() {
                let pkey = format!("{key}.parts[{i}]");
                let rotation = part
                    .rotation_deg
                    .as_ref()
                    .map(|r| deg(&r.components()))
                    // D (D - 1) / 2 components: 1 in 2D, 3 in 3D.
                    .unwrap_or_else(|| vec![0.0; dim * (dim - 1) / 2]);
                out.push(CompoundPart {
                    offset: part.offset.clone().unwrap_or_else(|| vec![0.0; dim]),
                    rotation,
                    shape: shape_spec(s, part, &pkey, dim)?,
                });
            }
            ShapeSpec::Compound { parts: out }
        }
    })
}

/// A mesh pellet: its OBJ file (relative to the scene) read and scaled,
/// refused when its bounding box would span more lattice sites than the
/// particle limit (a mesh scaled far past the bath took minutes, then memory).
fn mesh_spec(
    s: &LoadedScene,
    keys: &ShapeKeys,
    key: &str,
    dim: usize,
    file: &str,
) -> Result<ShapeSpec, SceneError> {
    let path = s
        .path
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(file);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        s.invalid(
            &format!("{key}.file"),
            format!("cannot read {}: {e}", path.display()),
        )
    })?;
    let (mut vertices, triangles) = parse_obj(&text)
        .map_err(|e| s.invalid(&format!("{key}.file"), format!("{}: {e}", path.display())))?;
    let scale = keys.scale.unwrap_or(1.0);
    if !(scale.is_finite() && scale > 0.0) {
        return Err(s.invalid(
            &format!("{key}.scale"),
            format!("must be positive, got {scale}"),
        ));
    }
    for v in &mut vertices {
        v.iter_mut().for_each(|x| *x *= scale);
    }
    // The lattice sites its bounding box spans, before any sampling.
    let dx = s.scene.particles.spacing;
    let sites: f64 = (0..dim)
        .map(|a| {
            let (lo, hi) = vertices
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v[a]), h.max(v[a]))
                });
            ((hi - lo) / dx).max(0.0) + 2.0
        })
        .product();
    let limit = crate::scene::sizes::particle_limit(s);
    if sites.is_nan() || sites > limit {
        return Err(s.invalid(
                    &format!("{key}.scale"),
                    format!(
                        "the mesh at scale {scale} spans about {sites:.1e} lattice sites at spacing {dx} m; \
                         the limit is {limit:.1e} particles (`particles.max_particles`)"
                    ),
                ));
    }
    Ok(ShapeSpec::Mesh {
        vertices,
        triangles,
    })
}

/// One pellet to place: its description, material and temperature.
struct Wanted<const D: usize> {
    spec: PelletSpec<D>,
    material: u16,
    temperature: Option<Real>,
    key: String,
}

fn wanted<const D: usize>(s: &LoadedScene) -> Result<Vec<Wanted<D>>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    let sc = &s.scene;
    let mat = |name: &str| {
        sc.materials
            .iter()
            .position(|m| m.name == name)
            .unwrap_or(0) as u16
    };
    let density = |m: u16| sc.materials[m as usize].density;
    let zero_rot = || vec![0.0; <Space<D> as Dim>::ROTATIONS];
    let mut out = Vec::new();
    for (i, p) in sc.pellets.iter().enumerate() {
        let key = format!("pellet[{i}]");
        out.push(one::<D>(
            s,
            p,
            &key,
            mat(&p.material),
            density(mat(&p.material)),
        )?);
    }
    for (i, pk) in sc.pellet_packings.iter().enumerate() {
        let key = format!("pellet_packing[{i}]");
        let shape = shape_spec(s, &pk.shape, &format!("{key}.shape"), D)?;
        let built = <Space<D>>::build(&shape)
            .map_err(|e| s.invalid(&format!("{key}.shape"), e.to_string()))?;
        // The bounding ball about the shape's origin bounds it in any rotation.
        let (lo, hi) = <Space<D>>::local_bounds(&built);
        let radius = (0..1usize << D)
            .map(|c| {
                Vector::<D>::from_fn(|a, _| if c & (1 << a) != 0 { hi[a] } else { lo[a] }).norm()
            })
            .fold(0.0, Real::max);
        let gap = pk.gap.unwrap_or(sc.particles.spacing);
        let places = random_packing::<D>(
            pk.count,
            radius,
            gap,
            &vec_d::<D>(&pk.lo),
            &vec_d::<D>(&pk.hi),
            pk.seed,
            pk.random_rotation,
        )
        .map_err(|e| s.invalid(&format!("{key}.count"), e.to_string()))?;
        let m = mat(&pk.material);
        for (x, rotation) in places {
            out.push(Wanted {
                spec: PelletSpec {
                    shape: shape.clone(),
                    position: x,
                    rotation: if pk.random_rotation {
                        rotation
                    } else {
                        zero_rot()
                    },
                    velocity: Vector::<D>::zeros(),
                    angular_velocity: zero_rot(),
                    density: density(m),
                    prescribed: false,
                    pinned: false,
                },
                material: m,
                temperature: pk.heat.temperature,
                key: key.clone(),
            });
        }
    }
    Ok(out)
}

fn one<const D: usize>(
    s: &LoadedScene,
    p: &PelletSceneSpec,
    key: &str,
    material: u16,
    density: Real,
) -> Result<Wanted<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    let n_ang = <Space<D> as Dim>::ROTATIONS;
    let rotation = p
        .rotation_deg
        .as_ref()
        .map(|r| deg(&r.components()))
        .unwrap_or_else(|| vec![0.0; n_ang]);
    let omega = p
        .angular_velocity
        .as_ref()
        .map(|r| r.components())
        .unwrap_or_else(|| vec![0.0; n_ang]);
    for (name, v) in [("rotation_deg", &rotation), ("angular_velocity", &omega)] {
        if v.len() != n_ang {
            return Err(s.invalid(
                &format!("{key}.{name}"),
                match n_ang {
                    1 => format!("in 2D `{name}` is one number"),
                    n => format!("in 3D `{name}` is a vector of {n}"),
                },
            ));
        }
    }
    Ok(Wanted {
        spec: PelletSpec {
            shape: shape_spec(s, &p.shape, &format!("{key}.shape"), D)?,
            position: vec_d::<D>(&p.position),
            rotation,
            velocity: p
                .velocity
                .as_deref()
                .map(vec_d::<D>)
                .unwrap_or_else(Vector::<D>::zeros),
            angular_velocity: omega,
            density,
            prescribed: p.motion == PelletMotion::Prescribed,
            pinned: p.motion == PelletMotion::Pinned,
        },
        material,
        temperature: p.heat.temperature,
        key: key.to_owned(),
    })
}

/// What placing the pellets produced.
pub struct Placed<const D: usize>
where
    Space<D>: ShapeDim<D>,
{
    /// The pellets' rigid bodies, in the order appended.
    pub bodies: Vec<RigidBody<D>>,
    /// The particles kept (indices before placement), in order.
    pub kept: Vec<u32>,
    /// Per pellet, in the order appended: (particles, temperature, K).
    pub added: Vec<(usize, Option<Real>)>,
}

/// Adds the scene's pellets to `particles`: samples each on the lattice
/// through `lattice_origin` (sites at origin + (i + 1/2) dx), removes the
/// fluid particles closer than 0.9 dx to a pellet particle (on an aligned
/// lattice: exactly those it covers), refuses pellets that overlap a wall
/// or each other, and appends the pellet particles (kind `Rigid`, the bath's
/// flow mass `bath_mass`, their material). `Placed::kept` and
/// `Placed::added` let the caller keep per-particle tags in step.
pub fn add_pellets<const D: usize>(
    s: &LoadedScene,
    particles: &mut Particles<D>,
    lattice_origin: &Vector<D>,
    bath_mass: Real,
    bath_density: Real,
) -> Result<Placed<D>, SceneError>
where
    Space<D>: ShapeDim<D>,
{
    let dx = s.scene.particles.spacing;
    let wanted = wanted::<D>(s)?;
    if wanted.is_empty() {
        return Ok(Placed {
            bodies: vec![],
            kept: (0..particles.len() as u32).collect(),
            added: vec![],
        });
    }
    let mut placed: Vec<(PlacedPellet<D>, u16)> = Vec::with_capacity(wanted.len());
    for w in &wanted {
        let p = place_pellet::<D>(&w.spec, dx, lattice_origin)
            .map_err(|e| s.invalid(&w.key, e.to_string()))?;
        placed.push((p, w.material));
    }
    let inserted = insert_pellets(particles, placed, dx, bath_mass, bath_density).map_err(|e| {
        let (InsertError::Wall { pellet } | InsertError::Pellet { pellet, .. }) = e;
        s.invalid(&wanted[pellet].key, e.to_string())
    })?;
    Ok(Placed {
        bodies: inserted.bodies,
        kept: inserted.kept,
        added: inserted
            .added
            .iter()
            .zip(&wanted)
            .map(|(&n, w)| (n, w.temperature))
            .collect(),
    })
}
