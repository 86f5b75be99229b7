//! Command-line options shared by the examples, on `clap`'s derive API.
//!
//! An example declares its own options in a `#[derive(clap::Parser)]`
//! struct and flattens [`CommonArgs`] into it:
//!
//! ```
//! use clap::Parser;
//! use sph::cli::CommonArgs;
//!
//! /// A column of water collapses.
//! #[derive(Parser)]
//! struct Args {
//!     #[command(flatten)]
//!     common: CommonArgs,
//!     /// Column width a (m).
//!     #[arg(long, allow_hyphen_values = true, default_value_t = 0.05715, value_parser = sph::cli::positive)]
//!     column_width: f64,
//! }
//!
//! let args = Args::try_parse_from(["demo", "--dx", "0.002", "--column-width", "0.1"])?;
//! assert_eq!(args.common.dx, Some(0.002));
//! assert_eq!(args.column_width, 0.1);
//! let refused = Args::try_parse_from(["demo", "--dx", "-1"]);
//! assert!(refused.is_err_and(|e| e.to_string().contains("--dx")));
//! # Ok::<(), clap::Error>(())
//! ```
//!
//! The common options: `--dx <m>`, `--t-end <s>`, `--out <dir>` (default
//! `out/<example>`), `--kernel wendland|cubic`, `--quick`, `--threads N`,
//! `--boundary dbc|mdbc|mdbc-freeslip`, `--memory-limit 8GB|none|available`,
//! `--f32`, `--frames N`, `--no-vtk`, `--gif`, `--gif-every <ms>`,
//! `--shifting`. Unknown options and malformed values are
//! refused by clap with the option's name and the value.

mod groups;

pub use groups::{BedArgs, ColumnArgs, ColumnRun, ProbeArgs, WaveArgs};

use crate::core::{
    BoundaryModel, DensityFilter, GradientCorrection, Integrator, LeavePolicy, MemoryLimit, Mls,
    Precision, PressureTerm, Shepard, Shifting, SolverConfig,
};
use crate::runner::{GifOptions, Runner};
use crate::threads::{init_global_pool, ThreadSetupError};
use std::path::PathBuf;

/// Kernel chosen on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum KernelChoice {
    /// Wendland C2 (default).
    #[default]
    Wendland,
    /// Cubic spline.
    Cubic,
}

/// Time integrator chosen on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegratorChoice {
    /// Symplectic position Verlet (two evaluations per step).
    Symplectic,
    /// Verlet with an Euler step every 40 (DualSPHysics' default).
    Verlet,
}

impl IntegratorChoice {
    /// The solver's integrator.
    pub fn integrator(self) -> Integrator {
        match self {
            Self::Symplectic => Integrator::Symplectic,
            Self::Verlet => Integrator::Verlet { euler_interval: 40 },
        }
    }
}

/// Density treatment chosen on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DensityChoice {
    /// δ-SPH density diffusion, δ = 0.1.
    Delta,
    /// MLS reinitialisation every 30 steps.
    Mls,
    /// Shepard reinitialisation every 30 steps.
    Shepard,
    /// Neither.
    None,
}

impl DensityChoice {
    /// The δ-SPH coefficient it sets in [`SolverConfig`].
    pub fn diffusion(self) -> Option<f64> {
        (self == Self::Delta).then_some(0.1)
    }

    /// The density filter it adds to the solver, if any.
    pub fn filter<const D: usize>(self) -> Option<Box<dyn DensityFilter<D>>> {
        match self {
            Self::Mls => Some(Box::new(Mls::new(30).expect("30 > 0"))),
            Self::Shepard => Some(Box::new(Shepard::new(30).expect("30 > 0"))),
            Self::Delta | Self::None => None,
        }
    }
}

