//! Driven flows (issue 35): walls that move by a prescribed rigid motion
//! carry the water with them as the physics says they should, bit for bit
//! on any thread count and across a checkpoint; wave makers make the wave
//! asked for and the damping zone takes it out; every motion kind of the
//! scene files builds, and bad motions are refused by name.

use nalgebra::Vector2;
use sph::core::{
    AngleLaw, BoundaryModel, Material, Motion, ParticleKind, RotationMotion, SceneBuilder, Slip,
    Solver, SolverConfig,
};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scene_file::{check, SceneFile};
use sph::scenes::{wave_record, AcceleratedTank, Paddle, WaveFlume};
use std::path::Path;

type Solver2 = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

/// Water (1000 kg/m³, μ = 10⁻³ Pa·s) of sound speed `c0` (m/s).
fn add_water<const D: usize>(b: &mut SceneBuilder<D, Tait, Newtonian>, c0: f64) -> usize {
    b.add_material(Material::new(
        "water",
        Tait::new(1000.0, c0).unwrap(),
        Newtonian::new(1e-3).unwrap(),
    ))
    .unwrap()
}

/// Starts the scene's fluid in solid-body rotation `v = ω ẑ × x` (rad/s).
fn start_rotating<const D: usize>(scene: &mut sph::core::Scene<D, Tait, Newtonian>, omega: f64) {
    let p = &mut scene.particles;
    for i in 0..p.len() {
        if p.kind[i] == ParticleKind::Fluid {
            let x = p.position[i];
            p.velocity[i] = nalgebra::SVector::zeros();
            p.velocity[i][0] = -omega * x[1];
            p.velocity[i][1] = omega * x[0];
        }
    }
}

/// A turn about the z axis through the origin at `rate` (rad/s).
fn spin_about_z<const D: usize>(b: &mut SceneBuilder<D, Tait, Newtonian>, rate: f64) -> usize {
    b.add_motion(
        "spin",
        RotationMotion::new(
            nalgebra::SVector::<f64, D>::zeros(),
            [0.0, 0.0, 1.0],
            AngleLaw::Constant { rate },
        ),
    )
    .unwrap()
}

/// Rate (rad/s) and half-width (m) of the spinning tank.
const OMEGA: f64 = 2.0;
const HALF: f64 = 0.1;

/// A closed square tank of side 2 × 0.1 m, full of water, without gravity,
/// turning about its centre at 2 rad/s, its water started in the same
/// solid-body rotation `v = ω × r`; Δx = 1 cm, three wall layers, the
/// walls moving boxes.
fn spinning_tank(boundary: BoundaryModel, threads: usize) -> Solver2 {
    spinning_tank_of(boundary, threads, None)
}

/// [`spinning_tank`] with its walls moving boxes (`None`) or moving
/// polygons: rectangles `Some(k)` spacings thick, three layers inside their
/// edges.
fn spinning_tank_of(boundary: BoundaryModel, threads: usize, polygons: Option<f64>) -> Solver2 {
    let dx = 0.01;
    let w = HALF + polygons.unwrap_or(3.0) * dx;
    // Room for the corners as they turn.
    let d = (w * 2f64.sqrt() + 2.0 * dx).max(0.2);
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-d, -d], [d, d]).unwrap();
    b.gravity([0.0, 0.0]).unwrap();
    let water = add_water(&mut b, 5.0);
    b.fill_box("water", water, [-HALF, -HALF], [HALF, HALF])
        .unwrap();
    let spin = spin_about_z(&mut b, OMEGA);
    for (name, lo, hi) in [
        ("floor", [-w, -w], [w, -HALF]),
        ("roof", [-w, HALF], [w, w]),
        ("left", [-w, -HALF], [-HALF, HALF]),
        ("right", [HALF, -HALF], [w, HALF]),
    ] {
        if polygons.is_some() {
            let rectangle = [
                [lo[0], lo[1]],
                [hi[0], lo[1]],
                [hi[0], hi[1]],
                [lo[0], hi[1]],
            ];
            b.add_moving_polygon(name, water, &rectangle, 3, spin)
                .unwrap();
        } else {
            b.add_moving_box(name, water, lo, hi, spin).unwrap();
        }
    }
    let mut scene = b.build().unwrap();
    start_rotating(&mut scene, OMEGA);
    let config = SolverConfig {
        boundary,
        density_diffusion: Some(0.1),
        threads: Some(threads),
        ..SolverConfig::default()
    };
    Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap()
}

