//! A distributed run on 1, 2 and 3 ranks (threads) gives the same bits as
//! the plain solver with the same cell order, loses and duplicates no
//! particle, removes and counts the particles that leave as one domain
//! does, and stops every rank when one fails or the removed-mass limit is
//! passed.

use nalgebra::{SVector, Vector2};
use sph_core::{
    BoundaryModel, CellOrder, Integrator, LinearMotion, Material, ParticleKind, Particles, Scene,
    SceneBuilder, Slip, Solver, SolverConfig,
};
use sph_eos::Tait;
use sph_kernels::WendlandC2;
use sph_mpi::{run_ranks, Comm, Distributed, DistributedError, DistributedOptions};
use sph_rheology::Newtonian;

/// A water column 0.1 × 0.2 m against the left wall of a 0.4 m tank: the
/// builder and the water's phase, for a wall to be added.
fn column_tank_2d(dx: f64) -> (SceneBuilder<2, Tait, Newtonian>, usize) {
    let m = 4.0 * dx;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [0.4 + m, 0.3 + m]).unwrap();
    let c0 = 10.0 * (2.0 * 9.81 * 0.2f64).sqrt();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", water, [0.0, 0.0], [0.1, 0.2]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.4, 0.3], 3)
        .unwrap();
    (b, water)
}

/// The column tank with a paddle.
fn dam_break_2d(dx: f64) -> Scene<2, Tait, Newtonian> {
    let (mut b, water) = column_tank_2d(dx);
    // A paddle that moves left across the tank (and across slab cuts).
    let paddle = b
        .add_motion("paddle", LinearMotion::new(0.0, Vector2::new(-0.5, 0.0)))
        .unwrap();
    b.add_moving_box("paddle", water, [0.33, 0.0], [0.35, 0.08], paddle)
        .unwrap();
    b.build().unwrap()
}

/// What the gauges read: level at x = 0.05 m, pressure at (0.05, 0.02) m,
/// and the fluid's front, top, mass, kinetic energy and count.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Gauges {
    level: f64,
    pressure: f64,
    front: f64,
    top: f64,
    mass: f64,
    energy: f64,
    particles: usize,
}

fn point<const D: usize>() -> SVector<f64, D> {
    SVector::<f64, D>::from_fn(|d, _| if d == 0 { 0.05 } else { 0.02 })
}

/// A water block 0.1 × 0.08 × 0.1 m in a 0.3 × 0.08 × 0.15 m tank.
fn dam_break_3d(dx: f64) -> Scene<3, Tait, Newtonian> {
    let m = 4.0 * dx;
    let mut b =
        SceneBuilder::<3, Tait, Newtonian>::new(dx, [-m, -m, -m], [0.3 + m, 0.08 + m, 0.15 + m])
            .unwrap();
    let c0 = 10.0 * (2.0 * 9.81 * 0.1f64).sqrt();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::inviscid(),
        ))
        .unwrap();
    b.fill_box("block", water, [0.0, 0.0, 0.0], [0.1, 0.08, 0.1])
        .unwrap();
    b.add_tank("tank", water, [0.0, 0.0, 0.0], [0.3, 0.08, 0.15], 2)
        .unwrap();
    b.build().unwrap()
}

fn config(integrator: Integrator, boundary: BoundaryModel) -> SolverConfig {
    SolverConfig {
        integrator,
        boundary,
        density_diffusion: Some(0.1),
        threads: Some(1),
        // Nothing leaves these tanks: a particle that did would be an
        // error (removal has its own tests, below).
        leave_domain: sph_core::LeavePolicy::Stop,
        ..SolverConfig::default()
    }
}

/// The plain solver's particles after `steps` steps with the driver's
/// order settings, sorted by id.
fn reference<const D: usize>(
    scene: Scene<D, Tait, Newtonian>,
    h: f64,
    mut config: SolverConfig,
    steps: usize,
) -> (Particles<D>, f64, Gauges) {
    config.cell_order = CellOrder::Id;
    config.reorder_interval = 1;
    let mut s = Solver::new(scene, WendlandC2::<D>::new(h).unwrap(), config).unwrap();
    for _ in 0..steps {
        s.step().unwrap();
    }
    let g = s.phase_gauges()[0];
    let gauges = Gauges {
        level: s.level_at(0.05),
        pressure: s.pressure_at(&point::<D>()).unwrap(),
        front: g.front_x,
        top: g.max_height,
        mass: g.mass,
        energy: g.kinetic_energy,
        particles: g.particles,
    };
    let mut p = s.particles().clone();
    let mut order: Vec<u32> = (0..p.len() as u32).collect();
    order.sort_unstable_by_key(|&i| p.id[i as usize]);
    p.permute(&order);
    (p, s.time(), gauges)
}

