//! Criterion benchmarks at about 10 k, 40 k and 160 k fluid particles
//! (`sph::scenes::CostCase`: the DualSPHysics preset's dam break and
//! numerics) for the Newtonian single-phase scene and the two-phase Bingham
//! scene: the neighbour-grid rebuild, one force evaluation (grid, pressure,
//! viscosity, pair sweep) and one full Verlet step. Throughput is in
//! particles, so criterion's "elem/s" inverts to ns per particle (per
//! step). `cargo run --release --example bench_table` gives the table of
//! cost against size and feature (docs/benchmarks.md).
//!
//! `cargo bench --bench benches`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph::core::{NeighbourGrid, Solver};
use sph::eos::Tait;
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::{Bingham, Newtonian};
use sph::scenes::{CostCase, SceneRheology};

const SIZES: [usize; 3] = [10_000, 40_000, 160_000];

/// The two scenes: Newtonian single phase, and water over Bingham mud.
fn cases(n: usize) -> [(&'static str, CostCase); 2] {
    let newtonian = CostCase::newtonian(n);
    let bingham = CostCase {
        two_phases: true,
        bingham: true,
        ..newtonian
    };
    [("newtonian", newtonian), ("two_phase_bingham", bingham)]
}

/// A solver with the flow going (100 steps), so the work is representative.
fn running<R: SceneRheology>(case: &CostCase) -> Solver<WendlandC2<2>, Tait, R, 2> {
    let mut s = case.solver::<R>().expect("cost case builds");
    for _ in 0..100 {
        s.step().expect("cost case runs");
    }
    s
}

fn bench_solver<R: SceneRheology>(c: &mut Criterion, name: &str, case: &CostCase) {
    let mut s = running::<R>(case);
    let n = s.particles().len() as u64;
    let size = case.fluid_particles;
    let mut g = c.benchmark_group(format!("{name}/grid_build"));
    g.sample_size(10).throughput(Throughput::Elements(n));
    let (lo, hi) = s.domain();
    let mut grid = NeighbourGrid::new(lo, hi, s.kernel().support_radius(), false);
    let pos = s.particles().position.clone();
    g.bench_function(BenchmarkId::from_parameter(size), |b| {
        b.iter(|| grid.build(&pos).unwrap())
    });
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/force_evaluation"));
    g.sample_size(10).throughput(Throughput::Elements(n));
    g.bench_function(BenchmarkId::from_parameter(size), |b| {
        b.iter(|| s.evaluate_rates().unwrap())
    });
    g.finish();
    let mut g = c.benchmark_group(format!("{name}/step"));
    g.sample_size(10).throughput(Throughput::Elements(n));
    g.bench_function(BenchmarkId::from_parameter(size), |b| {
        b.iter(|| s.step().unwrap())
    });
    g.finish();
}

fn scaling(c: &mut Criterion) {
    for n in SIZES {
        let [(nn, newtonian), (bn, bingham)] = cases(n);
        bench_solver::<Newtonian>(c, nn, &newtonian);
        bench_solver::<Bingham>(c, bn, &bingham);
    }
}

criterion_group!(benches, scaling);
criterion_main!(benches);
