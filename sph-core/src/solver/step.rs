//! The step and its time step: `step`, `begin_step` and `finish_step` (a
//! distributed run takes the smallest time step over its subdomains between
//! them), `run_until` and `run_until_break`, the solver's thread pool the
//! passes run in (`in_pool`), the time step from the last evaluation's
//! reductions with its limits (`time_step`), and the commit of the next state.
//! Writes the time, the step count, the limits, the pending step, the wall
//! time and the cost log (and `max_dt` for the length of a `run_until`
//! step); the particle state only by swapping the next state in. The passes
//! it calls (reorder, filter, evaluation, integrators, shifting) are in
//! their rooms. With [`SolverConfig::shifting`](crate::SolverConfig::shifting) set, the shift
//! comes after the integrator (and its implicit viscous step) and the check
//! of the next state, is checked in turn, and is committed with it.

use super::{Advanced, Pending, Solver, TimeStepLimits};
use crate::config::{Integrator, ViscousStep};
use crate::error::SolverError;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::ops::ControlFlow;
use std::time::Instant;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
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

    /// Runs `f` inside the solver's own thread pool, if it has one, or else
    /// on a worker of rayon's global pool: the passes of a step then fork
    /// from a worker, instead of each handing its work over from the
    /// calling thread and waiting for it (2 % of `dam_break_bed`'s time).
    pub(super) fn in_pool<T: Send>(&mut self, f: impl FnOnce(&mut Self) -> T + Send) -> T {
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
        self.advanced = None;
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
    /// zero. The same as [`advance_step`](Self::advance_step), the check of
    /// the removed-mass limit, then [`commit_step`](Self::commit_step).
    pub fn finish_step(&mut self, dt: f64) -> Result<f64, SolverError> {
        self.advance_step(dt)?;
        if let Err(e) = self.check_removed_limit() {
            self.advanced = None;
            return Err(e);
        }
        self.commit_step()
    }

    /// The integration of the step that [`begin_step`](Self::begin_step)
    /// began, with the time step `dt` (s), up to the state it would commit:
    /// the next state is computed and checked, and (under
    /// [`LeavePolicy::Remove`](crate::LeavePolicy::Remove)) the particles
    /// it would remove are found ([`leaving`](Self::leaving)); nothing is
    /// committed. [`commit_step`](Self::commit_step) then commits it. A
    /// distributed run decides between the two (the removed-mass limit over
    /// its subdomains); the limit of this solver's own policy is not
    /// checked here. On an error the state is the one before the step.
    pub fn advance_step(&mut self, dt: f64) -> Result<(), SolverError> {
        self.advanced = None;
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
        let result = self.in_pool(|s| s.advance_inner(dt));
        let wall = start.elapsed().as_secs_f64();
        self.wall_time += wall;
        result?;
        self.advanced = Some(Advanced { begun, dt, wall });
        Ok(())
    }

    /// Commits the step [`advance_step`](Self::advance_step) computed: the
    /// next state becomes current, the time and step count move on, and the
    /// particles it found leaving are taken out and counted. Returns the
    /// time step (s).
    pub fn commit_step(&mut self) -> Result<f64, SolverError> {
        let Some(adv) = self.advanced.take() else {
            return Err(SolverError::InvalidConfig {
                name: "commit_step",
                requirement: "called once after a successful advance_step",
                value: f64::NAN,
            });
        };
        let start = Instant::now();
        self.in_pool(|s| s.commit_inner(adv.dt));
        let wall = start.elapsed().as_secs_f64();
        self.wall_time += wall;
        let begun = adv.begun;
        self.cost.record(
            self.time,
            begun.wall + adv.wall + wall,
            self.profile.band_busy - begun.busy,
            self.profile.band_capacity - begun.capacity,
        );
        Ok(adv.dt)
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
        self.advance_inner(dt)?;
        // Checked before anything is committed.
        self.check_removed_limit()?;
        self.commit_inner(dt);
        Ok(dt)
    }

    /// The next state, checked, and the particles it would remove.
    fn advance_inner(&mut self, dt: f64) -> Result<(), SolverError> {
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
        // Particle shifting: on the checked next state, checked again.
        if let Some(sh) = self.config.shifting {
            self.shift_next(sh, dt)?;
            self.validate_next()?;
        }
        // The damping zone's relaxation of the new velocities.
        if let Some(z) = self.config.damping {
            self.damp_next(&z, dt);
        }
        // Fluid particles out of the domain (under removal).
        self.find_leaving();
        Ok(())
    }

    /// The next state becomes current; the leaving particles are taken out.
    fn commit_inner(&mut self, dt: f64) {
        let shifting = self.config.shifting;
        let p = &mut self.particles;
        if matches!(self.config.integrator, Integrator::Verlet { .. }) {
            std::mem::swap(&mut p.velocity_prev, &mut p.velocity);
            std::mem::swap(&mut p.density_prev, &mut p.density);
        }
        std::mem::swap(&mut p.position, &mut self.next.position);
        std::mem::swap(&mut p.velocity, &mut self.next.velocity);
        std::mem::swap(&mut p.density, &mut self.next.density);
        if shifting.is_some() && matches!(self.config.integrator, Integrator::Verlet { .. }) {
            self.shift_previous();
        }
        self.time += dt;
        self.step += 1;
        self.take_out_leaving();
    }

    /// The largest fluid speed |v| (m/s) of the current state.
    fn max_fluid_speed(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.velocity[i].norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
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
        // DualSPHysics' floor on the signal speed: k |v|max over the fluid.
        let c_signal = match self.config.time_step_speed_factor {
            Some(k) => c_max.max(k * self.max_fluid_speed()),
            None => c_max,
        };
        let acoustic = cfl * h / (c_signal + mu_max);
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
}