/// (RMS of |v − ω × r| over the fluid / (ω · 0.1 m), angular momentum of
/// the fluid / that of the solid-body rotation, deepest fluid particle
/// outside the turned tank (m, ≤ 0 inside)).
fn rotation_errors(s: &Solver2) -> (f64, f64, f64) {
    let p = s.particles();
    let theta = OMEGA * s.time();
    let (sn, cs) = theta.sin_cos();
    let (mut sq, mut n, mut l, mut l0, mut out) = (0.0, 0.0, 0.0, 0.0, f64::MIN);
    for i in 0..p.len() {
        if p.kind[i] != ParticleKind::Fluid {
            continue;
        }
        let x = p.position[i];
        let rigid = Vector2::new(-OMEGA * x.y, OMEGA * x.x);
        sq += (p.velocity[i] - rigid).norm_squared();
        n += 1.0;
        l += p.mass[i] * (x.x * p.velocity[i].y - x.y * p.velocity[i].x);
        l0 += p.mass[i] * OMEGA * x.norm_squared();
        // In the tank's frame.
        let body = Vector2::new(cs * x.x + sn * x.y, -sn * x.x + cs * x.y);
        out = out.max(body.x.abs().max(body.y.abs()) - HALF);
    }
    ((sq / n).sqrt() / (OMEGA * HALF), l / l0, out)
}

#[test]
fn a_spinning_tank_keeps_its_water_in_solid_body_rotation() {
    // Half a turn. The walls drive the water through the pressure and the
    // viscous terms alike; mDBC's ghost nodes turn with the walls (with
    // them left unturned, after half a turn every ghost points out of the
    // water).
    let t = 0.5 * std::f64::consts::TAU / OMEGA;
    for boundary in [
        BoundaryModel::Dbc,
        BoundaryModel::Mdbc { slip: Slip::NoSlip },
    ] {
        let mut s = spinning_tank(boundary, 2);
        s.run_until(t, |_| {}).unwrap();
        let (rms, momentum, out) = rotation_errors(&s);
        eprintln!(
            "{boundary:?}: velocity RMS {:.4} of ω R, angular momentum {:.4} of the rigid one, outermost fluid {out:.5} m outside the walls",
            rms, momentum
        );
        // Measured: DBC 0.0043 and 0.9971, mDBC 0.0135 and 0.9908; with the
        // ghosts left unturned mDBC gives 0.0365 and 0.9760 and fails both.
        assert!(rms < 0.025, "{boundary:?}: velocity RMS {rms}");
        assert!((momentum - 1.0).abs() < 0.015, "{boundary:?}: {momentum}");
        assert!(
            out < 0.0,
            "{boundary:?}: a fluid particle {out} m past a wall face"
        );
    }
}

