//! Scene files: each shipped file under `scenes/` gives the bits of the
//! program its example is (gauges CSV identical, at a small size); a run
//! stopped at 40 % and resumed from its checkpoint writes the same gauges
//! and ends in the same state as the uninterrupted run; malformed files are
//! refused with a message naming the place, never a panic.

use sph::core::{Integrator, Material, Mls, SceneBuilder, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::{Bingham, Newtonian, Rheology};
use sph::runner::Runner;
use sph::scene_file::{check, compare, compare_from, run, RunOptions, SceneFile};
use sph::scenes::{BedKind, BinghamColumn, DamBreakBed, MartinMoyce};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sph-scene-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// Runs a shipped file with `sets` (and no frames or pictures) into a
/// fresh folder; returns its gauges CSV.
fn file_gauges(name: &str, sets: &[&str]) -> String {
    let path = shipped(name);
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.push("output.frames=0".into());
    all.push("output.snapshots=[]".into());
    let file = SceneFile::load(&path, &all).unwrap();
    let out = scratch(&format!("file-{name}"));
    run(
        &file,
        &path,
        &RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let csv = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    csv
}

/// The example's run through the API, without frames or pictures; its gauges CSV.
fn api_gauges<K: Kernel<2>, R: Rheology>(
    name: &str,
    mut solver: Solver<K, Tait, R, 2>,
    t_end: f64,
) -> String {
    let out = scratch(&format!("api-{name}"));
    let mut runner = Runner::new(out.clone(), name, ((0.0, 1.0), (0.0, 1.0)));
    runner.frames = 0;
    runner.progress = false;
    runner.run(&mut solver, t_end).unwrap();
    let csv = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    csv
}

fn dam_break_config(integrator: Integrator, alpha: f64) -> SolverConfig {
    SolverConfig {
        integrator,
        cfl: 0.2,
        artificial_viscosity: alpha,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    }
}

#[test]
fn the_dam_break_files_give_the_examples_bits() {
    // examples/dam_break.rs --quick: a/12, 0.06 s.
    let a = MartinMoyce::A;
    let dx = a / 12.0;
    let scene = MartinMoyce { dx, a }.build::<Newtonian>().unwrap();
    let config = dam_break_config(Integrator::Symplectic, 0.02);
    let solver = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    assert_eq!(
        file_gauges(
            "dam_break.toml",
            &["parameters.dx=\"a / 12\"", "run.t_end=0.06"]
        ),
        api_gauges("dam_break", solver, 0.06)
    );

    // --preset dualsphysics-val2d at Δx = 0.04 m for 0.02 s.
    let (a, h, tank, top, dx) = (1.0, 2.0, 4.0, 3.0, 0.04);
    let m = 4.0 * dx;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [tank + m, top + m]).unwrap();
    let c0 = 20.0 * (9.81f64 * h).sqrt();
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::new(0.0).unwrap(),
        ))
        .unwrap();
    b.fill_box("water column", w, [0.0, 0.0], [a, h]).unwrap();
    b.add_tank("tank", w, [0.0, 0.0], [tank, top], 3).unwrap();
    b.particle_mass_rule(sph::core::ParticleMass::Rest);
    let config = SolverConfig {
        time_step_speed_factor: Some(10.0),
        diffusion_hydrostatic: sph::core::DiffusionHydrostatic::Linear,
        ..dam_break_config(Integrator::Verlet { euler_interval: 40 }, 0.02)
    };
    let kernel = WendlandC2::<2>::new(2f64.sqrt() * dx).unwrap();
    let solver = Solver::new(b.build().unwrap(), kernel, config).unwrap();
    assert_eq!(
        file_gauges(
            "dualsphysics_val2d.toml",
            &["parameters.dx=0.04", "run.t_end=0.02"]
        ),
        api_gauges("dam_break", solver, 0.02)
    );
}

fn bed_solver<R: sph::scenes::SceneRheology>(
    bed: BedKind,
) -> (Solver<WendlandC2<2>, Tait, R, 2>, f64) {
    // examples/dam_break_bed.rs --quick: Δx = bed depth / 2.
    let mut case = DamBreakBed::study(0.015);
    case.dx = 0.015 / 2.0;
    let sediment = bed != BedKind::Peo;
    case.bed = bed;
    let config = dam_break_config(Integrator::Verlet { euler_interval: 40 }, 0.02);
    let kernel = WendlandC2::<2>::new(1.5 * case.dx).unwrap();
    let s = Solver::new(case.build::<R>().unwrap(), kernel, config).unwrap();
    let s = if sediment {
        s.with_density_filter(Box::new(Mls::new(30).unwrap()))
    } else {
        s
    };
    (s, case.dx)
}

