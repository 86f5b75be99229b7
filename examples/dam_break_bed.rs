//! Dam break over a mobile bed (shared/paper.md §3.3): a 0.38 m × 0.15 m
//! reservoir behind a gate lifted at 1.5 m/s floods a channel whose bed is
//! covered by a PEO layer (`--bed peo`, default) or a saturated sand bed
//! (`--bed sediment`, regularised Bingham with overburden χ and MLS).
//! Reports the wave front and bore against Stoker's shallow-water solution.
//!
//! ```text
//! cargo run --release --example dam_break_bed
//! cargo run --release --example dam_break_bed -- --bed-depth 0.018
//! cargo run --release --example dam_break_bed -- --bed sediment --density-ratio 2.5
//! ```

use sph::cli::{ExampleArgs, KernelChoice, OptSpec};
use sph::core::{Integrator, Mls, Scene, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::output::ColourBy;
use sph::reference::BoreTracker;
use sph::rheology::{Bingham, Newtonian};
use sph::runner::Runner;
use sph::scenes::{BedKind, DamBreakBed, SceneRheology};

const OPTS: &[OptSpec] = &[
    OptSpec {
        name: "level-probe",
        takes_value: true,
        help: "x positions (m) of level probes, comma-separated",
    },
    OptSpec {
        name: "pressure-probe",
        takes_value: true,
        help: "points x:y (m) of pressure probes, ';'-separated",
    },
    OptSpec {
        name: "bed-depth",
        takes_value: true,
        help: "bed layer depth in m (0.015; 0.018 is the classic set-up)",
    },
    OptSpec {
        name: "bed",
        takes_value: true,
        help: "peo | sediment",
    },
    OptSpec {
        name: "density-ratio",
        takes_value: true,
        help: "sediment bed density / water density (1.89)",
    },
    OptSpec {
        name: "yield-stress",
        takes_value: true,
        help: "sediment yield stress in Pa (5)",
    },
    OptSpec {
        name: "bed-viscosity",
        takes_value: true,
        help: "sediment plastic viscosity in Pa s (0.1)",
    },
    OptSpec {
        name: "alpha",
        takes_value: true,
        help: "Bingham regularisation (1000)",
    },
    OptSpec {
        name: "integrator",
        takes_value: true,
        help: "verlet (default) | symplectic",
    },
    OptSpec {
        name: "no-mls",
        takes_value: false,
        help: "sediment bed without the MLS filter",
    },
];

/// The study's comparison instants (s).
const INSTANTS: [f64; 6] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];

