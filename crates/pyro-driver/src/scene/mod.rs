//! The scene file: TOML, SI units. Parsed strictly (an unknown key is an
//! error), then validated for physical sense; every error names the key and
//! the line. `docs/scenes.md` documents every key.
//!
//! The scene is the shared keys (particles, time, output, materials, blocks,
//! tank, walls, probes) plus one `Option` of each model's own config, whose
//! struct, defaults and range checks live in the model's crate. `check`
//! runs the shared checks, each model's `validate`, and the checks that
//! span models (a reaction needs pellets; an Arrhenius rate needs heat).

mod check;
mod lines;

pub use check::validate;
#[cfg(feature = "gas")]
pub use gas_continuum::{BlockGasKeys, GasConfig, GasSourceConfig};
pub use lines::line_of;
#[cfg(feature = "pellets")]
pub use rigid_pellets::{PelletConfig, ReactionConfig};

/// Without the `gas` feature, `[gas]` is read only to be refused by name.
#[cfg(not(feature = "gas"))]
pub type GasConfig = toml::Value;
/// Without the `gas` feature, a block's `gas_fraction` is read only to be refused.
#[cfg(not(feature = "gas"))]
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BlockGasKeys {
    /// Refused in this build.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gas_fraction: Option<toml::Value>,
}
/// Without the `gas` feature, `[[gas_source]]` is read only to be refused.
#[cfg(not(feature = "gas"))]
pub type GasSourceConfig = toml::Value;
/// Without the `pellets` feature, `[pellets]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type PelletConfig = toml::Value;
/// Without the `pellets` feature, `[reaction]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type ReactionConfig = toml::Value;
use serde::{Deserialize, Serialize};
use sph_fluid::DensityDiffusion;
use sph_fluid::WallCondition;
pub use sph_fluid::heat::{HeatConfig, InitialTemperatureKeys, MaterialHeatKeys, WallHeatKeys};
use sph_kernels::KernelKind;
use std::path::{Path, PathBuf};

/// A scene as written in the file (before dimension-specific building).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Used for the default output folder `out/<name>`.
    pub name: String,
    /// 2 or 3.
    pub dimension: usize,
    #[serde(default)]
    pub domain: Option<DomainSpec>,
    pub particles: ParticleSpec,
    #[serde(default)]
    pub physics: PhysicsSpec,
    pub time: TimeSpec,
    #[serde(default)]
    pub output: OutputSpec,
    #[serde(default, rename = "material")]
    pub materials: Vec<MaterialSpec>,
    #[serde(default, rename = "fluid_block")]
    pub fluid_blocks: Vec<FluidBlockSpec>,
    #[serde(default)]
    pub tank: Option<TankSpec>,
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallSpec>,
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeSpec>,
    /// Heat transfer (eq 7-8); off when absent.
    #[serde(default)]
    pub heat: Option<HeatConfig>,
    #[serde(default, rename = "pellet")]
    pub pellets: Vec<PelletSceneSpec>,
    #[serde(default, rename = "pellet_packing")]
    pub pellet_packings: Vec<PelletPackingSpec>,
    #[serde(default, rename = "pellets")]
    pub pellet_settings: Option<PelletConfig>,
    /// The continuum gas model (eq 9-12); off when absent.
    #[serde(default)]
    pub gas: Option<GasConfig>,
    #[serde(default, rename = "gas_source")]
    pub gas_sources: Vec<GasSourceConfig>,
    /// The pellets' surface reaction; off when absent.
    #[serde(default)]
    pub reaction: Option<ReactionConfig>,
}

/// A pellet shape as a scene writes it: `shape = { kind = "ball", radius = 0.01 }`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShapeKeys {
    pub kind: ShapeKind,
    /// ball, m
    #[serde(default)]
    pub radius: Option<f64>,
    /// cuboid, m
    #[serde(default)]
    pub half_extents: Option<Vec<f64>>,
    /// polygon (2D) / polyhedron (3D): points whose convex hull is the shape, m
    #[serde(default)]
    pub vertices: Option<Vec<Vec<f64>>>,
    /// mesh (3D): a Wavefront OBJ file, relative to the scene file
    #[serde(default)]
    pub file: Option<String>,
    /// mesh: multiplies the OBJ coordinates (e.g. 0.001 for a file in mm)
    #[serde(default)]
    pub scale: Option<f64>,
    /// compound: the parts, each a shape with `offset` and `rotation_deg`
    #[serde(default)]
    pub parts: Option<Vec<ShapeKeys>>,
    /// compound part: where the part's origin sits in the pellet frame, m
    #[serde(default)]
    pub offset: Option<Vec<f64>>,
    /// compound part: its rotation, degrees (2D: an angle; 3D: a rotation vector)
    #[serde(default)]
    pub rotation_deg: Option<Angular>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    Ball,
    Cuboid,
    Polygon,
    Polyhedron,
    Mesh,
    Compound,
}

