//! Scene files: a case described in TOML and run by the `sph` command
//! (`sph run scene.toml`), the same case the Rust API builds.
//!
//! The format is documented with complete examples in
//! `docs/scene-file.md`; the shipped scenes are under `scenes/`. Parsing
//! goes through `serde` and `toml`: unknown keys, wrong types and missing
//! values are refused with the file, line and column, and a misspelt key
//! gets the nearest valid one as a suggestion. Physical checks (the errors
//! the builders give) are reported with the key path of the value, such as
//! `material[1].rheology.yield_stress`.
//!
//! From a parsed file to a run, one file per part: `case` (the file with
//! its parameters evaluated, and the readers of its values), `scene`
//! (`[scene]`), `materials` (`[[material]]`), `items` (`[[geometry]]`, one
//! file per kind of item), `config` (`[solver]`), `outputs` (`[output]`),
//! `references` and `isolation` (`[reference]`), `dispatch` (the kernel,
//! rheology and dimension of a file), and the commands `run` (`sph run`),
//! `check` (`sph check`) and `comparison` (`sph compare`). Each calls
//! the same builders the Rust API does, in the file's order, so a file and
//! the program it describes give the same bits.

mod case;
mod check;
mod comparison;
mod config;
mod dispatch;
mod expr;
mod isolation;
mod items;
mod materials;
mod outputs;
mod references;
mod run;
mod scene;

pub use case::Case;
pub use check::{check, CheckReport};
pub use comparison::{compare, compare_from, CompareReport};
pub use dispatch::NewKernel;
pub use expr::{Num, Params};
pub use run::{run, RunOptions, RunReport};

use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// A scene file could not be read, parsed or built.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFileError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong and where (line and column, or key path).
    pub message: String,
}

impl fmt::Display for SceneFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.message)
    }
}

impl std::error::Error for SceneFileError {}

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[scene]`: name, dimension, spacing, domain, gravity.
    pub scene: SceneSection,
    /// `[parameters]`: named numbers the other values may use.
    #[serde(default)]
    pub parameters: BTreeMap<String, Num>,
    /// `[[material]]`, in phase order.
    pub material: Vec<MaterialSpec>,
    /// `[[geometry]]`, in creation order (which fixes particle ids).
    pub geometry: Vec<GeometrySpec>,
    /// `[solver]`: numerics.
    #[serde(default)]
    pub solver: SolverSpec,
    /// `[run]`: end time and threads.
    pub run: RunSpec,
    /// `[output]`: what is written.
    #[serde(default)]
    pub output: OutputSpec,
    /// `[reference]`: what the run is compared with at its end.
    #[serde(default)]
    pub reference: Option<ReferenceSpec>,
}

/// `[scene]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSection {
    /// Name (file names, titles).
    pub name: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Particle spacing Δx (m).
    pub spacing: Num,
    /// Domain corners (m).
    pub domain: BoxSpec,
    /// Gravity (m/s²; default −9.81 along the last axis).
    #[serde(default)]
    pub gravity: Option<Vec<Num>>,
    /// Periodic along x (the same as `"x"` in `periodic`).
    #[serde(default)]
    pub periodic_x: bool,

    // --- Room above open tanks ---
    /// The room above a scene with a tank, over the height of its
    /// particles (0.5; 0: none; `SceneBuilder::room_above`).
    #[serde(default)]
    pub room_above: Option<Num>,
    /// The periodic axes, by name: `["x"]`, `["x", "y"]`, … (none by
    /// default).
    #[serde(default)]
    pub periodic: Vec<String>,
    /// Particle masses: `"tiled"` (default, `m = ρ Δx^D` with the
    /// hydrostatic initial density, so the volumes tile the lattice) or
    /// `"rest"` (`m = ρ0 Δx^D`, as DualSPHysics sets them).
    #[serde(default)]
    pub particle_mass: ParticleMassSpec,
}

/// `scene.particle_mass`: how masses follow the initial density
/// ([`crate::core::ParticleMass`]).
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ParticleMassSpec {
    /// `m = ρ Δx^D`.
    #[default]
    Tiled,
    /// `m = ρ0 Δx^D`.
    Rest,
}

/// Two corners `min`, `max` (m).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower corner.
    pub min: Vec<Num>,
    /// Upper corner.
    pub max: Vec<Num>,
}

