//! Checkpoints of a run and its stops: `<out>/checkpoint.ckpt` every so
//! many simulated seconds and at the end, the stop on request (Ctrl-C,
//! `stop_at`) with [`Interrupted`], and the last good state written when
//! the solver fails. Touches the solver only to write its state.

use super::{Clock, OutputFailed, Runner, Stop};
use crate::core::{Solver, SolverError};
use crate::eos::Eos;
use crate::kernels::Kernel;
use crate::output::VtkOutput;
use crate::rheology::Rheology;
use std::ops::ControlFlow;
use std::path::PathBuf;

/// A run stopped on request (`Runner::interrupt`) after `step`.
#[derive(Debug)]
pub struct Interrupted {
    /// The last step taken.
    pub step: u64,
    /// Simulated time after it (s).
    pub time: f64,
    /// The checkpoint written, if checkpoints are on.
    pub checkpoint: Option<PathBuf>,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "interrupted after step {} (t = {:.6} s)",
            self.step, self.time
        )?;
        match &self.checkpoint {
            Some(p) => write!(f, "; checkpoint written to {}", p.display()),
            None => write!(f, "; no checkpoint (checkpoints are off)"),
        }
    }
}

impl std::error::Error for Interrupted {}

/// Where and when a run writes its checkpoints.
pub(super) struct Checkpoints {
    path: PathBuf,
    /// The interval, `None` when checkpoints are off.
    every: Option<f64>,
    clock: Clock,
}

impl Checkpoints {
    /// `runner`'s checkpoints for a run starting at `t0`: the next is the
    /// first interval's end after `reached` (t₀ + ε).
    pub(super) fn new(runner: &Runner, reached: f64) -> Self {
        let mut clock = Clock {
            next: f64::INFINITY,
            every: 0.0,
        };
        if let Some(every) = runner.checkpoint_every {
            clock = Clock { next: every, every };
            clock.past(reached);
        }
        Self {
            path: runner.out.join("checkpoint.ckpt"),
            every: runner.checkpoint_every,
            clock,
        }
    }

    /// The checkpoint due at `reached` (t + ε) before `t_end`, if any; a
    /// failed write goes into `io_error`.
    pub(super) fn periodic<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        s: &Solver<K, E, R, D>,
        (reached, t_end): (f64, f64),
        io_error: &mut Option<Box<dyn std::error::Error>>,
    ) {
        if self.every.is_some() && reached >= self.clock.next && reached < t_end {
            self.clock.advance();
            if let Err(e) = s.write_checkpoint(&self.path) {
                io_error.get_or_insert(Box::new(e));
            }
        }
    }

    /// Stops the run when `runner`'s interrupt is raised, or at its
    /// `stop_at` time before `t_end`, writing a checkpoint first when
    /// checkpoints are on; `t` the time reached, `eps` the tolerance.
    pub(super) fn on_request<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        runner: &Runner,
        s: &Solver<K, E, R, D>,
        (t, eps, t_end): (f64, f64, f64),
    ) -> ControlFlow<Stop> {
        let raised = runner
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::SeqCst))
            || runner.stop_at.is_some_and(|at| t >= at && t + eps < t_end);
        if !raised {
            return ControlFlow::Continue(());
        }
        let written = self
            .every
            .is_some()
            .then(|| s.write_checkpoint(&self.path).map(|_| self.path.clone()));
        match written {
            Some(Err(e)) => ControlFlow::Break(Stop::Output(OutputFailed {
                step: s.steps(),
                time: s.time(),
                source: Box::new(e),
            })),
            w => ControlFlow::Break(Stop::Interrupted(Interrupted {
                step: s.steps(),
                time: s.time(),
                checkpoint: w.and_then(Result::ok),
            })),
        }
    }

    /// After a solver error: the last good state as
    /// `<name>_last_good.vtu` and, when checkpoints are on, checkpointed.
    pub(super) fn last_good<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        runner: &Runner,
        solver: &Solver<K, E, R, D>,
        e: &SolverError,
    ) {
        match VtkOutput::new(&runner.out, &format!("{}_last_good", runner.name))
            .and_then(|mut v| v.write(solver))
        {
            Ok(p) => eprintln!(
                "run stopped: {e}\nlast good state (t = {:.6} s) written to {}",
                solver.time(),
                p.display()
            ),
            Err(w) => eprintln!("run stopped: {e}\n(could not write the last good state: {w})"),
        }
        if self.every.is_some() {
            match solver.write_checkpoint(&self.path) {
                Ok(()) => {
                    eprintln!("last good state checkpointed to {}", self.path.display())
                }
                Err(w) => eprintln!("(could not checkpoint the last good state: {w})"),
            }
        }
    }

    /// The checkpoint at the end of a run that reached `t_end`.
    pub(super) fn at_end<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        solver: &Solver<K, E, R, D>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if self.every.is_some() {
            solver.write_checkpoint(&self.path)?;
        }
        Ok(())
    }
}