fn main() {
    if let Err(e) = run() {
        eprintln!("dam_break_bed: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = ExampleArgs::from_env("dam_break_bed", OPTS)?;
    // Rayon's global pool, this thread in it, one core per worker; the
    // solvers below step on it (`threads` left unset in their config).
    sph::threads::init_global_pool(args.threads)?;
    let bed_depth = args.positive_or("bed-depth", 0.015)?;
    let mut case = DamBreakBed::study(bed_depth);
    if let Some(dx) = args.dx {
        case.dx = dx;
    } else if args.quick {
        case.dx = bed_depth / 2.0;
    }
    let t_end = args.t_end.unwrap_or(if args.quick { 0.3 } else { 1.0 });
    let sediment = match args.str_or("bed", "peo") {
        "peo" => false,
        "sediment" => true,
        o => return Err(format!("--bed must be peo or sediment, got {o:?}").into()),
    };
    if sediment {
        // Saturated sand: grain density 2683 kg/m³, porosity 0.47 → ρ_sat ≈ 1890 kg/m³.
        let ratio = args.positive_or("density-ratio", (0.53 * 2683.0 + 0.47 * 1000.0) / 1000.0)?;
        case.bed = BedKind::Sediment {
            density: 1000.0 * ratio,
            yield_stress: args.f64_or("yield-stress", 5.0)?,
            viscosity: args.positive_or("bed-viscosity", 0.1)?,
            alpha: args.positive_or("alpha", 1000.0)?,
        };
    }
    let integrator = match args.str_or("integrator", "verlet") {
        "verlet" => Integrator::Verlet { euler_interval: 40 },
        "symplectic" => Integrator::Symplectic,
        o => return Err(format!("--integrator must be verlet or symplectic, got {o:?}").into()),
    };
    let config = SolverConfig {
        integrator,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary: args.boundary_or(sph::core::BoundaryModel::Dbc)?,
        ..SolverConfig::default()
    };
    println!("dam_break_bed: {case:?}, t_end {t_end} s, {integrator:?}");
    if sediment {
        let scene = case.build::<Bingham>()?;
        dispatch(&args, &case, scene, config, t_end, !args.flag("no-mls"))
    } else {
        let scene = case.build::<Newtonian>()?;
        dispatch(&args, &case, scene, config, t_end, false)
    }
}

fn dispatch<R: SceneRheology>(
    args: &ExampleArgs,
    case: &DamBreakBed,
    scene: Scene<2, Tait, R>,
    config: SolverConfig,
    t_end: f64,
    mls: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let h = 1.5 * case.dx;
    match args.kernel {
        KernelChoice::Wendland => {
            simulate(args, case, scene, WendlandC2::new(h)?, config, t_end, mls)
        }
        KernelChoice::Cubic => {
            simulate(args, case, scene, CubicSpline::new(h)?, config, t_end, mls)
        }
    }
}

fn simulate<K: Kernel<2>, R: SceneRheology>(
    args: &ExampleArgs,
    case: &DamBreakBed,
    scene: Scene<2, Tait, R>,
    kernel: K,
    config: SolverConfig,
    t_end: f64,
    mls: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut solver = Solver::new(scene, kernel, config)?;
    if mls {
        solver = solver.with_density_filter(Box::new(Mls::new(30)?));
    }
    let l = case.tank_length();
    let mut runner = Runner::new(
        args.out.clone(),
        "dam_break_bed",
        ((-0.02, l + 0.02), (-0.02, 2.0 * case.water_depth)),
    );
    runner.frames = args.frames()?;
    runner.level_probes = args.list("level-probe")?;
    runner.pressure_probes = args.points("pressure-probe")?;
    runner.title = "dam break over a mobile bed".into();
    for &t in INSTANTS.iter().filter(|&&t| t <= t_end) {
        runner.snapshots.push((t, ColourBy::Phase));
        runner.snapshots.push((t, ColourBy::HorizontalVelocity));
    }
    let mass0: Vec<f64> = solver.phase_gauges().iter().map(|g| g.mass).collect();
    // Bore front (where the surface first exceeds the mean of h1 and h_m)
    // sampled at the study's instants.
    let gate = case.gate_face();
    let mut tracker = BoreTracker::new(
        case.water_depth,
        case.bed_depth,
        gate,
        l,
        case.dx,
        &INSTANTS,
    )?;
    let history = runner.run_with(&mut solver, t_end, &mut |s| tracker.observe(s))?;
    let stoker = &tracker.stoker;
    println!("  t (s) | water front x-x_gate (m) | max height (m) | bore front (m) | Stoker S t (m) | plateau (m) | Stoker h_m (m)");
    for &(t, bore, plateau) in &tracker.bores {
        let wf = history.at(t, 0, |g| g.front_x) - gate;
        let hmax = history
            .at(t, 0, |g| g.max_height)
            .max(history.at(t, 1, |g| g.max_height));
        println!(
            "  {t:.1}   | {wf:>8.4}                 | {hmax:>8.4}       | {bore:>8.4}       | {:>8.4}       | {plateau:>8.4}    | {:.4}",
            stoker.front(t),
            stoker.hm
        );
    }
    let mass_ok = solver
        .phase_gauges()
        .iter()
        .zip(&mass0)
        .all(|(g, m)| g.mass == *m);
    let summary = solver.summary();
    println!("{summary}; phase masses conserved exactly: {mass_ok}");
    if let Some(line) = tracker.summary() {
        println!("{line}; wall {:.2} s", summary.wall_time);
    }
    println!("outputs in {}", args.out.display());
    Ok(())
}