#[test]
fn moving_polygons_turn_a_tank_as_moving_boxes_do() {
    // The same four rectangles as moving polygons: on the same lattice, so
    // DBC gives the boxes' bits. Under mDBC a polygon particle's ghost is
    // its mirror image through the nearest point of the polygon's edge, so
    // the rectangles are 6 Δx thick with three layers inside each edge:
    // the layers next to the water then mirror through the face the water
    // touches (in a rectangle 3 Δx thick the outer layer is nearer the
    // outer face and mirrors away from the water). The ghosts turn with
    // the walls and the water stays in solid-body rotation within the
    // boxes' bounds.
    let t = 0.5 * std::f64::consts::TAU / OMEGA;
    let mut boxes = spinning_tank_of(BoundaryModel::Dbc, 2, None);
    let mut polygons = spinning_tank_of(BoundaryModel::Dbc, 2, Some(3.0));
    boxes.run_until(t, |_| {}).unwrap();
    polygons.run_until(t, |_| {}).unwrap();
    assert_eq!(boxes.particles().position, polygons.particles().position);
    assert_eq!(boxes.particles().velocity, polygons.particles().velocity);
    let mut s = spinning_tank_of(BoundaryModel::Mdbc { slip: Slip::NoSlip }, 2, Some(6.0));
    s.run_until(t, |_| {}).unwrap();
    let (rms, momentum, out) = rotation_errors(&s);
    eprintln!(
        "moving polygons, mDBC: velocity RMS {rms:.4} of ω R, angular momentum {momentum:.4} of the rigid one, outermost fluid {out:.5} m"
    );
    // Measured: 0.0151 and 0.9909 (the boxes: 0.0135 and 0.9908); with
    // rectangles 3 Δx thick, 0.0222 and 0.9842, and a particle 0.3 mm
    // past a face.
    assert!(rms < 0.025, "velocity RMS {rms}");
    assert!((momentum - 1.0).abs() < 0.015, "{momentum}");
    assert!(out < 0.0, "a fluid particle {out} m past a wall face");
}

#[test]
fn a_rotating_wall_gives_the_same_bits_on_any_thread_count_and_across_a_checkpoint() {
    let mdbc = BoundaryModel::Mdbc { slip: Slip::NoSlip };
    let (t_half, t_end) = (0.1, 0.2);
    // Every run stops at t_half too (run_until shortens the step that lands
    // on it), so that the three take the same steps.
    let mut one = spinning_tank(mdbc, 1);
    one.run_until(t_half, |_| {}).unwrap();
    one.run_until(t_end, |_| {}).unwrap();
    let mut two = spinning_tank(mdbc, 2);
    two.run_until(t_half, |_| {}).unwrap();
    let bytes = two.checkpoint_bytes();
    two.run_until(t_end, |_| {}).unwrap();
    let mut resumed = spinning_tank(mdbc, 2);
    resumed.restore_from_bytes(&bytes).unwrap();
    resumed.run_until(t_end, |_| {}).unwrap();
    for (name, other) in [("2 threads", &two), ("resumed", &resumed)] {
        assert_eq!(one.steps(), other.steps(), "{name}");
        let (a, b) = (one.particles(), other.particles());
        let same = a.id == b.id
            && a.position == b.position
            && a.velocity == b.velocity
            && a.density == b.density;
        assert!(same, "{name}: the state differs from 1 thread's");
    }
    // The ghost offsets of the walls turned with them, g(t) = R(t) g(0), at
    // the time of the last force evaluation (the last step's half step).
    let fresh = spinning_tank(mdbc, 1);
    let theta = OMEGA * one.time();
    let p = one.particles();
    let mut turned = 0;
    for i in 0..p.len() {
        if p.kind[i] == ParticleKind::MovingWall {
            let id = p.id[i];
            let g0 = fresh.ghost_offset(id).unwrap();
            let g = one.ghost_offset(id).unwrap();
            if g0.norm() == 0.0 {
                continue;
            }
            let angle = (g0.x * g.y - g0.y * g.x).atan2(g0.dot(&g));
            assert!((g.norm() - g0.norm()).abs() < 1e-15, "id {id}");
            assert!(
                angle <= theta && angle > theta - 2e-3,
                "id {id}: {angle} against {theta}"
            );
            turned += 1;
        }
    }
    assert!(turned > 0);
}