/// `[[material]]`: Tait EOS and a rheology.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name, used by the geometry's `material`.
    pub name: String,
    /// ρ0 (kg/m³).
    pub rest_density: Num,
    /// c0 (m/s).
    pub sound_speed: Num,
    /// γ (7).
    #[serde(default)]
    pub gamma: Option<Num>,
    /// Background pressure (Pa, 0).
    #[serde(default)]
    pub background_pressure: Option<Num>,
    /// Cohesion (Pa m⁶/kg², 0).
    #[serde(default)]
    pub cohesion: Option<Num>,
    /// Submerged unit weight γ' (N/m³) of a bed carrying the overburden χ.
    #[serde(default)]
    pub overburden_unit_weight: Option<Num>,
    /// The rheology.
    pub rheology: RheologySpec,
}

/// A rheology: `{ model = "newtonian", viscosity = 1e-3 }`,
/// `{ model = "bingham", viscosity, yield_stress, alpha = 1000 }` or
/// `{ model = "viscoplastic", viscosity, yield_stress = 0, flow_index = 1,
/// exponent, viscosity_cap, friction_angle = 0, criterion = "coulomb",
/// suspension_viscosity, solid_fraction, max_concentration = 0.3 }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RheologySpec {
    /// `newtonian`, `bingham` or `viscoplastic`.
    pub model: String,
    /// μ (Pa s; the consistency K of a viscoplastic material, Pa sⁿ).
    pub viscosity: Num,
    /// τ_y (Pa, Bingham; the cohesion c of a viscoplastic material).
    #[serde(default)]
    pub yield_stress: Option<Num>,
    /// α (Bingham, 1000).
    #[serde(default)]
    pub alpha: Option<Num>,
    /// Flow index n (viscoplastic, 1).
    #[serde(default)]
    pub flow_index: Option<Num>,
    /// Papanastasiou's exponent m (s, viscoplastic).
    #[serde(default)]
    pub exponent: Option<Num>,
    /// Largest effective viscosity μ_max (Pa s, viscoplastic).
    #[serde(default)]
    pub viscosity_cap: Option<Num>,
    /// Friction angle φ (degrees, viscoplastic, 0).
    #[serde(default)]
    pub friction_angle: Option<Num>,
    /// `coulomb` (default) or `drucker-prager-plane-strain` (viscoplastic).
    #[serde(default)]
    pub criterion: Option<String>,
    /// The ambient fluid's viscosity μ_f (Pa s) of Vand's suspension
    /// (viscoplastic; off when absent).
    #[serde(default)]
    pub suspension_viscosity: Option<Num>,
    /// Solid fraction 1 − n of the bed's particles (with the suspension).
    #[serde(default)]
    pub solid_fraction: Option<Num>,
    /// Grain concentration below which a particle is in suspension (0.3).
    #[serde(default)]
    pub max_concentration: Option<Num>,
}

/// `[[geometry]]`: one item of the scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// `fluid_box`, `wall_box`, `moving_box`, `tank`, `fluid_polygon` or
    /// `wall_polygon`.
    pub kind: String,
    /// Item name (errors, regions).
    pub name: String,
    /// Material name.
    pub material: String,
    /// Lower corner (m) of a box; for a tank, of its inner box.
    #[serde(default)]
    pub min: Option<Vec<Num>>,
    /// Upper corner (m) of a box.
    #[serde(default)]
    pub max: Option<Vec<Num>>,
    /// Vertices `[[x, y], …]` (m) of a polygon (2-D).
    #[serde(default)]
    pub vertices: Option<Vec<Vec<Num>>>,
    /// Wall layers of a tank.
    #[serde(default)]
    pub layers: Option<usize>,
    /// Motion of a moving box.
    #[serde(default)]
    pub motion: Option<MotionSpec>,
}