#[test]
fn the_bed_and_bingham_files_give_the_examples_bits() {
    let sets = ["parameters.dx=\"bed_depth / 2\"", "run.t_end=0.1"];
    let (s, _) = bed_solver::<Newtonian>(BedKind::Peo);
    assert_eq!(
        file_gauges("dam_break_bed.toml", &sets),
        api_gauges("dam_break_bed", s, 0.1)
    );
    let density = 1000.0 * ((0.53 * 2683.0 + 0.47 * 1000.0) / 1000.0);
    let bingham = BedKind::Sediment {
        density,
        yield_stress: 5.0,
        viscosity: 0.1,
        alpha: 1000.0,
    };
    let (s, _) = bed_solver::<Bingham>(bingham);
    assert_eq!(
        file_gauges("dam_break_bed_bingham.toml", &sets),
        api_gauges("dam_break_bed", s, 0.1)
    );
    // The frictional bed of `--bed sediment` (examples/dam_break_bed.rs).
    let sand = BedKind::Granular {
        density,
        friction_deg: 30.0,
        cohesion: 0.0,
        consistency: 0.1,
        exponent: 100.0,
        viscosity_cap: 1000.0 * 0.1,
    };
    let (s, _) = bed_solver::<sph::rheology::Viscoplastic>(sand);
    assert_eq!(
        file_gauges("dam_break_bed_sediment.toml", &sets),
        api_gauges("dam_break_bed", s, 0.1)
    );

    // examples/bingham_dam_break.rs --quick: H/12, here for 0.1 s.
    let mut case = BinghamColumn::study(0.1, 0.1);
    case.dx = 0.1 / 12.0;
    case.tank_length = case.default_tank_length();
    let config = SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.01,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let kernel = WendlandC2::<2>::new(1.5 * case.dx).unwrap();
    let s = Solver::new(case.build::<Bingham>().unwrap(), kernel, config).unwrap();
    assert_eq!(
        file_gauges(
            "bingham_dam_break.toml",
            &["parameters.dx=\"H / 12\"", "run.t_end=0.1"]
        ),
        api_gauges("bingham_dam_break", s, 0.1)
    );
}

#[test]
fn the_inclined_plane_file_gives_the_examples_bits() {
    // examples/inclined_plane.rs --slope 35, here for 0.2 s.
    let layer = sph::scenes::InclinedLayer::dry_sand(35.0);
    let config = SolverConfig {
        threads: Some(1),
        ..SolverConfig::default()
    };
    let kernel = WendlandC2::<2>::new(1.3 * layer.dx()).unwrap();
    let s = Solver::new(layer.build().unwrap(), kernel, config).unwrap();
    assert_eq!(
        file_gauges("inclined_plane.toml", &["run.t_end=0.2"]),
        api_gauges("inclined_plane", s, 0.2)
    );
}

