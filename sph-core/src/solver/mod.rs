//! The generic multiphase WCSPH solver `Solver<K, E, R, D>`.
//!
//! Equations (shared/paper.md §1–2; `r_ab = r_a − r_b`, `v_ab = v_a − v_b`,
//! `V_b = m_b/ρ_b`, `∇_a W_ab = F(r) r_ab`, `η² = 0.01 h²`):
//!
//! * continuity, multiphase form (Colagrossi & Landrini 2003):
//!   `dρ_a/dt = ρ_a Σ_b V_b v_ab·∇_a W_ab` (+ δ-SPH diffusion, optional);
//! * momentum: `dv_a/dt = −Σ_b m_b (P_a + P_b)/(ρ_a ρ_b) ∇_a W_ab
//!   − Σ_b m_b Π_ab ∇_a W_ab + Σ_b m_b 2μ̃_ab/(ρ_a ρ_b) (r_ab·∇_a W_ab)/(r² + η²) v_ab + g`,
//!   with Monaghan's `Π_ab = −α c̄_ab μ_ab/ρ̄_ab`, `μ_ab = h v_ab·r_ab/(r² + η²)`
//!   for approaching pairs, and the laminar term of Morris et al. (1997)
//!   with the pairwise viscosity `μ̃_ab = 2μ_a μ_b/(μ_a + μ_b)` (harmonic
//!   mean, so the shear stress is continuous across an interface between
//!   two fluids of different viscosity);
//! * effective viscosity: for rheologies that need it
//!   ([`Rheology::NEEDS_STRAIN_RATE`]) the strain rate is computed first,
//!   `(∇v)_a = Σ_b V_b (v_b − v_a) ⊗ ∇_a W_ab`, `D = ½(∇v + ∇vᵀ)`, and
//!   `μ_a = μ_eff(|D_a|)`; a frictional law ([`Rheology::NEEDS_PRESSURE`])
//!   also reads the pressure and the effective pressure `p′`, the
//!   overburden `χ` for a bed phase and the pressure for any other;
//! * pressure from the phase's EOS with the overburden `χ` of bed phases;
//! * dynamic boundary particles: walls evolve their density by the same
//!   continuity equation (with fluid neighbours) and push fluid back through
//!   the pressure term; moving walls follow their prescribed motion.
//!
//! Time step: `dt = min(CFL·sqrt(h/|a|_max), CFL·h/(c_max + max μ_ab),
//! 0.125 h²/ν_max)`; a dt below the floor, a non-finite value, a density out
//! of range or a particle leaving the domain stops the run with a
//! [`SolverError`], and the state before the failing step is kept.
//!
//! Evaluation: the neighbour grid is rebuilt and what the pair terms read is
//! gathered into cell order (`forces.rs`); every pair is then evaluated once,
//! a vector of lanes at a time, and both of its contributions added
//! (`sweep/`: bands of cell layers in two or three colours, so the sums are
//! accumulated in the same order on any number of threads). Strain rates and
//! wall no-slip velocities, needed before the sweep, are per-particle SIMD
//! passes over the same arrays.
//!
//! Rooms: `construct.rs` (building a solver, replacing its particles),
//! `accessors.rs`, `step.rs` (the step and its time step), the integrators
//! `symplectic.rs`, `verlet.rs` and `implicit_step.rs`, `evaluation.rs` (one
//! force evaluation), `wall_motion.rs`, `periodic.rs`, `validate.rs` (state
//! checks and their errors), `reorder.rs`, `removal.rs` (fluid particles that leave the domain), `filter_pass.rs`,
//! `shifting_pass.rs` (particle shifting at the end of a step), `profile.rs`
//! (what the solver reports of its steps) and `checkpoint.rs`. This file
//! holds the `Solver` struct and the small types its rooms share.
//!
//! [`Rheology::NEEDS_STRAIN_RATE`]: sph_rheology::Rheology::NEEDS_STRAIN_RATE
//! [`Rheology::NEEDS_PRESSURE`]: sph_rheology::Rheology::NEEDS_PRESSURE
//! [`SolverError`]: crate::SolverError

mod accessors;
mod checkpoint;
mod construct;
mod damping;
mod evaluation;
mod filter_pass;
mod implicit_step;
mod periodic;
mod profile;
mod removal;
mod reorder;
mod shifting_pass;
mod step;
mod symplectic;
mod validate;
mod verlet;
mod wall_motion;
pub use checkpoint::CHECKPOINT_VERSION;
pub use profile::{FilterStats, StepProfile, TimeStepLimits};
pub use removal::{FirstRemoval, RemovedParticles};

