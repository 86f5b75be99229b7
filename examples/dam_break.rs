//! Martin & Moyce (1952) dam break: a water column of width a and height 2a
//! collapses in a dry tank. Reports the surge front against the experiment.
//!
//! ```text
//! cargo run --release --example dam_break                 # a = 0.05715 m, dx = a/40
//! cargo run --release --example dam_break -- --quick      # coarse, for CI
//! cargo run --release --example dam_break -- --preset dualsphysics-val2d
//! ```

use sph::cli::{ExampleArgs, KernelChoice, OptSpec};
use sph::core::{Integrator, Material, SceneBuilder, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::reference::martin_moyce_summary;
use sph::rheology::Newtonian;
use sph::runner::Runner;

const OPTS: &[OptSpec] = &[
    OptSpec {
        name: "column-width",
        takes_value: true,
        help: "column width a in m (0.05715)",
    },
    OptSpec {
        name: "column-height",
        takes_value: true,
        help: "column height in m (2a)",
    },
    OptSpec {
        name: "tank-length",
        takes_value: true,
        help: "tank length in m (6a)",
    },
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
        name: "h-factor",
        takes_value: true,
        help: "smoothing length / dx (1.5)",
    },
    OptSpec {
        name: "integrator",
        takes_value: true,
        help: "symplectic | verlet",
    },
    OptSpec {
        name: "density",
        takes_value: true,
        help: "delta (δ-SPH 0.1) | mls | shepard | none",
    },
    OptSpec {
        name: "alpha",
        takes_value: true,
        help: "artificial viscosity (0.02)",
    },
    OptSpec {
        name: "viscosity",
        takes_value: true,
        help: "water's dynamic viscosity in Pa s (1e-3; preset: 0, artificial viscosity only)",
    },
    OptSpec {
        name: "sound-speed",
        takes_value: true,
        help: "c0 in m/s (10 sqrt(2 g H))",
    },
    OptSpec {
        name: "preset",
        takes_value: true,
        help: "dualsphysics-val2d: 1 m x 2 m column in a 4 m x 3 m tank, dx 0.01, Verlet",
    },
];

