//! `sph::threads::init_global_pool` (a test binary of its own: it sets up
//! the process's global pool once).

#[path = "support/common.rs"]
mod common;

use common::{assert_same_state, dam_break, A};
use sph::core::Integrator;

/// The global pool takes the calling thread as worker 0 and the requested
/// size; a second set-up is refused with a message; and a solver stepped on
/// it (no pool of its own) gives the same bits as one on its own
/// one-thread pool, for both integrators.
#[test]
fn global_pool_runs_the_caller_as_worker_zero_and_keeps_results_bitwise() {
    let setup = sph::threads::init_global_pool(Some(2)).expect("first set-up");
    assert_eq!(setup.threads, 2);
    assert_eq!(rayon::current_num_threads(), 2);
    assert_eq!(rayon::current_thread_index(), Some(0), "caller is worker 0");
    let again = sph::threads::init_global_pool(Some(2)).expect_err("second set-up");
    assert!(again.to_string().contains("2 threads"), "{again}");

    for integrator in [
        Integrator::Symplectic,
        Integrator::Verlet { euler_interval: 40 },
    ] {
        let solver = |threads| dam_break(A / 12.0, threads, integrator);
        let (mut global, mut own) = (solver(None), solver(Some(1)));
        assert_eq!(global.threads(), 2);
        for _ in 0..100 {
            global.step().unwrap();
            own.step().unwrap();
        }
        assert_same_state(&global, &own, &format!("{integrator:?}"));
    }
}
