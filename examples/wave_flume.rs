//! A regular-wave flume: a piston or flap paddle driven by linear
//! wave-maker theory (Biesel; Madsen's second order for `piston2`), a
//! damping zone at the far end, level gauges at 0.5, 1 and 1.5 wavelengths.
//! Reports each gauge's mean wave height and period against those asked
//! for, and the reflection coefficient (Goda & Suzuki's two gauges at 1 and
//! 1.25 L) once the run is long enough for the reflected train to return.
//!
//! ```text
//! cargo run --release --example wave_flume                      # piston, h/20, 12 s
//! cargo run --release --example wave_flume -- --paddle flap --rows 30
//! cargo run --release --example wave_flume -- --t-end 20        # with the reflection coefficient
//! cargo run --release --example wave_flume -- --no-damping --t-end 20   # the end wall reflects
//! ```

use clap::Parser;
use sph::cli::{positive, positive_count, WaveArgs};
use sph::core::{BoundaryModel, Slip};
use sph::scenes::{wave_record, Paddle, WaveFlume};

#[derive(Parser)]
/// A regular-wave flume: heights, periods and the reflection coefficient against linear wave-maker theory.
struct Args {
    /// `piston`, `piston2` (Madsen's second order) or `flap`.
    #[arg(long, default_value = "piston")]
    paddle: String,
    /// Particles over the depth.
    #[arg(long, value_parser = positive_count)]
    rows: Option<usize>,
    /// Wave height asked for (m).
    #[arg(long, value_parser = positive)]
    height: Option<f64>,
    /// Wave period asked for (s).
    #[arg(long, value_parser = positive)]
    period: Option<f64>,
    /// End time (s).
    #[arg(long, default_value_t = 12.0, value_parser = positive)]
    t_end: f64,
    /// No damping zone.
    #[arg(long)]
    no_damping: bool,
    /// mDBC walls (no-slip) instead of DBC.
    #[arg(long)]
    mdbc: bool,
    /// The uncorrected pressure term (the flume corrects the kernel
    /// gradient).
    #[arg(long)]
    no_kgc: bool,
    #[command(flatten)]
    numerics: WaveArgs,
    #[arg(long, default_value_t = 2, value_parser = positive_count)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("wave_flume", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let paddle = Paddle::parse(&args.paddle).ok_or_else(|| {
        format!(
            "--paddle must be piston, piston2 or flap, got {:?}",
            args.paddle
        )
    })?;
    let mut flume = WaveFlume::new(paddle);
    flume.rows = args.rows.unwrap_or(flume.rows);
    flume.height = args.height.unwrap_or(flume.height);
    flume.period = args.period.unwrap_or(flume.period);
    flume.viscosity = args.numerics.viscosity.unwrap_or(flume.viscosity);
    flume.sound_factor = args.numerics.sound_factor.unwrap_or(flume.sound_factor);
    flume.smoothing_factor = args
        .numerics
        .smoothing_factor
        .unwrap_or(flume.smoothing_factor);
    if args.no_damping {
        flume.damping_waves = 0.0;
    }
    if args.mdbc {
        flume.boundary = BoundaryModel::Mdbc { slip: Slip::NoSlip };
    }
    let th = flume.theory();
    println!(
        "wave_flume: {:?}, h = {} m, H = {} m, T = {} s: L = {:.4} m, kh = {:.3}, stroke {:.4} m; Δx = {:.4} m (H/Δx = {:.1}); flume {:.3} m, damping from {:.3} m",
        paddle,
        flume.depth,
        flume.height,
        flume.period,
        th.wavelength(),
        th.wavenumber() * flume.depth,
        match paddle {
            Paddle::Flap => th.height / th.flap_ratio(),
            _ => th.height / th.piston_ratio(),
        },
        flume.dx(),
        flume.height / flume.dx(),
        flume.length(),
        flume.damping_start(),
    );
    let mut config = flume.config();
    args.numerics.apply(&mut config);
    if args.no_kgc {
        config.gradient_correction = None;
    }
    let r = flume.run_with(config, args.t_end, Some(args.threads))?;
    let mut worst: f64 = 0.0;
    for (x, series) in r.gauges.iter().zip(&r.levels) {
        let (t0, t1) = flume.steady_window(*x, args.t_end);
        match wave_record(series, t0, t1) {
            Some(w) => {
                let e = w.height / flume.height - 1.0;
                worst = worst.max(e.abs());
                println!(
                    "gauge x = {x:.3} m ({:.2} L), {t0:.2}–{t1:.2} s: {} waves, H = {:.4} m ({:+.1} % of the target), T = {:.4} s ({:+.2} %)",
                    x / th.wavelength(),
                    w.waves,
                    w.height,
                    100.0 * e,
                    w.period,
                    100.0 * (w.period / flume.period - 1.0)
                );
            }
            None => println!("gauge x = {x:.3} m: fewer than two waves in {t0:.2}–{t1:.2} s"),
        }
    }
    let (t0, t1) = flume.reflection_window(args.t_end);
    match r.reflection(&flume, t0, t1)? {
        Some(refl) => println!(
            "reflection at {:.3} and {:.3} m over {t0:.2}–{t1:.2} s (Goda & Suzuki): incident 2a_I = {:.4} m, reflected 2a_R = {:.4} m, K_r = {:.3}",
            flume.reflection_gauges()[0],
            flume.reflection_gauges()[1],
            2.0 * refl.incident,
            2.0 * refl.reflected,
            refl.coefficient()
        ),
        None => println!(
            "reflection: the run ends before the train reflected at the end wall is back ({t0:.2} s; try --t-end 20)"
        ),
    }
    println!(
        "summary: {}, wave-height error (largest gauge) {:.1} %",
        r.solver.summary(),
        100.0 * worst
    );
    Ok(())
}
