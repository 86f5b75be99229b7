//! Long runs: shipped scenes run well past their default time at a coarse
//! spacing stop only at their end or on a named limit. `dam_break.toml`,
//! the README's example extended to 2.0 s (ten times its `t_end`; it
//! stopped at 0.36 s on a splash leaving a domain 6 mm above the tank
//! before the room above open tanks), runs to its end and its gauges file
//! carries the removed mass, within the 1 % limit. The full-resolution runs
//! are in docs/long_runs.md.

use sph::scene_file::{run, RunOptions, SceneFile};
use std::path::Path;

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("sph-long-{}-{name}", std::process::id()))
}

/// The removed-mass column's largest value in a gauge file, and the
/// removed share of the phase's mass at the end (kg over kg).
fn removed_in_gauges(path: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = head
        .iter()
        .position(|h| h.starts_with("removed_mass_kg"))
        .expect("a removed-mass column");
    let mass = head.iter().position(|h| h.starts_with("mass_kg")).unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|r| {
            r.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let last = rows.last().unwrap();
    let max = rows.iter().map(|r| r[col]).fold(0.0, f64::max);
    (max, last[col] / (last[col] + last[mass]))
}

/// Runs the shipped `scene` with `sets` (one thread, no frames or
/// snapshots) to `t_end` (s), panicking on any stop; returns the largest
/// removed mass in its gauges and the removed share of the water at the
/// end.
fn runs_to_its_end(scene: &str, sets: &[&str], t_end: f64) -> (f64, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{scene}.toml"));
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.extend([
        format!("run.t_end={t_end}"),
        "run.threads=1".into(),
        "output.frames=0".into(),
        "output.snapshots=[]".into(),
    ]);
    let file = SceneFile::load(&path, &all).unwrap();
    let out = scratch(scene);
    let report = run(
        &file,
        &path,
        &RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{scene}: the run stopped: {e}"));
    assert!(
        report.summary.contains(&format!("simulated {t_end:.4} s")),
        "{scene}: {}",
        report.summary
    );
    assert!(report.summary.contains("removed "), "{}", report.summary);
    let removed = removed_in_gauges(&out.join("gauges.csv"));
    let _ = std::fs::remove_dir_all(&out);
    removed
}

#[test]
fn the_dam_break_runs_to_two_seconds() {
    let (max, share) = runs_to_its_end("dam_break", &["parameters.dx=\"a / 8\""], 2.0);
    assert!(
        max >= 0.0 && share <= 0.01,
        "removed {max} kg/m, {share} of the water"
    );
}

/// The two cheapest of the other shipped scenes at four times their
/// `t_end` (the rest are in docs/long_runs.md, at a small and at the
/// shipped spacing: one to eight minutes each on one core): the Bingham
/// dam break at H/12 to 4 s, and the inclined plane (shipped) to 4 s.
#[test]
fn the_bingham_dam_break_and_the_inclined_plane_run_four_times_their_time() {
    for (scene, sets) in [
        ("bingham_dam_break", &["parameters.dx=\"H / 12\""][..]),
        ("inclined_plane", &[][..]),
    ] {
        let (max, share) = runs_to_its_end(scene, sets, 4.0);
        assert!(
            max >= 0.0 && share <= 0.01,
            "{scene}: removed {max} kg/m, {share} of its fluid"
        );
    }
}

/// DualSPHysics' 2-D dam break (`dualsphysics_val2d.toml`: Verlet with an
/// Euler step every 40, δ = 0.1, α = 0.02, DBC, rest masses, the peer's
/// time step with its signal speed at least 10 |v|max) at Δx = 0.04 m runs
/// the peer's whole 2.0 s with every particle's density inside the peer's
/// window of 700–1300 kg/m³ (`density_limits = [0.7, 1.3]`: a density
/// outside it stops the run). With the signal speed c0 alone the run-up jet
/// at the far wall broke up at 1.51 s (670 kg/m³, then 478 kg/m³ at
/// 1.70 s), and with the 1 % removed-mass limit the run stopped on the water
/// spilled over the far wall (1.1 % removed here); docs/long_runs.md,
/// "Verlet".
#[test]
fn the_dualsphysics_2d_preset_runs_two_seconds() {
    let (max, share) = runs_to_its_end(
        "dualsphysics_val2d",
        &["parameters.dx=0.04", "solver.density_limits=[0.7, 1.3]"],
        2.0,
    );
    // The water over the far wall and above the raised top leaves (the
    // peer removes such particles too); most of it stays.
    assert!(
        max > 0.0 && share > 0.01 && share <= 0.03,
        "removed {max} kg/m, {share} of the water"
    );
}
