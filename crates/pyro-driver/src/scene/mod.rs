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
pub(crate) mod sizes;

#[cfg(feature = "bubbles")]
pub use bubbles_dem::{BubbleConfig, BubbleSourceConfig};
pub(crate) use check::free_slip_walls;
pub use check::validate;
#[cfg(feature = "gas")]
pub use gas_continuum::{
    BlockGasKeys, DissolvedGasConfig, GasConfig, GasSourceConfig, MaterialSoluteKeys,
};
pub use lines::line_of;
#[cfg(feature = "pellets")]
pub use rigid_pellets::keys::{
    Angular, PelletMotion, PelletPackingSpec, PelletSceneSpec, ShapeKeys, ShapeKind,
};
#[cfg(feature = "pellets")]
pub use rigid_pellets::{PelletConfig, ReactionConfig};
/// Without the `pellets` feature, `[[pellet]]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type PelletSceneSpec = toml::Value;
/// Without the `pellets` feature, `[[pellet_packing]]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type PelletPackingSpec = toml::Value;

/// Without the `gas` feature, `[gas]` is read only to be refused by name.
#[cfg(not(feature = "gas"))]
pub type GasConfig = toml::Value;
/// Without the `gas` feature, a block's gas keys are read only to be refused.
#[cfg(not(feature = "gas"))]
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct BlockGasKeys {
    /// Refused in this build.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gas_fraction: Option<toml::Value>,
    /// Refused in this build.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dissolved_gas: Option<toml::Value>,
}
/// Without the `gas` feature, `[dissolved_gas]` is read only to be refused by name.
#[cfg(not(feature = "gas"))]
pub type DissolvedGasConfig = toml::Value;
/// Without the `gas` feature, a material's dissolved-gas keys are read only to be refused.
#[cfg(not(feature = "gas"))]
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct MaterialSoluteKeys {
    /// Refused in this build.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gas_diffusivity: Option<toml::Value>,
    /// Refused in this build.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solubility: Option<toml::Value>,
}
#[cfg(not(feature = "gas"))]
impl MaterialSoluteKeys {
    /// Whether any key is given.
    pub fn any(&self) -> bool {
        self.gas_diffusivity.is_some() || self.solubility.is_some()
    }
}
/// Without the `gas` feature, `[[gas_source]]` is read only to be refused.
#[cfg(not(feature = "gas"))]
pub type GasSourceConfig = toml::Value;
/// Without the `bubbles` feature, `[bubbles]` is read only to be refused by name.
#[cfg(not(feature = "bubbles"))]
pub type BubbleConfig = toml::Value;
/// Without the `bubbles` feature, `[[bubble_source]]` is read only to be refused.
#[cfg(not(feature = "bubbles"))]
pub type BubbleSourceConfig = toml::Value;
/// Without the `pellets` feature, `[pellets]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type PelletConfig = toml::Value;
/// Without the `pellets` feature, `[reaction]` is read only to be refused.
#[cfg(not(feature = "pellets"))]
pub type ReactionConfig = toml::Value;
use serde::{Deserialize, Serialize};
use sph_fluid::DensityDiffusion;
use sph_fluid::WallCondition;
pub use sph_fluid::heat::{
    BlockHeatKeys, HeatConfig, InitialTemperatureKeys, MaterialHeatKeys, WallHeatKeys,
};
use sph_kernels::KernelKind;
use std::path::{Path, PathBuf};

