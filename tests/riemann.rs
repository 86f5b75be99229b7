//! The Riemann pressure term (`PressureTerm::Riemann`, Zhang, Hu & Adams
//! 2017): a tank at rest stays at rest with its hydrostatic pressure (the
//! term acts only where particles close on each other); a small dam break
//! hitting a wall rings less at the wall than with the standard term; bad
//! coefficients are refused by name and value, in the API and in scene
//! files. Both precisions.

use nalgebra::Vector2;
use sph::core::{
    BoundaryModel, Material, Precision, PressureTerm, SceneBuilder, Slip, Solver, SolverConfig,
    SolverError,
};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::HydrostaticTank;

fn config(pressure_term: PressureTerm, precision: Precision) -> SolverConfig {
    SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary: BoundaryModel::Mdbc { slip: Slip::NoSlip },
        pressure_term,
        precision,
        ..SolverConfig::default()
    }
}

/// The bottom row's mean pressure over the last fifth of 0.5 s against
/// ρ0 g (H − Δx/2), and the largest fluid speed, of a tank 0.1 m deep at
/// 20 particles over the depth.
fn tank(pressure_term: PressureTerm, precision: Precision) -> (f64, f64) {
    let (dx, depth, width) = (0.005, 0.1, 0.05);
    let scene = HydrostaticTank { dx, depth, width }
        .build::<Newtonian>()
        .unwrap();
    let mut s = Solver::new(
        scene,
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        config(pressure_term, precision),
    )
    .unwrap();
    let probe = Vector2::new(0.5 * width, 0.5 * dx);
    let (mut sum, mut n, mut vmax) = (0.0, 0, 0.0f64);
    s.run_until(0.5, |s| {
        let p = s.particles();
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                vmax = vmax.max(p.velocity[i].norm());
            }
        }
        if s.time() >= 0.4 {
            sum += s.pressure_at(&probe).unwrap();
            n += 1;
        }
    })
    .unwrap();
    let exact = 1000.0 * 9.81 * (depth - 0.5 * dx);
    (sum / n as f64 / exact - 1.0, vmax)
}

#[test]
fn the_riemann_term_keeps_a_tank_at_rest_and_its_hydrostatic_pressure() {
    for precision in [Precision::F64, Precision::F32] {
        let (e_std, v_std) = tank(PressureTerm::Standard, precision);
        let (e_rie, v_rie) = tank(PressureTerm::riemann(), precision);
        eprintln!(
            "{precision:?}: bottom error {e_std} / {e_rie}, largest speed {v_std} / {v_rie} m/s"
        );
        // The settling of the lattice (a few cm/s, an eighth of the
        // free-fall speed over one spacing, sqrt(2 g Δx) = 0.31 m/s) is
        // not made faster: the term only takes energy out.
        assert!(
            v_rie <= 1.05 * v_std,
            "{precision:?}: largest speed {v_rie} against {v_std} m/s"
        );
        // Hydrostatic within 1 % (the standard term's own error at this
        // size is about 0.5 %), and the same as the standard term's to
        // 0.2 %: at rest no pair closes, so the term is absent.
        assert!(e_rie.abs() < 0.01, "{precision:?}: bottom error {e_rie}");
        assert!(
            (e_rie - e_std).abs() < 2e-3,
            "{precision:?}: {e_rie} against {e_std}"
        );
    }
}

/// RMS of `p − p̄` over `[t0, t0 + span]`, `p̄` the centred moving average
/// over `window` of the series (trapezoidal).
fn ringing(series: &[(f64, f64)], t0: f64, span: f64, window: f64) -> f64 {
    let mean = |a: f64, b: f64| -> f64 {
        let (mut int, mut len) = (0.0, 0.0);
        for w in series.windows(2) {
            let (t0, t1) = (w[0].0.max(a), w[1].0.min(b));
            if t1 > t0 {
                int += 0.5 * (w[0].1 + w[1].1) * (t1 - t0);
                len += t1 - t0;
            }
        }
        int / len
    };
    let d: Vec<f64> = series
        .iter()
        .filter(|s| s.0 >= t0 && s.0 <= t0 + span)
        .map(|&(t, p)| p - mean(t - 0.5 * window, t + 0.5 * window))
        .collect();
    (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt()
}

/// A water column 0.05 m wide and 0.1 m high at Δx = 5 mm collapsing onto
/// the far wall 0.15 m away: the wall pressure 5 mm above the floor over
/// 0.4 s, in units of ρ g H.
fn small_impact(pressure_term: PressureTerm, precision: Precision) -> Vec<(f64, f64)> {
    let (dx, h) = (0.005, 0.1);
    let m = 4.0 * dx;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [0.15 + m, 0.2 + m]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0 * (9.81f64 * h).sqrt()).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", water, [0.0, 0.0], [0.05, h]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.15, 0.2], 3)
        .unwrap();
    let mut s = Solver::new(
        b.build().unwrap(),
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        config(pressure_term, precision),
    )
    .unwrap();
    let sensor = Vector2::new(0.15, dx);
    let mut series = Vec::new();
    s.run_until(0.4, |s| {
        series.push((
            s.time(),
            s.wall_pressure_at(&sensor).unwrap_or(0.0) / (1000.0 * 9.81 * h),
        ))
    })
    .unwrap();
    series
}

