//! Martin & Moyce (1952) dam break: a water column of width a and height 2a
//! collapses in a dry tank. Reports the surge front against the experiment.
//!
//! ```text
//! cargo run --release --example dam_break                 # a = 0.05715 m, dx = a/40
//! cargo run --release --example dam_break -- --quick      # coarse, for CI
//! cargo run --release --example dam_break -- --preset dualsphysics-val2d
//! ```

use clap::Parser;
use sph::cli::{ColumnArgs, ColumnRun, CommonArgs, ProbeArgs};
use sph::core::{Material, ParticleMass, SceneBuilder, Solver};
use sph::eos::Tait;
use sph::output::ColourBy;
use sph::reference::{martin_moyce_front, martin_moyce_summary};
use sph::rheology::Newtonian;

/// Martin & Moyce dam break (or, with --preset, DualSPHysics' 2-D case).
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    #[command(flatten)]
    probes: ProbeArgs,
    #[command(flatten)]
    column: ColumnArgs,
}

fn main() {
    sph::cli::exit_on_error("dam_break", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let ColumnRun {
        preset: dsph,
        a,
        height,
        tank,
        tank_height,
        dx,
        t_end,
        h,
        c0,
        viscosity,
        config,
    } = args.column.resolve(&args.common);

    // The column against the left wall of an open tank (3 wall layers).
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
    if dsph {
        scene.particle_mass_rule(ParticleMass::Rest); // as DualSPHysics sets masses
    }
    let scene = scene.build()?;
    let density = args.column.density;
    println!(
        "dam_break{}: a = {a} m, H = {height} m, tank {tank} m, dx = {dx} m, h = {h:.5} m, c0 = {c0:.2} m/s, {:?}, density: {}, alpha = {}, viscosity = {viscosity} Pa s, t_end = {t_end} s",
        if dsph { " (preset dualsphysics-val2d)" } else { "" },
        config.integrator, format!("{density:?}").to_lowercase(), args.column.alpha,
    );
    let snapshot_box = ((-0.02 * tank, 1.02 * tank), (-0.02 * tank, 1.1 * height));
    let mut runner = args.common.runner("dam_break", snapshot_box);
    args.probes.apply(&mut runner);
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
        if let Some(filter) = density.filter() {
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
    println!("outputs in {}", runner.out.display());
    Ok(())
}