/// A prescribed motion (`items/motion.rs`): `kind` is `linear` (the
/// default), `sinusoidal`, `accelerated`, `rotation`, `table`, `piston`,
/// `flap` or `sequence`; each kind takes only its own keys. SI units,
/// angles in radians.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// The kind of motion (`linear` when absent).
    #[serde(default)]
    pub kind: Option<String>,
    /// Velocity (m/s) of a linear motion.
    #[serde(default)]
    pub velocity: Option<Vec<Num>>,
    /// Start time (s, 0).
    #[serde(default)]
    pub start: Option<Num>,
    /// End time (s; none: forever).
    #[serde(default)]
    pub end: Option<Num>,
    /// Amplitude vector (m) of a sinusoidal translation.
    #[serde(default)]
    pub amplitude: Option<Vec<Num>>,
    /// Frequency (Hz) of a sinusoidal translation or rotation.
    #[serde(default)]
    pub frequency: Option<Num>,
    /// Phase (rad) of a sinusoidal translation or rotation (0).
    #[serde(default)]
    pub phase: Option<Num>,
    /// Acceleration (m/s²) of an accelerated motion.
    #[serde(default)]
    pub acceleration: Option<Vec<Num>>,
    /// Ramp time (s) of an accelerated motion (0).
    #[serde(default)]
    pub ramp: Option<Num>,
    /// A point of the axis (m) of a rotation.
    #[serde(default)]
    pub centre: Option<Vec<Num>>,
    /// The axis of a rotation (3 values; `[0, 0, 1]` by default, the only
    /// sense in 2-D besides `[0, 0, -1]`).
    #[serde(default)]
    pub axis: Option<Vec<Num>>,
    /// Constant rate (rad/s) of a rotation.
    #[serde(default)]
    pub rate: Option<Num>,
    /// Angle amplitude (rad) of a sinusoidal rotation.
    #[serde(default)]
    pub angle_amplitude: Option<Num>,
    /// CSV file of a table (path relative to the scene file): a header
    /// row, then `t, x, y[, z]` (s, m).
    #[serde(default)]
    pub file: Option<String>,
    /// Wave height (m) of a wave maker.
    #[serde(default)]
    pub height: Option<Num>,
    /// Wave period (s) of a wave maker.
    #[serde(default)]
    pub period: Option<Num>,
    /// Still-water depth (m) at a wave maker.
    #[serde(default)]
    pub depth: Option<Num>,
    /// Order (1 or 2) of a piston's signal (1).
    #[serde(default)]
    pub order: Option<usize>,
    /// Ramp in wave periods of a wave maker (2).
    #[serde(default)]
    pub ramp_periods: Option<Num>,
    /// The hinge (m) of a flap, on the bed.
    #[serde(default)]
    pub hinge: Option<Vec<Num>>,
    /// The motions of a sequence, in turn.
    #[serde(default)]
    pub parts: Option<Vec<MotionSpec>>,
}

/// `[solver]`: the numerics (defaults those of `SolverConfig`).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `wendland` (default) or `cubic`.
    pub kernel: Option<String>,
    /// h/Δx (1.5).
    pub h_factor: Option<Num>,
    /// `symplectic` (default) or `verlet`.
    pub integrator: Option<String>,
    /// Verlet's Euler interval (40).
    pub euler_interval: Option<usize>,
    /// CFL number (0.2).
    pub cfl: Option<Num>,
    /// Artificial viscosity α (0.01).
    pub artificial_viscosity: Option<Num>,
    /// δ-SPH coefficient (off).
    pub density_diffusion: Option<Num>,
    /// XSPH ε (off).
    pub xsph: Option<Num>,
    /// `none` (default), `mls` or `shepard`.
    pub density_filter: Option<String>,
    /// Steps between filter applications (30).
    pub filter_interval: Option<usize>,
    /// `dbc` (default), `mdbc` or `mdbc-freeslip`.
    pub boundary: Option<String>,
    /// Fixed time step (s).
    pub fixed_dt: Option<Num>,
    /// Largest time step (s).
    pub max_dt: Option<Num>,
    /// Time-step floor (s).
    pub min_dt: Option<Num>,
    /// Steps between reorderings (20).
    pub reorder_interval: Option<usize>,
    /// Admissible density range `[lo, hi]` over ρ0.
    pub density_limits: Option<Vec<Num>>,
    /// Memory limit: a size (`"8GB"`), `"none"` or `"available"`.
    pub memory_limit: Option<String>,
    /// `explicit` (default) or `implicit` viscous step.
    pub viscous_step: Option<String>,
    /// Relative residual of the implicit viscous solve (1e-8).
    pub viscous_tolerance: Option<Num>,
    /// Iterations of the implicit viscous solve before it fails (500).
    pub viscous_max_iterations: Option<usize>,
    /// `morris` (default) or `full_stress` (implicit step only) form of the
    /// viscous term.
    pub viscous_form: Option<String>,
    /// `f64` (default) or `f32` arithmetic of the pair sweep.
    pub precision: Option<String>,
    /// Cell layers per band of the parallel pair passes (1 or 2; the
    /// dimension's default when absent).
    pub band_layers: Option<usize>,

    // --- Particles that leave the domain ---
    /// `remove` (default) or `stop`: what a fluid particle that leaves the
    /// domain does (`LeavePolicy`).
    pub leave_domain: Option<String>,
    /// The largest share of a phase's fluid mass `remove` may take out
    /// before the run stops (0.01).
    pub removed_mass_limit: Option<Num>,
    // ---- Particle shifting (issue 39, item 2) ----
    /// `none` (default) or `fickian` particle shifting.
    pub shifting: Option<String>,
    /// Shifting's `A` in `D = A h |u| Δt` (2).
    pub shifting_coefficient: Option<Num>,
    /// The largest shift of a step over Δx (0.1).
    pub shifting_max_shift: Option<Num>,
    /// λ below which a particle is at a free surface or interface (0.55).
    pub shifting_surface_threshold: Option<Num>,
    /// `local` (default) or `largest`: the speed in shifting's `D`.
    pub shifting_speed: Option<String>,
    // --- Impact pressures (issue 39, item 3) ---
    /// `standard` (default) or `riemann` pressure term of the momentum
    /// equation.
    pub pressure_term: Option<String>,
    /// The Riemann term's limiter coefficient η (3; `pressure_term =
    /// "riemann"` only).
    pub riemann_eta: Option<Num>,
    // --- δ-SPH's hydrostatic density (issue 39, item 1) ---
    /// `linear` (default) or `local`: the hydrostatic gradient δ-SPH
    /// removes (`DiffusionHydrostatic`).
    pub diffusion_hydrostatic: Option<String>,
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// `none` (default) or `bonet_lok`: the kernel-gradient-corrected
    /// pressure term.
    pub gradient_correction: Option<String>,
    /// λ at and below which the correction is the identity (0.55).
    pub gradient_correction_lambda_identity: Option<Num>,
    /// λ from which the whole correction applies (0.85).
    pub gradient_correction_lambda_full: Option<Num>,
    // --- The time step's flow-speed floor (issue 39, Verlet) ---
    /// k: the acoustic limit uses max(c0, k |v|max) (DualSPHysics: 10).
    pub time_step_speed_factor: Option<Num>,
    // --- Damping zone (issue 35) ---
    /// `damping = { axis = "x", start, end, rate }`: velocities relaxed
    /// towards zero from `start` to `end` (m) at up to `rate` (1/s).
    pub damping: Option<DampingSpec>,
}

