//! Errors raised while building a scene and while running the solver.

use crate::memory::{MemoryEstimate, SizeLimit};

/// A scene could not be built: each variant names the offending item and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A scalar parameter is out of range.
    #[error("{name} must be {requirement}, got {value}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What it must satisfy.
        requirement: &'static str,
        /// Rejected value.
        value: f64,
    },
    /// A box has a lower corner not strictly below its upper corner on some axis.
    #[error("{item}: lower corner {lo:?} must be below upper corner {hi:?} on every axis")]
    EmptyBox {
        /// Which box.
        item: String,
        /// Lower corner (m).
        lo: Vec<f64>,
        /// Upper corner (m).
        hi: Vec<f64>,
    },
    /// A particle would lie outside the simulation domain.
    #[error(
        "{item}: particle at {position:?} lies outside the domain {domain_min:?}..{domain_max:?}"
    )]
    OutsideDomain {
        /// Which item generated it.
        item: String,
        /// Particle position (m).
        position: Vec<f64>,
        /// Domain lower corner (m).
        domain_min: Vec<f64>,
        /// Domain upper corner (m).
        domain_max: Vec<f64>,
    },
    /// Two filled regions overlap.
    #[error("{item} overlaps {other}")]
    Overlap {
        /// The new item.
        item: String,
        /// The item it overlaps.
        other: String,
    },
    /// A phase index refers to no material.
    #[error("{item}: phase {phase} has no material (the scene has {materials} materials)")]
    UnknownPhase {
        /// Which item.
        item: String,
        /// The phase index.
        phase: usize,
        /// How many materials exist.
        materials: usize,
    },
    /// Too many materials for the phase index type.
    #[error("at most {max} materials are supported")]
    TooManyMaterials {
        /// Upper limit.
        max: usize,
    },
    /// The scene has no fluid particle.
    #[error("the scene has no fluid particles")]
    NoFluid,
    /// The hydrostatic initialisation could not invert the equation of state.
    #[error("hydrostatic initialisation of particle at {position:?}: {source}")]
    Hydrostatic {
        /// Particle position (m).
        position: Vec<f64>,
        /// The EOS failure.
        source: sph_eos::EosError,
    },
    /// The scene would be larger than its 32-bit indices or its memory
    /// limit allow: refused before the particles are allocated.
    #[error("{item}: the scene would hold {estimate}, {limit}; a particle spacing of {fitting_spacing:.3e} m or more would fit")]
    TooLarge {
        /// The item whose particles (or the domain whose grid) pass the limit.
        item: String,
        /// What the scene would need with that item.
        estimate: Box<MemoryEstimate>,
        /// The limit passed.
        limit: SizeLimit,
        /// The spacing (m) at which the same geometry fits.
        fitting_spacing: f64,
    },
    /// A polygon is not a simple polygon of the scene's plane.
    #[error("{item}: not a valid polygon: {reason}")]
    InvalidPolygon {
        /// Which item.
        item: String,
        /// Why.
        reason: String,
    },
    /// A periodic axis is too short for the neighbour grid.
    #[error("periodic length along {axis} {length} m must be at least 3 support radii ({min} m)")]
    PeriodicTooShort {
        /// The periodic axis (`'x'`, `'y'` or `'z'`).
        axis: char,
        /// Domain length along that axis (m).
        length: f64,
        /// Minimum length (m).
        min: f64,
    },
    /// A wall comes close to the faces of a periodic axis without going on
    /// across them (a tank's side, a wall box or polygon that ends near the
    /// face): its particles would act through the face on the fluid at the
    /// other side.
    #[error("{item}: a wall {distance} m from the periodic faces along {axis} (less than {min} m) must either span the whole period along {axis} or keep that far from them")]
    WallAcrossPeriodic {
        /// The wall item.
        item: String,
        /// The periodic axis (`'x'`, `'y'` or `'z'`).
        axis: char,
        /// Distance (m) from its nearest particle to a periodic face.
        distance: f64,
        /// The least distance accepted (m).
        min: f64,
    },
}

