//! The picture of a run's gauges, `<out>/gauges.png`: front and highest
//! point of each phase over time, with the runner's reference series as
//! markers. Touches the history and the image writer only.

use super::{History, Runner};
use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use crate::kernels::Kernel;
use crate::rheology::Rheology;

impl Runner {
    /// Draws `gauges.png` from `h`, phases named after `solver`'s
    /// materials (nothing when there is nothing to draw).
    pub(super) fn plot_gauges<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &self,
        h: &History,
        solver: &Solver<K, E, R, D>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let names: Vec<String> = solver.materials().iter().map(|m| m.name.clone()).collect();
        let mut data: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for (p, n) in names.iter().enumerate() {
            data.push((format!("front x, {n}"), h.front(p)));
            data.push((format!("max height, {n}"), h.max_height(p)));
        }
        let mut series: Vec<Series> = data
            .iter()
            .filter(|(_, pts)| !pts.is_empty())
            .map(|(n, pts)| Series {
                name: n,
                points: pts,
                style: SeriesStyle::Line,
                colour: None,
            })
            .collect();
        let shades = [[0, 0, 0], [110, 110, 110], [170, 170, 170]];
        for (k, (name, pts)) in self.references.iter().enumerate() {
            series.push(Series::markers(name, pts).with_colour(shades[k % shades.len()]));
        }
        if series.is_empty() {
            return Ok(());
        }
        let opts = PlotOptions {
            title: format!("{}: gauges", self.title),
            x_label: "t (s)".into(),
            y_label: "m".into(),
            ..PlotOptions::default()
        };
        line_plot(&self.out.join("gauges.png"), &opts, &series)?;
        Ok(())
    }
}
