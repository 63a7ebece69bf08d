//! Pellet shapes: the one module where parry (and its glam vectors) meets
//! the project's nalgebra types. Everything parry answers — inside tests,
//! bounding boxes, mass properties — is asked here and returned in
//! nalgebra form; no other module names a parry or glam type.

use crate::RigidDim;
use nalgebra::Matrix3;
use parry2d_f64 as p2;
use parry3d_f64 as p3;
use sph_fluid::{Real, Vector};
use sph_kernels::Space;

/// A pellet shape in its body frame, m. Vectors have D components.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeSpec {
    /// A disc in 2D, a sphere in 3D, centred on the origin.
    Ball {
        /// Radius, m.
        radius: Real,
    },
    /// A box of these half-widths, centred on the origin.
    Cuboid {
        /// Half-width along each axis, m.
        half_extents: Vec<Real>,
    },
    /// The convex hull of these points: a convex polygon in 2D, a convex
    /// polyhedron in 3D.
    Convex {
        /// The points, m.
        vertices: Vec<Vec<Real>>,
    },
    /// A closed triangle mesh with outward normals (3D only).
    Mesh {
        /// Vertex positions, m.
        vertices: Vec<[Real; 3]>,
        /// Vertex indices (from 0) of each triangle.
        triangles: Vec<[u32; 3]>,
    },
    /// A union of balls, cuboids and convex hulls, each placed in the body frame.
    Compound {
        /// The parts with their placements.
        parts: Vec<CompoundPart>,
    },
}

/// One part of a compound shape.
#[derive(Clone, Debug, PartialEq)]
pub struct CompoundPart {
    /// m
    pub offset: Vec<Real>,
    /// Rotation vector (axis times angle), rad; one component in 2D.
    pub rotation: Vec<Real>,
    /// The part's shape in its own frame.
    pub shape: ShapeSpec,
}

/// Why a shape could not be built or read.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum GeometryError {
    /// The shape's description is invalid (a non-positive or non-finite size,
    /// the wrong number of components, an open or inconsistent mesh, ...).
    #[error("{0}")]
    Invalid(String),
    /// A Wavefront OBJ text could not be read.
    #[error("OBJ line {line}: {reason}")]
    Obj {
        /// Line of the OBJ text (from 1) at fault.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
}

fn invalid(s: impl Into<String>) -> GeometryError {
    GeometryError::Invalid(s.into())
}

/// Mass properties of a solid shape of uniform density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties<const D: usize, I> {
    /// kg (per metre in 2D)
    pub mass: Real,
    /// Centre of mass in the body frame, m.
    pub centre: Vector<D>,
    /// About the centre of mass, body frame, kg m^2 (per metre in 2D).
    pub inertia: I,
}

/// Geometry queries on a built shape. Implemented for `Space<2>` (parry2d)
/// and `Space<3>` (parry3d).
pub trait ShapeDim<const D: usize>: RigidDim<D> {
    /// The built shape (parry's) in the body frame.
    type Shape: Send + Sync;
    /// Builds the shape of `spec`, checking its description.
    fn build(spec: &ShapeSpec) -> Result<Self::Shape, GeometryError>;
    /// Whether the body-frame point `x` is inside the shape.
    fn contains(shape: &Self::Shape, x: &Vector<D>) -> bool;
    /// Body-frame bounding box (lower, upper corner), m.
    fn local_bounds(shape: &Self::Shape) -> (Vector<D>, Vector<D>);
    /// parry's exact mass properties at `density`, kg/m^D.
    fn mass_properties(shape: &Self::Shape, density: Real) -> MassProperties<D, Self::Inertia>;
}

fn finite(v: &[Real], what: &str) -> Result<(), GeometryError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(format!("{what} has a non-finite component")))
    }
}

fn positive(x: Real, what: &str) -> Result<(), GeometryError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(format!(
            "{what} must be positive and finite, got {x}"
        )))
    }
}

fn components<const N: usize>(v: &[Real], what: &str) -> Result<[Real; N], GeometryError> {
    finite(v, what)?;
    v.try_into()
        .map_err(|_| invalid(format!("{what} needs {N} components, got {}", v.len())))
}