#[test]
fn a_tank_under_constant_acceleration_tilts_its_surface_to_a_over_g() {
    // `AcceleratedTank`: 0.5 m of water 0.15 m deep pushed along +x at
    // 0.2 g, reached over 1 s (about one sloshing period, 0.93 s), then
    // held. In the tank's frame the surface is a plane of slope −a/g
    // (water piles up at the back); the sloshing the ramp leaves is
    // averaged out over one period from 2 s.
    let tank = AcceleratedTank::new();
    let r = tank.run(Some(2)).unwrap();
    let slope = r.mean_slope();
    eprintln!(
        "mean surface slope {slope:.4} against a/g = {:.4} ({:+.1} %), over {} samples",
        tank.expected_slope(),
        100.0 * (slope / tank.expected_slope() - 1.0),
        r.slopes.len()
    );
    // Measured: 0.2014 (+0.7 %) at h/15.
    assert!(
        (slope / tank.expected_slope() - 1.0).abs() < 0.02,
        "slope {slope}"
    );
}

/// A short piston flume at 10 particles over the depth: 3 wavelengths, the
/// last one damping (or none).
fn short_flume(damping_waves: f64) -> WaveFlume {
    WaveFlume {
        rows: 10,
        length_waves: 3.0,
        damping_waves,
        ..WaveFlume::new(Paddle::Piston)
    }
}

#[test]
fn a_piston_makes_the_wave_asked_for_and_the_damping_zone_takes_it_out() {
    let t_end = 9.0;
    let flume = short_flume(1.0);
    let r = flume.run(t_end, Some(2)).unwrap();
    let x = r.gauges[0];
    let (t0, t1) = flume.steady_window(x, t_end);
    let w = wave_record(&r.levels[0], t0, t1).unwrap();
    eprintln!("piston, h/10, gauge at {x:.3} m: {w:?} against H = 0.05 m, T = 1.2 s");
    // The issue's 5 % (the flume's numerics, KGC and α = 0, give +1 %
    // here; the solver's defaults gave −8 %).
    assert!((w.height / flume.height - 1.0).abs() < 0.05, "{w:?}");
    assert!((w.period / flume.period - 1.0).abs() < 0.02, "{w:?}");
    // Next to the end wall the damped flume is nearly still; the undamped
    // one stands at up to twice the wave height (a node-free antinode at
    // the wall).
    let end = flume.length() - 0.05;
    let undamped = short_flume(0.0);
    let mut levels = [Vec::new(), Vec::new()];
    for (k, f) in [flume, undamped].iter().enumerate() {
        let mut s = f.solver(Some(2)).unwrap();
        s.run_until(t_end, |s| {
            if s.steps() % 10 == 0 {
                levels[k].push((s.time(), s.level_at(end)));
            }
        })
        .unwrap();
    }
    let range = |l: &[(f64, f64)]| {
        let late: Vec<f64> = l.iter().filter(|p| p.0 > 6.0).map(|p| p.1).collect();
        late.iter().copied().fold(f64::MIN, f64::max)
            - late.iter().copied().fold(f64::MAX, f64::min)
    };
    let (damped, open) = (range(&levels[0]), range(&levels[1]));
    eprintln!("level range at the end wall after 6 s: damped {damped:.4} m, undamped {open:.4} m");
    assert!(damped < 0.3 * flume.height, "damped {damped}");
    assert!(open > 1.2 * flume.height, "undamped {open}");
}

/// A small valid scene file (as the scene-file tests' base) with a moving
/// box whose motion is `motion` and the `[solver]` lines `solver`.
fn motion_file(motion: &str, solver: &str) -> String {
    format!(
        r#"[scene]
name = "m"
dimension = 2
spacing = 0.01
domain = {{ min = [-0.2, -0.05], max = [0.6, 0.4] }}

[[material]]
name = "water"
rest_density = 1000.0
sound_speed = 20.0
rheology = {{ model = "newtonian", viscosity = 1e-3 }}

[[geometry]]
kind = "fluid_box"
name = "water"
material = "water"
min = [0, 0]
max = [0.4, 0.1]

[[geometry]]
kind = "wall_box"
name = "bed"
material = "water"
min = [-0.15, -0.03]
max = [0.43, 0]

[[geometry]]
kind = "moving_box"
name = "paddle"
material = "water"
min = [-0.03, 0]
max = [0, 0.2]
motion = {motion}

[solver]
{solver}

[run]
t_end = 0.01
"#
    )
}

