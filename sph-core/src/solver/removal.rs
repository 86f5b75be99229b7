//! Fluid particles that leave the domain, under
//! [`LeavePolicy::Remove`](crate::LeavePolicy::Remove): found at the end of
//! the step that takes them out, checked against the removed-mass limit
//! before the step is committed, then taken out of every per-particle array
//! between two steps (a stable compaction: the others keep their storage
//! order and their ids), with their count and mass kept per phase.
//!
//! A particle leaves when a coordinate of a non-periodic axis passes a face
//! of the domain, `x_d < lo_d` or `x_d > hi_d`, at the end of the step or,
//! under the Symplectic scheme, at its half step `x + v Δt/2`: the half-step
//! position is then moved onto the nearest face for the half-step
//! evaluation (the neighbour grid covers the domain only), and the particle
//! is removed at the end of that step wherever it got to.
//!
//! Bookkeeping, per phase `k`: `M_k(0) = M_k(t) + R_k(t)` with `M_k` the
//! fluid mass left and `R_k` the mass removed, summed one particle at a
//! time, a step's particles in id order (the same bits on any number of
//! threads or ranks and in any storage order, and after a checkpoint,
//! which holds `R_k` and the count). The run stops with
//! [`SolverError::RemovedMassLimit`] before a step whose removals would make
//! `R_k > f M_k(0)` (`f` the policy's `max_removed_fraction`).
//!
//! Reads the next (and half) state; writes the removal counters and, at the
//! compaction, the particles and every array sized by them.

use super::Solver;
use crate::config::LeavePolicy;
use crate::error::SolverError;
use crate::particles::Particles;
use nalgebra::SVector;
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

/// What a run has removed so far: per phase, the particles and their mass,
/// beside the phase's initial fluid mass; and the first removal.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RemovedParticles {
    /// Particles removed, per phase.
    pub count: Vec<u64>,
    /// Mass removed per phase (kg; kg/m in 2-D).
    pub mass: Vec<f64>,
    /// The phase's fluid mass at the start (kg; kg/m in 2-D).
    pub initial_mass: Vec<f64>,
    /// The first particle removed (the lowest id of the first step that
    /// removed any).
    pub first: Option<FirstRemoval>,
}

impl RemovedParticles {
    /// Nothing removed yet from the fluid of `p` (`phases` phases), its
    /// initial mass per phase summed in storage order (as the solver sums
    /// its scene's).
    pub fn none_of<const D: usize>(p: &Particles<D>, phases: usize) -> Self {
        Removal::new(&fluid_mass_by_phase(p, phases)).removed
    }

    /// The first phase whose removed mass is above `fraction` of its
    /// initial fluid mass (the test of the removed-mass limit).
    pub fn over_limit(&self, fraction: f64) -> Option<usize> {
        (0..self.mass.len()).find(|&k| self.mass[k] > fraction * self.initial_mass[k])
    }

    /// Particles removed, every phase.
    pub fn total_count(&self) -> u64 {
        self.count.iter().sum()
    }

    /// Mass removed, every phase (kg; kg/m in 2-D).
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// The largest share of a phase's initial fluid mass removed (0 to 1).
    pub fn largest_share(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.initial_mass)
            .map(|(&r, &m)| if m > 0.0 { r / m } else { 0.0 })
            .fold(0.0, f64::max)
    }
}

/// The first particle a run removed.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstRemoval {
    /// Its stable id.
    pub id: u32,
    /// Its phase.
    pub phase: usize,
    /// The step after which it was removed (the step count then).
    pub step: u64,
    /// The time it was removed at (s): the end of that step.
    pub time: f64,
    /// Its position at the end of that step (m).
    pub position: Vec<f64>,
}

/// The removal counters and the scratch of the step that removes.
#[derive(Debug, Clone, Default)]
pub(super) struct Removal {
    pub(super) removed: RemovedParticles,
    /// Fluid particles whose half-step position left the domain (storage
    /// indices, ascending).
    half: Vec<u32>,
    /// The particles this step removes (ascending), and the counters once
    /// they are.
    leaving: Vec<u32>,
    pending_count: Vec<u64>,
    pending_mass: Vec<f64>,
}

