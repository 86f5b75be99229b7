//! Two fluids behind a thin middle wall (shared/paper.md §3.2): a water
//! column (left) and a column of the Bingham mud of §3.1 (right), each
//! against the outer wall of its own compartment, collapse towards a middle
//! wall of boundary particles. The example runs the shared case, then each
//! fluid alone in the same geometry, and reports per fluid the largest
//! difference in front and height between the shared and the solo run: the
//! phases must not feel each other through the wall.
//!
//! All three runs take one fixed time step by default (`--dt common`: the
//! smaller of the mud's viscous and the acoustic limit, with a margin,
//! checked against every adaptive limit), so that only the presence of the
//! other fluid differs; `--dt adaptive` lets each run choose its own. The
//! measured differences are in docs/measured.md.
//!
//! ```text
//! cargo run --release --example two_fluids_wall                    # dx 2.5 mm, 1.2 s, three runs
//! cargo run --release --example two_fluids_wall -- --quick         # coarse and short
//! cargo run --release --example two_fluids_wall -- --wall-layers 3 # thinner wall: wall particles see both fluids
//! ```

use clap::Parser;
use sph::cli::{positive, positive_count, CommonArgs};
use sph::core::{Integrator, Solver, SolverConfig};
use sph::kernels::Kernel;
use sph::report::{isolation_report, IsolationMonitor, IsolationRun};
use sph::rheology::Bingham;
use sph::scenes::{Contents, TwoFluidsWall};

/// Water and mud behind a middle wall: shared run against solo runs.
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Particle layers of the middle wall (at least 3).
    #[arg(long, allow_hyphen_values = true, default_value_t = 6, value_parser = positive_count)]
    wall_layers: usize,
    /// Inner length of each compartment (m).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.25, value_parser = positive)]
    compartment_length: f64,
    /// Mud yield stress (Pa).
    #[arg(long, allow_hyphen_values = true, default_value_t = 25.0, value_parser = sph::cli::non_negative)]
    yield_stress: f64,
    /// Bingham regularisation α of the mud.
    #[arg(long, allow_hyphen_values = true, default_value_t = 1000.0, value_parser = positive)]
    alpha: f64,
    /// Monaghan's artificial viscosity α.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.02, value_parser = sph::cli::non_negative)]
    artificial_viscosity: f64,
    /// Time step: one fixed step for the three runs, or adaptive per run.
    #[arg(long, default_value = "common", value_parser = ["common", "adaptive"])]
    dt: String,
}

fn main() {
    sph::cli::exit_on_error("two_fluids_wall", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let mut case = TwoFluidsWall::study();
    case.dx = args.common.dx_or(case.dx, 0.005);
    case.middle_wall_layers = args.wall_layers;
    case.compartment_length = args.compartment_length;
    case.mud_yield_stress = args.yield_stress;
    case.mud_alpha = args.alpha;
    let t_end = args.common.t_end_or(1.2, 0.4);
    let h = 1.5 * case.dx;
    let common_dt = (args.dt == "common").then(|| case.common_time_step(h));
    let config = args.common.config(SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: args.artificial_viscosity,
        density_diffusion: Some(0.1),
        fixed_dt: common_dt,
        ..SolverConfig::default()
    });
    let s = 2.0 * h;
    println!(
        "two_fluids_wall: {case:?}\n  t_end {t_end} s, h = 1.5 dx = {h:.3e} m (support {s:.3e} m), Symplectic, time step: {}",
        common_dt.map_or("adaptive per run".to_string(), |dt| format!("common fixed {dt:.3e} s"))
    );
    println!("{}", case.wall_line(s));
    let mut runs = Vec::new();
    for contents in [Contents::Both, Contents::WaterOnly, Contents::MudOnly] {
        let c = case.with_contents(contents);
        println!("\n== run {}: {contents:?}", contents.label());
        runs.push(sph::with_kernel!(
            args.common.kernel,
            h,
            simulate(&args, &c, config.clone(), t_end)
        )?);
    }
    let runs: [IsolationRun; 3] = runs.try_into().expect("three runs");
    println!("{}", isolation_report(&case, &runs, common_dt, t_end));
    let out = args.common.out_dir("two_fluids_wall");
    println!("outputs in {}/{{both,water_only,mud_only}}", out.display());
    Ok(())
}

fn simulate<K: Kernel<2>>(
    args: &Args,
    case: &TwoFluidsWall,
    config: SolverConfig,
    t_end: f64,
    kernel: K,
) -> Result<IsolationRun, Box<dyn std::error::Error>> {
    let mut solver = Solver::new(case.build::<Bingham>()?, kernel, config)?;
    let label = case.contents.label();
    let mut runner = args.common.runner("two_fluids_wall", case.snapshot_box());
    runner.out = runner.out.join(label);
    runner.title = format!("two fluids behind a middle wall ({label})");
    runner.snapshots = TwoFluidsWall::snapshots(t_end);
    let mut monitor = IsolationMonitor::new(&solver);
    runner.run_with(&mut solver, t_end, &mut |s| monitor.observe(case, s))?;
    let (run, lines) = monitor.finish(case, &solver);
    println!("{lines}");
    Ok(run)
}
