//! The collapse of a dry granular column (2-D, against the back wall) onto
//! a rough floor: the final runout and height against the channel
//! experiments' laws, and the deposit's slope against the friction angle.
//! See [`sph::scenes::GranularColumn`].
//!
//! ```text
//! cargo run --release --example granular_collapse -- --aspect-ratio 0.5
//! cargo run --release --example granular_collapse -- --aspect-ratio 2 --material aluminium
//! ```

use clap::{Parser, ValueEnum};
use sph::cli::{positive, positive_count};
use sph::core::ViscousForm;
use sph::scenes::GranularColumn;
use std::time::Instant;

#[derive(Clone, Copy, ValueEnum)]
enum Grains {
    /// Sand, φ = 30°.
    Sand,
    /// The aluminium bars of Bui et al. (2008), φ = 19.8°.
    Aluminium,
}

/// A granular column collapse.
#[derive(Parser)]
struct Args {
    /// Aspect ratio a = H/L.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.5, value_parser = positive)]
    aspect_ratio: f64,
    /// The granular material.
    #[arg(long, value_enum, default_value_t = Grains::Sand)]
    material: Grains,
    /// Particles across the column's smaller side.
    #[arg(long, default_value_t = 20, value_parser = positive_count)]
    resolution: usize,
    /// Longest run, in units of √(H/g).
    #[arg(long, allow_hyphen_values = true, default_value_t = 12.0, value_parser = positive)]
    t_max: f64,
    /// Viscosity cap μ_max (Pa s) [the preset's 1e5].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    cap: Option<f64>,
    /// Friction angle φ (degrees) [the material's].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    friction: Option<f64>,
    /// Papanastasiou's exponent m (s) [the preset's 1000].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    exponent: Option<f64>,
    /// Advance the viscous term explicitly (under its time-step limit; Morris form).
    #[arg(long)]
    explicit: bool,
    /// The Morris form of the viscous term instead of the full stress.
    #[arg(long)]
    morris: bool,
    /// Write the deposit's surface (deposit.csv, deposit.png) into this folder.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Worker threads.
    #[arg(long, default_value_t = 2, value_parser = positive_count)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("granular_collapse", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut column = match args.material {
        Grains::Sand => GranularColumn::sand(args.aspect_ratio),
        Grains::Aluminium => GranularColumn::aluminium_bars(args.aspect_ratio),
    };
    column.resolution = args.resolution;
    column.viscosity_cap = args.cap.unwrap_or(column.viscosity_cap);
    column.exponent = args.exponent.unwrap_or(column.exponent);
    column.friction_deg = args.friction.unwrap_or(column.friction_deg);
    column.implicit = !args.explicit;
    if args.morris {
        column.viscous_form = ViscousForm::Morris;
    }
    let (a, l) = (column.aspect_ratio, column.width);
    println!(
        "granular_collapse: a = {a}, L = {l} m, H = {:.3} m, phi = {} deg, dx = {:.4} m",
        column.height(),
        column.friction_deg,
        column.dx()
    );
    let start = Instant::now();
    let mut next = 0.0;
    let ts = column.time_scale();
    let (s, d) = column.run(args.t_max, args.threads, |s| {
        if s.time() >= next {
            println!("{}", column.progress_line(s));
            next += 0.5 * ts;
        }
    })?;
    println!("{}", column.deposit_line(&d));
    let st = s.implicit_viscosity_stats();
    println!(
        "implicit viscous step: {:.1} CG iterations per step (at most {}); wall {:.1} s",
        st.mean_iterations(),
        st.max_iterations,
        start.elapsed().as_secs_f64()
    );
    if let Some(out) = &args.out {
        column.write_deposit(&s, out)?;
    }
    println!("summary: {}", s.summary());
    Ok(())
}
