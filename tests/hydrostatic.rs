//! A tank of water at rest must stay at rest: hydrostatic pressure, no
//! spurious motion, no wall penetration.

use nalgebra::Vector2;
use sph::core::{Solver, SolverConfig};
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::HydrostaticTank;

#[test]
fn hydrostatic_tank_stays_at_rest_for_two_seconds() {
    // Water 0.4 m deep, 40 particles over the depth, 0.2 m wide.
    let (dx, depth, width) = (0.01, 0.4, 0.2);
    let g: f64 = 9.81;
    let scene = HydrostaticTank { dx, depth, width }
        .build::<Newtonian>()
        .unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let mass0 = s.phase_gauges()[0].mass;
    let probe = Vector2::new(0.5 * width, 0.5 * dx);
    let exact = 1000.0 * g * (depth - 0.5 * dx);
    let (mut peak_speed, mut p_sum, mut p_n) = (0.0f64, 0.0, 0);
    let mut crossed = false;
    s.run_until(2.0, |s| {
        let p = s.particles();
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                peak_speed = peak_speed.max(p.velocity[i].norm());
                let x = p.position[i];
                // Penetration: past the centre line of the first wall layer.
                crossed |= x[0] < -0.5 * dx || x[0] > width + 0.5 * dx || x[1] < -0.5 * dx;
            }
        }
        if s.time() >= 1.5 {
            p_sum += s.pressure_at(&probe).unwrap();
            p_n += 1;
        }
    })
    .unwrap();
    let p = s.particles();
    let final_speed = (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.velocity[i].norm())
        .fold(0.0, f64::max);
    let scale = (g * depth).sqrt();
    let p_mean = p_sum / p_n as f64;
    println!(
        "hydrostatic: bottom-row pressure {p_mean:.1} Pa vs {exact:.1} Pa ({:+.2} %), final max speed {:.3} % of sqrt(gH), peak {:.3} %",
        100.0 * (p_mean / exact - 1.0),
        100.0 * final_speed / scale,
        100.0 * peak_speed / scale
    );
    // Pressure at the centre of the bottom row, averaged over the last 0.5 s,
    // equals ρ0 g (H − Δx/2) within 2 %.
    assert!(
        (p_mean / exact - 1.0).abs() < 0.02,
        "bottom pressure {p_mean} vs {exact}"
    );
    // At the end the tank is at rest to 1 % of sqrt(gH); the transient of
    // the lattice settling peaks below 1.5 %.
    assert!(final_speed < 0.01 * scale, "final max speed {final_speed}");
    assert!(peak_speed < 0.015 * scale, "peak speed {peak_speed}");
    assert!(!crossed, "a fluid particle crossed a wall");
    assert_eq!(
        s.phase_gauges()[0].mass,
        mass0,
        "mass must be conserved exactly"
    );
}
