//! The kernel-gradient-corrected pressure term (`GradientCorrection`,
//! Bonet & Lok 1999), tested by its consequences: on a lattice with full
//! supports the corrected pressure gradient of a linear pressure field is
//! exact to rounding where the uncorrected one reads the lattice's first
//! moment (0.26 % low), in both precisions and the same on any thread
//! count; a tank at rest gets a bottom pressure closer to the weight above
//! it; an isolated patch keeps its linear momentum to rounding (the
//! symmetrised pair term is antisymmetric); bad thresholds are refused by
//! name and value, in the API and in scene files.

use nalgebra::Vector2;
use sph::core::{
    BoundaryModel, GradientCorrection, Material, Precision, SceneBuilder, Slip, Solver,
    SolverConfig, SolverError,
};
use sph::eos::{Eos, Tait};
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::HydrostaticTank;

const DX: f64 = 0.01;
/// Columns (periodic along x) and rows of the lattice.
const NX: usize = 12;
const NY: usize = 24;
/// Pressure gradient along y, Pa/m, and the pressure at y = 0, Pa.
const GRAD: f64 = 2.0e4;
const P0: f64 = 1000.0;

/// A lattice periodic along x, `NY` rows free in y (no walls, no
/// gravity), at rest, with the pressure `P0 + GRAD y` (densities from the
/// equation of state) and masses `ρ Δx²`, so that every volume is Δx²:
/// the first moment is the lattice's at every particle with a full
/// support. Returns each particle's `y` and `ρ` with the acceleration of
/// one force evaluation.
fn linear_field(
    correction: Option<GradientCorrection>,
    precision: Precision,
    threads: usize,
) -> Vec<(f64, f64, Vector2<f64>)> {
    let (lx, ly) = (NX as f64 * DX, NY as f64 * DX);
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(DX, [0.0, -0.1], [lx, ly + 0.1]).unwrap();
    b.periodic([true, false]);
    b.gravity([0.0, 0.0]).unwrap();
    let eos = Tait::new(1000.0, 10.0).unwrap();
    let water = b
        .add_material(Material::new("water", eos, Newtonian::new(0.0).unwrap()))
        .unwrap();
    b.fill_box("water", water, [0.0, 0.0], [lx, ly]).unwrap();
    let mut scene = b.build().unwrap();
    let p = &mut scene.particles;
    for i in 0..p.len() {
        let rho = eos.density(P0 + GRAD * p.position[i][1], 0.0).unwrap();
        p.density[i] = rho;
        p.density_prev[i] = rho;
        p.mass[i] = rho * DX * DX;
    }
    let config = SolverConfig {
        gradient_correction: correction,
        precision,
        threads: Some(threads),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * DX).unwrap(), config).unwrap();
    s.evaluate_rates().unwrap();
    let p = s.particles();
    (0..p.len())
        .map(|i| (p.position[i][1], p.density[i], s.rates()[i].acceleration))
        .collect()
}

