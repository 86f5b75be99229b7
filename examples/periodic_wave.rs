//! A standing or progressive wave in a channel periodic along x
//! (`PeriodicWave`): the
//! wave flume's wave with no paddle, no damping zone and no side walls.
//! Reports the amplitude lost per period, from the kinetic-energy peaks and
//! from the level at the antinode, against water's own viscous decay
//! `e^{−2νk²t}`: the scheme's numerical dissipation of a gravity wave, with
//! each numerical term switchable (the error budget of the flume's height
//! loss, `docs/driven_flows.md`).
//!
//! ```text
//! cargo run --release --example periodic_wave                   # h/10, 8 periods
//! cargo run --release --example periodic_wave -- --rows 20 --alpha 0
//! cargo run --release --example periodic_wave -- --sound-factor 20 --delta 0
//! ```

use clap::Parser;
use sph::cli::{positive, positive_count, WaveArgs};
use sph::core::{BoundaryModel, GradientCorrection, Integrator, Slip};
use sph::scenes::{PeriodicWave, WaveForm};

#[derive(Parser)]
/// A gravity wave in a periodic channel: the amplitude it loses per period.
struct Args {
    /// A progressive wave instead of a standing one.
    #[arg(long)]
    progressive: bool,
    /// Particles over the depth.
    #[arg(long, value_parser = positive_count)]
    rows: Option<usize>,
    /// Amplitude (m; 0.025).
    #[arg(long, value_parser = positive)]
    amplitude: Option<f64>,
    /// Still-water depth (m; 0.3).
    #[arg(long, value_parser = positive)]
    depth: Option<f64>,
    /// Periods to run.
    #[arg(long, default_value_t = 8.0, value_parser = positive)]
    periods: f64,
    /// mDBC bed (no-slip) instead of DBC.
    #[arg(long)]
    mdbc: bool,
    /// Kernel-gradient correction of the pressure term.
    #[arg(long)]
    kgc: bool,
    /// Leap-frog Verlet (Euler step every 40) instead of Symplectic.
    #[arg(long)]
    verlet: bool,
    /// Print every half period's amplitudes.
    #[arg(long)]
    verbose: bool,
    #[command(flatten)]
    numerics: WaveArgs,
    #[arg(long, default_value_t = 2, value_parser = positive_count)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("periodic_wave", run);
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut wave = PeriodicWave::new();
    if args.progressive {
        wave.form = WaveForm::Progressive;
    }
    wave.rows = args.rows.unwrap_or(wave.rows);
    wave.amplitude = args.amplitude.unwrap_or(wave.amplitude);
    wave.depth = args.depth.unwrap_or(wave.depth);
    wave.viscosity = args.numerics.viscosity.unwrap_or(wave.viscosity);
    wave.sound_factor = args.numerics.sound_factor.unwrap_or(wave.sound_factor);
    wave.smoothing_factor = args
        .numerics
        .smoothing_factor
        .unwrap_or(wave.smoothing_factor);
    if args.mdbc {
        wave.boundary = BoundaryModel::Mdbc { slip: Slip::NoSlip };
    }
    let mut config = wave.config();
    args.numerics.apply(&mut config);
    if args.kgc {
        config.gradient_correction = Some(GradientCorrection::default());
    }
    if args.verlet {
        config.integrator = Integrator::Verlet { euler_interval: 40 };
    }
    let k = wave.wavenumber();
    println!(
        "periodic_wave: h = {} m, L = {:.4} m (kh = {:.3}), a = {} m, T = {:.4} s; Δx = {:.4} m, h_k = {} Δx, c0 = {:.2} m/s, α = {}, δ = {:?}",
        wave.depth,
        wave.wavelength,
        k * wave.depth,
        wave.amplitude,
        wave.period(),
        wave.dx(),
        wave.smoothing_factor,
        wave.c0(),
        config.artificial_viscosity,
        config.density_diffusion
    );
    let t_end = args.periods * wave.period();
    let r = wave.run_with(config, t_end, Some(args.threads))?;
    let periods = r.per_period();
    let ke = r.kinetic_amplitudes();
    let lv = r.level_amplitudes();
    if args.verbose {
        for (t, a, h) in &periods {
            println!("  period about t = {t:.3} s: √(mean kinetic energy) ratio {a:.4}, level range at L/2 {h:.5} m");
        }
        for (t, a) in &ke {
            println!("  kinetic peak t = {t:.3} s: amplitude ratio {a:.4}");
        }
        for (t, a) in &lv {
            println!("  level swing t = {t:.3} s: |η − h| = {a:.5} m");
        }
    }
    let nu = wave.viscosity / 1000.0;
    let physical = 1.0 - (-2.0 * nu * k * k * wave.period()).exp();
    let mean_ke: Vec<(f64, f64)> = periods.iter().map(|p| (p.0, p.1)).collect();
    let range: Vec<(f64, f64)> = periods.iter().map(|p| (p.0, p.2)).collect();
    let (ke_loss, lv_loss) = match wave.form {
        WaveForm::Standing => (
            r.loss_per_period(&ke),
            r.loss_per_period(&lv[1.min(lv.len())..]),
        ),
        WaveForm::Progressive => (r.loss_per_period(&mean_ke), r.loss_per_period(&range)),
    };
    let pct = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{:.2} %", 100.0 * v));
    println!(
        "amplitude lost per period: {} (kinetic energy), {} (level at L/2), by period means: {}, {}; against {:.4} % by water's viscosity; first level swing {:.4} m of a = {} m",
        pct(ke_loss),
        pct(lv_loss),
        pct(r.loss_per_period(&mean_ke)),
        pct(r.loss_per_period(&range)),
        100.0 * physical,
        lv.first().map_or(f64::NAN, |p| p.1),
        wave.amplitude
    );
    println!(
        "summary: {}, amplitude loss per period {}",
        r.solver.summary(),
        pct(ke_loss)
    );
    Ok(())
}