/// A run stopped. The solver keeps the last good state (the one before the
/// failing step), which can still be written out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolverError {
    /// A configuration value is out of range.
    #[error("solver configuration: {name} must be {requirement}, got {value}")]
    InvalidConfig {
        /// Parameter name.
        name: &'static str,
        /// What it must satisfy.
        requirement: &'static str,
        /// Rejected value.
        value: f64,
    },
    /// A computed quantity is not finite.
    #[error("step {step}, t = {time:.6e} s: {quantity} of particle {particle} (id {id}) is not finite ({value}); last good state kept")]
    NonFinite {
        /// Step number that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Particle index in storage order.
        particle: usize,
        /// Stable particle id (creation order).
        id: u32,
        /// Which quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A density left the admissible range `[lo, hi]·ρ0`: the run has gone unstable.
    #[error("step {step}, t = {time:.6e} s: density of particle {particle} (id {id}) is {value} kg/m^3, outside [{min}, {max}] kg/m^3 (unstable: reduce the time step or CFL); last good state kept")]
    DensityOutOfRange {
        /// Step number that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Particle index.
        particle: usize,
        /// Stable particle id.
        id: u32,
        /// Offending density (kg/m³).
        value: f64,
        /// Lower admissible density (kg/m³).
        min: f64,
        /// Upper admissible density (kg/m³).
        max: f64,
    },
    /// A particle left the domain (a non-periodic axis).
    #[error("step {step}, t = {time:.6e} s: particle {particle} (id {id}) left the domain at {position:?}; last good state kept")]
    LeftDomain {
        /// Step number that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Particle index.
        particle: usize,
        /// Stable particle id.
        id: u32,
        /// Position (m).
        position: Vec<f64>,
    },
    /// The fluid mass removed from a phase
    /// ([`LeavePolicy::Remove`](crate::LeavePolicy::Remove)) would pass its
    /// limit with this step's removals.
    #[error("step {step}, t = {time:.6e} s: removed mass limit: {count} particles of phase {phase} out of the domain, {removed:.6e} kg ({share_percent:.4} % of the phase's mass) above its limit of {limit_percent} % (solver.removed_mass_limit); last good state kept")]
    RemovedMassLimit {
        /// Step number that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// The phase.
        phase: usize,
        /// Particles of the phase removed, this step's included.
        count: u64,
        /// Their mass (kg; kg/m in 2-D).
        removed: f64,
        /// That mass in per cent of the phase's initial fluid mass.
        share_percent: f64,
        /// The limit (per cent).
        limit_percent: f64,
    },
    /// The implicit viscous step did not converge.
    #[error("step {step}, t = {time:.6e} s: the implicit viscous solve stopped after {iterations} iterations at relative residual {residual:.3e} (raise viscous_step.max_iterations or the tolerance, or reduce the time step); last good state kept")]
    ViscousSolve {
        /// Step number that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Conjugate-gradient iterations taken.
        iterations: usize,
        /// Relative residual reached (NaN: not finite).
        residual: f64,
    },
    /// The adaptive time step fell below the floor.
    #[error("step {step}, t = {time:.6e} s: time step {dt:.3e} s below the floor {min_dt:.3e} s (force limit {dt_force:.3e} s, acoustic {dt_acoustic:.3e} s, viscous {dt_viscous:.3e} s; max |a| {max_acceleration:.3e} m/s^2 at particle {particle})")]
    TimeStepCollapsed {
        /// Step number.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The time step it computed (s).
        dt: f64,
        /// The floor (s).
        min_dt: f64,
        /// Force limit `CFL·sqrt(h/|a|max)` (s).
        dt_force: f64,
        /// Acoustic/CFL limit (s).
        dt_acoustic: f64,
        /// Viscous limit `0.125 h²/ν_max` (s).
        dt_viscous: f64,
        /// Largest acceleration (m/s²).
        max_acceleration: f64,
        /// Particle with the largest acceleration.
        particle: usize,
    },
    /// The solver's storage would pass its 32-bit indices or its memory
    /// limit ([`SolverConfig::memory_limit`](crate::SolverConfig::memory_limit)):
    /// refused before its arrays are allocated.
    #[error("the solver would hold {estimate}, {limit}; a particle spacing of {fitting_spacing:.3e} m or more would fit")]
    TooLarge {
        /// What the solver would need.
        estimate: Box<MemoryEstimate>,
        /// The limit passed.
        limit: SizeLimit,
        /// The spacing (m) at which the same geometry fits.
        fitting_spacing: f64,
    },
    /// The thread pool could not be created.
    #[error("thread pool with {threads} threads: {message}")]
    ThreadPool {
        /// Requested threads.
        threads: usize,
        /// Cause.
        message: String,
    },
}

/// A checkpoint could not be written or restored.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// Reading or writing the file failed.
    #[error("checkpoint `{}`: {source}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file does not start with the checkpoint magic `SPHCKPT\0`.
    #[error("not a checkpoint of this library (no SPHCKPT header)")]
    NotACheckpoint,
    /// The file is of another format version.
    #[error("checkpoint format version {found}; this build reads version {supported}")]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// The file is shorter or longer than its header says.
    #[error("checkpoint truncated or padded: {found} bytes, the header implies {expected}")]
    Truncated {
        /// Bytes the header implies.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The checksum does not match: the file was damaged.
    #[error("checkpoint damaged: its CRC-32 does not match its content")]
    Damaged,
    /// The checkpoint is of another scene or set-up than this solver.
    #[error("checkpoint of another set-up: {what} is {checkpoint} in the checkpoint, {solver} in this solver")]
    Mismatch {
        /// What differs.
        what: &'static str,
        /// Its value in the checkpoint.
        checkpoint: u64,
        /// Its value in this solver.
        solver: u64,
    },
    /// The evaluation of the restored state failed.
    #[error("restored state: {0}")]
    Solver(SolverError),
}
