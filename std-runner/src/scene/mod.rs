//! Scene files (TOML): everything a run needs, parsed, validated and compiled into the
//! kernel's `Config` and particle list. A bad scene is an error naming the field, the
//! value, the allowed range and (where it can be found) the line.

use crate::cg::{CgError, CgSpec, Sampler, Site};
use crate::ranges::check;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::{
    BottomPlate, Config, ConfigError, ContactModel, Cylinder, Material, ParticleInit, Plane, Wall,
    WallShape,
};
use std::fmt;
use std::path::Path;

pub mod law;
pub mod motion;
pub mod outlet;
pub mod region;
pub mod sizes;
pub mod stl;
pub mod walls;

pub use motion::{LinearSpec, Moving, RotationSpec, VibrationSpec};
pub use outlet::{OutletRegion, OutletShape, OutletSpec};
pub use walls::{SceneWall, WallKind, WallSpec};

/// The scene fields that name files, as dotted paths (the fields [`Scene::resolve_files`]
/// resolves). A relative path in one is relative to the folder of the file that names it:
/// the scene file, or the sweep file for a value of its grid. A new file field (a mesh, a
/// table) is added here and in [`Scene::resolve_files`].
/// A path through an array of tables (`meshes.stl`) names the field in each element.
pub const FILE_FIELDS: [&str; 3] = ["particles.csv", "meshes.stl", "walls.stl"];

/// `path` resolved against the folder `dir` when it is relative; as written when absolute.
pub fn resolve_path(dir: &Path, path: &str) -> String {
    if Path::new(path).is_absolute() {
        path.to_string()
    } else {
        dir.join(path).to_string_lossy().into_owned()
    }
}

/// The embedded default scene: a small silo that runs in under two minutes.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.toml");
/// The seed paper's exact parameters (N = 30144).
pub const PAPER_SCENE: &str = include_str!("../../scenes/paper.toml");
/// A tiny silo for tests and smoke runs (a few hundred particles).
pub const TINY_SCENE: &str = include_str!("../../scenes/tiny.toml");

/// The presets by name.
pub fn preset(name: &str) -> Option<&'static str> {
    match name {
        "default" => Some(DEFAULT_SCENE),
        "paper" => Some(PAPER_SCENE),
        "tiny" => Some(TINY_SCENE),
        _ => None,
    }
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name used in outputs.
    pub name: String,
    /// Seed of every random choice (insertion positions, polydisperse radii).
    #[serde(default)]
    pub seed: u64,
    /// Time integration.
    pub time: TimeSpec,
    /// Gravitational acceleration (downwards, along −z), m/s².
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Materials; particles and walls refer to them by index.
    pub materials: Vec<MaterialSpec>,
    /// Contact law parameters.
    pub contact: ContactSpec,
    /// The silo.
    pub silo: SiloSpec,
    /// Rotation of the bottom.
    #[serde(default)]
    pub rotation: RotationSpec,
    /// Vibration of the bottom (none without the table).
    #[serde(default, skip_serializing_if = "VibrationSpec::is_off")]
    pub vibration: VibrationSpec,
    /// Extra static planes (`[[walls]]` entries of `shape = "plane"`, the shape implied).
    #[serde(default)]
    pub planes: Vec<WallSpec>,
    /// Cones or frustums about the silo axis: a hopper, or an obstacle above the orifice
    /// (`[[walls]]` entries of `shape = "cone"`, the shape implied).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cones: Vec<WallSpec>,
    /// Triangle meshes read from STL files, a hopper or an obstacle from CAD (`[[walls]]`
    /// entries of `shape = "mesh"`, the shape implied).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<WallSpec>,
    /// Walls of any shape, each naming its `shape`: in the kernel's wall list after the
    /// silo's own walls and those of `[[planes]]`, `[[cones]]` and `[[meshes]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<WallSpec>,
    /// The particles.
    pub particles: ParticleSpec,
    /// Fill and settle.
    pub fill: FillSpec,
    /// Discharge.
    pub discharge: DischargeSpec,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Coarse-grained fields sampled during the discharge (none without the table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg: Option<CgSpec>,
}

fn default_gravity() -> f64 {
    9.81
}

/// `[time]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Time step, s.
    pub dt: f64,
    /// Largest impact speed expected, m/s (sets the Hertz time; default √(2 g h) + 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact_velocity: Option<f64>,
    /// Verlet skin, m (default 0.4 × the smallest radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skin: Option<f64>,
}

/// `[[materials]]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Label.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Density, kg/m³.
    pub density: f64,
    /// Young's modulus E, Pa (for `model = "mixed"` and the Rayleigh time).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν.
    #[serde(default = "default_poisson")]
    pub poisson_ratio: f64,
}

fn default_poisson() -> f64 {
    0.25
}

/// `[contact]`: the paper's effective constants, or per-material mixing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum ContactSpec {
    /// One effective Y, G, e_n, μ for all pairs and walls.
    Effective {
        /// Effective Young's modulus Y, Pa.
        youngs_modulus: f64,
        /// Effective shear modulus G, Pa.
        shear_modulus: f64,
        /// e_n in (0, 1].
        restitution: f64,
        /// μ ≥ 0.
        friction: f64,
        /// The normal spring (Hertz's by default).
        #[serde(default, skip_serializing_if = "law::NormalSpec::is_hertz")]
        normal: law::NormalSpec,
        /// The tangential spring (the normal law's own by default).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tangential: Option<law::TangentialSpec>,
        /// Rolling resistance (none by default).
        #[serde(default, skip_serializing_if = "law::RollingSpec::is_none")]
        rolling: law::RollingSpec,
        /// Cohesion (none by default).
        #[serde(default, skip_serializing_if = "law::CohesionSpec::is_none")]
        cohesion: law::CohesionSpec,
    },
    /// LIGGGHTS-style mixing of the materials' (E, ν); e_n and μ as n×n tables.
    Mixed {
        /// e_n per material pair.
        restitution: Vec<Vec<f64>>,
        /// μ per material pair.
        friction: Vec<Vec<f64>>,
        /// The normal spring (Hertz's by default).
        #[serde(default, skip_serializing_if = "law::NormalSpec::is_hertz")]
        normal: law::NormalSpec,
        /// The tangential spring (the normal law's own by default).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tangential: Option<law::TangentialSpec>,
        /// Rolling resistance (none by default).
        #[serde(default, skip_serializing_if = "law::RollingSpec::is_none")]
        rolling: law::RollingSpec,
        /// Cohesion (none by default).
        #[serde(default, skip_serializing_if = "law::CohesionSpec::is_none")]
        cohesion: law::CohesionSpec,
    },
}

impl ContactSpec {
    /// The kernel's contact description from `contact.normal`, `contact.tangential`,
    /// `contact.rolling` and `contact.cohesion`, whichever the model; a slot's table is refused under `model =
    /// "effective"` (its one set of constants has no materials to index).
    pub fn law(&self) -> Result<silodem_core::ContactLaw, ConfigError> {
        if let ContactSpec::Effective { .. } = self {
            for (name, table) in self.slot_tables() {
                check(
                    table.is_none(),
                    &format!("contact.{name}"),
                    "a table",
                    "one value under contact.model = \"effective\" (tables per material pair need \"mixed\")",
                )?;
            }
        }
        match self {
            ContactSpec::Effective {
                normal,
                tangential,
                rolling,
                cohesion,
                ..
            }
            | ContactSpec::Mixed {
                normal,
                tangential,
                rolling,
                cohesion,
                ..
            } => law::contact_law(normal, tangential.as_ref(), rolling, cohesion),
        }
    }