use crate::config::SolverConfig;
use crate::cost_log::CostLog;
use crate::filter::DensityFilter;
use crate::forces::Packed;
use crate::grid::NeighbourGrid;
use crate::implicit_viscosity::ImplicitViscosity;
use crate::material::Material;
use crate::mdbc::{FluidArrays, MdbcStats};
use crate::motion::Motion;
use crate::overburden::Columns;
use crate::particles::Particles;
pub use crate::rates::Rates;
use crate::strain_rate::GradientSums;
use crate::sweep::SinglePrecision;
use crate::sweep::Sums;
use nalgebra::SVector;
use std::sync::Arc;

#[derive(Debug, Clone, Default)]
struct StateBuf<const D: usize> {
    position: Vec<SVector<f64, D>>,
    velocity: Vec<SVector<f64, D>>,
    density: Vec<f64>,
}

impl<const D: usize> StateBuf<D> {
    fn resize(&mut self, n: usize) {
        self.position.resize(n, SVector::zeros());
        self.velocity.resize(n, SVector::zeros());
        self.density.resize(n, 0.0);
    }
}

#[derive(Debug, Clone)]
struct PhaseTable {
    rest_density: Vec<f64>,
    sound_speed: Vec<f64>,
    unit_weight: Vec<Option<f64>>,
    /// Whether the phase's law reads its volume fraction
    /// ([`Rheology::uses_volume_fraction`]).
    ///
    /// [`Rheology::uses_volume_fraction`]: sph_rheology::Rheology::uses_volume_fraction
    volume_fraction: Vec<bool>,
}

/// Scratch and counters of the modified dynamic boundaries (empty arrays
/// under DBC).
#[derive(Debug, Clone, Default)]
struct MdbcState<const D: usize> {
    /// Ghost-node offset `r_g − r_b` by particle id (m), at the current
    /// time (turned with the wall for a rotating motion).
    ghost: Vec<SVector<f64, D>>,
    /// The ghost offsets at time 0 by particle id, kept only when a motion
    /// rotates (empty otherwise).
    ghost_rest: Vec<SVector<f64, D>>,
    /// Boundary densities in cell order (kg/m³).
    cell_density: Vec<f64>,
    /// The fluid particles alone in cell order, for the ghost-node fits.
    fluid: FluidArrays<D>,
    /// Counters summed over every evaluation.
    stats: MdbcStats,
    /// Whether the rates hold an evaluation's neighbour counts (false
    /// before the first).
    counts_valid: bool,
}