/// The gauges agree with one domain's: probes and maxima bit for bit, the
/// sums within 1e-14 (one domain sums in storage order, the ranks exactly).
fn assert_gauges(got: &Gauges, want: &Gauges, what: &str) {
    assert_eq!(got.level.to_bits(), want.level.to_bits(), "{what}: level");
    assert_eq!(
        got.pressure.to_bits(),
        want.pressure.to_bits(),
        "{what}: pressure"
    );
    assert_eq!(got.front.to_bits(), want.front.to_bits(), "{what}: front");
    assert_eq!(got.top.to_bits(), want.top.to_bits(), "{what}: top");
    assert_eq!(got.particles, want.particles, "{what}: count");
    assert!((got.mass / want.mass - 1.0).abs() < 1e-14, "{what}: mass");
    assert!(
        (got.energy / want.energy - 1.0).abs() < 1e-12,
        "{what}: energy"
    );
    assert!(want.energy > 0.0 && want.pressure > 0.0);
}

fn assert_same_bits<const D: usize>(a: &Particles<D>, b: &Particles<D>, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: particle count");
    assert_eq!(a.id, b.id, "{what}: ids");
    let mut moved = 0;
    for i in 0..a.len() {
        for d in 0..D {
            assert_eq!(
                a.position[i][d].to_bits(),
                b.position[i][d].to_bits(),
                "{what}: position of id {} axis {d}",
                a.id[i]
            );
            assert_eq!(
                a.velocity[i][d].to_bits(),
                b.velocity[i][d].to_bits(),
                "{what}: velocity of id {}",
                a.id[i]
            );
        }
        assert_eq!(
            a.density[i].to_bits(),
            b.density[i].to_bits(),
            "{what}: density of id {}",
            a.id[i]
        );
        assert_eq!(a.mass[i].to_bits(), b.mass[i].to_bits(), "{what}: mass");
        moved += (a.velocity[i].norm() > 1e-3) as usize;
    }
    let fluid = a.kind.iter().filter(|k| k.is_fluid()).count();
    assert!(
        moved > fluid / 2,
        "{what}: the flow moved ({moved} of {fluid} particles)"
    );
}

fn distributed<const D: usize>(
    ranks: usize,
    scene: impl Fn() -> Scene<D, Tait, Newtonian> + Sync,
    h: f64,
    config: &SolverConfig,
    options: &DistributedOptions,
    steps: usize,
) -> Vec<(Particles<D>, f64, u64, usize, u64, Gauges)> {
    run_ranks(ranks, |comm| {
        let kernel = WendlandC2::<D>::new(h).unwrap();
        let mut run =
            Distributed::new(scene(), kernel, config.clone(), None, comm, options.clone()).unwrap();
        let own0 = run.own_len();
        let mass0 = run.phase_gauges()[0].mass;
        for _ in 0..steps {
            run.step().unwrap();
        }
        let g = run.phase_gauges()[0];
        assert_eq!(g.mass.to_bits(), mass0.to_bits(), "mass conserved exactly");
        let gauges = Gauges {
            level: run.level_at(0.05),
            pressure: run.pressure_at(&point::<D>()),
            front: g.front_x,
            top: g.max_height,
            mass: g.mass,
            energy: g.kinetic_energy,
            particles: g.particles,
        };
        let state = run.global_state();
        (
            state.particles,
            run.time(),
            run.steps(),
            own0,
            run.stats().rebalances,
            gauges,
        )
    })
}

