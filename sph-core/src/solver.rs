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
//! two candidates at a time, and both of its contributions added
//! (`sweep.rs`: bands of cell layers in two or three colours, so the sums are
//! accumulated in the same order on any number of threads). Strain rates and
//! wall no-slip velocities, needed before the sweep, are per-particle SIMD
//! passes over the same arrays.

mod checkpoint;
pub use checkpoint::CHECKPOINT_VERSION;

use crate::config::{BoundaryModel, CellOrder, Integrator, Precision, SolverConfig, ViscousStep};
use crate::cost_log::{CostLog, CostWindow};
use crate::error::SolverError;
use crate::filter::{DensityFilter, FilterOutcome, FilterSample, NoFilter};
use crate::footprint::solver_bytes_per_particle;
use crate::forces::{
    for_each_neighbour, gather, tag_of, viscous_velocity_pass, FluidParams, Packed, LANES,
};
use crate::grid::NeighbourGrid;
use crate::implicit_viscosity::{ImplicitViscosity, ImplicitViscosityStats};
use crate::material::Material;
use crate::mdbc::{mdbc_pass, FluidArrays, MdbcStats};
use crate::memory::MemoryLimit;
use crate::motion::LinearMotion;
use crate::overburden::Columns;
use crate::particles::{ParticleKind, Particles};
use crate::parts::{keep_pool_awake, part_len, run_parts, store_changed};
pub use crate::rates::Rates;
use crate::scene::Scene;
use crate::strain_rate::{velocity_gradients, GradientSums};
use crate::sweep::{sweep, Sums, SweepInput};
use crate::sweep::{sweep_f32, SinglePrecision};
use nalgebra::SVector;
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::{strain_rate_magnitude, Rheology, RheologyState};
use std::ops::ControlFlow;
use std::time::Instant;

/// The ingredients of the last time step (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimeStepLimits {
    /// `CFL·sqrt(h/|a|_max)`.
    pub force: f64,
    /// `CFL·h/(c_max + max μ_ab)`.
    pub acoustic: f64,
    /// `0.125 h²/ν_max`.
    pub viscous: f64,
    /// The step taken.
    pub dt: f64,
    /// Largest acceleration (m/s²).
    pub max_acceleration: f64,
    /// Particle with the largest acceleration.
    pub max_acceleration_particle: usize,
    /// Largest kinematic viscosity ν = μ/ρ (m²/s).
    pub max_kinematic_viscosity: f64,
}

/// Wall time (s) spent in each part of the step so far: what a profile of
/// the solver shows without a profiler.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepProfile {
    /// Neighbour-grid rebuilds and the gather of the
    /// neighbour arrays into cell order.
    pub grid: f64,
    /// EOS pressure.
    pub pressure: f64,
    /// No-slip wall velocity pass (scenes with a physical viscosity).
    pub boundary: f64,
    /// Strain-rate / effective-viscosity pass.
    pub viscosity: f64,
    /// Symmetric pair sweep (continuity of fluid and walls, momentum,
    /// δ-SPH, XSPH) and the rates with their time-step reductions.
    pub fluid: f64,
    /// Time-step limits, integration, validation, filters, overburden.
    pub integration: f64,
    /// Seconds the threads spent inside the bands of the banded passes
    /// (the pair sweep and the strain-rate pass), summed over the threads.
    pub band_busy: f64,
    /// The pool's threads times the wall seconds of the banded passes: with
    /// [`band_busy`](Self::band_busy), their parallel balance.
    pub band_capacity: f64,
}

impl StepProfile {
    /// Sum of all parts (s).
    pub fn total(&self) -> f64 {
        self.grid + self.pressure + self.boundary + self.viscosity + self.fluid + self.integration
    }

    /// Share of the banded passes' thread time spent in bands (1 when no
    /// thread waits for another; NaN before the first pass).
    pub fn band_balance(&self) -> f64 {
        self.band_busy / self.band_capacity
    }
}

/// The parts as percentages of the total, in one line.
impl std::fmt::Display for StepProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pc = |x: f64| 100.0 * x / self.total().max(1e-300);
        write!(
            f,
            "grid and packing {:.1} %, pressure {:.1} %, wall velocity {:.1} %, viscosity {:.1} %, pair sweep and rates {:.1} %, integration {:.1} %; banded passes' thread balance {:.1} %",
            pc(self.grid),
            pc(self.pressure),
            pc(self.boundary),
            pc(self.viscosity),
            pc(self.fluid),
            pc(self.integration),
            100.0 * self.band_balance()
        )
    }
}

/// Counters of the density filter.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FilterStats {
    /// Times the filter ran.
    pub applications: u64,
    /// Particle updates by the filter's own formula.
    pub filtered: u64,
    /// Particle updates that fell back to a lower order.
    pub fallbacks: u64,
}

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
    volume_fraction: Vec<bool>,
}

/// Read-only inputs of a force evaluation.
struct Ctx<'a, K, E, R, const D: usize> {
    kernel: &'a K,
    materials: &'a [Material<E, R>],
    phases: &'a PhaseTable,
    config: &'a SolverConfig,
    mass: &'a [f64],
    phase: &'a [u8],
    kind: &'a [ParticleKind],
    id: &'a [u32],
    /// Ghost offsets by particle id (empty without mDBC).
    wall_ghost: &'a [SVector<f64, D>],
    /// Halo particles (storage order; empty: none): their rates are
    /// computed, but they do not count for the time step.
    halo: &'a [bool],
    gravity: SVector<f64, D>,
    any_viscosity: bool,
}