/// `solver.damping`: a damping zone (`core::DampingZone`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// `x`, `y` or `z` (`x` when absent).
    #[serde(default)]
    pub axis: Option<String>,
    /// Where the relaxation begins (m).
    pub start: Num,
    /// Where it is full (m).
    pub end: Num,
    /// The full rate σ_max (1/s).
    pub rate: Num,
}

/// `[run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// End time (s).
    pub t_end: Num,
    /// Threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output folder (default `out/<scene name>`; `--out` overrides).
    pub folder: Option<String>,
    /// VTK frames over the run (50; 0: none).
    pub frames: Option<usize>,
    /// Gauge samples over the run (400; may be an expression such as
    /// `"ceil(t_end / 0.002)"`).
    pub gauge_samples: Option<Num>,
    /// Snapshot instants (s).
    pub snapshots: Option<Vec<Num>>,
    /// What snapshots are coloured by: `phase`, `horizontal-velocity`
    /// (default) or `speed`, or a list of them (one picture each).
    pub colour_by: Option<OneOrMany>,
    /// Snapshot window (m; default the domain).
    pub window: Option<BoxSpec>,
    /// Level probes at x (m).
    pub level_probes: Option<Vec<Num>>,
    /// Level probes at horizontal points `[x, y]` (m, 3-D).
    pub level_points: Option<Vec<Vec<Num>>>,
    /// Pressure probes (points, m).
    pub pressure_probes: Option<Vec<Vec<Num>>>,
    /// Pictures of a 3-D run: side views of a slab and plan views (default:
    /// the x–z plane over the window).
    pub views: Option<Vec<ViewSpec>>,
    /// Title on images (default the scene name).
    pub title: Option<String>,
    /// Write a checkpoint every this many simulated seconds (and at the
    /// end, on failure and on Ctrl-C).
    pub checkpoint_every: Option<Num>,
    /// Write an animated GIF of the run (`<out>/<name>.gif`), a frame every
    /// this many simulated seconds (at most 150 frames).
    pub gif_every: Option<Num>,
    /// The velocity scale U (m/s) of the snapshots' colour bars (u over
    /// ±U, |v| over [0, U]); default √(2 g H) over the window height.
    pub velocity_scale: Option<Num>,
}

