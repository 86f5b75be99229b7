//! Checkpoint and restart: a run interrupted at 40 % and resumed from its
//! checkpoint in a new solver ends in the same bits as the uninterrupted
//! run, for both integrators, with MLS and with mDBC walls; a damaged,
//! truncated, foreign or mismatched checkpoint is refused with its reason
//! and leaves the solver as it was.

use crate::common::{assert_same_state, A};
use sph::core::{BoundaryModel, CheckpointError, Integrator, Mls, Slip, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::MartinMoyce;
use std::ops::ControlFlow;

type Dam = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

fn solver(integrator: Integrator, mls: bool, boundary: BoundaryModel, threads: usize) -> Dam {
    let dx = A / 12.0;
    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    let config = SolverConfig {
        integrator,
        artificial_viscosity: 0.02,
        density_diffusion: (!mls).then_some(0.1),
        boundary,
        threads: Some(threads),
        ..SolverConfig::default()
    };
    let s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    if mls {
        s.with_density_filter(Box::new(Mls::new(30).unwrap()))
    } else {
        s
    }
}

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("sph-checkpoint-{}-{name}.ckpt", std::process::id()))
}

#[test]
fn a_run_resumed_from_its_checkpoint_ends_in_the_same_bits() {
    let t_end = 0.08;
    let mdbc = BoundaryModel::Mdbc { slip: Slip::NoSlip };
    let verlet = Integrator::Verlet { euler_interval: 40 };
    let cases = [
        ("Verlet", verlet, false, BoundaryModel::Dbc),
        (
            "Symplectic",
            Integrator::Symplectic,
            false,
            BoundaryModel::Dbc,
        ),
        (
            "Symplectic + MLS",
            Integrator::Symplectic,
            true,
            BoundaryModel::Dbc,
        ),
        ("Verlet + MLS + mDBC", verlet, true, mdbc),
    ];
    for (what, integrator, mls, boundary) in cases {
        let mut whole = solver(integrator, mls, boundary, 1);
        whole.run_until(t_end, |_| {}).unwrap();

        let path = scratch(&what.replace([' ', '+'], ""));
        let mut first = solver(integrator, mls, boundary, 1);
        let stopped = first
            .run_until_break(t_end, |s| {
                if s.time() >= 0.4 * t_end {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap();
        assert!(stopped.is_break(), "{what}: interrupted");
        // Past the reordering, the filter's interval and (Verlet) an Euler step.
        assert!(first.steps() > 60, "{what}: {} steps", first.steps());
        first.write_checkpoint(&path).unwrap();
        let interrupted_at = first.steps();
        let wall_then = first.wall_time();
        drop(first);

        // A new solver from the same scene, on another thread count.
        let mut resumed = solver(integrator, mls, boundary, 2);
        resumed.restore_checkpoint(&path).unwrap();
        assert_eq!(resumed.steps(), interrupted_at);
        resumed.run_until(t_end, |_| {}).unwrap();
        assert_eq!(resumed.steps(), whole.steps(), "{what}: steps");
        assert_same_state(&whole, &resumed, what);
        // The time shares are of the resumed steps only: their parts sum
        // to the wall time taken since the restore, not to the whole run's.
        let since = resumed.wall_time() - wall_then;
        let parts = resumed.profile().total();
        assert!(
            wall_then > 0.0 && (parts - since).abs() <= 1e-9 * since.max(1.0),
            "{what}: profile parts {parts} s against {since} s since the restore"
        );
        assert_eq!(
            resumed.filter_stats(),
            whole.filter_stats(),
            "{what}: filter counters"
        );
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn a_damaged_truncated_foreign_or_mismatched_checkpoint_is_refused_with_its_reason() {
    let mut s = solver(Integrator::Symplectic, false, BoundaryModel::Dbc, 1);
    s.run_until(0.01, |_| {}).unwrap();
    let good = s.checkpoint_bytes();
    let fresh = || solver(Integrator::Symplectic, false, BoundaryModel::Dbc, 1);

    let mut target = fresh();
    let before = target.checkpoint_bytes();
    let mut flipped = good.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x10;
    let mut version = good.clone();
    version[8] = 9;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("damaged", flipped),
        ("truncated", good[..good.len() - 100].to_vec()),
        ("empty", Vec::new()),
        ("foreign", b"# vtk DataFile Version 3.0\n".to_vec()),
        ("version", version),
    ];
    for (what, bytes) in cases {
        let err = target.restore_from_bytes(&bytes).unwrap_err();
        let ok = match what {
            "damaged" => matches!(err, CheckpointError::Damaged),
            "truncated" => matches!(err, CheckpointError::Truncated { .. }),
            "empty" | "foreign" => matches!(err, CheckpointError::NotACheckpoint),
            _ => matches!(err, CheckpointError::Version { found: 9, .. }),
        };
        assert!(ok, "{what}: {err}");
        // Refused without touching the solver.
        assert_eq!(target.checkpoint_bytes(), before, "{what}");
    }

    // Another set-up: other numerics (CFL), another scene (spacing).
    let dx = A / 12.0;
    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    let config = SolverConfig {
        cfl: 0.1,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        threads: Some(1),
        ..SolverConfig::default()
    };
    let mut other = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let err = other.restore_from_bytes(&good).unwrap_err();
    assert!(
        matches!(
            err,
            CheckpointError::Mismatch {
                what: "set-up fingerprint",
                ..
            }
        ),
        "{err}"
    );
    let dx = A / 10.0;
    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    let mut coarser = Solver::new(
        scene,
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        SolverConfig::default(),
    )
    .unwrap();
    let err = coarser.restore_from_bytes(&good).unwrap_err();
    assert!(
        matches!(
            err,
            CheckpointError::Mismatch {
                what: "particle count",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("particle count"), "{err}");
}

#[test]
fn a_checkpoint_is_written_atomically_and_read_back() {
    let mut s = solver(Integrator::Symplectic, false, BoundaryModel::Dbc, 1);
    s.run_until(0.005, |_| {}).unwrap();
    let path = scratch("atomic");
    s.write_checkpoint(&path).unwrap();
    // Only the checkpoint is left in the folder: the temporary file was renamed.
    let dir = path.parent().unwrap();
    let stem = path.file_name().unwrap().to_string_lossy().to_string();
    let leftovers = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            n.starts_with(&stem) && n != stem
        })
        .count();
    assert_eq!(leftovers, 0);
    assert_eq!(std::fs::read(&path).unwrap(), s.checkpoint_bytes());
    // Into a folder that does not exist: an I/O error naming the file.
    let err = s
        .write_checkpoint(&dir.join("no-such-folder-sph").join("c.ckpt"))
        .unwrap_err();
    assert!(err.to_string().contains("no-such-folder-sph"), "{err}");
    std::fs::remove_file(&path).unwrap();
}