/// The (pose, shape) list of a compound, in either dimension: at least one
/// part, and no part a compound or a mesh (parry's compounds take neither).
fn compound_parts<S, P>(
    parts: &[CompoundPart],
    build: impl Fn(&ShapeSpec) -> Result<S, GeometryError>,
    pose: impl Fn(&CompoundPart) -> Result<P, GeometryError>,
) -> Result<Vec<(P, S)>, GeometryError> {
    if parts.is_empty() {
        return Err(invalid("a compound needs at least one part"));
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, part)| {
            let context = |e: GeometryError| invalid(format!("compound part {}: {e}", i + 1));
            if matches!(
                part.shape,
                ShapeSpec::Compound { .. } | ShapeSpec::Mesh { .. }
            ) {
                return Err(context(invalid(
                    "parts are balls, cuboids or convex shapes",
                )));
            }
            Ok((
                pose(part).map_err(context)?,
                build(&part.shape).map_err(context)?,
            ))
        })
        .collect()
}

impl ShapeDim<2> for Space<2> {
    type Shape = p2::shape::SharedShape;

    fn build(spec: &ShapeSpec) -> Result<Self::Shape, GeometryError> {
        use p2::math::Vector as V;
        match spec {
            ShapeSpec::Ball { radius } => {
                positive(*radius, "radius")?;
                Ok(p2::shape::SharedShape::ball(*radius))
            }
            ShapeSpec::Cuboid { half_extents } => {
                let [hx, hy] = components::<2>(half_extents, "half_extents")?;
                positive(hx.min(hy), "every half extent")?;
                Ok(p2::shape::SharedShape::cuboid(hx, hy))
            }
            ShapeSpec::Convex { vertices } => {
                let pts = vertices
                    .iter()
                    .map(|v| components::<2>(v, "a vertex").map(|[x, y]| V::new(x, y)))
                    .collect::<Result<Vec<_>, _>>()?;
                let hull = p2::shape::SharedShape::convex_hull(&pts)
                    .ok_or_else(|| invalid("the vertices have no convex hull of positive area"))?;
                if hull.mass_properties(1.0).mass() <= 0.0 {
                    return Err(invalid("the convex hull has no area"));
                }
                Ok(hull)
            }
            ShapeSpec::Mesh { .. } => Err(invalid(
                "a triangle mesh is a 3D shape; in 2D use a convex polygon or a compound",
            )),
            ShapeSpec::Compound { parts } => {
                let out = compound_parts(parts, Self::build, |part| {
                    let [x, y] = components::<2>(&part.offset, "a part's offset")?;
                    let [angle] = components::<1>(&part.rotation, "a part's rotation")?;
                    Ok(p2::math::Pose::new(V::new(x, y), angle))
                })?;
                Ok(p2::shape::SharedShape::compound(out))
            }
        }
    }

    fn contains(shape: &Self::Shape, x: &Vector<2>) -> bool {
        shape.contains_local_point(p2::math::Vector::new(x[0], x[1]))
    }

    fn local_bounds(shape: &Self::Shape) -> (Vector<2>, Vector<2>) {
        let b = shape.compute_local_aabb();
        (
            Vector::<2>::new(b.mins.x, b.mins.y),
            Vector::<2>::new(b.maxs.x, b.maxs.y),
        )
    }

    fn mass_properties(shape: &Self::Shape, density: Real) -> MassProperties<2, Real> {
        let m = shape.mass_properties(density);
        MassProperties {
            mass: m.mass(),
            centre: Vector::<2>::new(m.local_com.x, m.local_com.y),
            inertia: m.principal_inertia(),
        }
    }
}

impl ShapeDim<3> for Space<3> {
    type Shape = p3::shape::SharedShape;

