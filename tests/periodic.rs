//! Periodicity along any axis, tested by its consequences: a uniform
//! stream through a doubly (2-D) or triply (3-D) periodic box keeps its
//! mass and momentum to round-off and every particle, a particle crossing
//! the faces among them, moves on rigidly at the other side; the rates of
//! a Taylor–Green vortex do not change when its pattern is translated
//! across the periodic faces; the vortex's kinetic energy decays at the
//! analytic rate over a short time; and what periodicity cannot treat is
//! refused by name and value.

use nalgebra::SVector;
use sph::core::{Material, Scene, SceneBuilder, SceneError, Solver, SolverConfig, SolverError};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::TaylorGreen;

/// A box of `n^D` fluid particles Δx = 0.01 m apart filling the periodic
/// domain `[0, nΔx]^D`, no gravity, every particle at `velocity` (m/s).
fn stream<const D: usize>(n: usize, velocity: [f64; D]) -> Scene<D, Tait, Newtonian> {
    let dx = 0.01;
    let l = n as f64 * dx;
    let mut b = SceneBuilder::<D, Tait, Newtonian>::new(dx, [0.0; D], [l; D]).unwrap();
    b.periodic([true; D]);
    b.gravity([0.0; D]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 10.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("water", water, [0.0; D], [l; D]).unwrap();
    let mut scene = b.build().unwrap();
    for v in scene.particles.velocity.iter_mut() {
        *v = SVector::from(velocity);
    }
    scene.particles.velocity_prev = scene.particles.velocity.clone();
    scene
}

fn momentum<const D: usize>(s: &Solver<WendlandC2<D>, Tait, Newtonian, D>) -> SVector<f64, D> {
    let p = s.particles();
    (0..p.len()).map(|i| p.velocity[i] * p.mass[i]).sum()
}

/// Runs the stream for `t_end` and checks mass, momentum and the rigid
/// motion of every particle (tracked by id across the faces).
fn check_stream<const D: usize>(n: usize, velocity: [f64; D], t_end: f64) {
    let scene = stream::<D>(n, velocity);
    let l = n as f64 * 0.01;
    let start: Vec<SVector<f64, D>> = scene.particles.position.clone();
    let mass0: f64 = scene.particles.mass.iter().sum();
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<D>::new(0.013).unwrap(), config).unwrap();
    let m0 = momentum(&s);
    s.run_until(t_end, |_| {}).unwrap();
    let p = s.particles();
    let mass: f64 = p.mass.iter().sum();
    assert_eq!(mass, mass0, "mass");
    let m = momentum(&s);
    let scale = m0.norm();
    assert!(
        (m - m0).norm() <= 1e-12 * scale,
        "momentum {m:?} against {m0:?}"
    );
    // Every particle moved by v t, wrapped into [0, L) along each axis;
    // some crossed the faces (they started within v t of them).
    let mut crossed = 0;
    for i in 0..p.len() {
        let id = p.id[i] as usize;
        for d in 0..D {
            let moved = start[id][d] + velocity[d] * t_end;
            let want = moved.rem_euclid(l);
            let got = p.position[i][d];
            assert!(
                (got - want).abs() < 1e-9,
                "particle {id} axis {d}: at {got}, rigid motion puts it at {want}"
            );
            assert!((0.0..l).contains(&got));
            crossed += usize::from(moved >= l);
        }
    }
    assert!(crossed > 0, "no particle crossed a periodic face");
}

#[test]
fn a_stream_through_a_doubly_periodic_square_keeps_mass_momentum_and_its_particles() {
    // Mostly along y: 0.02 s carries the top rows across the y faces.
    check_stream::<2>(16, [0.1, 0.5], 0.02);
}

#[test]
fn a_stream_through_a_triply_periodic_cube_keeps_mass_momentum_and_its_particles() {
    check_stream::<3>(8, [0.1, 0.2, 0.5], 0.02);
}

/// The Taylor–Green pattern translated by `shift` (m, wrapped into the
/// square) with its velocity and density moved along.
fn translated(tg: &TaylorGreen, shift: [f64; 2]) -> Scene<2, Tait, Newtonian> {
    let mut scene = tg.build::<Newtonian>().unwrap();
    for x in scene.particles.position.iter_mut() {
        for d in 0..2 {
            x[d] = (x[d] + shift[d]).rem_euclid(tg.length);
        }
    }
    scene
}