fn checked(motion: &str, solver: &str) -> Result<(), String> {
    checked_text(&motion_file(motion, solver))
}

/// [`check`] of the scene file `text`, written beside the tables the
/// motions read.
fn checked_text(text: &str) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("sph-motions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("paddle.csv"),
        "t, x, y\n0, 0, 0\n0.5, 0.02, 0\n1, 0.0, 0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("back.csv"),
        "t, x, y\n0, 0, 0\n0.5, 0.02, 0\n0.4, 0.0, 0\n",
    )
    .unwrap();
    let path = dir.join("m.toml");
    let f = SceneFile::parse(text, &path, &[]).map_err(|e| e.to_string())?;
    check(&f, &path).map(|_| ()).map_err(|e| e.to_string())
}

#[test]
fn every_motion_kind_of_the_scene_files_builds() {
    for motion in [
        r#"{ velocity = [0.1, 0], start = 0, end = 0.5 }"#,
        r#"{ kind = "sinusoidal", amplitude = [0.02, 0], frequency = 1.0, phase = 0.5 }"#,
        r#"{ kind = "accelerated", acceleration = [1.0, 0], ramp = 0.5 }"#,
        r#"{ kind = "rotation", centre = [0, 0], rate = 0.5 }"#,
        r#"{ kind = "rotation", centre = [0, 0], angle_amplitude = 0.1, frequency = 1.0 }"#,
        r#"{ kind = "table", file = "paddle.csv" }"#,
        r#"{ kind = "piston", height = 0.02, period = 1.0, depth = 0.1, order = 2 }"#,
        r#"{ kind = "flap", height = 0.02, period = 1.0, depth = 0.1, hinge = [0, 0] }"#,
        r#"{ kind = "sequence", parts = [{ velocity = [0.1, 0], end = 0.2 }, { kind = "sinusoidal", amplitude = [0.01, 0], frequency = 2.0, start = 0.2 }] }"#,
    ] {
        checked(motion, "boundary = \"mdbc\"").unwrap_or_else(|e| panic!("{motion}: {e}"));
    }
    checked(
        "{ velocity = [0.1, 0] }",
        r#"damping = { axis = "x", start = 0.3, end = 0.4, rate = 10 }"#,
    )
    .unwrap();
}

#[test]
fn a_moving_polygon_of_a_scene_file_builds_and_a_standing_one_refuses_a_motion() {
    let text = motion_file(
        r#"{ kind = "rotation", centre = [0, 0], angle_amplitude = 0.1, frequency = 1.0 }"#,
        "boundary = \"mdbc\"",
    );
    let paddle = "kind = \"moving_box\"\nname = \"paddle\"\nmaterial = \"water\"\nmin = [-0.03, 0]\nmax = [0, 0.2]\n";
    assert!(text.contains(paddle));
    // A tapered flap: 6 cm thick at the bed, 2 cm at the top.
    let wedge = |kind: &str| {
        text.replace(
            paddle,
            &format!("kind = \"{kind}\"\nname = \"paddle\"\nmaterial = \"water\"\nvertices = [[-0.06, 0], [0, 0], [0, 0.2], [-0.02, 0.2]]\nlayers = 3\n"),
        )
    };
    checked_text(&wedge("moving_polygon")).unwrap();
    let e = checked_text(&wedge("wall_polygon")).unwrap_err();
    assert!(
        e.contains("motion: not a key of kind \"wall_polygon\""),
        "{e}"
    );
    let e = checked_text(&wedge("moving_polygon").replace("motion = ", "# motion = ")).unwrap_err();
    assert!(e.contains("motion: missing"), "{e}");
}

