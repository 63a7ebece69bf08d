//! The pellets' keys as a scene writes them: `[[pellet]]` (one pellet,
//! placed), `[[pellet_packing]]` (many, placed at random) and their
//! `shape`, with the checks that need no other table. The driver checks
//! what spans tables (the material's name, the temperature with `[heat]`)
//! and reads a mesh's file, since a physics crate reads no files.

use serde::{Deserialize, Serialize};
use sph_fluid::ConfigError;
use sph_fluid::config::{boxed, vector};
use sph_fluid::heat::InitialTemperatureKeys;

/// A pellet shape as a scene writes it: `shape = { kind = "ball", radius = 0.01 }`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShapeKeys {
    /// `kind`: which shape; it decides which other keys apply.
    pub kind: ShapeKind,
    /// `radius` of a ball, m.
    #[serde(default)]
    pub radius: Option<f64>,
    /// `half_extents` of a cuboid, m.
    #[serde(default)]
    pub half_extents: Option<Vec<f64>>,
    /// `vertices` of a polygon (2D) or polyhedron (3D): points whose convex hull is the shape, m.
    #[serde(default)]
    pub vertices: Option<Vec<Vec<f64>>>,
    /// `file` of a mesh (3D): a Wavefront OBJ file, relative to the scene file.
    #[serde(default)]
    pub file: Option<String>,
    /// `scale` of a mesh: multiplies the OBJ coordinates (e.g. 0.001 for a file in mm; default 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// `parts` of a compound: shapes, each with `offset` and `rotation_deg`.
    #[serde(default)]
    pub parts: Option<Vec<ShapeKeys>>,
    /// `offset` of a compound part: where the part's origin sits in the pellet frame, m.
    #[serde(default)]
    pub offset: Option<Vec<f64>>,
    /// `rotation_deg` of a compound part, degrees (2D: an angle; 3D: a rotation vector).
    #[serde(default)]
    pub rotation_deg: Option<Angular>,
}

/// A shape's `kind`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// `"ball"`: a disc in 2D, a sphere in 3D (`radius`).
    Ball,
    /// `"cuboid"`: a box centred on the origin (`half_extents`).
    Cuboid,
    /// `"polygon"` (2D): the convex hull of `vertices`.
    Polygon,
    /// `"polyhedron"` (3D): the convex hull of `vertices`.
    Polyhedron,
    /// `"mesh"` (3D): a closed, outward-wound triangle mesh from an OBJ `file`.
    Mesh,
    /// `"compound"`: a union of `parts`.
    Compound,
}

/// An angle (2D) or a rotation/angular-velocity vector (3D).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Angular {
    /// A number: an angle or angular velocity about the out-of-plane axis (2D).
    Scalar(f64),
    /// A vector: axis times angle, or angular velocity (3D).
    Vector(Vec<f64>),
}

impl Angular {
    /// The components: one for a number, the vector's otherwise.
    pub fn components(&self) -> Vec<f64> {
        match self {
            Angular::Scalar(x) => vec![*x],
            Angular::Vector(v) => v.clone(),
        }
    }
}

/// `[[pellet]]`: one rigid pellet.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelletSceneSpec {
    /// `shape`: the pellet's shape.
    pub shape: ShapeKeys,
    /// Where the shape's origin goes (a ball's or cuboid's centre), m.
    pub position: Vec<f64>,
    /// The shape's rotation, degrees: an angle in 2D, a rotation vector (axis times angle) in 3D.
    #[serde(default)]
    pub rotation_deg: Option<Angular>,
    /// Initial velocity of the centre of mass, m/s (zero when absent).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Initial angular velocity, rad/s: a number in 2D, a vector in 3D (zero when absent).
    #[serde(default)]
    pub angular_velocity: Option<Angular>,
    /// `free` (default): the bath, weight and contacts move the pellet;
    /// `prescribed`: it keeps `velocity` and `angular_velocity` for the whole
    /// run (a stirrer, a lance), and the bath's force and torque on it are
    /// still reported; `pinned`: the centre keeps `velocity`, the pellet
    /// turns freely (an axle).
    #[serde(default)]
    pub motion: PelletMotion,
    /// Name of the `[[material]]` whose density is the pellet's.
    pub material: String,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: InitialTemperatureKeys,
}

/// A `[[pellet]]`'s `motion`.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PelletMotion {
    /// Moved by its loads.
    #[default]
    Free,
    /// Kinematic: constant velocity and angular velocity.
    Prescribed,
    /// Constant velocity of the centre; free to turn.
    Pinned,
}

/// `[[pellet_packing]]`: `count` pellets of one shape placed at random in a region, without
/// overlap.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelletPackingSpec {
    /// `shape`: every pellet's shape.
    pub shape: ShapeKeys,
    /// Number of pellets (at least 1).
    pub count: usize,
    /// Lower corner of the region the pellets' bounding balls must lie in, m.
    pub lo: Vec<f64>,
    /// Upper corner of that region, m.
    pub hi: Vec<f64>,
    /// Random seed; the same seed gives the same packing on every machine.
    #[serde(default)]
    pub seed: u64,
    /// Smallest surface gap between the pellets' bounding balls, m (default 1 spacing).
    #[serde(default)]
    pub gap: Option<f64>,
    /// Give each pellet a uniformly random orientation.
    #[serde(default)]
    pub random_rotation: bool,
    /// Name of the `[[material]]` whose density is the pellets'.
    pub material: String,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: InitialTemperatureKeys,
}

