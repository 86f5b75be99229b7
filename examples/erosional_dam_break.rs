//! The erosional dam break of Spinewine & Zech (2007): 0.35 m of water on
//! a flat saturated bed of sand (or PVC, `--grains pvc`) 0.06 m deep,
//! released at once in a 6 m flume. Writes the free surface and the bed at
//! 0.25–1.25 s (`profiles.csv`, `profiles.png`, phase pictures) and the
//! scour at the gate against time (`scour.csv`, `scour.png`). No measured
//! profiles are available here: compare with the published figures.
//!
//! ```text
//! cargo run --release --example erosional_dam_break
//! cargo run --release --example erosional_dam_break -- --grains pvc --dx 0.006
//! ```

use clap::{Parser, ValueEnum};
use sph::cli::CommonArgs;
use sph::core::{BoundaryModel, Mls, Solver, SolverConfig};
use sph::output::ColourBy;
use sph::rheology::Viscoplastic;
use sph::runner::Runner;
use sph::scenes::{ErosionRecord, ErosionalDamBreak, Grains};

#[derive(Clone, Copy, ValueEnum)]
enum GrainsArg {
    Sand,
    Pvc,
}

/// The Spinewine & Zech erosional dam break.
#[derive(Parser)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// The bed's grains.
    #[arg(long, value_enum, default_value_t = GrainsArg::Sand)]
    grains: GrainsArg,
    /// Lifted grains keep the bed's frictional law (no suspension).
    #[arg(long)]
    no_suspension: bool,
}

fn main() {
    sph::cli::exit_on_error("erosional_dam_break", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    args.common.setup()?;
    let grains = match args.grains {
        GrainsArg::Sand => Grains::Sand,
        GrainsArg::Pvc => Grains::Pvc,
    };
    let mut case = ErosionalDamBreak::spinewine_zech(grains);
    case.dx = args.common.dx_or(case.dx, 0.02);
    case.suspension = !args.no_suspension;
    let t_end = args.common.t_end_or(1.25, 0.25);
    let config = SolverConfig {
        precision: args.common.precision(),
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary: args.common.boundary_or(BoundaryModel::Dbc),
        ..SolverConfig::default()
    };
    println!("erosional_dam_break: {case:?}, t_end {t_end} s");
    let kernel = sph::kernels::WendlandC2::<2>::new(1.5 * case.dx)?;
    let mut s = Solver::new(case.build::<Viscoplastic>()?, kernel, config)?
        .with_density_filter(Box::new(Mls::new(30)?));
    let out = args.common.out_dir("erosional_dam_break");
    let (x0, top) = (case.upstream - 1.0, case.water_depth + case.bed_depth);
    let mut runner = Runner::new(
        out.clone(),
        "erosional_dam_break",
        ((x0, case.length()), (-0.02, 1.2 * top)),
    );
    args.common.apply(&mut runner);
    runner.title = format!("erosional dam break over {}", grains.name());
    let mut record = ErosionRecord::new(case, t_end);
    runner.snapshots = record
        .instants()
        .iter()
        .map(|&t| (t, ColourBy::Phase))
        .collect();
    let mass0 = s.phase_masses();
    runner.run_with(&mut s, t_end, &mut |s| record.observe(s))?;
    record.write(&out, x0)?;
    println!(
        "{}; phase masses conserved exactly: {}",
        s.summary(),
        s.phase_masses() == mass0
    );
    println!("outputs in {}", out.display());
    Ok(())
}