#[test]
fn bad_motions_and_damping_zones_are_refused_by_name() {
    for (motion, solver, expected) in [
        (
            r#"{ kind = "spin" }"#,
            "",
            "motion.kind: unknown motion \"spin\"",
        ),
        (
            r#"{ kind = "sinusoidal", velocity = [1, 0], amplitude = [0.1, 0], frequency = 1 }"#,
            "",
            "motion.velocity: not a key of motion kind \"sinusoidal\"",
        ),
        (
            r#"{ kind = "sinusoidal", amplitude = [0.1, 0], frequency = 0 }"#,
            "",
            "motion.frequency must be positive and finite (Hz), got 0",
        ),
        (
            r#"{ kind = "rotation", centre = [0, 0], rate = 1, axis = [1, 0, 0] }"#,
            "",
            "motion.axis must be along ±z in 2-D",
        ),
        (
            r#"{ kind = "rotation", centre = [0, 0], rate = 1, angle_amplitude = 0.1 }"#,
            "",
            "a rotation takes either rate (rad/s) or angle_amplitude",
        ),
        (r#"{ kind = "table", file = "none.csv" }"#, "", "none.csv"),
        (
            r#"{ kind = "table", file = "back.csv" }"#,
            "",
            "motion.table time must be strictly increasing, got 0.4",
        ),
        (
            r#"{ kind = "piston", height = 0.02, period = 1.0, depth = 0.1, order = 3 }"#,
            "",
            "motion.order: 1 or 2",
        ),
        (
            r#"{ kind = "piston", height = 0.5, period = 1.0, depth = 0.1 }"#,
            "",
            "wave_maker.height must be below the breaking limit",
        ),
        (
            r#"{ kind = "flap", height = 0.02, period = 1.0, depth = 0.1 }"#,
            "",
            "motion.hinge: missing",
        ),
        (
            r#"{ kind = "sequence", parts = [{ velocity = [0.1, 0] }, { velocity = [0.1, 0], start = 0.5 }] }"#,
            "",
            "motion.sequence end must be set for every motion but the last",
        ),
        (
            "{ velocity = [0.1, 0] }",
            r#"damping = { axis = "w", start = 0.3, end = 0.4, rate = 10 }"#,
            "solver.damping.axis: \"x\", \"y\" or \"z\", got \"w\"",
        ),
        (
            "{ velocity = [0.1, 0] }",
            r#"damping = { start = 0.3, end = 0.4, rate = 0 }"#,
            "damping.rate must be finite and > 0 (1/s), got 0",
        ),
        (
            "{ velocity = [0.1, 0] }",
            r#"damping = { axis = "z", start = 0.3, end = 0.4, rate = 1 }"#,
            "damping.axis must be an axis of the scene",
        ),
    ] {
        let e = checked(motion, solver).expect_err(motion);
        assert!(e.contains(expected), "{motion} / {solver}: {e}");
    }
}

#[test]
fn a_motion_of_ones_own_plugs_in_as_the_shipped_ones() {
    // A wall that rises at 0.1 m/s: written here as a Motion of its own.
    #[derive(Debug)]
    struct Lift;
    impl Motion<2> for Lift {
        fn pose(&self, t: f64) -> sph::core::Pose<2> {
            sph::core::Pose::translation(Vector2::new(0.0, 0.1 * t), Vector2::new(0.0, 0.1))
        }
        fn window(&self) -> (f64, Option<f64>) {
            (0.0, None)
        }
        fn check(&self) -> Result<(), sph::core::SceneError> {
            Ok(())
        }
    }
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(0.01, [0.0, 0.0], [0.2, 0.4]).unwrap();
    let water = add_water(&mut b, 10.0);
    b.gravity([0.0, 0.0]).unwrap();
    b.fill_box("water", water, [0.15, 0.0], [0.2, 0.05])
        .unwrap();
    let lift = b.add_motion("lift", Lift).unwrap();
    b.add_moving_box("gate", water, [0.05, 0.05], [0.1, 0.1], lift)
        .unwrap();
    let mut s = Solver::new(
        b.build().unwrap(),
        WendlandC2::new(0.015).unwrap(),
        SolverConfig::default(),
    )
    .unwrap();
    let gate_y = |s: &Solver2| -> (f64, f64) {
        let p = s.particles();
        let ys: Vec<f64> = (0..p.len())
            .filter(|&i| p.kind[i] == ParticleKind::MovingWall)
            .map(|i| p.position[i].y)
            .collect();
        (ys.iter().sum::<f64>() / ys.len() as f64, ys.len() as f64)
    };
    let (y0, _) = gate_y(&s);
    s.run_until(0.5, |_| {}).unwrap();
    let (y1, _) = gate_y(&s);
    assert!((y1 - y0 - 0.05).abs() < 1e-12, "{}", y1 - y0);
}

#[test]
fn the_shipped_wave_flume_files_build() {
    for name in ["wave_flume_piston.toml", "wave_flume_flap.toml"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name);
        let f = SceneFile::load(&path, &[]).unwrap();
        check(&f, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn a_tank_turning_about_its_vertical_axis_hollows_its_surface_into_the_paraboloid() {
    // 3-D: a 0.2 m square tank with 0.1 m of water turns about its vertical
    // axis at ω = 6 rad/s, its water started in the same rotation (the
    // surface flat). In solid-body rotation the surface is the paraboloid
    // z = z0 + ω² r²/(2g): at r = 0.07 m it stands 9.0 mm above the
    // centre. The surface oscillates about it (it starts flat); the mean
    // over 0.5–1.5 s is compared. mDBC: the ghosts of the walls turn.
    use nalgebra::Vector3;
    let (dx, half, depth, omega) = (0.01_f64, 0.1_f64, 0.1_f64, 6.0_f64);
    let w = half + 3.0 * dx;
    let top = 0.2;
    let mut b =
        SceneBuilder::<3, Tait, Newtonian>::new(dx, [-0.2, -0.2, -0.05], [0.2, 0.2, top + 0.05])
            .unwrap();
    let water = add_water(&mut b, 10.0);
    b.fill_box("water", water, [-half, -half, 0.0], [half, half, depth])
        .unwrap();
    let spin = spin_about_z(&mut b, omega);
    for (name, lo, hi) in [
        ("floor", [-w, -w, -3.0 * dx], [w, w, 0.0]),
        ("left", [-w, -w, 0.0], [-half, w, top]),
        ("right", [half, -w, 0.0], [w, w, top]),
        ("front", [-half, -w, 0.0], [half, -half, top]),
        ("back", [-half, half, 0.0], [half, w, top]),
    ] {
        b.add_moving_box(name, water, lo, hi, spin).unwrap();
    }
    let mut scene = b.build().unwrap();
    start_rotating(&mut scene, omega);
    let config = SolverConfig {
        boundary: BoundaryModel::Mdbc { slip: Slip::NoSlip },
        density_diffusion: Some(0.1),
        threads: Some(2),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap();
    let r = 0.07;
    let ring = [[r, 0.0], [-r, 0.0], [0.0, r], [0.0, -r]];
    let mut rises = Vec::new();
    s.run_until(1.5, |s| {
        if s.time() >= 0.5 && s.steps() % 10 == 0 {
            let centre = s.level_at_point(&Vector3::new(0.0, 0.0, 0.0));
            let rim: f64 = ring
                .iter()
                .map(|q| s.level_at_point(&Vector3::new(q[0], q[1], 0.0)))
                .sum::<f64>()
                / 4.0;
            rises.push(rim - centre);
        }
    })
    .unwrap();
    let rise = rises.iter().sum::<f64>() / rises.len() as f64;
    let expected = omega * omega * r * r / (2.0 * 9.81);
    eprintln!(
        "rise of the surface from the axis to r = {r} m: {:.2} mm against ω²r²/(2g) = {:.2} mm ({:+.1} %), {} samples",
        1e3 * rise,
        1e3 * expected,
        100.0 * (rise / expected - 1.0),
        rises.len()
    );
    assert!(
        (rise / expected - 1.0).abs() < 0.2,
        "rise {rise} m, expected {expected} m"
    );
}
