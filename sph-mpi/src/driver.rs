//! The distributed driver: one [`Solver`] per rank on its slab and halo.

use crate::comm::{Comm, CommStats};
use crate::error::DistributedError;
use crate::record::{self, Set};
use crate::slabs::Slabs;
use nalgebra::SVector;
use sph_core::{
    BoundaryModel, CellOrder, DensityFilter, FirstRemoval, Integrator, LeavePolicy, Particles,
    PhaseGauges, RemovedParticles, Scene, Solver, SolverConfig, SolverError, ViscousStep,
};
use sph_eos::Eos;
use sph_io::vtk::{write_pvtu, write_vtu, PointData, PvdSeries};
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of a distributed run.
#[derive(Debug, Clone)]
pub struct DistributedOptions {
    /// Steps between two checks of the balance (0: the cuts never move).
    pub rebalance_interval: usize,
    /// The slabs are cut again when the largest rank holds more than
    /// `1 + imbalance` times the mean particle count (0.1: 10 % above).
    pub imbalance: f64,
    /// Check after every step that each particle has exactly one owner
    /// (an all-gather of every id: for tests and small runs).
    pub check_ownership: bool,
    /// Where each rank writes its last good state when a step fails
    /// (`last_good_<rank>.vtu`, tied by rank 0's `last_good.pvtu`).
    pub failure_dir: Option<PathBuf>,
    /// The halo width (m) instead of [`halo_width`]'s: for experiments (a
    /// narrower halo gives other bits than one domain).
    pub halo_width: Option<f64>,
}

impl Default for DistributedOptions {
    fn default() -> Self {
        Self {
            rebalance_interval: 20,
            imbalance: 0.1,
            check_ownership: false,
            failure_dir: None,
            halo_width: None,
        }
    }
}

/// The halo width (m) a step needs so that every rank's own particles see
/// complete neighbourhoods in every pass (see the crate doc): the support
/// radius `r_s` times the passes that read neighbours, plus the reach of
/// the mDBC ghost nodes (`ghost_reach`, m, 0 under DBC) per evaluation,
/// plus one `r_s` for the motion within a step.
pub fn halo_width(
    support_radius: f64,
    config: &SolverConfig,
    strain_rate: bool,
    volume_fraction: bool,
    filter: bool,
    ghost_reach: f64,
) -> f64 {
    let evaluations = match config.integrator {
        Integrator::Symplectic => 2.0,
        Integrator::Verlet { .. } => 1.0,
    };
    let mdbc = matches!(config.boundary, BoundaryModel::Mdbc { .. });
    let per_evaluation = support_radius
        * (1.0 + strain_rate as u8 as f64 + volume_fraction as u8 as f64)
        + if mdbc {
            support_radius + ghost_reach
        } else {
            0.0
        };
    evaluations * per_evaluation + support_radius * (1.0 + filter as u8 as f64)
}

/// Every particle of a distributed run, gathered and sorted by id.
#[derive(Debug, Clone)]
pub struct GlobalState<const D: usize> {
    /// The particles in id order.
    pub particles: Particles<D>,
}

/// A distributed run: this rank's solver, its own particles and halo, and
/// the slabs.
pub struct Distributed<K, E, R, C, const D: usize> {
    comm: C,
    solver: Solver<K, E, R, D>,
    own: Set<D>,
    /// Pressure of each own particle at the last evaluation (Pa).
    own_pressure: Vec<f64>,
    halo: Set<D>,
    slabs: Slabs,
    halo_width: f64,
    /// Particles at the start (ids `0..total`).
    total: usize,
    /// What the run has removed, over every rank (the same on each).
    removed: RemovedParticles,
    /// The ids removed so far, ascending.
    removed_ids: Vec<u32>,
    domain: (SVector<f64, D>, SVector<f64, D>),
    spacing: f64,
    options: DistributedOptions,
    stats: CommStats,
    series: Option<PvdSeries>,
    frames_written: usize,
}

