//! Building a solver and replacing its particles: `new` and
//! `with_fluid_extent` (the configuration checks, the memory estimate against
//! the limit, the thread pool, the phase table, the grid with its slow axis and
//! band layers, the first evaluation), `with_density_filter`,
//! `replace_particles` (its checks; every per-particle array resized keeping
//! its allocation) and what a restored state needs before its next step.
//! Writes any field of the solver; the other rooms keep the array lengths
//! it sets (the integrators fit the scratch states to them).

use super::{
    FilterStats, MdbcState, PhaseTable, RateStats, SinglePrecision, Solver, StateBuf, StepProfile,
    Sums, TimeStepLimits,
};
use crate::config::{BoundaryModel, Precision, SolverConfig};
use crate::cost_log::CostLog;
use crate::error::SolverError;
use crate::filter::{DensityFilter, NoFilter};
use crate::footprint::solver_bytes_per_particle;
use crate::forces::{Packed, LANES};
use crate::grid::NeighbourGrid;
use crate::implicit_viscosity::ImplicitViscosity;
use crate::mdbc::{FluidArrays, MdbcStats};
use crate::memory::MemoryLimit;
use crate::overburden::Columns;
use crate::particles::{ParticleKind, Particles};
use crate::rates::Rates;
use crate::scene::Scene;
use crate::strain_rate::GradientSums;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

/// Bytes per particle of the shifting pass's scratch (0 while it is off).
pub(super) fn shift_bytes<const D: usize>(config: &SolverConfig) -> usize {
    if config.shifting.is_some() {
        super::shifting_pass::ShiftScratch::<D>::BYTES_PER_PARTICLE
    } else {
        0
    }
}