    /// The slots' own tables (`contact.rolling.friction`, `contact.cohesion.energy_density`)
    /// where a table is given.
    fn slot_tables(&self) -> [(&'static str, Option<&Vec<Vec<f64>>>); 2] {
        let (rolling, cohesion) = match self {
            ContactSpec::Effective {
                rolling, cohesion, ..
            }
            | ContactSpec::Mixed {
                rolling, cohesion, ..
            } => (rolling, cohesion),
        };
        [
            (
                "rolling.friction",
                rolling.friction.as_ref().and_then(law::PairValue::table),
            ),
            (
                "cohesion.energy_density",
                cohesion
                    .energy_density
                    .as_ref()
                    .and_then(law::PairValue::table),
            ),
        ]
    }
}

/// `[silo]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiloSpec {
    /// Inner radius R_c, m (a cylinder's; absent for a bin).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub radius: f64,
    /// Height h, m (insertion goes up to here, higher if the particles need it).
    pub height: f64,
    /// Orifice diameter D, m.
    pub orifice_diameter: f64,
    /// Orifice centre offset from the axis, m (turns with the bottom).
    #[serde(default)]
    pub orifice_offset: [f64; 2],
    /// Material index of the walls.
    #[serde(default)]
    pub wall_material: u16,
    /// What the silo's cylinder and floor are: the analytic cylinder and bottom plate, or
    /// the scene's `[[meshes]]` (the plate is then only the plug of the orifice).
    #[serde(default, skip_serializing_if = "SiloWalls::is_analytic")]
    pub walls: SiloWalls,
    /// The silo's shape: a cylinder (the default) or a rectangular bin.
    #[serde(default, skip_serializing_if = "SiloShape::is_cylinder")]
    pub shape: SiloShape,
    /// A bin's width along x, m (its orifice is a slot `orifice_diameter` wide across x
    /// that runs the whole depth).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub width: f64,
    /// A bin's depth along y, m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub depth: f64,
    /// A bin that repeats along y (periodic boundaries across its depth, no walls there):
    /// a slice of a bin that is long in y.
    #[serde(default, skip_serializing_if = "is_false")]
    pub periodic_depth: bool,
}

/// `silo.shape`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SiloShape {
    /// A cylinder of radius R_c about z with a circular orifice in its bottom.
    #[default]
    Cylinder,
    /// A rectangular bin, width × depth, centred on z, with walls across x (and across y
    /// unless `periodic_depth`) and a slot along y in its bottom.
    Bin,
}

impl SiloShape {
    fn is_cylinder(&self) -> bool {
        *self == SiloShape::Cylinder
    }
}

impl SiloSpec {
    /// Half the silo's width across x, m: a cylinder's radius, half a bin's width (the
    /// lateral size that pictures, grids and plots span).
    pub fn half_width(&self) -> f64 {
        match self.shape {
            SiloShape::Cylinder => self.radius,
            SiloShape::Bin => 0.5 * self.width,
        }
    }

    /// A bin's bottom: the plate at z = 0 with its slot (centred at `orifice_offset[0]`
    /// across x, along y three depths long, so past both faces of a periodic box),
    /// plugged or not.
    pub fn bin_bottom(&self, plugged: bool) -> silodem_core::HolePlate {
        silodem_core::HolePlate {
            height: 0.0,
            holes: vec![silodem_core::Hole::Slot {
                centre: [self.orifice_offset[0], 0.0],
                length: 3.0 * self.depth,
                width: self.orifice_diameter,
                angle: 0.5 * std::f64::consts::PI,
            }],
            plugged,
        }
    }

    /// The area of the silo's cross-section that centres of spheres of radius `r` can
    /// reach, m².
    pub fn free_section(&self, r: f64) -> f64 {
        match self.shape {
            SiloShape::Cylinder => std::f64::consts::PI * (self.radius - r) * (self.radius - r),
            SiloShape::Bin => {
                let depth = if self.periodic_depth {
                    self.depth
                } else {
                    self.depth - 2.0 * r
                };
                (self.width - 2.0 * r) * depth
            }
        }
    }

    /// The periodic box of a bin with `periodic_depth` (none otherwise).
    pub fn periodic(&self) -> silodem_core::Periodic {
        silodem_core::Periodic {
            x: None,
            y: (self.shape == SiloShape::Bin && self.periodic_depth).then_some(
                silodem_core::Period {
                    low: -0.5 * self.depth,
                    length: self.depth,
                },
            ),
        }
    }

    /// The shifts along y of the images of a sphere that insertion must keep clear of: 0,
    /// and ±depth in a periodic bin.
    pub fn images_y(&self) -> Vec<f64> {
        if self.periodic().y.is_some() {
            vec![0.0, self.depth, -self.depth]
        } else {
            vec![0.0]
        }
    }

    /// A point for the centre of a sphere of radius `r`, drawn uniformly over the
    /// silo's cross-section from the counters k, k + 1, k + 2 of (seed, id) (clear of
    /// the walls by 0.1 % of r), at height `z(w)`.
    pub fn insertion_point(
        &self,
        seed: u64,
        id: u64,
        k: u64,
        r: f64,
        z: impl Fn(f64) -> f64,
    ) -> DVec3 {
        match self.shape {
            SiloShape::Cylinder => crate::rng::cylinder_point(seed, id, k, self.radius, r, z),
            SiloShape::Bin => {
                let half_y = if self.periodic_depth {
                    0.5 * self.depth
                } else {
                    0.5 * self.depth - r * 1.001
                };
                crate::rng::box_point(seed, id, k, [0.5 * self.width - r * 1.001, half_y], z)
            }
        }
    }
}

/// `silo.walls`: what makes the silo's cylinder and floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SiloWalls {
    /// The cylinder of radius R_c and the bottom plate with its orifice (analytic).
    #[default]
    Analytic,
    /// The scene's `[[meshes]]` (an STL of the cylinder and the floor round the orifice);
    /// the silo's plate is only the plug that closes the orifice during the fill, and
    /// `[silo]` still gives the fill region and the outlet.
    Meshes,
}

impl SiloWalls {
    fn is_analytic(&self) -> bool {
        *self == SiloWalls::Analytic
    }
}

pub(super) fn is_false(b: &bool) -> bool {
    !*b
}

/// `[particles]`: a fill recipe (count and size distribution) or an explicit list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Number of particles to insert (ignored when `list` or `csv` gives them).
    #[serde(default)]
    pub count: usize,
    /// Material index.
    #[serde(default)]
    pub material: u16,
    /// Diameter d for a monodisperse fill, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// Smallest diameter of a polydisperse fill (uniform in [min, max]), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter_min: Option<f64>,
    /// Largest diameter of a polydisperse fill, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter_max: Option<f64>,
    /// Sizes drawn from a distribution (discrete, log-normal or a sieve analysis;
    /// instead of `diameter` or `diameter_min` and `diameter_max`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distribution: Option<sizes::SizeDistribution>,
    /// Explicit particles (then no insertion).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub list: Vec<ParticleEntry>,
    /// Explicit particles from a CSV file with header
    /// `id,radius,x,y,z,vx,vy,vz,wx,wy,wz` (relative to the scene file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

