//! A tank of water at rest must stay at rest: hydrostatic pressure, no
//! spurious motion, no wall penetration.

use nalgebra::Vector2;
use sph::core::{Solver, SolverConfig};
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::HydrostaticTank;

/// The weight per unit width (Pa) above the bottom row's centre line of a
/// tank `width` wide at spacing `dx`: the rows above it and half of it,
/// from the scene's own masses (the compressed column).
fn weight_above_bottom_row(p: &sph::core::Particles<2>, dx: f64, g: f64, width: f64) -> f64 {
    let m = |f: &dyn Fn(f64) -> bool| -> f64 {
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && f(p.position[i][1]))
            .map(|i| p.mass[i])
            .sum()
    };
    g * (m(&|y| y > dx) + 0.5 * m(&|y| y < dx)) / width
}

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
    let exact = weight_above_bottom_row(s.particles(), dx, g, width);
    let (mut row_sum, mut row_n) = (0.0, 0);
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
            let pr = s.pressure();
            for i in 0..p.len() {
                let x = p.position[i];
                if p.kind[i].is_fluid() && x[1] < dx && (x[0] - 0.5 * width).abs() < 0.25 * width {
                    row_sum += pr[i];
                    row_n += 1;
                }
            }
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
    let row_mean = row_sum / row_n as f64;
    println!(
        "hydrostatic: bottom row {row_mean:.1} Pa ({:+.2} %), Shepard probe {p_mean:.1} Pa ({:+.2} %) vs the weight above {exact:.1} Pa, final max speed {:.3} % of sqrt(gH), peak {:.3} %",
        100.0 * (row_mean / exact - 1.0),
        100.0 * (p_mean / exact - 1.0),
        100.0 * final_speed / scale,
        100.0 * peak_speed / scale
    );
    // The bottom row's own pressure, averaged over the last 0.5 s, carries
    // the weight above it within 1 % (volumes that do not tile the lattice,
    // masses ρ0 Δx^D with hydrostatic densities, give +2.4 %); the Shepard
    // mean at its centre line also averages the rows above (one-sided,
    // about −1 % here) and stays within 2 %.
    assert!(
        (row_mean / exact - 1.0).abs() < 0.01,
        "bottom row {row_mean} vs the weight above {exact}"
    );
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

/// Tiled masses: every particle's volume m/ρ is the lattice cell Δx², and
/// each fluid particle's pressure is the weight above it in its column
/// (half its own included), solved together with its density; rest
/// masses keep ρ0 Δx² and the volumes fall short by ρ0/ρ.
#[test]
fn tiled_masses_fill_the_lattice_and_carry_the_column() {
    use sph::core::{Material, ParticleMass, SceneBuilder};
    use sph::eos::{Eos, Tait};
    let (dx, depth, width, g): (f64, f64, f64, f64) = (0.01, 0.2, 0.1, 9.81);
    let build = |rule| {
        let m = 4.0 * dx;
        let mut b =
            SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [width + m, 0.3]).unwrap();
        let eos = Tait::new(1000.0, 10.0 * (g * depth).sqrt()).unwrap();
        let water = b
            .add_material(Material::new("water", eos, Newtonian::new(1e-3).unwrap()))
            .unwrap();
        b.fill_box("water", water, [0.0, 0.0], [width, depth])
            .unwrap();
        b.add_tank("tank", water, [0.0, 0.0], [width, 0.25], 3)
            .unwrap();
        b.particle_mass_rule(rule);
        (b.build().unwrap(), eos)
    };
    let (tiled, eos) = build(ParticleMass::Tiled);
    let p = &tiled.particles;
    let mut bottom = 0.0f64;
    for i in 0..p.len() {
        let v = p.mass[i] / p.density[i];
        assert!(
            (v / (dx * dx) - 1.0).abs() < 1e-12,
            "volume {v} of particle {i}"
        );
        if p.kind[i].is_fluid() && p.position[i][0] < dx && p.position[i][1] < dx {
            // The column's weight above the bottom particle's centre.
            let above: f64 = (0..p.len())
                .filter(|&j| p.kind[j].is_fluid() && p.position[j][0] < dx && p.position[j][1] > dx)
                .map(|j| p.mass[j])
                .sum();
            let weight = g * (above + 0.5 * p.mass[i]) / dx;
            let pr = eos.pressure(p.density[i], 0.0);
            assert!(
                (pr / weight - 1.0).abs() < 1e-9,
                "bottom pressure {pr} vs weight {weight}"
            );
            bottom = p.density[i];
        }
    }
    // The bottom is compressed by p/c0² (about 1 % at c0 = 10 sqrt(gH)).
    assert!(
        bottom > 1009.0 && bottom < 1011.0,
        "bottom density {bottom}"
    );
    let (rest, _) = build(ParticleMass::Rest);
    let p = &rest.particles;
    assert!(p.mass.iter().all(|&m| m == 1000.0 * dx * dx));
}

/// The bottom row's pressure against the weight above it, mean over
/// 0.4–0.5 s, in a tank 0.1 m × 0.2 m at 20 over the depth (the report's
/// case), with δ-SPH's hydrostatic gradient `hydro`.
fn bottom_row_error(hydro: sph::core::DiffusionHydrostatic) -> f64 {
    let dx = 0.01;
    let (depth, width, g) = (0.2, 0.1, 9.81);
    let scene = HydrostaticTank { dx, depth, width }
        .build::<Newtonian>()
        .unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        diffusion_hydrostatic: hydro,
        threads: Some(1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let exact = weight_above_bottom_row(s.particles(), dx, g, width);
    let (mut sum, mut samples) = (0.0, 0);
    s.run_until(0.5, |s| {
        if s.time() <= 0.4 {
            return;
        }
        let (p, pr) = (s.particles(), s.pressure());
        let (mut row, mut m) = (0.0, 0);
        for i in 0..p.len() {
            let x = p.position[i];
            if p.kind[i].is_fluid() && x[1] < dx && (x[0] - 0.5 * width).abs() < 0.25 * width {
                row += pr[i];
                m += 1;
            }
        }
        sum += row / m as f64;
        samples += 1;
    })
    .unwrap();
    sum / samples as f64 / exact - 1.0
}

/// δ-SPH's hydrostatic correction linearised at rest (ρ0 g/c0²) is 5 %
/// too steep at the floor for the Tait fluid, and its residual diffuses
/// density downward: the bottom row is +0.63 % high at 0.5 s. The local
/// gradient ρ g/c(ρ)² removes that part (+0.27 %, the lattice's first
/// moment, 0.9974, being most of what is left).
#[test]
fn local_diffusion_hydrostatic_keeps_the_floor_pressure() {
    use sph::core::DiffusionHydrostatic::{Linear, Local};
    let (linear, local) = (bottom_row_error(Linear), bottom_row_error(Local));
    println!(
        "bottom row vs weight above, 0.4–0.5 s: linear {:+.3} %, local {:+.3} %",
        100.0 * linear,
        100.0 * local
    );
    assert!(local.abs() < 0.004, "local: {local}");
    assert!(linear - local > 0.002, "linear {linear} vs local {local}");
}