/// Scratch and counters of the modified dynamic boundaries (empty arrays
/// under DBC).
#[derive(Debug, Clone, Default)]
struct MdbcState<const D: usize> {
    /// Ghost-node offset `r_g − r_b` by particle id (m).
    ghost: Vec<SVector<f64, D>>,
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
    motions: Vec<LinearMotion<D>>,
    motion_names: Vec<String>,
    particles: Particles<D>,
    config: SolverConfig,
    filter: Box<dyn DensityFilter<D>>,
    grid: NeighbourGrid<D>,
    columns: Columns<D>,
    domain_min: SVector<f64, D>,
    domain_max: SVector<f64, D>,
    periodic_x: bool,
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
}

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Builds a solver for `scene` with `kernel` and numerical `config`.
    pub fn new(
        scene: Scene<D, E, R>,
        kernel: K,
        config: SolverConfig,
    ) -> Result<Self, SolverError> {
        let (mut fluid_lo, mut fluid_hi) = (scene.domain_max, scene.domain_min);
        for (x, kind) in scene.particles.position.iter().zip(&scene.particles.kind) {
            if kind.is_fluid() {
                fluid_lo = fluid_lo.inf(x);
                fluid_hi = fluid_hi.sup(x);
            }
        }
        Self::with_fluid_extent(scene, kernel, config, (fluid_lo, fluid_hi))
    }

    /// As [`new`](Self::new), with the box the fluid spans given rather
    /// than found in `scene` (it picks the axis the sweep's bands cut; see
    /// the grid's module doc). A subdomain of a distributed run passes the
    /// whole domain's, so that every subdomain cuts its bands alike.
    pub fn with_fluid_extent(
        scene: Scene<D, E, R>,
        kernel: K,
        config: SolverConfig,
        (fluid_lo, fluid_hi): (SVector<f64, D>, SVector<f64, D>),
    ) -> Result<Self, SolverError> {
        config.validate()?;
        let support = kernel.support_radius();
        if support <= scene.particle_spacing {
            return Err(SolverError::InvalidConfig {
                name: "smoothing_length",
                requirement: "such that the support radius exceeds the particle spacing",
                value: kernel.smoothing_length(),
            });
        }
        if scene.periodic_x {
            let len = scene.domain_max[0] - scene.domain_min[0];
            if len < 3.0 * support {
                return Err(SolverError::InvalidConfig {
                    name: "periodic length",
                    requirement: "at least 3 kernel support radii (m)",
                    value: len,
                });
            }
        }
        // Size before allocation: the grid's cells for this kernel, the
        // overburden columns and the per-particle arrays against the limit.
        let n = scene.particles.len();
        let mdbc = matches!(config.boundary, BoundaryModel::Mdbc { .. });
        let grid_cells = NeighbourGrid::cells_for(&scene.domain_min, &scene.domain_max, support);
        let len = scene.domain_max - scene.domain_min;
        let dx = scene.particle_spacing;
        let columns: f64 = (0..D - 1)
            .map(|d| (len[d] / (2.0 * dx)).ceil().max(1.0))
            .product();
        let cell_edge = 0.5 * support / dx;
        let grid_volume: f64 = (0..D).map(|d| len[d] / cell_edge).product();
        let estimate = crate::memory::MemoryEstimate::new(
            (
                n as f64,
                solver_bytes_per_particle::<D>(
                    mdbc,
                    R::NEEDS_STRAIN_RATE,
                    config.precision == Precision::F32,
                ) as f64,
            ),
            (grid_cells + columns, 4.0 * grid_cells + 8.0 * columns),
            (n as f64 * dx.powi(D as i32), 4.0 * grid_volume),
            dx,
            D,
        );
        // What the scene already holds is in use, not to be found again.
        let held = (n
            * (Particles::<D>::bytes_per_particle() + std::mem::size_of::<SVector<f64, D>>()))
            as u64;
        let limit = config
            .memory_limit
            .resolve()
            .map(|l| match config.memory_limit {
                MemoryLimit::Available => crate::memory::Limit {
                    bytes: l.bytes.saturating_add(held),
                    ..l
                },
                _ => l,
            });
        if let Some(passed) = estimate.exceeds(limit) {
            return Err(SolverError::TooLarge {
                estimate: Box::new(estimate),
                limit: passed,
                fitting_spacing: estimate.fitting_spacing(limit),
            });
        }
        let pool = match config.threads {
            Some(t) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| SolverError::ThreadPool {
                        threads: t,
                        message: e.to_string(),
                    })?,
            ),
            None => None,
        };
        let phases = PhaseTable {
            rest_density: scene
                .materials
                .iter()
                .map(|m| m.eos.rest_density())
                .collect(),
            sound_speed: scene
                .materials
                .iter()
                .map(|m| m.eos.reference_sound_speed())
                .collect(),
            unit_weight: scene
                .materials
                .iter()
                .map(|m| m.overburden_unit_weight)
                .collect(),
            volume_fraction: scene
                .materials
                .iter()
                .map(|m| m.rheology.uses_volume_fraction())
                .collect(),
        };
        let precision = config.precision;
        let any_viscosity = scene
            .materials
            .iter()
            .any(|m| m.rheology.max_viscosity() > 0.0);
        // The sweep's bands cut the axis the fluid spans the most cells of
        // (3-D; see the grid's module doc).
        let slow = NeighbourGrid::widest_axis(&fluid_lo, &fluid_hi, support);
        let mut s = Self {
            kernel,
            grid: {
                let mut g = NeighbourGrid::with_slow_axis(
                    scene.domain_min,
                    scene.domain_max,
                    support,
                    scene.periodic_x,
                    slow,
                );
                g.set_band_layers(config.band_layers_for(g.layers_spanned(&fluid_lo, &fluid_hi)));
                g
            },
            columns: Columns::new(
                scene.domain_min,
                scene.domain_max,
                2.0 * scene.particle_spacing,
            ),
            materials: scene.materials,
            motions: scene.motions,
            motion_names: scene.motion_names,
            particles: scene.particles,
            config,
            filter: Box::new(NoFilter),
            domain_min: scene.domain_min,
            domain_max: scene.domain_max,
            periodic_x: scene.periodic_x,
            spacing: scene.particle_spacing,
            gravity: scene.gravity,
            phases,
            any_viscosity,
            pressure: vec![0.0; n],
            overburden: vec![0.0; n],
            viscosity: vec![0.0; n],
            visc_scratch: std::array::from_fn(|_| vec![0.0; n + LANES]),
            packed: Packed::new(n),
            sums: Sums::new(n),
            single: if precision == Precision::F32 {
                SinglePrecision::new(n)
            } else {
                SinglePrecision::default()
            },
            gradients: if R::NEEDS_STRAIN_RATE {
                GradientSums::new(n)
            } else {
                GradientSums::default()
            },
            rates: vec![Rates::default(); n],
            rates_half: vec![Rates::default(); n],
            half: StateBuf::default(),
            next: StateBuf::default(),
            time: 0.0,
            step: 0,
            limits: TimeStepLimits::default(),
            stats: RateStats::NONE,
            filter_stats: FilterStats::default(),
            pool,
            wall_time: 0.0,
            wall_before: 0.0,
            profile: StepProfile::default(),
            cost: CostLog::default(),
            mdbc: MdbcState::default(),
            implicit: ImplicitViscosity::default(),
            halo: Vec::new(),
            pending: None,
        };
        if matches!(s.config.boundary, BoundaryModel::Mdbc { .. }) {
            let ids = s.particles.id.iter().map(|&i| i as usize + 1).max();
            if scene.wall_ghost.len() < ids.unwrap_or(0) {
                return Err(SolverError::InvalidConfig {
                    name: "scene.wall_ghost",
                    requirement: "one ghost offset per particle id (as the scene builder makes)",
                    value: scene.wall_ghost.len() as f64,
                });
            }
            s.mdbc = MdbcState {
                ghost: scene.wall_ghost,
                cell_density: vec![0.0; n],
                fluid: FluidArrays::default(),
                stats: MdbcStats::default(),
                counts_valid: false,
            };
        }
        s.half.resize(n);
        s.next.resize(n);
        s.set_fixed_viscosity();
        s.update_overburden();
        // One evaluation of the initial state, so that gauges (neighbour
        // counts) and rates are defined before the first step.
        s.evaluate_state(false, true)?;
        Ok(s)
    }

    /// A viscosity that does not follow the strain rate is fixed by the
    /// phase: set once from the storage order (at the start and after a
    /// restore), permuted by `reorder`, packed with the neighbour arrays.
    fn set_fixed_viscosity(&mut self) {
        if !R::NEEDS_STRAIN_RATE {
            let p = &self.particles;
            for (i, out) in self.viscosity.iter_mut().enumerate() {
                *out = if p.kind[i].is_fluid() {
                    self.materials[p.phase[i] as usize]
                        .rheology
                        .effective_viscosity(0.0)
                } else {
                    0.0
                };
            }
        }
    }

    /// What a restored state needs before its next step: the fixed
    /// viscosities in its storage order, the overburden and one evaluation
    /// (as [`new`](Self::new) ends), so gauges and rates are defined.
    fn after_restore(&mut self) -> Result<(), crate::error::CheckpointError> {
        self.set_fixed_viscosity();
        self.update_overburden();
        self.in_pool(|s| s.evaluate_state(false, true))
            .map_err(crate::error::CheckpointError::Solver)
    }

    /// Replaces the particles between two steps: a distributed run's
    /// subdomain takes its own particles and the halo it received each
    /// step. `halo` marks the halo particles (empty: none), whose rates are
    /// computed but do not count for the time step; `neighbours` is each
    /// particle's neighbour count at the last evaluation (read by the
    /// modified dynamic boundaries to skip dry walls). Every per-particle
    /// array is resized keeping its allocation; the time, the step count
    /// and the counters stay. With [`CellOrder::Id`] and a reorder every
    /// step, the next step does not depend on the order given.
    pub fn replace_particles(
        &mut self,
        particles: Particles<D>,
        halo: Vec<bool>,
        neighbours: &[u32],
    ) -> Result<(), SolverError> {
        let n = particles.len();
        let p = &particles;
        let lengths = [
            p.velocity.len(),
            p.density.len(),
            p.mass.len(),
            p.phase.len(),
            p.kind.len(),
            p.motion.len(),
            p.id.len(),
            p.velocity_prev.len(),
            p.density_prev.len(),
            neighbours.len(),
        ];
        let bad = |name: &'static str, requirement: &'static str, value: f64| {
            Err(SolverError::InvalidConfig {
                name,
                requirement,
                value,
            })
        };
        if let Some(&l) = lengths.iter().find(|&&l| l != n) {
            return bad(
                "particles",
                "arrays of one length (positions, velocities, ..., neighbour counts)",
                l as f64,
            );
        }
        if !halo.is_empty() && halo.len() != n {
            return bad("halo", "empty or one flag per particle", halo.len() as f64);
        }
        if let Some(&ph) = p
            .phase
            .iter()
            .find(|&&ph| ph as usize >= self.materials.len())
        {
            return bad("particle phase", "a material of the scene", ph as f64);
        }
        for i in 0..n {
            if p.kind[i] == ParticleKind::MovingWall && p.motion[i] as usize >= self.motions.len() {
                return bad(
                    "particle motion",
                    "a motion of the scene",
                    p.motion[i] as f64,
                );
            }
            if !self.mdbc.ghost.is_empty() && p.id[i] as usize >= self.mdbc.ghost.len() {
                return bad(
                    "particle id",
                    "below the number of ghost offsets (mDBC)",
                    p.id[i] as f64,
                );
            }
        }
        self.particles = particles;
        self.halo = halo;
        self.pending = None;
        for v in [
            &mut self.pressure,
            &mut self.overburden,
            &mut self.viscosity,
        ] {
            v.resize(n, 0.0);
        }
        for v in &mut self.visc_scratch {
            crate::parts::refit(v, n, LANES);
        }
        self.packed.resize(n);
        self.sums.resize(n);
        self.single.resize(n);
        if R::NEEDS_STRAIN_RATE {
            self.gradients.resize(n);
        }
        self.rates.clear();
        self.rates.extend(neighbours.iter().map(|&nb| Rates {
            neighbours: nb,
            ..Rates::default()
        }));
        self.rates_half.resize(n, Rates::default());
        self.half.resize(n);
        self.next.resize(n);
        if !self.mdbc.ghost.is_empty() {
            self.mdbc.cell_density.resize(n, 0.0);
        }
        self.set_fixed_viscosity();
        Ok(())
    }

    /// Halo flags in storage order (empty: no halo).
    pub fn halo(&self) -> &[bool] {
        &self.halo
    }

    /// Replaces the density filter (default [`NoFilter`]).
    pub fn with_density_filter(mut self, filter: Box<dyn DensityFilter<D>>) -> Self {
        self.filter = filter;
        self
    }

    /// Particles in storage order (reordered by cell from time to time; use
    /// [`Particles::id`] for a stable identity).
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }
    /// Pressure of each particle (Pa) at the last force evaluation (the
    /// half step of the Symplectic scheme; the start of the step for Verlet).
    pub fn pressure(&self) -> &[f64] {
        &self.pressure
    }
    /// Overburden pressure χ of each particle (Pa).
    pub fn overburden(&self) -> &[f64] {
        &self.overburden
    }
    /// Counters of the implicit viscous step
    /// ([`ViscousStep::Implicit`]): solves, iterations, residuals.
    pub fn implicit_viscosity_stats(&self) -> ImplicitViscosityStats {
        self.implicit.stats
    }

    /// Effective dynamic viscosity of each particle at the last evaluation (Pa·s).
    pub fn viscosity(&self) -> &[f64] {
        &self.viscosity
    }
    /// Rates of the last force evaluation (for walls only the density rate).
    pub fn rates(&self) -> &[Rates<D>] {
        &self.rates
    }
    /// Material table.
    pub fn materials(&self) -> &[Material<E, R>] {
        &self.materials
    }
    /// Prescribed motions and their names.
    pub fn motions(&self) -> (&[LinearMotion<D>], &[String]) {
        (&self.motions, &self.motion_names)
    }
    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }
    /// Numerical options.
    pub fn config(&self) -> &SolverConfig {
        &self.config
    }
    /// Name of the density filter.
    pub fn filter_name(&self) -> &'static str {
        self.filter.name()
    }
    /// Density filter counters.
    pub fn filter_stats(&self) -> FilterStats {
        self.filter_stats
    }
    /// Counters of the modified dynamic boundaries, summed over every
    /// evaluation (all zero under DBC).
    pub fn mdbc_stats(&self) -> MdbcStats {
        self.mdbc.stats
    }
    /// Pressure (Pa) at `point` from the linear (first-order consistent)
    /// fit of the fluid pressures around it at the last evaluation, the
    /// ghost-node fit of mDBC (`mdbc.rs`; Shepard where the support is too
    /// empty for the fit). `None` where no fluid is within the support.
    pub fn fitted_pressure_at(&self, point: &SVector<f64, D>) -> Option<f64> {
        let n = self.particles.len();
        let pk = self.packed.lanes(n);
        let mut runs = crate::grid::Runs::default();
        let fit = crate::mdbc::fit_at(&self.kernel, &self.grid, &pk, point, &mut runs, |k| {
            crate::forces::load(pk.pressure, k)
        });
        (fit.order < 2).then_some(fit.value)
    }

    /// Ghost-node offset `r_g − r_b` (m) of the particle with stable id
    /// `id` under mDBC (`None` under DBC or for an unknown id).
    pub fn ghost_offset(&self, id: u32) -> Option<SVector<f64, D>> {
        self.mdbc.ghost.get(id as usize).copied()
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// Limits of the last time step.
    pub fn time_step_limits(&self) -> TimeStepLimits {
        self.limits
    }
    /// Lattice spacing Δx (m).
    pub fn particle_spacing(&self) -> f64 {
        self.spacing
    }
    /// Domain corners (m).
    pub fn domain(&self) -> (SVector<f64, D>, SVector<f64, D>) {
        (self.domain_min, self.domain_max)
    }
    /// Gravity (m/s²).
    pub fn gravity(&self) -> SVector<f64, D> {
        self.gravity
    }
    /// Threads the solver runs on.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }
    /// Wall-clock seconds spent in [`step`](Self::step) so far.
    pub fn wall_time(&self) -> f64 {
        self.wall_time
    }
    /// Wall time per part of the steps this solver took (those before the
    /// checkpoint it was restored from are not in it).
    pub fn profile(&self) -> StepProfile {
        let mut p = self.profile;
        p.integration = (self.wall_time - self.wall_before - p.total()).max(0.0);
        p
    }
    /// Bytes of per-particle storage held by the solver (particle arrays,
    /// derived fields, packed neighbour records, rates and the scratch
    /// states), from the element sizes; the neighbour grid's cell array is
    /// per cell and not included.
    pub fn bytes_per_particle(&self) -> usize {
        solver_bytes_per_particle::<D>(
            !self.mdbc.ghost.is_empty(),
            R::NEEDS_STRAIN_RATE,
            self.config.precision == Precision::F32,
        )
    }

    /// Force evaluations per step of the configured integrator.
    pub fn evaluations_per_step(&self) -> usize {
        match self.config.integrator {
            Integrator::Symplectic => 2,
            Integrator::Verlet { .. } => 1,
        }
    }

    fn update_overburden(&mut self) {
        if self.phases.unit_weight.iter().any(|w| w.is_some()) {
            let p = &self.particles;
            self.columns.compute(
                &p.position,
                &p.phase,
                &p.kind,
                &self.phases.unit_weight,
                self.spacing,
                &mut self.overburden,
            );
        }
    }

    /// One force evaluation at the current state without advancing it:
    /// grid, pressure, viscosity and the pair sweep, as at the start of a
    /// step; [`rates`](Self::rates), [`pressure`](Self::pressure) and
    /// [`viscosity`](Self::viscosity) then describe the current state. For
    /// benchmarks and diagnostics.
    pub fn evaluate_rates(&mut self) -> Result<(), SolverError> {
        self.in_pool(|s| s.evaluate_current(false))
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<f64, SolverError> {
        let start = Instant::now();
        let (busy, capacity) = (self.profile.band_busy, self.profile.band_capacity);
        let result = self.in_pool(Self::step_inner);
        let wall = start.elapsed().as_secs_f64();
        self.wall_time += wall;
        if result.is_ok() {
            self.cost.record(
                self.time,
                wall,
                self.profile.band_busy - busy,
                self.profile.band_capacity - capacity,
            );
        }
        result
    }

    /// The cost of the steps so far between the simulated times `t_start`
    /// and `t_end` (s), in `windows` windows of equal simulated time (a
    /// window holds the steps that ended in it, to within
    /// [`STEPS_PER_CHUNK`](crate::STEPS_PER_CHUNK) steps): wall time per
    /// particle and step and the banded passes' thread balance, per window.
    /// Steps taken before a checkpoint the solver was restored from are
    /// not in it.
    pub fn cost_windows(&self, t_start: f64, t_end: f64, windows: usize) -> Vec<CostWindow> {
        self.cost
            .windows(t_start, t_end, windows, self.particles.len())
    }

    /// Runs `f` inside the solver's own thread pool, if it has one, or else
    /// on a worker of rayon's global pool: the passes of a step then fork
    /// from a worker, instead of each handing its work over from the
    /// calling thread and waiting for it (2 % of `dam_break_bed`'s time).
    fn in_pool<T: Send>(&mut self, f: impl FnOnce(&mut Self) -> T + Send) -> T {
        match self.pool.take() {
            Some(pool) => {
                let r = pool.install(|| f(self));
                self.pool = Some(pool);
                r
            }
            // On a worker already (a solver stepped inside a parallel
            // loop), this runs `f` in place.
            None => rayon::scope(|_| f(self)),
        }
    }

    /// Overburden, wall velocities at the current time, and the force
    /// evaluation of the current state with its finiteness check. At the
    /// start of a step (`stepping`) under the implicit viscous step, the
    /// viscosities are not computed: only the half step's are read.
    fn evaluate_current(&mut self, stepping: bool) -> Result<(), SolverError> {
        // Serial (see `keep_pool_awake`).
        keep_pool_awake(|| {
            self.update_overburden();
            let t = self.time;
            self.set_wall_velocities_current(t);
        });
        let viscous = !stepping || matches!(self.config.viscous_step, ViscousStep::Explicit);
        self.evaluate_state(false, viscous)?;
        self.check_rates(false)
    }

    /// Runs until `t_end` (s), calling `observer` after every step (and once
    /// before the first). The last step is shortened to land on `t_end`.
    pub fn run_until<F: FnMut(&Self)>(
        &mut self,
        t_end: f64,
        mut observer: F,
    ) -> Result<(), SolverError> {
        self.run_until_break(t_end, |s| {
            observer(s);
            ControlFlow::<()>::Continue(())
        })
        .map(|_| ())
    }

    /// As [`run_until`](Self::run_until), stopping early when `observer`
    /// returns [`ControlFlow::Break`] (for instance when an output cannot be
    /// written): the state is then the one after the last step, and the
    /// break value is returned.
    pub fn run_until_break<B, F: FnMut(&Self) -> ControlFlow<B>>(
        &mut self,
        t_end: f64,
        mut observer: F,
    ) -> Result<ControlFlow<B>, SolverError> {
        if self.step == 0 {
            if let ControlFlow::Break(b) = observer(self) {
                return Ok(ControlFlow::Break(b));
            }
        }
        while self.time < t_end * (1.0 - 1e-12) {
            let remaining = t_end - self.time;
            let saved = self.config.max_dt;
            self.config.max_dt = Some(saved.map_or(remaining, |m| m.min(remaining)));
            let r = self.step();
            self.config.max_dt = saved;
            r?;
            if let ControlFlow::Break(b) = observer(self) {
                return Ok(ControlFlow::Break(b));
            }
        }
        Ok(ControlFlow::Continue(()))
    }

    fn step_inner(&mut self) -> Result<f64, SolverError> {
        let dt = self.begin_inner()?;
        self.finish_inner(dt)
    }

    /// The first part of a step, up to its time step: reorder, filter,
    /// the evaluation of the current state and the time step its rates
    /// allow (s). A distributed run takes the smallest over its subdomains
    /// and passes it to [`finish_step`](Self::finish_step); with one
    /// domain, `begin_step` then `finish_step(dt)` is [`step`](Self::step).
    pub fn begin_step(&mut self) -> Result<f64, SolverError> {
        let start = Instant::now();
        let (busy, capacity) = (self.profile.band_busy, self.profile.band_capacity);
        let r = self.in_pool(Self::begin_inner);
        let wall = start.elapsed().as_secs_f64();
        self.wall_time += wall;
        self.pending = r.as_ref().ok().map(|&dt| Pending {
            dt,
            wall,
            busy,
            capacity,
        });
        r
    }

    /// The rest of the step that [`begin_step`](Self::begin_step) began,
    /// with the time step `dt` (s): at most the one it returned, and above
    /// zero.
    pub fn finish_step(&mut self, dt: f64) -> Result<f64, SolverError> {
        let Some(begun) = self.pending.take() else {
            return Err(SolverError::InvalidConfig {
                name: "finish_step",
                requirement: "called once after a successful begin_step",
                value: dt,
            });
        };
        if !(dt > 0.0 && dt <= begun.dt) {
            return Err(SolverError::InvalidConfig {
                name: "dt",
                requirement: "above 0 and at most the time step begin_step returned (s)",
                value: dt,
            });
        }
        self.limits.dt = dt;
        let start = Instant::now();
        let result = self.in_pool(|s| s.finish_inner(dt));
        let wall = start.elapsed().as_secs_f64();
        self.wall_time += wall;
        if result.is_ok() {
            self.cost.record(
                self.time,
                begun.wall + wall,
                self.profile.band_busy - begun.busy,
                self.profile.band_capacity - begun.capacity,
            );
        }
        result
    }

    fn begin_inner(&mut self) -> Result<f64, SolverError> {
        if self.config.reorder_interval > 0 && self.step % self.config.reorder_interval as u64 == 0
        {
            self.reorder()?;
        }
        if let Some(iv) = self.filter.interval() {
            if self.step > 0 && self.step % iv as u64 == 0 {
                self.apply_filter()?;
            }
        }
        self.evaluate_current(true)?;
        self.time_step()
    }

    fn finish_inner(&mut self, dt: f64) -> Result<f64, SolverError> {
        let n = self.particles.len();
        self.half.resize(n);
        self.next.resize(n);
        match self.config.integrator {
            Integrator::Symplectic => {
                self.symplectic(dt)?;
                self.validate_next()?;
            }
            Integrator::Verlet { euler_interval } => {
                let bad = self.verlet(dt, euler_interval);
                self.next_error(bad)?;
            }
        }
        // Commit: the next state becomes current.
        let p = &mut self.particles;
        if matches!(self.config.integrator, Integrator::Verlet { .. }) {
            std::mem::swap(&mut p.velocity_prev, &mut p.velocity);
            std::mem::swap(&mut p.density_prev, &mut p.density);
        }
        std::mem::swap(&mut p.position, &mut self.next.position);
        std::mem::swap(&mut p.velocity, &mut self.next.velocity);
        std::mem::swap(&mut p.density, &mut self.next.density);
        self.time += dt;
        self.step += 1;
        Ok(dt)
    }

    /// One force evaluation of the current state (`half = false`, into
    /// `rates`) or of the Symplectic half step (`half = true`, into
    /// `rates_half`); with `viscous` false, without the strain rates, the
    /// viscosities and the wall no-slip velocities (see `evaluate`).
    fn evaluate_state(&mut self, half: bool, viscous: bool) -> Result<(), SolverError> {
        let Self {
            kernel,
            materials,
            phases,
            config,
            particles,
            grid,
            half: half_state,
            overburden,
            pressure,
            viscosity,
            visc_scratch,
            packed,
            sums,
            single,
            gradients,
            rates,
            rates_half,
            profile,
            gravity,
            any_viscosity,
            mdbc,
            halo,
            ..
        } = self;
        let ctx = Ctx {
            kernel,
            materials,
            phases,
            config,
            mass: &particles.mass,
            phase: &particles.phase,
            kind: &particles.kind,
            id: &particles.id,
            wall_ghost: &mdbc.ghost,
            halo,
            gravity: *gravity,
            any_viscosity: *any_viscosity,
        };
        // The neighbour counts of the last evaluation for mDBC: the rates
        // of the current state for the half step (the half-step rates are
        // not kept in storage order across a reorder), else those this
        // evaluation overwrites.
        let (pos, vel, rho, out, previous) = if half {
            (
                &half_state.position,
                &half_state.velocity,
                &half_state.density,
                rates_half,
                Some(&rates[..]),
            )
        } else {
            (
                &particles.position,
                &particles.velocity,
                &particles.density,
                rates,
                None,
            )
        };
        let result = evaluate(
            &ctx,
            grid,
            pos,
            vel,
            rho,
            overburden,
            pressure,
            viscosity,
            visc_scratch,
            packed,
            (sums, single, gradients),
            out,
            profile,
            (
                &mut mdbc.cell_density,
                &mut mdbc.fluid,
                &mut mdbc.stats,
                &mut mdbc.counts_valid,
            ),
            previous,
            viscous,
        );
        match result {
            Ok(stats) => {
                self.stats = stats;
                if !self.mdbc.ghost.is_empty() {
                    // The boundary densities of this evaluation become the
                    // state's (its density rate is zero, so the step keeps
                    // them).
                    let p = &mut self.particles;
                    let dst = if half {
                        &mut self.half.density
                    } else {
                        &mut p.density
                    };
                    let (rank, cell) = (self.grid.rank(), &self.mdbc.cell_density);
                    for i in 0..dst.len() {
                        if !p.kind[i].is_fluid() {
                            let r = cell[rank[i] as usize];
                            dst[i] = r;
                            if !half {
                                p.density_prev[i] = r;
                            }
                        }
                    }
                }
                Ok(())
            }
            Err(particle) => {
                let pos = if half {
                    &self.half.position
                } else {
                    &self.particles.position
                };
                Err(self.left_domain(particle, pos))
            }
        }
    }

    fn set_wall_velocities_current(&mut self, t: f64) {
        let p = &mut self.particles;
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::MovingWall {
                p.velocity[i] = self.motions[p.motion[i] as usize].velocity_at(t);
            }
        }
    }

    fn left_domain(&self, particle: usize, pos: &[SVector<f64, D>]) -> SolverError {
        SolverError::LeftDomain {
            step: self.step,
            time: self.time,
            particle,
            id: self.particles.id[particle],
            position: pos[particle].iter().copied().collect(),
        }
    }

    fn check_rates(&self, half: bool) -> Result<(), SolverError> {
        // Reduced by the evaluation that wrote these rates.
        let rates = if half { &self.rates_half } else { &self.rates };
        let bad = self.stats.first_non_finite;
        if let Some(i) = bad {
            let r = &rates[i];
            let (quantity, value) = if !r.density_rate.is_finite() {
                ("density rate", r.density_rate)
            } else {
                let v = r
                    .acceleration
                    .iter()
                    .copied()
                    .find(|v| !v.is_finite())
                    .unwrap_or(f64::NAN);
                ("acceleration", v)
            };
            return Err(SolverError::NonFinite {
                step: self.step,
                time: self.time,
                particle: i,
                id: self.particles.id[i],
                quantity,
                value,
            });
        }
        Ok(())
    }

    fn time_step(&mut self) -> Result<f64, SolverError> {
        let st = self.stats;
        let (amax, ia, mu_max, nu_max) = (
            st.max_acceleration,
            st.max_acceleration_particle,
            st.max_mu,
            st.max_nu,
        );
        let ia = if ia == usize::MAX { 0 } else { ia };
        let h = self.kernel.smoothing_length();
        let c_max = self.phases.sound_speed.iter().copied().fold(0.0, f64::max);
        let cfl = self.config.cfl;
        let force = if amax > 0.0 {
            cfl * (h / amax).sqrt()
        } else {
            f64::INFINITY
        };
        let acoustic = cfl * h / (c_max + mu_max);
        let implicit = matches!(self.config.viscous_step, ViscousStep::Implicit { .. });
        let viscous = if nu_max > 0.0 && !implicit {
            0.125 * h * h / nu_max
        } else {
            f64::INFINITY
        };
        let mut dt = match self.config.fixed_dt {
            Some(dt) => dt,
            None => force.min(acoustic).min(viscous),
        };
        if let Some(m) = self.config.max_dt {
            dt = dt.min(m);
        }
        self.limits = TimeStepLimits {
            force,
            acoustic,
            viscous,
            dt,
            max_acceleration: amax,
            max_acceleration_particle: ia,
            max_kinematic_viscosity: nu_max,
        };
        let floor = self.config.min_dt;
        let clipped_by_end = self
            .config
            .max_dt
            .is_some_and(|m| dt == m && m < force.min(acoustic).min(viscous));
        if !dt.is_finite() || (dt < floor && !clipped_by_end) {
            return Err(SolverError::TimeStepCollapsed {
                step: self.step,
                time: self.time,
                dt,
                min_dt: floor,
                dt_force: force,
                dt_acoustic: acoustic,
                dt_viscous: viscous,
                max_acceleration: amax,
                particle: ia,
            });
        }
        Ok(dt)
    }

    /// Symplectic predictor–corrector; writes the new state into `next`.
    fn symplectic(&mut self, dt: f64) -> Result<(), SolverError> {
        let t = self.time;
        let hdt = 0.5 * dt;
        let p = &self.particles;
        let motions = &self.motions;
        let rates = &self.rates;
        let half = &mut self.half;
        half.position
            .par_iter_mut()
            .zip(half.velocity.par_iter_mut())
            .zip(half.density.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((x, v), rho))| {
                let r = &rates[i];
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        *x = p.position[i] + p.velocity[i] * hdt;
                        *v = p.velocity[i] + r.acceleration * hdt;
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i, t, t + hdt);
                    }
                }
                *rho = p.density[i] + r.density_rate * hdt;
            });
        self.wrap_periodic_half();
        self.evaluate_state(true, true)?;
        self.check_rates(true)?;
        let p = &self.particles;
        let rates = &self.rates_half;
        let half = &self.half;
        let motions = &self.motions;
        let xsph = self.config.xsph.is_some();
        let rho0 = &self.phases.rest_density;
        let next = &mut self.next;
        next.position
            .par_iter_mut()
            .zip(next.velocity.par_iter_mut())
            .zip(next.density.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((x, v), rho))| {
                let r = &rates[i];
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        *v = p.velocity[i] + r.acceleration * dt;
                        let mut vel = (*v + p.velocity[i]) * 0.5;
                        if xsph {
                            vel += r.xsph;
                        }
                        *x = p.position[i] + vel * dt;
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i, t, t + dt);
                    }
                }
                let eps = -r.density_rate / half.density[i] * dt;
                *rho = p.density[i] * (2.0 - eps) / (2.0 + eps);
                if !p.kind[i].is_fluid() {
                    // Boundary particles never go below rest density: no
                    // suction that would glue fluid to a receding wall or gate
                    // (as DualSPHysics does for DBC).
                    *rho = rho.max(rho0[p.phase[i] as usize]);
                }
            });
        if let ViscousStep::Implicit {
            tolerance,
            max_iterations,
        } = self.config.viscous_step
        {
            if self.any_viscosity {
                self.implicit_viscous_step(dt, tolerance, max_iterations)?;
            }
        }
        std::mem::swap(&mut self.rates, &mut self.rates_half);
        Ok(())
    }

    /// The implicit viscous step (`implicit_viscosity.rs`) on the velocities
    /// of `next`, over the pairs of the half-step evaluation; the position
    /// update `x = x_n + Δt (v_n + v)/2` follows the corrected velocity.
    fn implicit_viscous_step(
        &mut self,
        dt: f64,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<(), SolverError> {
        let clock = Instant::now();
        let n = self.particles.len();
        let sorted = self.grid.sorted();
        let next_v = &self.next.velocity;
        let solved = self.implicit.solve(
            &self.kernel,
            &self.grid,
            &self.packed.lanes(n),
            dt,
            |k| {
                let v = &next_v[sorted[k] as usize];
                std::array::from_fn(|d| v[d])
            },
            tolerance,
            max_iterations,
            self.config.viscous_form,
        );
        solved.map_err(|e| SolverError::ViscousSolve {
            step: self.step,
            time: self.time,
            iterations: e.iterations,
            residual: e.residual,
        })?;
        let next = &mut self.next;
        let hdt = 0.5 * dt;
        for (k, v) in self.implicit.solution() {
            let i = sorted[k] as usize;
            for d in 0..D {
                let dv = v[d] - next.velocity[i][d];
                next.velocity[i][d] = v[d];
                next.position[i][d] += hdt * dv;
            }
        }
        self.profile.viscosity += clock.elapsed().as_secs_f64();
        Ok(())
    }

    /// Leap-frog Verlet with a periodic Euler step; writes into `next`,
    /// wraps periodic positions and returns the first particle whose new
    /// state is invalid (checked in the same pass).
    fn verlet(&mut self, dt: f64, euler_interval: usize) -> Option<usize> {
        let t = self.time;
        let euler = self.step % euler_interval as u64 == 0;
        let p = &self.particles;
        let rates = &self.rates;
        let motions = &self.motions;
        let xsph = self.config.xsph.is_some();
        let rho0 = &self.phases.rest_density;
        let check = StateCheck {
            density_limits: self.config.density_limits,
            rest_density: &self.phases.rest_density,
            lo: self.domain_min,
            hi: self.domain_max,
        };
        let period = self
            .periodic_x
            .then_some((self.domain_min[0], self.domain_max[0]));
        let next = &mut self.next;
        let len = part_len(p.len());
        let parts = next
            .position
            .chunks_mut(len)
            .zip(next.velocity.chunks_mut(len))
            .zip(next.density.chunks_mut(len))
            .enumerate();
        run_parts(parts, |(c, ((xs, vs), rhos))| {
            let mut bad = None;
            for (j, ((x, v), rho)) in xs.iter_mut().zip(vs).zip(rhos).enumerate() {
                let i = c * len + j;
                let r = &rates[i];
                let (v_base, rho_base, f) = if euler {
                    (p.velocity[i], p.density[i], 1.0)
                } else {
                    (p.velocity_prev[i], p.density_prev[i], 2.0)
                };
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        let mut vel = p.velocity[i];
                        if xsph {
                            vel += r.xsph;
                        }
                        *x = p.position[i] + vel * dt + r.acceleration * (0.5 * dt * dt);
                        *v = v_base + r.acceleration * (f * dt);
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i, t, t + dt);
                    }
                }
                *rho = rho_base + r.density_rate * (f * dt);
                if !p.kind[i].is_fluid() {
                    *rho = rho.max(rho0[p.phase[i] as usize]);
                }
                if let Some((lo, hi)) = period {
                    wrap_x(x, lo, hi);
                }
                if bad.is_none() && !check.ok(x, v, *rho, p.phase[i]) {
                    bad = Some(i);
                }
            }
            bad
        })
        .into_iter()
        .flatten()
        .flatten()
        .min()
    }

    fn wrap(&self, x: &mut SVector<f64, D>) {
        wrap_x(x, self.domain_min[0], self.domain_max[0]);
    }

    fn wrap_periodic_half(&mut self) {
        if self.periodic_x {
            let mut pos = std::mem::take(&mut self.half.position);
            pos.iter_mut().for_each(|x| self.wrap(x));
            self.half.position = pos;
        }
    }

    fn validate_next(&mut self) -> Result<(), SolverError> {
        if self.periodic_x {
            let mut pos = std::mem::take(&mut self.next.position);
            pos.iter_mut().for_each(|x| self.wrap(x));
            self.next.position = pos;
        }
        let p = &self.particles;
        let next = &self.next;
        let check = self.state_check();
        let bad = first_where(p.len(), |i| {
            !check.ok(
                &next.position[i],
                &next.velocity[i],
                next.density[i],
                p.phase[i],
            )
        });
        self.next_error(bad)
    }

    fn state_check(&self) -> StateCheck<'_, D> {
        StateCheck {
            density_limits: self.config.density_limits,
            rest_density: &self.phases.rest_density,
            lo: self.domain_min,
            hi: self.domain_max,
        }
    }

    /// The error for the first invalid particle of the next state, if any.
    fn next_error(&self, bad: Option<usize>) -> Result<(), SolverError> {
        let p = &self.particles;
        let next = &self.next;
        let (lo_f, hi_f) = self.config.density_limits;
        let rho0 = &self.phases.rest_density;
        let Some(i) = bad else { return Ok(()) };
        let (step, time, id) = (self.step, self.time, p.id[i]);
        let x = &next.position[i];
        if let Some(&c) = x.iter().find(|c| !c.is_finite()) {
            return Err(SolverError::NonFinite {
                step,
                time,
                particle: i,
                id,
                quantity: "position",
                value: c,
            });
        }
        if let Some(&c) = next.velocity[i].iter().find(|c| !c.is_finite()) {
            return Err(SolverError::NonFinite {
                step,
                time,
                particle: i,
                id,
                quantity: "velocity",
                value: c,
            });
        }
        let r = next.density[i];
        if !r.is_finite() {
            return Err(SolverError::NonFinite {
                step,
                time,
                particle: i,
                id,
                quantity: "density",
                value: r,
            });
        }
        let r0 = rho0[p.phase[i] as usize];
        if r < lo_f * r0 || r > hi_f * r0 {
            return Err(SolverError::DensityOutOfRange {
                step,
                time,
                particle: i,
                id,
                value: r,
                min: lo_f * r0,
                max: hi_f * r0,
            });
        }
        Err(self.left_domain(i, &next.position))
    }

    fn reorder(&mut self) -> Result<(), SolverError> {
        self.grid
            .build(&self.particles.position)
            .map_err(|e| self.left_domain(e.particle, &self.particles.position))?;
        // Serial (see `keep_pool_awake`).
        keep_pool_awake(|| {
            let mut order = self.grid.cell_order().to_vec();
            if self.config.cell_order == CellOrder::Id {
                // Each cell's run by id: runs are short and mostly in id
                // order already (the previous reorder left them so).
                let (cell, id) = (self.grid.cell_of(), &self.particles.id);
                let mut start = 0;
                while start < order.len() {
                    let c = cell[order[start] as usize];
                    let mut end = start + 1;
                    while end < order.len() && cell[order[end] as usize] == c {
                        end += 1;
                    }
                    let run = &mut order[start..end];
                    for k in 1..run.len() {
                        let x = run[k];
                        let mut j = k;
                        while j > 0 && id[run[j - 1] as usize] > id[x as usize] {
                            run[j] = run[j - 1];
                            j -= 1;
                        }
                        run[j] = x;
                    }
                    start = end;
                }
            }
            self.particles.permute(&order);
            if !self.halo.is_empty() {
                self.halo = order.iter().map(|&i| self.halo[i as usize]).collect();
            }
            self.grid.storage_now_in_cell_order();
            // Derived arrays follow the particles (a fixed viscosity is not
            // recomputed; the others are).
            let mut tmp = Vec::with_capacity(order.len());
            for arr in [
                &mut self.pressure,
                &mut self.overburden,
                &mut self.viscosity,
            ] {
                tmp.clear();
                tmp.extend(order.iter().map(|&i| arr[i as usize]));
                std::mem::swap(arr, &mut tmp);
            }
            let mut rt = Vec::with_capacity(order.len());
            rt.extend(order.iter().map(|&i| self.rates[i as usize]));
            self.rates = rt;
        });
        Ok(())
    }

    /// Re-initialises fluid densities with the density filter (same-phase
    /// neighbours only).
    fn apply_filter(&mut self) -> Result<(), SolverError> {
        let p = &self.particles;
        self.grid
            .build(&p.position)
            .map_err(|e| self.left_domain(e.particle, &p.position))?;
        let kernel = &self.kernel;
        let h = kernel.smoothing_length();
        let grid = &self.grid;
        let filter = &*self.filter;
        let outcomes: Vec<FilterOutcome> = (0..p.len())
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<FilterSample<D>>, a| {
                if !p.kind[a].is_fluid() {
                    return FilterOutcome::Unchanged;
                }
                buf.clear();
                let pa = p.phase[a];
                grid.for_each_neighbour(&p.position, a, |b, r, r2| {
                    if p.kind[b].is_fluid() && p.phase[b] == pa {
                        buf.push(FilterSample {
                            offset: r,
                            w: kernel.w(r2.sqrt()),
                            mass: p.mass[b],
                            density: p.density[b],
                        });
                    }
                });
                filter.filtered_density(buf, h)
            })
            .collect();
        let mut stats = self.filter_stats;
        stats.applications += 1;
        let p = &mut self.particles;
        for (i, o) in outcomes.iter().enumerate() {
            match o {
                FilterOutcome::Filtered(_) => stats.filtered += 1,
                FilterOutcome::Fallback(_) => stats.fallbacks += 1,
                FilterOutcome::Unchanged => {}
            }
            let r = o.density_or(p.density[i]);
            p.density[i] = r;
            p.density_prev[i] = r;
        }
        self.filter_stats = stats;
        Ok(())
    }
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

