//! Progress of a run on stderr (a line every tenth of the run, or a
//! progress bar) and its cost at the end: the time shares, the cost per
//! tenth of the run as a table ([`cost_table`]) and as `<out>/cost.csv`.
//! Touches the solver's clock and profile only.

use super::{Clock, Runner};
use crate::core::{CostWindow, Solver};
use crate::eos::Eos;
use crate::kernels::Kernel;
use crate::rheology::Rheology;
use std::fmt::Write as _;
use std::time::Instant;

/// Progress lines or a bar while a run goes.
pub(super) struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// Progress lines (progress on, no bar).
    lines: bool,
    clock: Clock,
    started: Instant,
}

impl Progress {
    /// `runner`'s progress over a run to `t_end`, from now.
    pub(super) fn new(runner: &Runner, t_end: f64) -> Self {
        Self {
            bar: (runner.progress && runner.progress_bar).then(|| progress_bar(t_end)),
            lines: runner.progress,
            clock: Clock::new(t_end / 10.0),
            started: Instant::now(),
        }
    }

    /// The tenths a resumed run had passed, at `reached` (t₀ + ε).
    pub(super) fn past(&mut self, reached: f64) {
        self.clock.past(reached);
    }

    /// The bar moved to `t`, or a line when `t + eps` reaches the next
    /// tenth of `t_end`.
    pub(super) fn show<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        s: &Solver<K, E, R, D>,
        (t, eps, t_end): (f64, f64, f64),
    ) {
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * t / t_end) as u64);
            b.set_message(format!("t = {t:.4} s, step {}", s.steps()));
        } else if self.lines && self.clock.due(t + eps) {
            eprintln!(
                "  {:>5.1} %  t = {:.4} s  step {}  dt {:.2e} s  wall {:.1} s",
                100.0 * t / t_end,
                t,
                s.steps(),
                s.time_step_limits().dt,
                self.started.elapsed().as_secs_f64()
            );
        }
    }

    /// Clears the bar.
    pub(super) fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

/// The cost of a finished run from `t0` to `t_end`: `<out>/cost.csv` and,
/// with progress on, the time shares and [`cost_table`] on stderr.
pub(super) fn report_cost<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    runner: &Runner,
    solver: &Solver<K, E, R, D>,
    t0: f64,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let tenths = solver.cost_windows(t0, t_end, 10);
    write_cost(runner, &tenths)?;
    if runner.progress {
        eprintln!("  time shares: {}", solver.profile());
        eprintln!("{}", cost_table(&tenths));
    }
    Ok(())
}

/// Writes `cost.csv`: the run's cost per window of its simulated time.
fn write_cost(runner: &Runner, windows: &[CostWindow]) -> Result<(), Box<dyn std::error::Error>> {
    let mut csv =
        String::from("t_start_s,t_end_s,steps,wall_s,ns_per_particle_step,band_balance\n");
    for w in windows {
        let _ = writeln!(
            csv,
            "{:.6},{:.6},{},{:.4},{:.1},{:.4}",
            w.t_start,
            w.t_end,
            w.steps,
            w.wall,
            w.ns_per_particle_step(),
            w.band_balance()
        );
    }
    std::fs::write(runner.out.join("cost.csv"), csv)?;
    Ok(())
}

/// A progress bar over `t_end` (in thousandths), with simulated time,
/// steps, steps per second and the time left.
fn progress_bar(t_end: f64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:40} {percent:>3} %  {msg}  elapsed {elapsed_precise}, left {eta_precise}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(format!("t_end = {t_end} s"));
    bar
}

/// The cost of a run per window of its simulated time, as a table for the
/// terminal: steps, wall time, ns per particle and step, and the banded
/// passes' thread balance (the share of their thread time spent in bands),
/// with the last window's cost over the first's.
pub fn cost_table(windows: &[CostWindow]) -> String {
    let mut out = String::from(
        "  cost per tenth of the run:\n      t (s)                steps     wall (s)   ns/particle/step   band balance\n",
    );
    for w in windows {
        let _ = writeln!(
            out,
            "      {:>8.4} – {:<8.4} {:>8} {:>12.2} {:>18.1} {:>12.1} %",
            w.t_start,
            w.t_end,
            w.steps,
            w.wall,
            w.ns_per_particle_step(),
            100.0 * w.band_balance()
        );
    }
    if let (Some(first), Some(last)) = (windows.first(), windows.last()) {
        let _ = write!(
            out,
            "      last tenth / first tenth: {:.2}× the cost per particle and step",
            last.ns_per_particle_step() / first.ns_per_particle_step()
        );
    }
    out
}
