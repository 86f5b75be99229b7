//! The `phase-isolation` reference: after the file's (shared) run, one run
//! per fluid material with the other materials' fluid items left out (every
//! wall kept), and per phase the largest difference of its gauges between
//! the shared and its solo run. Phases kept apart by a wall must not feel
//! each other: with one fixed time step (`solver.fixed_dt`) the histories
//! are bitwise identical; with adaptive steps they differ by the step
//! sequence the other fluid imposes.
//!
//! Uses only the parent's [`SceneFile`]: the runs themselves are made by
//! the caller's [`SoloRun`].

use super::SceneFile;
use crate::core::PhaseGauges;
use crate::runner::History;
use std::path::Path;

/// How a solo run is made: the file with the other fluids left out, run
/// into the given folder, giving its summary line and its gauge history
/// (the caller's `run`, so that this file needs nothing of it).
pub(super) type SoloRun<'r> =
    dyn FnMut(&SceneFile, &Path) -> Result<(String, History), Box<dyn std::error::Error>> + 'r;

/// Fluid geometry kinds (the others are walls).
fn is_fluid(kind: &str) -> bool {
    kind == "fluid_box" || kind == "fluid_polygon"
}

/// The largest |a − b| of one gauge between two histories of `phase`, and
/// its time; samples at the same index when the sample times agree, else
/// at the nearest sample of `b`.
fn max_difference(
    a: &History,
    b: &History,
    phase: usize,
    f: fn(&PhaseGauges) -> f64,
) -> (f64, f64) {
    let same_times = a.time == b.time;
    let mut worst = (0.0, 0.0);
    for (k, (&t, g)) in a.time.iter().zip(&a.gauges).enumerate() {
        let (x, y) = (
            f(&g[phase]),
            if same_times {
                f(&b.gauges[k][phase])
            } else {
                b.at(t, phase, f)
            },
        );
        let d = if x.is_nan() && y.is_nan() {
            0.0
        } else {
            (x - y).abs()
        };
        if d > worst.0 || d.is_nan() {
            worst = (d, t);
        }
    }
    worst
}

/// Runs the solo runs of `file` into `out/solo_<material>/` through
/// `solo_run` and compares them with the shared run's `shared` history
/// (`levels` level columns in its gauges file). After a resume
/// (`resumed`) the shared history is partly read back from its gauges
/// file, so both runs are then compared at that file's 7 significant
/// digits. Returns the report's lines.
pub(super) fn phase_isolation(
    file: &SceneFile,
    resumed: bool,
    shared: &History,
    levels: usize,
    out: &Path,
    solo_run: &mut SoloRun,
) -> Result<String, Box<dyn std::error::Error>> {
    let phases = file.material.len();
    let shared = if resumed {
        History::read_gauges(&out.join("gauges.csv"), phases, levels)?
    } else {
        shared.clone()
    };
    let mut lines = vec![format!(
        "phase isolation: each fluid alone against the shared run, over {} gauge samples{}:",
        shared.time.len(),
        if resumed {
            " (compared at the gauges file's 7 digits: the run was resumed)"
        } else {
            ""
        }
    )];
    let mut short = Vec::new();
    for (phase, material) in file.material.iter().enumerate() {
        let name = &material.name;
        if !file
            .geometry
            .iter()
            .any(|g| is_fluid(&g.kind) && &g.material == name)
        {
            continue;
        }
        let dir = out.join(solo_folder(name));
        let (summary, history) = solo_run(&solo_file(file, name), &dir)?;
        let history = if resumed {
            History::read_gauges(&dir.join("gauges.csv"), phases, levels)?
        } else {
            history
        };
        let (line, brief) = phase_lines(&shared, &history, phase, name, &summary);
        lines.push(line);
        short.push(brief);
    }
    lines.push(format!(
        "phase isolation (shared vs solo): {}",
        short.join("; ")
    ));
    Ok(lines.join("\n"))
}

/// The solo file of `material`: `file` with the other materials' fluid
/// items left out (every wall kept), no reference, frame, snapshot or
/// checkpoint.
fn solo_file(file: &SceneFile, material: &str) -> SceneFile {
    let own = |kind: &str, m: &str| !is_fluid(kind) || m == material;
    let mut solo = file.clone();
    solo.geometry.retain(|g| own(&g.kind, &g.material));
    solo.reference = None;
    solo.output.frames = Some(0);
    solo.output.snapshots = Some(Vec::new());
    solo.output.checkpoint_every = None;
    solo
}

/// The folder `solo_<material>` of a solo run (the name's other
/// characters than letters and digits as `_`).
fn solo_folder(material: &str) -> String {
    format!(
        "solo_{}",
        material
            .chars()
            .map(|c| if c.is_alphanumeric() { c } else { '_' })
            .collect::<String>()
    )
}

/// The report's line of `phase` (`material`) between the `shared` and its
/// `solo` history (the solo run's `summary`), and its brief form for the
/// last line.
fn phase_lines(
    shared: &History,
    solo: &History,
    phase: usize,
    material: &str,
    summary: &str,
) -> (String, String) {
    let identical = shared.time == solo.time
        && shared.gauges.iter().zip(&solo.gauges).all(|(a, b)| {
            let (a, b) = (a[phase], b[phase]);
            [a.front_x, a.max_height, a.kinetic_energy, a.mass]
                .iter()
                .zip([b.front_x, b.max_height, b.kinetic_energy, b.mass])
                .all(|(x, y)| x.to_bits() == y.to_bits())
        });
    let front = max_difference(shared, solo, phase, |g| g.front_x);
    let height = max_difference(shared, solo, phase, |g| g.max_height);
    let energy = max_difference(shared, solo, phase, |g| g.kinetic_energy);
    let line = format!(
        "  {}: gauges identical to the solo run's: {identical}; max |Δ front| {:.3e} m (t = {:.4} s), max |Δ height| {:.3e} m (t = {:.4} s), max |Δ kinetic energy| {:.3e} J (t = {:.4} s); solo run: {}",
        material, front.0, front.1, height.0, height.1, energy.0, energy.1, summary
    );
    let brief = format!(
        "{} {}",
        material,
        if identical {
            "identical".to_string()
        } else {
            format!("front {:.2e} m, height {:.2e} m", front.0, height.0)
        }
    );
    (line, brief)
}