#[test]
fn two_d_dam_break_on_1_2_and_3_ranks_gives_the_plain_solvers_bits() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let steps = 120;
    for (integrator, boundary) in [
        (Integrator::Symplectic, BoundaryModel::Dbc),
        (
            Integrator::Verlet { euler_interval: 40 },
            BoundaryModel::Mdbc { slip: Slip::NoSlip },
        ),
    ] {
        let cfg = config(integrator, boundary);
        let (want, t, want_gauges) = reference(dam_break_2d(dx), h, cfg.clone(), steps);
        let options = DistributedOptions {
            check_ownership: true,
            ..DistributedOptions::default()
        };
        let mut sums = Vec::new();
        for ranks in 1..=3 {
            let what = format!("{integrator:?}, {boundary:?}, {ranks} ranks");
            let out = distributed(ranks, || dam_break_2d(dx), h, &cfg, &options, steps);
            for (p, time, n, own0, _, gauges) in &out {
                assert_eq!(*n, steps as u64);
                assert_eq!(time.to_bits(), t.to_bits(), "{what}: time");
                assert!(*own0 < want.len() || ranks == 1, "{what}: split");
                assert_same_bits(p, &want, &what);
                assert_gauges(gauges, &want_gauges, &what);
                sums.push((gauges.mass.to_bits(), gauges.energy.to_bits()));
            }
        }
        assert!(
            sums.iter().all(|s| *s == sums[0]),
            "exact sums on any ranks"
        );
    }
}

/// The 2-D dam break with a flap: a wall box hinged at its foot that
/// swings ±0.3 rad at 2 Hz (its ghost offsets turn with it under mDBC).
fn flap_tank_2d(dx: f64) -> Scene<2, Tait, Newtonian> {
    let (mut b, water) = column_tank_2d(dx);
    let flap = b
        .add_motion(
            "flap",
            sph_core::RotationMotion::new(
                Vector2::new(0.21, 0.0),
                [0.0, 0.0, 1.0],
                sph_core::AngleLaw::Sinusoidal {
                    amplitude: 0.3,
                    frequency: 2.0,
                    phase: 0.0,
                },
            ),
        )
        .unwrap();
    b.add_moving_box("flap", water, [0.2, 0.0], [0.22, 0.12], flap)
        .unwrap();
    b.build().unwrap()
}

#[test]
fn a_rotating_flap_under_mdbc_on_1_2_and_3_ranks_gives_the_plain_solvers_bits() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let steps = 120;
    let cfg = config(
        Integrator::Symplectic,
        BoundaryModel::Mdbc { slip: Slip::NoSlip },
    );
    let (want, t, want_gauges) = reference(flap_tank_2d(dx), h, cfg.clone(), steps);
    let options = DistributedOptions {
        check_ownership: true,
        ..DistributedOptions::default()
    };
    for ranks in 1..=3 {
        let what = format!("flap, {ranks} ranks");
        let out = distributed(ranks, || flap_tank_2d(dx), h, &cfg, &options, steps);
        for (p, time, _, _, _, gauges) in &out {
            assert_eq!(time.to_bits(), t.to_bits(), "{what}: time");
            assert_same_bits(p, &want, &what);
            assert_gauges(gauges, &want_gauges, &what);
        }
    }
}

#[test]
fn three_d_dam_break_on_2_and_3_ranks_gives_the_plain_solvers_bits() {
    let dx = 0.01;
    let h = 3f64.sqrt() * dx;
    let steps = 40;
    let cfg = config(Integrator::Symplectic, BoundaryModel::Dbc);
    let (want, t, want_gauges) = reference(dam_break_3d(dx), h, cfg.clone(), steps);
    let options = DistributedOptions {
        check_ownership: true,
        ..DistributedOptions::default()
    };
    for ranks in [2, 3] {
        let out = distributed(ranks, || dam_break_3d(dx), h, &cfg, &options, steps);
        for (p, time, .., gauges) in &out {
            assert_eq!(time.to_bits(), t.to_bits());
            assert_same_bits(p, &want, &format!("3-D, {ranks} ranks"));
            assert_gauges(gauges, &want_gauges, &format!("3-D, {ranks} ranks"));
        }
    }
}

#[test]
fn a_halo_narrower_than_the_steps_reach_changes_the_bits() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let steps = 60;
    let cfg = config(Integrator::Symplectic, BoundaryModel::Dbc);
    let (want, ..) = reference(dam_break_2d(dx), h, cfg.clone(), steps);
    let options = DistributedOptions {
        halo_width: Some(2.0 * h),
        ..DistributedOptions::default()
    };
    let out = distributed(2, || dam_break_2d(dx), h, &cfg, &options, steps);
    let p = &out[0].0;
    let differ = (0..p.len())
        .filter(|&i| p.position[i] != want.position[i])
        .count();
    assert!(
        differ > 0,
        "one support radius of halo for two evaluations shows"
    );
}