/// One explicit particle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleEntry {
    /// Identity.
    pub id: u32,
    /// Radius, m.
    pub radius: f64,
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Material index (default: `particles.material`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<u16>,
}

/// `[fill]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FillSpec {
    /// Settled when the mean kinetic energy per particle is below this, J.
    pub settle_kinetic_energy: f64,
    /// Give up settling (and open anyway, reported) after this simulated time, s.
    pub max_time: f64,
    /// How often the kinetic energy is checked, s.
    #[serde(default = "default_check")]
    pub check_interval: f64,
    /// Open at exactly this simulated time instead of when settled, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub opening_time: Option<f64>,
    /// Insert the particles from this height up, m (above a hopper: 0 inserts from the
    /// bottom plate).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub insert_from: f64,
    /// Insert in this region (a narrower cylinder or a box between two heights) instead
    /// of over the silo's whole cross-section.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<region::FillRegion>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_check() -> f64 {
    0.01
}

/// `[discharge]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DischargeSpec {
    /// Simulated time after the opening, s.
    pub duration: f64,
    /// A particle is removed (counted) when its centre is this far below the bottom, m:
    /// the shorthand for one outlet below the bottom plate (`outlets`; one or the other).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub removal_depth: Option<f64>,
    /// Where particles leave the run, each counted as an exit (`[[discharge.outlets]]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outlets: Vec<OutletSpec>,
    /// Put removed particles back at the top (steady state).
    #[serde(default)]
    pub recycle: bool,
    /// No particle out for this long is a clog, s.
    #[serde(default = "default_clog")]
    pub clog_time: f64,
    /// Stop at the first clog that lasts `clog_time`.
    #[serde(default = "default_true")]
    pub stop_at_clog: bool,
    /// Exclude this much time after the opening from Q (start-up transient), s.
    #[serde(default)]
    pub skip_initial: f64,
    /// Without recycling, stop measuring Q once fewer than this fraction remain.
    #[serde(default = "default_remaining")]
    pub min_remaining_fraction: f64,
    /// Run to the end, as the paper does: until the silo is empty (or drained to its
    /// dead zones) or permanently clogged — no particle out for `permanent_clog_time`
    /// with particles over the orifice. Shorter gaps (≥ `clog_time`) are clogs the flow
    /// came back from; `duration` is only a cap, `stop_at_clog` is not used.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub until_end: bool,
    /// With `until_end`: no particle out for this long is a permanent clog, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub permanent_clog_time: Option<f64>,
}

fn default_clog() -> f64 {
    1.0
}
fn default_true() -> bool {
    true
}
fn default_remaining() -> f64 {
    0.1
}

/// `[output]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// M(t) sampling interval, s.
    #[serde(default = "default_sample")]
    pub sample_interval: f64,
    /// Particle dumps every this much simulated time, s (0: none).
    #[serde(default)]
    pub dump_interval: f64,
    /// Dump formats: "csv" and/or "vtu".
    #[serde(default = "default_formats")]
    pub dump_formats: Vec<String>,
    /// Checkpoint every this much simulated time, s (0: only at the end).
    #[serde(default = "default_checkpoint")]
    pub checkpoint_interval: f64,
    /// Write PNG plots.
    #[serde(default = "default_true")]
    pub plots: bool,
    /// Compression of the arrays of the binary VTK dumps ("vtu"): "none" (the default)
    /// or "zlib".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtk_compression: Option<String>,
    /// Whether each dump also holds the contacts of its step (`contacts_NNNNNN.csv`
    /// with "csv", `contacts_NNNNNN.vtp` with "vtu", and the particles' contact count);
    /// default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dump_contacts: Option<bool>,
}

impl OutputSpec {
    /// The VTK dumps' compression.
    pub fn compression(&self) -> crate::vtk::Compression {
        match self.vtk_compression.as_deref() {
            Some("zlib") => crate::vtk::Compression::Zlib,
            _ => crate::vtk::Compression::None,
        }
    }
    /// Whether dumps hold contacts.
    pub fn contacts(&self) -> bool {
        self.dump_contacts.unwrap_or(true)
    }
}

fn default_sample() -> f64 {
    0.01
}
fn default_formats() -> Vec<String> {
    vec!["csv".into()]
}
fn default_checkpoint() -> f64 {
    0.5
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            sample_interval: default_sample(),
            dump_interval: 0.0,
            dump_formats: default_formats(),
            checkpoint_interval: default_checkpoint(),
            plots: true,
            vtk_compression: None,
            dump_contacts: None,
        }
    }
}

/// A scene error: the message, and the line of the scene file where known.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// What is wrong (field, value, allowed range).
    pub message: String,
    /// 1-based line in the scene file.
    pub line: Option<usize>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// An error without a line (found after the scene file was parsed and compiled).
    pub fn unlocated(message: impl fmt::Display) -> SceneError {
        SceneError {
            message: message.to_string(),
            line: None,
        }
    }
}

impl From<ConfigError> for SceneError {
    fn from(e: ConfigError) -> Self {
        SceneError::unlocated(e)
    }
}

impl From<CgError> for SceneError {
    fn from(e: CgError) -> Self {
        SceneError::unlocated(e)
    }
}

/// Line (1-based) of `key` inside the `occurrence`-th table named `table` ("" for the
/// top level; array tables `[[name]]` count their occurrences) of a TOML text.
pub fn locate(source: &str, table: &str, occurrence: usize, key: &str) -> Option<usize> {
    let mut current = String::new();
    let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut index = 0;
    for (k, raw) in source.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            current = line
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
            let n = seen.entry(current.clone()).or_insert(0);
            index = *n;
            *n += 1;
            continue;
        }
        if current == table && index == occurrence {
            if let Some(rest) = line.strip_prefix(key) {
                if rest.trim_start().starts_with('=') {
                    return Some(k + 1);
                }
            }
        }
    }
    None
}

/// Line of a field named as the scene names it ([`Scene::scene_field`]) —
/// `contact.friction`, `materials[1].density`, `walls[0].top_radius` (an entry of
/// `[[walls]]`; a field it lacks: the entry's header) — or `dt` (the scene's `[time]`).
pub fn locate_field(source: &str, field: &str) -> Option<usize> {
    let field = match field {
        "dt" | "impact_velocity" | "skin" => format!("time.{field}"),
        _ => field.to_string(),
    };
    let (table, key) = field.rsplit_once('.').unwrap_or(("", &field));
    let key = key.split('[').next().unwrap_or(key);
    // A key of a table inside an element of an array of tables (`meshes[1].rotation.axis`):
    // the inline table's line in that element (`rotation = { axis = … }`), else the line
    // in the table `[meshes.rotation]` under it.
    if let Some((outer, sub)) = table.split_once("].") {
        let (name, k) = outer.split_once('[').unwrap_or((outer, "0"));
        let k = k.parse().unwrap_or(0);
        return locate(source, name, k, sub)
            .or_else(|| locate(source, &format!("{name}.{sub}"), k, key));
    }
    // A mesh's triangle is in the file its `stl` names.
    let key = if key == "triangles" { "stl" } else { key };
    let (name, occurrence) = match table.split_once('[') {
        Some((n, rest)) => (n, rest.trim_end_matches(']').parse().unwrap_or(0)),
        None => (table, 0),
    };
    locate(source, name, occurrence, key)
        // A key of an inline table (`region = { radius = … }` in `[fill]`): its line.
        .or_else(|| {
            let (parent, sub) = table.rsplit_once('.')?;
            locate(source, parent, 0, sub)
        })
        .or_else(|| locate(source, "", 0, key))
        // A field a table lacks: its header (an element of an array of tables: the
        // element's).
        .or_else(|| (!name.is_empty()).then(|| header(source, name, occurrence))?)
}

