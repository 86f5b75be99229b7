//! Read-only accessors of the solver: the particles and their derived fields
//! (pressure, overburden, viscosity, rates, halo flags), the materials,
//! motions, kernel and configuration, the counters of the filter, mDBC and the
//! implicit viscous step, the time and step count, the profile and cost
//! windows, the per-particle bytes, and the pressure fitted at a point. Reads
//! the solver; writes nothing.

use super::{FilterStats, Solver, StepProfile, TimeStepLimits};
use crate::config::{Integrator, Precision, SolverConfig};
use crate::cost_log::CostWindow;
use crate::footprint::solver_bytes_per_particle;
use crate::implicit_viscosity::ImplicitViscosityStats;
use crate::material::Material;
use crate::mdbc::MdbcStats;
use crate::motion::Motion;
use crate::particles::Particles;
use crate::rates::Rates;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::sync::Arc;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// The position (m) particle `i` (storage index) gets at the end of
    /// the step [`advance_step`](Self::advance_step) computed, before it
    /// is committed; `None` when no step is advanced.
    pub fn advanced_position(&self, i: usize) -> Option<SVector<f64, D>> {
        self.advanced?;
        self.next.position.get(i).copied()
    }

    /// Halo flags in storage order (empty: no halo).
    pub fn halo(&self) -> &[bool] {
        &self.halo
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
    ///
    /// [`ViscousStep::Implicit`]: crate::ViscousStep::Implicit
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
    pub fn motions(&self) -> (&[Arc<dyn Motion<D>>], &[String]) {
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
        ) + super::construct::shift_bytes::<D>(&self.config)
            + super::construct::correction_bytes::<D>(&self.config)
    }

    /// Force evaluations per step of the configured integrator.
    pub fn evaluations_per_step(&self) -> usize {
        match self.config.integrator {
            Integrator::Symplectic => 2,
            Integrator::Verlet { .. } => 1,
        }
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
}
