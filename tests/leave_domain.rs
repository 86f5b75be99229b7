//! Fluid particles that leave the domain (`LeavePolicy`) and the room above
//! open tanks: a particle shot upward out of an open tank follows its
//! ballistic path, is removed at the domain's top and counted, the run goes
//! on, and the fluid mass left plus the mass removed is the initial mass; a
//! removed-mass limit stops a run with its name, the state before the step
//! kept; `stop` stops as before; removal gives the same bits on 1 and 2
//! threads and after a checkpoint resume; the builder raises an open tank's
//! domain by the stated rule and counts it in the memory estimate.

use sph::core::{
    LeavePolicy, Material, Scene, SceneBuilder, Solver, SolverConfig, SolverError,
    DEFAULT_ROOM_ABOVE,
};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;

type Tank = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

const DX: f64 = 0.01;
const G: f64 = 9.81;
/// The height shot particles start at (m), 0.1 m above the surface.
const LIFT: f64 = 0.2;

/// A water layer 0.1 m deep at rest in an open tank 0.4 × 0.3 m (3 wall
/// layers), the domain given 1 cm around it and raised by the default
/// room above; the top particles at `x` in `shots` are lifted to
/// [`LIFT`] and get the upward speed (m/s) beside it.
fn tank(shots: &[(f64, f64)]) -> (Scene<2, Tait, Newtonian>, Vec<u32>) {
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(DX, [-0.04, -0.04], [0.44, 0.31]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("layer", water, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.4, 0.3], 3)
        .unwrap();
    let mut scene = b.build().unwrap();
    let p = &mut scene.particles;
    let mut ids = Vec::new();
    for &(x, v) in shots {
        let i = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] < LIFT)
            .min_by(|&a, &b| {
                let d = |i: usize| (p.position[i][0] - x).abs() - p.position[i][1];
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        // Lifted clear of the surface (beyond the kernel's support), so
        // the water does not hold it back.
        p.position[i][1] = LIFT;
        p.velocity[i][1] = v;
        ids.push(p.id[i]);
    }
    (scene, ids)
}

fn solver(scene: Scene<2, Tait, Newtonian>, leave: LeavePolicy, threads: usize) -> Tank {
    let config = SolverConfig {
        threads: Some(threads),
        density_diffusion: Some(0.1),
        leave_domain: leave,
        ..SolverConfig::default()
    };
    Solver::new(scene, WendlandC2::<2>::new(1.5 * DX).unwrap(), config).unwrap()
}

fn fluid_mass(s: &Tank) -> f64 {
    let p = s.particles();
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.mass[i])
        .sum()
}

#[test]
fn the_domain_of_an_open_tank_reaches_half_its_height_above_it() {
    let (scene, _) = tank(&[]);
    // Particle faces from −0.03 m (the floor's three layers) to 0.3 m.
    let rule = 0.3 + DEFAULT_ROOM_ABOVE * 0.33;
    assert!(
        (scene.domain_max[1] - rule).abs() < 1e-12,
        "top {} against {rule}",
        scene.domain_max[1]
    );
    assert_eq!(
        scene.domain_min[1], -0.04,
        "the rest of the domain as given"
    );
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(DX, [-0.04, -0.04], [0.44, 0.31]).unwrap();
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Newtonian::inviscid(),
        ))
        .unwrap();
    b.fill_box("layer", w, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.add_tank("tank", w, [0.0, 0.0], [0.4, 0.3], 3).unwrap();
    let with_room = b.memory_estimate();
    let mut off = b.clone();
    off.room_above(0.0).unwrap();
    let without = off.memory_estimate();
    // The grid of the taller domain is counted: 33 rows of 1.5 Δx cells
    // to 0.465 m against 23 to 0.31 m (and 48 overburden columns each).
    let ratio = with_room.cells / without.cells;
    assert!(
        (ratio - (32.0 * 33.0 + 48.0) / (32.0 * 23.0 + 48.0)).abs() < 0.05,
        "cells {} with the room, {} without",
        with_room.cells,
        without.cells
    );
    assert_eq!(off.build().unwrap().domain_max[1], 0.31, "room 0: as given");
    assert!(b.room_above(-0.1).is_err(), "a negative room is refused");
}

#[test]
fn a_particle_shot_out_of_an_open_tank_is_removed_and_counted() {
    // Shot at 4 m/s from 0.2 m, it passes the top at 0.465 m after
    // t = (v − sqrt(v² − 2 g Δz))/g = 0.073 s (ballistic),
    // well before the 0.2 s run ends.
    let (scene, ids) = tank(&[(0.2, 4.0)]);
    let m0 = {
        let p = &scene.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.mass[i])
            .sum::<f64>()
    };
    let n0 = scene.particles.len();
    let k = scene
        .particles
        .id
        .iter()
        .position(|&k| k == ids[0])
        .unwrap();
    let m = scene.particles.mass[k];
    let top = scene.domain_max[1];
    let mut s = solver(scene, LeavePolicy::default(), 1);
    s.run_until(0.2, |_| {}).unwrap();
    assert!(
        s.time() >= 0.2 * (1.0 - 1e-12),
        "the run goes on to its end"
    );
    let r = s.removed();
    assert_eq!(r.total_count(), 1, "one particle removed");
    assert_eq!(s.particles().len(), n0 - 1, "one particle fewer");
    assert!(!s.particles().id.contains(&ids[0]), "the shot one");
    let first = r.first.as_ref().unwrap();
    assert_eq!(first.id, ids[0]);
    let dz = top - LIFT;
    let t_ballistic = (4.0 - (16.0 - 2.0 * G * dz).sqrt()) / G;
    assert!(
        (first.time - t_ballistic).abs() < 0.01,
        "removed at {} s, ballistic {t_ballistic} s",
        first.time
    );
    assert!(first.position[1] > top, "above the top when removed");
    // Bookkeeping: the particle's own mass, and left + removed = initial.
    assert_eq!(r.mass[0], m, "the removed mass is the particle's");
    let left = fluid_mass(&s);
    assert!(
        ((left + r.mass[0]) - m0).abs() <= 1e-13 * m0,
        "left {left} + removed {} against {m0}",
        r.mass[0]
    );
    assert_eq!(r.initial_mass[0], m0);
    let line = s.summary().to_string();
    assert!(line.contains("removed 1 ("), "{line}");
}

