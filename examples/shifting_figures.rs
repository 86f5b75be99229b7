//! The figures of `docs/accuracy.md`, section "Particle shifting": one run
//! of the hydrostatic tank or of Martin & Moyce's dam break, with or without
//! particle shifting, and its error against the reference.
//!
//! * `hydrostatic`: `sph::scenes::HydrostaticTank` (0.1 m × 0.2 m of water,
//!   `n` particles over the depth, c0 = 10 sqrt(gH)); the pressure at the
//!   centre of the bottom row against ρ0 g (H − Δx/2), mean over the last
//!   20 % of each window, 0–0.5 s and 0–`t_end` (one run gives both), as
//!   the validation report's case.
//! * `martin_moyce`: `sph::scenes::MartinMoyce` at a/`n`, 0.19 s; the mean
//!   |Z_sim − Z| over the 15 points of Table 2 (T shifted by +0.175), and
//!   the closest pair of fluid particles over the run (in Δx).
//!
//! Numerics of the report (Wendland, h = 1.5 Δx, α = 0.02, δ-SPH 0.1,
//! Symplectic), `Shifting::DEFAULT` with `--shifting`.
//!
//! ```text
//! cargo run --release --example shifting_figures -- hydrostatic 40 --boundary mdbc --shifting --t-end 2
//! cargo run --release --example shifting_figures -- martin-moyce 20 --boundary mdbc
//! ```

use clap::Parser;
use nalgebra::Vector2;
use sph::core::{BoundaryModel, Shifting, Solver, SolverConfig};
use sph::kernels::WendlandC2;
use sph::reference::martin_moyce_error;
use sph::rheology::Newtonian;
use sph::scenes::{HydrostaticTank, MartinMoyce, G};

/// Which case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum CaseChoice {
    /// The tank at rest.
    Hydrostatic,
    /// The dam break of Martin & Moyce (1952).
    MartinMoyce,
}

/// One run of a shifting figure.
#[derive(Parser)]
struct Args {
    /// The case.
    #[arg(value_enum)]
    case: CaseChoice,
    /// Particles over the depth (hydrostatic) or over a (Martin & Moyce).
    n: usize,
    /// Wall model: dbc | mdbc | mdbc-freeslip.
    #[arg(long, default_value = "mdbc", value_parser = sph::cli::boundary)]
    boundary: BoundaryModel,
    /// Particle shifting with its default coefficients.
    #[arg(long)]
    shifting: bool,
    /// End time of the hydrostatic run (s).
    #[arg(long, default_value_t = 2.0, value_parser = sph::cli::positive)]
    t_end: f64,
    /// Worker threads of the solver.
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

fn main() {
    sph::cli::exit_on_error("shifting_figures", || {
        let args = Args::parse();
        let config = SolverConfig {
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            boundary: args.boundary,
            shifting: args.shifting.then_some(Shifting::DEFAULT),
            threads: Some(args.threads),
            ..SolverConfig::default()
        };
        let label = format!(
            "{:?} n={} {} shifting={}",
            args.case,
            args.n,
            args.boundary.name(),
            args.shifting
        );
        match args.case {
            CaseChoice::Hydrostatic => hydrostatic(&args, config, &label),
            CaseChoice::MartinMoyce => martin_moyce(&args, config, &label),
        }
    });
}

fn hydrostatic(
    args: &Args,
    config: SolverConfig,
    label: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let tank = HydrostaticTank {
        dx: 0.2 / args.n as f64,
        depth: 0.2,
        width: 0.1,
    };
    let mut s = Solver::new(
        tank.build::<Newtonian>()?,
        WendlandC2::new(1.5 * tank.dx)?,
        config,
    )?;
    let probe = Vector2::new(0.05, 0.5 * tank.dx);
    let windows = [0.5f64.min(args.t_end), args.t_end];
    let mut sums = [(0.0, 0usize); 2];
    let mut vmax = 0.0f64;
    s.run_until(args.t_end, |s| {
        let t = s.time();
        for (k, &w) in windows.iter().enumerate() {
            if t >= 0.8 * w && t <= w * (1.0 + 1e-12) {
                sums[k].0 += s.pressure_at(&probe).unwrap_or(f64::NAN);
                sums[k].1 += 1;
            }
        }
        if t >= 0.8 * args.t_end {
            let p = s.particles();
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    vmax = vmax.max(p.velocity[i].norm());
                }
            }
        }
    })?;
    let exact = 1000.0 * G * (tank.depth - 0.5 * tank.dx);
    let m = s.summary();
    println!(
        "{label}: error at {} s {:.3} %, at {} s {:.3} %; largest speed over the last 20 % {:.3} % of sqrt(gH); {} steps, {:.1} s wall, {:.0} ns/particle/step",
        windows[0],
        100.0 * (sums[0].0 / sums[0].1 as f64 / exact - 1.0).abs(),
        windows[1],
        100.0 * (sums[1].0 / sums[1].1 as f64 / exact - 1.0).abs(),
        100.0 * vmax / (G * tank.depth).sqrt(),
        m.steps,
        m.wall_time,
        m.ns_per_particle_step()
    );
    Ok(())
}

fn martin_moyce(
    args: &Args,
    config: SolverConfig,
    label: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let a = MartinMoyce::A;
    let mm = MartinMoyce {
        dx: a / args.n as f64,
        a,
    };
    let mut s = Solver::new(
        mm.build::<Newtonian>()?,
        WendlandC2::new(1.5 * mm.dx)?,
        config,
    )?;
    let mut front = Vec::new();
    let mut closest = f64::INFINITY;
    s.run_until(0.19, |s| {
        front.push((s.time(), s.phase_gauges()[0].front_x));
        if s.steps() % 200 == 0 {
            closest = closest.min(closest_pair(s.particles(), 1.5 * mm.dx));
        }
    })?;
    closest = closest.min(closest_pair(s.particles(), 1.5 * mm.dx));
    let (err, _) = martin_moyce_error(&front, a, G, 0.175)?;
    let m = s.summary();
    println!(
        "{label}: front error {err:.4} a; closest fluid pair {:.3} dx; {} steps, {:.1} s wall, {:.0} ns/particle/step",
        closest / mm.dx,
        m.steps,
        m.wall_time,
        m.ns_per_particle_step()
    );
    Ok(())
}

/// The smallest distance between two fluid particles (m), found on a grid
/// of cells `cell` wide (pairs farther apart than `cell` are not seen).
fn closest_pair(p: &sph::core::Particles<2>, cell: f64) -> f64 {
    use std::collections::HashMap;
    let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    let key = |x: &Vector2<f64>| ((x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64);
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            cells.entry(key(&p.position[i])).or_default().push(i);
        }
    }
    let mut best = f64::INFINITY;
    for i in 0..p.len() {
        if !p.kind[i].is_fluid() {
            continue;
        }
        let (cx, cy) = key(&p.position[i]);
        for ox in -1..=1 {
            for oy in -1..=1 {
                if let Some(v) = cells.get(&(cx + ox, cy + oy)) {
                    for &j in v {
                        if j > i {
                            best = best.min((p.position[i] - p.position[j]).norm());
                        }
                    }
                }
            }
        }
    }
    best
}