/// An angle (2D) or a rotation/angular-velocity vector (3D).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Angular {
    Scalar(f64),
    Vector(Vec<f64>),
}

impl Angular {
    pub fn components(&self) -> Vec<f64> {
        match self {
            Angular::Scalar(x) => vec![*x],
            Angular::Vector(v) => v.clone(),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelletSceneSpec {
    pub shape: ShapeKeys,
    /// Where the shape's origin goes (a ball's or cuboid's centre), m.
    pub position: Vec<f64>,
    /// degrees: an angle in 2D, a rotation vector (axis times angle) in 3D
    #[serde(default)]
    pub rotation_deg: Option<Angular>,
    /// m/s
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// rad/s: a number in 2D, a vector in 3D
    #[serde(default)]
    pub angular_velocity: Option<Angular>,
    pub material: String,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: InitialTemperatureKeys,
}

/// `count` pellets of one shape placed at random in a region, without overlap.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PelletPackingSpec {
    pub shape: ShapeKeys,
    pub count: usize,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    #[serde(default)]
    pub seed: u64,
    /// Smallest surface gap between the pellets' bounding balls, m (default 1 spacing).
    #[serde(default)]
    pub gap: Option<f64>,
    #[serde(default)]
    pub random_rotation: bool,
    pub material: String,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: InitialTemperatureKeys,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// m
    pub lo: Vec<f64>,
    /// m
    pub hi: Vec<f64>,
    #[serde(default)]
    pub periodic: Vec<bool>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Lattice spacing dx, m.
    pub spacing: f64,
    /// h / dx.
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    #[serde(default)]
    pub kernel: KernelKind,
    /// Re-sort storage by cell every this many steps (0: never).
    #[serde(default = "default_resort")]
    pub resort_interval: u64,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        Self {
            gravity: None,
            viscous_factor: None,
            viscous_operator: Default::default(),
            wall_condition: Default::default(),
            density_diffusion: Default::default(),
            shifting: None,
            flow: true,
        }
    }
}

fn default_smoothing_ratio() -> f64 {
    1.3
}
fn default_resort() -> u64 {
    25
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    /// m/s^2; zero when absent.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// Cleary's xi; when absent, calibrated on the lattice at this h/dx
    /// (`sph_fluid::viscosity::lattice_viscous_factor`).
    #[serde(default)]
    pub viscous_factor: Option<f64>,
    #[serde(default)]
    pub viscous_operator: sph_fluid::ViscousOperator,
    #[serde(default)]
    pub wall_condition: WallCondition,
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// Particle shifting (Lind et al. 2012); off when absent.
    #[serde(default)]
    pub shifting: Option<sph_fluid::ParticleShifting>,
    /// Solve the flow; false for conduction-only scenes (needs `time.dt_max`).
    #[serde(default = "yes")]
    pub flow: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Simulated end time, s.
    pub end: f64,
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    #[serde(default = "default_viscous_number")]
    pub viscous_number: f64,
    #[serde(default = "default_force_number")]
    pub force_number: f64,
    /// Floor on the step, s; below it the run stops with a diagnosis.
    #[serde(default = "default_dt_min")]
    pub dt_min: f64,
    /// Ceiling on the step, s.
    #[serde(default)]
    pub dt_max: Option<f64>,
    /// Stop when a fluid particle's |rho/rho0 - 1| exceeds this.
    #[serde(default = "default_max_dev")]
    pub max_density_deviation: f64,
}

fn default_cfl() -> f64 {
    0.25
}
fn default_viscous_number() -> f64 {
    sph_fluid::TimeStepLimits::default().viscous_number
}
fn default_force_number() -> f64 {
    0.25
}
fn default_dt_min() -> f64 {
    1e-9
}
fn default_max_dev() -> f64 {
    0.2
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Simulated time between particle frames, s (0: first and last only).
    #[serde(default = "default_frame_interval")]
    pub interval: f64,
    /// Simulated time between diagnostics rows, s (0: every step).
    #[serde(default)]
    pub diagnostics_interval: Option<f64>,
    /// Simulated time between checkpoints, s (0: at the end only).
    #[serde(default)]
    pub checkpoint_interval: f64,
    /// Write VTU frames (off for quick parameter sweeps).
    #[serde(default = "yes")]
    pub frames: bool,
    /// PNG pictures at every frame time (none unless given).
    #[serde(default)]
    pub snapshots: Option<SnapshotSpec>,
}

/// `[output.snapshots]`: PNG pictures of the particles coloured by a field.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SnapshotSpec {
    /// A particle field: `temperature` (default with [heat]), `speed`
    /// (default otherwise), `pressure`, `density`, `kind`, `material`,
    /// `body`, or any scalar field the run carries.
    #[serde(default)]
    pub field: Option<String>,
    /// Colour-scale limits [min, max]; default: the first picture's range.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// `blue_red` (default) or `inferno`.
    #[serde(default)]
    pub colormap: Option<String>,
    /// Width of the picture's plot area, pixels.
    #[serde(default = "default_snapshot_width")]
    pub width: u32,
    /// 3D: the axis looked along (default 1, y); particles within one
    /// spacing of the mid-plane across it are drawn.
    #[serde(default)]
    pub view_axis: Option<usize>,
}

