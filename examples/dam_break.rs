//! Martin & Moyce (1952) dam break: a water column of width a and height 2a
//! collapses in a dry tank. Reports the surge front against the experiment.
//!
//! ```text
//! cargo run --release --example dam_break                 # a = 0.05715 m, dx = a/40
//! cargo run --release --example dam_break -- --quick      # coarse, for CI
//! cargo run --release --example dam_break -- --preset dualsphysics-val2d
//! ```

use clap::Parser;
use sph::cli::{positive, CommonArgs, DensityChoice, IntegratorChoice, ProbeArgs};
use sph::core::{BoundaryModel, Material, SceneBuilder, Solver, SolverConfig};
use sph::eos::Tait;
use sph::output::ColourBy;
use sph::reference::{martin_moyce_front, martin_moyce_summary};
use sph::rheology::Newtonian;
use sph::runner::Runner;

/// Martin & Moyce dam break (or, with --preset, DualSPHysics' 2-D case).
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    #[command(flatten)]
    probes: ProbeArgs,
    /// dualsphysics-val2d: 1 m x 2 m column in a 4 m x 3 m tank, dx 0.01, Verlet.
    #[arg(long, value_parser = ["dualsphysics-val2d"])]
    preset: Option<String>,
    /// Column width a (m) [0.05715; preset 1].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    column_width: Option<f64>,
    /// Column height (m) [2a].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    column_height: Option<f64>,
    /// Tank length (m) [6a; preset 4].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    tank_length: Option<f64>,
    /// Smoothing length / dx [1.5; preset sqrt 2].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    h_factor: Option<f64>,
    /// Integrator [symplectic; preset verlet].
    #[arg(long, value_enum)]
    integrator: Option<IntegratorChoice>,
    /// Density treatment.
    #[arg(long, value_enum, default_value = "delta")]
    density: DensityChoice,
    /// Artificial viscosity α.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.02, value_parser = sph::cli::non_negative)]
    alpha: f64,
    /// Water's dynamic viscosity (Pa s) [1e-3; preset 0, α only, as DualSPHysics' case].
    #[arg(long, allow_hyphen_values = true, value_parser = sph::cli::non_negative)]
    viscosity: Option<f64>,
    /// Speed of sound c0 (m/s) [10 sqrt(2 g H); preset 20 sqrt(g H)].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    sound_speed: Option<f64>,
}

fn main() {
    sph::cli::exit_on_error("dam_break", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let dsph = args.preset.is_some();
    let pick = |v: Option<f64>, preset: f64, own: f64| v.unwrap_or(if dsph { preset } else { own });
    let (a, g) = (pick(args.column_width, 1.0, 0.05715), 9.81);
    let height = args.column_height.unwrap_or(2.0 * a);
    let tank = pick(args.tank_length, 4.0, 6.0 * a);
    let dx = pick(args.common.dx, 0.01, args.common.dx_or(a / 40.0, a / 12.0));
    let t_end = pick(args.common.t_end, 0.5, args.common.t_end_or(0.2, 0.06));
    let h = pick(args.h_factor, 2f64.sqrt(), 1.5) * dx;
    let c0 = pick(
        args.sound_speed,
        20.0 * (g * height).sqrt(),
        10.0 * (2.0 * g * height).sqrt(),
    );
    let viscosity = pick(args.viscosity, 0.0, 1e-3);
    let integrator = args.integrator.unwrap_or(if dsph {
        IntegratorChoice::Verlet
    } else {
        IntegratorChoice::Symplectic
    });
    let config = SolverConfig {
        precision: args.common.precision(),
        integrator: integrator.integrator(),
        cfl: 0.2,
        artificial_viscosity: args.alpha,
        density_diffusion: args.density.diffusion(),
        boundary: args.common.boundary_or(BoundaryModel::Dbc),
        ..SolverConfig::default()
    };

    // The column against the left wall of an open tank (3 wall layers).
    let tank_height = if dsph { 3.0 } else { 2.0 * height };
    let m = 4.0 * dx;
    let mut scene =
        SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [tank + m, tank_height + m])?;
    let water = scene.add_material(Material::new(
        "water",
        Tait::new(1000.0, c0)?,
        Newtonian::new(viscosity)?,
    ))?;
    scene.fill_box("water column", water, [0.0, 0.0], [a, height])?;
    scene.add_tank("tank", water, [0.0, 0.0], [tank, tank_height], 3)?;
    let scene = scene.build()?;
    println!(
        "dam_break{}: a = {a} m, H = {height} m, tank {tank} m, dx = {dx} m, h = {h:.5} m, c0 = {c0:.2} m/s, {:?}, density: {}, alpha = {}, viscosity = {viscosity} Pa s, t_end = {t_end} s",
        if dsph { " (preset dualsphysics-val2d)" } else { "" },
        config.integrator, format!("{:?}", args.density).to_lowercase(), args.alpha,
    );
    let out = args.common.out_dir("dam_break");
    let mut runner = Runner::new(
        out.clone(),
        "dam_break",
        ((-0.02 * tank, 1.02 * tank), (-0.02 * tank, 1.1 * height)),
    );
    args.common.apply(&mut runner);
    runner.level_probes = args.probes.level_probe.clone();
    runner.pressure_probes = args.probes.pressure_probe.clone();
    runner.snapshots = [0.0, 0.25, 0.5, 1.0]
        .map(|f| (f * t_end, ColourBy::HorizontalVelocity))
        .to_vec();
    runner.title = "dam break (Martin & Moyce)".into();
    if ((height / a) - 2.0).abs() < 1e-9 {
        runner.references = vec![(
            "front, Martin & Moyce (1952)".into(),
            martin_moyce_front(a)?,
        )];
    }
    let (history, summary) = sph::with_kernel!(args.common.kernel, h, |kernel| {
        let mut solver = Solver::new(scene, kernel, config)?;
        if let Some(filter) = args.density.filter() {
            solver = solver.with_density_filter(filter);
        }
        (runner.run(&mut solver, t_end)?, solver.summary())
    });
    println!("{summary}; {}", history.cost_line(&summary));
    let reference = if ((height / a) - 2.0).abs() < 1e-9 {
        martin_moyce_summary(&history.front(0), a)
    } else {
        "no reference for this geometry (needs height = 2 x width)".into()
    };
    println!("{reference}; wall {:.2} s", summary.wall_time);
    println!("outputs in {}", out.display());
    Ok(())
}
