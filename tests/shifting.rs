//! Particle shifting (`SolverConfig::shifting`, `sph-core/src/solver/
//! shifting_pass.rs`), tested by its consequences at small size: a tank at
//! rest stays at rest (no drift of the fluid's centre, speeds no larger than
//! without shifting, no particle through a wall, mass exact); a two-layer
//! tank keeps its phases apart; a dam break stays free of clumping with a
//! surge front no worse than without; the same bits on 1 and 2 threads and
//! across a checkpoint; bad coefficients and a halo refused by name and
//! value.

use crate::common::{assert_same_state, A};
use sph::core::{Integrator, Particles, Scene, Shifting, Solver, SolverConfig, SolverError};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::reference::martin_moyce_error;
use sph::rheology::Newtonian;
use sph::scene_file::{check, SceneFile};
use sph::scenes::{HydrostaticTank, MartinMoyce, TwoLayerTank, G};
use std::ops::ControlFlow;
use std::path::Path;

type S = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

fn config(shifting: Option<Shifting>, integrator: Integrator, threads: usize) -> SolverConfig {
    SolverConfig {
        integrator,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        threads: Some(threads),
        shifting,
        ..SolverConfig::default()
    }
}

fn solver(scene: Scene<2, Tait, Newtonian>, dx: f64, cfg: SolverConfig) -> S {
    Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), cfg).unwrap()
}

/// Moves every fluid particle by up to ±`amp` Δx along each axis (a fixed
/// pseudo-random sequence): a disordered start, so that the flow and the
/// shift both act from the first step.
fn jitter(scene: &mut Scene<2, Tait, Newtonian>, amp: f64) {
    let dx = scene.particle_spacing;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let p = &mut scene.particles;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            for d in 0..2 {
                p.position[i][d] += amp * dx * next();
            }
        }
    }
}

fn fluid_centre(p: &Particles<2>) -> [f64; 2] {
    let (mut c, mut m) = ([0.0; 2], 0.0);
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            for (d, cd) in c.iter_mut().enumerate() {
                *cd += p.mass[i] * p.position[i][d];
            }
            m += p.mass[i];
        }
    }
    c.map(|x| x / m)
}

fn fluid_mass(p: &Particles<2>) -> f64 {
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.mass[i])
        .sum()
}

/// A tank at rest, 10 particles over its 0.2 m depth, to 0.4 s (about 2.9
/// periods of its lowest sloshing mode): with shifting, the largest fluid
/// speed over the last half is no more than without (+10 %), the fluid's
/// centre of mass moves by less than 0.05 Δx from the unshifted run's, no
/// particle is beyond a wall face, and mass and count are exact; both
/// integrators.
#[test]
fn a_tank_at_rest_stays_at_rest() {
    let tank = HydrostaticTank {
        dx: 0.02,
        depth: 0.2,
        width: 0.1,
    };
    let dx = tank.dx;
    let t_end = 0.4;
    for integrator in [
        Integrator::Symplectic,
        Integrator::Verlet { euler_interval: 40 },
    ] {
        let run = |shifting: Option<Shifting>| {
            let scene = tank.build::<Newtonian>().unwrap();
            let mass = fluid_mass(&scene.particles);
            let mut s = solver(scene, dx, config(shifting, integrator, 1));
            let (mut vmax, mut outside) = (0.0f64, 0.0f64);
            s.run_until(t_end, |s| {
                let p = s.particles();
                for i in 0..p.len() {
                    if p.kind[i].is_fluid() {
                        let x = p.position[i];
                        outside = outside.max(-x[0]).max(x[0] - tank.width).max(-x[1]);
                        if s.time() > 0.5 * t_end {
                            vmax = vmax.max(p.velocity[i].norm());
                        }
                    }
                }
            })
            .unwrap();
            assert_eq!(
                fluid_mass(s.particles()).to_bits(),
                mass.to_bits(),
                "{integrator:?}: mass"
            );
            (fluid_centre(s.particles()), vmax, outside)
        };
        let (c0, v0, _) = run(None);
        let (c1, v1, out1) = run(Some(Shifting::DEFAULT));
        let drift = ((c1[0] - c0[0]).powi(2) + (c1[1] - c0[1]).powi(2)).sqrt();
        assert!(
            drift < 0.05 * dx,
            "{integrator:?}: centre of mass {c1:?} against {c0:?} unshifted ({:.3} Δx)",
            drift / dx
        );
        assert!(
            v1 <= 1.1 * v0 + 1e-4 * (G * tank.depth).sqrt(),
            "{integrator:?}: largest speed {v1:.3e} m/s shifted against {v0:.3e} unshifted"
        );
        assert!(
            out1 <= 0.0,
            "{integrator:?}: a particle {out1:e} m past a wall face"
        );
    }
}