/// Line of the header of the `occurrence`-th `[[name]]` table of a TOML text, or of its
/// `[name]` table.
fn header(source: &str, name: &str, occurrence: usize) -> Option<usize> {
    source
        .lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.split('#').next().unwrap_or_default().trim();
            t.starts_with('[') && t.trim_matches(|c| c == '[' || c == ']').trim() == name
        })
        .nth(occurrence)
        .map(|(k, _)| k + 1)
}

impl Scene {
    /// Parse a TOML text (syntax and types; ranges are checked by [`Scene::check_ranges`]).
    pub fn parse(text: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| SceneError {
            line: e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
            message: e.message().to_string(),
        })
    }

    /// Parse the text of a scene file that lies in the folder `dir`: as [`Scene::parse`],
    /// with every relative path of a file field ([`FILE_FIELDS`]) resolved against `dir`
    /// ([`Scene::resolve_files`]), whatever the current directory.
    pub fn parse_in(text: &str, dir: &Path) -> Result<Scene, SceneError> {
        let mut scene = Scene::parse(text)?;
        scene.resolve_files(dir);
        Ok(scene)
    }

    /// Read and parse a scene file, or a preset name, with its text: the loader of
    /// `silodem run` and `plan` and of the library's users. A relative path in the file
    /// (`particles.csv = "bed.csv"`) is relative to the scene file's folder.
    pub fn load(path_or_preset: &str) -> Result<(Scene, String), SceneError> {
        if let Some(text) = preset(path_or_preset) {
            return Ok((Scene::parse(text)?, text.to_string()));
        }
        let text = std::fs::read_to_string(path_or_preset).map_err(|e| {
            SceneError::unlocated(format!(
                "cannot read scene file {path_or_preset}: {e} (presets: default, paper, tiny)"
            ))
        })?;
        let dir = Path::new(path_or_preset).parent().unwrap_or(Path::new(""));
        Ok((Scene::parse_in(&text, dir)?, text))
    }

    /// Resolve every relative path of a file field ([`FILE_FIELDS`]) against `dir`, the
    /// folder of the file that names it (an absolute path stays as it is).
    pub fn resolve_files(&mut self, dir: &Path) {
        let meshes = self.meshes.iter_mut().chain(&mut self.walls);
        for path in [self.particles.csv.as_mut()]
            .into_iter()
            .chain(meshes.map(|m| m.stl.as_mut()))
            .flatten()
        {
            *path = resolve_path(dir, path);
        }
    }

    /// Serialise back to TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// The smallest and largest radius the scene can contain, m.
    pub fn radius_range(&self) -> Result<(f64, f64), ConfigError> {
        let p = &self.particles;
        if !p.list.is_empty() || p.csv.is_some() {
            let parts = self.explicit_particles()?;
            let lo = parts
                .iter()
                .map(|p| p.radius)
                .fold(f64::INFINITY, crate::maths::min);
            let hi = parts.iter().map(|p| p.radius).fold(0.0, crate::maths::max);
            return Ok((lo, hi));
        }
        if let Some(dist) = &p.distribution {
            for (field, given) in [
                ("particles.diameter", p.diameter),
                ("particles.diameter_min", p.diameter_min),
                ("particles.diameter_max", p.diameter_max),
            ] {
                check(
                    given.is_none(),
                    field,
                    given.unwrap_or_default(),
                    "absent with particles.distribution (it gives the sizes)",
                )?;
            }
            let (lo, hi) = dist.sizes()?.range();
            return Ok((0.5 * lo, 0.5 * hi));
        }
        match (p.diameter, p.diameter_min, p.diameter_max) {
            (Some(d), None, None) => {
                check(
                    d.is_finite() && d > 0.0,
                    "particles.diameter",
                    d,
                    "a finite diameter > 0 m",
                )?;
                Ok((0.5 * d, 0.5 * d))
            }
            (None, Some(a), Some(b)) => {
                check(
                    a.is_finite() && a > 0.0,
                    "particles.diameter_min",
                    a,
                    "a finite diameter > 0 m",
                )?;
                check(
                    b.is_finite() && b >= a,
                    "particles.diameter_max",
                    b,
                    "a finite diameter >= diameter_min",
                )?;
                Ok((0.5 * a, 0.5 * b))
            }
            _ => Err(ConfigError::new(
                "particles",
                "no size given",
                "either `diameter`, or both `diameter_min` and `diameter_max`, or a `list`/`csv`",
            )),
        }
    }

    /// Explicit particles from `list` and `csv`.
    pub fn explicit_particles(&self) -> Result<Vec<ParticleInit>, ConfigError> {
        let p = &self.particles;
        let mut out: Vec<ParticleInit> = p
            .list
            .iter()
            .map(|e| ParticleInit {
                id: e.id,
                material: e.material.unwrap_or(p.material),
                radius: e.radius,
                position: DVec3::from_array(e.position),
                velocity: DVec3::from_array(e.velocity),
                angular_velocity: DVec3::from_array(e.angular_velocity),
            })
            .collect();
        if let Some(path) = &p.csv {
            out.extend(read_particle_csv(path, p.material)?);
        }
        Ok(out)
    }

    /// Validate the scene's own fields (the kernel's Plan checks the physics).
    pub fn check_ranges(&self) -> Result<(), ConfigError> {
        self.check_silo()?;
        self.check_rotation()?;
        self.check_vibration()?;
        self.check_particles()?;
        self.check_fill()?;
        self.check_discharge()?;
        self.check_output()?;
        self.check_time()?;
        for wall in self.scene_walls() {
            wall.check()?;
        }
        if let Some(cg) = &self.cg {
            cg.check_ranges(self.silo.half_width())?;
            check(
                self.silo.shape == SiloShape::Cylinder
                    || cg.geometry == crate::cg::Geometry::Cartesian,
                "cg.geometry",
                "\"axisymmetric\"",
                "\"cartesian\" in a bin (no axis to average about)",
            )?;
        }
        Ok(())
    }

    /// The ranges of `[silo]`.
    fn check_silo(&self) -> Result<(), ConfigError> {
        let s = &self.silo;
        check(
            s.height.is_finite() && s.height > 0.0,
            "silo.height",
            s.height,
            "a finite height > 0 m",
        )?;
        if s.shape == SiloShape::Bin {
            return self.check_bin();
        }
        for (field, given) in [
            ("silo.width", s.width != 0.0),
            ("silo.depth", s.depth != 0.0),
            ("silo.periodic_depth", s.periodic_depth),
        ] {
            check(
                !given,
                field,
                "given for a cylinder",
                "only with silo.shape = \"bin\"",
            )?;
        }
        check(
            s.radius.is_finite() && s.radius > 0.0,
            "silo.radius",
            s.radius,
            "a finite radius > 0 m",
        )?;
        check(
            s.orifice_diameter.is_finite()
                && s.orifice_diameter > 0.0
                && s.orifice_diameter < 2.0 * s.radius,
            "silo.orifice_diameter",
            s.orifice_diameter,
            &format!("0 < D < 2 R_c = {} m", 2.0 * s.radius),
        )?;
        check(
            s.walls == SiloWalls::Analytic || !self.meshes.is_empty(),
            "silo.walls",
            "\"meshes\" with no [[meshes]]",
            "\"analytic\", or \"meshes\" with the silo's [[meshes]] in the scene",
        )?;
        Ok(())
    }

    /// The ranges of a bin's `[silo]`: width, depth, the slot inside the width, and what
    /// a bin does not have (a radius, walls of meshes, a turning bottom).
    fn check_bin(&self) -> Result<(), ConfigError> {
        let s = &self.silo;
        check(
            s.radius == 0.0,
            "silo.radius",
            s.radius,
            "absent for a bin (its size is silo.width × silo.depth)",
        )?;
        check(
            s.walls == SiloWalls::Analytic,
            "silo.walls",
            "\"meshes\"",
            "\"analytic\" for a bin",
        )?;
        for (field, x) in [("silo.width", s.width), ("silo.depth", s.depth)] {
            check(x.is_finite() && x > 0.0, field, x, "a finite length > 0 m")?;
        }
        check(
            s.orifice_diameter.is_finite()
                && s.orifice_diameter > 0.0
                && s.orifice_diameter < s.width,
            "silo.orifice_diameter",
            s.orifice_diameter,
            &format!("0 < D < silo.width = {} m (the slot's width)", s.width),
        )?;
        let [ox, oy] = s.orifice_offset;
        check(
            ox.is_finite() && ox.abs() + 0.5 * s.orifice_diameter <= 0.5 * s.width && oy == 0.0,
            "silo.orifice_offset",
            format!("[{ox}, {oy}]"),
            &format!(
                "[x, 0] with |x| + D/2 <= W/2 = {} m (the slot runs the whole depth)",
                0.5 * s.width
            ),
        )?;
        check(
            self.rotation.frequency == 0.0,
            "rotation.frequency",
            self.rotation.frequency,
            "0 for a bin (only a cylinder's bottom turns)",
        )?;
        Ok(())
    }

    /// The ranges of `[rotation]` (the bottom's, about the silo axis) and of each wall's
    /// own `rotation`.
    fn check_rotation(&self) -> Result<(), ConfigError> {
        let r = &self.rotation;
        r.check("rotation")?;
        for (field, given) in [("rotation.axis", r.axis), ("rotation.point", r.point)] {
            check(
                given.is_none(),
                field,
                format!("{:?}", given.unwrap_or_default()),
                "absent: the bottom turns about the silo axis (a wall's own rotation may name a line)",
            )?;
        }
        check(
            self.gravity.is_finite() && self.gravity >= 0.0,
            "gravity",
            self.gravity,
            "a finite acceleration >= 0 m/s² (pointing down)",
        )?;
        Ok(())
    }

    /// The ranges of `[vibration]`: a vibration's own, and a stroke that keeps the plate
    /// above the removal depth.
    fn check_vibration(&self) -> Result<(), ConfigError> {
        let v = &self.vibration;
        v.check("vibration")?;
        if v.is_off() {
            return Ok(());
        }
        // The plate must stay above the removal depth: a sphere resting on it at the
        // lowest point of the stroke would otherwise be taken for an exit.
        let d = glam::DVec3::from_array(v.direction);
        let down = v.amplitude * (d.z / d.length()).abs();
        let depth = self.removal_depth()?;
        let name = if self.discharge.outlets.is_empty() {
            "discharge.removal_depth"
        } else {
            "the highest outlet's depth"
        };
        check(
            down < depth,
            "vibration.amplitude",
            v.amplitude,
            &format!("a vertical stroke A |d_z| below {name} = {depth} m"),
        )?;
        Ok(())
    }

    /// The ranges of `[particles]`.
    fn check_particles(&self) -> Result<(), ConfigError> {
        let p = &self.particles;
        if p.list.is_empty() && p.csv.is_none() {
            check(
                p.count >= 1 && p.count <= 10_000_000,
                "particles.count",
                p.count,
                "1 to 10000000 particles",
            )?;
        }
        Ok(())
    }

    /// The ranges of `[fill]`.
    fn check_fill(&self) -> Result<(), ConfigError> {
        let f = &self.fill;
        check(
            f.settle_kinetic_energy.is_finite() && f.settle_kinetic_energy > 0.0,
            "fill.settle_kinetic_energy",
            f.settle_kinetic_energy,
            "a finite energy > 0 J",
        )?;
        check(
            f.max_time.is_finite() && f.max_time >= 0.0,
            "fill.max_time",
            f.max_time,
            "a finite time >= 0 s",
        )?;
        check(
            f.check_interval.is_finite() && f.check_interval > 0.0,
            "fill.check_interval",
            f.check_interval,
            "a finite time > 0 s",
        )?;
        if let Some(region) = &f.region {
            check(
                f.insert_from == 0.0,
                "fill.insert_from",
                f.insert_from,
                "absent with fill.region (its bottom and top give the heights)",
            )?;
            let (_, r_max) = self.radius_range()?;
            region.check(&self.silo, r_max)?;
        }
        check(
            f.insert_from.is_finite() && f.insert_from >= 0.0 && f.insert_from < self.silo.height,
            "fill.insert_from",
            f.insert_from,
            &format!("a height in [0, silo.height = {} m)", self.silo.height),
        )?;
        Ok(())
    }

    /// The ranges of `[discharge]`.
    fn check_discharge(&self) -> Result<(), ConfigError> {
        let d = &self.discharge;
        check(
            d.duration.is_finite() && d.duration >= 0.0,
            "discharge.duration",
            d.duration,
            "a finite time >= 0 s",
        )?;
        match (d.removal_depth, d.outlets.is_empty()) {
            (Some(depth), true) => check(
                depth.is_finite() && depth > 0.0,
                "discharge.removal_depth",
                depth,
                "a finite depth > 0 m",
            )?,
            (None, false) => {
                self.outlets()?;
            }
            (Some(depth), false) => check(
                false,
                "discharge.removal_depth",
                depth,
                "absent with [[discharge.outlets]] (one outlet below the bottom plate: \
                 shape = \"below\", height = -removal_depth)",
            )?,
            (None, true) => check(
                false,
                "discharge.removal_depth",
                "absent",
                "a finite depth > 0 m, or [[discharge.outlets]]",
            )?,
        }
        check(
            d.clog_time.is_finite() && d.clog_time > 0.0,
            "discharge.clog_time",
            d.clog_time,
            "a finite time > 0 s",
        )?;
        check(
            d.skip_initial.is_finite() && d.skip_initial >= 0.0,
            "discharge.skip_initial",
            d.skip_initial,
            "a finite time >= 0 s",
        )?;
        check(
            (0.0..1.0).contains(&d.min_remaining_fraction),
            "discharge.min_remaining_fraction",
            d.min_remaining_fraction,
            "0 <= fraction < 1",
        )?;
        let window = format!(
            "a finite time >= discharge.clog_time ({} s) and < discharge.duration ({} s, the cap)",
            d.clog_time, d.duration
        );
        match (d.until_end, d.permanent_clog_time) {
            (true, None) => {
                return Err(ConfigError::new(
                    "discharge.permanent_clog_time",
                    "missing",
                    format!("{window}, required with discharge.until_end = true"),
                ))
            }
            (false, Some(t)) => check(
                false,
                "discharge.permanent_clog_time",
                t,
                "only with discharge.until_end = true",
            )?,
            (true, Some(t)) => check(
                t.is_finite() && t >= d.clog_time && t < d.duration,
                "discharge.permanent_clog_time",
                t,
                &window,
            )?,
            (false, None) => {}
        }
        Ok(())
    }

    /// The ranges of `[output]`.
    fn check_output(&self) -> Result<(), ConfigError> {
        let o = &self.output;
        check(
            o.sample_interval.is_finite() && o.sample_interval > 0.0,
            "output.sample_interval",
            o.sample_interval,
            "a finite interval > 0 s",
        )?;
        check(
            o.dump_interval.is_finite() && o.dump_interval >= 0.0,
            "output.dump_interval",
            o.dump_interval,
            "a finite interval >= 0 s (0: no dumps)",
        )?;
        check(
            o.checkpoint_interval.is_finite() && o.checkpoint_interval >= 0.0,
            "output.checkpoint_interval",
            o.checkpoint_interval,
            "a finite interval >= 0 s (0: only at the end)",
        )?;
        for (k, fmt) in o.dump_formats.iter().enumerate() {
            check(
                fmt == "csv" || fmt == "vtu",
                &format!("output.dump_formats[{k}]"),
                format!("\"{fmt}\""),
                "\"csv\" or \"vtu\"",
            )?;
        }
        if let Some(c) = &o.vtk_compression {
            check(
                c == "none" || c == "zlib",
                "output.vtk_compression",
                format!("\"{c}\""),
                "\"none\" or \"zlib\"",
            )?;
        }
        Ok(())
    }

    /// The ranges of the optional `[time]` values.
    fn check_time(&self) -> Result<(), ConfigError> {
        if let Some(v) = self.time.impact_velocity {
            check(
                v.is_finite() && v > 0.0,
                "time.impact_velocity",
                v,
                "a finite speed > 0 m/s",
            )?;
        }
        if let Some(v) = self.time.skin {
            check(
                v.is_finite() && v > 0.0,
                "time.skin",
                v,
                "a finite length > 0 m",
            )?;
        }
        Ok(())
    }

    /// The kernel's setup for this scene (plug closed, rotation as during the fill).
    pub fn config(&self) -> Result<Config, ConfigError> {
        let materials: Vec<Material> = self
            .materials
            .iter()
            .map(|m| Material {
                density: m.density,
                youngs_modulus: m.youngs_modulus,
                poisson_ratio: m.poisson_ratio,
            })
            .collect();
        let n = materials.len();
        let contact = match &self.contact {
            ContactSpec::Effective {
                youngs_modulus,
                shear_modulus,
                restitution,
                friction,
                ..
            } => ContactModel::Effective {
                youngs_modulus: *youngs_modulus,
                shear_modulus: *shear_modulus,
                restitution: *restitution,
                friction: *friction,
            },
            ContactSpec::Mixed {
                restitution,
                friction,
                ..
            } => {
                // e_n and μ, and the slots' tables where given: each n×n (the plan checks
                // their entries and symmetry), flattened row by row (empty where absent).
                let [rolling, cohesion] = self.contact.slot_tables();
                let tables = [
                    ("restitution", Some(restitution)),
                    ("friction", Some(friction)),
                    rolling,
                    cohesion,
                ];
                for (name, t) in tables {
                    if let Some(t) = t {
                        check(
                            t.len() == n && t.iter().all(|row| row.len() == n),
                            &format!("contact.{name}"),
                            format!("a {}-row table", t.len()),
                            &format!("a {n}×{n} table (one row and column per material)"),
                        )?;
                    }
                }
                let flat = |t: Option<&Vec<Vec<f64>>>| {
                    t.map_or_else(Vec::new, |t| t.iter().flatten().copied().collect())
                };
                ContactModel::Mixed {
                    restitution: flat(Some(restitution)),
                    friction: flat(Some(friction)),
                    rolling_friction: flat(rolling.1),
                    cohesion: flat(cohesion.1),
                }
            }
        };
        let s = &self.silo;
        let analytic = s.walls == SiloWalls::Analytic;
        let bin = s.shape == SiloShape::Bin;
        let mut walls = Vec::new();
        let side = |point: [f64; 3], normal: [f64; 3]| Wall {
            shape: WallShape::Plane(Plane { point, normal }),
            rotation: None,
            translation: None,
            pose: None,
            removal: None,
            material: s.wall_material,
        };
        if bin {
            // The bin's sides: across x, and across y where the depth does not repeat.
            let (hx, hy) = (0.5 * s.width, 0.5 * s.depth);
            walls.push(side([-hx, 0.0, 0.0], [1.0, 0.0, 0.0]));
            walls.push(side([hx, 0.0, 0.0], [-1.0, 0.0, 0.0]));
            if !s.periodic_depth {
                walls.push(side([0.0, -hy, 0.0], [0.0, 1.0, 0.0]));
                walls.push(side([0.0, hy, 0.0], [0.0, -1.0, 0.0]));
            }
        } else if analytic {
            walls.push(Wall {
                shape: WallShape::Cylinder(Cylinder { radius: s.radius }),
                rotation: None,
                translation: None,
                pose: None,
                removal: None,
                material: s.wall_material,
            });
        }
        walls.extend([Wall {
            shape: if bin {
                WallShape::HolePlate(s.bin_bottom(true))
            } else {
                WallShape::Bottom(BottomPlate {
                    height: 0.0,
                    orifice_diameter: s.orifice_diameter,
                    orifice_offset: s.orifice_offset,
                    plugged: true,
                    plug_only: !analytic,
                })
            },
            rotation: None,
            translation: None,
            pose: None,
            removal: None,
            material: s.wall_material,
        }]);
        for wall in self.scene_walls() {
            walls.push(wall.wall()?);
        }
        // What turns during the fill turns from t = 0 (the rest from the opening:
        // `run::fill`).
        for (w, r) in self.wall_rotations() {
            if r.during_fill {
                walls[w].rotation = Some(r.schedule_from(0.0));
            }
        }
        for (w, v) in self.wall_translations() {
            if v.during_fill() {
                walls[w].translation = v.translation_from(0.0);
            }
        }
        let fill_height = self.fill_height()?;
        let impact = self
            .time
            .impact_velocity
            .unwrap_or_else(|| (2.0 * self.gravity * fill_height).sqrt() + 1.0);
        let law = self.contact.law()?;
        Ok(Config {
            dt: self.time.dt,
            gravity: DVec3::new(0.0, 0.0, -self.gravity),
            materials,
            contact,
            law,
            walls,
            origin: DVec3::ZERO,
            impact_velocity: impact,
            skin: self.time.skin.unwrap_or(0.0),
            track_orientation: false,
            periodic: s.periodic(),
        })
    }

    /// The scene as the fill sees it: this scene less what acts only from the opening
    /// on, set to fixed values — the orifice (the plug closes it: `BottomPlate::touch`
    /// and `near` do not read it while plugged; kept when `silo.walls = "meshes"`, where
    /// the plug is the orifice's disc), the rotation and the vibration unless
    /// they run during the fill, `[discharge]`, `[cg]`, the M(t) interval, the plots and the name. Everything
    /// else (seed, particles, silo, materials, contact, time, fill, planes, checkpoint
    /// and dump intervals, and any field added later) is kept, so two scenes with the
    /// same fill scene settle the same bed (`run::fill::fill_key`).
    pub fn fill_scene(&self) -> Scene {
        let mut s = self.clone();
        s.name = "fill".into();
        // A plate that is only its plug is the orifice's disc during the fill, so there the
        // orifice is the fill's geometry, kept.
        if s.silo.shape == SiloShape::Bin {
            // The plugged plate reads no hole.
            s.silo.orifice_diameter = 0.5 * s.silo.width;
            s.silo.orifice_offset = [0.0, 0.0];
        } else if s.silo.walls == SiloWalls::Analytic {
            s.silo.orifice_diameter = s.silo.radius;
            s.silo.orifice_offset = [0.0, 0.0];
        }
        if !s.rotation.during_fill {
            s.rotation = RotationSpec::default();
        }
        if !s.vibration.during_fill {
            s.vibration = VibrationSpec::default();
        }
        // Removals act from the opening on, and so do the walls' own motions unless they
        // run during the fill.
        for w in [&mut s.planes, &mut s.cones, &mut s.meshes, &mut s.walls] {
            w.iter_mut().for_each(WallSpec::for_fill);
        }
        s.discharge = DischargeSpec {
            duration: 0.0,
            removal_depth: Some(1.0),
            outlets: Vec::new(),
            recycle: false,
            clog_time: default_clog(),
            stop_at_clog: true,
            skip_initial: 0.0,
            min_remaining_fraction: default_remaining(),
            until_end: false,
            permanent_clog_time: None,
        };
        s.cg = None;
        s.output.sample_interval = default_sample();
        s.output.plots = false;
        s
    }

    /// Height the insertion region needs: the particles at a loose volume fraction of
    /// 0.3 over the silo's cross-section (at least `silo.height`), m.
    pub fn fill_height(&self) -> Result<f64, ConfigError> {
        let p = &self.particles;
        if let Some(region) = &self.fill.region {
            return Ok(crate::maths::max(region.top, self.silo.height));
        }
        if !p.list.is_empty() || p.csv.is_some() {
            return Ok(self.silo.height);
        }
        let (lo, hi) = self.radius_range()?;
        let mean_r3 = match &p.distribution {
            Some(d) => d.sizes()?.mean_cube() / 8.0,
            None => (lo + hi) * (lo * lo + hi * hi) / 4.0, // ⟨r³⟩ for r uniform in [lo, hi]
        };
        let volume = p.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * mean_r3;
        let area = self.silo.free_section(hi);
        let column = volume / (0.3 * area) + 2.0 * hi;
        // The insertion column starts at `fill.insert_from` (from the plate: as before).
        let top = if self.fill.insert_from == 0.0 {
            column
        } else {
            self.fill.insert_from + column
        };
        Ok(crate::maths::max(top, self.silo.height))
    }

    /// The coarse-graining sampler of `spec` for this scene (its defaults resolved
    /// from the particles, the silo and the discharge).
    pub fn cg_sampler(&self, spec: &CgSpec) -> Result<Sampler, CgError> {
        let site = Site {
            radius_range: self.radius_range()?,
            silo_radius: self.silo.half_width(),
            orifice_diameter: self.silo.orifice_diameter,
            silo_height: self.silo.height,
            particle_density: self
                .materials
                .get(self.particles.material as usize)
                .map(|m| m.density),
            skip_initial: self.discharge.skip_initial,
        };
        Sampler::new(spec, &site)
    }

    /// A short description of a coarse-grained average for plot titles.
    pub fn cg_label(&self, samples: u64, flowing_only: bool) -> String {
        let d = self.radius_range().map_or(f64::NAN, |(lo, hi)| lo + hi);
        crate::cg::label(
            self.rotation.frequency,
            self.silo.orifice_diameter / d,
            samples,
            flowing_only,
        )
    }

    /// The silo's walls at the head of the kernel's wall list: the cylinder and the
    /// bottom plate, or the plate alone (only its plug) when `silo.walls = "meshes"`.
    fn silo_walls(&self) -> usize {
        match (self.silo.shape, self.silo.walls) {
            (SiloShape::Bin, _) if self.silo.periodic_depth => 3,
            (SiloShape::Bin, _) => 5,
            (SiloShape::Cylinder, SiloWalls::Analytic) => 2,
            (SiloShape::Cylinder, SiloWalls::Meshes) => 1,
        }
    }

    /// Index of the bottom plate (the outlet: its orifice, its plug, its rotation and
    /// vibration) in the kernel's wall list: the last of the silo's walls
    /// (`tests::bottom_wall_is_the_bottom_plate` holds this and [`Scene::config`] together).
    pub fn bottom_wall(&self) -> usize {
        self.silo_walls() - 1
    }

    /// The scene's walls after the silo's own, in the kernel's wall list's order
    /// (`Scene::config`'s): `[[planes]]`, `[[cones]]`, `[[meshes]]`, then `[[walls]]`.
    pub fn scene_walls(&self) -> impl Iterator<Item = SceneWall<'_>> {
        let short = [
            (&self.planes, WallKind::Plane),
            (&self.cones, WallKind::Cone),
            (&self.meshes, WallKind::Mesh),
        ];
        short
            .into_iter()
            .flat_map(|(list, kind)| {
                list.iter().enumerate().map(move |(index, spec)| SceneWall {
                    table: kind.table(),
                    index,
                    kind: Some(kind),
                    spec,
                })
            })
            .chain(
                self.walls
                    .iter()
                    .enumerate()
                    .map(|(index, spec)| SceneWall {
                        table: "walls",
                        index,
                        kind: spec.shape,
                        spec,
                    }),
            )
    }

    /// The scene's walls of `kind`, in the kernel's wall list's order.
    pub fn walls_of(&self, kind: WallKind) -> impl Iterator<Item = SceneWall<'_>> {
        self.scene_walls().filter(move |w| w.kind == Some(kind))
    }

    /// The STL files of the mesh walls (`[[meshes]]`, then `[[walls]]` of `shape =
    /// "mesh"`), in the kernel's wall list's order: what a run folder copies.
    pub fn mesh_files(&self) -> impl Iterator<Item = &String> {
        self.walls_of(WallKind::Mesh)
            .filter_map(|w| w.spec.stl.as_ref())
    }

    /// [`Scene::mesh_files`], to change.
    pub fn mesh_files_mut(&mut self) -> impl Iterator<Item = &mut String> {
        let walls = self
            .walls
            .iter_mut()
            .filter(|w| w.shape == Some(WallKind::Mesh));
        self.meshes
            .iter_mut()
            .chain(walls)
            .filter_map(|w| w.stl.as_mut())
    }

    /// The scene's walls with their index in the kernel's wall list.
    fn indexed_walls(&self) -> impl Iterator<Item = (usize, SceneWall<'_>)> {
        (self.silo_walls()..).zip(self.scene_walls())
    }

    /// The walls that turn, with their rotation, in the kernel's wall list's order
    /// (`Scene::config`'s: the silo's walls, then [`Scene::scene_walls`]): the bottom
    /// and the cones and meshes `turning` with it (`[rotation]`), and each wall with a
    /// rotation of its own; none whose frequency is 0.
    pub fn wall_rotations(&self) -> Vec<(usize, &RotationSpec)> {
        let bottom = &self.rotation;
        std::iter::once((self.bottom_wall(), Some(bottom)))
            .chain(
                self.indexed_walls()
                    .map(|(w, wall)| (w, wall.rotation(bottom))),
            )
            .filter_map(|(w, r)| Some((w, r?)).filter(|(_, r)| r.turns()))
            .collect()
    }

    /// The walls that translate, with how, in the kernel's wall list's order: the
    /// bottom (`[vibration]`) and each wall with a vibration or a velocity of its own;
    /// none whose amplitude is 0.
    pub fn wall_translations(&self) -> Vec<(usize, Moving<'_>)> {
        std::iter::once((self.bottom_wall(), Some(Moving::Vibration(&self.vibration))))
            .chain(
                self.indexed_walls()
                    .map(|(w, wall)| (w, wall.spec.moving())),
            )
            .filter_map(|(w, v)| Some((w, v?)))
            .filter(|(_, v)| !matches!(v, Moving::Vibration(v) if v.is_off()))
            .collect()
    }

    /// The walls taken out after the opening: (index in the kernel's wall list, seconds
    /// after the opening), in wall order.
    pub fn removals(&self) -> Vec<(usize, f64)> {
        self.indexed_walls()
            .filter_map(|(w, wall)| Some((w, wall.spec.remove_after?)))
            .collect()
    }

    /// Where the discharge takes particles out: `[[discharge.outlets]]`, or one outlet
    /// below the bottom plate at `discharge.removal_depth`.
    pub fn outlets(&self) -> Result<Vec<OutletRegion>, ConfigError> {
        let d = &self.discharge;
        if d.outlets.is_empty() {
            let depth = d.removal_depth.ok_or_else(|| {
                ConfigError::new("discharge.removal_depth", "absent", "a finite depth > 0 m")
            })?;
            return Ok(vec![OutletRegion::Below(-depth)]);
        }
        (d.outlets.iter().enumerate())
            .map(|(k, o)| o.outlet(k, &self.silo))
            .collect()
    }

    /// How far below the bottom plate the first outlet begins, m: the depth particles
    /// fall to before any is taken out (`discharge.removal_depth` for the shorthand).
    pub fn removal_depth(&self) -> Result<f64, ConfigError> {
        let top = (self.outlets()?.iter().map(OutletRegion::top))
            .fold(f64::NEG_INFINITY, crate::maths::max);
        Ok(-top)
    }

    /// The scene's name for a field of the kernel's wall list, `walls[w].key`: the silo's
    /// walls are `silo.key`, then come the planes, the cones, the meshes and the
    /// `[[walls]]` entries in their order (`Scene::scene_walls`, `Scene::config`), each
    /// named in its table (`cones[1].top_radius`, `walls[0].stl`); any other field is
    /// itself.
    pub fn scene_field(&self, field: &str) -> String {
        // The kernel's periodic box is a bin's depth.
        if field == "periodic.y" || field.starts_with("periodic.y.") {
            return "silo.depth".to_string();
        }
        let Some((w, key)) = field
            .strip_prefix("walls[")
            .and_then(|rest| rest.split_once("]."))
            .and_then(|(w, key)| Some((w.parse::<usize>().ok()?, key)))
        else {
            return field.to_string();
        };
        let bottom = self.bottom_wall();
        // A wall's translation is its vibration (the bottom's: the scene's `[vibration]`).
        let vibration = key
            .strip_prefix("translation.")
            .map(|k| format!("vibration.{k}"));
        if w == bottom && vibration.is_some() {
            return vibration.unwrap_or_default();
        }
        if w < self.silo_walls() {
            return format!("silo.{}", vibration.as_deref().unwrap_or(key));
        }
        match self.scene_walls().nth(w - self.silo_walls()) {
            Some(wall) => {
                let key = match &vibration {
                    Some(v) if wall.spec.vibration.is_some() => v.as_str(),
                    _ => key,
                };
                wall.field(key)
            }
            None => field.to_string(),
        }
    }

    /// Full validation with the line of the offending field.
    pub fn compile_checked(&self, source: &str) -> Result<Config, SceneError> {
        // These errors name the scene's own fields (`walls[0]` is the first `[[walls]]`
        // entry, not the kernel's wall 0: the kernel's names are mapped by `plan_scene`).
        let located = |e: ConfigError| SceneError {
            line: locate_field(source, &e.field),
            message: e.to_string(),
        };
        self.check_ranges().map_err(located)?;
        self.radius_range().map_err(located)?;
        self.config().map_err(located)
    }
}

