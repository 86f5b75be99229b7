//! PNG pictures: an RGB [`Canvas`] with drawing primitives and a built-in
//! bitmap font, colour maps, particle snapshots and line plots.
//!
//! Nothing here needs system libraries or fonts; PNG encoding uses the `png`
//! crate.
//!
//! * [`particle_snapshot`] draws particles to scale on equal-aspect axes in
//!   metres, coloured by a field (with a colour bar) or by phase index.
//! * [`line_plot`] draws series on linear or log axes with nice ticks and a
//!   legend, e.g. error against wall time on log-log axes.
//! * [`nice_ticks`] and [`log_ticks`] are the tick rules both use.

mod axes;
mod canvas;
mod colormap;
mod plot;
mod snapshot;
mod ticks;

pub use canvas::{Canvas, MAX_SIDE};
pub use colormap::{phase_colour, Colormap, NAN_COLOUR, PHASE_COLOURS};
pub use plot::{line_plot, render_line_plot, PlotOptions, Series, SeriesStyle, SERIES_COLOURS};
pub use snapshot::{particle_snapshot, render_snapshot, SnapshotOptions};
pub use ticks::{log_ticks, nice_step, nice_ticks};

#[cfg(test)]
mod tests;