/// A two-layer tank (heavy phase twice as dense below, 0.05 m each, Δx =
/// 5 mm) started disordered (±0.3 Δx), with strong shifting (A = 6, up to
/// 0.25 Δx a step), to 0.25 s: no particle of either phase crosses the
/// interface by more than the unshifted run's extent + 0.25 Δx, nor by more
/// than 1 Δx; each phase's count is kept.
#[test]
fn shifting_keeps_two_phases_apart() {
    let dx = 0.005;
    let strong = Shifting {
        coefficient: 6.0,
        max_shift: 0.25,
        ..Shifting::DEFAULT
    };
    let run = |shifting: Option<Shifting>| {
        let mut scene = TwoLayerTank { dx, ratio: 2.0 }
            .build::<Newtonian>()
            .unwrap();
        jitter(&mut scene, 0.3);
        let mut s = solver(scene, dx, config(shifting, Integrator::Symplectic, 1));
        // Highest heavy particle above, lowest water particle below, the
        // interface y = 0.05 m, over the run (m).
        let (mut up, mut down) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        s.run_until(0.25, |s| {
            let p = s.particles();
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    let y = p.position[i][1] - TwoLayerTank::LAYER;
                    if p.phase[i] == 1 {
                        up = up.max(y);
                    } else {
                        down = down.max(-y);
                    }
                }
            }
        })
        .unwrap();
        (up, down, s.phase_gauges()[1].particles)
    };
    let (up0, down0, n0) = run(None);
    let (up1, down1, n1) = run(Some(strong));
    assert_eq!(n0, n1);
    for (what, shifted, plain) in [("heavy above", up1, up0), ("water below", down1, down0)] {
        assert!(
            shifted <= plain + 0.25 * dx && shifted <= dx,
            "{what} the interface: {:.2} Δx shifted, {:.2} Δx unshifted",
            shifted / dx,
            plain / dx
        );
    }
}

/// Martin & Moyce at a/10 to 0.19 s (DBC): without shifting two fluid
/// particles come within 0.06 Δx of each other (pairing); with it no two
/// come closer than 0.2 Δx (and three times the unshifted closest), and the
/// surge front's error against Table 2 is within 10 % (+0.01 a) of the
/// unshifted run's.
#[test]
fn a_dam_break_with_shifting_stays_free_of_clumping() {
    let dx = A / 10.0;
    let run = |shifting: Option<Shifting>| {
        let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
        let mut s = solver(scene, dx, config(shifting, Integrator::Symplectic, 1));
        let mut front = Vec::new();
        let mut closest = f64::INFINITY;
        s.run_until(0.19, |s| {
            front.push((s.time(), s.phase_gauges()[0].front_x));
            if s.steps() % 10 == 0 {
                let p = s.particles();
                let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_fluid()).collect();
                for (k, &i) in fluid.iter().enumerate() {
                    for &j in &fluid[k + 1..] {
                        closest = closest.min((p.position[i] - p.position[j]).norm());
                    }
                }
            }
        })
        .unwrap();
        (martin_moyce_error(&front, A, G, 0.175).unwrap().0, closest)
    };
    let (e0, closest0) = run(None);
    let (e1, closest) = run(Some(Shifting::DEFAULT));
    assert!(
        closest >= 0.2 * dx && closest >= 3.0 * closest0,
        "closest fluid pair {:.3} Δx with shifting, {:.3} Δx without",
        closest / dx,
        closest0 / dx
    );
    assert!(
        e1 <= 1.1 * e0 + 0.01,
        "surge front error {e1:.4} a with shifting against {e0:.4} a without"
    );
}

