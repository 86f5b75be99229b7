//! A frictional granular layer on an inclined plane (periodic in x), against
//! the infinite-slope analysis: at rest below the friction angle (or above
//! the critical depth of a cohesive layer), flowing beyond it, and no faster
//! than its weight less the basal friction allows. See
//! [`sph::scenes::InclinedLayer`] for the analysis.
//!
//! ```text
//! cargo run --release --example inclined_plane -- --slope 25          # at rest (φ = 30°)
//! cargo run --release --example inclined_plane -- --slope 35          # flows
//! cargo run --release --example inclined_plane -- --slope 45 --critical-depth 1 --t-end 2
//! ```

use clap::Parser;
use sph::cli::{non_negative, positive, positive_count};
use sph::scenes::InclinedLayer;

/// A granular layer on an inclined plane.
#[derive(Parser)]
struct Args {
    /// Slope θ (degrees).
    #[arg(long, allow_hyphen_values = true, default_value_t = 35.0, value_parser = positive)]
    slope: f64,
    /// Friction angle φ (degrees).
    #[arg(long, allow_hyphen_values = true, default_value_t = 30.0, value_parser = non_negative)]
    friction: f64,
    /// A cohesive layer of this critical depth z_c (m), twice as deep
    /// (`InclinedLayer::cohesive`); without it, dry sand.
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    critical_depth: Option<f64>,
    /// Layer depth d (m) [the preset's].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    depth: Option<f64>,
    /// Particles across the depth [the preset's].
    #[arg(long, value_parser = positive_count)]
    rows: Option<usize>,
    /// Consistency K (Pa s) [the preset's 1].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    consistency: Option<f64>,
    /// Viscosity cap μ_max (Pa s) [the preset's, scaled with d^1.5].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    cap: Option<f64>,
    /// Simulated time (s).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1.0, value_parser = positive)]
    t_end: f64,
    /// Advance the viscous term implicitly (no viscous time-step limit).
    #[arg(long)]
    implicit: bool,
    /// The full-stress form of the viscous term (implies --implicit).
    #[arg(long)]
    full_stress: bool,
    /// Worker threads [1: the layer is a few hundred particles].
    #[arg(long, default_value_t = 1, value_parser = positive_count)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("inclined_plane", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut layer = match args.critical_depth {
        Some(z) => InclinedLayer::cohesive(args.slope, args.friction, z),
        None => InclinedLayer {
            friction_deg: args.friction,
            ..InclinedLayer::dry_sand(args.slope)
        },
    };
    layer.rows = args.rows.unwrap_or(layer.rows);
    if let Some(d) = args.depth {
        layer.depth = d;
    }
    layer.consistency = args.consistency.unwrap_or(layer.consistency);
    layer.viscosity_cap = args.cap.unwrap_or(layer.viscosity_cap);
    layer.implicit = args.implicit || args.full_stress;
    if args.full_stress {
        layer.viscous_form = sph::core::ViscousForm::FullStress;
    }
    let (d, g) = (layer.depth, InclinedLayer::G);
    println!(
        "inclined_plane: d = {d} m ({} rows), slope {} deg, phi {} deg, c = {} Pa, rho = {} kg/m3; \
         critical depth {:.4} m: the analysis says {}",
        layer.rows,
        layer.slope_deg,
        layer.friction_deg,
        layer.cohesion,
        layer.density,
        layer.critical_depth(),
        if layer.yields() { "it flows" } else { "it rests" }
    );
    let (s, max_speed) = layer.run(args.t_end, args.threads)?;
    let mean_u = InclinedLayer::mean_velocity(&s, 0.0);
    let bound = layer.sliding_acceleration().max(0.0) * args.t_end;
    println!(
        "max speed {:.4} % of sqrt(g d) (rest: < 1 %); mean velocity {:.4} m/s, sliding bound {:.4} m/s ({:.1} %)",
        100.0 * max_speed / (g * d).sqrt(),
        mean_u,
        bound,
        if bound > 0.0 { 100.0 * mean_u / bound } else { 0.0 }
    );
    if layer.cohesion > 0.0 {
        let plug = InclinedLayer::mean_velocity(&s, d - 0.5 * layer.critical_depth());
        let steady = layer.regularised_plug_speed()?;
        println!(
            "plug speed {plug:.4} m/s; steady under the law as set (cap and regularisation) {steady:.4} m/s ({:+.1} %); rigid-plug analysis {:.4} m/s ({:+.1} %)",
            100.0 * (plug / steady - 1.0),
            layer.plug_speed(),
            100.0 * (plug / layer.plug_speed() - 1.0)
        );
        let z = layer.yield_surface_depth(&s);
        let zc = layer.critical_depth();
        println!(
            "yield surface at depth {z:.4} m, critical depth {zc:.4} m ({:+.1} %; rows of {:.4} m)",
            100.0 * (z / zc - 1.0),
            layer.dx()
        );
    }
    println!("summary: {}", s.summary());
    Ok(())
}
