//! Size, memory and output guards: a scene too large for its limit is
//! refused from its counts before its particles exist, with the estimate
//! and a spacing that fits; an output folder that cannot be written is an
//! error before the first step; a frame that cannot be written stops the
//! run with the solver's state intact.

use sph::core::memory::SizeLimit;
use sph::core::{
    Material, MemoryLimit, SceneBuilder, SceneError, Solver, SolverConfig, SolverError,
};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::runner::Runner;

fn water<const D: usize>(b: &mut SceneBuilder<D, Tait, Newtonian>) -> usize {
    b.add_material(Material::new(
        "water",
        Tait::new(1000.0, 20.0).unwrap(),
        Newtonian::new(1e-3).unwrap(),
    ))
    .unwrap()
}

fn too_large(e: SceneError) -> (String, sph::core::MemoryEstimate, SizeLimit, f64) {
    match e {
        SceneError::TooLarge {
            item,
            estimate,
            limit,
            fitting_spacing,
        } => (item, *estimate, limit, fitting_spacing),
        other => panic!("expected TooLarge, got {other}"),
    }
}

#[test]
fn martin_moyce_at_a_micrometre_is_refused_from_its_counts_with_the_estimate() {
    // The dam_break example's geometry at Δx = 1e-6 m: 6.5e9 particles in
    // the column alone, past the 32-bit index and any machine's memory.
    let (a, dx) = (0.05715, 1e-6);
    let m = 4.0 * dx;
    let mut b =
        SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [6.0 * a + m, 4.0 * a + m]).unwrap();
    let w = water(&mut b);
    let err = b
        .fill_box("water column", w, [0.0, 0.0], [a, 2.0 * a])
        .unwrap_err();
    let text = err.to_string();
    let (item, estimate, _, fit) = too_large(err);
    assert_eq!(item, "water column");
    let expected = (a / dx).round() * (2.0 * a / dx).round();
    assert_eq!(estimate.particles, expected);
    assert!(estimate.bytes > 1e12, "{}", estimate.bytes);
    for word in ["particles", "TB", "spacing", "water column"] {
        assert!(text.contains(word), "{word:?} missing from {text}");
    }
    // The suggested spacing is coarser by the root of the overshoot, and
    // nothing was added.
    assert!(fit > 1e-5 && fit < 1e-3, "{fit}");
    assert_eq!(b.memory_estimate().particles, 0.0);
}

#[test]
fn a_metre_cube_at_a_tenth_of_a_millimetre_is_refused_whatever_the_memory_limit() {
    let dx = 1e-4;
    for limit in [MemoryLimit::Available, MemoryLimit::Unlimited] {
        let mut b = SceneBuilder::<3, Tait, Newtonian>::new(dx, [0.0; 3], [1.0; 3]).unwrap();
        b.memory_limit(limit);
        let w = water(&mut b);
        let (_, estimate, passed, fit) =
            too_large(b.fill_box("cube", w, [0.0; 3], [1.0; 3]).unwrap_err());
        assert_eq!(estimate.particles, 1e12);
        match limit {
            // 1e12 particles pass the 32-bit index even with no memory limit.
            MemoryLimit::Unlimited => {
                assert_eq!(passed, SizeLimit::Index { what: "particles" });
                // (1e12 / 2^32)^(1/3) = 6.15: the spacing that indexes.
                assert!((fit / dx / 6.15 - 1.01).abs() < 0.01, "{fit}");
            }
            _ => assert!(matches!(passed, SizeLimit::Memory(_))),
        }
    }
}

#[test]
fn absurd_spacings_are_refused_with_a_finite_suggestion() {
    for dx in [5e-324, 1e-300, 1e-30] {
        let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [0.0; 2], [1.0; 2]).unwrap();
        let w = water(&mut b);
        let (_, _, _, fit) = too_large(b.fill_box("box", w, [0.0; 2], [0.5; 2]).unwrap_err());
        // The geometry, not the overflowing counts, gives the suggestion.
        assert!(fit.is_finite() && fit > 1e-7 && fit < 1e-2, "{dx}: {fit}");
    }
}

/// A 2-D box of 0.5 m × 0.5 m at Δx = 1 mm: 250 000 particles, about
/// 125 MB once a solver holds them.
fn quarter_million(limit: MemoryLimit) -> Result<SceneBuilder<2, Tait, Newtonian>, SceneError> {
    let dx = 1e-3;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.01; 2], [0.51, 0.6])?;
    b.memory_limit(limit);
    let w = water(&mut b);
    b.fill_box("block", w, [0.0; 2], [0.5; 2])?;
    Ok(b)
}

