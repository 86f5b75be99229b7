//! `sph check`: a file validated, its solver built and a few steps
//! measured, without a run. Uses `case` and `dispatch`.

use super::case::Case;
use super::dispatch::{dispatch, NewKernel};
use super::SceneFile;
use crate::core::{Solver, TimeStepLimits};
use crate::eos::Tait;
use crate::scenes::SceneRheology;
use std::path::Path;

/// What `sph check` reports.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Particles per material (name, fluid, wall).
    pub particles: Vec<(String, usize, usize)>,
    /// The first time step (s) and its limiting criterion.
    pub first_dt: (f64, &'static str),
    /// Measured wall seconds per step over a few steps.
    pub seconds_per_step: f64,
    /// The run's estimated steps and wall time (s).
    pub estimate: (f64, f64),
    /// The memory estimate of the scene.
    pub memory: String,
    /// The domain's corners as built (m): its top raised for the room
    /// above an open tank (`scene.room_above`).
    pub domain: (Vec<f64>, Vec<f64>),
}

/// Validates a file, builds its solver and measures a few steps.
pub fn check(file: &SceneFile, path: &Path) -> Result<CheckReport, Box<dyn std::error::Error>> {
    let case = Case::new(file, path)?;
    dispatch!(case, check_typed(&case))
}

fn check_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    case: &Case,
) -> Result<CheckReport, Box<dyn std::error::Error>> {
    let t_end = case.t_end()?;
    case.check_reference_kind()?;
    let _ = case.runner::<D>(None, t_end)?;
    let mut solver = case.solver::<K, R, D>()?;
    let particles = particles_per_material(&solver);
    let p = solver.particles();
    let memory = crate::core::memory::bytes((p.len() * solver.bytes_per_particle()) as u64);
    let started = std::time::Instant::now();
    let mut steps = 0u64;
    let mut first = None;
    while steps < 20 && started.elapsed().as_secs_f64() < 5.0 {
        solver.step()?;
        steps += 1;
        if first.is_none() {
            let l = solver.time_step_limits();
            first = Some((l.dt, limiting(&l)));
        }
    }
    let (lo, hi) = solver.domain();
    let domain = (lo.iter().copied().collect(), hi.iter().copied().collect());
    let per_step = started.elapsed().as_secs_f64() / steps.max(1) as f64;
    let (dt, which) = first.unwrap_or((f64::NAN, "none"));
    let est_steps = t_end / solver.time() * steps as f64;
    Ok(CheckReport {
        particles,
        first_dt: (dt, which),
        seconds_per_step: per_step,
        estimate: (est_steps, est_steps * per_step),
        memory,
        domain,
    })
}

/// The fluid and wall particles of each material (name, fluid, wall).
fn particles_per_material<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    solver: &Solver<K, Tait, R, D>,
) -> Vec<(String, usize, usize)> {
    let p = solver.particles();
    solver
        .materials()
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let of = |fluid: bool| {
                (0..p.len())
                    .filter(|&i| p.phase[i] as usize == k && p.kind[i].is_fluid() == fluid)
                    .count()
            };
            (m.name.clone(), of(true), of(false))
        })
        .collect()
}

/// The criterion that limits the time step of `l`.
fn limiting(l: &TimeStepLimits) -> &'static str {
    if l.dt < l.force.min(l.acoustic).min(l.viscous) {
        "fixed or maximum time step"
    } else if l.force <= l.acoustic && l.force <= l.viscous {
        "force (CFL sqrt(h/|a|max))"
    } else if l.acoustic <= l.viscous {
        "acoustic (CFL h/(c + max mu_ab))"
    } else {
        "viscous (0.125 h^2/nu)"
    }
}
