//! Stability on stiff and extreme cases (small sizes; the long mode is in
//! the validation report). Every case also checks that no fluid particle
//! penetrates a wall (past the centre line of the first wall layer).

use nalgebra::Vector2;
use sph::core::{Material, Mls, SceneBuilder, Solver, SolverConfig, SolverError};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::{Bingham, Newtonian, Rheology};
use sph::scenes::TwoLayerTank;

const G: f64 = 9.81;

fn max_fluid_speed<R: Rheology>(s: &Solver<WendlandC2<2>, Tait, R, 2>) -> f64 {
    let p = s.particles();
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.velocity[i].norm())
        .fold(0.0, f64::max)
}

/// Fluid particles outside the tank interior `[0, w] × [0, ∞)` by more than Δx/2.
fn penetrations<R: Rheology>(s: &Solver<WendlandC2<2>, Tait, R, 2>, w: f64) -> usize {
    let p = s.particles();
    let half = 0.5 * s.particle_spacing();
    (0..p.len())
        .filter(|&i| {
            p.kind[i].is_fluid()
                && (p.position[i][0] < -half
                    || p.position[i][0] > w + half
                    || p.position[i][1] < -half)
        })
        .count()
}

struct LayerResult {
    max_speed_ratio: f64,
    interface_rise: f64,
    outcome: Result<(), SolverError>,
    penetrations: usize,
}

fn run_two_layer(ratio: f64, mls: bool, steps: usize) -> LayerResult {
    let dx = 0.005;
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(
        TwoLayerTank { dx, ratio }.build::<Newtonian>().unwrap(),
        WendlandC2::new(1.5 * dx).unwrap(),
        config,
    )
    .unwrap();
    if mls {
        s = s.with_density_filter(Box::new(Mls::new(30).unwrap()));
    }
    let top_heavy = |s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>| {
        let p = s.particles();
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.phase[i] == 1)
            .map(|i| p.position[i][1])
            .fold(f64::MIN, f64::max)
    };
    let top0 = top_heavy(&s);
    let mut vmax = 0.0f64;
    let mut rise = 0.0f64;
    let mut pen = 0;
    let mut outcome = Ok(());
    for _ in 0..steps {
        if let Err(e) = s.step() {
            outcome = Err(e);
            break;
        }
        vmax = vmax.max(max_fluid_speed(&s));
        rise = rise.max((top_heavy(&s) - top0).abs());
        pen = pen.max(penetrations(&s, 0.1));
    }
    LayerResult {
        max_speed_ratio: vmax / (G * 0.1f64).sqrt(),
        interface_rise: rise / dx,
        outcome,
        penetrations: pen,
    }
}

#[test]
fn two_layer_tanks_at_rest_stay_at_rest_with_mls_for_density_ratios_1_to_2_5_and_stable_at_10() {
    for ratio in [1.0, 1.5, 2.5, 10.0] {
        let r = run_two_layer(ratio, true, 10_000);
        println!(
            "two-layer tank, ratio {ratio}, MLS: {:?}; max speed {:.3} % of sqrt(gH), interface moved {:.2} dx, penetrations {}",
            r.outcome.as_ref().map(|_| "10 000 steps"),
            100.0 * r.max_speed_ratio,
            r.interface_rise,
            r.penetrations
        );
        assert!(r.outcome.is_ok(), "ratio {ratio}: {:?}", r.outcome);
        // Known weakness: at ratio 10 spurious speeds reach ~4 % of sqrt(gH)
        // (interface still flat); the 1 % criterion holds up to 2.5.
        let limit = if ratio > 2.5 { 0.05 } else { 0.01 };
        assert!(
            r.max_speed_ratio < limit,
            "ratio {ratio}: max speed {} sqrt(gH)",
            r.max_speed_ratio
        );
        assert!(
            r.interface_rise < 0.5,
            "ratio {ratio}: interface moved {} dx",
            r.interface_rise
        );
        assert_eq!(r.penetrations, 0);
    }
}