#[test]
fn a_scene_above_a_100_mb_limit_is_refused_and_builds_with_the_limit_raised() {
    let err = quarter_million(MemoryLimit::Bytes(100_000_000)).unwrap_err();
    let text = err.to_string();
    let (_, estimate, passed, fit) = too_large(err);
    assert!(
        estimate.bytes > 1e8 && estimate.bytes < 2e8,
        "{}",
        estimate.bytes
    );
    assert!(matches!(passed, SizeLimit::Memory(l) if l.bytes == 100_000_000));
    assert!(text.contains("100.0 MB"), "{text}");
    // At the suggested spacing the same block fits under 100 MB.
    let scale = (1e-3 / fit).powi(2);
    assert!(estimate.bytes * scale <= 1e8);
    let b = quarter_million(MemoryLimit::Bytes(300_000_000)).unwrap();
    assert_eq!(b.memory_estimate().particles, 250_000.0);
    let scene = b.build().unwrap();
    // The solver re-checks with its own kernel and configuration.
    let config = |limit| SolverConfig {
        memory_limit: limit,
        threads: Some(1),
        ..SolverConfig::default()
    };
    let kernel = WendlandC2::<2>::new(1.5e-3).unwrap();
    match Solver::new(
        scene.clone(),
        kernel,
        config(MemoryLimit::Bytes(50_000_000)),
    ) {
        Err(SolverError::TooLarge { estimate, .. }) => {
            assert_eq!(estimate.particles, 250_000.0);
        }
        Err(e) => panic!("expected TooLarge, got {e}"),
        Ok(_) => panic!("a 50 MB solver limit must refuse 250 000 particles"),
    }
    let s = Solver::new(scene, kernel, config(MemoryLimit::Bytes(300_000_000))).unwrap();
    // What it reports it holds is within the estimate it was checked by.
    assert!((s.bytes_per_particle() * 250_000) as f64 <= estimate.bytes * 1.5);
}

fn small_solver() -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    let dx = 0.01;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.05, -0.05], [0.45, 0.4]).unwrap();
    let w = water(&mut b);
    b.fill_box("column", w, [0.0, 0.0], [0.1, 0.2]).unwrap();
    b.add_tank("tank", w, [0.0, 0.0], [0.4, 0.3], 3).unwrap();
    let config = SolverConfig {
        threads: Some(1),
        ..SolverConfig::default()
    };
    Solver::new(
        b.build().unwrap(),
        WendlandC2::new(1.5 * dx).unwrap(),
        config,
    )
    .unwrap()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sph-guards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_file(&d);
    d
}

#[test]
fn an_output_folder_that_cannot_be_made_is_an_error_before_the_first_step() {
    // A file where the folder (or one of its parents) should be: refused
    // whoever runs the test (permissions do not stop root, a file does).
    let file = scratch("file-in-the-way");
    std::fs::write(&file, b"not a folder").unwrap();
    for out in [file.clone(), file.join("sub")] {
        let mut s = small_solver();
        let mut runner = Runner::new(out.clone(), "guard", ((0.0, 0.4), (0.0, 0.3)));
        runner.progress = false;
        let err = runner.run(&mut s, 0.01).unwrap_err().to_string();
        assert!(
            err.contains("output folder") && err.contains(&*out.to_string_lossy()),
            "{err}"
        );
        assert_eq!(s.steps(), 0, "no step before the output is known writable");
    }
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn a_frame_that_cannot_be_written_stops_the_run_and_keeps_its_state() {
    let out = scratch("frame-fails");
    let mut s = small_solver();
    let mut runner = Runner::new(out.clone(), "guard", ((0.0, 0.4), (0.0, 0.3)));
    runner.progress = false;
    runner.frames = 200;
    let t_end = 0.02;
    let vtk = out.join("vtk");
    // After the 5th step the frame folder is replaced by a file: the next
    // frame cannot be written.
    let err = runner
        .run_with(&mut s, t_end, &mut |s| {
            if s.steps() == 5 {
                std::fs::remove_dir_all(&vtk).unwrap();
                std::fs::write(&vtk, b"in the way").unwrap();
            }
        })
        .unwrap_err();
    let failed = err
        .downcast_ref::<sph::runner::OutputFailed>()
        .unwrap_or_else(|| panic!("expected OutputFailed, got {err}"));
    assert!(failed.step >= 5 && failed.time < t_end, "{failed}");
    // The solver stopped at that step with a finite state, which can still
    // be written elsewhere.
    assert_eq!(s.steps(), failed.step);
    let p = s.particles();
    assert!(p.position.iter().all(|x| x.iter().all(|v| v.is_finite())));
    assert!(p.density.iter().all(|r| r.is_finite()));
    let elsewhere = scratch("frame-fails-elsewhere");
    let mut v = sph::output::VtkOutput::new(&elsewhere, "last").unwrap();
    assert!(v.write(&s).unwrap().exists());
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&vtk);
    let _ = std::fs::remove_dir_all(&elsewhere);
}

/// An absurd thread count is refused by name before any thread starts: a
/// thread that cannot get its stack would abort the process (seen with
/// `--threads 100000`), which no caller could handle.
#[test]
fn absurd_thread_counts_are_refused_before_any_thread_starts() {
    let dx = 0.01;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.05, -0.05], [0.45, 0.4]).unwrap();
    let w = water(&mut b);
    b.fill_box("column", w, [0.0, 0.0], [0.1, 0.2]).unwrap();
    let scene = b.build().unwrap();
    let kernel = WendlandC2::new(1.5 * dx).unwrap();
    for t in [0, sph::core::MAX_THREADS + 1, 100_000] {
        let config = SolverConfig {
            threads: Some(t),
            ..SolverConfig::default()
        };
        match Solver::new(scene.clone(), kernel, config) {
            Err(SolverError::InvalidConfig { name, value, .. }) => {
                assert_eq!(name, "threads");
                assert_eq!(value, t as f64);
            }
            Err(e) => panic!("expected InvalidConfig for {t} threads, got {e}"),
            Ok(_) => panic!("{t} threads must be refused"),
        }
        let e = sph::threads::pinned_pool(t).unwrap_err().to_string();
        assert!(e.contains(&t.to_string()), "{e}");
    }
    let config = SolverConfig {
        threads: Some(2),
        ..SolverConfig::default()
    };
    assert!(Solver::new(scene, kernel, config).is_ok());
    assert_eq!(
        sph::threads::pinned_pool(2).unwrap().current_num_threads(),
        2
    );
}
