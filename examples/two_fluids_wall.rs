//! Two fluids behind a thin middle wall (shared/paper.md §3.2): a water
//! column (left) and a column of the Bingham mud of §3.1 (right), each
//! against the outer wall of its own compartment, are released at t = 0
//! and collapse towards a middle wall of boundary particles. The example
//! runs the shared case, then each fluid alone in the same geometry, and
//! reports per fluid the largest difference in front (runout) and maximum
//! height between the shared and the solo run: the phases must not feel
//! each other through the wall.
//!
//! All three runs take the same fixed time step by default (`--dt common`,
//! the smaller of the mud's viscous limit and the acoustic limit, with a
//! margin; the example checks it stayed below every adaptive limit), so the
//! only thing that differs between them is the presence of the other fluid.
//! `--dt adaptive` lets each run choose its own step (then the shared run's
//! water steps at the mud's viscous limit and the runs differ by that).
//!
//! Measured at the default Δx = 2.5 mm (5 276 particles, 1.2 s): with the
//! common step (2.91e-5 s, 41 206 steps) each fluid's history is bitwise
//! that of its solo run. With `--dt adaptive` the water front differs by up
//! to 1.6 mm (1.1 % of its runout gain) and its highest point by 6.7 cm at
//! 0.85 s, the mud's by 7e-6 m and 1.2 cm: the different step sequences
//! seed a chaotic divergence of the run-up and backwash jets, while no
//! particle of either fluid comes within 2.6 support radii of the other
//! and no wall particle ever has both in its support.
//!
//! ```text
//! cargo run --release --example two_fluids_wall                    # dx 2.5 mm, 1.2 s, three runs
//! cargo run --release --example two_fluids_wall -- --quick         # coarse and short
//! cargo run --release --example two_fluids_wall -- --wall-layers 3 # thinner wall: wall particles see both fluids
//! ```