/// What a valid particle state satisfies: finite, density within the
/// limits (fractions of the phase's rest density), inside the domain.
struct StateCheck<'a, const D: usize> {
    density_limits: (f64, f64),
    rest_density: &'a [f64],
    lo: SVector<f64, D>,
    hi: SVector<f64, D>,
}

impl<const D: usize> StateCheck<'_, D> {
    #[inline(always)]
    fn ok(&self, x: &SVector<f64, D>, v: &SVector<f64, D>, rho: f64, phase: u8) -> bool {
        let r0 = self.rest_density[phase as usize];
        let (lo_f, hi_f) = self.density_limits;
        x.iter().all(|c| c.is_finite())
            && v.iter().all(|c| c.is_finite())
            && rho.is_finite()
            && rho >= lo_f * r0
            && rho <= hi_f * r0
            && (0..D).all(|d| x[d] >= self.lo[d] && x[d] <= self.hi[d])
    }
}

/// Wraps `x` into `[lo, hi)` along the periodic x axis.
#[inline(always)]
fn wrap_x<const D: usize>(x: &mut SVector<f64, D>, lo: f64, hi: f64) {
    let len = hi - lo;
    if x[0] < lo {
        x[0] += len;
    } else if x[0] >= hi {
        x[0] -= len;
    }
}