impl Removal {
    pub(super) fn new(initial_mass: &[f64]) -> Self {
        let phases = initial_mass.len();
        Self {
            removed: RemovedParticles {
                count: vec![0; phases],
                mass: vec![0.0; phases],
                initial_mass: initial_mass.to_vec(),
                first: None,
            },
            ..Self::default()
        }
    }
}

/// The fluid mass of each of `phases` phases in `p`, summed in storage
/// order (kg; kg/m in 2-D).
pub(super) fn fluid_mass_by_phase<const D: usize>(p: &Particles<D>, phases: usize) -> Vec<f64> {
    let mut m = vec![0.0; phases];
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            if let Some(slot) = m.get_mut(p.phase[i] as usize) {
                *slot += p.mass[i];
            }
        }
    }
    m
}

/// Whether `x` is outside `[lo, hi]` along an axis.
#[inline(always)]
fn outside<const D: usize>(
    x: &SVector<f64, D>,
    lo: &SVector<f64, D>,
    hi: &SVector<f64, D>,
) -> bool {
    (0..D).any(|d| x[d] < lo[d] || x[d] > hi[d])
}

/// The fluid particles (ascending) whose position in `pos` is outside
/// `[lo, hi]`: a parallel search for the first (most steps have none),
/// then a serial scan from it.
fn fluid_outside<const D: usize>(
    pos: &[SVector<f64, D>],
    p: &Particles<D>,
    (lo, hi): (&SVector<f64, D>, &SVector<f64, D>),
    out: &mut Vec<u32>,
) {
    out.clear();
    let leaves = |i: usize| p.kind[i].is_fluid() && outside(&pos[i], lo, hi);
    const CHUNK: usize = 4096;
    let n = pos.len();
    let first = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .find_map_first(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).find(|&i| leaves(i)));
    if let Some(f) = first {
        out.extend((f..n).filter(|&i| leaves(i)).map(|i| i as u32));
    }
}

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Whether fluid particles that leave are removed.
    pub(super) fn removes_leaving(&self) -> bool {
        matches!(self.config.leave_domain, LeavePolicy::Remove { .. })
    }

    /// Under removal, the fluid particles whose half-step position left
    /// the domain are flagged and moved onto its nearest face for the
    /// half-step evaluation.
    pub(super) fn flag_half_leaving(&mut self) {
        self.removal.half.clear();
        if !self.removes_leaving() {
            return;
        }
        let (lo, hi) = (self.domain_min, self.domain_max);
        let mut half = std::mem::take(&mut self.removal.half);
        fluid_outside(&self.half.position, &self.particles, (&lo, &hi), &mut half);
        for &i in &half {
            let x = &mut self.half.position[i as usize];
            for d in 0..D {
                x[d] = x[d].clamp(lo[d], hi[d]);
            }
        }
        self.removal.half = half;
    }

    /// Under removal, the particles the step about to be committed removes
    /// (out of the domain at its end, or flagged at its half step) and the
    /// counters with them: each phase's count and mass with this step's
    /// particles added one at a time in id order (so that the sums do not
    /// depend on the storage order, and a distributed run that gathers
    /// them gets the same bits).
    pub(super) fn find_leaving(&mut self) {
        if !self.removes_leaving() {
            self.removal.leaving.clear();
            return;
        }
        let (lo, hi) = (self.domain_min, self.domain_max);
        let mut leaving = std::mem::take(&mut self.removal.leaving);
        fluid_outside(
            &self.next.position,
            &self.particles,
            (&lo, &hi),
            &mut leaving,
        );
        if !self.removal.half.is_empty() {
            leaving.extend_from_slice(&self.removal.half);
            leaving.sort_unstable();
            leaving.dedup();
        }
        let r = &mut self.removal;
        r.leaving = leaving;
        if r.leaving.is_empty() {
            return;
        }
        let p = &self.particles;
        let mut by_id = r.leaving.clone();
        by_id.sort_unstable_by_key(|&i| p.id[i as usize]);
        r.pending_count.clone_from(&r.removed.count);
        r.pending_mass.clone_from(&r.removed.mass);
        for &i in &by_id {
            let ph = p.phase[i as usize] as usize;
            r.pending_count[ph] += 1;
            r.pending_mass[ph] += p.mass[i as usize];
        }
    }

    /// Under removal with a limit, the limit's error if the particles
    /// [`find_leaving`](Self::find_leaving) found pass it (and then none is
    /// taken out).
    pub(super) fn check_removed_limit(&mut self) -> Result<(), SolverError> {
        let LeavePolicy::Remove {
            max_removed_fraction,
        } = self.config.leave_domain
        else {
            return Ok(());
        };
        let r = &mut self.removal;
        if r.leaving.is_empty() {
            return Ok(());
        }
        let m0 = &r.removed.initial_mass;
        let over =
            (0..r.pending_mass.len()).find(|&k| r.pending_mass[k] > max_removed_fraction * m0[k]);
        if let Some(k) = over {
            let m0 = r.removed.initial_mass[k];
            let (count, removed) = (r.pending_count[k], r.pending_mass[k]);
            r.leaving.clear();
            return Err(SolverError::RemovedMassLimit {
                step: self.step,
                time: self.time,
                phase: k,
                count,
                removed,
                share_percent: if m0 > 0.0 { 100.0 * removed / m0 } else { 0.0 },
                limit_percent: 100.0 * max_removed_fraction,
            });
        }
        Ok(())
    }

    /// The storage indices (ascending) of the particles the step
    /// [`advance_step`](Self::advance_step) computed would take out (none
    /// unless fluid particles leave under
    /// [`LeavePolicy::Remove`](crate::LeavePolicy::Remove)); empty once it
    /// is committed.
    pub fn leaving(&self) -> &[u32] {
        &self.removal.leaving
    }

    /// Takes the particles [`find_leaving`](Self::find_leaving) found out of
    /// the committed state, and counts them.
    pub(super) fn take_out_leaving(&mut self) {
        if self.removal.leaving.is_empty() {
            return;
        }
        let leaving = std::mem::take(&mut self.removal.leaving);
        let r = &mut self.removal;
        std::mem::swap(&mut r.removed.count, &mut r.pending_count);
        std::mem::swap(&mut r.removed.mass, &mut r.pending_mass);
        if r.removed.first.is_none() {
            let p = &self.particles;
            let i = leaving
                .iter()
                .map(|&i| i as usize)
                .min_by_key(|&i| p.id[i])
                .unwrap_or(0);
            r.removed.first = Some(FirstRemoval {
                id: p.id[i],
                phase: p.phase[i] as usize,
                step: self.step,
                time: self.time,
                position: p.position[i].iter().copied().collect(),
            });
        }
        let n = self.particles.len();
        let mut keep = Vec::with_capacity(n - leaving.len());
        let mut out = leaving.iter().peekable();
        for i in 0..n as u32 {
            if out.peek() == Some(&&i) {
                out.next();
            } else {
                keep.push(i);
            }
        }
        self.particles.select(&keep);
        if !self.halo.is_empty() {
            self.halo = keep.iter().map(|&i| self.halo[i as usize]).collect();
        }
        let mut tmp = Vec::with_capacity(keep.len());
        for arr in [
            &mut self.pressure,
            &mut self.overburden,
            &mut self.viscosity,
        ] {
            tmp.clear();
            tmp.extend(keep.iter().map(|&i| arr[i as usize]));
            std::mem::swap(arr, &mut tmp);
        }
        let rates: Vec<_> = keep.iter().map(|&i| self.rates[i as usize]).collect();
        self.rates = rates;
        self.fit_arrays(keep.len());
        self.removal.leaving = leaving;
        self.removal.leaving.clear();
    }

    /// The fluid particles removed so far (see
    /// [`LeavePolicy::Remove`](crate::LeavePolicy::Remove)).
    pub fn removed(&self) -> &RemovedParticles {
        &self.removal.removed
    }
}
