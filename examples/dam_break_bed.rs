//! Dam break over a mobile bed (shared/paper.md §3.3): a 0.38 m × 0.15 m
//! reservoir behind a gate lifted at 1.5 m/s floods a channel whose bed is
//! covered by a PEO layer (`--bed peo`, default) or a saturated sand bed
//! with overburden χ and MLS: frictional (`--bed sediment`, yield stress
//! χ tan φ, [`sph::scenes::BedKind::sand`]) or the study's constant-yield
//! Bingham bed (`--bed bingham`).
//! Reports the wave front and bore against Stoker's shallow-water solution.
//!
//! ```text
//! cargo run --release --example dam_break_bed
//! cargo run --release --example dam_break_bed -- --bed-depth 0.018
//! cargo run --release --example dam_break_bed -- --bed sediment --density-ratio 2.5
//! ```

use clap::Parser;
use sph::cli::{positive, BedArgs, CommonArgs, IntegratorChoice, ProbeArgs};
use sph::core::{Mls, Scene, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::Kernel;
use sph::rheology::{Bingham, Newtonian, Viscoplastic};
use sph::scenes::{BedKind, DamBreakBed, SceneRheology};

/// Dam break over a PEO or sediment bed, against Stoker's solution.
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    #[command(flatten)]
    probes: ProbeArgs,
    /// Bed layer depth (m); 0.018 is the classic set-up.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.015, value_parser = positive)]
    bed_depth: f64,
    #[command(flatten)]
    bed: BedArgs,
    /// Time integrator.
    #[arg(long, value_enum, default_value = "verlet")]
    integrator: IntegratorChoice,
    /// Sediment bed without the MLS filter.
    #[arg(long)]
    no_mls: bool,
}

fn main() {
    sph::cli::exit_on_error("dam_break_bed", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let mut case = DamBreakBed::study(args.bed_depth);
    case.dx = args.common.dx_or(case.dx, args.bed_depth / 2.0);
    let t_end = args.common.t_end_or(1.0, 0.3);
    case.bed = args.bed.bed();
    let config = args.common.config(SolverConfig {
        integrator: args.integrator.integrator(),
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    });
    let integrator = config.integrator;
    println!("dam_break_bed: {case:?}, t_end {t_end} s, {integrator:?}");
    match case.bed {
        BedKind::Peo => build::<Newtonian>(&args, &case, config, t_end),
        BedKind::Sediment { .. } => build::<Bingham>(&args, &case, config, t_end),
        BedKind::Granular { .. } => build::<Viscoplastic>(&args, &case, config, t_end),
    }
}

/// The scene with the bed's rheology type, on the chosen kernel.
fn build<R: SceneRheology>(
    args: &Args,
    case: &DamBreakBed,
    config: SolverConfig,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let (scene, h) = (case.build::<R>()?, 1.5 * case.dx);
    sph::with_kernel!(
        args.common.kernel,
        h,
        simulate(args, case, scene, config, t_end)
    )
}

fn simulate<K: Kernel<2>, R: SceneRheology>(
    args: &Args,
    case: &DamBreakBed,
    scene: Scene<2, Tait, R>,
    config: SolverConfig,
    t_end: f64,
    kernel: K,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut solver = Solver::new(scene, kernel, config)?;
    if case.bed != BedKind::Peo && !args.no_mls {
        solver = solver.with_density_filter(Box::new(Mls::new(30)?));
    }
    let mut runner = args.common.runner("dam_break_bed", case.snapshot_box());
    let out = runner.out.clone();
    args.probes.apply(&mut runner);
    runner.title = "dam break over a mobile bed".into();
    runner.snapshots = DamBreakBed::snapshots(t_end);
    let mass0 = solver.phase_masses();
    // The bore front (where the surface first exceeds the mean of h1 and
    // h_m) at the study's instants.
    let mut tracker = case.bore_tracker(&DamBreakBed::INSTANTS)?;
    std::fs::create_dir_all(&out)?;
    tracker.write_to(&out.join("bore_front.csv"), None)?;
    runner.references = vec![("bore front, Stoker".into(), tracker.reference_front(t_end))];
    let history = runner.run_with(&mut solver, t_end, &mut |s| tracker.observe(s))?;
    println!("{}", tracker.table(&history));
    let summary = solver.summary();
    let conserved = solver.phase_masses() == mass0;
    println!("{summary}; phase masses conserved exactly: {conserved}");
    if let Some(line) = tracker.summary() {
        println!("{line}; wall {:.2} s", summary.wall_time);
    }
    println!("outputs in {}", out.display());
    Ok(())
}
