//! Running a scene (2-D or 3-D) with the outputs every example writes: the gauge
//! CSV, the VTK series, PNG snapshots at given instants, a PNG plot of the
//! gauges, progress on stderr, and the last good state when a run fails.

use crate::core::{CostWindow, GaugeWriter, PhaseGauges, ProbeReadings, Solver, SolverError};
use crate::eos::Eos;
use crate::io::image::GifWriter;
use crate::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use crate::kernels::Kernel;
use crate::output::{free_fall_scale, snapshot_picture, ColourBy, View, VtkOutput};
use crate::rheology::Rheology;
use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

/// An output could not be written during a run: the run stopped after
/// `step`, and the solver keeps that step's state (it can be written
/// elsewhere).
#[derive(Debug)]
pub struct OutputFailed {
    /// The last step taken.
    pub step: u64,
    /// Simulated time after it (s).
    pub time: f64,
    /// The write that failed.
    pub source: Box<dyn std::error::Error>,
}

impl std::fmt::Display for OutputFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "output failed after step {} (t = {:.6} s): {}; the run stopped there and the solver keeps that state",
            self.step, self.time, self.source
        )
    }
}

impl std::error::Error for OutputFailed {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(self.source.as_ref())
    }
}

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
    /// `levels` level columns, then pressures), at the file's precision
    /// (7 significant digits); particle counts are not in the file (0).
    pub fn read_gauges(
        path: &std::path::Path,
        phases: usize,
        levels: usize,
    ) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let mut h = Self::default();
        for row in text.lines().skip(1) {
            h.push_row(row, phases, levels);
        }
        Ok(h)
    }

    fn push_row(&mut self, row: &str, phases: usize, levels: usize) {
        let v: Vec<f64> = row
            .split(',')
            .map(|c| c.parse().unwrap_or(f64::NAN))
            .collect();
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

/// Output settings of a run.
#[derive(Debug, Clone)]
pub struct Runner {
    /// Output folder.
    pub out: PathBuf,
    /// Base name of files.
    pub name: String,
    /// VTK frames over the run (0: none).
    pub frames: usize,
    /// Gauge samples over the run.
    pub gauge_samples: usize,
    /// Level probes at x (m; in 3-D on the domain's middle line along x).
    pub level_probes: Vec<f64>,
    /// Level probes at horizontal points `[x, y]` (m, 3-D), after those
    /// of `level_probes` in the gauge file.
    pub level_points: Vec<Vec<f64>>,
    /// Pressure probes: points (m) where the fluid pressure is interpolated.
    pub pressure_probes: Vec<Vec<f64>>,
    /// Snapshot instants (s) and what they are coloured by.
    pub snapshots: Vec<(f64, ColourBy)>,
    /// Snapshot window (m) of the x–y plane, used when `views` is empty.
    pub snapshot_box: ((f64, f64), (f64, f64)),
    /// What each snapshot instant draws, one PNG per view (empty: the x–y
    /// plane over `snapshot_box`).
    pub views: Vec<View>,
    /// Title on images.
    pub title: String,
    /// Print progress to stderr.
    pub progress: bool,
    /// Write `<out>/checkpoint.ckpt` every this many simulated seconds, at
    /// the end, when the run fails (its last good state) and when
    /// `interrupt` is raised (`None`: no checkpoints).
    pub checkpoint_every: Option<f64>,
    /// Raised (by a Ctrl-C handler, say) to stop the run after the current
    /// step, writing a checkpoint first when checkpoints are on.
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// A progress bar instead of progress lines (for a terminal).
    pub progress_bar: bool,
    /// Stop as an interrupt does after the first step that reaches this
    /// time (s): a run split into sessions, resumed from its checkpoint.
    pub stop_at: Option<f64>,
    /// The solver was restored from a checkpoint: the gauge rows of
    /// `<out>/gauges.csv` up to its time are kept and the new rows
    /// appended, and frames, snapshots, gauges and checkpoints go on at the
    /// instants the uninterrupted run would have used.
    pub resume: bool,
    /// The velocity scale U (m/s) of every snapshot and GIF frame of the
    /// run (u over ±U, |v| over [0, U]); `None`: the free-fall scale
    /// √(2 g H) of the first view's window height H
    /// ([`free_fall_scale`]), the same for a resumed run.
    pub velocity_scale: Option<f64>,
    /// An animated GIF of the run (`<out>/<name>.gif`), if any.
    pub gif: Option<GifOptions>,
    /// Reference series drawn in `gauges.png` beside the gauges, as
    /// markers: (legend, points `(t in s, value in m)`).
    pub references: Vec<(String, Vec<(f64, f64)>)>,
}

/// An animated GIF of a run: a frame of the first view every `every`
/// simulated seconds (at most [`MAX_FRAMES`](Self::MAX_FRAMES) over the
/// run: a shorter interval is stretched), `width_px` wide, each frame shown
/// for `every` seconds (at least 0.04 s: slow motion for short intervals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GifOptions {
    /// Simulated time between frames (s).
    pub every: f64,
    /// Frame width (px).
    pub width_px: u32,
    /// What the frames are coloured by; `None`: phase when the run has
    /// more than one material, else the horizontal velocity.
    pub colour_by: Option<ColourBy>,
}