#[test]
fn two_layer_tanks_without_mls_are_recorded() {
    // The study found about 1.5 to be the limit without MLS; record ours.
    for ratio in [1.5, 2.5, 10.0] {
        let r = run_two_layer(ratio, false, 10_000);
        let holds = r.outcome.is_ok() && r.max_speed_ratio < 0.01 && r.interface_rise < 0.5;
        println!(
            "two-layer tank, ratio {ratio}, no filter: {}; max speed {:.3} % of sqrt(gH), interface moved {:.2} dx ({})",
            if holds { "at rest" } else { "NOT at rest" },
            100.0 * r.max_speed_ratio,
            r.interface_rise,
            r.outcome.err().map_or("completed".to_string(), |e| e.to_string())
        );
        assert_eq!(r.penetrations, 0);
    }
}

fn bingham_column(
    alpha: f64,
    yield_stress: f64,
    dx: f64,
) -> Solver<WendlandC2<2>, Tait, Bingham, 2> {
    let (h, l) = (0.05, 0.05);
    let c0 = 10.0 * (G * h).sqrt();
    let mut b = SceneBuilder::<2, Tait, Bingham>::new(dx, [-0.03, -0.03], [0.33, 0.15]).unwrap();
    let mud = b
        .add_material(Material::new(
            "mud",
            Tait::new(1452.0, c0).unwrap(),
            Bingham::new(0.07, yield_stress, alpha).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", mud, [0.0, 0.0], [l, h]).unwrap();
    b.add_tank("tank", mud, [0.0, 0.0], [0.3, 0.12], 3).unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    Solver::new(
        b.build().unwrap(),
        WendlandC2::new(1.5 * dx).unwrap(),
        config,
    )
    .unwrap()
}

#[test]
fn bingham_regularisation_from_1_to_1e4_runs_adapts_dt_and_approaches_the_ideal_plug() {
    // A 5 cm mud column with τ_y = 400 Pa stands as an ideal Bingham solid
    // (critical height 3.8 τ_y/(ρg) = 10.7 cm > 5 cm); the regularised fluid
    // creeps at a rate ~ stress/(αμ), so the displacement after 0.15 s must
    // shrink as α grows.
    let dx = 0.005;
    let mut fronts = Vec::new();
    for alpha in [1.0, 10.0, 100.0, 1000.0, 10_000.0] {
        let mut s = bingham_column(alpha, 400.0, dx);
        let x0 = s.phase_gauges()[0].front_x;
        let mut viscous_limited = false;
        s.run_until(0.15, |s| {
            let l = s.time_step_limits();
            viscous_limited |= l.viscous < l.acoustic.min(l.force) && l.dt <= l.viscous;
        })
        .unwrap();
        let g = s.phase_gauges()[0];
        let lim = s.time_step_limits();
        println!(
            "Bingham alpha {alpha:>7}: front moved {:.4} m, {} steps, dt limits force {:.2e} acoustic {:.2e} viscous {:.2e} s, viscous-limited: {viscous_limited}",
            g.front_x - x0,
            s.steps(),
            lim.force,
            lim.acoustic,
            lim.viscous
        );
        assert!(g.front_x.is_finite() && g.kinetic_energy.is_finite());
        assert_eq!(penetrations(&s, 0.3), 0);
        if alpha >= 1000.0 {
            assert!(
                viscous_limited,
                "alpha {alpha}: the viscous limit 0.125 h²/ν must set dt"
            );
        }
        fronts.push(g.front_x - x0);
    }
    for w in fronts.windows(2) {
        assert!(
            w[1] <= w[0] + 1e-3,
            "displacement must not grow with alpha: {fronts:?}"
        );
    }
    assert!(
        fronts[4] < 0.2 * fronts[0],
        "alpha 1e4 must be much closer to rigid than alpha 1: {fronts:?}"
    );
}

#[test]
fn tank_at_rest_for_20000_steps_has_no_growing_spurious_motion() {
    let dx = 0.005;
    let (w, h) = (0.1, 0.1);
    let c0 = 10.0 * (G * h).sqrt();
    let mut b =
        SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.03, -0.03], [w + 0.03, 0.2]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("water", water, [0.0, 0.0], [w, h]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [w, 0.15], 3).unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(
        b.build().unwrap(),
        WendlandC2::new(1.5 * dx).unwrap(),
        config,
    )
    .unwrap();
    let mut ke = Vec::with_capacity(20_000);
    for _ in 0..20_000 {
        s.step().unwrap();
        ke.push(s.phase_gauges()[0].kinetic_energy);
    }
    let first = ke[..10_000].iter().copied().fold(0.0, f64::max);
    let last = ke[18_000..].iter().copied().fold(0.0, f64::max);
    let speed = max_fluid_speed(&s) / (G * h).sqrt();
    println!("tank at rest: {} s simulated; max KE first half {first:.3e} J/m, last 10 % {last:.3e} J/m; final max speed {:.3} % of sqrt(gH)", s.time(), 100.0 * speed);
    assert!(last <= first, "spurious motion grows: {last} > {first}");
    assert!(speed < 0.01);
    assert_eq!(penetrations(&s, w), 0);
}

#[test]
fn water_jet_hitting_a_wall_and_very_coarse_and_fine_spacing_stay_stable() {
    // A 4 cm × 2 cm water slab shot at 3 m/s against the right wall of a tank.
    for dx in [0.01, 0.004, 0.001] {
        let (w, c0) = (0.2, 40.0);
        let mut b =
            SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.05, -0.05], [w + 0.05, 0.2]).unwrap();
        let water = b
            .add_material(Material::new(
                "water",
                Tait::new(1000.0, c0).unwrap(),
                Newtonian::new(1e-3).unwrap(),
            ))
            .unwrap();
        b.fill_box("jet", water, [0.1, 0.0], [0.14, 0.02]).unwrap();
        b.add_tank("tank", water, [0.0, 0.0], [w, 0.18], 3).unwrap();
        let mut scene = b.build().unwrap();
        for i in 0..scene.particles.len() {
            if scene.particles.kind[i].is_fluid() {
                scene.particles.velocity[i] = Vector2::new(3.0, 0.0);
                scene.particles.velocity_prev[i] = Vector2::new(3.0, 0.0);
            }
        }
        let config = SolverConfig {
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            ..SolverConfig::default()
        };
        let mut s = Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap();
        let mut pen = 0;
        let t_end = if dx < 0.002 { 0.025 } else { 0.05 };
        s.run_until(t_end, |s| pen = pen.max(penetrations(s, w)))
            .unwrap();
        let g = s.phase_gauges()[0];
        println!("jet dx = {dx} m: {} particles, {} steps to {t_end} s, KE {:.3e} J/m, front {:.4} m, penetrations {pen}", s.particles().len(), s.steps(), g.kinetic_energy, g.front_x);
        assert!(g.kinetic_energy.is_finite());
        assert_eq!(pen, 0, "dx {dx}: a particle went through the wall");
    }
}

#[test]
fn expanding_block_in_tension_stops_with_the_documented_error() {
    // A free block with a strongly diverging velocity field: its density
    // falls until it leaves the admissible range.
    let dx = 0.005;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-1.0, -1.0], [1.0, 1.0]).unwrap();
    b.gravity([0.0, 0.0]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 5.0).unwrap(),
            Newtonian::inviscid(),
        ))
        .unwrap();
    b.fill_box("block", water, [-0.05, -0.05], [0.05, 0.05])
        .unwrap();
    let mut scene = b.build().unwrap();
    for i in 0..scene.particles.len() {
        let x = scene.particles.position[i];
        scene.particles.velocity[i] = x * 200.0;
    }
    let config = SolverConfig {
        artificial_viscosity: 0.0,
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap();
    let e = s.run_until(0.1, |_| {}).unwrap_err();
    println!("tensile case: {e}");
    assert!(
        matches!(e, SolverError::DensityOutOfRange { value, min, .. } if value < min),
        "{e}"
    );
    let p = s.particles();
    assert!(
        (0..p.len()).all(|i| p.density[i] >= 500.0 && p.position[i].iter().all(|c| c.is_finite()))
    );
}