/// The same bits on 1 and 2 threads, and across a checkpoint (Verlet, whose
/// previous state shifting also corrects).
#[test]
fn shifting_is_deterministic_and_resumes_from_a_checkpoint() {
    let dx = A / 10.0;
    let t_end = 0.06;
    for integrator in [
        Integrator::Symplectic,
        Integrator::Verlet { euler_interval: 40 },
    ] {
        let make = |threads| {
            let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
            solver(
                scene,
                dx,
                config(Some(Shifting::DEFAULT), integrator, threads),
            )
        };
        let mut one = make(1);
        one.run_until(t_end, |_| {}).unwrap();
        let mut two = make(2);
        two.run_until(t_end, |_| {}).unwrap();
        assert_same_state(&one, &two, &format!("{integrator:?}: 1 and 2 threads"));

        let mut first = make(1);
        let stopped = first
            .run_until_break(t_end, |s| {
                if s.time() >= 0.4 * t_end {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap();
        assert!(stopped.is_break());
        let bytes = first.checkpoint_bytes();
        let mut resumed = make(2);
        resumed.restore_from_bytes(&bytes).unwrap();
        resumed.run_until(t_end, |_| {}).unwrap();
        assert_same_state(&one, &resumed, &format!("{integrator:?}: resumed"));
    }
}

fn refusal(err: SolverError) -> (&'static str, f64) {
    match err {
        SolverError::InvalidConfig { name, value, .. } => (name, value),
        e => panic!("expected InvalidConfig, got {e}"),
    }
}

/// Coefficients out of range and a halo (a distributed run) are refused
/// with the parameter's name and value.
#[test]
fn bad_shifting_is_refused_by_name_and_value() {
    let d = Shifting::DEFAULT;
    let cases = [
        (
            Shifting {
                coefficient: 0.0,
                ..d
            },
            "shifting.coefficient",
            0.0,
        ),
        (
            Shifting {
                coefficient: 7.0,
                ..d
            },
            "shifting.coefficient",
            7.0,
        ),
        (
            Shifting {
                max_shift: 0.3,
                ..d
            },
            "shifting.max_shift",
            0.3,
        ),
        (
            Shifting {
                max_shift: -0.1,
                ..d
            },
            "shifting.max_shift",
            -0.1,
        ),
        (
            Shifting {
                surface_threshold: 0.2,
                ..d
            },
            "shifting.surface_threshold",
            0.2,
        ),
    ];
    let dx = A / 6.0;
    for (sh, name, value) in cases {
        let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
        let err = Solver::new(
            scene,
            WendlandC2::<2>::new(1.5 * dx).unwrap(),
            config(Some(sh), Integrator::Symplectic, 1),
        )
        .err()
        .expect("refused");
        assert_eq!(refusal(err), (name, value));
    }
    let nan = Shifting {
        coefficient: f64::NAN,
        ..d
    };
    let (name, value) = refusal(
        config(Some(nan), Integrator::Symplectic, 1)
            .validate()
            .unwrap_err(),
    );
    assert_eq!(name, "shifting.coefficient");
    assert!(value.is_nan());

    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    let mut s = solver(scene, dx, config(Some(d), Integrator::Symplectic, 1));
    let p = s.particles().clone();
    let n = p.len();
    let mut halo = vec![false; n];
    halo[n - 1] = true;
    let neighbours = vec![0u32; n];
    let err = s.replace_particles(p, halo, &neighbours).unwrap_err();
    assert_eq!(refusal(err), ("shifting", 2.0));
}

/// Scene files: `shifting = "fickian"` runs; an unknown scheme, a
/// coefficient out of range and a coefficient without the scheme are
/// refused with the key and the value.
#[test]
fn scene_files_take_shifting_and_refuse_it_misused() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break.toml");
    let sets = |v: &[&str]| -> Vec<String> {
        let mut s = vec!["parameters.dx=\"a / 8\"".to_string()];
        s.extend(v.iter().map(|x| x.to_string()));
        s
    };
    let file = SceneFile::load(&path, &sets(&["solver.shifting=\"fickian\""])).unwrap();
    check(&file, &path).unwrap();
    for (set, words) in [
        (
            vec!["solver.shifting=\"lind\""],
            vec!["solver.shifting", "\"lind\""],
        ),
        (
            vec![
                "solver.shifting=\"fickian\"",
                "solver.shifting_coefficient=9",
            ],
            vec!["shifting.coefficient", "9"],
        ),
        (
            vec![
                "solver.shifting=\"fickian\"",
                "solver.shifting_max_shift=0.5",
            ],
            vec!["shifting.max_shift", "0.5"],
        ),
        (
            vec!["solver.shifting_coefficient=2"],
            vec!["shifting_coefficient", "fickian"],
        ),
    ] {
        let err = match SceneFile::load(&path, &sets(&set)) {
            Err(e) => e.to_string(),
            Ok(file) => match check(&file, &path) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("{set:?}: accepted"),
            },
        };
        for w in words {
            assert!(err.contains(w), "{set:?}: {err}");
        }
    }
}