/// Particles per task in the scans over all particles (checks, reductions).
const SCAN_CHUNK: usize = 4096;

/// The first index `i < n` with `bad(i)`, scanning chunks in parallel
/// (the answer does not depend on the number of threads).
fn first_where<F: Fn(usize) -> bool + Sync>(n: usize, bad: F) -> Option<usize> {
    (0..n.div_ceil(SCAN_CHUNK))
        .into_par_iter()
        .find_map_first(|c| (c * SCAN_CHUNK..((c + 1) * SCAN_CHUNK).min(n)).find(|&i| bad(i)))
}

/// Position and velocity at `t1` of boundary particle `i`, whose state is
/// at `t0`: fixed walls stay, moving walls follow their prescribed motion
/// exactly (piecewise-linear displacement).
#[inline(always)]
fn boundary_state<const D: usize>(
    p: &Particles<D>,
    motions: &[LinearMotion<D>],
    i: usize,
    t0: f64,
    t1: f64,
) -> (SVector<f64, D>, SVector<f64, D>) {
    if p.kind[i] == ParticleKind::MovingWall {
        let m = &motions[p.motion[i] as usize];
        (
            p.position[i] + (m.displacement_at(t1) - m.displacement_at(t0)),
            m.velocity_at(t1),
        )
    } else {
        (p.position[i], p.velocity[i])
    }
}

