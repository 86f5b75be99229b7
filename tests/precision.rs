//! The single-precision pair sweep (`Precision::F32`) against the physics
//! the `f64` sweep is checked on: the Martin & Moyce front, a tank at rest
//! (where the pressure terms cancel gravity, the case most exposed to
//! rounding), the Poiseuille start-up (the laminar term), and the same
//! bits on one and two threads.

use crate::common::{assert_same_state, poiseuille_u as analytic, A};
use nalgebra::Vector2;
use sph::core::{Precision, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::reference::martin_moyce_error;
use sph::rheology::Newtonian;
use sph::scenes::{Channel, HydrostaticTank, MartinMoyce};

type S = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

/// The Martin & Moyce dam break of `common::dam_break` in `precision`.
fn dam_break(dx: f64, threads: Option<usize>, precision: Precision) -> S {
    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        threads,
        precision,
        ..SolverConfig::default()
    };
    Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap()
}

/// The front in `f32` meets the tolerance of the `f64` test (0.15 a) and
/// stays within 0.01 a of the `f64` front's error (rounding in the pair
/// terms, not a different flow); mass is conserved exactly; the memory
/// report counts the `f32` arrays.
#[test]
fn single_precision_dam_break_front_follows_martin_and_moyce_as_f64_does() {
    let mut errors = Vec::new();
    let mut positions = Vec::new();
    for precision in [Precision::F64, Precision::F32] {
        let mut s = dam_break(A / 20.0, None, precision);
        let mass0 = s.phase_gauges()[0].mass;
        let mut front = Vec::new();
        s.run_until(0.19, |s| {
            front.push((s.time(), s.phase_gauges()[0].front_x))
        })
        .unwrap();
        let (shifted, n) = martin_moyce_error(&front, A, 9.81, 0.175).unwrap();
        println!(
            "dam break {}: front error {shifted:.4} a over {n} points, {} steps",
            precision.name(),
            s.steps()
        );
        assert_eq!(n, 15);
        assert_eq!(s.phase_gauges()[0].mass, mass0, "{}", precision.name());
        errors.push((shifted, s.bytes_per_particle()));
        positions.push(s.particles().position.clone());
    }
    // The option is not a no-op: the rounding shows in every fluid
    // particle's position (walls do not move).
    let fluid = MartinMoyce { dx: A / 20.0, a: A }
        .build::<Newtonian>()
        .unwrap()
        .particles
        .kind
        .iter()
        .filter(|k| k.is_fluid())
        .count();
    let moved = positions[0]
        .iter()
        .zip(&positions[1])
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        moved * 10 >= fluid * 9,
        "only {moved} of {fluid} fluid positions differ"
    );
    let ((e64, b64), (e32, b32)) = (errors[0], errors[1]);
    assert!(e32 < 0.15, "f32 front error {e32} a");
    assert!((e32 - e64).abs() < 0.01, "f32 {e32} a against f64 {e64} a");
    assert!(b32 > b64, "f32 arrays missing from the memory report");
}

/// The `f32` sweep keeps the results independent of the thread count.
#[test]
fn single_precision_results_are_bitwise_identical_on_one_and_two_threads() {
    let mut one = dam_break(A / 12.0, Some(1), Precision::F32);
    let mut two = dam_break(A / 12.0, Some(2), Precision::F32);
    for _ in 0..150 {
        one.step().unwrap();
        two.step().unwrap();
    }
    assert_same_state(&one, &two, "f32");
}