/// The options every example takes.
#[derive(Debug, Clone, clap::Args)]
pub struct CommonArgs {
    /// Particle spacing Δx (m).
    #[arg(long, allow_hyphen_values = true, value_name = "M", value_parser = positive)]
    pub dx: Option<f64>,
    /// Simulated time (s).
    #[arg(long, allow_hyphen_values = true, value_name = "S", value_parser = positive)]
    pub t_end: Option<f64>,
    /// Output folder (default `out/<example>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Kernel.
    #[arg(long, value_enum, default_value_t)]
    pub kernel: KernelChoice,
    /// Coarse and short run (CI).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: one per core the process may use).
    #[arg(long, allow_hyphen_values = true, value_name = "N", value_parser = positive_count)]
    pub threads: Option<usize>,
    /// Wall model: dbc | mdbc (no-slip) | mdbc-freeslip.
    #[arg(long, value_name = "MODEL", value_parser = boundary)]
    pub boundary: Option<BoundaryModel>,
    /// Memory the scene may use: a size (8GB, 512MiB), none, or available.
    #[arg(long, value_name = "SIZE")]
    pub memory_limit: Option<MemoryLimit>,
    /// The pair sweep in single precision (`Precision::F32`; positions and
    /// integration stay `f64`).
    #[arg(long)]
    pub f32: bool,
    /// What a fluid particle that leaves the domain does: remove (counted,
    /// up to 1 % of a phase's mass; the default) or stop.
    #[arg(long, value_name = "POLICY", value_parser = leave_domain)]
    pub leave_domain: Option<LeavePolicy>,
    /// Number of VTK frames.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "N",
        default_value_t = 50
    )]
    pub frames: usize,
    /// Do not write VTK frames.
    #[arg(long)]
    pub no_vtk: bool,
    /// Write an animated GIF of the run (`<out>/<example>.gif`).
    #[arg(long)]
    pub gif: bool,
    /// Simulated time between GIF frames (ms; at most 150 frames a run).
    #[arg(long, allow_hyphen_values = true, value_name = "MS", default_value_t = 20.0, value_parser = positive)]
    pub gif_every: f64,
    // ---- Particle shifting (issue 39, item 2) ----
    /// Fickian particle shifting after each step (`Shifting::DEFAULT`:
    /// A = 2, at most 0.1 dx a step, surface below lambda = 0.55).
    #[arg(long)]
    pub shifting: bool,

    // --- Impact pressures (issue 39, item 3) ---
    /// The Riemann pressure term of Zhang, Hu & Adams (2017) with the
    /// limiter's coefficient η (3 in the paper; `PressureTerm::Riemann`);
    /// the standard term when absent.
    #[arg(long, allow_hyphen_values = true, value_name = "ETA", value_parser = positive)]
    pub riemann: Option<f64>,
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// The kernel-gradient-corrected pressure term of Bonet & Lok (1999)
    /// (`GradientCorrection::DEFAULT`: identity below lambda = 0.55, the
    /// whole correction above 0.85).
    #[arg(long)]
    pub kgc: bool,
}

impl CommonArgs {
    /// Makes `--memory-limit` the process-wide default and sets up rayon's
    /// global pool (`--threads`; this thread in it, one core per worker),
    /// on which solvers with `threads` unset in their config step.
    pub fn setup(&self) -> Result<(), ThreadSetupError> {
        if let Some(limit) = self.memory_limit {
            limit.set_as_default();
        }
        init_global_pool(self.threads).map(|_| ())
    }