/// One force evaluation: grid, pressure, packed neighbour arrays, boundary
/// rates, viscosity, fluid rates. Returns the first particle outside the
/// grid on failure.
#[allow(clippy::too_many_arguments)]
fn evaluate<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    ctx: &Ctx<'_, K, E, R, D>,
    grid: &mut NeighbourGrid<D>,
    pos: &[SVector<f64, D>],
    vel: &[SVector<f64, D>],
    rho: &[f64],
    chi: &[f64],
    pressure: &mut [f64],
    viscosity: &mut [f64],
    visc_scratch: &mut [Vec<f64>; D],
    pk: &mut Packed<D>,
    (sums, single, gradients): (&mut Sums<D>, &mut SinglePrecision<D>, &mut GradientSums<D>),
    rates: &mut [Rates<D>],
    prof: &mut StepProfile,
    (mdbc_cell, mdbc_fluid, mdbc_stats, mdbc_counts_valid): (
        &mut [f64],
        &mut FluidArrays<D>,
        &mut MdbcStats,
        &mut bool,
    ),
    previous: Option<&[Rates<D>]>,
    viscous_pass: bool,
) -> Result<RateStats, usize> {
    let mut clock = Instant::now();
    let mut lap = |slot: &mut f64| {
        let now = Instant::now();
        *slot += (now - clock).as_secs_f64();
        clock = now;
    };
    grid.build(pos).map_err(|e| e.particle)?;
    let grid = &*grid;
    let mats = ctx.materials;
    let phase = ctx.phase;
    let kind = ctx.kind;
    let mass = ctx.mass;
    let kernel = ctx.kernel;
    let n = pos.len();
    let fluid = |i: usize| kind[i].is_fluid();
    // Gather what the pair loops read about a neighbour into arrays in cell
    // order: the loops then stream through memory, several lanes at a time.
    let sorted = grid.sorted();
    let at = |k: usize| sorted[k] as usize;
    {
        let Packed {
            pos: pk_pos,
            vel: pk_vel,
            density,
            inv_density,
            volume: pk_volume,
            mass: pk_mass,
            alpha_c,
            tag,
            fluid_before,
            viscosity: pk_viscosity,
            ..
        } = &mut *pk;
        // A fixed viscosity (see `new`) is packed here.
        let fixed_viscosity = (!R::NEEDS_STRAIN_RATE && ctx.any_viscosity).then_some(&*viscosity);
        // Cut in parts, one per thread (see `parts`): part t reads mostly
        // the particles that thread t integrated, as storage is kept close
        // to cell order. Within a part, one loop per source array.
        let vectors = |k0: usize, src: &[SVector<f64, D>], out: [&mut [f64]; D]| {
            for (x, k) in (0..out[0].len()).zip(k0..) {
                let v = &src[at(k)];
                for d in 0..D {
                    out[d][x] = v[d];
                }
            }
        };
        let alpha = ctx.config.artificial_viscosity;
        let len = part_len(n);
        let mut pos_it = pk_pos.each_mut().map(|v| v[..n].chunks_mut(len));
        let mut vel_it = pk_vel.each_mut().map(|v| v[..n].chunks_mut(len));
        let mut rho_it = density[..n].chunks_mut(len);
        let mut inv_it = inv_density[..n].chunks_mut(len);
        let mut vol_it = pk_volume[..n].chunks_mut(len);
        let mut mass_it = pk_mass[..n].chunks_mut(len);
        let mut ac_it = alpha_c[..n].chunks_mut(len);
        let mut tag_it = tag[..n].chunks_mut(len);
        let mut visc_it = pk_viscosity[..n].chunks_mut(len);
        // One chunk of every array per part.
        fn one<T>(it: &mut impl Iterator<Item = T>) -> T {
            it.next().expect("one chunk per part")
        }
        let parts = (0..n.div_ceil(len)).map(|c| {
            (
                c * len,
                pos_it.each_mut().map(one),
                vel_it.each_mut().map(one),
                one(&mut rho_it),
                one(&mut inv_it),
                one(&mut vol_it),
                one(&mut mass_it),
                one(&mut ac_it),
                one(&mut tag_it),
                one(&mut visc_it),
            )
        });
        run_parts(
            parts,
            |(k0, p, v, density, inv_density, volume, pk_mass, alpha_c, tag, pk_visc)| {
                vectors(k0, pos, p);
                vectors(k0, vel, v);
                let len = density.len();
                let (inv_density, volume, pk_mass) = (
                    &mut inv_density[..len],
                    &mut volume[..len],
                    &mut pk_mass[..len],
                );
                // What follows the order only (not the state) is stored
                // where the order changed (see `store_changed`).
                for j in 0..len {
                    let b = at(k0 + j);
                    let (r, m) = (rho[b], mass[b]);
                    density[j] = r;
                    inv_density[j] = 1.0 / r;
                    volume[j] = m / r;
                    store_changed(&mut pk_mass[j], m);
                }
                if let Some(visc) = fixed_viscosity {
                    for (j, out) in pk_visc[..len].iter_mut().enumerate() {
                        store_changed(out, visc[at(k0 + j)]);
                    }
                }
                let (alpha_c, tag) = (&mut alpha_c[..len], &mut tag[..len]);
                for j in 0..len {
                    let b = at(k0 + j);
                    let ph = phase[b];
                    store_changed(&mut alpha_c[j], alpha * ctx.phases.sound_speed[ph as usize]);
                    store_changed(&mut tag[j], tag_of(fluid(b), ph));
                }
            },
        );
        // A serial prefix count (see `keep_pool_awake`).
        keep_pool_awake(|| {
            let mut count = 0u32;
            for k in 0..n {
                store_changed(&mut fluid_before[k], count);
                count += (tag[k] >= 0.0) as u32;
            }
            store_changed(&mut fluid_before[n], count);
        });
    }
    lap(&mut prof.grid);
    // Whether any pair term is viscous (a viscous phase, or a rheology whose
    // viscosity follows the strain rate), unless the caller needs no
    // viscosities (the first evaluation of an implicit-viscosity step, whose
    // sweep has no laminar term and whose viscous solve reads the half
    // step's).
    let viscous = (ctx.any_viscosity || R::NEEDS_STRAIN_RATE) && viscous_pass;
    let strain_rate = R::NEEDS_STRAIN_RATE && viscous_pass;
    let mdbc_slip = match ctx.config.boundary {
        BoundaryModel::Mdbc { slip } => Some(slip),
        BoundaryModel::Dbc => None,
    };
    if let Some(slip) = mdbc_slip {
        // Boundary densities (and viscous-term velocities) from the fluid
        // around each ghost node (`mdbc.rs`), into the packed arrays; for
        // the boundary particles with a fluid neighbour in the last
        // evaluation (its neighbour counts, `previous` or the rates this
        // evaluation overwrites).
        let (ids, ghost, rest) = (ctx.id, ctx.wall_ghost, &ctx.phases.rest_density);
        let previous: &[Rates<D>] = previous.unwrap_or(&*rates);
        let counts_valid = *mdbc_counts_valid;
        let st = mdbc_pass(
            kernel,
            grid,
            pk,
            |k| ghost[ids[at(k)] as usize],
            |k| !counts_valid || previous[at(k)].neighbours > 0,
            |k| rest[phase[at(k)] as usize],
            rest,
            viscous.then_some(slip),
            mdbc_cell,
            visc_scratch,
            mdbc_fluid,
        );
        *mdbc_stats = mdbc_stats.merge(st);
        *mdbc_counts_valid = true;
        // Into the packed arrays, in parts (the state's boundary densities
        // are set from `mdbc_cell` after the evaluation).
        let len = part_len(n);
        let mdbc_cell = &*mdbc_cell;
        let Packed {
            density,
            inv_density,
            volume,
            mass: pk_mass,
            tag,
            ..
        } = &mut *pk;
        let parts = density[..n]
            .chunks_mut(len)
            .zip(inv_density[..n].chunks_mut(len))
            .zip(volume[..n].chunks_mut(len))
            .enumerate();
        let (pk_mass, tag) = (&*pk_mass, &*tag);
        run_parts(parts, |(c, ((rho, inv), vol))| {
            for (j, ((rho, inv), vol)) in rho.iter_mut().zip(inv).zip(vol).enumerate() {
                let k = c * len + j;
                if tag[k] < 0.0 {
                    let r = mdbc_cell[k];
                    *rho = r;
                    *inv = 1.0 / r;
                    *vol = pk_mass[k] / r;
                }
            }
        });
        lap(&mut prof.boundary);
        let Packed {
            pressure, density, ..
        } = &mut *pk;
        gather(pressure, n, |k| {
            let b = at(k);
            mats[phase[b] as usize].eos.pressure(density[k], chi[b])
        });
    } else {
        // In cell order; the rates pass copies it back to storage order.
        gather(&mut pk.pressure, n, |k| {
            let b = at(k);
            mats[phase[b] as usize].eos.pressure(rho[b], chi[b])
        });
    }
    lap(&mut prof.pressure);
    if viscous {
        // Under mDBC the pass above wrote the viscous-term velocities;
        // under DBC the no-slip velocity of Adami et al. (2012).
        if mdbc_slip.is_none() {
            viscous_velocity_pass(kernel, grid, pk, visc_scratch);
        }
        std::mem::swap(&mut pk.visc_vel, visc_scratch);
    }
    lap(&mut prof.boundary);
    if strain_rate {
        let load = velocity_gradients(kernel, grid, pk, gradients);
        prof.band_busy += load.busy;
        prof.band_capacity += load.capacity;
        let (gradients, pk_ro) = (&*gradients, &*pk);
        let (rank, bed) = (grid.rank(), &ctx.phases.unit_weight);
        let uses_fraction = &ctx.phases.volume_fraction;
        let lanes = pk_ro.lanes(n);
        let len = part_len(n);
        run_parts(viscosity.chunks_mut(len).enumerate(), |(c, chunk)| {
            for (j, out) in chunk.iter_mut().enumerate() {
                let a = c * len + j;
                *out = if fluid(a) {
                    let k = rank[a] as usize;
                    let d = gradients.strain_rate(k);
                    let ph = phase[a] as usize;
                    let mut state = RheologyState::from_strain_rate(strain_rate_magnitude(&d));
                    if R::NEEDS_PRESSURE {
                        // A bed phase's skeleton carries its overburden χ;
                        // a dry material's, its whole pressure.
                        state.pressure = pk_ro.pressure[k];
                        state.effective_pressure = if bed[ph].is_some() {
                            chi[a]
                        } else {
                            state.pressure
                        };
                    }
                    if uses_fraction[ph] {
                        state.volume_fraction = volume_fraction(kernel, grid, &lanes, k);
                    }
                    mats[ph].rheology.viscosity_in(&state)
                } else {
                    0.0
                };
            }
        });
    }
    // Otherwise the viscosity is fixed (set in `new`) and was packed with
    // the neighbour arrays, or 0 everywhere (no viscous phase), as both
    // arrays were allocated.
    let viscosity = &*viscosity;
    if strain_rate {
        gather(&mut pk.viscosity, n, |k| viscosity[at(k)]);
    }
    lap(&mut prof.viscosity);
    let h = kernel.smoothing_length();
    let prm = FluidParams {
        h,
        eta2: 0.01 * h * h,
        delta: ctx.config.density_diffusion.unwrap_or(0.0),
        xsph: ctx.config.xsph.unwrap_or(0.0),
        // The implicit viscous step takes the laminar term out of the sweep.
        any_viscosity: ctx.any_viscosity
            && matches!(ctx.config.viscous_step, ViscousStep::Explicit),
        gravity: ctx.gravity,
    };
    let pk = &*pk;
    let input = SweepInput {
        kernel,
        grid,
        pk,
        prm: &prm,
        rest_density: &ctx.phases.rest_density,
        sound_speed: &ctx.phases.sound_speed,
    };
    let load = match ctx.config.precision {
        Precision::F64 => sweep(&input, sums),
        Precision::F32 => sweep_f32(&input, single, sums),
    };
    prof.band_busy += load.busy;
    prof.band_capacity += load.capacity;
    let sums = &*sums;
    let rank = grid.rank();
    let gravity = ctx.gravity;
    let len = part_len(n);
    let parts = rates.chunks_mut(len).zip(pressure.chunks_mut(len));
    // Halo particles (a subdomain's copies of its neighbours' particles)
    // do not count for the time step: their owners' do.
    let halo = ctx.halo;
    let counted = |a: usize| halo.is_empty() || !halo[a];
    let stats = run_parts(parts.enumerate(), |(c, (chunk, pressure))| {
        let mut st = RateStats::NONE;
        for (j, (out, p)) in chunk.iter_mut().zip(pressure).enumerate() {
            let a = c * len + j;
            let k = rank[a] as usize;
            *p = pk.pressure[k];
            let finite;
            *out = if fluid(a) {
                let r = Rates::<D> {
                    acceleration: SVector::from_fn(|d, _| gravity[d] + sums.acc[d][k]),
                    density_rate: sums.drho[k],
                    // Without XSPH its sums are never written (zero).
                    xsph: if prm.xsph > 0.0 {
                        SVector::from_fn(|d, _| sums.xs[d][k] * prm.xsph)
                    } else {
                        SVector::zeros()
                    },
                    max_mu: sums.mu[k],
                    neighbours: sums.nb[k] as u32,
                };
                finite = r.density_rate.is_finite() && r.acceleration.iter().all(|v| v.is_finite());
                // |a|² here (no square root per particle); the root of
                // the largest is taken once, after the merge.
                let a2 = r.acceleration.norm_squared();
                if counted(a) {
                    if a2 > st.max_acceleration || st.max_acceleration_particle == usize::MAX {
                        st.max_acceleration = a2;
                        st.max_acceleration_particle = a;
                    }
                    st.max_mu = st.max_mu.max(r.max_mu);
                    st.max_nu = st.max_nu.max(viscosity[a] / rho[a]);
                }
                r
            } else {
                finite = sums.drho[k].is_finite();
                // Wall–fluid pairs evaluated from the wall count for
                // the acoustic time step too.
                if counted(a) {
                    st.max_mu = st.max_mu.max(sums.mu[k]);
                }
                Rates {
                    // Under mDBC the density comes from the ghost node,
                    // not from the continuity equation.
                    density_rate: if mdbc_slip.is_some() {
                        0.0
                    } else {
                        sums.drho[k]
                    },
                    max_mu: sums.mu[k],
                    neighbours: sums.nb[k] as u32,
                    ..Rates::default()
                }
            };
            if !finite && st.first_non_finite.is_none() {
                st.first_non_finite = Some(a);
            }
        }
        st
    })
    .into_iter()
    .flatten()
    .fold(RateStats::NONE, RateStats::merge);
    let stats = RateStats {
        max_acceleration: stats.max_acceleration.sqrt(),
        ..stats
    };
    lap(&mut prof.fluid);
    Ok(stats)
}

