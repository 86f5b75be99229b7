//! 3-D dam breaks: SPHERIC Test 2 (the MARIN dam break with a box,
//! Kleefsman et al. 2005) against its measured water levels and box
//! pressures, and DualSPHysics' own 3-D `CaseDambreak` as a timing preset.
//!
//! ```text
//! cargo run --release --example dam_break_3d                  # SPHERIC Test 2, dx = 0.04 m, 3 s
//! cargo run --release --example dam_break_3d -- --quick       # dx = 0.08 m, 1 s
//! cargo run --release --example dam_break_3d -- --boundary mdbc
//! cargo run --release --example dam_break_3d -- --preset dualsphysics-dambreak3d
//! ```

use clap::Parser;
use sph::cli::{positive, CommonArgs};
use sph::core::{Solver, SolverConfig};
use sph::kernels::CubicSpline;
use sph::output::ColourBy;
use sph::report::{run_summary, spheric_test2_report};
use sph::rheology::Newtonian;
use sph::runner::Runner;
use sph::scenes::{DsphDamBreak3d, SphericTest2};

/// SPHERIC Test 2, or DualSPHysics' CaseDambreak with --preset.
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// dualsphysics-dambreak3d: DualSPHysics' CaseDambreak (1.6 x 0.67 x 0.4 m tank, dx 0.02).
    #[arg(long, value_parser = ["dualsphysics-dambreak3d"])]
    preset: Option<String>,
    /// Smoothing length / dx [SPHERIC 1.3; preset sqrt 3].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    h_factor: Option<f64>,
}

fn main() {
    sph::cli::exit_on_error("dam_break_3d", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    if args.preset.is_some() {
        return dualsphysics(&args);
    }
    let dx = args.common.dx_or(0.04, 0.08);
    let t_end = args.common.t_end_or(3.0, 1.0);
    let case = SphericTest2::new(dx);
    let h = args.h_factor.unwrap_or(1.3) * dx;
    let config = args.common.config(SolverConfig {
        cfl: 0.2,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    });
    println!(
        "dam_break_3d (SPHERIC Test 2): dx = {dx} m, h = {h:.4} m, c0 = {:.2} m/s, {} walls, alpha = {}, t_end = {t_end} s",
        case.sound_speed(), config.boundary.name(), config.artificial_viscosity
    );
    let scene = case.build::<Newtonian>()?;
    let out = args.common.out_dir("dam_break_3d");
    let tank = SphericTest2::TANK;
    let mut runner = Runner::tank_3d(out.clone(), "dam_break_3d", tank, 0.5 * tank[1], dx);
    args.common.apply(&mut runner);
    runner.title = "SPHERIC Test 2".into();
    runner.level_points = SphericTest2::LEVEL_PROBES.map(|p| p.to_vec()).to_vec();
    runner.pressure_probes = SphericTest2::PRESSURE_SENSORS.map(|p| p.to_vec()).to_vec();
    // Gauges every 2 ms: the first impact on the box rises in about 10 ms.
    runner.gauge_samples = (t_end / 2e-3).ceil() as usize;
    runner.snapshots = [0.0, 0.4, 0.6, 1.0, 2.0, 3.0]
        .into_iter()
        .filter(|&t| t <= t_end)
        .map(|t| (t, ColourBy::Speed))
        .collect();
    sph::with_kernel!(args.common.kernel, h, |kernel| {
        let mut solver = Solver::new(scene, kernel, config)?;
        let history = runner.run(&mut solver, t_end)?;
        println!("{}", spheric_test2_report(&history, t_end, &out)?);
        println!("{}", run_summary(&solver, &history));
    });
    println!("outputs in {}", out.display());
    Ok(())
}

/// DualSPHysics' CaseDambreak with its XML's numerics, for timing.
fn dualsphysics(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let case = DsphDamBreak3d {
        dx: args.common.dx_or(0.02, 0.04),
    };
    let t_end = args.common.t_end_or(DsphDamBreak3d::TIME_MAX, 0.2);
    let h = args.h_factor.unwrap_or(3f64.sqrt()) * case.dx;
    let config = args.common.config(DsphDamBreak3d::config());
    println!(
        "dam_break_3d (preset dualsphysics-dambreak3d): dx = {} m, h = {h:.4} m (cubic), c0 = {:.2} m/s, Verlet 40, alpha 0.1, delta 0.1, {} walls, t_end = {t_end} s",
        case.dx, case.sound_speed(), config.boundary.name()
    );
    let mut solver = Solver::new(case.build()?, CubicSpline::<3>::new(h)?, config)?;
    let [lx, ly, lz] = DsphDamBreak3d::TANK;
    let out = args.common.out_dir("dam_break_3d");
    let mut runner = Runner::tank_3d(
        out.clone(),
        "dam_break_3d",
        [lx, ly, lz.max(0.45)],
        0.3,
        case.dx,
    );
    args.common.apply(&mut runner);
    runner.title = "DualSPHysics CaseDambreak".into();
    runner.snapshots = [0.0, 0.25, 0.5, 1.0]
        .map(|f| (f * t_end, ColourBy::Speed))
        .to_vec();
    let history = runner.run(&mut solver, t_end)?;
    println!("{}", run_summary(&solver, &history));
    println!("outputs in {}", out.display());
    Ok(())
}