    /// `--out`, or `out/<example>`.
    pub fn out_dir(&self, example: &str) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(example))
    }

    /// VTK frames to write: `--frames`, 0 with `--no-vtk`.
    pub fn vtk_frames(&self) -> usize {
        if self.no_vtk {
            0
        } else {
            self.frames
        }
    }

    /// Sets the runner's outputs from the options: VTK frames
    /// ([`vtk_frames`](Self::vtk_frames)) and, with `--gif`, the animation.
    pub fn apply(&self, runner: &mut Runner) {
        runner.frames = self.vtk_frames();
        runner.gif = self.gif.then(|| GifOptions::every(1e-3 * self.gif_every));
    }

    /// The runner of `example`'s outputs in [`out_dir`](Self::out_dir),
    /// named after it, with the options' frames and GIF
    /// ([`apply`](Self::apply)).
    pub fn runner(&self, example: &str, snapshot_box: ((f64, f64), (f64, f64))) -> Runner {
        let mut runner = Runner::new(self.out_dir(example), example, snapshot_box);
        self.apply(&mut runner);
        runner
    }

    /// `base` with the pair sweep's precision (`--f32`), the wall model
    /// (`--boundary`, default DBC), with `--shifting` particle shifting and
    /// the pressure term (`--riemann`) and with `--kgc` its kernel-gradient
    /// correction of the options.
    pub fn config(&self, base: SolverConfig) -> SolverConfig {
        SolverConfig {
            precision: self.precision(),
            boundary: self.boundary_or(BoundaryModel::Dbc),
            leave_domain: self.leave_domain.unwrap_or(base.leave_domain),
            shifting: if self.shifting {
                Some(Shifting::DEFAULT)
            } else {
                base.shifting
            },
            pressure_term: self
                .riemann
                .map_or(base.pressure_term, |eta| PressureTerm::Riemann { eta }),
            gradient_correction: if self.kgc {
                Some(GradientCorrection::DEFAULT)
            } else {
                base.gradient_correction
            },
            ..base
        }
    }

    /// `--f32`: the pair sweep's arithmetic.
    pub fn precision(&self) -> Precision {
        if self.f32 {
            Precision::F32
        } else {
            Precision::F64
        }
    }

    /// `--boundary`, or `default`.
    pub fn boundary_or(&self, default: BoundaryModel) -> BoundaryModel {
        self.boundary.unwrap_or(default)
    }

    /// `--dx`, else `quick` with `--quick`, else `full`.
    pub fn dx_or(&self, full: f64, quick: f64) -> f64 {
        self.dx.unwrap_or(if self.quick { quick } else { full })
    }

    /// `--t-end`, else `quick` with `--quick`, else `full`.
    pub fn t_end_or(&self, full: f64, quick: f64) -> f64 {
        self.t_end.unwrap_or(if self.quick { quick } else { full })
    }
}

/// A finite number.
pub fn finite(v: &str) -> Result<f64, String> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("expected a finite number, got {v:?}"))
}

/// A finite number > 0.
pub fn positive(v: &str) -> Result<f64, String> {
    let x = finite(v)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be > 0, got {v}"))
    }
}

/// A finite number ≥ 0.
pub fn non_negative(v: &str) -> Result<f64, String> {
    let x = finite(v)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("must be >= 0, got {v}"))
    }
}

/// A whole number ≥ 1.
pub fn positive_count(v: &str) -> Result<usize, String> {
    v.parse::<usize>()
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| format!("expected a positive integer, got {v:?}"))
}

/// A point `x:y` or `x:y:z` (m).
pub fn point(v: &str) -> Result<Vec<f64>, String> {
    v.split(':').map(finite).collect()
}

/// A wall model name.
pub fn boundary(v: &str) -> Result<BoundaryModel, String> {
    BoundaryModel::parse(v)
        .ok_or_else(|| format!("expected dbc, mdbc, mdbc-noslip or mdbc-freeslip, got {v:?}"))
}

/// A policy for particles that leave the domain.
pub fn leave_domain(v: &str) -> Result<LeavePolicy, String> {
    LeavePolicy::parse(v).ok_or_else(|| format!("expected remove or stop, got {v:?}"))
}

/// Runs an example's body: an error is printed as `<name>: <error>` and
/// the process exits with status 1.
pub fn exit_on_error(name: &str, body: impl FnOnce() -> Result<(), Box<dyn std::error::Error>>) {
    if let Err(e) = body() {
        eprintln!("{name}: {e}");
        std::process::exit(1);
    }
}