/// A tank at rest in `f32`: the bottom-row pressure within 2 % of
/// ρ0 g (H − Δx/2) and the tank at rest to 1 % of sqrt(gH) after 1 s, the
/// tolerances of the `f64` test, and within 0.1 % of the `f64` run's
/// pressure. A sum of pressure terms rounded badly (for instance positions
/// rounded to `f32` instead of their difference) would leave a residual
/// acceleration that sets the water moving.
#[test]
fn single_precision_tank_at_rest_stays_hydrostatic() {
    let exact = 1000.0 * 9.81 * (0.4 - 0.5 * 0.01);
    let (p64, _) = tank_at_rest(Precision::F64);
    let (p32, speed) = tank_at_rest(Precision::F32);
    let scale = (9.81f64 * 0.4).sqrt();
    println!(
        "hydrostatic: bottom-row pressure f32 {p32:.1} Pa, f64 {p64:.1} Pa, exact {exact:.1} Pa ({:+.2} %); f32 max speed {:.3} % of sqrt(gH)",
        100.0 * (p32 / exact - 1.0),
        100.0 * speed / scale
    );
    assert!((p32 / exact - 1.0).abs() < 0.02, "bottom pressure {p32}");
    assert!(
        (p32 / p64 - 1.0).abs() < 1e-3,
        "f32 {p32} against f64 {p64}"
    );
    assert!(speed < 0.01 * scale, "max speed {speed}");
}

/// Bottom-row pressure over the last quarter of 1 s at rest, and the
/// largest fluid speed at the end.
fn tank_at_rest(precision: Precision) -> (f64, f64) {
    let (dx, depth, width) = (0.01, 0.4, 0.2);
    let scene = HydrostaticTank { dx, depth, width }
        .build::<Newtonian>()
        .unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        precision,
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let probe = Vector2::new(0.5 * width, 0.5 * dx);
    let (mut p_sum, mut p_n) = (0.0, 0);
    s.run_until(1.0, |s| {
        if s.time() >= 0.75 {
            p_sum += s.pressure_at(&probe).unwrap();
            p_n += 1;
        }
    })
    .unwrap();
    let p = s.particles();
    let speed = (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.velocity[i].norm())
        .fold(0.0, f64::max);
    (p_sum / p_n as f64, speed)
}

/// The laminar term in `f32`: the start-up profile of Morris et al. (1997)
/// within the `f64` test's 5 % at 0.0225 and 0.1125 s, and within 0.1 % of
/// the centreline velocity of the `f64` run's error.
#[test]
fn single_precision_poiseuille_start_up_matches_the_analytic_profile() {
    let (l, nu, f) = (1e-3, 1e-6, 2e-4);
    let rows = 30;
    let dx = l / rows as f64;
    let mut errors = Vec::new();
    for precision in [Precision::F64, Precision::F32] {
        let scene = Channel::morris_poiseuille(rows)
            .build::<Newtonian>()
            .unwrap();
        let config = SolverConfig {
            artificial_viscosity: 0.0,
            precision,
            ..SolverConfig::default()
        };
        let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
        for t in [0.0225, 0.1125] {
            s.run_until(t, |_| {}).unwrap();
            let p = s.particles();
            let (mut sum, mut cnt) = (vec![0.0; rows], vec![0usize; rows]);
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    let r = ((p.position[i][1] / dx).floor() as isize).clamp(0, rows as isize - 1)
                        as usize;
                    sum[r] += p.velocity[i][0];
                    cnt[r] += 1;
                }
            }
            let e2: f64 = (0..rows)
                .map(|r| {
                    let y = (r as f64 + 0.5) * dx;
                    (sum[r] / cnt[r] as f64 - analytic(y, s.time(), f, nu, l)).powi(2)
                })
                .sum();
            let e = (e2 / rows as f64).sqrt() / analytic(0.5 * l, t, f, nu, l);
            println!(
                "poiseuille {}: t = {t} s, L2 error {:.4} %",
                precision.name(),
                100.0 * e
            );
            errors.push(e);
        }
    }
    for j in 0..2 {
        let (e64, e32) = (errors[j], errors[2 + j]);
        assert!(e32 < 0.05, "f32 L2 error {e32}");
        assert!((e32 - e64).abs() < 1e-3, "f32 {e32} against f64 {e64}");
    }
}