#[test]
fn the_riemann_term_damps_the_ringing_of_a_small_impact() {
    for precision in [Precision::F64, Precision::F32] {
        let arrival = |v: &[(f64, f64)]| v.iter().find(|s| s.1 >= 0.1).unwrap().0;
        // Ringing: the acoustic period of the column is about
        // 4 × 0.05 m/c0 = 20 ms; the moving average over 20 ms keeps the
        // flow's pressure and leaves the ringing, over 0.1 s from arrival.
        let measure = |term| {
            let v = small_impact(term, precision);
            let a = arrival(&v);
            (a, ringing(&v, a, 0.1, 0.02))
        };
        let (a_std, r_std) = measure(PressureTerm::Standard);
        let (a3, r3) = measure(PressureTerm::riemann());
        let (a100, r100) = measure(PressureTerm::Riemann { eta: 100.0 });
        eprintln!(
            "{precision:?}: arrival {a_std} / {a3} / {a100} s, ringing {r_std} / {r3} / {r100} ρgH"
        );
        // The flow is kept: the front reaches the wall at the same time
        // (within 2 % of the ~0.1 s travel).
        assert!((a_std - a3).abs() < 2e-3, "arrival {a_std} against {a3}");
        // The limited term damps a wave of velocity jump ΔU by η ΔU/c̄ of
        // the full acoustic damping: the strong first compression, little
        // of the ringing after it (0.78 of the standard term's, measured).
        assert!(
            r3 < 0.9 * r_std,
            "{precision:?}: ringing {r3} against {r_std} ρgH"
        );
        // More dissipation, less ringing: η = 100 reaches β = c̄ at
        // ΔU = 0.01 c̄, near the full Riemann damping.
        assert!(
            r100 < r3,
            "{precision:?}: ringing η = 100 {r100} against η = 3 {r3} ρgH"
        );
    }
}

#[test]
fn bad_riemann_coefficients_are_refused_by_name_and_value() {
    for eta in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let c = SolverConfig {
            pressure_term: PressureTerm::Riemann { eta },
            ..SolverConfig::default()
        };
        match c.validate() {
            Err(SolverError::InvalidConfig { name, value, .. }) => {
                assert_eq!(name, "pressure_term.eta");
                assert!(value == eta || (value.is_nan() && eta.is_nan()));
            }
            other => panic!("η = {eta} accepted: {other:?}"),
        }
    }
    assert!(SolverConfig {
        pressure_term: PressureTerm::riemann(),
        ..SolverConfig::default()
    }
    .validate()
    .is_ok());
}

#[path = "support/solver_section.rs"]
mod solver_section;

fn checked(solver: &str) -> Result<(), String> {
    solver_section::checked("riemann.toml", solver)
}

#[test]
fn scene_files_take_the_riemann_term_and_refuse_bad_values() {
    checked("pressure_term = \"riemann\"").unwrap();
    checked("pressure_term = \"riemann\"\nriemann_eta = 5").unwrap();
    checked("pressure_term = \"standard\"").unwrap();
    for (solver, words) in [
        (
            "pressure_term = \"riemann\"\nriemann_eta = -2",
            vec!["pressure_term.eta", "-2"],
        ),
        (
            "pressure_term = \"roe\"",
            vec!["solver.pressure_term", "\"roe\""],
        ),
        ("riemann_eta = 3", vec!["solver.riemann_eta", "riemann"]),
    ] {
        let e = checked(solver).expect_err(solver);
        for w in words {
            assert!(e.contains(w), "{solver}: {e}");
        }
    }
}