/// Runs code generic over the kernel with the kernel `--kernel` chose, of
/// smoothing length `h`: either a block that names it (the block is
/// compiled once per kernel type), or a generic function that takes it as
/// its last argument. `?` propagates a kernel error (a smoothing length
/// out of range) from the enclosing function.
///
/// ```
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use sph::core::{Material, SceneBuilder, Solver, SolverConfig};
/// use sph::eos::Tait;
/// use sph::rheology::Newtonian;
/// let dx = 0.02;
/// let mut scene = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.1, -0.1], [0.5, 0.5])?;
/// let water = scene.add_material(Material::new("water", Tait::new(1000.0, 20.0)?, Newtonian::new(1e-3)?))?;
/// scene.fill_box("column", water, [0.0, 0.0], [0.1, 0.2])?;
/// scene.add_tank("tank", water, [0.0, 0.0], [0.4, 0.3], 3)?;
/// let scene = scene.build()?;
/// let steps = sph::with_kernel!(sph::cli::KernelChoice::Cubic, 1.5 * dx, |kernel| {
///     let mut solver = Solver::new(scene, kernel, SolverConfig::default())?;
///     solver.run_until(0.001, |_| {})?;
///     solver.steps()
/// });
/// assert!(steps > 0);
/// # Ok(())
/// # }
/// ```
#[macro_export]
macro_rules! with_kernel {
    ($choice:expr, $h:expr, |$k:ident| $body:expr) => {
        match $choice {
            $crate::cli::KernelChoice::Wendland => {
                let $k = $crate::kernels::WendlandC2::new($h)?;
                $body
            }
            $crate::cli::KernelChoice::Cubic => {
                let $k = $crate::kernels::CubicSpline::new($h)?;
                $body
            }
        }
    };
    ($choice:expr, $h:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match $choice {
            $crate::cli::KernelChoice::Wendland => {
                $f($($arg,)* $crate::kernels::WendlandC2::new($h)?)
            }
            $crate::cli::KernelChoice::Cubic => {
                $f($($arg,)* $crate::kernels::CubicSpline::new($h)?)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct Demo {
        #[command(flatten)]
        common: CommonArgs,
        #[command(flatten)]
        probes: ProbeArgs,
        #[arg(long, allow_hyphen_values = true, default_value_t = 1.0, value_parser = positive)]
        column_width: f64,
    }

    fn p(args: &[&str]) -> Result<Demo, String> {
        Demo::try_parse_from(std::iter::once("demo").chain(args.iter().copied()))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn parses_common_and_extra_options() {
        let a = p(&[
            "--dx",
            "0.002",
            "--t-end=0.5",
            "--kernel",
            "cubic",
            "--quick",
            "--column-width",
            "0.1",
            "--threads",
            "2",
            "--boundary",
            "mdbc",
            "--memory-limit",
            "8GB",
        ])
        .unwrap();
        assert_eq!(a.common.dx, Some(0.002));
        assert_eq!(a.common.t_end, Some(0.5));
        assert_eq!(a.common.kernel, KernelChoice::Cubic);
        assert!(a.common.quick);
        assert_eq!(a.common.threads, Some(2));
        assert_eq!(a.column_width, 0.1);
        assert_eq!(a.common.out_dir("demo"), PathBuf::from("out/demo"));
        assert_eq!(a.common.boundary, BoundaryModel::parse("mdbc"));
        assert_eq!(
            a.common.memory_limit,
            Some(MemoryLimit::Bytes(8_000_000_000))
        );
        assert_eq!(a.common.vtk_frames(), 50);
        assert_eq!(p(&["--no-vtk"]).unwrap().common.vtk_frames(), 0);
    }

    #[test]
    fn probe_points_parse_and_bad_coordinates_are_named() {
        let a = p(&[
            "--pressure-probe",
            "0.3:0.01;0.5:0.02",
            "--level-probe",
            "0.1,0.2",
        ])
        .unwrap();
        assert_eq!(
            a.probes.pressure_probe,
            vec![vec![0.3, 0.01], vec![0.5, 0.02]]
        );
        assert_eq!(a.probes.level_probe, vec![0.1, 0.2]);
        assert!(p(&["--pressure-probe", "0.3:x"])
            .unwrap_err()
            .contains("--pressure-probe"));
    }

    #[test]
    fn bad_values_name_the_option() {
        assert!(p(&["--dx", "-1"]).unwrap_err().contains("--dx"));
        assert!(p(&["--dx", "abc"]).unwrap_err().contains("\"abc\""));
        assert!(p(&["--dx", "inf"]).unwrap_err().contains("--dx"));
        assert!(p(&["--kernel", "gauss"]).unwrap_err().contains("gauss"));
        assert!(p(&["--bogus"]).unwrap_err().contains("--bogus"));
        assert!(p(&["--threads", "0"]).unwrap_err().contains("--threads"));
        assert!(p(&["--boundary", "slip"])
            .unwrap_err()
            .contains("--boundary"));
        assert!(p(&["--memory-limit", "lots"])
            .unwrap_err()
            .contains("--memory-limit"));
        assert!(p(&["--column-width", "0"])
            .unwrap_err()
            .contains("--column-width"));
        assert!(p(&["--dx"]).unwrap_err().contains("value is required"));
    }
}
