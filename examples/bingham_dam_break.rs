//! Bingham dam break (shared/paper.md §3.1): a column of a water–kaolinite
//! mixture (ρ = 1452 kg/m³, τ_y = 25 Pa, μ = 0.07 Pa·s, regularised Bingham
//! with α = 1000) collapses against the left wall of an open tank.
//!
//! Reports the dimensionless front x/H against T = t sqrt(g/H) (a table,
//! every gauge sample in `<out>/front_dimensionless.csv` and `.png`), whether
//! the deposit has stopped (kinetic energy against its peak), and the final
//! runout and deposit profile (`<out>/deposit_profile.csv` and `.png`)
//! against the arrested yield-stress profile of the shallow limit,
//! `h(x) = sqrt(2τ_y(x_f − x)/(ρg))` with x_f from the column area. No
//! digitised Komatina & Jovanovic (1997) data is at hand
//! (shared/validation/README.txt §2), so that closed form is the reference;
//! for a column as tall as it is wide it is an order-of-magnitude check and
//! a lower bound on the runout, not a prediction. Also writes the runner's
//! outputs: `gauges.csv`, the VTK series, PNG snapshots coloured by phase
//! and by horizontal velocity at 0, 0.1, 0.25, 0.5 and 1 × t_end.
//!
//! ```text
//! cargo run --release --example bingham_dam_break              # H = L = 0.1 m, dx = H/30, 1 s
//! cargo run --release --example bingham_dam_break -- --quick   # coarse (H/12), 0.8 s
//! cargo run --release --example bingham_dam_break -- --yield-stress 60 --alpha 1000
//! ```

use sph::cli::{ExampleArgs, KernelChoice, OptSpec};
use sph::core::{Integrator, Scene, Solver, SolverConfig};
use sph::eos::Tait;
use sph::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::output::ColourBy;
use sph::reference::{bingham_arrested_height, interpolate};
use sph::rheology::Bingham;
use sph::runner::Runner;
use sph::scenes::BinghamColumn;
use std::io::Write;

const OPTS: &[OptSpec] = &[
    OptSpec {
        name: "column-height",
        takes_value: true,
        help: "column height H in m (0.1)",
    },
    OptSpec {
        name: "column-width",
        takes_value: true,
        help: "column width L in m (0.1)",
    },
    OptSpec {
        name: "tank-length",
        takes_value: true,
        help: "tank length in m (2.5 x shallow arrested runout, >= 4 L)",
    },
    OptSpec {
        name: "yield-stress",
        takes_value: true,
        help: "yield stress tau_y in Pa (25)",
    },
    OptSpec {
        name: "viscosity",
        takes_value: true,
        help: "plastic viscosity mu in Pa s (0.07)",
    },
    OptSpec {
        name: "alpha",
        takes_value: true,
        help: "Bingham regularisation: unyielded viscosity alpha*mu (1000)",
    },
    OptSpec {
        name: "sound-speed",
        takes_value: true,
        help: "c0 in m/s (10 sqrt(2 g H))",
    },
    OptSpec {
        name: "level-probe",
        takes_value: true,
        help: "x positions (m) of level probes, comma-separated",
    },
];

/// Dimensionless times T = t sqrt(g/H) of the printed front table.
const TABLE_T: [f64; 12] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0];