/// A picture of a 3-D run: `{ kind = "side", x = [lo, hi], z = [lo, hi],
/// slab = [y_lo, y_hi] }` (x horizontal, z up, the particles with y in the
/// slab) or `{ kind = "plan", x = [lo, hi], y = [lo, hi] }` (from above,
/// the highest particle of each column on top).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// `side` or `plan`.
    pub kind: String,
    /// x range (m).
    pub x: Vec<Num>,
    /// y range (m, plan).
    #[serde(default)]
    pub y: Option<Vec<Num>>,
    /// z range (m, side).
    #[serde(default)]
    pub z: Option<Vec<Num>>,
    /// y range of the slab drawn (m, side).
    #[serde(default)]
    pub slab: Option<Vec<Num>>,
}

/// A string or a list of strings.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// One.
    One(String),
    /// Several.
    Many(Vec<String>),
}

impl OneOrMany {
    /// The strings, in order.
    pub fn items(&self) -> Vec<&str> {
        match self {
            OneOrMany::One(s) => vec![s.as_str()],
            OneOrMany::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

/// `[reference]`: what the run is compared with at its end.
///
/// - `kind = "martin-moyce"`, `column_width`: the surge front of a column
///   of width a and height 2a against Martin & Moyce (1952);
/// - `kind = "stoker-bore"`, `upstream_depth`, `downstream_depth`, `gate`,
///   `end`, `instants`: the bore of a dam break over a wet bed against
///   Stoker's solution at the instants (s), scanning from x = `end` to the
///   gate's downstream face x = `gate`;
/// - `kind = "spheric-test2"`: the level RMS errors of H1–H4 and the P1
///   and P3 impacts against the SPHERIC Test 2 measurements, with plots
///   (the file's first four level points and its P1–P8 sensors).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// `martin-moyce`, `stoker-bore`, `spheric-test2` or `phase-isolation`.
    pub kind: String,
    /// The column width a (m, Martin & Moyce).
    #[serde(default)]
    pub column_width: Option<Num>,
    /// h0 (m, Stoker).
    #[serde(default)]
    pub upstream_depth: Option<Num>,
    /// h1 (m, Stoker).
    #[serde(default)]
    pub downstream_depth: Option<Num>,
    /// x of the gate's downstream face (m, Stoker).
    #[serde(default)]
    pub gate: Option<Num>,
    /// x where the scan for the bore starts (m, Stoker).
    #[serde(default)]
    pub end: Option<Num>,
    /// Instants of the comparison (s, Stoker).
    #[serde(default)]
    pub instants: Option<Vec<Num>>,
}

/// Every key the format knows, for suggestions.
const KEYS: &[&str] = &[
    "scene",
    "parameters",
    "material",
    "geometry",
    "solver",
    "run",
    "output",
    "reference",
    "name",
    "dimension",
    "spacing",
    "domain",
    "gravity",
    "periodic_x",
    "periodic",
    "particle_mass",
    "min",
    "max",
    "rest_density",
    "sound_speed",
    "gamma",
    "background_pressure",
    "cohesion",
    "overburden_unit_weight",
    "rheology",
    "model",
    "viscosity",
    "yield_stress",
    "alpha",
    "kind",
    "layers",
    "motion",
    "velocity",
    "start",
    "end",
    "kernel",
    "h_factor",
    "integrator",
    "euler_interval",
    "cfl",
    "artificial_viscosity",
    "density_diffusion",
    "xsph",
    "density_filter",
    "filter_interval",
    "boundary",
    "fixed_dt",
    "max_dt",
    "min_dt",
    "reorder_interval",
    "density_limits",
    "memory_limit",
    "viscous_step",
    "suspension_viscosity",
    "solid_fraction",
    "max_concentration",
    "viscous_tolerance",
    "viscous_max_iterations",
    "viscous_form",
    "precision",
    "band_layers",
    "leave_domain",
    "removed_mass_limit",
    "room_above",
    "shifting",
    "shifting_coefficient",
    "shifting_max_shift",
    "shifting_surface_threshold",
    "shifting_speed",
    "pressure_term",
    "riemann_eta",
    "diffusion_hydrostatic",
    "gradient_correction",
    "gradient_correction_lambda_identity",
    "gradient_correction_lambda_full",
    "time_step_speed_factor",
    "damping",
    "amplitude",
    "frequency",
    "phase",
    "acceleration",
    "ramp",
    "centre",
    "axis",
    "rate",
    "angle_amplitude",
    "file",
    "height",
    "period",
    "depth",
    "order",
    "ramp_periods",
    "hinge",
    "parts",
    "t_end",
    "threads",
    "folder",
    "frames",
    "gauge_samples",
    "snapshots",
    "colour_by",
    "window",
    "level_probes",
    "pressure_probes",
    "title",
    "checkpoint_every",
    "gif_every",
    "velocity_scale",
    "column_width",
    "vertices",
    "level_points",
    "views",
    "x",
    "y",
    "z",
    "slab",
    "upstream_depth",
    "downstream_depth",
    "gate",
    "instants",
];

/// Adds "did you mean `…`?" to an unknown-field message.
fn suggest(message: &str) -> String {
    let Some(rest) = message.split("unknown field `").nth(1) else {
        return message.to_string();
    };
    let Some(bad) = rest.split('`').next() else {
        return message.to_string();
    };
    let best = KEYS
        .iter()
        .map(|k| (strsim::jaro_winkler(bad, k), k))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((score, k)) if score > 0.8 => format!("{message}\ndid you mean `{k}`?"),
        _ => message.to_string(),
    }
}

/// Sets `key.path = value` in a TOML table (`value` parsed as TOML, or
/// taken as a string when it is not valid TOML).
fn set_key(table: &mut toml::Table, path: &str, value: &str) -> Result<(), String> {
    let parsed: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys
        .pop()
        .filter(|k| !k.is_empty())
        .ok_or_else(|| format!("--set {path}: empty key"))?;
    let mut t = table;
    for k in keys {
        // `geometry.0.max` indexes an array of tables.
        let next = t
            .entry(k.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match next {
            toml::Value::Table(t) => t,
            _ => return Err(format!("--set {path}: `{k}` is not a table")),
        };
    }
    t.insert(last.to_string(), parsed);
    Ok(())
}

impl SceneFile {
    /// Reads and parses `path`, applying `sets` (`key.path=value`, as
    /// `sph run --set`) before the schema is checked.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, SceneFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneFileError {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::parse(&text, path, sets)
    }

    /// Parses `text` (read from `path`, for messages).
    pub fn parse(text: &str, path: &Path, sets: &[String]) -> Result<Self, SceneFileError> {
        Self::parse_effective(text, path, sets).map(|(f, _)| f)
    }

    /// As [`load`](Self::load), also returning the file's text with the
    /// `sets` applied (what a run folder keeps, for `sph resume`).
    pub fn load_effective(path: &Path, sets: &[String]) -> Result<(Self, String), SceneFileError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneFileError {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::parse_effective(&text, path, sets)
    }

    fn parse_effective(
        text: &str,
        path: &Path,
        sets: &[String],
    ) -> Result<(Self, String), SceneFileError> {
        let err = |message: String| SceneFileError {
            file: path.to_path_buf(),
            message,
        };
        // The file as written first, for line and column in the messages.
        let file: SceneFile = toml::from_str(text).map_err(|e| err(suggest(&e.to_string())))?;
        if sets.is_empty() {
            return Ok((file, text.to_string()));
        }
        let mut table: toml::Table = toml::from_str(text).map_err(|e| err(e.to_string()))?;
        for s in sets {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| err(format!("--set {s:?}: expected key.path=value")))?;
            set_key(&mut table, k.trim(), v.trim()).map_err(err)?;
        }
        let text = toml::to_string(&table).map_err(|e| err(e.to_string()))?;
        let file = toml::from_str(&text)
            .map_err(|e| err(format!("after --set: {}", suggest(&e.to_string()))))?;
        Ok((file, text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misspelt_keys_get_a_suggestion() {
        let m = suggest("unknown field `spacng`, expected one of `name`, `spacing`");
        assert!(m.ends_with("did you mean `spacing`?"), "{m}");
        let m = suggest("unknown field `zzzzzz`");
        assert!(!m.contains("did you mean"), "{m}");
    }

    #[test]
    fn set_keys_reach_nested_tables() {
        let mut t: toml::Table = toml::from_str("[run]\nt_end = 1.0\n").unwrap();
        set_key(&mut t, "run.t_end", "0.5").unwrap();
        set_key(&mut t, "parameters.dx", "a / 12").unwrap();
        assert_eq!(t["run"]["t_end"].as_float(), Some(0.5));
        assert_eq!(t["parameters"]["dx"].as_str(), Some("a / 12"));
        assert!(set_key(&mut t, "run.t_end.x", "1").is_err());
    }
}
