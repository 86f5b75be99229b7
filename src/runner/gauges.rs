//! The gauges of a run: `<out>/gauges.csv` written as the run goes (the
//! rows a resumed run had kept first), the [`History`] sampled beside it,
//! and the count of interacting pairs behind the cost per pair. Touches
//! the solver's gauges and probes only, and the gauge file.

use super::{Clock, Runner};
use crate::core::{GaugeWriter, PhaseGauges, ProbeReadings, Solver};
use crate::eos::Eos;
use crate::kernels::Kernel;
use crate::rheology::Rheology;

/// Gauge history sampled during a run.
#[derive(Debug, Clone, Default)]
pub struct History {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Gauges per sample, one entry per phase.
    pub gauges: Vec<Vec<PhaseGauges>>,
    /// The level and pressure probes per sample (in the order of the
    /// runner's `level_probes`, `level_points`, `pressure_probes`).
    pub probes: Vec<ProbeReadings>,
    /// Interacting pairs per force evaluation (half the neighbour counts
    /// summed over the particles: fluid–fluid and fluid–wall pairs within
    /// the support), averaged over every tenth step.
    pub mean_pairs: f64,
}

impl History {
    /// Adds a sample from a row of a gauge file (`time`, then per phase
    /// front, height, kinetic energy and mass, then `levels` level probes
    /// and the pressure probes).
    /// The history a run wrote to its `gauges.csv` (`phases` phases, then
    /// `levels` level columns, then pressures; the removed-mass columns
    /// that may close a row are left out), at the file's precision
    /// (7 significant digits); particle counts are not in the file (0).
    pub fn read_gauges(
        path: &std::path::Path,
        phases: usize,
        levels: usize,
    ) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let mut h = Self::default();
        let mut lines = text.lines();
        // The removed-mass columns close a row.
        let trailing = lines
            .next()
            .map_or(0, |head| head.matches("removed_mass_kg").count());
        for row in lines {
            h.push_row(row, phases, levels, trailing);
        }
        Ok(h)
    }

    fn push_row(&mut self, row: &str, phases: usize, levels: usize, trailing: usize) {
        let mut v: Vec<f64> = row
            .split(',')
            .map(|c| c.parse().unwrap_or(f64::NAN))
            .collect();
        v.truncate(v.len().saturating_sub(trailing));
        let Some(&t) = v.first() else { return };
        let at = |k: usize| v.get(k).copied().unwrap_or(f64::NAN);
        self.time.push(t);
        self.gauges.push(
            (0..phases)
                .map(|p| PhaseGauges {
                    front_x: at(1 + 4 * p),
                    max_height: at(2 + 4 * p),
                    kinetic_energy: at(3 + 4 * p),
                    mass: at(4 + 4 * p),
                    particles: 0,
                })
                .collect(),
        );
        let first = 1 + 4 * phases;
        self.probes.push(ProbeReadings {
            levels: (first..first + levels).map(at).collect(),
            pressures: (first + levels..v.len()).map(at).collect(),
        });
    }

    /// `(t, front_x)` of `phase` (NaN samples dropped).
    pub fn front(&self, phase: usize) -> Vec<(f64, f64)> {
        self.series(phase, |g| g.front_x)
    }
    /// `(t, max_height)` of `phase`.
    pub fn max_height(&self, phase: usize) -> Vec<(f64, f64)> {
        self.series(phase, |g| g.max_height)
    }
    /// Any gauge of `phase` over time.
    pub fn series(&self, phase: usize, f: impl Fn(&PhaseGauges) -> f64) -> Vec<(f64, f64)> {
        self.time
            .iter()
            .zip(&self.gauges)
            .map(|(&t, g)| (t, f(&g[phase])))
            .filter(|(_, v)| v.is_finite())
            .collect()
    }
    /// `(t, level)` of level probe `k` (NaN samples dropped).
    pub fn level(&self, k: usize) -> Vec<(f64, f64)> {
        self.probe_series(|r| r.levels.get(k).copied())
    }
    /// `(t, p)` of pressure probe `k` (samples without fluid near dropped).
    pub fn pressure(&self, k: usize) -> Vec<(f64, f64)> {
        self.probe_series(|r| r.pressures.get(k).copied())
    }
    fn probe_series(&self, f: impl Fn(&ProbeReadings) -> Option<f64>) -> Vec<(f64, f64)> {
        self.time
            .iter()
            .zip(&self.probes)
            .filter_map(|(&t, r)| f(r).filter(|v| v.is_finite()).map(|v| (t, v)))
            .collect()
    }
    /// Wall nanoseconds per interacting pair evaluated, for a run of
    /// `summary` (each force evaluation sweeps [`mean_pairs`](Self::mean_pairs)).
    pub fn ns_per_pair(&self, summary: &crate::core::RunSummary) -> f64 {
        let evaluated =
            self.mean_pairs * summary.steps as f64 * summary.evaluations_per_step as f64;
        summary.wall_time * 1e9 / evaluated
    }
    /// The run's cost per pair, for the end of a summary line:
    /// "12.3 ns per interacting pair (28.1 pairs per particle)".
    pub fn cost_line(&self, summary: &crate::core::RunSummary) -> String {
        format!(
            "{:.1} ns per interacting pair ({:.1} pairs per particle)",
            self.ns_per_pair(summary),
            self.mean_pairs / summary.particles as f64
        )
    }
    /// Value of a gauge at the sample nearest to `t`.
    pub fn at(&self, t: f64, phase: usize, f: impl Fn(&PhaseGauges) -> f64) -> f64 {
        let k = self
            .time
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
            .map_or(0, |(k, _)| k);
        self.gauges.get(k).map_or(f64::NAN, |g| f(&g[phase]))
    }
}

