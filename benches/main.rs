//! Criterion benchmarks: one full time step of the Martin & Moyce dam break
//! (Symplectic and Verlet) and the neighbour-grid rebuild at 10k–160k
//! particles. `cargo run --release --example bench_table` gives the table
//! of step cost against size and feature (docs/benchmarks.md). Throughput is reported in particles, so
//! criterion's "elem/s" inverts to ns per particle per step.
//!
//! `cargo bench --bench benches`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sph::core::{Integrator, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::MartinMoyce;

fn dam_break(dx: f64, integrator: Integrator) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    let scene = MartinMoyce {
        dx,
        a: MartinMoyce::A,
    }
    .build::<Newtonian>()
    .unwrap();
    let config = SolverConfig {
        integrator,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap();
    // Get the flow going so the step is representative.
    for _ in 0..200 {
        s.step().unwrap();
    }
    s
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("dam_break_step");
    g.sample_size(20);
    for (name, integ) in [
        ("symplectic", Integrator::Symplectic),
        ("verlet", Integrator::Verlet { euler_interval: 40 }),
    ] {
        let mut s = dam_break(0.05715 / 40.0, integ);
        g.throughput(Throughput::Elements(s.particles().len() as u64));
        g.bench_function(name, |b| b.iter(|| s.step().unwrap()));
    }
    g.finish();
}

/// Counting-sort rebuild of the neighbour grid for lattices of 10k, 40k
/// and 160k particles (the cost per particle must stay flat).
fn grid_build(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid_build");
    g.sample_size(20);
    for n in [10_000usize, 40_000, 160_000] {
        let side = (n as f64).sqrt().ceil() as usize;
        let dx = 1.0 / side as f64;
        let pos: Vec<nalgebra::Vector2<f64>> = (0..side * side)
            .map(|k| {
                nalgebra::Vector2::new(
                    ((k % side) as f64 + 0.5) * dx,
                    ((k / side) as f64 + 0.5) * dx,
                )
            })
            .collect();
        let mut grid = sph::core::NeighbourGrid::new(
            nalgebra::Vector2::zeros(),
            nalgebra::Vector2::new(1.0, 1.0),
            2.0 * 1.414 * dx,
            false,
        );
        g.throughput(Throughput::Elements(pos.len() as u64));
        g.bench_function(format!("{n}"), |b| b.iter(|| grid.build(&pos).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, step, grid_build);
criterion_main!(benches);
