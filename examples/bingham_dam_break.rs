//! Bingham dam break (shared/paper.md §3.1): a column of a water–kaolinite
//! mixture (ρ = 1452 kg/m³, τ_y = 25 Pa, μ = 0.07 Pa·s, regularised Bingham
//! with α = 1000) collapses against the left wall of an open tank.
//!
//! Reports the dimensionless front x/H against T = t sqrt(g/H), whether the
//! deposit has stopped, and the final runout and deposit profile against
//! the arrested yield-stress profile of the shallow limit (no digitised
//! Komatina & Jovanovic (1997) data is at hand, shared/validation/README.txt
//! §2; for a column as tall as it is wide that closed form is an
//! order-of-magnitude check and a lower bound on the runout). See
//! [`sph::report::bingham_column_report`] for the files it writes.
//!
//! ```text
//! cargo run --release --example bingham_dam_break              # H = L = 0.1 m, dx = H/30, 1 s
//! cargo run --release --example bingham_dam_break -- --quick   # coarse (H/12), 0.8 s
//! cargo run --release --example bingham_dam_break -- --yield-stress 60 --alpha 1000
//! ```

use clap::Parser;
use sph::cli::{non_negative, positive, CommonArgs};
use sph::core::{BoundaryModel, Integrator, Solver, SolverConfig};
use sph::output::ColourBy;
use sph::report::bingham_column_report;
use sph::rheology::Bingham;
use sph::runner::Runner;
use sph::scenes::BinghamColumn;

/// Collapse of a Bingham (mud) column, against the arrested profile.
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Column height H (m).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.1, value_parser = positive)]
    column_height: f64,
    /// Column width L (m).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.1, value_parser = positive)]
    column_width: f64,
    /// Tank length (m) [2.5 x the shallow arrested runout, at least 4 L].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    tank_length: Option<f64>,
    /// Yield stress τ_y (Pa) [25].
    #[arg(long, allow_hyphen_values = true, value_parser = non_negative)]
    yield_stress: Option<f64>,
    /// Plastic viscosity μ (Pa s) [0.07].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    viscosity: Option<f64>,
    /// Bingham regularisation: unyielded viscosity α μ [1000].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    alpha: Option<f64>,
    /// Speed of sound c0 (m/s) [10 sqrt(2 g H)].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    sound_speed: Option<f64>,
    /// x positions (m) of level probes, comma-separated.
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',', value_parser = sph::cli::finite)]
    level_probe: Vec<f64>,
}

fn main() {
    sph::cli::exit_on_error("bingham_dam_break", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let (height, width) = (args.column_height, args.column_width);
    let mut case = BinghamColumn::study(height, width);
    case.yield_stress = args.yield_stress.unwrap_or(case.yield_stress);
    case.viscosity = args.viscosity.unwrap_or(case.viscosity);
    case.alpha = args.alpha.unwrap_or(case.alpha);
    case.sound_speed = args.sound_speed.unwrap_or(case.sound_speed);
    case.dx = args.common.dx_or(height / 30.0, height / 12.0);
    case.tank_length = args.tank_length.unwrap_or(case.default_tank_length());
    let t_end = args.common.t_end_or(1.0, 0.8);
    let config = SolverConfig {
        precision: args.common.precision(),
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.01,
        density_diffusion: Some(0.1),
        boundary: args.common.boundary_or(BoundaryModel::Dbc),
        ..SolverConfig::default()
    };
    println!(
        "bingham_dam_break: H = {height} m, L = {width} m, tank {:.3} m, dx = {:.5} m (H/{:.0}), h = {:.5} m, \
         rho = {} kg/m3, tau_y = {} Pa, mu = {} Pa s, alpha = {}, c0 = {:.2} m/s, t_end = {t_end} s",
        case.tank_length, case.dx, height / case.dx, 1.5 * case.dx, case.density,
        case.yield_stress, case.viscosity, case.alpha, case.sound_speed
    );
    let scene = case.build::<Bingham>()?;
    let (hh, out) = (height, args.common.out_dir("bingham_dam_break"));
    let snapshot_box = (
        (-0.02 * hh, case.tank_length + 0.02 * hh),
        (-0.05 * hh, 1.2 * hh),
    );
    let mut runner = Runner::new(out.clone(), "bingham_dam_break", snapshot_box);
    args.common.apply(&mut runner);
    runner.level_probes = args.level_probe.clone();
    runner.title = format!("Bingham dam break, tau_y = {} Pa", case.yield_stress);
    for f in [0.0, 0.1, 0.25, 0.5, 1.0] {
        runner.snapshots.push((f * t_end, ColourBy::Phase));
        runner
            .snapshots
            .push((f * t_end, ColourBy::HorizontalVelocity));
    }
    let xf = case.arrested_runout();
    if xf.is_finite() {
        let line = (0..=20)
            .map(|k| (t_end * f64::from(k) / 20.0, xf))
            .collect();
        runner.references = vec![("arrested runout x_f (shallow limit)".into(), line)];
    }
    let report = sph::with_kernel!(args.common.kernel, 1.5 * case.dx, |kernel| {
        let mut solver = Solver::new(scene, kernel, config)?;
        let history = runner.run(&mut solver, t_end)?;
        bingham_column_report(&case, &solver, &history, &out)?
    });
    println!("{report}\noutputs in {}", out.display());
    Ok(())
}