/// Largest relative error of `a_y` against `−GRAD/ρ` and largest `|a_x|`
/// over it, over the rows whose neighbours have full supports (two
/// supports, 6 Δx, from the free rows).
fn worst(field: &[(f64, f64, Vector2<f64>)]) -> (f64, f64, f64) {
    let (mut lo, mut hi, mut ax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for &(y, rho, a) in field {
        if y > 6.0 * DX && y < (NY as f64 - 6.0) * DX {
            let exact = -GRAD / rho;
            let e = a[1] / exact - 1.0;
            lo = lo.min(e);
            hi = hi.max(e);
            ax = ax.max(a[0].abs() / exact.abs());
        }
    }
    (lo, hi, ax)
}

#[test]
fn the_corrected_gradient_of_a_linear_pressure_is_exact_on_a_lattice() {
    let on = Some(GradientCorrection::DEFAULT);
    let (lo, hi, ax) = worst(&linear_field(None, Precision::F64, 1));
    eprintln!("uncorrected: a_y error in [{lo:e}, {hi:e}], |a_x| {ax:e}");
    // The lattice's first moment, Wendland C2 at h = 1.5 Δx: 0.9974.
    assert!(
        lo > -3.0e-3 && hi < -2.0e-3 && hi - lo < 1e-10,
        "uncorrected: {lo} .. {hi}"
    );
    let corrected = linear_field(on, Precision::F64, 1);
    let (lo, hi, ax) = worst(&corrected);
    eprintln!("corrected: a_y error in [{lo:e}, {hi:e}], |a_x| {ax:e}");
    assert!(
        lo.abs() < 1e-10 && hi.abs() < 1e-10,
        "corrected: {lo} .. {hi}"
    );
    assert!(ax < 1e-10, "corrected a_x {ax}");
    // The same bits on three threads (per-particle gathers).
    let three = linear_field(on, Precision::F64, 3);
    assert!(corrected.iter().zip(&three).all(|(a, b)| a.2 == b.2));
    // Single precision: exact to its rounding, well inside the moment's
    // 0.26 %.
    let (lo, hi, _) = worst(&linear_field(on, Precision::F32, 1));
    eprintln!("corrected f32: a_y error in [{lo:e}, {hi:e}]");
    assert!(
        lo.abs() < 1e-4 && hi.abs() < 1e-4,
        "corrected f32: {lo} .. {hi}"
    );
    let (lo, _, _) = worst(&linear_field(None, Precision::F32, 1));
    assert!(lo < -2.0e-3, "uncorrected f32: {lo}");
}

/// The bottom row's mean pressure over 0.4–0.5 s against the weight above
/// it per unit width (the masses as built), tank 0.2 m deep at 20
/// particles over the depth.
fn tank_error(correction: Option<GradientCorrection>, boundary: BoundaryModel) -> f64 {
    let (dx, depth, width) = (0.01, 0.2, 0.1);
    let scene = HydrostaticTank { dx, depth, width }
        .build::<Newtonian>()
        .unwrap();
    let p = &scene.particles;
    let (mut above, mut row) = (0.0, 0.0);
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            if p.position[i][1] > dx {
                above += p.mass[i];
            } else {
                row += p.mass[i];
            }
        }
    }
    let exact = 9.81 * (above + 0.5 * row) / width;
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary,
        gradient_correction: correction,
        threads: Some(1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let (mut sum, mut n) = (0.0, 0);
    s.run_until(0.5, |s| {
        if s.time() >= 0.4 {
            let p = s.particles();
            let pr = s.pressure();
            for i in 0..p.len() {
                let x = p.position[i];
                if p.kind[i].is_fluid() && x[1] < dx && (x[0] - 0.5 * width).abs() < 0.25 * width {
                    sum += pr[i];
                    n += 1;
                }
            }
        }
    })
    .unwrap();
    sum / n as f64 / exact - 1.0
}

#[test]
fn the_correction_brings_a_tank_at_rest_closer_to_its_weight() {
    for boundary in [
        BoundaryModel::Dbc,
        BoundaryModel::Mdbc { slip: Slip::NoSlip },
    ] {
        let off = tank_error(None, boundary);
        let on = tank_error(Some(GradientCorrection::DEFAULT), boundary);
        eprintln!("{boundary:?}: bottom row {off:+e} uncorrected, {on:+e} corrected");
        // Measured: DBC +0.62 % → +0.29 %, mDBC +0.65 % → +0.14 %.
        assert!(
            on.abs() < 0.6 * off.abs(),
            "{boundary:?}: {on} against {off}"
        );
    }
}

