//! The engine of the `sph` library: particles, materials, the neighbour
//! grid, density filters, the scene builder and the generic multiphase
//! weakly-compressible SPH solver [`Solver<K, E, R, D>`](Solver).
//!
//! Physics plugs in through traits: the kernel `K`
//! ([`sph_kernels::Kernel`]), the equation of state `E`
//! ([`sph_eos::Eos`]) and the rheology `R` ([`sph_rheology::Rheology`]),
//! for any dimension `D` (2-D validated, 3-D compiles from the same source).
//! A scene pays only for what it uses: a Newtonian rheology skips the
//! strain-rate pass, `NoFilter` skips density re-initialisation, and
//! δ-SPH, XSPH and viscous terms are off unless configured.
//!
//! Units are SI throughout; in 2-D masses and energies are per unit depth.
//! The vertical axis is the last one (y in 2-D, z in 3-D).
//!
//! ```
//! use sph_core::{Material, SceneBuilder, Solver, SolverConfig};
//! use sph_eos::Tait;
//! use sph_kernels::WendlandC2;
//! use sph_rheology::Newtonian;
//!
//! let dx = 0.02;
//! let mut scene = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.1, -0.1], [1.1, 1.0])?;
//! let water = scene.add_material(Material::new("water", Tait::new(1000.0, 20.0)?, Newtonian::new(1e-3)?))?;
//! scene.fill_box("column", water, [0.0, 0.0], [0.2, 0.4])?;
//! scene.add_tank("tank", water, [0.0, 0.0], [1.0, 0.8], 3)?;
//! let kernel = WendlandC2::<2>::new(1.3 * dx)?;
//! let mut solver = Solver::new(scene.build()?, kernel, SolverConfig::default())?;
//! solver.run_until(0.02, |_| {})?;
//! let g = solver.phase_gauges();
//! assert!(g[0].front_x > 0.2);
//! println!("{}", solver.summary());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;
mod cost_log;
mod error;
pub mod filter;
mod first_moment;
mod footprint;
mod forces;
mod gauges;
mod gradient_correction;
pub mod grid;
mod implicit_viscosity;
mod material;
mod mdbc;
pub mod memory;
mod moment_correction;
mod motion;
mod overburden;
mod particles;
mod parts;
mod polygon;
mod rates;
mod scene;
mod solver;
mod strain_rate;
mod sweep;
mod wall_geometry;

pub use config::GradientCorrection;
pub use config::{
    BoundaryModel, CellOrder, DiffusionHydrostatic, Integrator, LeavePolicy, Precision,
    PressureTerm, Slip, SolverConfig, ViscousForm, ViscousStep, FEW_LAYERS, MAX_THREADS,
};
pub use config::{DampingZone, Shifting, ShiftingSpeed};
pub use cost_log::{CostWindow, STEPS_PER_CHUNK};
pub use error::{CheckpointError, SceneError, SolverError};
pub use filter::{DensityFilter, FilterOutcome, FilterSample, Mls, NoFilter, Shepard};
pub use gauges::{GaugeWriter, PhaseGauges, ProbeReadings, RunSummary};
pub use grid::NeighbourGrid;
pub use implicit_viscosity::ImplicitViscosityStats;
pub use material::{Material, PhaseId};
pub use mdbc::MdbcStats;
pub use memory::{MemoryEstimate, MemoryLimit};
pub use motion::{
    AcceleratedMotion, AngleLaw, FlapWaveMaker, LinearMotion, Motion, MotionSequence,
    PistonWaveMaker, Pose, RotationMotion, SinusoidalMotion, TabulatedMotion, WaveMakerTheory,
    WaveOrder,
};
pub use particles::{ParticleKind, Particles, NO_MOTION};
pub use scene::{ParticleMass, Scene, SceneBuilder, DEFAULT_ROOM_ABOVE};
pub use solver::{
    FilterStats, FirstRemoval, Rates, RemovedParticles, Solver, StepProfile, TimeStepLimits,
    CHECKPOINT_VERSION,
};