/// A scene as written in the file (before dimension-specific building).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// `name`: the scene name, used for the default output folder `out/<name>`.
    pub name: String,
    /// `dimension`: 2 or 3.
    pub dimension: usize,
    /// `[domain]`: the computational box; the padded bounding box of the particles when absent.
    #[serde(default)]
    pub domain: Option<DomainSpec>,
    /// `[particles]`: lattice spacing and kernel.
    pub particles: ParticleSpec,
    /// `[physics]`: gravity, viscous term, walls, density diffusion, shifting.
    #[serde(default)]
    pub physics: PhysicsSpec,
    /// `[time]`: end time and step control.
    pub time: TimeSpec,
    /// `[output]`: what is written, and how often.
    #[serde(default)]
    pub output: OutputSpec,
    /// `[[material]]`: the materials, numbered in file order.
    #[serde(default, rename = "material")]
    pub materials: Vec<MaterialSpec>,
    /// `[[fluid_block]]`: boxes filled with fluid particles.
    #[serde(default, rename = "fluid_block")]
    pub fluid_blocks: Vec<FluidBlockSpec>,
    /// `[tank]`: a box of boundary walls around the fluid; none when absent.
    #[serde(default)]
    pub tank: Option<TankSpec>,
    /// `[[wall]]`: solid boxes of boundary particles.
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallSpec>,
    /// `[[probe]]`: the probes, one `diagnostics.csv` column each.
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeSpec>,
    /// `[heat]`: heat transfer (eq 7-8); off when absent.
    #[serde(default)]
    pub heat: Option<HeatConfig>,
    /// `[[pellet]]`: the pellets placed one by one.
    #[serde(default, rename = "pellet")]
    pub pellets: Vec<PelletSceneSpec>,
    /// `[[pellet_packing]]`: pellets placed at random, without overlap.
    #[serde(default, rename = "pellet_packing")]
    pub pellet_packings: Vec<PelletPackingSpec>,
    /// `[pellets]`: settings shared by all pellets (contact restitution).
    #[serde(default, rename = "pellets")]
    pub pellet_settings: Option<PelletConfig>,
    /// `[gas]`: the continuum gas model (eq 9-12); off when absent.
    #[serde(default)]
    pub gas: Option<GasConfig>,
    /// `[[gas_source]]`: boxes into which gas is injected.
    #[serde(default, rename = "gas_source")]
    pub gas_sources: Vec<GasSourceConfig>,
    /// `[dissolved_gas]`: gas dissolved in the bath; off when absent.
    #[serde(default)]
    pub dissolved_gas: Option<DissolvedGasConfig>,
    /// `[reaction]`: the pellets' surface reaction; off when absent.
    #[serde(default)]
    pub reaction: Option<ReactionConfig>,
    /// `[bubbles]`: discrete (DEM) bubbles; off when absent.
    #[serde(default)]
    pub bubbles: Option<BubbleConfig>,
    /// `[[bubble_source]]`: where bubbles are injected.
    #[serde(default, rename = "bubble_source")]
    pub bubble_sources: Vec<BubbleSourceConfig>,
}

/// `[domain]`: the computational box; a fluid particle that leaves it stops the run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Lower corner, m.
    pub lo: Vec<f64>,
    /// Upper corner, m.
    pub hi: Vec<f64>,
    /// Periodic flag per axis (empty: none periodic).
    #[serde(default)]
    pub periodic: Vec<bool>,
}

/// `[particles]`: the particle lattice and the kernel.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Lattice spacing dx, m.
    pub spacing: f64,
    /// Smoothing length over spacing, h/dx (default 1.3).
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    /// Smoothing kernel; its support is 2h. When absent, `kernel()` picks
    /// one for the smoothing ratio.
    #[serde(default)]
    pub kernel: Option<KernelKind>,
    /// Re-sort storage by cell every this many steps (0: never).
    #[serde(default = "default_resort")]
    pub resort_interval: u64,
    /// The most particles a scene may make (fluid, walls and pellets
    /// together), checked before anything is allocated (default 1e7: about
    /// 6 to 20 GB); raise it for a bigger machine.
    #[serde(default = "default_max_particles")]
    pub max_particles: f64,
}

/// At and above this h/dx the default kernel is Wendland C2: the cubic
/// spline pairs there (a still 2D bath at h = 2 dx starts to move after
/// ~0.5 s, case `pellet_neutral_2d`), while Wendland C2 does not pair at any
/// h (Dehnen and Aly 2012).
pub const PAIRING_SMOOTHING_RATIO: f64 = 1.5;

impl ParticleSpec {
    /// The scene's kernel, or the default: the cubic spline below
    /// `PAIRING_SMOOTHING_RATIO`, Wendland C2 at and above it.
    pub fn kernel(&self) -> KernelKind {
        self.kernel
            .unwrap_or(if self.smoothing_ratio >= PAIRING_SMOOTHING_RATIO {
                KernelKind::WendlandC2
            } else {
                KernelKind::CubicSpline
            })
    }
}

