//! The classic dam break (2-D, Martin & Moyce's column) or a small 3-D one
//! (DualSPHysics' CaseDambreak) over MPI: slabs along x, one per rank.
//!
//! ```text
//! mpirun -np 2 cargo run --release --features mpi --example dam_break_mpi
//! mpirun -np 3 cargo run --release --features mpi --example dam_break_mpi -- --dim 3 --check
//! ```
//!
//! `--check` runs the single-process solver on rank 0 afterwards and
//! compares every particle bit for bit; `--fail-at-step N` poisons one
//! particle before step N to show the stop on every rank; `--plain` runs
//! the threaded solver alone (no driver), for the scaling table.

use clap::Parser;
use nalgebra::SVector;
use sph::core::{BoundaryModel, CellOrder, Particles, Scene, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::{DsphDamBreak3d, MartinMoyce};
use sph_mpi::{Comm, Distributed, DistributedOptions, MpiComm};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(about = "Dam break over MPI (slabs along x)")]
struct Args {
    /// 2 (Martin & Moyce, a = 0.05715 m) or 3 (CaseDambreak).
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Particle spacing (m); default a/40 in 2-D, 0.02 m in 3-D.
    #[arg(long)]
    dx: Option<f64>,
    /// Simulated time (s); default 0.2 in 2-D, 0.3 in 3-D.
    #[arg(long)]
    t_end: Option<f64>,
    /// Solver threads per rank.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Output directory.
    #[arg(long, default_value = "out/dam_break_mpi")]
    out: PathBuf,
    /// VTK frames over the run (0: none).
    #[arg(long, default_value_t = 10)]
    frames: usize,
    /// Compare with the single-process solver, bit for bit, on rank 0.
    #[arg(long)]
    check: bool,
    /// Check after every step that each particle has one owner.
    #[arg(long)]
    check_ownership: bool,
    /// Poison one fluid particle (velocity NaN) before this step.
    #[arg(long)]
    fail_at_step: Option<u64>,
    /// A row of gauges every this many steps (each row is a few
    /// collectives).
    #[arg(long, default_value_t = 10)]
    gauge_every: u64,
    /// Run the plain threaded solver instead (no driver, default order).
    #[arg(long)]
    plain: bool,
    /// With `--plain`: the driver's order settings (by id, a reorder
    /// every step).
    #[arg(long)]
    id_order: bool,
}

fn main() {
    let comm = MpiComm::init().expect("MPI initialised once");
    let rank = comm.rank();
    sph::cli::exit_on_error(&format!("dam_break_mpi (rank {rank})"), || {
        let args = Args::parse();
        match args.dim {
            2 => {
                let dx = args.dx.unwrap_or(MartinMoyce::A / 40.0);
                let case = MartinMoyce {
                    dx,
                    a: MartinMoyce::A,
                };
                let config = SolverConfig {
                    density_diffusion: Some(0.1),
                    ..SolverConfig::default()
                };
                run(
                    &args,
                    comm,
                    || Ok(case.build::<Newtonian>()?),
                    1.5 * dx,
                    config,
                    args.t_end.unwrap_or(0.2),
                )
            }
            3 => {
                let case = DsphDamBreak3d {
                    dx: args.dx.unwrap_or(0.02),
                };
                let config = SolverConfig {
                    boundary: BoundaryModel::Dbc,
                    ..DsphDamBreak3d::config()
                };
                run(
                    &args,
                    comm,
                    || case.build(),
                    case.h(),
                    config,
                    args.t_end.unwrap_or(0.3),
                )
            }
            d => Err(format!("--dim must be 2 or 3, got {d}").into()),
        }
    });
}

type Built<const D: usize> = Result<Scene<D, Tait, Newtonian>, Box<dyn std::error::Error>>;

