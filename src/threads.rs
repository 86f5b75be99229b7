//! Thread set-up for a simulation program: rayon's global pool with the
//! calling thread as worker 0 and, when there are enough cores, each
//! worker pinned to a core of its own. The shipped examples call
//! [`init_global_pool`] first and leave [`SolverConfig::threads`] unset,
//! so that their solvers step on this pool.
//!
//! Why: a solver stepped from a thread outside its pool hands each step
//! over to a worker and sleeps until it is done, and the worker wakes it
//! again (a futex round trip per step, and a third thread on the cores).
//! With the caller in the pool the step runs in place. Pinning keeps the
//! operating system from moving two busy threads onto one core for a
//! while: with the caller in the pool but no pinning, 2 of 9 runs of
//! `dam_break_bed` took 8–11 % longer than the others.
//!
//! Measured on 2 cores, alternating with the same build whose caller stays
//! outside the pool (rayon's default global pool, or the solver's own with
//! `--threads`): `dam_break_bed` 1 s in 19.40–19.55 s against
//! 19.50–19.67 s (4 runs each); the DualSPHysics preset on one thread
//! 212–213 against 223–226 ns per particle and step (its first 0.02 s;
//! unchanged on two).
//!
//! Results do not depend on it: every pass of the solver gives the same
//! bits on any number of threads and whichever thread runs which part.
//!
//! [`SolverConfig::threads`]: crate::core::SolverConfig::threads

use std::fmt;

/// Why the global pool could not be set up.
#[derive(Debug)]
pub struct ThreadSetupError {
    threads: usize,
    reason: String,
}

impl fmt::Display for ThreadSetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot set up a thread pool of {} threads: {}",
            self.threads, self.reason
        )
    }
}

impl std::error::Error for ThreadSetupError {}

/// How the pool was set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PoolSetup {
    /// Worker threads, the caller included.
    pub threads: usize,
    /// Whether each worker is pinned to a core of its own.
    pub pinned: bool,
}

/// Builds rayon's global pool with `threads` workers (default: the
/// parallelism the standard library reports for this process, which
/// honours its CPU quota and affinity), the calling thread being worker 0. Each worker
/// is pinned to its own core when there are at least as many cores as
/// workers; with more workers than cores none is pinned.
///
/// Call it once, before anything uses rayon; a second call, or one after
/// the global pool started, is an error (the pool keeps its first set-up).
pub fn init_global_pool(threads: Option<usize>) -> Result<PoolSetup, ThreadSetupError> {
    let n = threads.unwrap_or_else(default_threads);
    let (builder, cores, pinned) = pinned_builder(n)?;
    builder
        .use_current_thread()
        .build_global()
        .map_err(|e| ThreadSetupError {
            threads: n,
            reason: e.to_string(),
        })?;
    // The caller is worker 0; rayon runs no start handler for it. Pinned
    // last, so that the workers above were not started inside its mask.
    if pinned {
        core_affinity::set_for_current(cores[0]);
    }
    Ok(PoolSetup { threads: n, pinned })
}

/// The default thread count: the parallelism the standard library reports
/// for this process, which honours a CPU quota (cgroups) as well as the
/// affinity mask, which the list of cores alone does not.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// A builder of `threads` workers (count checked) whose worker `i` is
/// pinned to core `i` when there are at least as many cores as workers;
/// the cores and whether they are pinned.
fn pinned_builder(
    threads: usize,
) -> Result<(rayon::ThreadPoolBuilder, Vec<core_affinity::CoreId>, bool), ThreadSetupError> {
    check_count(threads)?;
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let pinned = cores.len() >= threads;
    let worker_cores = cores.clone();
    let builder = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .start_handler(move |i| {
            if pinned {
                core_affinity::set_for_current(worker_cores[i]);
            }
        });
    Ok((builder, cores, pinned))
}

/// A pool of its own with `threads` workers, each pinned to a core of its
/// own when there are at least as many cores as workers (as
/// [`init_global_pool`] pins its workers); the calling thread is not one of
/// them. [`compare`](crate::scene_file::compare) steps each of its two runs
/// inside one, so that the two may use different thread counts.
///
/// # Errors
///
/// Zero threads, more than [`MAX_THREADS`](crate::core::MAX_THREADS), or
/// a pool the system cannot start.
pub fn pinned_pool(threads: usize) -> Result<rayon::ThreadPool, ThreadSetupError> {
    let (builder, ..) = pinned_builder(threads)?;
    builder.build().map_err(|e| ThreadSetupError {
        threads,
        reason: e.to_string(),
    })
}

/// A thread count of at least one and at most
/// [`MAX_THREADS`](crate::core::MAX_THREADS): a thread that cannot get its
/// stack aborts the process, so an absurd count is refused before any
/// thread starts.
fn check_count(threads: usize) -> Result<(), ThreadSetupError> {
    let reason = if threads == 0 {
        "at least one thread is needed".to_string()
    } else if threads > crate::core::MAX_THREADS {
        format!("at most {} threads are allowed", crate::core::MAX_THREADS)
    } else {
        return Ok(());
    };
    Err(ThreadSetupError { threads, reason })
}
