//! The validation report: every scene with a reference at several
//! resolutions, plus the option variants that cost or buy accuracy.
//!
//! [`write_report`] runs the cases and writes, into
//! [`ValidationOptions::out`]:
//!
//! - `validation.md`: per case, a table of the runs (variant, resolution,
//!   particles, steps, wall time, ns per particle and step, error), the
//!   definition of its error and the observed order of convergence (the
//!   least-squares slope of log(error) against log(Δx)); the long-mode
//!   stability table of two-layer tanks at rest; notes (floor gaps, peaks,
//!   self-convergence, runs that stopped);
//! - `validation.csv`: one line per run,
//!   `case,variant,resolution,dx_m,particles,steps,wall_s,ns_per_particle_step,error`;
//! - `validation_<case>.png`: error against wall time, log–log, per case,
//!   and `validation_lobovsky_sensor1_series.png`, the simulated pressure
//!   at Lobovsky's sensor 1 against the measured one.
//!
//! The cases: `hydrostatic`, `poiseuille`, `couette`,
//! `bingham_poiseuille`, `martin_moyce`, `stoker_wet_bed`,
//! `lobovsky_sensor1`, `bingham_runout`, `granular_slope`,
//! `granular_collapse`, `taylor_green`, `wave_flume` and `stability`. The solvers step
//! on rayon's global pool; progress goes to stdout.
//!
//! The `validate` example writes it:
//!
//! ```text
//! cargo run --release --example validate              # full report into docs/
//! cargo run --release --example validate -- --quick   # coarse smoke run into out/validate
//! cargo run --release --example validate -- --quick --only couette,stability
//! ```

mod bingham;
mod channels;
mod granular;
mod hydrostatic;
mod lobovsky;
mod martin_moyce;
mod stability;
mod stoker;
mod taylor_green;
mod wave_flume;

use crate::core::{BoundaryModel, Precision, Scene, Slip, Solver, SolverConfig, SolverError};
use crate::eos::Tait;
use crate::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use crate::kernels::Kernel;
use crate::rheology::Rheology;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

type BoxErr = Box<dyn std::error::Error>;

/// What [`write_report`] runs and where it writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ValidationOptions {
    /// Coarse resolutions and short runs (a smoke run for CI) instead of
    /// the full series.
    pub quick: bool,
    /// Folder of `validation.md`, `validation.csv` and the plots (created
    /// if missing).
    pub out: PathBuf,
    /// Names of the cases to run (see the [module docs](self)); empty
    /// runs them all.
    pub only: Vec<String>,
    /// The arithmetic of every run's pair sweep
    /// ([`Precision::F64`](crate::core::Precision) for the report in
    /// `docs/`). The granular cases build their solvers through their
    /// scenes and stay in `f64`.
    pub precision: Precision,
}

thread_local! {
    /// The precision of the report being written on this thread (set by
    /// [`write_report`] for its duration, read by [`new_solver`]).
    static PRECISION: std::cell::Cell<Precision> = const { std::cell::Cell::new(Precision::F64) };
}

/// `Solver::new` with the report's precision in `config`.
fn new_solver<K: Kernel<D>, E: crate::eos::Eos, R: Rheology, const D: usize>(
    scene: Scene<D, E, R>,
    kernel: K,
    config: SolverConfig,
) -> Result<Solver<K, E, R, D>, SolverError> {
    let precision = PRECISION.with(std::cell::Cell::get);
    Solver::new(
        scene,
        kernel,
        SolverConfig {
            precision,
            ..config
        },
    )
}

/// What [`write_report`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// Path of `validation.md`.
    pub markdown: PathBuf,
    /// Path of `validation.csv`.
    pub csv: PathBuf,
    /// Wall time of the whole report (s).
    pub total_seconds: f64,
}

/// One run of the report.
#[derive(Debug, Clone)]
struct Row {
    case: &'static str,
    variant: String,
    /// Resolution label and the spacing it means (m).
    resolution: String,
    dx: f64,
    particles: usize,
    steps: u64,
    wall: f64,
    ns: f64,
    error: f64,
    /// The Martin & Moyce front `(t, x)` (empty for other cases).
    front: Vec<(f64, f64)>,
    /// The Martin & Moyce floor gap at the end, in Δx (NaN for others).
    gap: f64,
}

struct Case {
    name: &'static str,
    definition: &'static str,
    rows: Vec<Row>,
}

fn row<K: Kernel<D>, R: Rheology, const D: usize>(
    case: &'static str,
    variant: &str,
    resolution: String,
    s: &Solver<K, Tait, R, D>,
    error: f64,
) -> Row {
    let m = s.summary();
    println!("  {case} [{variant}] {resolution}: error {error:.4e}; {m}");
    Row {
        case,
        variant: variant.to_string(),
        resolution,
        dx: s.particle_spacing(),
        particles: m.particles,
        steps: m.steps,
        wall: m.wall_time,
        ns: m.ns_per_particle_step(),
        error,
        front: Vec::new(),
        gap: f64::NAN,
    }
}

