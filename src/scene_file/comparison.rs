//! `sph compare`: two variants of one scene run in the same process,
//! alternately block by block, each in a pool of its own, and their wall
//! times compared. Uses `case` and `dispatch`.

use super::case::Case;
use super::dispatch::{dispatch, NewKernel};
use super::{SceneFile, SceneFileError};
use crate::core::Solver;
use crate::eos::Tait;
use crate::scenes::SceneRheology;
use rayon::ThreadPool;
use std::path::Path;

/// What [`compare`] measured: the two runs' summaries, their wall times in
/// [`Solver::step`] (s) and the ratio `B/A` of each block's wall time.
#[derive(Debug, Clone)]
pub struct CompareReport {
    /// The summary lines of run A and run B.
    pub summaries: [String; 2],
    /// Wall seconds of A and B over the whole run.
    pub walls: [f64; 2],
    /// Wall-time ratio B/A of each block, in time order.
    pub block_ratios: Vec<f64>,
    /// Worker threads of A and B (`run.threads` of each file; B's defaults
    /// to A's, A's to the cores available).
    pub threads: [usize; 2],
    /// Steps A and B took in the comparison.
    pub steps: [u64; 2],
    /// Particles of A and B.
    pub particles: [usize; 2],
    /// Simulated time (s) at which each began: 0 for A, and for B the time
    /// of the checkpoint it continued from (0 without one).
    pub starts: [f64; 2],
}

impl CompareReport {
    /// B's whole-run wall time over A's.
    pub fn ratio(&self) -> f64 {
        self.walls[1] / self.walls[0]
    }

    /// B's wall time per particle and step over A's: with B continued from
    /// a checkpoint late in the run and A from the start, the late phase's
    /// cost over the early one's, both measured in the same minutes.
    pub fn cost_ratio(&self) -> f64 {
        let per = |i: usize| self.walls[i] / (self.steps[i] as f64 * self.particles[i] as f64);
        per(1) / per(0)
    }

    /// The lower quartile, median and upper quartile of the block ratios.
    pub fn quartiles(&self) -> [f64; 3] {
        let mut r = self.block_ratios.clone();
        r.sort_by(f64::total_cmp);
        let at = |q: f64| r[((r.len() - 1) as f64 * q).round() as usize];
        if r.is_empty() {
            [f64::NAN; 3]
        } else {
            [at(0.25), at(0.5), at(0.75)]
        }
    }

    /// The parallel efficiency of the run with more threads, when A and B
    /// differ only in their thread counts `n_A > n_B` (or the reverse):
    /// `E = (n_small wall_small)/(n_big wall_big)`, 1 for a perfect
    /// speed-up. `None` when both use the same number.
    pub fn efficiency(&self) -> Option<f64> {
        self.efficiency_of(self.ratio())
    }

    /// [`efficiency`](Self::efficiency) block by block, in time order
    /// (with `blocks = 10`, the efficiency of each tenth of the run).
    pub fn block_efficiencies(&self) -> Vec<f64> {
        self.block_ratios
            .iter()
            .filter_map(|&r| self.efficiency_of(r))
            .collect()
    }

    /// The efficiency that a wall ratio B/A stands for.
    fn efficiency_of(&self, ratio_b_over_a: f64) -> Option<f64> {
        let [na, nb] = self.threads.map(|n| n as f64);
        if na > nb {
            Some(ratio_b_over_a * nb / na)
        } else if nb > na {
            Some(na / (ratio_b_over_a * nb))
        } else {
            None
        }
    }
}

/// Runs two variants of one scene in the same process, A (`a`) and B (`b`,
/// the same file with other values), alternately through `blocks` equal
/// slices of `run.t_end`, the one that goes first swapping each block, and
/// times each in its steps. A host whose speed drifts (other work, clock
/// changes) slows both alike, so their ratio is steadier than that of two
/// runs one after the other. The two must share the dimension, the
/// kernel and the rheology type (the numerics and parameters may differ).
/// No outputs are written.
///
/// Each run steps inside a pool of its own
/// ([`pinned_pool`](crate::threads::pinned_pool)) of `run.threads` workers
/// (B's defaulting to A's, A's to the cores available), so that B may be
/// A on fewer threads: every run gives the same bits on any thread count,
/// so both take the same steps, and the ratio of their walls is the
/// parallel efficiency ([`CompareReport::efficiency`]), measured with the
/// host's drift shared between them.
pub fn compare(
    a: &SceneFile,
    b: &SceneFile,
    path: &Path,
    blocks: usize,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    compare_from(a, b, path, blocks, None)
}

