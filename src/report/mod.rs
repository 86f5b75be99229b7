//! Comparisons of a run with its reference, shared by the examples and the
//! scene files: each writes its tables and plots (the reference drawn
//! beside the simulation) and returns the lines a run prints.

mod bingham_column;
mod spheric_test2;
mod two_fluids;

pub use bingham_column::bingham_column_report;
pub use spheric_test2::spheric_test2_report;
pub use two_fluids::{isolation_report, IsolationMonitor, IsolationRun};

use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use crate::kernels::Kernel;
use crate::rheology::Rheology;
use crate::runner::History;
use std::path::Path;

/// The one-line summary of a run of `solver` that sampled `history`: the
/// solver's summary, the cost per interacting pair and the memory per
/// particle.
pub fn run_summary<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    solver: &Solver<K, E, R, D>,
    history: &History,
) -> String {
    let summary = solver.summary();
    format!(
        "{summary}; {}; {} bytes/particle",
        history.cost_line(&summary),
        solver.bytes_per_particle()
    )
}

/// A PNG line plot (900 × 600 px) of `series` (name, points); series
/// without points are left out, and nothing is written if none has any.
pub fn plot_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<(), Box<dyn std::error::Error>> {
    let series: Vec<Series> = series
        .iter()
        .filter(|(_, pts)| !pts.is_empty())
        .map(|&(name, points)| Series {
            name,
            points,
            style: SeriesStyle::Line,
            colour: None,
        })
        .collect();
    if series.is_empty() {
        return Ok(());
    }
    let opts = PlotOptions {
        width_px: 900,
        height_px: 600,
        title: title.to_string(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        log_x: false,
        log_y: false,
        x_range: None,
        y_range: None,
    };
    line_plot(path, &opts, &series)?;
    Ok(())
}
