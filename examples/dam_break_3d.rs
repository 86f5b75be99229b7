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

use sph::cli::{ExampleArgs, KernelChoice, OptSpec};
use sph::core::{BoundaryModel, Scene, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::output::{ColourBy, View};
use sph::report::spheric_test2_report;
use sph::rheology::Newtonian;
use sph::runner::{History, Runner};
use sph::scenes::{DsphDamBreak3d, SphericTest2};

const OPTS: &[OptSpec] = &[
    OptSpec {
        name: "preset",
        takes_value: true,
        help:
            "dualsphysics-dambreak3d: DualSPHysics' CaseDambreak (1.6 x 0.67 x 0.4 m tank, dx 0.02)",
    },
    OptSpec {
        name: "h-factor",
        takes_value: true,
        help: "smoothing length / dx (SPHERIC 1.3; preset sqrt 3)",
    },
];

fn main() {
    if let Err(e) = run() {
        eprintln!("dam_break_3d: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = ExampleArgs::from_env("dam_break_3d", OPTS)?;
    sph::threads::init_global_pool(args.threads)?;
    match args.str_or("preset", "") {
        "" => spheric(&args),
        "dualsphysics-dambreak3d" => dualsphysics(&args),
        o => Err(format!("--preset must be dualsphysics-dambreak3d, got {o:?}").into()),
    }
}

/// SPHERIC Test 2 with the chosen kernel and wall model.
fn spheric(args: &ExampleArgs) -> Result<(), Box<dyn std::error::Error>> {
    let dx = args.dx.unwrap_or(if args.quick { 0.08 } else { 0.04 });
    let t_end = args.t_end.unwrap_or(if args.quick { 1.0 } else { 3.0 });
    let case = SphericTest2::new(dx);
    let h = args.positive_or("h-factor", 1.3)? * dx;
    let config = SolverConfig {
        cfl: 0.2,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary: args.boundary_or(BoundaryModel::Dbc)?,
        ..SolverConfig::default()
    };
    println!(
        "dam_break_3d (SPHERIC Test 2): dx = {dx} m, h = {h:.4} m, c0 = {:.2} m/s, {} walls, alpha = {}, t_end = {t_end} s",
        case.sound_speed(),
        config.boundary.name(),
        config.artificial_viscosity
    );
    let scene = case.build::<Newtonian>()?;
    match args.kernel {
        KernelChoice::Wendland => spheric_run(args, scene, WendlandC2::new(h)?, config, t_end),
        KernelChoice::Cubic => spheric_run(args, scene, CubicSpline::new(h)?, config, t_end),
    }
}

fn spheric_run<K: Kernel<3>>(
    args: &ExampleArgs,
    scene: Scene<3, Tait, Newtonian>,
    kernel: K,
    config: SolverConfig,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut solver = Solver::new(scene, kernel, config)?;
    let dx = solver.particle_spacing();
    let [lx, ly, lz] = SphericTest2::TANK;
    let mut runner = runner(
        args,
        "dam_break_3d",
        "SPHERIC Test 2",
        [lx, ly, lz],
        0.5 * ly,
        dx,
    )?;
    runner.level_points = SphericTest2::LEVEL_PROBES
        .iter()
        .map(|p| p.to_vec())
        .collect();
    runner.pressure_probes = SphericTest2::PRESSURE_SENSORS
        .iter()
        .map(|p| p.to_vec())
        .collect();
    // Gauges every 2 ms: the first impact on the box rises in about 10 ms.
    runner.gauge_samples = (t_end / 2e-3).ceil() as usize;
    runner.snapshots = [0.0, 0.4, 0.6, 1.0, 2.0, 3.0]
        .into_iter()
        .filter(|&t| t <= t_end)
        .map(|t| (t, ColourBy::Speed))
        .collect();
    let history = runner.run(&mut solver, t_end)?;
    let report = spheric_test2_report(&history, t_end, &runner.out)?;
    println!("{report}");
    print_summary(&solver, &history);
    println!("outputs in {}", args.out.display());
    Ok(())
}

/// The runner of a 3-D tank `[0, size]`: a side view of the slab one
/// spacing thick at `y_mid` and a plan view.
fn runner(
    args: &ExampleArgs,
    name: &str,
    title: &str,
    size: [f64; 3],
    y_mid: f64,
    dx: f64,
) -> Result<Runner, Box<dyn std::error::Error>> {
    let [lx, ly, lz] = size;
    let m = 0.02 * lx;
    let mut runner = Runner::new(args.out.clone(), name, ((-m, lx + m), (-m, ly + m)));
    runner.frames = args.frames()?;
    runner.title = title.into();
    runner.views = vec![
        View::side(
            (-m, lx + m),
            (-m, lz + m),
            y_mid - 0.5 * dx,
            y_mid + 0.5 * dx,
        ),
        View::plan((-m, lx + m), (-m, ly + m)),
    ];
    Ok(runner)
}

/// DualSPHysics' CaseDambreak with its XML's numerics, for timing.
fn dualsphysics(args: &ExampleArgs) -> Result<(), Box<dyn std::error::Error>> {
    let case = DsphDamBreak3d {
        dx: args.dx.unwrap_or(if args.quick { 0.04 } else { 0.02 }),
    };
    let t_end = args.t_end.unwrap_or(if args.quick {
        0.2
    } else {
        DsphDamBreak3d::TIME_MAX
    });
    let h = args.positive_or("h-factor", 3f64.sqrt())? * case.dx;
    let config = SolverConfig {
        boundary: args.boundary_or(BoundaryModel::Dbc)?,
        ..DsphDamBreak3d::config()
    };
    println!(
        "dam_break_3d (preset dualsphysics-dambreak3d): dx = {} m, h = {h:.4} m (cubic), c0 = {:.2} m/s, Verlet 40, alpha 0.1, delta 0.1, {} walls, t_end = {t_end} s",
        case.dx,
        case.sound_speed(),
        config.boundary.name()
    );
    let mut solver = Solver::new(case.build()?, CubicSpline::<3>::new(h)?, config)?;
    let [lx, ly, lz] = DsphDamBreak3d::TANK;
    let mut runner = runner(
        args,
        "dam_break_3d",
        "DualSPHysics CaseDambreak",
        [lx, ly, lz.max(0.45)],
        0.3,
        case.dx,
    )?;
    runner.snapshots = [0.0, 0.25, 0.5, 1.0]
        .into_iter()
        .map(|f| (f * t_end, ColourBy::Speed))
        .collect();
    let history = runner.run(&mut solver, t_end)?;
    print_summary(&solver, &history);
    println!("outputs in {}", args.out.display());
    Ok(())
}

/// The run's one-line summary, with the cost per interacting pair.
fn print_summary<K: Kernel<3>>(solver: &Solver<K, Tait, Newtonian, 3>, history: &History) {
    let summary = solver.summary();
    println!(
        "{summary}; {:.1} ns per interacting pair ({:.1} pairs per particle); {} bytes/particle",
        history.ns_per_pair(&summary),
        history.mean_pairs / summary.particles as f64,
        solver.bytes_per_particle()
    );
}