/// Bytes per particle of the kernel-gradient correction's matrices (`f64`,
/// and their `f32` copies in single precision; 0 while it is off).
pub(super) fn correction_bytes<const D: usize>(config: &SolverConfig) -> usize {
    if config.gradient_correction.is_some() {
        let single = if config.precision == Precision::F32 {
            4
        } else {
            0
        };
        crate::gradient_correction::components::<D>() * (8 + single)
    } else {
        0
    }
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
        if let Some(z) = &config.damping {
            if z.axis >= D {
                return Err(SolverError::InvalidConfig {
                    name: "damping.axis",
                    requirement: "an axis of the scene (below its dimension)",
                    value: z.axis as f64,
                });
            }
        }
        let support = kernel.support_radius();
        if support <= scene.particle_spacing {
            return Err(SolverError::InvalidConfig {
                name: "smoothing_length",
                requirement: "such that the support radius exceeds the particle spacing",
                value: kernel.smoothing_length(),
            });
        }
        check_periodic(&scene, support)?;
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
                (solver_bytes_per_particle::<D>(
                    mdbc,
                    R::NEEDS_STRAIN_RATE,
                    config.precision == Precision::F32,
                ) + shift_bytes::<D>(&config)
                    + correction_bytes::<D>(&config)) as f64,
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
        let corrected = config.gradient_correction.is_some();
        let scene_fluid_mass =
            super::removal::fluid_mass_by_phase(&scene.particles, scene.materials.len());
        let any_viscosity = scene
            .materials
            .iter()
            .any(|m| m.rheology.max_viscosity() > 0.0);
        // The sweep's bands cut the axis the fluid spans the most cells of
        // (3-D; see the grid's module doc).
        let mut slow = NeighbourGrid::widest_axis(&fluid_lo, &fluid_hi, support);
        if scene.periodic[slow] {
            // A periodic bands' axis makes one band: cut another if any.
            if let Some(d) = (0..D).rev().find(|&d| !scene.periodic[d]) {
                slow = d;
            }
        }
        let mut s = Self {
            kernel,
            grid: {
                let mut g = NeighbourGrid::with_periodic(
                    scene.domain_min,
                    scene.domain_max,
                    support,
                    scene.periodic,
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
            periodic: scene.periodic,
            spacing: scene.particle_spacing,
            gravity: scene.gravity,
            phases,
            any_viscosity,
            pressure: vec![0.0; n],
            overburden: vec![0.0; n],
            viscosity: vec![0.0; n],
            visc_scratch: std::array::from_fn(|_| vec![0.0; n + LANES]),
            packed: {
                let mut pk = Packed::new(n);
                if corrected {
                    pk.enable_correction(n);
                }
                pk
            },
            sums: Sums::new(n),
            single: if precision == Precision::F32 {
                SinglePrecision::new(n)
            } else {
                SinglePrecision::default()
            },
            correction_bands: Default::default(),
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
            advanced: None,
            removal: super::removal::Removal::new(&scene_fluid_mass),
            shifting: Default::default(),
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
            let rotates = s.motions.iter().any(|m| m.rotates());
            s.mdbc = MdbcState {
                ghost_rest: if rotates {
                    scene.wall_ghost.clone()
                } else {
                    Vec::new()
                },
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

    /// Replaces the density filter (default [`NoFilter`]).
    pub fn with_density_filter(mut self, filter: Box<dyn DensityFilter<D>>) -> Self {
        self.filter = filter;
        self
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
    pub(super) fn after_restore(&mut self) -> Result<(), crate::error::CheckpointError> {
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
    ///
    /// [`CellOrder::Id`]: crate::CellOrder::Id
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
        if let Some(sh) = self.config.shifting {
            if halo.iter().any(|&h| h) {
                // A halo particle's shift needs neighbours beyond the halo.
                return bad(
                    "shifting",
                    "off with halo particles (distributed runs): not treated",
                    sh.coefficient,
                );
            }
        }
        if let Some(gc) = self.config.gradient_correction {
            if halo.iter().any(|&h| h) {
                // A halo particle's L needs neighbours beyond the halo.
                return bad(
                    "gradient_correction",
                    "off with halo particles (distributed runs): not treated",
                    gc.lambda_identity,
                );
            }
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
        self.advanced = None;
        self.fit_arrays(n);
        self.rates.clear();
        self.rates.extend(neighbours.iter().map(|&nb| Rates {
            neighbours: nb,
            ..Rates::default()
        }));
        self.set_fixed_viscosity();
        Ok(())
    }

    /// Fits every per-particle array besides the particles to `n`
    /// particles, keeping its allocation (the values of the first
    /// `min(n, old)` entries kept): what a new particle count needs before
    /// the next evaluation.
    pub(super) fn fit_arrays(&mut self, n: usize) {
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
        self.rates.resize(n, Rates::default());
        self.rates_half.resize(n, Rates::default());
        self.half.resize(n);
        self.next.resize(n);
        if !self.mdbc.ghost.is_empty() {
            self.mdbc.cell_density.resize(n, 0.0);
        }
    }
}

/// Names of the per-axis refusals (`&'static str` for `InvalidConfig`).
const PERIODIC_LENGTH: [&str; 3] = [
    "periodic length along x",
    "periodic length along y",
    "periodic length along z",
];
const PERIODIC_WALL_GAP: [&str; 3] = [
    "periodic wall gap along x",
    "periodic wall gap along y",
    "periodic wall gap along z",
];

/// Refuses a periodic axis shorter than 3 support radii (the grid then
/// holds a cell twice in a particle's block) and one that a wall comes
/// within a support radius of without going on across it (its particles
/// would act through the periodic face on the fluid of the other side;
/// [`Scene::periodic_wall_gap`]).
fn check_periodic<E, R, const D: usize>(
    scene: &Scene<D, E, R>,
    support: f64,
) -> Result<(), SolverError> {
    for d in (0..D).filter(|&d| scene.periodic[d]) {
        let len = scene.domain_max[d] - scene.domain_min[d];
        if len < 3.0 * support {
            return Err(SolverError::InvalidConfig {
                name: PERIODIC_LENGTH[d.min(2)],
                requirement: "at least 3 kernel support radii (m)",
                value: len,
            });
        }
        let gap = scene.periodic_wall_gap[d];
        if gap < support {
            return Err(SolverError::InvalidConfig {
                name: PERIODIC_WALL_GAP[d.min(2)],
                requirement: "at least one kernel support radius from the periodic faces to a wall that does not go on across them (m)",
                value: gap,
            });
        }
    }
    Ok(())
}
