//! Martin & Moyce (1952) dam-break front, and determinism across threads.

use crate::common::{assert_same_state, dam_break, dam_break_config, dam_break_with, A};
use sph::core::{Integrator, SolverConfig};
use sph::reference::martin_moyce_error;
use sph::rheology::Newtonian;
use sph::scenes::CostCase;

#[test]
fn dam_break_front_follows_martin_and_moyce() {
    let mut s = dam_break(A / 20.0, None, Integrator::Symplectic);
    let mass0 = s.phase_gauges()[0].mass;
    let mut front = Vec::new();
    s.run_until(0.19, |s| {
        front.push((s.time(), s.phase_gauges()[0].front_x))
    })
    .unwrap();
    let (shifted, n) = martin_moyce_error(&front, A, 9.81, 0.175).unwrap();
    let (unshifted, _) = martin_moyce_error(&front, A, 9.81, 0.0).unwrap();
    println!("dam break dx = a/20: front error {shifted:.3} a shifted, {unshifted:.3} a unshifted over {n} points; {}", s.summary());
    assert_eq!(n, 15, "the run must cover every table point");
    assert!(shifted < 0.15, "front error {shifted} a");
    assert_eq!(s.phase_gauges()[0].mass, mass0);
    // No particle penetrated a wall: none crossed the centre line of the
    // first layer of boundary particles (Δx/2 behind the wall face).
    let p = s.particles();
    let half = 0.5 * A / 20.0;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            let x = p.position[i];
            assert!(
                x[0] > -half && x[0] < 6.0 * A + half && x[1] > -half,
                "particle {i} at {x:?} crossed a wall (dx {})",
                A / 20.0
            );
        }
    }
}

/// The same bits on one and two threads, for both integrators and both
/// band plans (one-layer bands in three colours and two-layer bands in
/// two).
#[test]
fn results_are_bitwise_identical_on_one_and_two_threads() {
    for integrator in [
        Integrator::Symplectic,
        Integrator::Verlet { euler_interval: 40 },
    ] {
        for band_layers in [Some(1), Some(2)] {
            let solver = |threads: usize| {
                let config = SolverConfig {
                    band_layers,
                    ..dam_break_config(Some(threads), integrator)
                };
                dam_break_with(A / 12.0, config)
            };
            let (mut one, mut two) = (solver(1), solver(2));
            for _ in 0..150 {
                one.step().unwrap();
                two.step().unwrap();
            }
            assert_same_state(&one, &two, &format!("{integrator:?}, {band_layers:?}"));
        }
    }
}

/// DualSPHysics' 2-D dam break (the `--preset dualsphysics-val2d` numerics,
/// artificial viscosity α = 0.02 only, dynamic boundary particles) at a
/// coarse 1 250 fluid particles, through the impact on the far wall: no
/// fluid particle may cross the centre line of the first wall layer
/// (Δx/2 behind a wall face) at any step, and mass is conserved.
#[test]
fn artificial_viscosity_only_dam_break_keeps_the_water_inside_the_tank() {
    let case = CostCase {
        fluid_particles: 1250,
        laminar: false,
        two_phases: false,
        bingham: false,
        mls: false,
    };
    let mut s = case.solver::<Newtonian>().unwrap();
    let (dx, tank) = (case.dx(), 4.0 * CostCase::COLUMN_WIDTH);
    let mass0 = s.phase_gauges()[0].mass;
    let mut violation = None;
    let mut impact = false;
    s.run_until(0.7, |s| {
        let p = s.particles();
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            let x = p.position[i];
            impact |= x[0] > tank - 2.0 * dx;
            if violation.is_none()
                && !(x[0] > -0.5 * dx && x[0] < tank + 0.5 * dx && x[1] > -0.5 * dx)
            {
                violation = Some((s.steps(), s.time(), i, x));
            }
        }
    })
    .unwrap();
    println!("{}", s.summary());
    assert!(impact, "the surge must reach the far wall within 0.7 s");
    assert_eq!(
        violation, None,
        "a fluid particle crossed a wall (step, t, particle, x)"
    );
    assert_eq!(s.phase_gauges()[0].mass, mass0);
}