    fn build(spec: &ShapeSpec) -> Result<Self::Shape, GeometryError> {
        use p3::math::Vector as V;
        match spec {
            ShapeSpec::Ball { radius } => {
                positive(*radius, "radius")?;
                Ok(p3::shape::SharedShape::ball(*radius))
            }
            ShapeSpec::Cuboid { half_extents } => {
                let [hx, hy, hz] = components::<3>(half_extents, "half_extents")?;
                positive(hx.min(hy).min(hz), "every half extent")?;
                Ok(p3::shape::SharedShape::cuboid(hx, hy, hz))
            }
            ShapeSpec::Convex { vertices } => {
                let pts = vertices
                    .iter()
                    .map(|v| components::<3>(v, "a vertex").map(|[x, y, z]| V::new(x, y, z)))
                    .collect::<Result<Vec<_>, _>>()?;
                let hull = p3::shape::SharedShape::convex_hull(&pts).ok_or_else(|| {
                    invalid("the vertices have no convex hull of positive volume")
                })?;
                if hull.mass_properties(1.0).mass() <= 0.0 {
                    return Err(invalid("the convex hull has no volume"));
                }
                Ok(hull)
            }
            ShapeSpec::Mesh {
                vertices,
                triangles,
            } => {
                check_closed_mesh(vertices.len(), triangles)?;
                // Divergence theorem: sum v0 . (v1 x v2) / 6 is the enclosed
                // volume, negative when the triangles are wound inwards.
                let signed_volume: Real = triangles
                    .iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|i| nalgebra::Vector3::from(vertices[i as usize]));
                        a.dot(&b.cross(&c)) / 6.0
                    })
                    .sum();
                if signed_volume.is_nan() || signed_volume <= 0.0 {
                    return Err(invalid(
                        "the mesh encloses no volume: are its triangles wound with outward normals \
                         (counter-clockwise seen from outside)?",
                    ));
                }
                let pts: Vec<V> = vertices
                    .iter()
                    .map(|v| finite(v, "a mesh vertex").map(|_| V::new(v[0], v[1], v[2])))
                    .collect::<Result<_, _>>()?;
                // ORIENTED computes the pseudo-normals that parry's inside
                // test needs on a mesh (without it, "inside" means "on a triangle").
                let mesh = p3::shape::SharedShape::trimesh_with_flags(
                    pts,
                    triangles.clone(),
                    p3::shape::TriMeshFlags::ORIENTED,
                )
                .map_err(|e| invalid(format!("the triangle mesh is unusable: {e:?}")))?;
                if mesh.mass_properties(1.0).mass() <= 0.0 {
                    return Err(invalid(
                        "the mesh encloses no volume: are its triangles wound with outward normals \
                         (counter-clockwise seen from outside)?",
                    ));
                }
                Ok(mesh)
            }
            ShapeSpec::Compound { parts } => {
                let out = compound_parts(parts, Self::build, |part| {
                    let [x, y, z] = components::<3>(&part.offset, "a part's offset")?;
                    let [rx, ry, rz] = components::<3>(&part.rotation, "a part's rotation")?;
                    Ok(p3::math::Pose::new(V::new(x, y, z), V::new(rx, ry, rz)))
                })?;
                Ok(p3::shape::SharedShape::compound(out))
            }
        }
    }

    fn contains(shape: &Self::Shape, x: &Vector<3>) -> bool {
        shape.contains_local_point(p3::math::Vector::new(x[0], x[1], x[2]))
    }

    fn local_bounds(shape: &Self::Shape) -> (Vector<3>, Vector<3>) {
        let b = shape.compute_local_aabb();
        (
            Vector::<3>::new(b.mins.x, b.mins.y, b.mins.z),
            Vector::<3>::new(b.maxs.x, b.maxs.y, b.maxs.z),
        )
    }

    fn mass_properties(shape: &Self::Shape, density: Real) -> MassProperties<3, Matrix3<Real>> {
        let m = shape.mass_properties(density);
        let i = m.reconstruct_inertia_matrix();
        MassProperties {
            mass: m.mass(),
            centre: Vector::<3>::new(m.local_com.x, m.local_com.y, m.local_com.z),
            // glam matrices are column-major: element (r, c) is col(c)[r].
            inertia: Matrix3::from_fn(|r, c| i.col(c)[r]),
        }
    }
}

/// A closed, consistently oriented surface has every edge in exactly two
/// triangles, once in each direction.
fn check_closed_mesh(vertices: usize, triangles: &[[u32; 3]]) -> Result<(), GeometryError> {
    if triangles.is_empty() {
        return Err(invalid("the mesh has no triangles"));
    }
    let mut edges = std::collections::HashMap::<(u32, u32), i32>::new();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a as usize >= vertices || b as usize >= vertices {
                return Err(invalid(format!(
                    "triangle {} names vertex {} but the mesh has {vertices}",
                    t + 1,
                    a.max(b) + 1
                )));
            }
            if a == b {
                return Err(invalid(format!("triangle {} repeats a vertex", t + 1)));
            }
            *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
        }
    }
    let mut counts = std::collections::HashMap::<(u32, u32), usize>::new();
    for tri in triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *counts.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    if let Some(((a, b), n)) = counts.iter().find(|(_, n)| **n != 2) {
        return Err(invalid(format!(
            "the mesh is not closed: edge {}-{} is in {n} triangle(s), not 2",
            a + 1,
            b + 1
        )));
    }
    if let Some(((a, b), _)) = edges.iter().find(|(_, s)| **s != 0) {
        return Err(invalid(format!(
            "the mesh is not consistently oriented at edge {}-{}",
            a + 1,
            b + 1
        )));
    }
    Ok(())
}

/// Vertices (m) and triangles (vertex indices from 0) of a mesh.
pub type ObjMesh = (Vec<[Real; 3]>, Vec<[u32; 3]>);

