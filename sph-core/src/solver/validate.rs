//! State validation and its errors: what a valid particle state satisfies
//! (`StateCheck`), the first invalid particle of the next state
//! (`validate_next`, `next_error`, found by `first_where` in parallel chunks),
//! non-finite rates (`check_rates`) and a particle that left the domain
//! (`left_domain`; a fluid particle outside is valid under removal,
//! `removal.rs`). Reads the state and the rates; writes only the next
//! positions (their periodic wrap).

use super::Solver;
use crate::error::SolverError;
use nalgebra::SVector;
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn validate_next(&mut self) -> Result<(), SolverError> {
        if let Some(b) = self.period_box() {
            self.next.position.iter_mut().for_each(|x| b.wrap(x));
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
                p.kind[i].is_fluid(),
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
            fluid_may_leave: self.removes_leaving(),
        }
    }

    /// The error for the first invalid particle of the next state, if any.
    pub(super) fn next_error(&self, bad: Option<usize>) -> Result<(), SolverError> {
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

    pub(super) fn left_domain(&self, particle: usize, pos: &[SVector<f64, D>]) -> SolverError {
        SolverError::LeftDomain {
            step: self.step,
            time: self.time,
            particle,
            id: self.particles.id[particle],
            position: pos[particle].iter().copied().collect(),
        }
    }

    pub(super) fn check_rates(&self, half: bool) -> Result<(), SolverError> {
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
}

/// What a valid particle state satisfies: finite, density within the
/// limits (fractions of the phase's rest density), inside the domain.
pub(super) struct StateCheck<'a, const D: usize> {
    pub(super) density_limits: (f64, f64),
    pub(super) rest_density: &'a [f64],
    pub(super) lo: SVector<f64, D>,
    pub(super) hi: SVector<f64, D>,
    /// A fluid particle outside the domain is valid (it is removed,
    /// [`LeavePolicy::Remove`](crate::LeavePolicy::Remove)).
    pub(super) fluid_may_leave: bool,
}

impl<const D: usize> StateCheck<'_, D> {
    #[inline(always)]
    pub(super) fn ok(
        &self,
        x: &SVector<f64, D>,
        v: &SVector<f64, D>,
        rho: f64,
        phase: u8,
        fluid: bool,
    ) -> bool {
        let r0 = self.rest_density[phase as usize];
        let (lo_f, hi_f) = self.density_limits;
        x.iter().all(|c| c.is_finite())
            && v.iter().all(|c| c.is_finite())
            && rho.is_finite()
            && rho >= lo_f * r0
            && rho <= hi_f * r0
            && ((fluid && self.fluid_may_leave)
                || (0..D).all(|d| x[d] >= self.lo[d] && x[d] <= self.hi[d]))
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