/// A multiphase weakly-compressible SPH solver, generic over the kernel `K`,
/// the equation of state `E`, the rheology `R` and the dimension `D`.
///
/// ```
/// use sph_core::{Material, SceneBuilder, Solver, SolverConfig};
/// use sph_eos::Tait;
/// use sph_kernels::WendlandC2;
/// use sph_rheology::Newtonian;
/// let dx = 0.02;
/// let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.1, -0.1], [1.1, 1.0]).unwrap();
/// let water = b.add_material(Material::new("water", Tait::new(1000.0, 20.0).unwrap(), Newtonian::inviscid())).unwrap();
/// b.fill_box("column", water, [0.0, 0.0], [0.2, 0.4]).unwrap();
/// b.add_tank("tank", water, [0.0, 0.0], [1.0, 0.8], 3).unwrap();
/// let kernel = WendlandC2::<2>::new(1.3 * dx).unwrap();
/// let mut solver = Solver::new(b.build().unwrap(), kernel, SolverConfig::default()).unwrap();
/// solver.run_until(0.01, |_| {}).unwrap();
/// assert!(solver.time() >= 0.01);
/// ```
pub struct Solver<K, E, R, const D: usize> {
    kernel: K,
    materials: Vec<Material<E, R>>,
    motions: Vec<Arc<dyn Motion<D>>>,
    motion_names: Vec<String>,
    particles: Particles<D>,
    config: SolverConfig,
    filter: Box<dyn DensityFilter<D>>,
    grid: NeighbourGrid<D>,
    columns: Columns<D>,
    domain_min: SVector<f64, D>,
    domain_max: SVector<f64, D>,
    /// Periodic along each axis (period `domain_max − domain_min`).
    periodic: [bool; D],
    spacing: f64,
    gravity: SVector<f64, D>,
    phases: PhaseTable,
    any_viscosity: bool,
    pressure: Vec<f64>,
    overburden: Vec<f64>,
    viscosity: Vec<f64>,
    /// Scratch for the viscous-term velocities in cell order, swapped
    /// with `packed.visc_vel` each evaluation.
    visc_scratch: [Vec<f64>; D],
    packed: Packed<D>,
    sums: Sums<D>,
    /// The `f32` sweep's arrays (empty in `f64`).
    single: SinglePrecision<D>,
    /// Velocity-gradient sums (empty unless the rheology needs strain rates).
    gradients: GradientSums<D>,
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// The bands of the correction's moment pass (empty while it is off).
    correction_bands: crate::gradient_correction::CorrectionBands,
    rates: Vec<Rates<D>>,
    rates_half: Vec<Rates<D>>,
    half: StateBuf<D>,
    next: StateBuf<D>,
    time: f64,
    step: u64,
    limits: TimeStepLimits,
    stats: RateStats,
    filter_stats: FilterStats,
    pool: Option<rayon::ThreadPool>,
    wall_time: f64,
    /// Of `wall_time`, the seconds taken before the checkpoint the solver
    /// was restored from (not in `profile`).
    wall_before: f64,
    profile: StepProfile,
    /// The steps' costs along the simulated time.
    cost: CostLog,
    mdbc: MdbcState<D>,
    /// The implicit viscous step's system and counters.
    implicit: ImplicitViscosity<D>,
    /// Halo particles in storage order ([`replace_particles`](Self::replace_particles);
    /// empty: none).
    halo: Vec<bool>,
    /// The time step a [`begin_step`](Self::begin_step) found, its wall
    /// time and the band counters before it, until its
    /// [`finish_step`](Self::finish_step).
    pending: Option<Pending>,
    /// The step [`Solver::advance_step`] computed, until it is committed.
    advanced: Option<Advanced>,
    /// Fluid particles taken out of the domain, and the scratch of the
    /// step that takes them out (`removal.rs`).
    removal: removal::Removal,
    // ---- Particle shifting (issue 39, item 2) ----
    /// The shifting pass's scratch (`shifting_pass.rs`; empty while
    /// [`SolverConfig::shifting`] is `None`).
    shifting: shifting_pass::ShiftScratch<D>,
}

/// A step begun by [`Solver::begin_step`]: its time step (s), the wall
/// time it took (s) and the band counters before it.
#[derive(Debug, Clone, Copy)]
struct Pending {
    dt: f64,
    wall: f64,
    busy: f64,
    capacity: f64,
}

/// A step integrated and checked, not yet committed: its time step (s), the
/// wall time (s) of its integration, and its beginning.
#[derive(Debug, Clone, Copy)]
struct Advanced {
    begun: Pending,
    dt: f64,
    wall: f64,
}

/// What the time step and the finiteness check need from an evaluation,
/// reduced while its rates are written (no second pass over them).
#[derive(Debug, Clone, Copy)]
struct RateStats {
    /// Largest |a| of a fluid particle (m/s²; its square, m²/s⁴, until the
    /// parts of the rates pass are merged) and that particle.
    max_acceleration: f64,
    max_acceleration_particle: usize,
    /// Largest μ_ab (m/s).
    max_mu: f64,
    /// Largest ν = μ/ρ of a fluid particle (m²/s).
    max_nu: f64,
    /// First particle with a non-finite density rate or acceleration.
    first_non_finite: Option<usize>,
}

impl RateStats {
    const NONE: Self = Self {
        max_acceleration: 0.0,
        max_acceleration_particle: usize::MAX,
        max_mu: 0.0,
        max_nu: 0.0,
        first_non_finite: None,
    };

    /// Order-independent merge (ties in |a| go to the lower index).
    fn merge(self, b: Self) -> Self {
        let (am, ai) = if b.max_acceleration > self.max_acceleration
            || (b.max_acceleration == self.max_acceleration
                && b.max_acceleration_particle < self.max_acceleration_particle)
        {
            (b.max_acceleration, b.max_acceleration_particle)
        } else {
            (self.max_acceleration, self.max_acceleration_particle)
        };
        Self {
            max_acceleration: am,
            max_acceleration_particle: ai,
            max_mu: self.max_mu.max(b.max_mu),
            max_nu: self.max_nu.max(b.max_nu),
            first_non_finite: match (self.first_non_finite, b.first_non_finite) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, y) => x.or(y),
            },
        }
    }
}