fn default_max_particles() -> f64 {
    sizes::DEFAULT_MAX_PARTICLES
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
            hydrostatic_split: None,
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

/// `[physics]`: body force and the choice of physical terms.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    /// Gravity, the body acceleration, m/s^2; zero when absent.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// Cleary's xi; when absent, calibrated on the lattice at this h/dx
    /// (`sph_fluid::viscosity::lattice_viscous_factor`).
    #[serde(default)]
    pub viscous_factor: Option<f64>,
    /// Viscous term: Cleary's (default) or Morris et al.'s.
    #[serde(default)]
    pub viscous_operator: sph_fluid::ViscousOperator,
    /// How walls enter the viscous term: no-slip (default) or free-slip.
    #[serde(default)]
    pub wall_condition: WallCondition,
    /// Density-diffusion term of the continuity equation (default none).
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// Particle shifting (Lind et al. 2012); off when absent.
    #[serde(default)]
    pub shifting: Option<sph_fluid::ParticleShifting>,
    /// The hydrostatic split of the pressure term; absent: on, at 0.98,
    /// lowered where the bath may weigh less than its cold, gas-free column
    /// (gas, a hot bath: `assemble::particles::split_fraction`);
    /// `fraction = 0` turns it off.
    #[serde(default)]
    pub hydrostatic_split: Option<sph_fluid::HydrostaticSplit>,
    /// Solve the flow; false for conduction-only scenes (needs `time.dt_max`).
    #[serde(default = "yes")]
    pub flow: bool,
}

/// `[time]`: the end time and the adaptive step's limits.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Simulated end time, s.
    pub end: f64,
    /// Courant number on the sound speed (default 0.25).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Viscous diffusion number (default 0.0625).
    #[serde(default = "default_viscous_number")]
    pub viscous_number: f64,
    /// Force number (default 0.25).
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

/// `[output]`: what a run writes, and how often.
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

/// `[[material]]`: one material of the scene, with its Tait equation of state.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Unique name, referred to by blocks, tank, walls and pellets.
    pub name: String,
    /// Reference density rho0, kg/m^3.
    pub density: f64,
    /// Dynamic viscosity mu, Pa s (default 0).
    #[serde(default)]
    pub viscosity: f64,
    /// Numerical sound speed c0, m/s.
    pub sound_speed: f64,
    /// Tait exponent gamma (default 7).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// The heat model's keys (conductivity, heat capacity, latent heat, ...).
    #[serde(flatten)]
    pub heat: MaterialHeatKeys,
    /// The dissolved-gas model's keys (diffusivity, solubility).
    #[serde(flatten)]
    pub solute: MaterialSoluteKeys,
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

/// `[[fluid_block]]`: a box filled with fluid particles on the lattice.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidBlockSpec {
    /// Name of the block's `[[material]]`.
    pub material: String,
    /// Lower corner, m.
    pub lo: Vec<f64>,
    /// Upper corner, m.
    pub hi: Vec<f64>,
    /// Initial velocity, m/s (zero when absent).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Start from hydrostatic density below the block's top (with gravity).
    #[serde(default = "yes")]
    pub hydrostatic: bool,
    /// The heat model's key: the initial temperature.
    #[serde(flatten)]
    pub heat: BlockHeatKeys,
    /// The gas model's key: the initial gas fraction.
    #[serde(flatten)]
    pub gas: BlockGasKeys,
}

/// `[tank]`: a box of boundary-particle walls at rest around the fluid region.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Inner faces of the walls, lower side, m.
    pub lo: Vec<f64>,
    /// Inner faces of the walls, upper side, m.
    pub hi: Vec<f64>,
    /// Wall thickness in particles; `TankSpec::layers_or_default` when absent.
    #[serde(default)]
    pub layers: Option<usize>,
    /// Leave the top face open (only with gravity: the `hi` face on gravity's main axis).
    #[serde(default = "yes")]
    pub open_top: bool,
    /// The walls' solid `[[material]]` (its heat properties with [heat]);
    /// for the flow the walls carry the bath's mass and take their pressure
    /// from the fluid. The first material when absent.
    #[serde(default)]
    pub material: Option<String>,
    /// The heat model's keys (temperature, conducting).
    #[serde(flatten)]
    pub heat: WallHeatKeys,
}

impl TankSpec {
    /// The wall thickness in particles: the scene's `layers`, or else every
    /// layer k that a fluid particle a quarter spacing or more from the
    /// wall's face reaches with its kernel support 2h: its nearest distance
    /// (k - 1/4) dx < 2h, so ceil(2h/dx + 1/4) - 1 layers (2 at h = 1.3 dx,
    /// 4 at 2 dx). The fluid keeps about dx/2 from the face; a deeper layer
    /// would be reached only by fluid pressed closer. Measured on the 2D
    /// dam break at h = 1.3 dx, a third layer changed the front by under
    /// 1e-12 m and cost 10 % more particles (docs/performance.md). At
    /// h = 2 dx the fourth layer is at the support's edge for fluid at dx/2,
    /// so fluid slightly closer reaches it, and it stays.
    pub fn layers_or_default(&self, smoothing_ratio: f64) -> usize {
        self.layers
            .unwrap_or_else(|| ((2.0 * smoothing_ratio + 0.25).ceil() as usize).max(2) - 1)
    }
}

