//! `sph run`: a scene file run (or resumed from a checkpoint) with its
//! outputs, as a short sequence of named steps: the solver (built, or
//! restored), the runner of `[output]` with the run's options, the
//! references, the run itself and its report; then, for a
//! `phase-isolation` reference, the solo runs of `isolation`. Uses `case`,
//! `dispatch` and `isolation`.

use super::case::Case;
use super::dispatch::{dispatch, NewKernel};
use super::isolation::phase_isolation;
use super::SceneFile;
use crate::core::Solver;
use crate::eos::Tait;
use crate::runner::{History, Runner};
use crate::scenes::SceneRheology;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How `sph run` (or `resume`) runs a file.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (overrides the file's `output.folder`).
    pub out: Option<PathBuf>,
    /// Progress on stderr.
    pub progress: bool,
    /// A progress bar instead of progress lines.
    pub progress_bar: bool,
    /// Raised to stop after the current step (Ctrl-C).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Continue from this checkpoint instead of the initial state.
    pub resume_from: Option<PathBuf>,
    /// Stop (as Ctrl-C does, writing a checkpoint) after the first step
    /// that reaches this time (s).
    pub stop_at: Option<f64>,
}

/// What a run ended with: its summary line and its error line.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The summary line (particles, steps, times, ns/particle/step, threads).
    pub summary: String,
    /// The error against the file's reference, if it names one.
    pub reference: Option<String>,
    /// Output folder.
    pub out: PathBuf,
}

/// Runs a scene file (or resumes it from a checkpoint) with its outputs.
pub fn run(
    file: &SceneFile,
    path: &Path,
    opts: &RunOptions,
) -> Result<RunReport, Box<dyn std::error::Error>> {
    let (mut report, history, levels) = run_shared(file, path, opts)?;
    if file
        .reference
        .as_ref()
        .is_some_and(|r| r.kind == "phase-isolation")
    {
        let resumed = opts.resume_from.is_some();
        let mut solo_run = |solo: &SceneFile, dir: &Path| solo_run(solo, path, opts, dir);
        report.reference = Some(phase_isolation(
            file,
            resumed,
            &history,
            levels,
            &report.out,
            &mut solo_run,
        )?);
    }
    Ok(report)
}

/// A solo run of `phase-isolation`: the file `solo` run into `dir` with
/// the progress and interrupt of `opts` (never resumed), giving its
/// summary line and its gauge history.
fn solo_run(
    solo: &SceneFile,
    path: &Path,
    opts: &RunOptions,
    dir: &Path,
) -> Result<(String, History), Box<dyn std::error::Error>> {
    let solo_opts = RunOptions {
        out: Some(dir.to_path_buf()),
        progress: opts.progress,
        progress_bar: opts.progress_bar,
        interrupt: opts.interrupt.clone(),
        ..RunOptions::default()
    };
    let (report, history, _) = run_shared(solo, path, &solo_opts)?;
    Ok((report.summary, history))
}

/// The file's own run: its report, its gauge history and the number of
/// level columns in its gauges file.
fn run_shared(
    file: &SceneFile,
    path: &Path,
    opts: &RunOptions,
) -> Result<(RunReport, History, usize), Box<dyn std::error::Error>> {
    let case = Case::new(file, path)?;
    dispatch!(case, run_typed(&case, opts))
}

fn run_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    case: &Case,
    opts: &RunOptions,
) -> Result<(RunReport, History, usize), Box<dyn std::error::Error>> {
    let t_end = case.t_end()?;
    case.check_reference_kind()?;
    let mut solver = start::<K, R, D>(case, opts)?;
    let mut runner = runner::<D>(case, opts, t_end)?;
    let resumed = opts.resume_from.is_some().then(|| solver.time());
    let mut tracker =
        case.gauge_references(&mut runner, solver.particle_spacing(), resumed, t_end)?;
    let history = runner.run_with(&mut solver, t_end, &mut |s| {
        if let Some(t) = tracker.as_mut() {
            t.observe(s);
        }
    })?;
    let summary = solver.summary();
    let line = format!("{summary}; {}", history.cost_line(&summary));
    let levels = runner.level_probes.len() + runner.level_points.len();
    let report = RunReport {
        summary: line,
        reference: case.reference_line(tracker, &history, t_end, &runner.out)?,
        out: runner.out.clone(),
    };
    Ok((report, history, levels))
}

/// The solver of the run: the file's, continued from the checkpoint
/// `opts.resume_from` when there is one.
fn start<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    case: &Case,
    opts: &RunOptions,
) -> Result<Solver<K, Tait, R, D>, Box<dyn std::error::Error>> {
    let mut solver = case.solver::<K, R, D>()?;
    if let Some(ckpt) = &opts.resume_from {
        solver.restore_checkpoint(ckpt)?;
    }
    Ok(solver)
}

/// The runner of the file's `[output]` to `t_end` (s) with the run's
/// options (folder, progress, interrupt, stop time, resume), its output
/// folder created.
fn runner<const D: usize>(
    case: &Case,
    opts: &RunOptions,
    t_end: f64,
) -> Result<Runner, Box<dyn std::error::Error>> {
    let mut r = case.runner::<D>(opts.out.clone(), t_end)?;
    r.progress = opts.progress;
    r.progress_bar = opts.progress_bar;
    r.interrupt = opts.interrupt.clone();
    r.stop_at = opts.stop_at;
    // A resumed run goes on with the gauge file and the VTK series.
    r.resume = opts.resume_from.is_some();
    std::fs::create_dir_all(&r.out)?;
    Ok(r)
}
