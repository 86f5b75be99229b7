//! Bad set-ups end in the documented errors, never a panic or NaN output,
//! and the last good state stays available.

use sph::core::{Material, SceneBuilder, SceneError, Solver, SolverConfig, SolverError};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;

fn column(
    dx: f64,
    config: SolverConfig,
) -> Result<Solver<WendlandC2<2>, Tait, Newtonian, 2>, SolverError> {
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.05, -0.05], [0.65, 0.5]).unwrap();
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", w, [0.0, 0.0], [0.1, 0.2]).unwrap();
    b.add_tank("tank", w, [0.0, 0.0], [0.6, 0.4], 3).unwrap();
    Solver::new(
        b.build().unwrap(),
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        config,
    )
}

#[test]
fn fixed_time_step_far_above_the_limit_stops_with_an_error_and_keeps_the_last_good_state() {
    let dx = 0.01;
    // The acoustic limit is 0.2 h/c0 = 1.5e-4 s; take 10x the unscaled h/c0.
    let config = SolverConfig {
        fixed_dt: Some(10.0 * 1.5 * dx / 20.0),
        ..SolverConfig::default()
    };
    let mut s = column(dx, config).unwrap();
    let mut err = None;
    for _ in 0..2000 {
        let before = s.time();
        if let Err(e) = s.step() {
            assert_eq!(s.time(), before, "the failing step must not be committed");
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the run must fail");
    println!("forced blow-up: {e}");
    assert!(matches!(
        e,
        SolverError::NonFinite { .. }
            | SolverError::DensityOutOfRange { .. }
            | SolverError::LeftDomain { .. }
    ));
    // The kept state is finite everywhere and inside the density limits.
    let p = s.particles();
    for i in 0..p.len() {
        assert!(p.position[i].iter().all(|x| x.is_finite()));
        assert!(p.velocity[i].iter().all(|x| x.is_finite()));
        assert!(p.density[i] > 500.0 && p.density[i] < 2000.0);
    }
    assert!(e.to_string().contains("particle"));
}

#[test]
fn bad_parameters_are_rejected_with_their_name_and_value() {
    let e = SceneBuilder::<2, Tait, Newtonian>::new(-0.01, [0.0, 0.0], [1.0, 1.0]).unwrap_err();
    assert!(
        matches!(e, SceneError::InvalidParameter { name: "particle_spacing", value, .. } if value == -0.01)
    );
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(0.01, [0.0, 0.0], [1.0, 1.0]).unwrap();
    let e = b.fill_box("block", 3, [0.1, 0.1], [0.2, 0.2]).unwrap_err();
    assert!(matches!(e, SceneError::UnknownPhase { phase: 3, .. }));
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::inviscid(),
        ))
        .unwrap();
    b.fill_box("a", w, [0.1, 0.1], [0.3, 0.3]).unwrap();
    let e = b.fill_box("b", w, [0.2, 0.2], [0.4, 0.4]).unwrap_err();
    assert!(e.to_string().contains("b overlaps a"), "{e}");
    let e = b.fill_box("c", w, [0.9, 0.9], [1.2, 1.0]).unwrap_err();
    assert!(matches!(e, SceneError::OutsideDomain { .. }), "{e}");
    let e = b.fill_box("d", w, [0.5, 0.5], [0.5, 0.7]).unwrap_err();
    assert!(matches!(e, SceneError::EmptyBox { .. }));
    let e = column(
        0.01,
        SolverConfig {
            cfl: 0.0,
            ..SolverConfig::default()
        },
    )
    .err()
    .unwrap();
    assert!(matches!(e, SolverError::InvalidConfig { name: "cfl", .. }));
    let e = column(
        0.01,
        SolverConfig {
            fixed_dt: Some(f64::NAN),
            ..SolverConfig::default()
        },
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("fixed_dt"));
    let e = SceneBuilder::<2, Tait, Newtonian>::new(0.01, [0.0, 0.0], [1.0, 1.0])
        .unwrap()
        .build()
        .unwrap_err();
    assert_eq!(e, SceneError::NoFluid);
}