/// `[[wall]]`: a solid box of boundary particles moving rigidly at a constant velocity.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Lower corner of the solid box filled with boundary particles, m.
    pub lo: Vec<f64>,
    /// Upper corner of the solid box, m.
    pub hi: Vec<f64>,
    /// Prescribed constant velocity, m/s (moving walls, e.g. Couette).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// The wall's solid `[[material]]` (its heat properties with [heat]);
    /// for the flow it carries the bath's mass. The first material when absent.
    #[serde(default)]
    pub material: Option<String>,
    /// This wall's tangential condition: `physics.wall_condition` when
    /// absent. `"free_slip"` in a no-slip scene makes it a flat stress-free
    /// boundary (a symmetry plane, a lid that stands for a free surface).
    #[serde(default)]
    pub wall_condition: Option<WallCondition>,
    /// The heat model's keys (temperature, conducting, heat_flux).
    #[serde(flatten)]
    pub heat: WallHeatKeys,
}

/// `[[probe]]`: one measured quantity, a column of `diagnostics.csv`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column name in diagnostics.csv.
    pub name: String,
    /// What the probe measures.
    pub quantity: ProbeQuantity,
    /// Where point quantities are interpolated, m.
    #[serde(default)]
    pub position: Option<Vec<f64>>,
    /// Axis of `front` and velocity component probes (0 = x).
    #[serde(default)]
    pub axis: Option<usize>,
}

/// A probe's `quantity`.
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
    /// The scene file cannot be read.
    #[error("cannot read scene {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not TOML, or has an unknown, missing or mistyped key.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, naming the key, its line and column.
        message: String,
    },
    /// A value makes no physical sense, or keys contradict each other.
    #[error("{path}:{line}: `{key}`: {reason}", line = line.map(|l| l.to_string()).unwrap_or_else(|| "?".into()))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted key path, with 0-based indices for array tables (`material[0].density`).
        key: String,
        /// 1-based line of the key in the file, if found.
        line: Option<usize>,
        /// What is wrong with the value.
        reason: String,
    },
}

/// A parsed scene with its source text (kept for error lines, run.json and checkpoints).
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The parsed, validated scene.
    pub scene: Scene,
    /// The scene file's text.
    pub source: String,
    /// The scene file's path; pellet mesh files are relative to its folder.
    pub path: PathBuf,
}

impl LoadedScene {
    /// Reads, parses and validates the scene file at `path`.
    pub fn from_file(path: &Path) -> Result<Self, SceneError> {
        Self::from_file_limited(path, None)
    }

    /// `from_file`, with `max_particles` (when given) in place of the
    /// scene's `particles.max_particles`: the CLI's `--max-particles`, which
    /// keeps a batch of runs within a memory budget.
    pub fn from_file_limited(path: &Path, max_particles: Option<f64>) -> Result<Self, SceneError> {
        let source = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&source, path, max_particles)
    }

    /// Parses and validates `source`; `path` is only used in messages.
    pub fn from_str(source: &str, path: &Path) -> Result<Self, SceneError> {
        Self::parse(source, path, None)
    }

    fn parse(source: &str, path: &Path, max_particles: Option<f64>) -> Result<Self, SceneError> {
        let mut scene: Scene = toml::from_str(source).map_err(|e| {
            lines::unknown_key_in_table(source, &e, path).unwrap_or_else(|| SceneError::Parse {
                path: path.to_owned(),
                message: e.to_string().trim_end().to_owned(),
            })
        })?;
        if let Some(n) = max_particles {
            scene.particles.max_particles = n;
        }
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

/// A small valid 2D scene (a water block in a tank) for tests to build on.
#[cfg(test)]
pub(crate) const MINIMAL_SCENE: &str = r#"
name = "t"
dimension = 2

[particles]
spacing = 0.01

[time]
end = 0.1

[[material]]
name = "water"
density = 1000.0
sound_speed = 20.0

[[fluid_block]]
material = "water"
lo = [0.0, 0.0]
hi = [0.1, 0.1]

[tank]
lo = [0.0, 0.0]
hi = [0.3, 0.2]
"#;