#[test]
fn re_cut_slabs_follow_the_flow_and_keep_the_bits() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let steps = 150;
    let cfg = config(Integrator::Symplectic, BoundaryModel::Dbc);
    let (want, _, want_gauges) = reference(dam_break_2d(dx), h, cfg.clone(), steps);
    let options = DistributedOptions {
        check_ownership: true,
        rebalance_interval: 5,
        imbalance: 0.0,
        ..DistributedOptions::default()
    };
    let out = distributed(3, || dam_break_2d(dx), h, &cfg, &options, steps);
    for (p, _, _, _, rebalances, gauges) in &out {
        assert!(*rebalances > 0, "the slabs were cut again");
        assert_same_bits(p, &want, "3 ranks, re-cut every 5 steps");
        assert_gauges(gauges, &want_gauges, "3 ranks, re-cut");
    }
}

#[test]
fn a_blow_up_on_one_rank_stops_every_rank_with_its_last_good_state() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let dir = std::env::temp_dir().join(format!("sph-mpi-blow-up-{}", std::process::id()));
    let options = DistributedOptions {
        failure_dir: Some(dir.clone()),
        ..DistributedOptions::default()
    };
    let cfg = config(Integrator::Symplectic, BoundaryModel::Dbc);
    let out = run_ranks(3, |comm| {
        let kernel = WendlandC2::<2>::new(h).unwrap();
        let rank = comm.rank();
        let mut run = Distributed::new(
            dam_break_2d(dx),
            kernel,
            cfg.clone(),
            None,
            comm,
            options.clone(),
        )
        .unwrap();
        for _ in 0..10 {
            run.step().unwrap();
        }
        // The fluid particle of highest id sits at the column's top right,
        // owned by a rank to the left of the last.
        let id = (0..run.total() as u32)
            .filter(|&i| {
                let s = run.global_state();
                s.particles.kind[i as usize].is_fluid()
            })
            .max()
            .unwrap();
        let owner = run.set_velocity(id, SVector::<f64, 2>::new(f64::NAN, 0.0));
        let own = run.own_len();
        (rank, owner, own, run.step(), run.steps())
    });
    let failing: Vec<usize> = out.iter().filter(|o| o.1).map(|o| o.0).collect();
    assert_eq!(failing.len(), 1);
    for (_, _, own, result, steps) in &out {
        assert_eq!(*steps, 10, "no rank took the failed step");
        match result {
            Err(DistributedError::Stopped {
                step,
                rank,
                message,
                ..
            }) => {
                assert_eq!(*step, 10);
                assert_eq!(*rank, failing[0]);
                assert!(
                    message.contains("non-finite") || message.contains("NaN"),
                    "{message}"
                );
            }
            other => panic!("expected a stop, got {other:?}"),
        }
        assert!(*own > 0);
    }
    let pvtu = std::fs::read_to_string(dir.join("last_good.pvtu")).unwrap();
    for r in 0..3 {
        let piece = format!("last_good_{r:04}.vtu");
        assert!(pvtu.contains(&piece));
        assert!(dir.join(&piece).is_file());
    }
    std::fs::remove_dir_all(&dir).ok();
    let _ = Vector2::<f64>::zeros();
}