/// As [`compare`], with B continued from the checkpoint `b_from` (written
/// by a run of B's scene, for instance `sph run … --stop-at T`) for the
/// same span of simulated time as A, which starts at 0: with B the same
/// scene as A, [`CompareReport::cost_ratio`] is then the cost per particle
/// and step of the run's late phase over its first, free of the host's
/// drift between two separate runs.
pub fn compare_from(
    a: &SceneFile,
    b: &SceneFile,
    path: &Path,
    blocks: usize,
    b_from: Option<&Path>,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    let (case_a, case_b) = (Case::new(a, path)?, Case::new(b, path)?);
    let models = |f: &SceneFile| {
        let mut m: Vec<String> = f
            .material
            .iter()
            .map(|m| m.rheology.model.clone())
            .collect();
        m.sort();
        m.dedup();
        let kernel = f.solver.kernel.clone().unwrap_or_else(|| "wendland".into());
        (f.scene.dimension, kernel, m)
    };
    if models(a) != models(b) {
        return Err(case_b
            .err("compare: B must keep A's dimension, kernel and rheology models".to_string())
            .into());
    }
    if blocks == 0 {
        return Err(case_a
            .err("compare: blocks must be at least 1, got 0".to_string())
            .into());
    }
    dispatch!(case_a, compare_typed(&case_a, &case_b, blocks, b_from))
}

fn compare_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    a: &Case,
    b: &Case,
    blocks: usize,
    b_from: Option<&Path>,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    let t_end = a.t_end()?;
    let ([na, nb], pools) = pools(a, b)?;
    // Built inside their pools too, so that their first evaluation runs
    // there.
    let mut runs = [
        pools[0].install(|| a.solver::<K, R, D>())?,
        pools[1].install(|| b.solver::<K, R, D>())?,
    ];
    if let Some(ckpt) = b_from {
        runs[1]
            .restore_checkpoint(ckpt)
            .map_err(|e| b.err(format!("--b-from {}: {e}", ckpt.display())))?;
    }
    let starts = [0.0, runs[1].time()];
    let (steps0, walls0) = (
        runs.each_ref().map(|r| r.steps()),
        runs.each_ref().map(|r| r.wall_time()),
    );
    let block_ratios = alternate(&mut runs, &pools, starts, t_end, blocks)?;
    // The summaries name the threads of the pool they are made in.
    let summaries = [0, 1].map(|i| {
        let run = &runs[i];
        pools[i].install(|| run.summary().to_string())
    });
    Ok(CompareReport {
        summaries,
        walls: [0, 1].map(|i| runs[i].wall_time() - walls0[i]),
        block_ratios,
        threads: [na, nb],
        steps: [0, 1].map(|i| runs[i].steps() - steps0[i]),
        particles: runs.each_ref().map(|r| r.particles().len()),
        starts,
    })
}

/// The worker threads of A and B (`run.threads` of each file; B's
/// defaulting to A's, A's to the cores available) and a pinned pool of
/// each.
fn pools(a: &Case, b: &Case) -> Result<([usize; 2], [ThreadPool; 2]), SceneFileError> {
    let na = a
        .file
        .run
        .threads
        .unwrap_or_else(crate::threads::default_threads);
    let nb = b.file.run.threads.unwrap_or(na);
    let pools = [
        crate::threads::pinned_pool(na).map_err(|e| a.err(format!("run.threads: {e}")))?,
        crate::threads::pinned_pool(nb).map_err(|e| b.err(format!("run.threads: {e}")))?,
    ];
    Ok(([na, nb], pools))
}

/// Runs the two `runs` (begun at `starts`, s) alternately through
/// `blocks` equal slices of `t_end`, each in its pool, the one that goes
/// first swapping each block; returns the wall-time ratio B/A of each
/// block.
fn alternate<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    runs: &mut [Solver<K, Tait, R, D>; 2],
    pools: &[ThreadPool; 2],
    starts: [f64; 2],
    t_end: f64,
    blocks: usize,
) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let mut block_ratios = Vec::with_capacity(blocks);
    for j in 1..=blocks {
        let mut took = [0.0; 2];
        let order = if j % 2 == 1 { [0, 1] } else { [1, 0] };
        for i in order {
            let t = starts[i] + t_end * j as f64 / blocks as f64;
            let run = &mut runs[i];
            let w0 = run.wall_time();
            pools[i].install(|| run.run_until(t, |_| {}))?;
            took[i] = run.wall_time() - w0;
        }
        block_ratios.push(took[1] / took[0]);
    }
    Ok(block_ratios)
}