fn default_snapshot_width() -> u32 {
    900
}

fn default_frame_interval() -> f64 {
    0.05
}
fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            interval: default_frame_interval(),
            diagnostics_interval: None,
            checkpoint_interval: 0.0,
            frames: true,
            snapshots: None,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub name: String,
    /// kg/m^3
    pub density: f64,
    /// Pa s
    #[serde(default)]
    pub viscosity: f64,
    /// m/s
    pub sound_speed: f64,
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// The heat model's keys (conductivity, heat capacity, latent heat, ...).
    #[serde(flatten)]
    pub heat: MaterialHeatKeys,
    /// Pa, added to eq 5 (0 for free surfaces; > 0 in closed boxes against
    /// the tensile instability).
    #[serde(default)]
    pub background_pressure: f64,
    /// Pa: the lowest pressure the liquid sustains (absent: any tension).
    #[serde(default)]
    pub cavitation_pressure: Option<f64>,
}

fn default_gamma() -> f64 {
    7.0
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidBlockSpec {
    pub material: String,
    /// m
    pub lo: Vec<f64>,
    /// m
    pub hi: Vec<f64>,
    /// m/s
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Start from hydrostatic density below the block's top (with gravity).
    #[serde(default = "yes")]
    pub hydrostatic: bool,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: InitialTemperatureKeys,
    /// The gas model's key: the initial gas fraction.
    #[serde(flatten)]
    pub gas: BlockGasKeys,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Inner faces of the walls, m.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// Wall thickness in particles; enough to cover the kernel support when absent.
    #[serde(default)]
    pub layers: Option<usize>,
    #[serde(default = "yes")]
    pub open_top: bool,
    /// Material whose EOS the wall pressure uses; the first when absent.
    #[serde(default)]
    pub material: Option<String>,
    /// The heat model's keys (temperature, conducting).
    #[serde(flatten)]
    pub heat: WallHeatKeys,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// The solid box filled with boundary particles, m.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// Prescribed constant velocity, m/s (moving walls, e.g. Couette).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    #[serde(default)]
    pub material: Option<String>,
    /// The heat model's keys (temperature, conducting, heat_flux).
    #[serde(flatten)]
    pub heat: WallHeatKeys,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in diagnostics.csv.
    pub name: String,
    pub quantity: ProbeQuantity,
    /// Where point quantities are interpolated, m.
    #[serde(default)]
    pub position: Option<Vec<f64>>,
    /// Axis of `front` and velocity component probes (0 = x).
    #[serde(default)]
    pub axis: Option<usize>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ProbeQuantity {
    /// Shepard-interpolated fluid pressure at `position`, Pa.
    Pressure,
    /// Shepard-interpolated density at `position`, kg/m^3.
    Density,
    /// Shepard-interpolated velocity component `axis` at `position`, m/s.
    Velocity,
    /// Largest fluid particle coordinate along `axis`, m (a surge front).
    Front,
}

/// What is wrong with a scene, where.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}:{line}: `{key}`: {reason}", line = line.map(|l| l.to_string()).unwrap_or_else(|| "?".into()))]
    Invalid {
        path: PathBuf,
        key: String,
        line: Option<usize>,
        reason: String,
    },
}

/// A parsed scene with its source text (kept for error lines, run.json and checkpoints).
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub source: String,
    pub path: PathBuf,
}

impl LoadedScene {
    pub fn from_file(path: &Path) -> Result<Self, SceneError> {
        let source = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_str(&source, path)
    }

    /// Parses and validates `source`; `path` is only used in messages.
    pub fn from_str(source: &str, path: &Path) -> Result<Self, SceneError> {
        let scene: Scene = toml::from_str(source).map_err(|e| {
            lines::unknown_key_in_table(source, &e, path).unwrap_or_else(|| SceneError::Parse {
                path: path.to_owned(),
                message: e.to_string().trim_end().to_owned(),
            })
        })?;
        let loaded = Self {
            scene,
            source: source.to_owned(),
            path: path.to_owned(),
        };
        check::validate(&loaded)?;
        Ok(loaded)
    }

    /// An `Invalid` error at `key` (dotted path, `[i]` for array entries).
    pub fn invalid(&self, key: &str, reason: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            path: self.path.clone(),
            key: key.to_owned(),
            line: line_of(&self.source, key),
            reason: reason.into(),
        }
    }
}
