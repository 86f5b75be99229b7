//! Memory: a running solver holds a fixed amount of heap. After a warm-up,
//! many further steps leave the live heap exactly where it was (no growth
//! per step), and the bytes per particle the solver reports account for
//! what it holds. Its own binary: the counting allocator sees this test only.
//! (The allocator is the one `unsafe` of the workspace, which denies it
//! everywhere else.)
#![allow(unsafe_code)]

use sph::core::{Integrator, Solver, SolverConfig};
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::{CostCase, MartinMoyce};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: `ptr` came from `alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn live() -> isize {
    LIVE.load(Ordering::Relaxed)
}

fn live_heap_does_not_grow_with_steps_and_matches_the_reported_bytes_per_particle() {
    for integrator in [
        Integrator::Verlet { euler_interval: 40 },
        Integrator::Symplectic,
    ] {
        let before = live();
        let scene = MartinMoyce {
            dx: MartinMoyce::A / 12.0,
            a: MartinMoyce::A,
        }
        .build::<Newtonian>()
        .unwrap();
        let config = SolverConfig {
            integrator,
            threads: Some(2),
            density_diffusion: Some(0.1),
            ..SolverConfig::default()
        };
        let dx = MartinMoyce::A / 12.0;
        let mut s = Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap();
        for _ in 0..50 {
            s.step().unwrap();
        }
        let warm = live();
        for _ in 0..300 {
            s.step().unwrap();
        }
        let after = live();
        // The thread pool's work queues may hold a buffer of a different
        // size at either instant (a few KiB, it may also shrink); anything
        // per step would be 300 times larger.
        assert!(
            after - warm <= SLACK,
            "{integrator:?}: live heap grew by {} B over 300 steps",
            after - warm
        );
        // What the solver reports is what it holds, within the grid's
        // per-cell arrays, the thread pool and allocator slack.
        let held = (warm - before) as f64 / s.particles().len() as f64;
        let reported = s.bytes_per_particle() as f64;
        assert!(
            held >= reported && held < 3.0 * reported + 2000.0,
            "{integrator:?}: holds {held:.0} B/particle, reports {reported:.0}"
        );
    }
}

/// One test per binary: the live-heap counter is global.
#[test]
fn memory() {
    live_heap_does_not_grow_with_steps_and_matches_the_reported_bytes_per_particle();
    cost_case_steps_without_heap_growth();
    a_refused_scene_allocates_nothing_of_its_particles();
}

/// The dam_break example at Δx = 1e-6 m and a 1 m cube at Δx = 1e-4 m are
/// refused from their counts: the live heap moves by less than a
/// kilobyte-scale message, not by the terabytes the particles would take.
fn a_refused_scene_allocates_nothing_of_its_particles() {
    use sph::core::{Material, SceneBuilder};
    use sph::eos::Tait;
    let water = || {
        Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        )
    };
    let before = live();
    let (a, dx) = (0.05715, 1e-6);
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-dx; 2], [6.0 * a + dx, 4.0 * a + dx])
        .unwrap();
    let w = b.add_material(water()).unwrap();
    assert!(b.fill_box("column", w, [0.0, 0.0], [a, 2.0 * a]).is_err());
    let mut c = SceneBuilder::<3, Tait, Newtonian>::new(1e-4, [0.0; 3], [1.0; 3]).unwrap();
    let w = c.add_material(water()).unwrap();
    assert!(c.fill_box("cube", w, [0.0; 3], [1.0; 3]).is_err());
    let grew = live() - before;
    assert!(grew < 64 * 1024, "a refused scene allocated {grew} B");
}

fn cost_case_steps_without_heap_growth() {
    let mut s = CostCase {
        two_phases: true,
        bingham: true,
        ..CostCase::newtonian(2000)
    }
    .solver::<sph::rheology::Bingham>()
    .unwrap();
    for _ in 0..20 {
        s.step().unwrap();
    }
    let warm = live();
    for _ in 0..100 {
        s.step().unwrap();
        s.evaluate_rates().unwrap();
    }
    let grown = live() - warm;
    assert!(grown <= SLACK, "live heap grew by {grown} B over 100 steps");
}

/// Live-heap difference tolerated between two idle instants (bytes).
const SLACK: isize = 16 * 1024;