fn mdbc() -> BoundaryModel {
    BoundaryModel::Mdbc { slip: Slip::NoSlip }
}

fn config() -> SolverConfig {
    SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    }
}

/// Least-squares slope of log(error) against log(Δx) over the resolution series.
fn order(rows: &[&Row]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.error > 0.0)
        .map(|r| (r.dx.ln(), r.error.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The case names, in the report's order (for [`ValidationOptions::only`]).
pub const CASES: [&str; 14] = [
    "hydrostatic",
    "poiseuille",
    "couette",
    "bingham_poiseuille",
    "martin_moyce",
    "stoker_wet_bed",
    "lobovsky_sensor1",
    "bingham_runout",
    "granular_slope",
    "granular_collapse",
    "taylor_green",
    "wave_flume",
    "driven_tanks",
    "stability",
];

/// Runs the cases of `opts` and writes the report (see the
/// [module docs](self)) into `opts.out`.
///
/// # Errors
///
/// A scene that cannot be built, a solver error outside the runs whose
/// failure the report notes, a reference table that cannot be read, or a
/// file that cannot be written. A plot that cannot be drawn is reported
/// on stderr and left out.
pub fn write_report(opts: &ValidationOptions) -> Result<ReportSummary, BoxErr> {
    let out = opts.out.as_path();
    std::fs::create_dir_all(out)?;
    let only: Vec<&str> = opts
        .only
        .iter()
        .map(String::as_str)
        .filter(|s| !s.is_empty())
        .collect();
    if let Some(unknown) = only.iter().find(|n| !CASES.contains(n)) {
        return Err(format!(
            "--only: no case named {unknown:?}; the cases are {}",
            CASES.join(", ")
        )
        .into());
    }
    let want = |n: &str| only.is_empty() || only.contains(&n);
    PRECISION.with(|p| p.set(opts.precision));
    let result = cases_and_files(opts, out, &want);
    PRECISION.with(|p| p.set(Precision::F64));
    result
}

/// The body of [`write_report`], under the report's precision.
fn cases_and_files(
    opts: &ValidationOptions,
    out: &Path,
    want: &dyn Fn(&str) -> bool,
) -> Result<ReportSummary, BoxErr> {
    let q = opts.quick;
    let mut notes = String::new();
    let mut cases = Vec::new();
    let started = std::time::Instant::now();
    if want("hydrostatic") {
        cases.push(hydrostatic::hydrostatic(q, &mut notes)?);
    }
    if want("poiseuille") {
        cases.push(channels::poiseuille(q)?);
    }
    if want("couette") {
        cases.push(channels::couette(q)?);
    }
    if want("bingham_poiseuille") {
        cases.push(channels::bingham_poiseuille(q)?);
    }
    if want("martin_moyce") {
        cases.push(martin_moyce::martin_moyce(q, &mut notes)?);
    }
    if want("stoker_wet_bed") {
        cases.push(stoker::stoker(q, &mut notes)?);
    }
    if want("lobovsky_sensor1") {
        cases.push(lobovsky::lobovsky(q, &mut notes, out)?);
    }
    if want("bingham_runout") {
        cases.push(bingham::bingham_runout(q)?);
    }
    if want("granular_slope") {
        cases.push(granular::granular_slope(q)?);
    }
    if want("granular_collapse") {
        cases.push(granular::granular_collapse(q, &mut notes)?);
    }
    if want("taylor_green") {
        cases.push(taylor_green::taylor_green(q, &mut notes)?);
    }
    if want("wave_flume") {
        cases.extend(wave_flume::wave_flume(q, &mut notes)?);
    }
    if want("driven_tanks") {
        cases.extend(wave_flume::driven_tanks(q, &mut notes)?);
    }

    let mut csv = String::from(
        "case,variant,resolution,dx_m,particles,steps,wall_s,ns_per_particle_step,error\n",
    );
    let mut md = String::new();
    let _ = writeln!(md, "# Validation report\n");
    let _ = writeln!(
        md,
        "Generated by `cargo run --release --example validate{}` on this machine ({} threads; total {:.0} s; pair sweep in {}). \
         Timings are wall-clock and noisy (compare ratios within one report). Every error is defined under its table; \
         the observed order is the least-squares slope of log(error) against log(Δx) over the resolution series \
         (positive = converging).\n",
        if q { " -- --quick" } else { "" },
        rayon::current_num_threads(),
        f64::NAN,
        opts.precision.name()
    );
    for c in &cases {
        case_section(c, out, &mut md, &mut csv);
    }
    if want("stability") {
        let steps = if q { 2_000 } else { 30_000 };
        let table = stability::stability(steps)?;
        let _ = writeln!(
            md,
            "## Stability, long mode: two-layer tanks at rest\n\nA heavy layer 0.05 m deep under 0.05 m of water in a tank 0.1 m wide, Δx = 5 mm, {steps} steps (the test suite runs 10 000). At rest means a maximum speed below 1 % of sqrt(gH) with H = 0.1 m.\n\n{table}"
        );
    }
    if !notes.is_empty() {
        let _ = writeln!(md, "## Notes\n\n{notes}");
    }
    let csv_path = out.join("validation.csv");
    std::fs::write(&csv_path, csv)?;
    // The total is known only now: fill it into the header.
    let total_seconds = started.elapsed().as_secs_f64();
    let md = md.replacen("total NaN s", &format!("total {total_seconds:.0} s"), 1);
    let md_path = out.join("validation.md");
    std::fs::write(&md_path, md)?;
    Ok(ReportSummary {
        markdown: md_path,
        csv: csv_path,
        total_seconds,
    })
}

/// Appends a case's runs to the CSV and its section (table, error
/// definition, observed orders, plot) to the Markdown; draws the plot into
/// `out`.
fn case_section(c: &Case, out: &Path, md: &mut String, csv: &mut String) {
    if c.rows.is_empty() {
        // Every run of the case was skipped (e.g. a --quick run too short
        // for a complete impact window): say so instead of a table.
        let _ = writeln!(
            md,
            "## {}

No run of this case completed its measurement (see the notes).
",
            c.name
        );
        return;
    }
    for r in &c.rows {
        let _ = writeln!(
            csv,
            "{},\"{}\",\"{}\",{:.6e},{},{},{:.3},{:.1},{:.6e}",
            r.case, r.variant, r.resolution, r.dx, r.particles, r.steps, r.wall, r.ns, r.error
        );
    }
    let series_rows: Vec<&Row> = c
        .rows
        .iter()
        .filter(|r| r.variant == c.rows[0].variant)
        .collect();
    let ord = order(&series_rows);
    let _ = writeln!(md, "## {}\n", c.name);
    let _ = writeln!(md, "| variant | resolution | particles | steps | wall (s) | ns/particle/step | error |\n|---|---|---|---|---|---|---|");
    for r in &c.rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} | {:.0} | {:.4} |",
            r.variant, r.resolution, r.particles, r.steps, r.wall, r.ns, r.error
        );
    }
    let _ = writeln!(md, "\nError: {}.\n", c.definition);
    let _ = writeln!(
        md,
        "Observed order over the resolution series: {}.\n",
        ord.map_or("n/a".into(), |o| format!("{o:.2}"))
    );
    // Every other variant with a resolution series of its own.
    let mut seen: Vec<&str> = vec![c.rows[0].variant.as_str()];
    for r in &c.rows {
        if seen.contains(&r.variant.as_str()) {
            continue;
        }
        seen.push(&r.variant);
        let same: Vec<&Row> = c.rows.iter().filter(|x| x.variant == r.variant).collect();
        if same.len() >= 2 {
            let _ = writeln!(
                md,
                "Observed order, {}: {}.\n",
                r.variant,
                order(&same).map_or("n/a".into(), |o| format!("{o:.2}"))
            );
        }
    }
    let pts: Vec<(f64, f64)> = series_rows.iter().map(|r| (r.wall, r.error)).collect();
    let others: Vec<(String, Vec<(f64, f64)>)> = c
        .rows
        .iter()
        .filter(|r| r.variant != c.rows[0].variant)
        .map(|r| (r.variant.clone(), vec![(r.wall, r.error)]))
        .collect();
    let main_name = format!(
        "{} (order {})",
        c.rows[0].variant,
        ord.map_or("n/a".into(), |o| format!("{o:.2}"))
    );
    let mut series = vec![Series {
        name: &main_name,
        points: &pts,
        style: SeriesStyle::LineMarkers,
        colour: None,
    }];
    for (n, p) in &others {
        series.push(Series {
            name: n,
            points: p,
            style: SeriesStyle::Markers,
            colour: None,
        });
    }
    let png = format!("validation_{}.png", c.name);
    let popts = PlotOptions {
        width_px: 900,
        height_px: 600,
        title: format!("{}: error against wall time", c.name),
        x_label: "wall time (s)".into(),
        y_label: "error".into(),
        log_x: true,
        log_y: true,
        x_range: None,
        y_range: None,
    };
    if let Err(e) = line_plot(&out.join(&png), &popts, &series) {
        eprintln!("plot {png}: {e}");
    } else {
        let _ = writeln!(md, "![{}]({png})\n", c.name);
    }
}