/// Vertices and triangles of a Wavefront OBJ text: `v x y z` and `f i j k
/// ...` lines (polygons fanned into triangles, `i/t/n` forms and negative
/// indices accepted); other lines are ignored.
pub fn parse_obj(text: &str) -> Result<ObjMesh, GeometryError> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let err = |reason: String| GeometryError::Obj {
            line: i + 1,
            reason,
        };
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let xyz: Vec<Real> = words
                    .take(3)
                    .map(|w| w.parse::<Real>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| err(format!("bad vertex coordinate: {e}")))?;
                if xyz.len() != 3 || xyz.iter().any(|x| !x.is_finite()) {
                    return Err(err("a vertex needs three finite coordinates".into()));
                }
                vertices.push([xyz[0], xyz[1], xyz[2]]);
            }
            Some("f") => {
                let idx: Vec<u32> = words
                    .map(|w| {
                        let first = w.split('/').next().unwrap_or("");
                        let k: i64 = first
                            .parse()
                            .map_err(|_| err(format!("bad face index `{w}`")))?;
                        let n = vertices.len() as i64;
                        let k = if k < 0 { n + k } else { k - 1 };
                        if k < 0 || k >= n {
                            return Err(err(format!(
                                "face index `{w}` is not one of the {n} vertices so far"
                            )));
                        }
                        Ok(k as u32)
                    })
                    .collect::<Result<_, _>>()?;
                if idx.len() < 3 {
                    return Err(err("a face needs at least three vertices".into()));
                }
                for k in 1..idx.len() - 1 {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if triangles.is_empty() {
        return Err(GeometryError::Obj {
            line: text.lines().count(),
            reason: "no faces (`f` lines) found".into(),
        });
    }
    Ok((vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) const CUBE_OBJ: &str = "# unit cube, outward normals
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

    #[test]
    fn obj_cube_is_closed_and_contains_its_centre() {
        let (v, t) = parse_obj(CUBE_OBJ).unwrap();
        assert_eq!((v.len(), t.len()), (8, 12));
        let shape = <Space<3> as ShapeDim<3>>::build(&ShapeSpec::Mesh {
            vertices: v,
            triangles: t,
        })
        .unwrap();
        assert!(<Space<3> as ShapeDim<3>>::contains(
            &shape,
            &Vector::<3>::new(0.5, 0.5, 0.5)
        ));
        assert!(!<Space<3> as ShapeDim<3>>::contains(
            &shape,
            &Vector::<3>::new(1.5, 0.5, 0.5)
        ));
        assert!(!<Space<3> as ShapeDim<3>>::contains(
            &shape,
            &Vector::<3>::new(0.5, 0.5, -0.01)
        ));
        let m = <Space<3> as ShapeDim<3>>::mass_properties(&shape, 2.0);
        assert!((m.mass - 2.0).abs() < 1e-12);
        assert!((m.inertia[(0, 0)] - 2.0 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn inside_out_or_open_meshes_are_refused() {
        let (v, t) = parse_obj(CUBE_OBJ).unwrap();
        let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
        let e = <Space<3> as ShapeDim<3>>::build(&ShapeSpec::Mesh {
            vertices: v.clone(),
            triangles: flipped,
        })
        .err()
        .unwrap();
        assert!(e.to_string().contains("outward"), "{e}");
        let e = <Space<3> as ShapeDim<3>>::build(&ShapeSpec::Mesh {
            vertices: v,
            triangles: t[..11].to_vec(),
        })
        .err()
        .unwrap();
        assert!(e.to_string().contains("not closed"), "{e}");
    }

    #[test]
    fn obj_errors_name_the_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap_err();
        assert!(e.to_string().starts_with("OBJ line 3"), "{e}");
        let e = parse_obj("v 0 0 x\n").unwrap_err();
        assert!(e.to_string().starts_with("OBJ line 1"), "{e}");
    }

    #[test]
    fn bad_shapes_are_errors() {
        let bad = [
            ShapeSpec::Ball { radius: -1.0 },
            ShapeSpec::Cuboid {
                half_extents: vec![1.0],
            },
            ShapeSpec::Convex {
                vertices: vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![2.0, 0.0]],
            },
            ShapeSpec::Compound { parts: vec![] },
            ShapeSpec::Compound {
                parts: vec![CompoundPart {
                    offset: vec![0.0, 0.0],
                    rotation: vec![0.0],
                    shape: ShapeSpec::Compound { parts: vec![] },
                }],
            },
            ShapeSpec::Compound {
                parts: vec![CompoundPart {
                    offset: vec![0.0],
                    rotation: vec![0.0],
                    shape: ShapeSpec::Ball { radius: 1.0 },
                }],
            },
        ];
        for s in &bad {
            assert!(<Space<2> as ShapeDim<2>>::build(s).is_err(), "{s:?}");
        }
    }
}