fn main() {
    if let Err(e) = run() {
        eprintln!("bingham_dam_break: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = ExampleArgs::from_env("bingham_dam_break", OPTS)?;
    // Rayon's global pool, this thread in it, one core per worker; the
    // solvers below step on it (`threads` left unset in their config).
    sph::threads::init_global_pool(args.threads)?;
    let height = args.positive_or("column-height", 0.1)?;
    let width = args.positive_or("column-width", 0.1)?;
    let mut case = BinghamColumn::study(height, width);
    case.yield_stress = args.f64_or("yield-stress", case.yield_stress)?;
    if case.yield_stress < 0.0 {
        return Err(format!("--yield-stress must be >= 0 Pa, got {}", case.yield_stress).into());
    }
    case.viscosity = args.positive_or("viscosity", case.viscosity)?;
    case.alpha = args.positive_or("alpha", case.alpha)?;
    case.sound_speed = args.positive_or("sound-speed", case.sound_speed)?;
    case.dx = args.dx.unwrap_or(if args.quick {
        height / 12.0
    } else {
        height / 30.0
    });
    case.tank_length = args.positive_or("tank-length", case.default_tank_length())?;
    let t_end = args.t_end.unwrap_or(if args.quick { 0.8 } else { 1.0 });
    let config = SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.01,
        density_diffusion: Some(0.1),
        boundary: args.boundary_or(sph::core::BoundaryModel::Dbc)?,
        ..SolverConfig::default()
    };
    println!(
        "bingham_dam_break: H = {height} m, L = {width} m, tank {:.3} m, dx = {:.5} m (H/{:.0}), h = {:.5} m, \
         rho = {} kg/m3, tau_y = {} Pa, mu = {} Pa s, alpha = {}, c0 = {:.2} m/s, t_end = {t_end} s",
        case.tank_length,
        case.dx,
        height / case.dx,
        1.5 * case.dx,
        case.density,
        case.yield_stress,
        case.viscosity,
        case.alpha,
        case.sound_speed
    );
    let scene = case.build::<Bingham>()?;
    let h = 1.5 * case.dx;
    match args.kernel {
        KernelChoice::Wendland => simulate(&args, &case, scene, WendlandC2::new(h)?, config, t_end),
        KernelChoice::Cubic => simulate(&args, &case, scene, CubicSpline::new(h)?, config, t_end),
    }
}

fn simulate<K: Kernel<2>>(
    args: &ExampleArgs,
    case: &BinghamColumn,
    scene: Scene<2, Tait, Bingham>,
    kernel: K,
    config: SolverConfig,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let g = BinghamColumn::G;
    let (hh, dx) = (case.column_height, case.dx);
    let mut solver = Solver::new(scene, kernel, config)?;
    let fluid = solver.phase_gauges()[0].particles;
    let mass0 = solver.phase_gauges()[0].mass;
    let mut runner = Runner::new(
        args.out.clone(),
        "bingham_dam_break",
        (
            (-0.02 * hh, case.tank_length + 0.02 * hh),
            (-0.05 * hh, 1.2 * hh),
        ),
    );
    runner.frames = args.frames()?;
    runner.level_probes = args.list("level-probe")?;
    runner.title = format!("Bingham dam break, tau_y = {} Pa", case.yield_stress);
    for f in [0.0, 0.1, 0.25, 0.5, 1.0] {
        runner.snapshots.push((f * t_end, ColourBy::Phase));
        runner
            .snapshots
            .push((f * t_end, ColourBy::HorizontalVelocity));
    }
    let history = runner.run(&mut solver, t_end)?;

    // Dimensionless front x/H against T = t sqrt(g/H).
    let scale = (g / hh).sqrt();
    let front = history.front(0);
    let ke = history.series(0, |p| p.kinetic_energy);
    let ts: Vec<f64> = front.iter().map(|(t, _)| t * scale).collect();
    let zs: Vec<f64> = front.iter().map(|(_, x)| x / hh).collect();
    std::fs::create_dir_all(&args.out)?;
    let mut csv = std::io::BufWriter::new(std::fs::File::create(
        args.out.join("front_dimensionless.csv"),
    )?);
    writeln!(
        csv,
        "# Bingham dam break front: T = t sqrt(g/H), Z = x_front/H (x from the left wall); H = {hh} m, L = {} m, tau_y = {} Pa, dx = {dx} m",
        case.column_width, case.yield_stress
    )?;
    writeln!(csv, "T,Z,t_s,x_front_m,kinetic_energy_j")?;
    for (t, g) in history.time.iter().zip(&history.gauges) {
        writeln!(
            csv,
            "{:.6},{:.6},{:.6e},{:.6e},{:.6e}",
            t * scale,
            g[0].front_x / hh,
            t,
            g[0].front_x,
            g[0].kinetic_energy
        )?;
    }
    csv.flush()?;
    println!("  T = t sqrt(g/H) | t (s)  | x_front/H");
    for &t_star in TABLE_T.iter() {
        if let Some(z) = interpolate(&ts, &zs, t_star) {
            println!("  {t_star:>6.2}          | {:.4} | {z:.4}", t_star / scale);
        }
    }

    // Has the deposit stopped? Kinetic energy now against its peak, and the
    // front speed over the last 10 % of the run.
    let ke_peak = ke.iter().map(|p| p.1).fold(0.0, f64::max);
    let ke_end = ke.last().map_or(f64::NAN, |p| p.1);
    let t_stop = ke
        .iter()
        .skip_while(|p| p.1 < ke_peak)
        .find(|p| p.1 < 1e-3 * ke_peak)
        .map(|p| p.0);
    let x_end = solver.phase_gauges()[0].front_x;
    let front_t: Vec<f64> = front.iter().map(|p| p.0).collect();
    let front_x: Vec<f64> = front.iter().map(|p| p.1).collect();
    let x_before = interpolate(&front_t, &front_x, 0.9 * solver.time()).unwrap_or(f64::NAN);
    let front_speed = (x_end - x_before) / (0.1 * solver.time());
    println!(
        "  kinetic energy at the end {:.3e} J/m = {:.1e} of its peak {:.3e} J/m ({}); front speed over the last 10 % of the run {:.4} m/s",
        ke_end,
        ke_end / ke_peak,
        ke_peak,
        match t_stop {
            Some(t) => format!("below 1e-3 of the peak from t = {t:.3} s, T = {:.2}", t * scale),
            None => "still flowing: raise --t-end".to_string(),
        },
        front_speed
    );

    // Final deposit against the arrested yield-stress profile.
    let xf = case.arrested_runout();
    let arrested = |x: f64| {
        if xf.is_finite() {
            bingham_arrested_height(x, xf, case.yield_stress, case.density, g)
        } else {
            f64::NAN
        }
    };
    let level = |x: f64| {
        let l = solver.level_at(x);
        if l.is_finite() {
            l
        } else {
            0.0
        }
    };
    let x_max = if xf.is_finite() { x_end.max(xf) } else { x_end };
    let mut prof =
        std::io::BufWriter::new(std::fs::File::create(args.out.join("deposit_profile.csv"))?);
    writeln!(
        prof,
        "# Deposit at t = {:.4} s: SPH level (highest particle within dx of x, + dx/2; 0 where no fluid) and the arrested yield-stress profile (shallow limit)",
        solver.time()
    )?;
    writeln!(prof, "x_m,h_sph_m,h_arrested_m")?;
    let (mut sq, mut n) = (0.0, 0usize);
    let (mut sph_pts, mut ref_pts) = (Vec::new(), Vec::new());
    let mut x = 0.5 * dx;
    while x < x_max + dx {
        let (hs, hr) = (level(x), arrested(x));
        writeln!(prof, "{x:.6},{hs:.6},{hr:.6}")?;
        sph_pts.push((x / hh, hs / hh));
        if hr.is_finite() {
            ref_pts.push((x / hh, hr / hh));
            sq += (hs - hr).powi(2);
            n += 1;
        }
        x += dx;
    }
    prof.flush()?;
    println!(
        "  deposit at t = {:.3} s (x from the left wall):",
        solver.time()
    );
    if xf.is_finite() {
        println!("  x (m)   | x/x_f | SPH h (m) | arrested h (m)");
        for frac in [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0, 1.25, 1.5] {
            let x = (frac * xf).max(0.5 * dx);
            println!(
                "  {x:.4}  | {:.2}  | {:.4}    | {:.4}",
                x / xf,
                level(x),
                arrested(x)
            );
        }
    } else {
        println!("  x (m)   | x/x_front | SPH h (m)");
        for frac in [0.0, 0.25, 0.5, 0.75, 0.9] {
            let x = (frac * x_end).max(0.5 * dx);
            println!("  {x:.4}  | {:.2}      | {:.4}", x / x_end, level(x));
        }
    }
    plot(
        &args.out.join("front_dimensionless.png"),
        "Bingham dam break: front",
        "T = t sqrt(g/H)",
        "x_front / H",
        &[(
            "SPH",
            &ts.iter()
                .copied()
                .zip(zs.iter().copied())
                .collect::<Vec<_>>(),
        )],
    )?;
    plot(
        &args.out.join("deposit_profile.png"),
        &format!("deposit at t = {:.2} s", solver.time()),
        "x / H",
        "h / H",
        &[
            ("SPH", &sph_pts),
            ("arrested yield-stress profile", &ref_pts),
        ],
    )?;

    let p = solver.particles();
    let half = 0.5 * dx;
    let crossed = (0..p.len())
        .filter(|&i| {
            p.kind[i].is_fluid() && {
                let x = p.position[i];
                x[0] < -half || x[0] > case.tank_length + half || x[1] < -half
            }
        })
        .count();
    if x_end > case.tank_length - 2.0 * dx {
        println!(
            "  warning: the flow reached the far wall (x = {:.3} m): its runout is the tank's; raise --tank-length",
            case.tank_length
        );
    }
    let mass_ok = solver.phase_gauges()[0].mass == mass0;
    let summary = solver.summary();
    let rms = (sq / n.max(1) as f64).sqrt();
    if xf.is_finite() {
        let h0 = arrested(0.0);
        println!(
            "reference: arrested yield-stress slump of area A = H L = {:.4} m2/m, shallow limit (Liu & Mei 1989; Matson & Hogg 2007): \
             x_f = (3A/(2 sqrt(2 tau_y/(rho g))))^(2/3) = {xf:.4} m = {:.2} H, h(0) = {h0:.4} m = {:.3} H.",
            case.area(),
            xf / hh,
            h0 / hh
        );
        println!(
            "  it applies where h << runout (here h(0)/x_f = {:.2}) and the slump is slow (viscous-plastic, no inertia). This column \
             (H/L = {:.2}{}) collapses inertially, front speed up to {:.2} sqrt(gH), so the profile is an order-of-magnitude check only. \
             In the shallow limit it is the steepest deposit that can stand, i.e. a lower bound on the runout of any deposit at rest: \
             SPH runout >= x_f: {}.",
            h0 / xf,
            hh / case.column_width,
            if hh / case.column_width > 0.2 { ", not shallow" } else { "" },
            max_speed(&front) / (g * hh).sqrt(),
            if x_end >= xf { "yes" } else { "NO" }
        );
    }
    println!(
        "{summary}; {fluid} fluid particles; mass conserved exactly: {mass_ok}; fluid particles past a wall: {crossed}"
    );
    if xf.is_finite() {
        println!(
            "runout {x_end:.4} m = {:.3} H{} vs arrested x_f {xf:.4} m: error {:+.1} %; deposit profile RMS error {rms:.4} m = {:.1} % of H \
             ({n} points over x in [0, {x_max:.3}] m); wall {:.2} s",
            x_end / hh,
            if t_stop.is_none() { " (still flowing)" } else { "" },
            100.0 * (x_end - xf) / xf,
            100.0 * rms / hh,
            summary.wall_time
        );
    } else {
        println!(
            "runout {x_end:.4} m = {:.3} H at t = {:.3} s; no arrested reference for tau_y = 0 (a Newtonian column does not stop); wall {:.2} s",
            x_end / hh,
            solver.time(),
            summary.wall_time
        );
    }
    println!("outputs in {}", args.out.display());
    Ok(())
}

/// Largest front speed (m/s), from samples 10 apart (the front moves in
/// steps of about Δx).
fn max_speed(front: &[(f64, f64)]) -> f64 {
    front
        .windows(11)
        .filter(|w| w[10].0 > w[0].0)
        .map(|w| (w[10].1 - w[0].1) / (w[10].0 - w[0].0))
        .fold(0.0, f64::max)
}

/// A PNG line plot of `series` (name, points).
fn plot(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &Vec<(f64, f64)>)],
) -> Result<(), Box<dyn std::error::Error>> {
    let series: Vec<Series> = series
        .iter()
        .filter(|(_, pts)| !pts.is_empty())
        .map(|(name, pts)| Series {
            name,
            points: pts,
            style: SeriesStyle::Line,
            colour: None,
        })
        .collect();
    if series.is_empty() {
        return Ok(());
    }
    let opts = PlotOptions {
        width_px: 900,
        height_px: 600,
        title: title.to_string(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        log_x: false,
        log_y: false,
        x_range: None,
        y_range: None,
    };
    line_plot(path, &opts, &series)?;
    Ok(())
}