impl ShapeKeys {
    /// The keys given fit the shape's kind and the scene's `dimension`;
    /// keys relative to the shape's table.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        use ShapeKind::*;
        let kind = format!("{:?}", self.kind).to_lowercase();
        let stray = |name: &str, present: bool| -> Result<(), ConfigError> {
            if present {
                Err(ConfigError::new(
                    name,
                    format!("`{name}` does not apply to a {kind}"),
                ))
            } else {
                Ok(())
            }
        };
        stray("radius", self.radius.is_some() && self.kind != Ball)?;
        stray(
            "half_extents",
            self.half_extents.is_some() && self.kind != Cuboid,
        )?;
        stray(
            "vertices",
            self.vertices.is_some() && !matches!(self.kind, Polygon | Polyhedron),
        )?;
        stray("file", self.file.is_some() && self.kind != Mesh)?;
        stray("scale", self.scale.is_some() && self.kind != Mesh)?;
        stray("parts", self.parts.is_some() && self.kind != Compound)?;
        match (self.kind, dimension) {
            (Polygon, 3) => Err(ConfigError::new(
                "kind",
                "a polygon is 2D: use `polyhedron` in 3D",
            )),
            (Polyhedron | Mesh, 2) => Err(ConfigError::new(
                "kind",
                format!("a {kind} is 3D: use `polygon` or `compound` in 2D"),
            )),
            _ => Ok(()),
        }
    }
}

impl PelletSceneSpec {
    /// The pellet's own keys in a `dimension`-D scene (its shape's are
    /// `ShapeKeys::validate`'s); keys relative to the `[[pellet]]` entry.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        vector("position", &self.position, dimension)?;
        if let Some(v) = &self.velocity {
            vector("velocity", v, dimension)?;
        }
        for (name, angular) in [
            ("rotation_deg", &self.rotation_deg),
            ("angular_velocity", &self.angular_velocity),
        ] {
            if let Some(x) = angular
                .as_ref()
                .and_then(|a| a.components().into_iter().find(|x| !x.is_finite()))
            {
                return Err(ConfigError::new(
                    name,
                    format!("component {x} is not finite"),
                ));
            }
        }
        Ok(())
    }
}

impl PelletPackingSpec {
    /// The packing's own keys in a `dimension`-D scene; keys relative to
    /// the `[[pellet_packing]]` entry.
    pub fn validate(&self, dimension: usize) -> Result<(), ConfigError> {
        boxed("", &self.lo, &self.hi, dimension)?;
        if self.count == 0 {
            return Err(ConfigError::new("count", "must be at least 1"));
        }
        if let Some(g) = self.gap
            && !(g.is_finite() && g >= 0.0)
        {
            return Err(ConfigError::new("gap", format!("must be >= 0, got {g}")));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball() -> ShapeKeys {
        ShapeKeys {
            kind: ShapeKind::Ball,
            radius: Some(0.01),
            half_extents: None,
            vertices: None,
            file: None,
            scale: None,
            parts: None,
            offset: None,
            rotation_deg: None,
        }
    }

    #[test]
    fn shape_keys_must_fit_the_kind_and_the_dimension() {
        assert_eq!(ball().validate(2), Ok(()));
        let stray = ShapeKeys {
            half_extents: Some(vec![0.1, 0.1]),
            ..ball()
        };
        let e = stray.validate(2).unwrap_err();
        assert_eq!(e.key, "half_extents");
        assert!(e.reason.contains("does not apply to a ball"), "{e}");
        let polygon = ShapeKeys {
            kind: ShapeKind::Polygon,
            radius: None,
            vertices: Some(vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 1.0]]),
            ..ball()
        };
        assert_eq!(polygon.validate(2), Ok(()));
        assert_eq!(polygon.validate(3).unwrap_err().key, "kind");
    }

    #[test]
    fn a_pellet_and_a_packing_check_their_own_keys() {
        let pellet = PelletSceneSpec {
            shape: ball(),
            position: vec![0.1, 0.2],
            rotation_deg: None,
            velocity: None,
            angular_velocity: Some(Angular::Scalar(f64::NAN)),
            motion: PelletMotion::Free,
            material: "pellet".into(),
            heat: Default::default(),
        };
        assert_eq!(pellet.validate(2).unwrap_err().key, "angular_velocity");
        assert_eq!(pellet.validate(3).unwrap_err().key, "position");
        let packing = PelletPackingSpec {
            shape: ball(),
            count: 0,
            lo: vec![0.0, 0.0],
            hi: vec![1.0, 1.0],
            seed: 0,
            gap: None,
            random_rotation: false,
            material: "pellet".into(),
            heat: Default::default(),
        };
        assert_eq!(packing.validate(2).unwrap_err().key, "count");
        let inverted = PelletPackingSpec {
            count: 3,
            hi: vec![1.0, -1.0],
            ..packing
        };
        assert_eq!(inverted.validate(2).unwrap_err().key, "hi");
    }
}