#[test]
fn the_two_fluids_file_gives_the_examples_three_runs_and_their_isolation() {
    // examples/two_fluids_wall.rs --quick (Δx 5 mm), its three runs, 0.05 s.
    let path = shipped("two_fluids_wall.toml");
    let sets = [
        "parameters.dx=0.005",
        "run.t_end=0.05",
        "output.frames=0",
        "output.snapshots=[]",
    ]
    .map(String::from);
    let file = SceneFile::load(&path, &sets).unwrap();
    let out = scratch("file-two-fluids");
    let report = run(
        &file,
        &path,
        &RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let line = report.reference.unwrap();
    // One fixed step: each fluid's gauges are bitwise those of its solo run.
    assert!(
        line.ends_with("phase isolation (shared vs solo): water identical; mud identical"),
        "{line}"
    );
    let mut case = sph::scenes::TwoFluidsWall::study();
    case.dx = 0.005;
    let h = 1.5 * case.dx;
    let config = SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        fixed_dt: Some(case.common_time_step(h)),
        ..SolverConfig::default()
    };
    for (contents, dir) in [
        (sph::scenes::Contents::Both, out.clone()),
        (sph::scenes::Contents::WaterOnly, out.join("solo_water")),
        (sph::scenes::Contents::MudOnly, out.join("solo_mud")),
    ] {
        let s = Solver::new(
            case.with_contents(contents).build::<Bingham>().unwrap(),
            WendlandC2::<2>::new(h).unwrap(),
            config.clone(),
        )
        .unwrap();
        assert!(
            std::fs::read_to_string(dir.join("gauges.csv")).unwrap()
                == api_gauges("two_fluids_wall", s, 0.05),
            "{contents:?}: the file's run differs from the example's"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_3d_file_gives_the_dualsphysics_presets_bits() {
    // examples/dam_break_3d.rs --preset dualsphysics-dambreak3d at Δx 0.04 m, 0.02 s.
    let case = sph::scenes::DsphDamBreak3d { dx: 0.04 };
    let kernel = sph::kernels::CubicSpline::<3>::new(3f64.sqrt() * case.dx).unwrap();
    let mut s = Solver::new(
        case.build().unwrap(),
        kernel,
        sph::scenes::DsphDamBreak3d::config(),
    )
    .unwrap();
    let out = scratch("api-3d");
    let mut runner = Runner::new(out.clone(), "dam_break_3d", ((0.0, 1.0), (0.0, 1.0)));
    runner.frames = 0;
    runner.progress = false;
    runner.run(&mut s, 0.02).unwrap();
    let api = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    assert_eq!(
        file_gauges(
            "dualsphysics_dambreak3d.toml",
            &["parameters.dx=0.04", "run.t_end=0.02"]
        ),
        api
    );
}

#[test]
fn the_spheric_file_gives_the_examples_gauges() {
    // examples/dam_break_3d.rs --quick (Δx 0.08 m), here for 0.05 s: the
    // level points and the box's pressure sensors.
    use sph::scenes::SphericTest2;
    let case = SphericTest2::new(0.08);
    let config = SolverConfig {
        cfl: 0.2,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let kernel = WendlandC2::<3>::new(1.3 * case.dx).unwrap();
    let mut s = Solver::new(case.build::<Newtonian>().unwrap(), kernel, config).unwrap();
    let t_end = 0.05;
    let out = scratch("api-spheric");
    let mut runner = Runner::new(out.clone(), "dam_break_3d", ((0.0, 1.0), (0.0, 1.0)));
    runner.frames = 0;
    runner.progress = false;
    runner.level_points = SphericTest2::LEVEL_PROBES
        .iter()
        .map(|p| p.to_vec())
        .collect();
    runner.pressure_probes = SphericTest2::PRESSURE_SENSORS
        .iter()
        .map(|p| p.to_vec())
        .collect();
    runner.gauge_samples = (t_end / 2e-3f64).ceil() as usize;
    runner.run(&mut s, t_end).unwrap();
    let api = std::fs::read_to_string(out.join("gauges.csv")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    assert_eq!(
        file_gauges(
            "spheric_test2.toml",
            &["parameters.dx=0.08", "run.t_end=0.05"]
        ),
        api
    );
}

#[test]
fn a_file_run_stopped_at_40_percent_and_resumed_ends_in_the_same_bits() {
    for (name, sets) in [
        // Verlet with a moving gate; one bore instant before the stop, two
        // after it.
        (
            "dam_break_bed.toml",
            vec![
                "parameters.dx=\"bed_depth / 2\"",
                "run.t_end=0.1",
                "reference.instants=[0.02, 0.06, 0.1]",
            ],
        ),
        // Bingham, overburden and MLS.
        (
            "dam_break_bed_bingham.toml",
            vec!["parameters.dx=\"bed_depth / 2\"", "run.t_end=0.1"],
        ),
        // Symplectic.
        (
            "dam_break.toml",
            vec!["parameters.dx=\"a / 12\"", "run.t_end=0.06"],
        ),
    ] {
        let path = shipped(name);
        let mut sets: Vec<String> = sets.into_iter().map(String::from).collect();
        sets.extend(
            [
                "output.frames=10",
                "output.snapshots=[]",
                "output.checkpoint_every=0.05",
            ]
            .map(String::from),
        );
        let file = SceneFile::load(&path, &sets).unwrap();
        let t_end = file.run.t_end.clone();
        let t_end = sph::scene_file::Params::default().eval(&t_end).unwrap();
        let (whole, parts) = (
            scratch(&format!("whole-{name}")),
            scratch(&format!("parts-{name}")),
        );
        let opts = |out: &Path| RunOptions {
            out: Some(out.to_path_buf()),
            ..RunOptions::default()
        };
        let whole_report = run(&file, &path, &opts(&whole)).unwrap();
        let err = run(
            &file,
            &path,
            &RunOptions {
                stop_at: Some(0.4 * t_end),
                ..opts(&parts)
            },
        )
        .unwrap_err();
        let stopped = err
            .downcast_ref::<sph::runner::Interrupted>()
            .unwrap_or_else(|| panic!("{name}: expected an interruption, got {err}"));
        assert!(
            stopped.time >= 0.4 * t_end && stopped.time < 0.5 * t_end,
            "{name}: {stopped}"
        );
        let checkpoint = parts.join("checkpoint.ckpt");
        let resumed_report = run(
            &file,
            &path,
            &RunOptions {
                resume_from: Some(checkpoint.clone()),
                ..opts(&parts)
            },
        )
        .unwrap();
        let read = |dir: &Path, f: &str| std::fs::read(dir.join(f)).unwrap();
        assert!(
            read(&whole, "gauges.csv") == read(&parts, "gauges.csv"),
            "{name}: gauges differ"
        );
        // One VTK series, frame for frame the uninterrupted run's.
        let pvd = |dir: &Path| {
            std::fs::read_dir(dir.join("vtk"))
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .find(|f| f.ends_with(".pvd"))
                .unwrap()
        };
        let series = pvd(&whole);
        assert_eq!(series, pvd(&parts), "{name}");
        let listed = String::from_utf8(read(&whole.join("vtk"), &series)).unwrap();
        assert_eq!(listed.matches("<DataSet").count(), 11, "{name}: {listed}");
        assert!(
            read(&whole.join("vtk"), &series) == read(&parts.join("vtk"), &series),
            "{name}: the series differ"
        );
        for k in 0..11 {
            let frame = series.replace(".pvd", &format!("_{k:05}.vtu"));
            assert!(
                read(&whole.join("vtk"), &frame) == read(&parts.join("vtk"), &frame),
                "{name}: frame {k} differs"
            );
        }
        // The reference's error covers the whole run: the bore readings
        // before the checkpoint are read back from bore_front.csv.
        assert_eq!(
            whole_report.reference, resumed_report.reference,
            "{name}: reference lines differ"
        );
        if name == "dam_break_bed.toml" {
            let rows = String::from_utf8(read(&parts, "bore_front.csv")).unwrap();
            assert_eq!(rows.lines().count(), 4, "{name}: {rows}");
            assert!(read(&whole, "bore_front.csv") == read(&parts, "bore_front.csv"));
            assert!(whole_report
                .reference
                .as_ref()
                .unwrap()
                .contains("over 3 instants"));
        }
        // The final checkpoints hold the same state: equal but for the
        // wall time (bytes 40..48) and the CRC over it.
        let (a, b) = (
            read(&whole, "checkpoint.ckpt"),
            read(&parts, "checkpoint.ckpt"),
        );
        assert_eq!(a.len(), b.len());
        assert!(
            a[..40] == b[..40] && a[48..a.len() - 4] == b[48..b.len() - 4],
            "{name}: final state differs"
        );
        std::fs::remove_dir_all(&whole).unwrap();
        std::fs::remove_dir_all(&parts).unwrap();
    }
}

#[test]
fn every_shipped_file_checks() {
    for entry in std::fs::read_dir(shipped("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let file = SceneFile::load(&path, &[]).unwrap();
            let r = check(&file, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                // The inclined plane is the smallest: 80 fluid particles.
                r.particles.iter().map(|p| p.1).sum::<usize>() > 50,
                "{}",
                path.display()
            );
            assert!(
                r.first_dt.0 > 0.0 && r.estimate.0 > 100.0,
                "{}",
                path.display()
            );
        }
    }
}

/// A small valid file; `edit` replaces one line of it.
use crate::solver_section::BASE;

/// The error of `text` (parsed, then built by `check`).
fn refusal(text: &str) -> String {
    let path = Path::new("malformed.toml");
    let r = SceneFile::parse(text, path, &[]).map_err(|e| e.to_string());
    match r {
        Err(e) => e,
        Ok(file) => match check(&file, path) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted:\n{text}"),
        },
    }
}

#[test]
fn the_base_file_is_valid() {
    let file = SceneFile::parse(BASE, Path::new("base.toml"), &[]).unwrap();
    let r = check(&file, Path::new("base.toml")).unwrap();
    assert_eq!(r.particles[0].1, 200);
}

#[test]
fn malformed_files_are_refused_with_the_place_named() {
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "viscoplastic without its cap",
            BASE.replace(
                "model = \"newtonian\", viscosity = 1e-3",
                "model = \"viscoplastic\", viscosity = 0.1, exponent = 100",
            ),
            vec!["material[0]", "rheology.viscosity_cap", "missing"],
        ),
        (
            "viscoplastic criterion unknown",
            BASE.replace(
                "model = \"newtonian\", viscosity = 1e-3",
                "model = \"viscoplastic\", viscosity = 0.1, exponent = 100, viscosity_cap = 100, criterion = \"mohr\"",
            ),
            vec!["rheology.criterion", "\"coulomb\"", "\"mohr\""],
        ),
        (
            "viscoplastic friction angle out of range",
            BASE.replace(
                "model = \"newtonian\", viscosity = 1e-3",
                "model = \"viscoplastic\", viscosity = 0.1, exponent = 100, viscosity_cap = 100, friction_angle = 95",
            ),
            vec!["material[0]", "friction_angle"],
        ),
        (
            "suspension without its solid fraction",
            BASE.replace(
                "model = \"newtonian\", viscosity = 1e-3",
                "model = \"viscoplastic\", viscosity = 0.1, exponent = 100, viscosity_cap = 100, suspension_viscosity = 1e-3",
            ),
            vec!["rheology.suspension_viscosity", "solid_fraction"],
        ),
        (
            "suspension solid fraction out of range",
            BASE.replace(
                "model = \"newtonian\", viscosity = 1e-3",
                "model = \"viscoplastic\", viscosity = 0.1, exponent = 100, viscosity_cap = 100, suspension_viscosity = 1e-3, solid_fraction = 1.5",
            ),
            vec!["material[0]", "solid_fraction", "1.5"],
        ),
        (
            "bingham beside viscoplastic",
            BASE.replace(
                "[[geometry]]\nkind = \"fluid_box\"",
                "[[material]]\nname = \"sand\"\nrest_density = 1900.0\nsound_speed = 20.0\nVP\n\n[[geometry]]\nkind = \"fluid_box\"",
            )
            .replace("model = \"newtonian\", viscosity = 1e-3", "model = \"bingham\", viscosity = 0.1, yield_stress = 5")
            .replace("VP", "rheology = { model = \"viscoplastic\", viscosity = 0.1, exponent = 100, viscosity_cap = 100, friction_angle = 30 }"),
            vec!["bingham and viscoplastic"],
        ),
        (
            "periodic axis unknown",
            BASE.replace("spacing = 0.01", "spacing = 0.01\nperiodic = [\"w\"]"),
            vec!["scene.periodic", "\"w\""],
        ),
        (
            "periodic axis the dimension lacks",
            BASE.replace("spacing = 0.01", "spacing = 0.01\nperiodic = [\"x\", \"z\"]"),
            vec!["scene.periodic", "\"z\"", "2-D"],
        ),
        (
            "periodic y across the tank's floor",
            BASE.replace("spacing = 0.01", "spacing = 0.01\nperiodic = [\"y\"]")
                .replace("min = [-0.05, -0.05]", "min = [-0.05, -0.03]"),
            vec!["tank floor", "along y"],
        ),
        (
            "unknown key, misspelt",
            BASE.replace("spacing = 0.01", "spacng = 0.01"),
            vec!["line 4", "spacng", "did you mean `spacing`?"],
        ),
        (
            "wrong type",
            BASE.replace("dimension = 2", "dimension = \"two\""),
            vec!["line 3", "dimension"],
        ),
        (
            "missing value",
            BASE.replace("[run]\nt_end = 0.01\n", ""),
            vec!["missing field `run`"],
        ),
        (
            "negative spacing",
            BASE.replace("spacing = 0.01", "spacing = -0.01"),
            vec!["[scene]", "particle_spacing", "-0.01"],
        ),
        (
            "box outside the domain",
            BASE.replace("max = [0.1, 0.2]", "max = [0.1, 2.0]"),
            vec!["geometry[0] (\"column\")", "outside the domain"],
        ),
        (
            "unknown material name",
            BASE.replacen("material = \"water\"", "material = \"mud\"", 1),
            vec!["geometry[0] (\"column\").material", "\"mud\"", "water"],
        ),
        (
            "overlapping boxes",
            BASE.replace(
                "min = [0, 0]\nmax = [0.4, 0.3]",
                "min = [0.05, 0]\nmax = [0.4, 0.3]",
            ),
            vec!["geometry[1] (\"tank\")", "overlaps"],
        ),
        (
            "bad expression",
            BASE.replace("t_end = 0.01", "t_end = \"0.01 *\""),
            vec!["run.t_end", "cannot evaluate"],
        ),
        (
            "unknown parameter",
            BASE.replace("t_end = 0.01", "t_end = \"t_stop\""),
            vec!["run.t_end", "t_stop"],
        ),
        (
            "wrong vector length",
            BASE.replace("max = [0.1, 0.2]", "max = [0.1]"),
            vec!["geometry[0] (\"column\").max", "1 values for a 2-D scene"],
        ),
        (
            "negative yield stress",
            BASE.replace(
                "{ model = \"newtonian\", viscosity = 1e-3 }",
                "{ model = \"bingham\", viscosity = 1e-3, yield_stress = -5 }",
            ),
            vec!["material[0] (\"water\").rheology", "yield_stress", "-5"],
        ),
        (
            "unknown geometry kind",
            BASE.replace("kind = \"fluid_box\"", "kind = \"fluid_circle\""),
            vec!["geometry[0] (\"column\").kind", "fluid_circle"],
        ),
        (
            "unknown integrator",
            format!("{BASE}\n[solver]\nintegrator = \"rk4\"\n"),
            vec!["solver.integrator", "rk4"],
        ),
        (
            "unknown viscous step",
            format!("{BASE}\n[solver]\nviscous_step = \"semi\"\n"),
            vec!["solver.viscous_step", "\"implicit\"", "semi"],
        ),
        (
            "implicit viscous step under Verlet",
            format!("{BASE}\n[solver]\nviscous_step = \"implicit\"\nintegrator = \"verlet\"\n"),
            vec!["[solver]", "viscous_step", "Symplectic"],
        ),
        (
            "implicit viscous tolerance out of range",
            format!("{BASE}\n[solver]\nviscous_step = \"implicit\"\nviscous_tolerance = 2\n"),
            vec!["[solver]", "viscous_step.tolerance", "(0, 1)"],
        ),
        (
            "viscous tolerance without the implicit step",
            format!("{BASE}\n[solver]\nviscous_tolerance = 1e-6\n"),
            vec!["solver.viscous_tolerance", "viscous_step = \"implicit\""],
        ),
        (
            "unknown viscous form",
            format!("{BASE}\n[solver]\nviscous_step = \"implicit\"\nviscous_form = \"stress\"\n"),
            vec!["solver.viscous_form", "\"full_stress\"", "stress"],
        ),
        (
            "unknown precision",
            format!("{BASE}\n[solver]\nprecision = \"f16\"\n"),
            vec!["solver.precision", "\"f32\"", "f16"],
        ),
        (
            "band layers out of range",
            format!("{BASE}\n[solver]\nband_layers = 3\n"),
            vec!["[solver]", "band_layers", "1 or 2", "3"],
        ),
        (
            "full-stress form under the explicit step",
            format!("{BASE}\n[solver]\nviscous_form = \"full_stress\"\n"),
            vec!["[solver]", "viscous_form", "implicit"],
        ),
        (
            "CFL out of range",
            format!("{BASE}\n[solver]\ncfl = 3\n"),
            vec!["[solver]", "cfl", "(0, 1]"],
        ),
        (
            "TOML syntax",
            BASE.replace("max = [0.1, 0.2]", "max = [0.1, 0.2"),
            vec!["line 20", "missing comma"],
        ),
        (
            "a spacing that needs too much memory",
            format!(
                "{}\n[solver]\nmemory_limit = \"10MB\"\n",
                BASE.replace("spacing = 0.01", "spacing = 1e-4")
            ),
            vec![
                "geometry[0] (\"column\")",
                "memory limit set (10.0 MB)",
                "spacing of",
            ],
        ),
        (
            "empty polygon",
            BASE.replace("kind = \"fluid_box\"\nname = \"column\"\nmaterial = \"water\"\nmin = [0, 0]\nmax = [0.1, 0.2]", "kind = \"fluid_polygon\"\nname = \"column\"\nmaterial = \"water\"\nvertices = []"),
            vec!["geometry[0] (\"column\")", "not a valid polygon", "0 vertices"],
        ),
        (
            "self-intersecting polygon",
            BASE.replace("kind = \"fluid_box\"\nname = \"column\"\nmaterial = \"water\"\nmin = [0, 0]\nmax = [0.1, 0.2]", "kind = \"fluid_polygon\"\nname = \"column\"\nmaterial = \"water\"\nvertices = [[0, 0], [0.1, 0.2], [0.1, 0], [0, 0.2]]"),
            vec!["geometry[0] (\"column\")", "edges 0 and 2 intersect"],
        ),
        (
            "negative velocity scale",
            format!("{BASE}\n[output]\nvelocity_scale = -1\n"),
            vec!["output.velocity_scale", "-1"],
        ),
        (
            "GIF interval of zero",
            format!("{BASE}\n[output]\ngif_every = 0\n"),
            vec!["output.gif_every", "> 0 s"],
        ),
        (
            "a key of another kind",
            BASE.replace("max = [0.1, 0.2]", "max = [0.1, 0.2]\nlayers = 2"),
            vec!["geometry[0] (\"column\").layers", "not a key"],
        ),
    ];
    assert!(cases.len() >= 12);
    for (what, text, expected) in &cases {
        let msg = refusal(text);
        assert!(msg.starts_with("malformed.toml"), "{what}: {msg}");
        for e in expected {
            assert!(msg.contains(e), "{what}: {e:?} missing from\n{msg}");
        }
    }
}

/// Distance from `p` to the segment `ab`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
        .clamp(0.0, 1.0);
    ((p[0] - a[0] - t * ab[0]).powi(2) + (p[1] - a[1] - t * ab[1]).powi(2)).sqrt()
}

fn inside(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            c = !c;
        }
    }
    c
}