impl GifOptions {
    /// Most frames in one GIF.
    pub const MAX_FRAMES: usize = 150;

    /// A frame every `every` s, 640 px wide, coloured by default.
    pub fn every(every: f64) -> Self {
        Self {
            every,
            width_px: 640,
            colour_by: None,
        }
    }
}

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

/// Why a run stopped early from the runner's side.
enum Stop {
    Output(OutputFailed),
    Interrupted(Interrupted),
}

impl Runner {
    /// Defaults: 50 frames, 400 gauge samples, progress on.
    pub fn new(out: PathBuf, name: &str, snapshot_box: ((f64, f64), (f64, f64))) -> Self {
        Self {
            out,
            name: name.to_string(),
            frames: 50,
            gauge_samples: 400,
            level_probes: Vec::new(),
            level_points: Vec::new(),
            pressure_probes: Vec::new(),
            snapshots: Vec::new(),
            snapshot_box,
            views: Vec::new(),
            title: name.to_string(),
            progress: true,
            checkpoint_every: None,
            interrupt: None,
            progress_bar: false,
            stop_at: None,
            resume: false,
            velocity_scale: None,
            gif: None,
            references: Vec::new(),
        }
    }

    /// The runner of a 3-D tank `[0, size]`: snapshots are a side view of
    /// the slab one spacing `dx` thick about y = `y_mid` and a plan view,
    /// each with a margin of 2 % of the tank's length.
    pub fn tank_3d(out: PathBuf, name: &str, size: [f64; 3], y_mid: f64, dx: f64) -> Self {
        let [lx, ly, lz] = size;
        let m = 0.02 * lx;
        let mut runner = Self::new(out, name, ((-m, lx + m), (-m, ly + m)));
        runner.views = vec![
            View::side(
                (-m, lx + m),
                (-m, lz + m),
                y_mid - 0.5 * dx,
                y_mid + 0.5 * dx,
            ),
            View::plan((-m, lx + m), (-m, ly + m)),
        ];
        runner
    }

