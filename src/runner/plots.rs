//! The picture of a run's gauges, `<out>/gauges.png`: one panel per kind
//! of gauge, stacked. The first has the front and highest point of each
//! phase over time, with the runner's reference series as markers; then,
//! when the scene asks for them, one with every level probe (level probes
//! at x and level points, m) and one with every pressure probe (Pa).
//! Touches the history and the image writer only.

use super::{History, Runner};
use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{render_line_plot, Picture, PlotOptions, Series, SeriesStyle};
use crate::kernels::Kernel;
use crate::rheology::Rheology;

/// Series of `data` with points, as lines.
fn lines(data: &[(String, Vec<(f64, f64)>)]) -> Vec<Series<'_>> {
    data.iter()
        .filter(|(_, pts)| !pts.is_empty())
        .map(|(n, pts)| Series {
            name: n,
            points: pts,
            style: SeriesStyle::Line,
            colour: None,
        })
        .collect()
}

/// `[x, y]` as text.
fn point(p: &[f64]) -> String {
    let c: Vec<String> = p.iter().map(|v| format!("{v}")).collect();
    format!("[{}]", c.join(", "))
}

impl Runner {
    /// Draws `gauges.png` from `h`, phases named after `solver`'s
    /// materials (nothing when there is nothing to draw).
    pub(super) fn plot_gauges<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        h: &History,
        solver: &Solver<K, E, R, D>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let names: Vec<String> = solver.materials().iter().map(|m| m.name.clone()).collect();
        let mut fronts: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (p, n) in names.iter().enumerate() {
            fronts.push((format!("front x, {n}"), h.front(p)));
            fronts.push((format!("max height, {n}"), h.max_height(p)));
        }
        let mut series = lines(&fronts);
        let shades = [[0, 0, 0], [110, 110, 110], [170, 170, 170]];
        for (k, (name, pts)) in self.references.iter().enumerate() {
            series.push(Series::markers(name, pts).with_colour(shades[k % shades.len()]));
        }
        let level_names = self
            .level_probes
            .iter()
            .map(|x| format!("level at x = {x} m"))
            .chain(
                self.level_points
                    .iter()
                    .map(|p| format!("level at {} m", point(p))),
            );
        let levels: Vec<(String, Vec<(f64, f64)>)> = level_names
            .enumerate()
            .map(|(k, name)| (name, h.level(k)))
            .collect();
        let pressures: Vec<(String, Vec<(f64, f64)>)> = self
            .pressure_probes
            .iter()
            .enumerate()
            .map(|(k, p)| (format!("p at {} m", point(p)), h.pressure(k)))
            .collect();
        let panel = |what: &str, unit: &str, series: &[Series]| -> Option<PlotOptions> {
            (!series.is_empty()).then(|| PlotOptions {
                title: format!("{}: {what}", self.title),
                x_label: "t (s)".into(),
                y_label: unit.into(),
                ..PlotOptions::default()
            })
        };
        let mut pictures: Vec<Picture> = Vec::new();
        for (what, unit, s) in [
            ("gauges", "m", series),
            ("level probes", "m", lines(&levels)),
            ("pressure probes", "Pa", lines(&pressures)),
        ] {
            if let Some(opts) = panel(what, unit, &s) {
                pictures.push(render_line_plot(&opts, &s)?);
            }
        }
        if pictures.is_empty() {
            return Ok(());
        }
        Picture::stack(&pictures)?.save_png(&self.out.join("gauges.png"))?;
        Ok(())
    }
}