fn main() {
    if let Err(e) = run() {
        eprintln!("dam_break: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = ExampleArgs::from_env("dam_break", OPTS)?;
    // Rayon's global pool, this thread in it, one core per worker; the
    // solvers below step on it (`threads` left unset in their config).
    sph::threads::init_global_pool(args.threads)?;
    let preset = args.str_or("preset", "");
    let dsph = match preset {
        "" => false,
        "dualsphysics-val2d" => true,
        other => return Err(format!("--preset must be dualsphysics-val2d, got {other:?}").into()),
    };
    let a = args.positive_or("column-width", if dsph { 1.0 } else { 0.05715 })?;
    let height = args.positive_or("column-height", 2.0 * a)?;
    let tank = args.positive_or("tank-length", if dsph { 4.0 } else { 6.0 * a })?;
    let dx = args.dx.unwrap_or(if dsph {
        0.01
    } else if args.quick {
        a / 12.0
    } else {
        a / 40.0
    });
    let t_end = args.t_end.unwrap_or(if dsph {
        0.5
    } else if args.quick {
        0.06
    } else {
        0.2
    });
    let g = 9.81;
    let h_factor = args.positive_or("h-factor", if dsph { 2f64.sqrt() } else { 1.5 })?;
    let c0 = args.positive_or(
        "sound-speed",
        if dsph {
            20.0 * (g * height).sqrt()
        } else {
            10.0 * (2.0 * g * height).sqrt()
        },
    )?;
    let integrator = match args.str_or("integrator", if dsph { "verlet" } else { "symplectic" }) {
        "symplectic" => Integrator::Symplectic,
        "verlet" => Integrator::Verlet { euler_interval: 40 },
        o => return Err(format!("--integrator must be symplectic or verlet, got {o:?}").into()),
    };
    let density = args.str_or("density", "delta").to_string();
    let config = SolverConfig {
        integrator,
        cfl: 0.2,
        artificial_viscosity: args.f64_or("alpha", 0.02)?,
        density_diffusion: (density == "delta").then_some(0.1),
        boundary: args.boundary_or(sph::core::BoundaryModel::Dbc)?,
        ..SolverConfig::default()
    };
    let tank_height = if dsph { 3.0 } else { 2.0 * height };

    // Scene: the column against the left wall of an open tank (3 wall layers).
    let layers = 3;
    let m = (layers + 1) as f64 * dx;
    let mut scene =
        SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [tank + m, tank_height + m])?;
    // Water's laminar viscosity on top of α; the DualSPHysics preset, like
    // DualSPHysics' own case, has artificial viscosity only.
    let viscosity = args.f64_or("viscosity", if dsph { 0.0 } else { 1e-3 })?;
    let water = scene.add_material(Material::new(
        "water",
        Tait::new(1000.0, c0)?,
        Newtonian::new(viscosity)?,
    ))?;
    scene.fill_box("water column", water, [0.0, 0.0], [a, height])?;
    scene.add_tank("tank", water, [0.0, 0.0], [tank, tank_height], layers)?;
    let scene = scene.build()?;

    let h = h_factor * dx;
    println!(
        "dam_break{}: a = {a} m, H = {height} m, tank {tank} m, dx = {dx} m, h = {h:.5} m, c0 = {c0:.2} m/s, {:?}, density: {density}, alpha = {}, viscosity = {viscosity} Pa s, t_end = {t_end} s",
        if dsph { " (preset dualsphysics-val2d)" } else { "" },
        integrator,
        config.artificial_viscosity,
    );
    match args.kernel {
        KernelChoice::Wendland => simulate(
            &args,
            scene,
            WendlandC2::new(h)?,
            config,
            &density,
            a,
            height,
            tank,
            t_end,
        ),
        KernelChoice::Cubic => simulate(
            &args,
            scene,
            CubicSpline::new(h)?,
            config,
            &density,
            a,
            height,
            tank,
            t_end,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn simulate<K: Kernel<2>>(
    args: &ExampleArgs,
    scene: sph::core::Scene<2, Tait, Newtonian>,
    kernel: K,
    config: SolverConfig,
    density: &str,
    a: f64,
    height: f64,
    tank: f64,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut solver = Solver::new(scene, kernel, config)?;
    solver = match density {
        "mls" => solver.with_density_filter(Box::new(sph::core::Mls::new(30)?)),
        "shepard" => solver.with_density_filter(Box::new(sph::core::Shepard::new(30)?)),
        "delta" | "none" => solver,
        o => {
            return Err(format!("--density must be delta, mls, shepard or none, got {o:?}").into())
        }
    };
    let mut runner = Runner::new(
        args.out.clone(),
        "dam_break",
        ((-0.02 * tank, 1.02 * tank), (-0.02 * tank, 1.1 * height)),
    );
    runner.frames = args.frames()?;
    runner.level_probes = args.list("level-probe")?;
    runner.pressure_probes = args.points("pressure-probe")?;
    runner.snapshots = [0.0, 0.25, 0.5, 1.0]
        .iter()
        .map(|f| (f * t_end, sph::output::ColourBy::HorizontalVelocity))
        .collect();
    runner.title = "dam break (Martin & Moyce)".into();
    let history = runner.run(&mut solver, t_end)?;

    let summary = solver.summary();
    let mut err_text = String::from("no reference for this geometry (needs height = 2 x width)");
    if ((height / a) - 2.0).abs() < 1e-9 {
        err_text = martin_moyce_summary(&history.front(0), a);
    }
    println!(
        "{summary}; wall per simulated second {:.1} s; {:.1} ns per interacting pair ({:.1} pairs per particle)",
        summary.wall_time / summary.simulated_time,
        history.ns_per_pair(&summary),
        history.mean_pairs / summary.particles as f64
    );
    println!("{err_text}; wall {:.2} s", summary.wall_time);
    println!("outputs in {}", args.out.display());
    Ok(())
}
