//! Errors of a distributed run.

use sph_core::SolverError;

/// Why a distributed run stopped or could not start.
#[derive(Debug, thiserror::Error)]
pub enum DistributedError {
    /// A setting the driver cannot distribute.
    #[error("distributed run: {name} must be {requirement}, got {value}")]
    Unsupported {
        /// The setting.
        name: &'static str,
        /// What the driver needs.
        requirement: &'static str,
        /// What it got.
        value: String,
    },
    /// This rank's solver refused its part (construction or particles).
    #[error("rank {rank}: {source}")]
    Solver {
        /// The rank.
        rank: usize,
        /// The solver's error.
        source: SolverError,
    },
    /// A step failed on one or more ranks; every rank stopped.
    #[error("step {step}, t = {time:.6e} s: stopped on every rank by rank {rank}: {message}")]
    Stopped {
        /// The step that failed (the last good state is the one before it).
        step: u64,
        /// The time at its start (s).
        time: f64,
        /// The first rank that failed.
        rank: usize,
        /// That rank's error.
        message: String,
    },
    /// A particle was lost or held twice across the ranks (or a removed
    /// one is still held).
    #[error(
        "step {step}: particle id {id} is held by {holders} ranks as its own (expected {expected})"
    )]
    Ownership {
        /// The step after which the check ran.
        step: u64,
        /// The particle's id.
        id: u32,
        /// How many ranks hold it.
        holders: usize,
        /// How many should: 1, or 0 once it is removed.
        expected: usize,
    },
    /// A file could not be written.
    #[error("rank {rank}: {source}")]
    Io {
        /// The rank.
        rank: usize,
        /// The output error.
        source: sph_io::IoError,
    },
}