/// Read `id,radius,x,y,z,vx,vy,vz,wx,wy,wz` rows (header required).
pub fn read_particle_csv(path: &str, material: u16) -> Result<Vec<ParticleInit>, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new("particles.csv", path, format!("a readable file ({e})")))?;
    let mut lines = text.lines().enumerate();
    let header = lines
        .next()
        .map(|(_, l)| l.trim().to_string())
        .unwrap_or_default();
    let expected = "id,radius,x,y,z,vx,vy,vz,wx,wy,wz";
    if header.replace(' ', "") != expected {
        return Err(ConfigError::new(
            format!("particles.csv ({path}) header"),
            header,
            format!("exactly `{expected}`"),
        ));
    }
    let mut out = Vec::new();
    for (k, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != 11 {
            return Err(ConfigError::new(
                format!("particles.csv ({path}) line {}", k + 1),
                format!("{} columns", cols.len()),
                "11 columns",
            ));
        }
        let num = |i: usize| -> Result<f64, ConfigError> {
            cols[i].parse::<f64>().map_err(|_| {
                ConfigError::new(
                    format!("particles.csv ({path}) line {} column {}", k + 1, i + 1),
                    cols[i],
                    "a number",
                )
            })
        };
        let id = cols[0].parse::<u32>().map_err(|_| {
            ConfigError::new(
                format!("particles.csv ({path}) line {} id", k + 1),
                cols[0],
                "an integer id",
            )
        })?;
        out.push(ParticleInit {
            id,
            material,
            radius: num(1)?,
            position: DVec3::new(num(2)?, num(3)?, num(4)?),
            velocity: DVec3::new(num(5)?, num(6)?, num(7)?),
            angular_velocity: DVec3::new(num(8)?, num(9)?, num(10)?),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bottom_wall_is_the_bottom_plate() {
        let mut scene = Scene::parse(TINY_SCENE).unwrap();
        let config = scene.config().unwrap();
        assert!(matches!(
            config.walls[scene.bottom_wall()].shape,
            WallShape::Bottom(b) if !b.plug_only
        ));
        assert!(matches!(config.walls[0].shape, WallShape::Cylinder(_)));
        // The silo as meshes: the plate alone, first, only its plug.
        scene.silo.walls = SiloWalls::Meshes;
        let config = scene.config().unwrap();
        assert_eq!(scene.bottom_wall(), 0);
        assert_eq!(config.walls.len(), 1);
        assert!(matches!(
            config.walls[0].shape,
            WallShape::Bottom(b) if b.plug_only
        ));
    }
}