#[test]
fn a_moving_wall_that_crosses_a_cut_changes_rank_and_keeps_the_bits() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let steps = 100;
    // Where the two slabs of the plain scene meet, then a paddle in the
    // air above the column that straddles the cut and moves across it.
    let cut = {
        let s = dam_break_2d(dx);
        let coords: Vec<f64> = s.particles.position.iter().map(|x| x[0]).collect();
        sph_mpi::Slabs::balanced(0, 2, &coords).cuts[0]
    };
    let scene = || {
        let mut s = dam_break_2d(dx);
        let lo = cut - 0.0205;
        let motion = s.motions.len() as u16;
        s.motions.push(std::sync::Arc::new(LinearMotion::new(
            0.0,
            Vector2::new(8.0, 0.0),
        )));
        s.motion_names.push("flyer".into());
        let wall = s.particles.kind.iter().position(|k| !k.is_fluid()).unwrap();
        let (rho, mass, phase) = (
            s.particles.density[wall],
            s.particles.mass[wall],
            s.particles.phase[wall],
        );
        for i in 0..3 {
            for j in 0..2 {
                let x = Vector2::new(lo + i as f64 * dx, 0.26 + j as f64 * dx);
                s.particles
                    .push(x, rho, mass, phase, ParticleKind::MovingWall, motion);
            }
        }
        s
    };
    let cfg = config(Integrator::Symplectic, BoundaryModel::Dbc);
    let (want, ..) = reference(scene(), h, cfg.clone(), steps);
    let flyers: Vec<u32> = (0..want.len())
        .filter(|&i| want.motion[i] as usize == 1)
        .map(|i| want.id[i])
        .collect();
    assert!(!flyers.is_empty());
    let options = DistributedOptions {
        check_ownership: true,
        ..DistributedOptions::default()
    };
    let out = run_ranks(2, |comm| {
        let kernel = WendlandC2::<2>::new(h).unwrap();
        let mut run =
            Distributed::new(scene(), kernel, cfg.clone(), None, comm, options.clone()).unwrap();
        let owned = |run: &Distributed<_, _, _, _, 2>| -> Vec<u32> {
            let s = run.solver();
            let p = s.particles();
            (0..p.len())
                .filter(|&i| !s.halo()[i] && p.motion[i] as usize == 1)
                .map(|i| p.id[i])
                .collect()
        };
        let before = owned(&run);
        for _ in 0..steps {
            run.step().unwrap();
        }
        let after = owned(&run);
        (before, after, run.global_state().particles)
    });
    // Some flyer particles started on rank 0 and ended on rank 1.
    let crossed = out[0].0.iter().filter(|id| out[1].1.contains(id)).count();
    assert!(crossed > 0, "a moving-wall particle changed rank");
    for (_, _, p) in &out {
        assert_same_bits(p, &want, "2 ranks, a moving wall across the cut");
    }
}

/// A water layer 0.1 m deep at rest in an open 0.4 × 0.3 m tank (the
/// builder's room above raises the domain's top to 0.45 m + 4 dx), with the
/// top particles nearest x = 0.05, 0.2 and 0.35 m lifted to 0.2 m and shot
/// upward at 3.0, 3.5 and 3.0 m/s: the two at 3.0 m/s leave the top in the
/// same step from the two ends of the tank (different ranks), the middle
/// one earlier; their masses are 1.01, 1.05 and 1.04 times the others'.
/// Returns the scene and the shot ids.
fn shot_tank(dx: f64) -> (Scene<2, Tait, Newtonian>, Vec<u32>) {
    let m = 4.0 * dx;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [0.4 + m, 0.3 + m]).unwrap();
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
    for (x, v, f) in [(0.05, 3.0, 1.01), (0.2, 3.5, 1.05), (0.35, 3.0, 1.04)] {
        let i = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] < 0.15)
            .min_by(|&a, &b| {
                let d = |i: usize| (p.position[i][0] - x).abs() - p.position[i][1];
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        p.position[i][1] = 0.2;
        p.velocity[i][1] = v;
        // Masses of their own, so that the order of the removed-mass sum
        // shows in its bits (it does for these: the ballistic shots do not
        // feel their mass).
        p.mass[i] *= f;
        ids.push(p.id[i]);
    }
    (scene, ids)
}

/// The shot tank distributed over `comm` (h = 1.5 dx).
fn shot_run<C: Comm>(
    comm: C,
    dx: f64,
    cfg: &SolverConfig,
    options: DistributedOptions,
) -> Distributed<WendlandC2<2>, Tait, Newtonian, C, 2> {
    let kernel = WendlandC2::<2>::new(1.5 * dx).unwrap();
    Distributed::new(shot_tank(dx).0, kernel, cfg.clone(), None, comm, options).unwrap()
}

/// The shot tank on one domain with the driver's order settings.
fn shot_plain(dx: f64, cfg: &SolverConfig) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    let mut plain = cfg.clone();
    plain.cell_order = CellOrder::Id;
    plain.reorder_interval = 1;
    let kernel = WendlandC2::<2>::new(1.5 * dx).unwrap();
    Solver::new(shot_tank(dx).0, kernel, plain).unwrap()
}