fn run<const D: usize>(
    args: &Args,
    comm: MpiComm,
    scene: impl Fn() -> Built<D>,
    h: f64,
    mut config: SolverConfig,
    t_end: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    config.threads = Some(args.threads);
    let (rank, size) = (comm.rank(), comm.size());
    let kernel = WendlandC2::<D>::new(h)?;
    if args.plain {
        if rank == 0 {
            if args.id_order {
                config.cell_order = CellOrder::Id;
                config.reorder_interval = 1;
            }
            let mut s = Solver::new(scene()?, kernel, config)?;
            let start = Instant::now();
            s.run_until(t_end, |_| {})?;
            let wall = start.elapsed().as_secs_f64();
            println!(
                "plain solver: {} particles, {} steps, t = {:.3} s, wall {wall:.2} s, {:.0} ns/particle/step, {} threads",
                s.particles().len(),
                s.steps(),
                s.time(),
                wall * 1e9 / (s.particles().len() as f64 * s.steps() as f64),
                args.threads
            );
        }
        return Ok(());
    }
    let options = DistributedOptions {
        check_ownership: args.check_ownership,
        failure_dir: Some(args.out.join("last_good")),
        ..DistributedOptions::default()
    };
    let scene0 = scene()?;
    let poison = first_fluid_id(&scene0.particles);
    let mut run = Distributed::new(scene0, kernel, config.clone(), None, comm, options)?;
    let total = run.total();
    if rank == 0 {
        println!(
            "dam_break_mpi: {D}-D, {total} particles on {size} ranks ({} threads each), halo {:.4} m, slabs along axis {} cut at {:?}",
            args.threads,
            run.halo_width(),
            run.slabs().axis,
            run.slabs().cuts
        );
    }
    std::fs::create_dir_all(&args.out)?;
    let mut gauges = if rank == 0 {
        let mut f = std::fs::File::create(args.out.join("gauges.csv"))?;
        writeln!(
            f,
            "time_s,front_m,level_m,pressure_pa,mass,kinetic_energy_j,own_min,own_max"
        )?;
        Some(f)
    } else {
        None
    };
    // The gauges: level and bottom pressure at a tenth of the tank.
    let (lo, hi) = run.solver().domain();
    let dx = run.solver().particle_spacing();
    let x_gauge = lo[0] + 0.1 * (hi[0] - lo[0]);
    let probe = SVector::<f64, D>::from_fn(|d, _| match d {
        0 => x_gauge,
        d if d == D - 1 => 2.0 * dx,
        _ => 0.5 * (lo[d] + hi[d]),
    });
    let start = Instant::now();
    if args.frames > 0 {
        run.write_frame(&args.out, "dam_break_mpi")?;
    }
    for target in targets(t_end, args.frames) {
        while run.time() < target * (1.0 - 1e-12) {
            if args.fail_at_step == Some(run.steps()) {
                run.set_velocity(poison, SVector::<f64, D>::from_element(f64::NAN));
            }
            if let Err(e) = run.step_towards(target) {
                // Every rank stopped at this step: each says so, then all
                // wait for each other, so that none exits (and has mpirun
                // abort the rest) before every message is out.
                // The message also goes to a file per rank: mpirun may drop
                // the output of the ranks it aborts.
                eprintln!("dam_break_mpi (rank {rank}): {e}");
                std::fs::write(
                    args.out.join(format!("stopped_{rank}.txt")),
                    format!("{e}\n"),
                )?;
                run.comm().gather_u64(0);
                std::process::exit(1);
            }
            if run.steps() % args.gauge_every.max(1) != 0 {
                continue;
            }
            let g = run.phase_gauges()[0];
            let (level, pressure) = (run.level_at(x_gauge), run.pressure_at(&probe));
            let own = run.comm().gather_u64(run.own_len() as u64);
            if let Some(f) = gauges.as_mut() {
                let (lo, hi) = (
                    own.iter().min().unwrap_or(&0),
                    own.iter().max().unwrap_or(&0),
                );
                writeln!(
                    f,
                    "{:.6e},{:.6e},{level:.6e},{pressure:.6e},{:.9e},{:.6e},{lo},{hi}",
                    run.time(),
                    g.front_x,
                    g.mass,
                    g.kinetic_energy
                )?;
            }
        }
        if args.frames > 0 {
            run.write_frame(&args.out, "dam_break_mpi")?;
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let stats = run.stats();
    let steps = run.steps();
    let bytes = run.comm().gather_u64(stats.bytes_sent);
    let waits = run.comm().gather_f64(stats.wait);
    let state = run.global_state();
    if rank == 0 {
        let mean_bytes = bytes.iter().sum::<u64>() as f64 / size as f64 / steps.max(1) as f64;
        let wait = waits.iter().sum::<f64>() / size as f64;
        println!(
            "{total} particles, {steps} steps, t = {:.4} s, wall {wall:.2} s, {:.0} ns/particle/step, {size} ranks x {} threads, {mean_bytes:.0} B sent per rank per step, {:.1} % of the wall waiting in collectives, {} re-cuts",
            run.time(),
            wall * 1e9 / (total as f64 * steps.max(1) as f64),
            args.threads,
            100.0 * wait / wall,
            stats.rebalances
        );
        println!("outputs in {}", args.out.display());
    }
    if args.check && rank == 0 {
        let mut cfg = config;
        cfg.cell_order = CellOrder::Id;
        cfg.reorder_interval = 1;
        let mut s = Solver::new(scene()?, WendlandC2::<D>::new(h)?, cfg)?;
        for target in targets(t_end, args.frames) {
            s.run_until(target, |_| {})?;
        }
        let mut want = s.particles().clone();
        let mut order: Vec<u32> = (0..want.len() as u32).collect();
        order.sort_unstable_by_key(|&i| want.id[i as usize]);
        want.permute(&order);
        match first_difference(&state.particles, &want) {
            None if s.steps() == steps => println!(
                "check: {size} ranks = one process, bit for bit ({total} particles, {steps} steps)"
            ),
            None => return Err(format!("check: {steps} steps against {}", s.steps()).into()),
            Some(id) => return Err(format!("check: particle id {id} differs").into()),
        }
    }
    Ok(())
}

/// The times the run lands on: every frame's, then the end.
fn targets(t_end: f64, frames: usize) -> Vec<f64> {
    let mut out = Vec::new();
    if frames > 0 {
        let dt = t_end / frames as f64;
        let mut t = 0.0;
        for _ in 1..frames {
            t += dt;
            out.push(t);
        }
    }
    out.push(t_end);
    out
}

fn first_fluid_id<const D: usize>(p: &Particles<D>) -> u32 {
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.id[i])
        .max()
        .unwrap_or(0)
}

fn first_difference<const D: usize>(a: &Particles<D>, b: &Particles<D>) -> Option<u32> {
    if a.len() != b.len() {
        return Some(u32::MAX);
    }
    (0..a.len())
        .find(|&i| {
            a.id[i] != b.id[i]
                || a.density[i].to_bits() != b.density[i].to_bits()
                || (0..D).any(|d| {
                    a.position[i][d].to_bits() != b.position[i][d].to_bits()
                        || a.velocity[i][d].to_bits() != b.velocity[i][d].to_bits()
                })
        })
        .map(|i| a.id[i])
}
