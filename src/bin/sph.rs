//! `sph`: runs, checks and resumes scene files (`docs/scene-file.md`).
//!
//! ```text
//! sph run scenes/dam_break.toml [--set run.t_end=0.1 …] [--out DIR] [--shifting] [--kgc]
//! sph check scenes/dam_break.toml
//! sph resume out/dam_break/checkpoint.ckpt
//! sph validate --quick [--only couette,stability] [--out DIR]
//! sph compare scenes/dam_break.toml --b solver.precision='"f32"' [--threads 2]
//! sph compare scenes/dam_break.toml --threads 2 --b run.threads=1 --blocks 10
//! ```

use clap::{Parser, Subcommand};
use sph::scene_file::{check, compare_from, run, RunOptions, SceneFile};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Parser)]
#[command(
    name = "sph",
    version,
    about = "Smoothed particle hydrodynamics: run, check and resume scene files; write the validation report"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a scene file: outputs, progress, summary and the error against its reference.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Overrides a value: `key.path=value` (for instance `run.t_end=0.1`, `parameters.dx="a/12"`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output folder (default: the file's output.folder, or out/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: the file's run.threads, or every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Stop after the first step that reaches this time (s), writing a
        /// checkpoint to resume from (as Ctrl-C does).
        #[arg(long, value_name = "SECONDS")]
        stop_at: Option<f64>,
        /// What a fluid particle that leaves the domain does: `remove`
        /// (counted, up to solver.removed_mass_limit of a phase's mass) or
        /// `stop` (as `--set solver.leave_domain="…"`).
        #[arg(long, value_name = "POLICY", value_parser = ["remove", "stop"])]
        leave_domain: Option<String>,
        /// Fickian particle shifting with its default coefficients (the
        /// same as `--set solver.shifting='"fickian"'`).
        #[arg(long)]
        shifting: bool,
        /// The kernel-gradient-corrected pressure term with its default
        /// thresholds (the same as `--set
        /// solver.gradient_correction='"bonet_lok"'`).
        #[arg(long)]
        kgc: bool,
    },
    /// Validates a scene file, prints its particle counts, first time step and an estimate of the run time.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Overrides a value, as for `run`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Continues a run from its checkpoint (the run folder's scene.toml describes it).
    Resume {
        /// The checkpoint (`<out>/checkpoint.ckpt`).
        checkpoint: PathBuf,
        /// Worker threads.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Times two variants of a scene in one process, alternating blocks of
    /// the run, and prints their wall-time ratio: A is the file (with
    /// `--set`), B the same with the `--b` values too.
    Compare {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Overrides a value in both runs, as for `run`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Overrides a value in run B only (for instance `solver.precision="f32"`).
        #[arg(
            long = "b",
            value_name = "KEY=VALUE",
            required_unless_present = "b_from"
        )]
        b_sets: Vec<String>,
        /// Run B continues from this checkpoint (of the same scene, for
        /// instance `sph run … --stop-at 0.45`) for the span A runs from 0:
        /// with `--set run.t_end=…`, the late phase's cost per particle and
        /// step against the first's, measured side by side.
        #[arg(long = "b-from", value_name = "CHECKPOINT")]
        b_from: Option<PathBuf>,
        /// Worker threads of A, and of B unless `--b run.threads=N` gives
        /// B its own (then the parallel efficiency is printed too).
        #[arg(long)]
        threads: Option<usize>,
        /// Slices of the run the two alternate over.
        #[arg(long, default_value_t = 20)]
        blocks: usize,
    },
    /// Writes the validation report: every case with a reference at three
    /// resolutions, with its error against its run time (sph::validation).
    Validate {
        /// Coarse resolutions (a smoke run, minutes instead of an hour).
        #[arg(long)]
        quick: bool,
        /// Comma-separated case names (default: all).
        #[arg(long, value_name = "CASES", value_delimiter = ',')]
        only: Vec<String>,
        /// Output folder (default: out/validate).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads.
        #[arg(long)]
        threads: Option<usize>,
        /// Arithmetic of the pair sweep in every run: `f64` or `f32`.
        #[arg(long, default_value = "f64", value_parser = ["f64", "f32"])]
        precision: String,
    },
}

fn main() -> ExitCode {
    match dispatch(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        // Stopped on request (--stop-at, Ctrl-C): resumable, not a failure
        // of the run; Ctrl-C exits 130 as shells expect.
        Err(e) if e.downcast_ref::<sph::runner::Interrupted>().is_some() => {
            eprintln!("sph: {e}");
            if INTERRUPTED.load(Ordering::SeqCst) {
                ExitCode::from(130)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("sph: {e}");
            ExitCode::from(1)
        }
    }
}

/// Whether Ctrl-C was pressed.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // Ctrl-C: stop after the current step (writing a checkpoint when the
    // file asks for them); a second Ctrl-C exits at once.
    let _ = ctrlc::set_handler(move || {
        INTERRUPTED.store(true, Ordering::SeqCst);
        if f.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: stopping after this step");
    });
    flag
}

fn start(
    file: &SceneFile,
    path: &Path,
    threads: Option<usize>,
    opts: RunOptions,
) -> Result<(), Box<dyn std::error::Error>> {
    sph::threads::init_global_pool(threads.or(file.run.threads))?;
    let report = run(file, path, &opts)?;
    println!("{}", report.summary);
    if let Some(r) = report.reference {
        println!("{r}");
    }
    println!("outputs in {}", report.out.display());
    Ok(())
}