/// The volume fraction of the phase of the fluid particle at sorted index
/// `k` within its kernel support, `Σ_same V_b W_ab / Σ_fluid V_b W_ab`
/// (itself included, walls left out; Fourtakas & Rogers 2016): about 1
/// inside a bed, small for a grain lifted into water. Summed per particle
/// in the grid's fixed order (deterministic), for the phases whose law
/// reads it only.
fn volume_fraction<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &crate::forces::PackedRun<'_, D>,
    k: usize,
) -> f64 {
    let tag = pk.tag[k];
    let cell = grid.cell_coords(grid.cell_of()[grid.sorted()[k] as usize] as usize);
    // Without a fluid particle of another phase among the candidates, the
    // two sums are the same sum: the share is 1 exactly (most of a bed).
    let mut mixed = false;
    grid.for_each_segment_of_cell(&cell, |k0, k1, _| {
        mixed |= pk.tag[k0..k1].iter().any(|&t| t >= 0.0 && t != tag);
    });
    if !mixed {
        return 1.0;
    }
    let (mut own, mut all) = (0.0, 0.0);
    for_each_neighbour(grid, pk, k, true, |kb, _, r2| {
        let tb = pk.tag[kb];
        if tb >= 0.0 {
            let w = pk.volume[kb] * kernel.w(r2.sqrt());
            all += w;
            if tb == tag {
                own += w;
            }
        }
    });
    if all > 0.0 {
        own / all
    } else {
        1.0
    }
}