#[test]
fn the_removed_mass_limit_stops_a_run_with_its_name() {
    // One particle of 400 is 0.25 % of the water: above a limit of 0.2 %.
    let (scene, ids) = tank(&[(0.2, 4.0)]);
    let mut s = solver(
        scene,
        LeavePolicy::Remove {
            max_removed_fraction: 0.002,
        },
        1,
    );
    let e = s.run_until(0.2, |_| {}).unwrap_err();
    match &e {
        SolverError::RemovedMassLimit {
            phase,
            count,
            share_percent,
            limit_percent,
            ..
        } => {
            assert_eq!((*phase, *count), (0, 1));
            // Tiled masses: the top particle is a little lighter than the
            // mean (its hydrostatic density is the lowest).
            assert!((share_percent - 0.25).abs() < 0.005, "{share_percent}");
            assert!((limit_percent - 0.2).abs() < 1e-12);
        }
        other => panic!("expected RemovedMassLimit, got {other}"),
    }
    assert!(e.to_string().contains("removed mass limit"), "{e}");
    assert!(e.to_string().contains("solver.removed_mass_limit"), "{e}");
    // The state before the step: the particle is still there, inside.
    assert!(s.particles().id.contains(&ids[0]));
    assert_eq!(s.removed().total_count(), 0);
    assert!(s.time() < 0.2);
    // Under `stop`, the same particle stops the run as before.
    let (scene, _) = tank(&[(0.2, 4.0)]);
    let mut s = solver(scene, LeavePolicy::Stop, 1);
    let e = s.run_until(0.2, |_| {}).unwrap_err();
    assert!(matches!(e, SolverError::LeftDomain { .. }), "{e}");
    // A limit out of [0, 1] is refused by name.
    let (scene, _) = tank(&[]);
    let config = SolverConfig {
        leave_domain: LeavePolicy::Remove {
            max_removed_fraction: 1.5,
        },
        ..SolverConfig::default()
    };
    let e = Solver::new(scene, WendlandC2::<2>::new(1.5 * DX).unwrap(), config)
        .err()
        .unwrap();
    assert!(e.to_string().contains("removed_mass_limit"), "{e}");
}

fn assert_same(a: &Tank, b: &Tank, what: &str) {
    let (p, q) = (a.particles(), b.particles());
    assert_eq!(a.time().to_bits(), b.time().to_bits(), "{what}: time");
    assert_eq!(p.id, q.id, "{what}: particles and their order");
    for i in 0..p.len() {
        for d in 0..2 {
            assert_eq!(
                p.position[i][d].to_bits(),
                q.position[i][d].to_bits(),
                "{what}: x {i}"
            );
            assert_eq!(
                p.velocity[i][d].to_bits(),
                q.velocity[i][d].to_bits(),
                "{what}: v {i}"
            );
        }
        assert_eq!(
            p.density[i].to_bits(),
            q.density[i].to_bits(),
            "{what}: rho {i}"
        );
    }
    assert_eq!(a.removed(), b.removed(), "{what}: removals");
}

#[test]
fn removal_gives_the_same_bits_on_1_and_2_threads_and_after_a_resume() {
    // Three shots leave at about 0.046, 0.073 and 0.090 s (ballistic): the
    // checkpoint at 0.06 s holds one removal, the resumed run makes two.
    let shots = [(0.1, 6.0), (0.2, 4.0), (0.3, 3.4)];
    let t_end = 0.12;
    let run = |threads: usize| {
        let (scene, _) = tank(&shots);
        let mut s = solver(scene, LeavePolicy::default(), threads);
        s.run_until(t_end, |_| {}).unwrap();
        s
    };
    let one = run(1);
    assert_eq!(one.removed().total_count(), 3, "all three removed");
    let two = run(2);
    assert_same(&one, &two, "1 and 2 threads");
    let (scene, _) = tank(&shots);
    let mut first = solver(scene, LeavePolicy::default(), 2);
    // Interrupted after the step that passes 0.06 s (no shortened step).
    let stopped = first
        .run_until_break(t_end, |s| {
            if s.time() >= 0.06 {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert!(stopped.is_break(), "stopped at 0.06 s");
    assert_eq!(first.removed().total_count(), 1, "one removal before");
    let bytes = first.checkpoint_bytes();
    let (scene, _) = tank(&shots);
    let mut resumed = solver(scene, LeavePolicy::default(), 1);
    resumed.restore_from_bytes(&bytes).unwrap();
    assert_eq!(resumed.particles().len(), first.particles().len());
    assert_eq!(resumed.removed(), first.removed());
    resumed.run_until(t_end, |_| {}).unwrap();
    assert_same(&one, &resumed, "resumed from a checkpoint with a removal");
}