    /// Runs `solver` to `t_end` writing every output. The output folder is
    /// checked (created, a probe file written) before the first step. On a
    /// solver error the last good state is written as
    /// `<name>_last_good.vtu` and the error returned; when an output cannot
    /// be written the run stops after that step with [`OutputFailed`], the
    /// solver keeping the state.
    pub fn run<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        solver: &mut Solver<K, E, R, D>,
        t_end: f64,
    ) -> Result<History, Box<dyn std::error::Error>> {
        self.run_with(solver, t_end, &mut |_| {})
    }

    /// As [`run`](Self::run), also calling `each_step` after every step.
    pub fn run_with<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        solver: &mut Solver<K, E, R, D>,
        t_end: f64,
        each_step: &mut dyn FnMut(&Solver<K, E, R, D>),
    ) -> Result<History, Box<dyn std::error::Error>> {
        // An output folder that cannot be written is an error before the
        // first step, not at the first frame.
        crate::io::writable_dir(&self.out)?;
        let nphase = solver.materials().len();
        let level: Vec<Vec<f64>> = self
            .level_probes
            .iter()
            .map(|&x| vec![x])
            .chain(self.level_points.iter().cloned())
            .collect();
        let gauge_path = self.out.join("gauges.csv");
        let t0 = solver.time();
        let eps0 = 1e-9 * t_end;
        // A resumed run keeps the rows it had written up to its checkpoint.
        let kept: Vec<String> = if self.resume {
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
        let mut gauges =
            GaugeWriter::with_probes(&gauge_path, nphase, &level, &self.pressure_probes)?;
        let mut history = History::default();
        for row in &kept {
            gauges.write_row(row)?;
            history.push_row(row, nphase, level.len());
        }
        let mut vtk = if self.frames > 0 {
            let dir = self.out.join("vtk");
            Some(if self.resume {
                // One series: the frames up to the checkpoint, then these.
                VtkOutput::resume(&dir, &self.name, t0)?
            } else {
                VtkOutput::new(&dir, &self.name)?
            })
        } else {
            None
        };
        let frame_dt = t_end / self.frames.max(1) as f64;
        let gauge_dt = t_end / self.gauge_samples.max(1) as f64;
        let (mut next_frame, mut next_gauge, mut next_progress) = (0.0, 0.0, 0.0);
        let mut snaps: Vec<(f64, ColourBy)> = self.snapshots.clone();
        snaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut snap_k = 0;
        // The GIF's interval (stretched to at most MAX_FRAMES frames).
        let gif_every = self
            .gif
            .map(|g| g.every.max(t_end / GifOptions::MAX_FRAMES as f64));
        let mut next_gif = 0.0;
        if t0 > 0.0 {
            // The instants the run had reached, advanced as it advanced them.
            let past = |next: &mut f64, every: f64| {
                while t0 + eps0 >= *next {
                    *next += every;
                }
            };
            past(&mut next_frame, frame_dt);
            past(&mut next_gauge, gauge_dt);
            past(&mut next_progress, t_end / 10.0);
            if let Some(every) = gif_every {
                past(&mut next_gif, every);
            }
            while snap_k < snaps.len() && t0 + eps0 >= snaps[snap_k].0 {
                snap_k += 1;
            }
        }
        let started = Instant::now();
        let views = if self.views.is_empty() {
            vec![View::plane(self.snapshot_box.0, self.snapshot_box.1)]
        } else {
            self.views.clone()
        };
        let velocity_scale = self.velocity_scale.or_else(|| {
            let (lo, hi) = views[0].window.1;
            Some(free_fall_scale(solver.gravity().norm(), hi - lo))
        });
        // The GIF's colouring and writer (made at the first frame, whose
        // size it takes).
        let gif_colour = self.gif.map(|g| {
            g.colour_by.unwrap_or(if solver.materials().len() > 1 {
                ColourBy::Phase
            } else {
                ColourBy::HorizontalVelocity
            })
        });
        let gif_path = self.out.join(format!("{}.gif", self.name));
        let mut gif: Option<GifWriter> = None;
        // Every snapshot of each (view, quantity), for its sequence picture.
        let mut sequences: Vec<(String, Vec<crate::io::image::Picture>)> = Vec::new();
        let (mut pair_sum, mut pair_samples) = (0.0, 0u64);
        let checkpoint = self.out.join("checkpoint.ckpt");
        let mut next_checkpoint = f64::INFINITY;
        if let Some(every) = self.checkpoint_every {
            next_checkpoint = every;
            while t0 + eps0 >= next_checkpoint {
                next_checkpoint += every;
            }
        }
        let bar = (self.progress && self.progress_bar).then(|| progress_bar(t_end));
        let result = solver.run_until_break(t_end, |s| {
            let mut io_error: Option<Box<dyn std::error::Error>> = None;
            each_step(s);
            if s.steps() % 10 == 1 {
                pair_sum += 0.5 * s.rates().iter().map(|r| r.neighbours as f64).sum::<f64>();
                pair_samples += 1;
            }
            let t = s.time();
            let eps = 1e-9 * t_end;
            if t + eps >= next_gauge || t + eps >= t_end {
                next_gauge += gauge_dt;
                history.time.push(t);
                history.gauges.push(s.phase_gauges());
                match gauges.record(s) {
                    Ok(r) => history.probes.push(r),
                    Err(e) => {
                        history.probes.push(ProbeReadings::default());
                        io_error.get_or_insert(Box::new(e));
                    }
                }
            }
            if let Some(v) = vtk.as_mut() {
                if t + eps >= next_frame {
                    next_frame += frame_dt;
                    if let Err(e) = v.write(s) {
                        io_error.get_or_insert(Box::new(e));
                    }
                }
            }
            while snap_k < snaps.len() && t + eps >= snaps[snap_k].0 {
                let (ts, by_what) = snaps[snap_k];
                let tag = by_what.tag();
                for view in &views {
                    let file = if view.name.is_empty() {
                        format!("snapshot_{tag}_t{ts:.3}.png")
                    } else {
                        format!("snapshot_{}_{tag}_t{ts:.3}.png", view.name)
                    };
                    let path = self.out.join(file);
                    let sequence = if view.name.is_empty() {
                        format!("sequence_{tag}.png")
                    } else {
                        format!("sequence_{}_{tag}.png", view.name)
                    };
                    let written =
                        snapshot_picture(s, by_what, view, &self.title, 1200, velocity_scale)
                            .and_then(|p| {
                                p.save_png(&path)?;
                                match sequences.iter_mut().find(|(n, _)| *n == sequence) {
                                    Some((_, list)) => list.push(p),
                                    None => sequences.push((sequence, vec![p])),
                                }
                                Ok(())
                            });
                    if let Err(e) = written {
                        io_error.get_or_insert(Box::new(e));
                    }
                }
                snap_k += 1;
            }
            if let (Some(every), Some(g), Some(by_what)) = (gif_every, self.gif, gif_colour) {
                if t + eps >= next_gif {
                    next_gif += every;
                    let delay = (100.0 * every).round().clamp(4.0, 500.0) as u16;
                    let frame = snapshot_picture(
                        s,
                        by_what,
                        &views[0],
                        &self.title,
                        g.width_px,
                        velocity_scale,
                    )
                    .and_then(|p| {
                        if gif.is_none() {
                            gif = Some(GifWriter::create(&gif_path, p.width(), p.height(), delay)?);
                        }
                        gif.as_mut().map_or(Ok(()), |w| w.add(&p))
                    });
                    if let Err(e) = frame {
                        io_error.get_or_insert(Box::new(e));
                    }
                }
            }
            if let Some(b) = &bar {
                b.set_position((1000.0 * t / t_end) as u64);
                b.set_message(format!("t = {t:.4} s, step {}", s.steps()));
            } else if self.progress && t + eps >= next_progress {
                next_progress += t_end / 10.0;
                eprintln!(
                    "  {:>5.1} %  t = {:.4} s  step {}  dt {:.2e} s  wall {:.1} s",
                    100.0 * t / t_end,
                    t,
                    s.steps(),
                    s.time_step_limits().dt,
                    started.elapsed().as_secs_f64()
                );
            }
            if let Some(every) = self.checkpoint_every {
                if t + eps >= next_checkpoint && t + eps < t_end {
                    next_checkpoint += every;
                    if let Err(e) = s.write_checkpoint(&checkpoint) {
                        io_error.get_or_insert(Box::new(e));
                    }
                }
            }
            if let Some(source) = io_error {
                return ControlFlow::Break(Stop::Output(OutputFailed {
                    step: s.steps(),
                    time: s.time(),
                    source,
                }));
            }
            let raised = self
                .interrupt
                .as_ref()
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::SeqCst))
                || self.stop_at.is_some_and(|at| t >= at && t + eps < t_end);
            if raised {
                let written = self
                    .checkpoint_every
                    .is_some()
                    .then(|| s.write_checkpoint(&checkpoint).map(|_| checkpoint.clone()));
                return match written {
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
                };
            }
            ControlFlow::Continue(())
        });
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        // The GIF is finished however the run ended: what it holds plays.
        let gif_finished = gif.map(GifWriter::finish).transpose();
        let flushed = gauges.flush();
        history.mean_pairs = pair_sum / pair_samples.max(1) as f64;
        match result {
            Err(e) => {
                self.write_last_good(solver, &e);
                if self.checkpoint_every.is_some() {
                    match solver.write_checkpoint(&checkpoint) {
                        Ok(()) => {
                            eprintln!("last good state checkpointed to {}", checkpoint.display())
                        }
                        Err(w) => eprintln!("(could not checkpoint the last good state: {w})"),
                    }
                }
                return Err(Box::new(e));
            }
            Ok(ControlFlow::Break(Stop::Output(e))) => {
                if self.progress {
                    eprintln!("run stopped: {e}");
                }
                return Err(Box::new(e));
            }
            Ok(ControlFlow::Break(Stop::Interrupted(e))) => {
                flushed?;
                return Err(Box::new(e));
            }
            Ok(ControlFlow::Continue(())) => {}
        }
        flushed?;
        gif_finished?;
        // A sequence picture per quantity and view: its snapshots stacked.
        for (name, pictures) in sequences.iter().filter(|(_, p)| p.len() > 1) {
            crate::io::image::Picture::stack(pictures)?.save_png(&self.out.join(name))?;
        }
        if self.checkpoint_every.is_some() {
            solver.write_checkpoint(&checkpoint)?;
        }
        self.plot_gauges(&history, solver)?;
        let tenths = solver.cost_windows(t0, t_end, 10);
        self.write_cost(&tenths)?;
        if self.progress {
            eprintln!("  time shares: {}", solver.profile());
            eprintln!("{}", cost_table(&tenths));
        }
        Ok(history)
    }

    /// Writes `cost.csv`: the run's cost per window of its simulated time.
    fn write_cost(&self, windows: &[CostWindow]) -> Result<(), Box<dyn std::error::Error>> {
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
        std::fs::write(self.out.join("cost.csv"), csv)?;
        Ok(())
    }

    fn write_last_good<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        solver: &Solver<K, E, R, D>,
        e: &SolverError,
    ) {
        match VtkOutput::new(&self.out, &format!("{}_last_good", self.name))
            .and_then(|mut v| v.write(solver))
        {
            Ok(p) => eprintln!(
                "run stopped: {e}\nlast good state (t = {:.6} s) written to {}",
                solver.time(),
                p.display()
            ),
            Err(w) => eprintln!("run stopped: {e}\n(could not write the last good state: {w})"),
        }
    }

    fn plot_gauges<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        h: &History,
        solver: &Solver<K, E, R, D>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let names: Vec<String> = solver.materials().iter().map(|m| m.name.clone()).collect();
        let mut data: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (p, n) in names.iter().enumerate() {
            data.push((format!("front x, {n}"), h.front(p)));
            data.push((format!("max height, {n}"), h.max_height(p)));
        }
        let mut series: Vec<Series> = data
            .iter()
            .filter(|(_, pts)| !pts.is_empty())
            .map(|(n, pts)| Series {
                name: n,
                points: pts,
                style: SeriesStyle::Line,
                colour: None,
            })
            .collect();
        let shades = [[0, 0, 0], [110, 110, 110], [170, 170, 170]];
        for (k, (name, pts)) in self.references.iter().enumerate() {
            series.push(Series::markers(name, pts).with_colour(shades[k % shades.len()]));
        }
        if series.is_empty() {
            return Ok(());
        }
        let opts = PlotOptions {
            width_px: 900,
            height_px: 600,
            title: format!("{}: gauges", self.title),
            x_label: "t (s)".into(),
            y_label: "m".into(),
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
        };
        line_plot(&self.out.join("gauges.png"), &opts, &series)?;
        Ok(())
    }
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
