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
