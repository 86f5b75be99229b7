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

#[test]
fn the_dam_break_runs_to_two_seconds() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dam_break.toml");
    let sets = [
        "parameters.dx=\"a / 8\"",
        "run.t_end=2.0",
        "run.threads=1",
        "output.frames=0",
        "output.snapshots=[]",
    ]
    .map(String::from);
    let file = SceneFile::load(&path, &sets).unwrap();
    let out = scratch("dam-break");
    let report = run(
        &file,
        &path,
        &RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("the run stopped: {e}"));
    assert!(
        report.summary.contains("simulated 2.0000 s"),
        "{}",
        report.summary
    );
    let (max, share) = removed_in_gauges(&out.join("gauges.csv"));
    assert!(
        max >= 0.0 && share <= 0.01,
        "removed {max} kg/m, {share} of the water"
    );
    assert!(report.summary.contains("removed "), "{}", report.summary);
    let _ = std::fs::remove_dir_all(&out);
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
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dualsphysics_val2d.toml");
    let sets = [
        "parameters.dx=0.04",
        "run.t_end=2.0",
        "run.threads=1",
        "output.frames=0",
        "output.snapshots=[]",
        "solver.density_limits=[0.7, 1.3]",
    ]
    .map(String::from);
    let file = SceneFile::load(&path, &sets).unwrap();
    let out = scratch("val2d");
    let report = run(
        &file,
        &path,
        &RunOptions {
            out: Some(out.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("the run stopped: {e}"));
    assert!(
        report.summary.contains("simulated 2.0000 s"),
        "{}",
        report.summary
    );
    let (max, share) = removed_in_gauges(&out.join("gauges.csv"));
    // The water over the far wall and above the raised top leaves (the
    // peer removes such particles too); most of it stays.
    assert!(
        max > 0.0 && share > 0.01 && share <= 0.03,
        "removed {max} kg/m, {share} of the water"
    );
    let _ = std::fs::remove_dir_all(&out);
}