fn removal(limit: f64) -> SolverConfig {
    SolverConfig {
        leave_domain: sph_core::LeavePolicy::Remove {
            max_removed_fraction: limit,
        },
        ..config(Integrator::Symplectic, BoundaryModel::Dbc)
    }
}

#[test]
fn particles_that_leave_are_removed_and_counted_as_on_one_domain() {
    let dx = 0.01;
    let steps = 900;
    for integrator in [
        Integrator::Symplectic,
        Integrator::Verlet { euler_interval: 40 },
    ] {
        let cfg = SolverConfig {
            integrator,
            ..removal(0.01)
        };
        let shot = shot_tank(dx).1;
        let mut s = shot_plain(dx, &cfg);
        let mut counts = Vec::new();
        for _ in 0..steps {
            s.step().unwrap();
            let c = s.removed().total_count();
            if counts.last().map_or(c > 0, |&l| c != l) {
                counts.push(c);
            }
        }
        assert_eq!(counts, [1, 3], "{integrator:?}: one shot, then two at once");
        let want_removed = s.removed().clone();
        assert_eq!(
            want_removed.total_count(),
            3,
            "{integrator:?}: the three shots left"
        );
        let mut want = s.particles().clone();
        let mut order: Vec<u32> = (0..want.len() as u32).collect();
        order.sort_unstable_by_key(|&i| want.id[i as usize]);
        want.permute(&order);
        for id in &shot {
            assert!(!want.id.contains(id), "{integrator:?}: shot {id} removed");
        }
        let options = DistributedOptions {
            check_ownership: true,
            ..DistributedOptions::default()
        };
        for ranks in 1..=3 {
            let what = format!("{integrator:?}, {ranks} ranks");
            let out = run_ranks(ranks, |comm| {
                let mut run = shot_run(comm, dx, &cfg, options.clone());
                for _ in 0..steps {
                    run.step().unwrap();
                }
                let total = run.total();
                (run.global_state().particles, run.removed().clone(), total)
            });
            for (p, removed, total) in &out {
                assert_eq!(*total, want.len(), "{what}: count");
                assert_eq!(removed.count, want_removed.count, "{what}: removed count");
                assert_eq!(
                    removed.mass[0].to_bits(),
                    want_removed.mass[0].to_bits(),
                    "{what}: removed mass"
                );
                let (a, b) = (
                    removed.first.as_ref().unwrap(),
                    want_removed.first.as_ref().unwrap(),
                );
                assert_eq!((a.id, a.step), (b.id, b.step), "{what}: first removal");
                assert_eq!(
                    a.time.to_bits(),
                    b.time.to_bits(),
                    "{what}: first removal time"
                );
                assert_eq!(a.position, b.position, "{what}: first removal position");
                assert_same_bits(p, &want, &what);
            }
        }
    }
}

#[test]
fn the_removed_mass_limit_stops_every_rank_at_one_domains_step() {
    let dx = 0.01;
    // One particle is a quarter of a percent of the layer's 400: the first
    // shot passes, the pair that leaves together passes 0.5 %.
    let cfg = removal(0.004);
    let mut s = shot_plain(dx, &cfg);
    let stop = loop {
        if let Err(e) = s.step() {
            break (s.steps(), e.to_string());
        }
        assert!(s.steps() < 2000, "the limit stops the run");
    };
    assert_eq!(s.removed().total_count(), 1, "the first shot was removed");
    assert!(stop.1.contains("removed_mass_limit"), "{}", stop.1);
    let out = run_ranks(2, |comm| {
        let mut run = shot_run(comm, dx, &cfg, DistributedOptions::default());
        loop {
            if let Err(e) = run.step() {
                break (run.steps(), e, run.removed().total_count());
            }
        }
    });
    for (steps, e, removed) in &out {
        assert_eq!(*steps, stop.0, "stopped before the same step");
        assert_eq!(*removed, 1);
        match e {
            DistributedError::Stopped { step, message, .. } => {
                assert_eq!(*step, stop.0);
                assert_eq!(*message, stop.1, "one domain's message");
            }
            other => panic!("expected a stop, got {other:?}"),
        }
    }
}
