//! Running a scene (2-D or 3-D) with the outputs every example writes: the gauge
//! CSV, the VTK series, PNG snapshots at given instants, a PNG plot of the
//! gauges, progress on stderr, and the last good state when a run fails.
//!
//! [`Runner::run_with`] is the sequence; each output has its room:
//! `gauges` (the gauge file and [`History`]), `frames` (VTK, snapshots,
//! GIF), `checkpoints` (checkpoints, interruption, the last good state),
//! `progress` (progress, [`cost_table`], `cost.csv`) and `plots`
//! (`gauges.png`). The rooms import only from this module. With the `mpi`
//! feature, `distributed` runs a dam break over MPI (`dam_break_mpi`).

mod checkpoints;
#[cfg(feature = "mpi")]
pub mod distributed;
mod frames;
mod gauges;
mod plots;
mod progress;

pub use checkpoints::Interrupted;
pub use gauges::History;
pub use progress::cost_table;

use crate::core::Solver;
use crate::eos::Eos;
use crate::kernels::Kernel;
use crate::output::{ColourBy, View};
use crate::rheology::Rheology;
use checkpoints::Checkpoints;
use frames::Frames;
use gauges::Gauges;
use progress::Progress;
use std::ops::ControlFlow;
use std::path::PathBuf;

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
    /// ([`free_fall_scale`](crate::output::free_fall_scale)), the same for a resumed run.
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

/// Why a run stopped early from the runner's side.
enum Stop {
    Output(OutputFailed),
    Interrupted(Interrupted),
}

/// Instants every `every` s from `next` on (frames, gauge samples,
/// progress lines, GIF frames, checkpoints).
#[derive(Debug, Clone, Copy)]
struct Clock {
    next: f64,
    every: f64,
}

impl Clock {
    /// Every `every` s from 0.
    fn new(every: f64) -> Self {
        Self { next: 0.0, every }
    }

    /// Advances past `reached` (t₀ + ε) as the run had advanced it.
    fn past(&mut self, reached: f64) {
        while reached >= self.next {
            self.next += self.every;
        }
    }

    /// Moves to the next instant.
    fn advance(&mut self) {
        self.next += self.every;
    }

    /// Whether `reached` (t + ε) is at or past the next instant, moving on
    /// if so.
    fn due(&mut self, reached: f64) -> bool {
        let due = reached >= self.next;
        if due {
            self.advance();
        }
        due
    }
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
        let t0 = solver.time();
        let eps = 1e-9 * t_end;
        let mut gauges = Gauges::open(self, solver, t_end)?;
        let mut frames = Frames::open(self, solver, t_end)?;
        let mut progress = Progress::new(self, t_end);
        if t0 > 0.0 {
            // The instants the run had reached, advanced as it advanced them.
            frames.past(t0 + eps);
            gauges.past(t0 + eps);
            progress.past(t0 + eps);
        }
        let mut checkpoints = Checkpoints::new(self, t0 + eps);
        let mut first_reported = solver.removed().first.is_some();
        let result = solver.run_until_break(t_end, |s| {
            let mut io_error: Option<Box<dyn std::error::Error>> = None;
            each_step(s);
            if !first_reported {
                if let Some(f) = &s.removed().first {
                    first_reported = true;
                    if self.progress {
                        eprintln!(
                            "\rfirst particle removed: id {} (phase {}) left the domain at {:?} m, t = {:.6} s (step {}); the run goes on",
                            f.id, f.phase, f.position, f.time, f.step
                        );
                    }
                }
            }
            gauges.count_pairs(s);
            let t = s.time();
            gauges.sample(s, t + eps, t_end, &mut io_error);
            frames.write(self, s, t + eps, &mut io_error);
            progress.show(s, (t, eps, t_end));
            checkpoints.periodic(s, (t + eps, t_end), &mut io_error);
            if let Some(source) = io_error {
                return ControlFlow::Break(Stop::Output(OutputFailed {
                    step: s.steps(),
                    time: s.time(),
                    source,
                }));
            }
            checkpoints.on_request(self, s, (t, eps, t_end))
        });
        progress.finish();
        let gif_finished = frames.finish_gif();
        let (history, flushed) = gauges.finish();
        match result {
            Err(e) => {
                checkpoints.last_good(self, solver, &e);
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
        frames.write_sequences(self)?;
        checkpoints.at_end(solver)?;
        self.plot_gauges(&history, solver)?;
        progress::report_cost(self, solver, t0, t_end)?;
        Ok(history)
    }
}