fn dispatch(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    let progress_bar = std::io::stderr().is_terminal();
    match cli.command {
        Command::Run {
            scene,
            sets,
            out,
            threads,
            stop_at,
            leave_domain,
            shifting,
            kgc,
        } => {
            let mut sets = sets;
            if let Some(policy) = leave_domain {
                sets.push(format!("solver.leave_domain=\"{policy}\""));
            }
            if shifting {
                sets.push("solver.shifting=\"fickian\"".to_string());
            }
            if kgc {
                sets.push("solver.gradient_correction=\"bonet_lok\"".to_string());
            }
            let (file, text) = SceneFile::load_effective(&scene, &sets)?;
            let folder = out.clone().unwrap_or_else(|| {
                PathBuf::from(
                    file.output
                        .folder
                        .clone()
                        .unwrap_or_else(|| format!("out/{}", file.scene.name)),
                )
            });
            sph::io::writable_dir(&folder)?;
            // The run folder keeps the scene as run, for `sph resume`.
            std::fs::write(folder.join("scene.toml"), text)?;
            let opts = RunOptions {
                out: Some(folder),
                progress: true,
                progress_bar,
                interrupt: Some(interrupt_flag()),
                resume_from: None,
                stop_at,
            };
            start(&file, &scene, threads, opts)
        }
        Command::Check { scene, sets } => {
            let file = SceneFile::load(&scene, &sets)?;
            sph::threads::init_global_pool(file.run.threads)?;
            let r = check(&file, &scene)?;
            println!("{}: valid", scene.display());
            for (name, fluid, wall) in &r.particles {
                println!("  material {name:?}: {fluid} fluid and {wall} boundary particles");
            }
            println!("  domain {:?} to {:?} m", r.domain.0, r.domain.1);
            println!("  solver storage about {}", r.memory);
            println!(
                "  first time step {:.3e} s, limited by the {} criterion",
                r.first_dt.0, r.first_dt.1
            );
            println!(
                "  {:.3} ms per step measured; about {:.0} steps, {:.0} s of wall time to run.t_end",
                1e3 * r.seconds_per_step,
                r.estimate.0,
                r.estimate.1
            );
            Ok(())
        }
        Command::Compare {
            scene,
            sets,
            b_sets,
            b_from,
            threads,
            blocks,
        } => {
            // `--threads` is A's (and B's, unless `--b run.threads=…`).
            let mut sets = sets;
            if let Some(n) = threads {
                sets.push(format!("run.threads={n}"));
            }
            let a = SceneFile::load(&scene, &sets)?;
            let all: Vec<String> = sets.iter().chain(&b_sets).cloned().collect();
            let b = SceneFile::load(&scene, &all)?;
            let r = compare_from(&a, &b, &scene, blocks, b_from.as_deref())?;
            println!("A: {}", r.summaries[0]);
            let what = match (&b_from, b_sets.is_empty()) {
                (Some(c), true) => format!("from {}", c.display()),
                (Some(c), false) => format!("{}, from {}", b_sets.join(" "), c.display()),
                (None, _) => b_sets.join(" "),
            };
            println!("B ({what}): {}", r.summaries[1]);
            let [q1, med, q3] = r.quartiles();
            println!(
                "wall B/A {:.3} over the run ({:.1} s against {:.1} s); per block: median {med:.3}, quartiles {q1:.3}–{q3:.3} over {blocks} blocks",
                r.ratio(),
                r.walls[1],
                r.walls[0]
            );
            if b_from.is_some() {
                println!(
                    "B from t = {:.4} s: {} steps against A's {} from t = 0; cost per particle and step B/A {:.3}",
                    r.starts[1],
                    r.steps[1],
                    r.steps[0],
                    r.cost_ratio()
                );
            }
            if let Some(e) = r.efficiency() {
                let per: Vec<String> = r
                    .block_efficiencies()
                    .iter()
                    .map(|e| format!("{e:.2}"))
                    .collect();
                println!(
                    "parallel efficiency {e:.3} ({} against {} threads); per block: {}",
                    r.threads[0].max(r.threads[1]),
                    r.threads[0].min(r.threads[1]),
                    per.join(" ")
                );
            }
            Ok(())
        }
        Command::Resume {
            checkpoint,
            threads,
        } => {
            let dir = checkpoint.parent().unwrap_or(Path::new("."));
            let scene = dir.join("scene.toml");
            let file = SceneFile::load(&scene, &[])?;
            let opts = RunOptions {
                out: Some(dir.to_path_buf()),
                progress: true,
                progress_bar,
                interrupt: Some(interrupt_flag()),
                resume_from: Some(checkpoint.clone()),
                stop_at: None,
            };
            start(&file, &scene, threads, opts)
        }
        Command::Validate {
            quick,
            only,
            out,
            threads,
            precision,
        } => {
            sph::threads::init_global_pool(threads)?;
            let summary = sph::validation::write_report(&sph::validation::ValidationOptions {
                quick,
                out: out.unwrap_or_else(|| PathBuf::from("out/validate")),
                only,
                precision: sph::core::Precision::parse(&precision).unwrap_or_default(),
            })?;
            println!(
                "validation report: {} (total {:.0} s)",
                summary.markdown.display(),
                summary.total_seconds
            );
            Ok(())
        }
    }
}