use sph::cli::{ExampleArgs, KernelChoice, OptSpec};
use sph::core::{Integrator, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::output::ColourBy;
use sph::rheology::Bingham;
use sph::runner::Runner;
use sph::scenes::{Contents, Difference, GaugeTrace, TwoFluidsWall};

const OPTS: &[OptSpec] = &[
    OptSpec {
        name: "wall-layers",
        takes_value: true,
        help: "particle layers of the middle wall (6; at least 3)",
    },
    OptSpec {
        name: "compartment-length",
        takes_value: true,
        help: "inner length of each compartment in m (0.25)",
    },
    OptSpec {
        name: "yield-stress",
        takes_value: true,
        help: "mud yield stress in Pa (25)",
    },
    OptSpec {
        name: "alpha",
        takes_value: true,
        help: "Bingham regularisation of the mud (1000)",
    },
    OptSpec {
        name: "artificial-viscosity",
        takes_value: true,
        help: "Monaghan alpha (0.02)",
    },
    OptSpec {
        name: "dt",
        takes_value: true,
        help: "common (one fixed step for the three runs, default) | adaptive",
    },
];

/// The study's snapshot instants (s).
const INSTANTS: [f64; 6] = [0.0, 0.1, 0.3, 0.6, 0.75, 1.2];

/// What one run leaves for the comparison.
struct RunResult {
    contents: Contents,
    trace: GaugeTrace,
    summary: sph::core::RunSummary,
    /// Smallest water–mud distance over the run (m).
    min_fluid_distance: f64,
    /// Most boundary particles with both fluids in their support at once.
    walls_seeing_both: usize,
    /// Largest penetration past a wall face over the run (m).
    penetration: f64,
    mass_conserved: bool,
    /// Smallest adaptive limits (force, acoustic, viscous) seen (s).
    min_limit: [f64; 3],
}

fn main() {
    if let Err(e) = run() {
        eprintln!("two_fluids_wall: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = ExampleArgs::from_env("two_fluids_wall", OPTS)?;
    // Rayon's global pool, this thread in it, one core per worker; the
    // solvers below step on it (`threads` left unset in their config).
    sph::threads::init_global_pool(args.threads)?;
    let mut case = TwoFluidsWall::study();
    if let Some(dx) = args.dx {
        case.dx = dx;
    } else if args.quick {
        case.dx = 0.005;
    }
    let layers = args.positive_or("wall-layers", case.middle_wall_layers as f64)?;
    if layers.fract() != 0.0 {
        return Err(format!("--wall-layers must be a whole number, got {layers}").into());
    }
    case.middle_wall_layers = layers as usize;
    case.compartment_length = args.positive_or("compartment-length", case.compartment_length)?;
    case.mud_yield_stress = args.f64_or("yield-stress", case.mud_yield_stress)?;
    case.mud_alpha = args.positive_or("alpha", case.mud_alpha)?;
    let t_end = args.t_end.unwrap_or(if args.quick { 0.4 } else { 1.2 });
    let h = 1.5 * case.dx;
    let common_dt = match args.str_or("dt", "common") {
        "common" => Some(case.common_time_step(h)),
        "adaptive" => None,
        o => return Err(format!("--dt must be common or adaptive, got {o:?}").into()),
    };
    let config = SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: args.f64_or("artificial-viscosity", 0.02)?,
        density_diffusion: Some(0.1),
        fixed_dt: common_dt,
        boundary: args.boundary_or(sph::core::BoundaryModel::Dbc)?,
        ..SolverConfig::default()
    };
    let s = 2.0 * h;
    println!(
        "two_fluids_wall: {case:?}\n  t_end {t_end} s, h = 1.5 dx = {h:.3e} m (support {s:.3e} m), Symplectic, time step: {}",
        common_dt.map_or("adaptive per run".to_string(), |dt| format!("common fixed {dt:.3e} s"))
    );
    println!(
        "  middle wall {} layers = {:.4} m: fluid gap T + dx = {:.4} m {} support; wall particles {} (T >= 2 support = {:.4} m needed)",
        case.middle_wall_layers,
        case.middle_wall_thickness(),
        case.fluid_gap(),
        if case.separates(s) { ">" } else { "<=" },
        if case.isolates(s) {
            "cannot see both fluids"
        } else {
            "CAN see both fluids"
        },
        2.0 * s
    );
    let mut results = Vec::new();
    for contents in [Contents::Both, Contents::WaterOnly, Contents::MudOnly] {
        let c = case.with_contents(contents);
        println!("\n== run {}: {contents:?}", contents.label());
        let r = match args.kernel {
            KernelChoice::Wendland => {
                simulate(&args, &c, WendlandC2::new(h)?, config.clone(), t_end)?
            }
            KernelChoice::Cubic => {
                simulate(&args, &c, CubicSpline::new(h)?, config.clone(), t_end)?
            }
        };
        results.push(r);
    }
    report(&case, &results, common_dt, t_end);
    println!(
        "outputs in {}/{{both,water_only,mud_only}}",
        args.out.display()
    );
    Ok(())
}

fn simulate<K: Kernel<2>>(
    args: &ExampleArgs,
    case: &TwoFluidsWall,
    kernel: K,
    config: SolverConfig,
    t_end: f64,
) -> Result<RunResult, Box<dyn std::error::Error>> {
    let mut solver = Solver::new(case.build::<Bingham>()?, kernel, config)?;
    let l = case.tank_length();
    let mut runner = Runner::new(
        args.out.join(case.contents.label()),
        "two_fluids_wall",
        ((-0.02, l + 0.02), (-0.02, case.wall_height + 0.02)),
    );
    runner.frames = args.frames()?;
    runner.title = format!(
        "two fluids behind a middle wall ({})",
        case.contents.label()
    );
    for &t in INSTANTS.iter().filter(|&&t| t <= t_end + 1e-9) {
        runner.snapshots.push((t, ColourBy::HorizontalVelocity));
        runner.snapshots.push((t, ColourBy::Phase));
    }
    let mass0: Vec<f64> = solver.phase_gauges().iter().map(|g| g.mass).collect();
    let mut trace = GaugeTrace::default();
    let mut min_fluid_distance = f64::INFINITY;
    let mut walls_seeing_both = 0;
    let mut penetration = f64::NEG_INFINITY;
    let mut min_limit = [f64::INFINITY; 3];
    {
        let mut each_step = |s: &Solver<K, Tait, Bingham, 2>| {
            trace.record(case, s);
            if s.steps() > 0 {
                let lim = s.time_step_limits();
                for (m, l) in min_limit
                    .iter_mut()
                    .zip([lim.force, lim.acoustic, lim.viscous])
                {
                    *m = m.min(l);
                }
            }
            // The separation check sorts the fluid: every 5 steps is plenty
            // (a particle moves < 0.01 dx per step).
            if s.steps() % 5 == 0 {
                let sep = case.separation(s);
                min_fluid_distance = min_fluid_distance.min(sep.min_fluid_distance);
                walls_seeing_both = walls_seeing_both.max(sep.walls_seeing_both);
                penetration = penetration.max(sep.penetration);
            }
        };
        runner.run_with(&mut solver, t_end, &mut each_step)?;
    }
    let mass_conserved = solver
        .phase_gauges()
        .iter()
        .zip(&mass0)
        .all(|(g, m)| g.mass == *m);
    let summary = solver.summary();
    let last = trace.gauges.last().copied();
    let arrival = |ph: usize| {
        trace
            .time
            .iter()
            .zip(&trace.gauges)
            .find(|(_, g)| g[ph].front >= case.compartment_length - case.dx)
            .map_or("not reached".to_string(), |(t, _)| format!("t = {t:.3} s"))
    };
    for ph in [TwoFluidsWall::WATER, TwoFluidsWall::MUD] {
        if let (true, Some(g)) = (case.contents.has(ph), last) {
            println!(
                "  {}: runout {:.4} m, max height {:.4} m at t = {:.3} s; reaches the middle wall (runout >= {:.4} m): {}",
                solver.materials()[ph].name,
                g[ph].front,
                g[ph].max_height,
                solver.time(),
                case.compartment_length - case.dx,
                arrival(ph)
            );
        }
    }
    println!("  {summary}");
    Ok(RunResult {
        contents: case.contents,
        trace,
        summary,
        min_fluid_distance,
        walls_seeing_both,
        penetration,
        mass_conserved,
        min_limit,
    })
}

fn report(case: &TwoFluidsWall, results: &[RunResult], common_dt: Option<f64>, t_end: f64) {
    let both = &results[0];
    let solo = |ph: usize| &results[1 + ph];
    let s = 3.0 * case.dx;
    println!("\nshared vs solo, over 0..{t_end} s (front = runout from the fluid's back wall):");
    println!("  fluid | max |Δ front| (m) | rel. to solo runout gain | at t (s) | max |Δ height| (m) | rel. to solo height change | at t (s) | bitwise identical");
    let mut line = Vec::new();
    for (ph, name) in [(TwoFluidsWall::WATER, "water"), (TwoFluidsWall::MUD, "mud")] {
        let front: Difference = both.trace.max_difference(&solo(ph).trace, ph, |g| g.front);
        let height = both
            .trace
            .max_difference(&solo(ph).trace, ph, |g| g.max_height);
        let identical = both.trace.time == solo(ph).trace.time
            && both
                .trace
                .gauges
                .iter()
                .zip(&solo(ph).trace.gauges)
                .all(|(a, b)| a[ph] == b[ph] || (a[ph].front.is_nan() && b[ph].front.is_nan()));
        println!(
            "  {name:<5} | {:>16.3e} | {:>22.3} % | {:>8.4} | {:>17.3e} | {:>22.3} % | {:>8.4} | {identical}",
            front.max_abs,
            100.0 * front.relative(),
            front.at_time,
            height.max_abs,
            100.0 * height.relative(),
            height.at_time,
        );
        line.push(format!(
            "{name} front {:.2e} m ({:.3} %), height {:.2e} m ({:.3} %)",
            front.max_abs,
            100.0 * front.relative(),
            height.max_abs,
            100.0 * height.relative()
        ));
    }
    println!(
        "  relative to the solo run's largest change of the gauge over the run (runout gain L -> middle wall; height change)"
    );
    println!("\nper run:");
    for r in results {
        println!(
            "  {:<10} | {} | phase masses conserved exactly: {} | min water–mud distance {} | walls seeing both fluids (max) {} | deepest penetration {:+.2} dx{}",
            r.contents.label(),
            r.summary,
            r.mass_conserved,
            if r.min_fluid_distance.is_finite() {
                format!("{:.4} m = {:.2} support", r.min_fluid_distance, r.min_fluid_distance / s)
            } else {
                "-".into()
            },
            r.walls_seeing_both,
            r.penetration / case.dx,
            common_dt.map_or(String::new(), |dt| format!(
                " | fixed dt / smallest adaptive limit (force, acoustic, viscous) {:.2}, {:.2}, {:.2}",
                dt / r.min_limit[0], dt / r.min_limit[1], dt / r.min_limit[2]
            ))
        );
    }
    let wall: f64 = results.iter().map(|r| r.summary.wall_time).sum();
    println!(
        "\nphase isolation through the middle wall: {}; wall {:.2} s (shared {:.2} s + solo {:.2} s + {:.2} s)",
        line.join("; "),
        wall,
        results[0].summary.wall_time,
        results[1].summary.wall_time,
        results[2].summary.wall_time
    );
}
