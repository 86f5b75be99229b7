//! Tanks driven by their walls, against the free surface the physics gives
//! in the tank's frame: a 2-D tank under constant horizontal acceleration
//! (surface slope a/g) and a 3-D square tank turning about its vertical
//! axis (the paraboloid z0 + ω² r²/(2g)). See [`sph::scenes::AcceleratedTank`]
//! and [`sph::scenes::TurningTank`].
//!
//! ```text
//! cargo run --release --example driven_tanks                          # accelerated, h/15
//! cargo run --release --example driven_tanks -- --tank turning --rows 15
//! cargo run --release --example driven_tanks -- --tank turning --flat-start --omega 6 --t-end 2
//! ```

use clap::Parser;
use sph::cli::{positive, positive_count};
use sph::core::{BoundaryModel, Slip};
use sph::scenes::{AcceleratedTank, TurningTank};

#[derive(Parser)]
struct Args {
    /// `accelerated` (2-D) or `turning` (3-D).
    #[arg(long, default_value = "accelerated")]
    tank: String,
    /// Particles over the depth [15 accelerated, 10 turning].
    #[arg(long, value_parser = positive_count)]
    rows: Option<usize>,
    /// The turning rate ω (rad/s) [8].
    #[arg(long, value_parser = positive)]
    omega: Option<f64>,
    /// The turning tank's water starts flat (not in the paraboloid).
    #[arg(long)]
    flat_start: bool,
    /// End time of the turning tank (s) [1].
    #[arg(long, value_parser = positive)]
    t_end: Option<f64>,
    /// Swap the wall model: mDBC for the accelerated tank, DBC for the
    /// turning one.
    #[arg(long)]
    other_walls: bool,
    #[arg(long, default_value_t = 2, value_parser = positive_count)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("driven_tanks", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let threads = Some(args.threads);
    match args.tank.as_str() {
        "accelerated" => {
            let mut tank = AcceleratedTank::new();
            tank.rows = args.rows.unwrap_or(tank.rows);
            if args.other_walls {
                tank.boundary = BoundaryModel::Mdbc { slip: Slip::NoSlip };
            }
            let (t0, t1) = tank.window();
            let r = tank.run(threads)?;
            let (slope, want) = (r.mean_slope(), tank.expected_slope());
            println!(
                "accelerated tank, Δx = {:.4} m, {:?}: mean slope over {t0:.2}–{t1:.2} s {slope:.4} against a/g = {want:.4}",
                tank.dx(),
                tank.boundary
            );
            println!(
                "summary: {}, slope error {:+.2} %",
                r.solver.summary(),
                100.0 * (slope / want - 1.0)
            );
        }
        "turning" => {
            let mut tank = TurningTank::new();
            tank.rows = args.rows.unwrap_or(tank.rows);
            tank.omega = args.omega.unwrap_or(tank.omega);
            tank.t_end = args.t_end.unwrap_or(tank.t_end);
            tank.paraboloid_start = !args.flat_start;
            if args.other_walls {
                tank.boundary = BoundaryModel::Dbc;
            }
            let r = tank.run(threads)?;
            let (c, want) = (r.fit.1, tank.expected_curvature());
            for (radius, eta) in &r.profile {
                println!(
                    "r = {radius:.3} m: mean level {:.2} mm, paraboloid z0 + ω²r²/(2g) {:.2} mm",
                    1e3 * eta,
                    1e3 * (r.fit.0 + want * radius * radius)
                );
            }
            println!(
                "turning tank, Δx = {:.4} m, ω = {} rad/s, {:?}, started {}: fitted c = {c:.4} 1/m against ω²/(2g) = {want:.4} 1/m",
                tank.dx(),
                tank.omega,
                tank.boundary,
                if tank.paraboloid_start { "in the paraboloid" } else { "flat" }
            );
            println!(
                "summary: {}, paraboloid error {:+.2} %",
                r.solver.summary(),
                100.0 * (c / want - 1.0)
            );
        }
        other => {
            return Err(format!("--tank must be accelerated or turning, got {other:?}").into());
        }
    }
    Ok(())
}