/// The gauge file, the history and the pair count while a run goes.
pub(super) struct Gauges {
    writer: GaugeWriter,
    history: History,
    clock: Clock,
    pair_sum: f64,
    pair_samples: u64,
}

impl Gauges {
    /// Opens `<out>/gauges.csv` for a run of `solver` to `t_end` with
    /// `runner`'s probes; a resumed run keeps the rows it had written up
    /// to its checkpoint (in the file and in the history), and its next
    /// sample is the one the uninterrupted run would have taken.
    pub(super) fn open<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        runner: &Runner,
        solver: &Solver<K, E, R, D>,
        t_end: f64,
    ) -> std::io::Result<Self> {
        let nphase = solver.materials().len();
        let level: Vec<Vec<f64>> = runner
            .level_probes
            .iter()
            .map(|&x| vec![x])
            .chain(runner.level_points.iter().cloned())
            .collect();
        let gauge_path = runner.out.join("gauges.csv");
        let t0 = solver.time();
        let eps0 = 1e-9 * t_end;
        // A resumed run keeps the rows it had written up to its checkpoint.
        let kept: Vec<String> = if runner.resume {
            std::fs::read_to_string(&gauge_path)
                .map(|text| {
                    text.lines()
                        .skip(1)
                        .filter(|row| {
                            row.split(',')
                                .next()
                                .and_then(|t| t.parse::<f64>().ok())
                                // Rows hold 7 significant digits.
                                .is_some_and(|t| t <= t0 * (1.0 + 1e-6) + eps0)
                        })
                        .map(str::to_string)
                        .collect()
                })
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        let removed = matches!(
            solver.config().leave_domain,
            crate::core::LeavePolicy::Remove { .. }
        );
        let mut writer = GaugeWriter::with_removed_mass(
            &gauge_path,
            nphase,
            &level,
            &runner.pressure_probes,
            removed,
        )?;
        let mut history = History::default();
        let trailing = if removed { nphase } else { 0 };
        for row in &kept {
            writer.write_row(row)?;
            history.push_row(row, nphase, level.len(), trailing);
        }
        Ok(Self {
            writer,
            history,
            clock: Clock::new(t_end / runner.gauge_samples.max(1) as f64),
            pair_sum: 0.0,
            pair_samples: 0,
        })
    }

    /// The sample instants a resumed run had passed, at `reached` (t₀ + ε).
    pub(super) fn past(&mut self, reached: f64) {
        self.clock.past(reached);
    }

    /// Counts the interacting pairs (half the neighbour counts summed) on
    /// every tenth step.
    pub(super) fn count_pairs<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        s: &Solver<K, E, R, D>,
    ) {
        if s.steps() % 10 == 1 {
            self.pair_sum += 0.5 * s.rates().iter().map(|r| r.neighbours as f64).sum::<f64>();
            self.pair_samples += 1;
        }
    }

    /// A row of gauges when `reached` (t + ε) is at the next sample instant
    /// or at `t_end`; a failed write goes into `io_error`.
    pub(super) fn sample<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        s: &Solver<K, E, R, D>,
        reached: f64,
        t_end: f64,
        io_error: &mut Option<Box<dyn std::error::Error>>,
    ) {
        if reached >= self.clock.next || reached >= t_end {
            self.clock.advance();
            self.history.time.push(s.time());
            self.history.gauges.push(s.phase_gauges());
            match self.writer.record(s) {
                Ok(r) => self.history.probes.push(r),
                Err(e) => {
                    self.history.probes.push(ProbeReadings::default());
                    io_error.get_or_insert(Box::new(e));
                }
            }
        }
    }

    /// Flushes the gauge file (its result) and hands back the history with
    /// its mean pair count.
    pub(super) fn finish(mut self) -> (History, std::io::Result<()>) {
        let flushed = self.writer.flush();
        self.history.mean_pairs = self.pair_sum / self.pair_samples.max(1) as f64;
        (self.history, flushed)
    }
}