#[test]
fn an_isolated_patch_keeps_its_momentum() {
    // A 16 × 16 patch in free space with a density bump: pressure waves
    // through a free surface all round (L varies from the identity at the
    // surface to M⁻¹ inside).
    let dx = 0.01;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.2, -0.2], [0.36, 0.36]).unwrap();
    b.gravity([0.0, 0.0]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 10.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("patch", water, [0.0, 0.0], [0.16, 0.16])
        .unwrap();
    let mut scene = b.build().unwrap();
    let p = &mut scene.particles;
    for i in 0..p.len() {
        let x = p.position[i];
        let bump = 1.0 + 0.01 * (-((x[0] - 0.05).powi(2) + (x[1] - 0.1).powi(2)) / 0.002).exp();
        p.density[i] *= bump;
        p.density_prev[i] = p.density[i];
    }
    let config = SolverConfig {
        gradient_correction: Some(GradientCorrection::DEFAULT),
        artificial_viscosity: 0.02,
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    for _ in 0..200 {
        s.step().unwrap();
    }
    let p = s.particles();
    let (mut momentum, mut scale) = (Vector2::zeros(), 0.0);
    for i in 0..p.len() {
        momentum += p.velocity[i] * p.mass[i];
        scale += p.velocity[i].norm() * p.mass[i];
    }
    eprintln!("momentum {momentum:?} of Σ m|v| = {scale:e}");
    assert!(scale > 1e-6, "the patch moved: {scale}");
    assert!(
        momentum.norm() < 1e-12 * scale,
        "{momentum:?} against {scale}"
    );
}

#[test]
fn bad_thresholds_are_refused_by_name_and_value() {
    for (lo, hi, name, value) in [
        (-0.1, 0.85, "gradient_correction.lambda_identity", -0.1),
        (1.0, 1.0, "gradient_correction.lambda_identity", 1.0),
        (
            f64::NAN,
            0.85,
            "gradient_correction.lambda_identity",
            f64::NAN,
        ),
        (0.55, 0.5, "gradient_correction.lambda_full", 0.5),
        (0.55, 1.2, "gradient_correction.lambda_full", 1.2),
        (
            0.55,
            f64::INFINITY,
            "gradient_correction.lambda_full",
            f64::INFINITY,
        ),
    ] {
        let c = SolverConfig {
            gradient_correction: Some(GradientCorrection {
                lambda_identity: lo,
                lambda_full: hi,
            }),
            ..SolverConfig::default()
        };
        match c.validate() {
            Err(SolverError::InvalidConfig {
                name: n, value: v, ..
            }) => {
                assert_eq!(n, name);
                assert!(
                    v == value || (v.is_nan() && value.is_nan()),
                    "{v} for {value}"
                );
            }
            other => panic!("({lo}, {hi}) accepted: {other:?}"),
        }
    }
    assert!(SolverConfig {
        gradient_correction: Some(GradientCorrection::DEFAULT),
        ..SolverConfig::default()
    }
    .validate()
    .is_ok());
}

#[path = "support/solver_section.rs"]
mod solver_section;

fn checked(solver: &str) -> Result<(), String> {
    solver_section::checked("kgc.toml", solver)
}

#[test]
fn scene_files_take_the_correction_and_refuse_bad_values() {
    checked("gradient_correction = \"bonet_lok\"").unwrap();
    checked("gradient_correction = \"bonet_lok\"\ngradient_correction_lambda_full = 0.9").unwrap();
    checked("gradient_correction = \"none\"").unwrap();
    for (solver, words) in [
        (
            "gradient_correction = \"bonet_lok\"\ngradient_correction_lambda_identity = 0.95",
            vec!["gradient_correction.lambda_full", "0.85"],
        ),
        (
            "gradient_correction = \"bonet_lok\"\ngradient_correction_lambda_identity = -1",
            vec!["gradient_correction.lambda_identity", "-1"],
        ),
        (
            "gradient_correction_lambda_full = 0.9",
            vec!["gradient_correction = \"bonet_lok\""],
        ),
        ("gradient_correction = \"yes\"", vec!["\"yes\""]),
    ] {
        let e = checked(solver).expect_err(solver);
        for w in words {
            assert!(e.contains(w), "{solver}: {e} lacks {w}");
        }
    }
}