fn depth(p: [f64; 2], poly: &[[f64; 2]]) -> f64 {
    (0..poly.len())
        .map(|i| segment_distance(p, poly[i], poly[(i + 1) % poly.len()]))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_slope_scene_places_its_polygons_and_the_surge_runs_up_without_entering_the_slope() {
    let path = shipped("dam_break_slope.toml");
    let dx = 0.02;
    let reservoir = [[0.0, 0.0], [0.4, 0.0], [0.25, 0.5], [0.0, 0.5]];
    let slope = [[0.8, 0.0], [2.0, 0.0], [2.0, 0.12]];
    for boundary in ["dbc", "mdbc"] {
        let sets: Vec<String> = [
            "parameters.dx=0.02".to_string(),
            "run.t_end=0.8".to_string(),
            "output.frames=0".to_string(),
            "output.snapshots=[]".to_string(),
            format!("solver.boundary=\"{boundary}\""),
        ]
        .to_vec();
        let file = SceneFile::load(&path, &sets).unwrap();
        // The scene itself, through the API the file drives.
        let case = sph::scene_file::Case::new(&file, &path).unwrap();
        let scene = case.scene_for_tests::<Newtonian, 2>().unwrap();
        let p = &scene.particles;
        let (fluid, walls): (Vec<usize>, Vec<usize>) =
            (0..p.len()).partition(|&i| p.kind[i].is_fluid());
        let xy = |i: usize| [p.position[i][0], p.position[i][1]];
        for &i in &fluid {
            assert!(
                inside(xy(i), &reservoir),
                "fluid particle {i} at {:?} outside the reservoir",
                xy(i)
            );
            assert!(depth(xy(i), &reservoir) >= 0.5 * dx - 1e-12);
        }
        let on_slope: Vec<usize> = walls
            .iter()
            .copied()
            .filter(|&i| inside(xy(i), &slope))
            .collect();
        assert!(on_slope.len() > 100, "{} slope particles", on_slope.len());
        for &i in &on_slope {
            let d = depth(xy(i), &slope);
            assert!(
                d >= 0.5 * dx - 1e-12 && d < 3.0 * dx,
                "slope particle at depth {d}"
            );
        }
        for &i in &fluid {
            for &j in &walls {
                let d = (p.position[i] - p.position[j]).norm();
                assert!(d >= 0.5 * dx - 1e-12, "fluid {i} and wall {j} {d} m apart");
            }
        }
        // The trapezoid's area over dx², less the margin of its slanted face.
        let area = 0.5 * (0.4 + 0.25) * 0.5;
        let n = fluid.len() as f64;
        assert!(
            n > 0.9 * area / (dx * dx) && n <= area / (dx * dx),
            "{n} fluid particles"
        );

        // The run: the surge reaches the slope and climbs it, and no fluid
        // particle enters the slope's solid (deeper than dx/2 under its
        // surface), sampled every 20 steps.
        let config = SolverConfig {
            integrator: Integrator::Symplectic,
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            boundary: sph::core::BoundaryModel::parse(boundary).unwrap(),
            ..SolverConfig::default()
        };
        let kernel = WendlandC2::<2>::new(1.5 * dx).unwrap();
        let mut s = Solver::new(scene, kernel, config).unwrap();
        let (mut reach, mut deepest) = (0.0f64, 0.0f64);
        s.run_until(0.8, |s| {
            if s.steps() % 20 == 0 {
                let p = s.particles();
                for i in 0..p.len() {
                    let q = [p.position[i][0], p.position[i][1]];
                    if p.kind[i].is_fluid() && inside(q, &slope) {
                        deepest = deepest.max(depth(q, &slope));
                    }
                }
                reach = reach.max(s.phase_gauges()[0].front_x);
            }
        })
        .unwrap_or_else(|e| panic!("{boundary}: {e}"));
        assert!(
            reach > 1.4,
            "{boundary}: the front reached only x = {reach} m"
        );
        // The slanted face is a staircase of lattice points: fluid resting in
        // its notches lies up to about dx under the exact face; passing the
        // first wall layer would take it past 1.5 dx.
        eprintln!("{boundary}: front reached x = {reach:.3} m, deepest fluid {:.2} dx under the slope face", deepest / dx);
        assert!(
            deepest < 1.5 * dx,
            "{boundary}: fluid {deepest} m inside the slope"
        );
    }
}

#[test]
fn the_readme_scene_file_is_valid() {
    let readme = std::fs::read_to_string(shipped("").parent().unwrap().join("README.md")).unwrap();
    let block = readme
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a TOML block in the README");
    let path = Path::new("README.md");
    let file = SceneFile::parse(block, path, &[]).unwrap();
    let r = check(&file, path).unwrap();
    assert_eq!(r.particles[0].1, 40 * 80);
}

#[test]
fn a_failing_file_run_checkpoints_its_last_good_state() {
    // A fixed time step ten times the acoustic limit: the run goes unstable.
    let path = shipped("dam_break.toml");
    let sets: Vec<String> = [
        "parameters.dx=\"a / 12\"",
        "run.t_end=0.06",
        "output.frames=0",
        "output.snapshots=[]",
        "solver.fixed_dt=1e-3",
    ]
    .map(String::from)
    .to_vec();
    let file = SceneFile::load(&path, &sets).unwrap();
    let out = scratch("failing");
    let opts = RunOptions {
        out: Some(out.clone()),
        ..RunOptions::default()
    };
    let err = run(&file, &path, &opts).unwrap_err();
    let first = err
        .downcast_ref::<sph::core::SolverError>()
        .unwrap_or_else(|| panic!("expected a SolverError, got {err}"))
        .clone();
    assert!(out.join("dam_break_last_good_00000.vtu").exists());
    let checkpoint = out.join("checkpoint.ckpt");
    assert!(checkpoint.exists(), "no checkpoint of the last good state");
    // Resumed from it, the run fails again at the same step and time.
    let again = run(
        &file,
        &path,
        &RunOptions {
            resume_from: Some(checkpoint),
            ..opts
        },
    )
    .unwrap_err();
    let second = again
        .downcast_ref::<sph::core::SolverError>()
        .unwrap()
        .clone();
    assert_eq!(first.to_string(), second.to_string());
    std::fs::remove_dir_all(&out).unwrap();
}

/// The step count of a run summary line (`… steps N, …`).
fn summary_steps(summary: &str) -> &str {
    summary
        .split("steps ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .expect("a summary names its steps")
}

/// `compare` runs A and B over the same simulated time: with B in `f32`
/// both take the same number of steps here and both summaries name their
/// arithmetic; a B of another rheology type is refused by name, and so
/// are zero blocks.
#[test]
fn compare_times_two_variants_over_the_same_run() {
    let path = Path::new("base.toml");
    let a = SceneFile::parse(BASE, path, &[]).unwrap();
    let b = SceneFile::parse(BASE, path, &["solver.precision=\"f32\"".to_string()]).unwrap();
    let r = compare(&a, &b, path, 4).unwrap();
    assert_eq!(r.block_ratios.len(), 4);
    assert!(r.walls.iter().all(|w| *w > 0.0), "{:?}", r.walls);
    assert!(r.ratio().is_finite() && r.ratio() > 0.0);
    let [q1, med, q3] = r.quartiles();
    assert!(q1 <= med && med <= q3, "{q1} {med} {q3}");
    assert!(!r.summaries[0].contains("f32"), "{}", r.summaries[0]);
    assert!(
        r.summaries[1].contains("pair sweep in f32"),
        "{}",
        r.summaries[1]
    );
    assert_eq!(
        summary_steps(&r.summaries[0]),
        summary_steps(&r.summaries[1])
    );
    let bingham = BASE.replace(
        "rheology = { model = \"newtonian\", viscosity = 1e-3 }",
        "rheology = { model = \"bingham\", viscosity = 1e-3, yield_stress = 1.0 }",
    );
    let c = SceneFile::parse(&bingham, path, &[]).unwrap();
    let e = compare(&a, &c, path, 4).unwrap_err().to_string();
    assert!(e.contains("rheology"), "{e}");
    let e = compare(&a, &b, path, 0).unwrap_err().to_string();
    assert!(e.contains("blocks") && e.contains('0'), "{e}");
}

/// `compare` with B on fewer threads: both runs take the same steps (the
/// same bits on any thread count), each summary names its own pool's
/// threads, and the report turns the wall ratio into a parallel efficiency
/// (block by block too); with equal thread counts there is none.
#[test]
fn compare_measures_the_parallel_efficiency_of_one_scene() {
    let path = Path::new("base.toml");
    let sets = ["run.threads=2".to_string()];
    let a = SceneFile::parse(BASE, path, &sets).unwrap();
    let b = SceneFile::parse(BASE, path, &[sets[0].clone(), "run.threads=1".to_string()]).unwrap();
    let r = compare(&a, &b, path, 3).unwrap();
    assert_eq!(r.threads, [2, 1]);
    assert_eq!(
        summary_steps(&r.summaries[0]),
        summary_steps(&r.summaries[1])
    );
    assert!(r.summaries[0].ends_with("threads 2"), "{}", r.summaries[0]);
    assert!(r.summaries[1].ends_with("threads 1"), "{}", r.summaries[1]);
    let e = r.efficiency().unwrap();
    assert!((e - r.ratio() / 2.0).abs() < 1e-12 && e > 0.0, "{e}");
    assert_eq!(r.block_efficiencies().len(), 3);
    let same = compare(&a, &a, path, 2).unwrap();
    assert_eq!(same.threads, [2, 2]);
    assert!(same.efficiency().is_none() && same.block_efficiencies().is_empty());
}

/// `compare_from` continues B from a checkpoint for A's span: B starts at
/// the checkpoint's time and ends where an uninterrupted run to that time
/// plus the span ends (the same step count), and the cost ratio is that of
/// each run's own steps; a checkpoint that does not exist is refused by
/// its option's name.
#[test]
fn compare_from_a_checkpoint_times_the_late_phase_beside_the_first() {
    let path = Path::new("base.toml");
    let dir = scratch("compare-from");
    let sets = |t: &str| vec![format!("run.t_end={t}")];
    let file = SceneFile::parse(BASE, path, &sets("0.01")).unwrap();
    let err = run(
        &file,
        path,
        &RunOptions {
            out: Some(dir.clone()),
            stop_at: Some(0.005),
            ..RunOptions::default()
        },
    )
    .unwrap_err();
    let stopped = err.downcast_ref::<sph::runner::Interrupted>().unwrap().time;
    let ckpt = dir.join("checkpoint.ckpt");
    let span = 0.002;
    let a = SceneFile::parse(BASE, path, &sets(&span.to_string())).unwrap();
    let r = compare_from(&a, &a, path, 2, Some(&ckpt)).unwrap();
    assert_eq!(r.starts, [0.0, stopped]);
    assert!(r.steps.iter().all(|&n| n > 0), "{:?}", r.steps);
    assert!(r.walls.iter().all(|&w| w > 0.0), "{:?}", r.walls);
    let per = |i: usize| r.walls[i] / (r.steps[i] as f64 * r.particles[i] as f64);
    assert!((r.cost_ratio() - per(1) / per(0)).abs() < 1e-12);
    // The same steps as a straight run to the checkpoint's time + span.
    let straight = SceneFile::parse(BASE, path, &sets(&(stopped + span).to_string())).unwrap();
    let whole = run(
        &straight,
        path,
        &RunOptions {
            out: Some(dir.join("whole")),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        summary_steps(&r.summaries[1]),
        summary_steps(&whole.summary)
    );
    let e = compare_from(&a, &a, path, 2, Some(&dir.join("none.ckpt")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("--b-from") && e.contains("none.ckpt"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