impl<K: Kernel<D>, E: Eos, R: Rheology, C: Comm, const D: usize> Distributed<K, E, R, C, D> {
    /// Starts a distributed run of `scene` (the whole scene, built alike on
    /// every rank): cuts the slabs, keeps this rank's particles and halo,
    /// and builds its solver with `config`, in which the driver sets
    /// [`CellOrder::Id`] and a reorder every step (see the crate doc).
    pub fn new(
        scene: Scene<D, E, R>,
        kernel: K,
        mut config: SolverConfig,
        filter: Option<Box<dyn DensityFilter<D>>>,
        comm: C,
        options: DistributedOptions,
    ) -> Result<Self, DistributedError> {
        let rank = comm.rank();
        if scene.periodic.iter().any(|&p| p) {
            // Neither the slabs nor their halos wrap, along the cut axis or
            // across it.
            const AXES: [&str; 3] = ["x", "y", "z"];
            let axes: Vec<&str> = (0..D)
                .filter(|&d| scene.periodic[d])
                .map(|d| AXES[d.min(2)])
                .collect();
            return Err(DistributedError::Unsupported {
                name: "periodic",
                requirement: "no periodic axis (slabs and halos do not wrap)",
                value: format!("{axes:?}"),
            });
        }
        if !matches!(config.viscous_step, ViscousStep::Explicit) {
            return Err(DistributedError::Unsupported {
                name: "viscous_step",
                requirement: "Explicit (the implicit step solves one system over the domain)",
                value: format!("{:?}", config.viscous_step),
            });
        }
        if !(options.imbalance.is_finite() && options.imbalance >= 0.0) {
            return Err(DistributedError::Unsupported {
                name: "imbalance",
                requirement: "a finite share >= 0",
                value: options.imbalance.to_string(),
            });
        }
        config.cell_order = CellOrder::Id;
        config.reorder_interval = 1;
        // The longest horizontal axis (gravity along the last one).
        let len = scene.domain_max - scene.domain_min;
        let axis = (0..D.saturating_sub(1).max(1))
            .max_by(|&a, &b| len[a].total_cmp(&len[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        let ghost_reach = scene
            .wall_ghost
            .iter()
            .map(|g| g.norm())
            .fold(0.0, f64::max);
        let width = options.halo_width.unwrap_or_else(|| {
            halo_width(
                kernel.support_radius(),
                &config,
                R::NEEDS_STRAIN_RATE,
                scene
                    .materials
                    .iter()
                    .any(|m| m.rheology.uses_volume_fraction()),
                filter.as_ref().is_some_and(|f| f.interval().is_some()),
                ghost_reach,
            )
        });
        let p = &scene.particles;
        let coords: Vec<f64> = p.position.iter().map(|x| x[axis]).collect();
        let slabs = Slabs::balanced(axis, comm.size(), &coords);
        let (mut fluid_lo, mut fluid_hi) = (scene.domain_max, scene.domain_min);
        for (x, kind) in p.position.iter().zip(&p.kind) {
            if kind.is_fluid() {
                fluid_lo = fluid_lo.inf(x);
                fluid_hi = fluid_hi.sup(x);
            }
        }
        // This rank's own particles, then its halo, in the scene's order.
        let (mut own, mut halo) = (Set::<D>::default(), Set::<D>::default());
        for (i, &x) in coords.iter().enumerate() {
            if slabs.owner(x) == rank {
                own.push_from(p, i, 0);
            } else if slabs.near(rank, x, width) {
                halo.push_from(p, i, 0);
            }
        }
        let n_own = own.len();
        let mut local = own;
        local.append(&halo);
        let total = p.len();
        let removed = RemovedParticles::none_of(p, scene.materials.len());
        let domain = (scene.domain_min, scene.domain_max);
        let spacing = scene.particle_spacing;
        let part = Scene {
            particles: local.particles,
            ..scene
        };
        let solver_err = |source| DistributedError::Solver { rank, source };
        let mut solver = Solver::with_fluid_extent(part, kernel, config, (fluid_lo, fluid_hi))
            .map_err(solver_err)?;
        if let Some(f) = filter {
            solver = solver.with_density_filter(f);
        }
        // The first evaluation's neighbour counts are exact for the own
        // particles: keep those, and take the halo's from their owners.
        let flags = (0..solver.particles().len()).map(|i| i >= n_own).collect();
        let counts: Vec<u32> = solver.rates().iter().map(|r| r.neighbours).collect();
        let parts = solver.particles().clone();
        solver
            .replace_particles(parts, flags, &counts)
            .map_err(solver_err)?;
        let mut run = Self {
            comm,
            solver,
            own: Set::default(),
            own_pressure: Vec::new(),
            halo: Set::default(),
            slabs,
            halo_width: width,
            total,
            removed,
            removed_ids: Vec::new(),
            domain,
            spacing,
            options,
            stats: CommStats::default(),
            series: None,
            frames_written: 0,
        };
        run.extract_own();
        run.exchange();
        Ok(run)
    }

    /// Advances every rank by one step with the smallest time step over
    /// the ranks; returns it (s). On a failure anywhere every rank returns
    /// [`DistributedError::Stopped`] and its state is the one before the
    /// step (written to [`DistributedOptions::failure_dir`] if set).
    pub fn step(&mut self) -> Result<f64, DistributedError> {
        self.step_capped(f64::INFINITY)
    }

    /// As [`step`](Self::step), with the time step at most `cap` (s).
    fn step_capped(&mut self, cap: f64) -> Result<f64, DistributedError> {
        let (step, time) = (self.solver.steps(), self.solver.time());
        // The own set moves into the solver (no copy); on a failure the
        // solver's own particles are still the state before the step.
        let n_own = self.own.len();
        let mut local = std::mem::take(&mut self.own);
        local.reserve(self.halo.len());
        local.append(&self.halo);
        let flags = (0..local.len()).map(|i| i >= n_own).collect();
        let replaced = self
            .solver
            .replace_particles(local.particles, flags, &local.neighbours);
        let begun = replaced.and_then(|_| self.solver.begin_step());
        let code = begun.as_ref().map_or(-1.0, |&dt| dt);
        let codes = self.timed(|c| c.gather_f64(code));
        if codes.iter().any(|&c| c.is_nan() || c <= 0.0) {
            return Err(self.fail(step, time, begun.err().map(|e| e.to_string())));
        }
        let dt = codes.into_iter().fold(cap, f64::min);
        let advanced = self.solver.advance_step(dt);
        // One all-gather: whether the step failed, and the own particles it
        // would remove (id, phase, mass, position at the step's end).
        let mut bytes = vec![advanced.is_err() as u8];
        if advanced.is_ok() {
            let (p, halo) = (self.solver.particles(), self.solver.halo());
            for &i in self.solver.leaving() {
                let i = i as usize;
                if halo.is_empty() || !halo[i] {
                    bytes.extend_from_slice(&p.id[i].to_le_bytes());
                    bytes.extend_from_slice(&(p.phase[i] as u32).to_le_bytes());
                    bytes.extend_from_slice(&p.mass[i].to_le_bytes());
                    let x = self.solver.advanced_position(i).unwrap_or(p.position[i]);
                    for d in 0..D {
                        bytes.extend_from_slice(&x[d].to_le_bytes());
                    }
                }
            }
        }
        let all = self.timed(|c| c.all_gather(&bytes));
        if all.iter().any(|b| b.first() != Some(&0)) {
            return Err(self.fail(step, time, advanced.err().map(|e| e.to_string())));
        }
        if let Err(message) = self.count_removals(&all, step, time, dt) {
            return Err(self.fail(step, time, message));
        }
        if let Err(e) = self.solver.commit_step() {
            return Err(DistributedError::Solver {
                rank: self.comm.rank(),
                source: e,
            });
        }
        self.extract_own();
        let interval = self.options.rebalance_interval as u64;
        if interval > 0 && self.solver.steps() % interval == 0 {
            self.rebalance();
        }
        self.exchange();
        if self.options.check_ownership {
            self.check_ownership()?;
        }
        Ok(dt)
    }

    /// Adds the removals every rank gathered (`all`: per rank, a flag
    /// byte, then records of id, phase and mass) to the run's counters, in
    /// id order as one domain adds them. `Err` with the limit's message on
    /// the rank holding the lowest id (none on the others) if they pass
    /// the policy's limit; the counters are then unchanged.
    fn count_removals(
        &mut self,
        all: &[Vec<u8>],
        step: u64,
        time: f64,
        dt: f64,
    ) -> Result<(), Option<String>> {
        let size = 16 + 8 * D;
        let mut leavers: Vec<(u32, usize, f64, usize, Vec<f64>)> = Vec::new();
        for (rank, b) in all.iter().enumerate() {
            for r in b[1..].chunks_exact(size) {
                let f = |k: usize| f64::from_le_bytes(r[k..k + 8].try_into().expect("8 bytes"));
                let id = u32::from_le_bytes(r[0..4].try_into().expect("4 bytes"));
                let phase = u32::from_le_bytes(r[4..8].try_into().expect("4 bytes")) as usize;
                let x = (0..D).map(|d| f(16 + 8 * d)).collect();
                leavers.push((id, phase, f(8), rank, x));
            }
        }
        if leavers.is_empty() {
            return Ok(());
        }
        leavers.sort_unstable_by_key(|l| l.0);
        let mut next = self.removed.clone();
        for &(_, phase, mass, _, _) in &leavers {
            next.count[phase] += 1;
            next.mass[phase] += mass;
        }
        if let LeavePolicy::Remove {
            max_removed_fraction: f,
        } = self.solver.config().leave_domain
        {
            if let Some(k) = next.over_limit(f) {
                let m0 = next.initial_mass[k];
                let e = SolverError::RemovedMassLimit {
                    step,
                    time,
                    phase: k,
                    count: next.count[k],
                    removed: next.mass[k],
                    share_percent: if m0 > 0.0 {
                        100.0 * next.mass[k] / m0
                    } else {
                        0.0
                    },
                    limit_percent: 100.0 * f,
                };
                let first_rank = leavers[0].3;
                return Err((first_rank == self.comm.rank()).then(|| e.to_string()));
            }
        }
        if next.first.is_none() {
            let (id, phase, _, _, position) = leavers[0].clone();
            next.first = Some(FirstRemoval {
                id,
                phase,
                step: step + 1,
                time: time + dt,
                position,
            });
        }
        self.removed = next;
        self.removed_ids.extend(leavers.iter().map(|l| l.0));
        self.removed_ids.sort_unstable();
        Ok(())
    }

    /// What the run has removed so far, over every rank (see
    /// [`LeavePolicy::Remove`]).
    pub fn removed(&self) -> &RemovedParticles {
        &self.removed
    }

    /// One step, shortened if needed so as not to pass the time `t` (s),
    /// as [`Solver::run_until`] shortens its last step.
    pub fn step_towards(&mut self, t: f64) -> Result<f64, DistributedError> {
        self.step_capped(t - self.time())
    }

    /// Steps until `t_end` (s), the last step shortened to land on it.
    pub fn run_until(&mut self, t_end: f64) -> Result<(), DistributedError> {
        while self.time() < t_end * (1.0 - 1e-12) {
            self.step_capped(t_end - self.time())?;
        }
        Ok(())
    }

    /// Runs `f` on the communicator and counts its time as waiting.
    fn timed<T>(&mut self, f: impl FnOnce(&C) -> T) -> T {
        let start = Instant::now();
        let r = f(&self.comm);
        self.stats.wait += start.elapsed().as_secs_f64();
        r
    }

    /// Every rank's error message (empty where it succeeded), the stop
    /// error for all, and the last good state written.
    fn fail(&mut self, step: u64, time: f64, local: Option<String>) -> DistributedError {
        let messages = self.comm.all_gather(local.unwrap_or_default().as_bytes());
        let (rank, message) = messages
            .iter()
            .enumerate()
            .find(|(_, m)| !m.is_empty())
            .map(|(r, m)| (r, String::from_utf8_lossy(m).into_owned()))
            .unwrap_or((0, "unknown failure".into()));
        // The solver's own particles: the state before the failed step (a
        // step writes its new state only once every check passed).
        self.extract_own();
        if let Some(dir) = self.options.failure_dir.clone() {
            if let Err(e) = self.write_own(&dir, "last_good") {
                return e;
            }
        }
        DistributedError::Stopped {
            step,
            time,
            rank,
            message,
        }
    }

    /// The own particles' state after the step, from the solver.
    fn extract_own(&mut self) {
        let (p, halo, rates, pressure) = (
            self.solver.particles(),
            self.solver.halo(),
            self.solver.rates(),
            self.solver.pressure(),
        );
        let mine = |i: usize| halo.is_empty() || !halo[i];
        let counts: Vec<u32> = rates.iter().map(|r| r.neighbours).collect();
        let mut own = Set::with_capacity(self.own.len() + 64);
        own.extend_where(p, &counts, mine);
        self.own_pressure.clear();
        self.own_pressure
            .extend((0..p.len()).filter(|&i| mine(i)).map(|i| pressure[i]));
        self.own = own;
    }

    /// Migration and halo in one all-to-all (see the crate doc).
    fn exchange(&mut self) {
        let (me, size) = (self.comm.rank(), self.comm.size());
        let (axis, w) = (self.slabs.axis, self.halo_width);
        let mut send = vec![Vec::new(); size];
        let mut halo = Set::<D>::with_capacity(self.halo.len() + 64);
        let mut stays = vec![false; self.own.len()];
        for i in 0..self.own.len() {
            let x = self.own.particles.position[i][axis];
            let owner = self.slabs.owner(x);
            let (first, last) = (self.slabs.owner(x - w), self.slabs.owner(x + w));
            for s in first.min(owner)..=last.max(owner) {
                if s == owner {
                    if s == me {
                        stays[i] = true;
                    } else {
                        record::encode(&self.own, i, true, self.own_pressure[i], &mut send[s]);
                    }
                } else if self.slabs.near(s, x, w) {
                    if s == me {
                        halo.push_from(&self.own.particles, i, self.own.neighbours[i]);
                    } else {
                        record::encode(&self.own, i, false, 0.0, &mut send[s]);
                    }
                }
            }
        }
        // Most steps no particle leaves: the own set is kept as it is.
        let (mut own, mut pressure) = if stays.iter().all(|&k| k) {
            (
                std::mem::take(&mut self.own),
                std::mem::take(&mut self.own_pressure),
            )
        } else {
            let mut own = Set::<D>::with_capacity(self.own.len() + 64);
            own.extend_where(&self.own.particles, &self.own.neighbours, |i| stays[i]);
            let pressure = (0..stays.len())
                .filter(|&i| stays[i])
                .map(|i| self.own_pressure[i])
                .collect();
            (own, pressure)
        };
        let sent: usize = send.iter().map(Vec::len).sum();
        self.stats.bytes_sent += sent as u64;
        self.stats.records_sent += (sent / record::record_bytes(D)) as u64;
        let recv = self.timed(|c| c.all_to_all(send));
        for bytes in &recv {
            record::decode(bytes, &mut own, &mut pressure, &mut halo);
        }
        debug_assert_eq!(pressure.len(), own.len());
        self.own = own;
        self.own_pressure = pressure;
        self.halo = halo;
    }

    /// Cuts the slabs again when the largest rank holds more than
    /// `1 + imbalance` times the mean, from the summed histogram of the
    /// particles along the axis in bins of half a spacing.
    fn rebalance(&mut self) {
        let n = self.own.len() as u64;
        let counts = self.timed(|c| c.gather_u64(n));
        let size = counts.len();
        let max = counts.iter().copied().max().unwrap_or(0) as f64;
        let mean = (self.total - self.removed_ids.len()) as f64 / size as f64;
        if size < 2 || max <= (1.0 + self.options.imbalance) * mean {
            return;
        }
        let axis = self.slabs.axis;
        let (lo, hi) = (self.domain.0[axis], self.domain.1[axis]);
        let bins = (((hi - lo) / (0.5 * self.spacing)).ceil() as usize).clamp(1, 1 << 22);
        let mut hist = vec![0u64; bins];
        for x in &self.own.particles.position {
            let b = (((x[axis] - lo) / (hi - lo)) * bins as f64).floor();
            hist[(b.max(0.0) as usize).min(bins - 1)] += 1;
        }
        let bytes: Vec<u8> = hist.iter().flat_map(|c| c.to_le_bytes()).collect();
        let all = self.timed(|c| c.all_gather(&bytes));
        let mut sum = vec![0u64; bins];
        for b in &all {
            for (s, c) in sum.iter_mut().zip(b.chunks_exact(8)) {
                *s += u64::from_le_bytes(c.try_into().expect("8 bytes"));
            }
        }
        self.slabs = Slabs::from_histogram(axis, size, lo, hi, &sum);
        self.stats.rebalances += 1;
    }

    /// Checks that every particle id `0..total` has exactly one owner, and
    /// a removed one none.
    pub fn check_ownership(&mut self) -> Result<(), DistributedError> {
        let bytes: Vec<u8> = self
            .own
            .particles
            .id
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let all = self.timed(|c| c.all_gather(&bytes));
        let mut holders = vec![0usize; self.total];
        for b in &all {
            for c in b.chunks_exact(4) {
                let id = u32::from_le_bytes(c.try_into().expect("4 bytes")) as usize;
                match holders.get_mut(id) {
                    Some(h) => *h += 1,
                    None => {
                        return Err(DistributedError::Ownership {
                            step: self.solver.steps(),
                            id: id as u32,
                            holders: 1,
                            expected: 0,
                        })
                    }
                }
            }
        }
        let expected =
            |id: usize| usize::from(self.removed_ids.binary_search(&(id as u32)).is_err());
        match (0..holders.len()).find(|&id| holders[id] != expected(id)) {
            Some(id) => Err(DistributedError::Ownership {
                step: self.solver.steps(),
                id: id as u32,
                holders: holders[id],
                expected: expected(id),
            }),
            None => Ok(()),
        }
    }

    /// Every particle, gathered on every rank and sorted by id.
    pub fn global_state(&mut self) -> GlobalState<D> {
        let mut bytes = Vec::with_capacity(self.own.len() * record::record_bytes(D));
        for i in 0..self.own.len() {
            record::encode(&self.own, i, true, self.own_pressure[i], &mut bytes);
        }
        let all = self.timed(|c| c.all_gather(&bytes));
        let (mut set, mut none) = (Set::<D>::default(), Set::<D>::default());
        for b in &all {
            record::decode(b, &mut set, &mut Vec::new(), &mut none);
        }
        let mut order: Vec<u32> = (0..set.len() as u32).collect();
        order.sort_unstable_by_key(|&i| set.particles.id[i as usize]);
        set.particles.permute(&order);
        GlobalState {
            particles: set.particles,
        }
    }

    /// The leading edge of the fluid along x (m): the largest x of a fluid
    /// particle over the ranks (exact: a maximum).
    pub fn front(&self) -> f64 {
        let p = &self.own.particles;
        let local = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.position[i][0])
            .fold(f64::NEG_INFINITY, f64::max);
        self.comm.max_f64(local)
    }

    /// `f` of the solver on the rank that owns the coordinate `x` along
    /// the slabs' axis, on every rank. A gauge that reads the particles
    /// within a support radius of a point on that rank's slab sees them
    /// all, in the whole domain's order (the halo reaches one support
    /// radius beyond what the step needs): the same bits as on one domain.
    pub fn probe(&self, x: f64, f: impl FnOnce(&Solver<K, E, R, D>) -> f64) -> f64 {
        let owner = self.slabs.owner(x);
        let mine = if owner == self.comm.rank() {
            f(&self.solver)
        } else {
            f64::NAN
        };
        self.comm.gather_f64(mine)[owner]
    }

    /// The water level at `x` (m, first axis), as
    /// [`Solver::level_at`] reads it on one domain (a wave probe).
    pub fn level_at(&self, x: f64) -> f64 {
        let point_axis = if self.slabs.axis == 0 {
            x
        } else {
            0.5 * (self.domain.0[self.slabs.axis] + self.domain.1[self.slabs.axis])
        };
        self.probe(point_axis, |s| s.level_at(x))
    }

    /// The pressure at `point` (Pa), as [`Solver::pressure_at`] reads it
    /// (Shepard mean of the fluid around it; NaN where there is none).
    pub fn pressure_at(&self, point: &SVector<f64, D>) -> f64 {
        self.probe(point[self.slabs.axis], |s| {
            s.pressure_at(point).unwrap_or(f64::NAN)
        })
    }

    /// Gauges of every phase over the ranks: front and highest point of
    /// the fluid with at least `gauge_min_neighbours` neighbours (maxima:
    /// exact), particle count, and mass and kinetic energy summed exactly
    /// ([`exact_sum`](Self::exact_sum)), so that they are the same bits on
    /// any number of ranks. The masses are conserved exactly.
    pub fn phase_gauges(&self) -> Vec<PhaseGauges> {
        let p = &self.own.particles;
        let phases = self.solver.materials().len();
        let min_nb = self.solver.config().gauge_min_neighbours as u32;
        let half = 0.5 * self.spacing;
        let z = D - 1;
        (0..phases)
            .map(|phase| {
                let mine: Vec<usize> = (0..p.len())
                    .filter(|&i| p.kind[i].is_fluid() && p.phase[i] as usize == phase)
                    .collect();
                let counted = || {
                    mine.iter()
                        .copied()
                        .filter(|&i| self.own.neighbours[i] >= min_nb)
                };
                let front = counted()
                    .map(|i| p.position[i][0] + half)
                    .fold(f64::NEG_INFINITY, f64::max);
                let top = counted()
                    .map(|i| p.position[i][z] + half)
                    .fold(f64::NEG_INFINITY, f64::max);
                let (front, top) = (self.comm.max_f64(front), self.comm.max_f64(top));
                let mass: Vec<f64> = mine.iter().map(|&i| p.mass[i]).collect();
                let energy: Vec<f64> = mine
                    .iter()
                    .map(|&i| 0.5 * p.mass[i] * p.velocity[i].norm_squared())
                    .collect();
                let none = front == f64::NEG_INFINITY;
                PhaseGauges {
                    front_x: if none { f64::NAN } else { front },
                    max_height: if none { f64::NAN } else { top },
                    kinetic_energy: self.exact_sum(&energy),
                    mass: self.exact_sum(&mass),
                    particles: self.comm.sum_u64(mine.len() as u64) as usize,
                }
            })
            .collect()
    }

    /// The sum over the ranks of every rank's `values`, the same bits
    /// whatever the ranks and the order: each value is rounded to a
    /// multiple of 2^−S, with S set by the largest |value| over the ranks
    /// so that the sum of all of them fits in 124 bits, and the integers
    /// are summed (an integer sum does not depend on its order). The
    /// rounding keeps at least 124 − log2(count) bits below the largest
    /// value, so the result is the exact sum to about 2^−(124 − log2 N)
    /// of it; then rounded once to `f64`. NaN when a value is not finite.
    pub fn exact_sum(&self, values: &[f64]) -> f64 {
        let local = values.iter().fold(0.0f64, |m, v| {
            if m.is_nan() || !v.is_finite() {
                f64::NAN
            } else {
                m.max(v.abs())
            }
        });
        let maxima = self.comm.gather_f64(local);
        let count = self.comm.sum_u64(values.len() as u64).max(1);
        if maxima.iter().any(|m| m.is_nan()) {
            return f64::NAN;
        }
        let largest = maxima.into_iter().fold(0.0, f64::max);
        if largest == 0.0 {
            return 0.0;
        }
        // 2^e > largest; the sum stays below 2^(e + log2 count) ≤ 2^124·2^−S.
        let e = largest.log2().floor() as i32 + 1;
        let bits = 64 - count.leading_zeros() as i32;
        let scale_exp = 124 - e - bits;
        let scale = 2f64.powi(scale_exp.clamp(-1000, 1000));
        let local: i128 = values.iter().map(|&v| (v * scale).round() as i128).sum();
        let all = self.comm.all_gather(&local.to_le_bytes());
        let total: i128 = all
            .iter()
            .map(|b| i128::from_le_bytes(b[..16].try_into().expect("16 bytes")))
            .sum();
        total as f64 / scale
    }

    /// Writes this rank's own particles as `<base>_<rank>.vtu` in `dir`, and
    /// on rank 0 the `<base>.pvtu` that ties the ranks' pieces.
    fn write_own(&mut self, dir: &Path, base: &str) -> Result<(), DistributedError> {
        let rank = self.comm.rank();
        let io = |source| DistributedError::Io { rank, source };
        sph_io::writable_dir(dir).map_err(io)?;
        let p = &self.own.particles;
        let pad = |v: &SVector<f64, D>| std::array::from_fn(|d| if d < D { v[d] } else { 0.0 });
        let positions: Vec<[f64; 3]> = p.position.iter().map(pad).collect();
        let velocity: Vec<[f64; 3]> = p.velocity.iter().map(pad).collect();
        let id: Vec<u32> = p.id.clone();
        let kind: Vec<u32> = p.kind.iter().map(|&k| k as u32).collect();
        let ranks = vec![rank as u32; p.len()];
        let data = [
            PointData::Vector {
                name: "velocity",
                values: &velocity,
            },
            PointData::Scalar {
                name: "density",
                values: &p.density,
            },
            PointData::Scalar {
                name: "pressure",
                values: &self.own_pressure,
            },
            PointData::ScalarU32 {
                name: "id",
                values: &id,
            },
            PointData::ScalarU32 {
                name: "kind",
                values: &kind,
            },
            PointData::ScalarU32 {
                name: "rank",
                values: &ranks,
            },
        ];
        let piece = |r: usize| format!("{base}_{r:04}.vtu");
        let written = write_vtu(&dir.join(piece(rank)), &positions, &data).map_err(io);
        // Every rank's piece is on disk before rank 0 points to them.
        let ok = self.comm.gather_u64(written.is_ok() as u64);
        written?;
        if rank == 0 && ok.iter().all(|&o| o == 1) {
            let pieces: Vec<String> = (0..self.comm.size()).map(piece).collect();
            write_pvtu(&dir.join(format!("{base}.pvtu")), &pieces, &data).map_err(io)?;
        }
        Ok(())
    }

    /// Writes frame `frame` of the series `<base>` in `dir`: every rank its
    /// piece, rank 0 the `.pvtu` and the `.pvd` that lists the frames.
    pub fn write_frame(&mut self, dir: &Path, base: &str) -> Result<(), DistributedError> {
        let rank = self.comm.rank();
        let io = |source| DistributedError::Io { rank, source };
        if self.series.is_none() && rank == 0 {
            self.series = Some(PvdSeries::new(dir, base).map_err(io)?);
        }
        let frame = self.frames_written;
        let name = format!("{base}_{frame:05}");
        self.write_own(dir, &name)?;
        self.frames_written += 1;
        let time = self.solver.time();
        if let Some(series) = self.series.as_mut() {
            series
                .add_frame_file(time, &format!("{name}.pvtu"))
                .map_err(io)?;
        }
        Ok(())
    }

    /// This rank's solver (its particles are its own and its halo).
    pub fn solver(&self) -> &Solver<K, E, R, D> {
        &self.solver
    }

    /// The communicator.
    pub fn comm(&self) -> &C {
        &self.comm
    }

    /// The slabs now.
    pub fn slabs(&self) -> &Slabs {
        &self.slabs
    }

    /// The halo width (m).
    pub fn halo_width(&self) -> f64 {
        self.halo_width
    }

    /// Number of own particles on this rank.
    pub fn own_len(&self) -> usize {
        self.own.len()
    }

    /// Number of halo particles on this rank.
    pub fn halo_len(&self) -> usize {
        self.halo.len()
    }

    /// Number of particles over all ranks now (those at the start less
    /// those removed).
    pub fn total(&self) -> usize {
        self.total - self.removed_ids.len()
    }

    /// Simulated time (s), the same on every rank.
    pub fn time(&self) -> f64 {
        self.solver.time()
    }

    /// Steps taken, the same on every rank.
    pub fn steps(&self) -> u64 {
        self.solver.steps()
    }

    /// What this rank sent and waited for so far.
    pub fn stats(&self) -> CommStats {
        self.stats
    }

    /// Forces particle `id`'s velocity (m/s) if this rank owns it (for
    /// tests of the stop on every rank); returns whether it did.
    pub fn set_velocity(&mut self, id: u32, velocity: SVector<f64, D>) -> bool {
        match self.own.particles.id.iter().position(|&i| i == id) {
            Some(i) => {
                self.own.particles.velocity[i] = velocity;
                true
            }
            None => false,
        }
    }
}