#[test]
fn taylor_green_rates_do_not_change_when_the_pattern_crosses_the_periodic_faces() {
    // A wrong image along either axis would change the rates of the
    // particles whose support reaches across a face.
    let tg = TaylorGreen::re100(20);
    let config = SolverConfig {
        artificial_viscosity: 0.0,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let rates = |shift: [f64; 2]| {
        let s = Solver::new(
            translated(&tg, shift),
            WendlandC2::<2>::new(1.5 * tg.dx()).unwrap(),
            config.clone(),
        )
        .unwrap();
        let p = s.particles();
        let mut out = vec![(SVector::<f64, 2>::zeros(), 0.0); p.len()];
        for (i, r) in s.rates().iter().enumerate() {
            out[p.id[i] as usize] = (r.acceleration, r.density_rate);
        }
        out
    };
    let base = rates([0.0, 0.0]);
    let scale_a = base.iter().map(|r| r.0.norm()).fold(0.0, f64::max);
    let scale_r = base.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    assert!(scale_a > 1.0, "the vortex accelerates ({scale_a} m/s²)");
    for shift in [[0.37, 0.0], [0.0, 0.61], [0.23, 0.77]] {
        let moved = rates(shift);
        for (i, (a, b)) in base.iter().zip(&moved).enumerate() {
            assert!(
                (a.0 - b.0).norm() <= 1e-9 * scale_a && (a.1 - b.1).abs() <= 1e-9 * scale_r,
                "particle {i}, shift {shift:?}: {:?} against {:?}",
                b,
                a
            );
        }
    }
}

#[test]
fn taylor_green_kinetic_energy_decays_at_the_viscous_rate() {
    // Over t ∈ [0, 0.1] s, before the unshifted lattice degrades, the
    // measured decay rate −ln(E(t)/E(0))/t of 25 × 25 particles is within
    // 4 % of the analytic 4νk² = 16π²/Re = 1.579 1/s (measured: +3.3 %,
    // Wendland h = 1.5 Δx, δ = 0.1, no artificial viscosity). Without
    // the viscous term the rate would be a small fraction of it (−100 %);
    // twice the viscosity doubles it (+100 %); a square that does not wrap
    // along y would open free surfaces on the top and bottom rows and
    // reshape the flow.
    let t = 0.1;
    let (e, a) = taylor_green_energy(None, &[t])[0];
    let (rate, exact) = (-e.ln() / t, -a.ln() / t);
    let rel = rate / exact - 1.0;
    assert!(
        rel.abs() < 0.04,
        "decay rate {rate:.4} 1/s against {exact:.4} 1/s ({:+.1} %)",
        100.0 * rel
    );
}

/// E(t)/E(0) of the 25 × 25 Taylor–Green vortex at the instants `ts`,
/// against the analytic decay, with the given shifting.
fn taylor_green_energy(shifting: Option<sph::core::Shifting>, ts: &[f64]) -> Vec<(f64, f64)> {
    let tg = TaylorGreen::re100(25);
    let config = SolverConfig {
        artificial_viscosity: 0.0,
        density_diffusion: Some(0.1),
        shifting,
        threads: Some(1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(
        tg.build::<Newtonian>().unwrap(),
        WendlandC2::<2>::new(1.5 * tg.dx()).unwrap(),
        config,
    )
    .unwrap();
    let e0 = TaylorGreen::kinetic_energy(&s);
    ts.iter()
        .map(|&t| {
            s.run_until(t, |_| {}).unwrap();
            (TaylorGreen::kinetic_energy(&s) / e0, tg.energy_ratio(t))
        })
        .collect()
}

#[test]
fn taylor_green_with_the_delta_plus_shifting_keeps_the_viscous_decay() {
    // The unshifted lattice breaks up between 0.1 and 0.3 s: E/E0 falls to
    // a third of the analytic decay by 0.3 s (docs/accuracy.md). Shifting
    // with the δ+-SPH coefficient (A = 4, the largest speed: the saddle
    // points, at rest, are shifted too) keeps 25² within 5 % of it to
    // 0.5 s (measured: within 3.5 % to 1 s). Without shifting, or with
    // a broken one, the break-up misses by far more.
    use sph::core::{Shifting, ShiftingSpeed};
    let ts = [0.1, 0.2, 0.3, 0.4, 0.5];
    let delta_plus = Shifting {
        coefficient: 4.0,
        speed: ShiftingSpeed::Largest,
        ..Shifting::DEFAULT
    };
    let worst = |v: &[(f64, f64)]| {
        v.iter()
            .map(|(e, a)| (e / a - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let plus = taylor_green_energy(Some(delta_plus), &ts);
    println!("δ+ shifting, (E/E0, analytic): {plus:?}");
    assert!(worst(&plus) < 0.05, "δ+ shifting: {plus:?}");
}

fn water_builder(dx: f64, lo: [f64; 2], hi: [f64; 2]) -> (SceneBuilder<2, Tait, Newtonian>, usize) {
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, lo, hi).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    (b, water)
}

#[test]
fn a_tank_across_a_periodic_axis_is_refused_by_name_and_distance() {
    let dx = 0.01;
    // The side walls of a tank stand on the periodic x faces.
    let (mut b, water) = water_builder(dx, [-0.03, -0.03], [0.43, 0.3]);
    b.periodic_x(true);
    b.fill_box("water", water, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.4, 0.25], 3)
        .unwrap();
    match b.build().unwrap_err() {
        SceneError::WallAcrossPeriodic {
            item,
            axis,
            distance,
            min,
        } => {
            assert!(item.starts_with("tank wall 0"), "{item}");
            assert_eq!(axis, 'x');
            assert!((distance - 0.5 * dx).abs() < 1e-12, "{distance}");
            assert!((min - 2.0 * dx).abs() < 1e-12);
        }
        e => panic!("{e}"),
    }
    // The floor of a periodic vertical (y) is a wall across it.
    let (mut b, water) = water_builder(dx, [0.0, -0.03], [0.4, 0.3]);
    b.periodic([false, true]);
    b.fill_box("water", water, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.add_wall_box("floor", water, [0.0, -0.03], [0.4, 0.0])
        .unwrap();
    let e = b.build().unwrap_err();
    assert!(
        matches!(&e, SceneError::WallAcrossPeriodic { item, axis: 'y', .. } if item == "floor"),
        "{e}"
    );
    // A wall box that spans the whole period along x (a plate of a
    // periodic channel) goes on across the faces: accepted.
    let (mut b, water) = water_builder(dx, [0.0, -0.03], [0.4, 0.3]);
    b.periodic_x(true);
    b.fill_box("water", water, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.add_wall_box("floor", water, [0.0, -0.03], [0.4, 0.0])
        .unwrap();
    let scene = b.build().unwrap();
    assert_eq!(scene.periodic_wall_gap, [f64::INFINITY; 2]);
}

#[test]
fn a_periodic_axis_too_short_or_a_wall_too_near_its_faces_is_refused() {
    let dx = 0.01;
    // 5 Δx along a periodic y: below 6 Δx.
    let (mut b, water) = water_builder(dx, [0.0, 0.0], [0.2, 0.05]);
    b.periodic([true, true]);
    b.fill_box("water", water, [0.0, 0.0], [0.2, 0.05]).unwrap();
    match b.build().unwrap_err() {
        SceneError::PeriodicTooShort { axis, length, min } => {
            assert_eq!(axis, 'y');
            assert!((length - 0.05).abs() < 1e-12 && (min - 0.06).abs() < 1e-12);
        }
        e => panic!("{e}"),
    }
    // 8 Δx along y passes the builder, not a kernel of support 3 Δx.
    let (mut b, water) = water_builder(dx, [0.0, 0.0], [0.2, 0.08]);
    b.periodic([true, true]);
    b.gravity([0.0, 0.0]).unwrap();
    b.fill_box("water", water, [0.0, 0.0], [0.2, 0.08]).unwrap();
    let err = Solver::new(
        b.build().unwrap(),
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        SolverConfig::default(),
    )
    .err()
    .expect("refused");
    assert!(
        matches!(err, SolverError::InvalidConfig { name: "periodic length along y", value, .. } if (value - 0.08).abs() < 1e-12),
        "{err}"
    );
    // An obstacle 2.5 Δx from a periodic face: past the builder's 2 Δx,
    // inside a support of 3 Δx.
    let (mut b, water) = water_builder(dx, [0.0, 0.0], [0.4, 0.2]);
    b.periodic_x(true);
    b.gravity([0.0, 0.0]).unwrap();
    b.fill_box("water", water, [0.0, 0.0], [0.4, 0.05]).unwrap();
    b.add_wall_box("obstacle", water, [0.3, 0.1], [0.38, 0.15])
        .unwrap();
    let scene = b.build().unwrap();
    assert!((scene.periodic_wall_gap[0] - 0.025).abs() < 1e-12);
    let err = Solver::new(
        scene,
        WendlandC2::<2>::new(1.5 * dx).unwrap(),
        SolverConfig::default(),
    )
    .err()
    .expect("refused");
    assert!(
        matches!(err, SolverError::InvalidConfig { name: "periodic wall gap along x", value, .. } if (value - 0.025).abs() < 1e-12),
        "{err}"
    );
}
