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
//! the threaded solver alone (no driver), for the scaling table. The run
//! itself is [`sph::runner::distributed::MpiRun`].

use clap::Parser;
use sph::core::{BoundaryModel, SolverConfig};
use sph::rheology::Newtonian;
use sph::runner::distributed::MpiRun;
use sph::scenes::{DsphDamBreak3d, MartinMoyce};
use sph_mpi::{Comm, MpiComm};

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
    #[command(flatten)]
    run: MpiRun,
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
                args.run.run(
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
                args.run.run(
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
