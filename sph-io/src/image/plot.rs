//! Line plots with linear or logarithmic axes (convergence and
//! error-versus-cost plots, time histories).

use std::path::Path;

use super::axes::{
    check_range, draw_frame_and_ticks, draw_grid, draw_text_centred, fitting_x_ticks,
    fitting_y_ticks, tick_len, Axis, Frame, TEXT, WHITE,
};
use super::canvas::{Canvas, MAX_SIDE};
use super::ticks::nice_step;
use crate::IoError;

/// Colours given to series without their own (matplotlib's "tab10").
pub const SERIES_COLOURS: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Straight segments between consecutive points.
    #[default]
    Line,
    /// A filled circle at each point.
    Markers,
    /// Both.
    LineMarkers,
}

/// One data series of a [`line_plot`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series<'a> {
    /// Legend entry (series with an empty name are left out of the legend).
    pub name: &'a str,
    /// The `(x, y)` points, drawn in order. Non-finite points (and
    /// non-positive ones on a logarithmic axis) are skipped and break the
    /// line.
    pub points: &'a [(f64, f64)],
    /// Line, markers or both.
    pub style: SeriesStyle,
    /// Colour; `None` picks the next of [`SERIES_COLOURS`].
    pub colour: Option<[u8; 3]>,
}

impl<'a> Series<'a> {
    /// A series drawn as a line in an automatic colour.
    pub fn line(name: &'a str, points: &'a [(f64, f64)]) -> Self {
        Series {
            name,
            points,
            style: SeriesStyle::Line,
            colour: None,
        }
    }

    /// A series drawn as markers in an automatic colour.
    pub fn markers(name: &'a str, points: &'a [(f64, f64)]) -> Self {
        Series {
            style: SeriesStyle::Markers,
            ..Series::line(name, points)
        }
    }

    /// A series drawn as a line with markers in an automatic colour.
    pub fn line_markers(name: &'a str, points: &'a [(f64, f64)]) -> Self {
        Series {
            style: SeriesStyle::LineMarkers,
            ..Series::line(name, points)
        }
    }

    /// The same series in the given colour.
    pub fn with_colour(self, colour: [u8; 3]) -> Self {
        Series {
            colour: Some(colour),
            ..self
        }
    }
}

/// Settings for [`line_plot`].
///
/// `PlotOptions::default()` is a 900 x 600 px linear plot with automatic
/// ranges and no labels.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Image width in pixels (100 to [`MAX_SIDE`]).
    pub width_px: u32,
    /// Image height in pixels (100 to [`MAX_SIDE`]).
    pub height_px: u32,
    /// Title above the plot (may be empty).
    pub title: String,
    /// Label under the x axis (may be empty).
    pub x_label: String,
    /// Label left of the y axis, drawn vertically (may be empty).
    pub y_label: String,
    /// Logarithmic x axis (decade ticks).
    pub log_x: bool,
    /// Logarithmic y axis (decade ticks).
    pub log_y: bool,
    /// Fixed x range; `None` fits the data (rounded out to nice ticks, or to
    /// whole decades on a log axis).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            width_px: 900,
            height_px: 600,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            x_range: None,
            y_range: None,
        }
    }
}

/// Draws series of `(x, y)` points with axes, ticks, labels and a legend,
/// and writes the picture as a PNG.
///
/// Linear axes get "nice" ticks (steps of 1, 2 or 5 times a power of ten),
/// logarithmic axes get decade ticks with unlabelled minor ticks. The legend
/// goes into the corner of the plot that hides the fewest points.
///
/// ```
/// use sph_io::image::{line_plot, PlotOptions, Series};
/// # fn main() -> Result<(), sph_io::IoError> {
/// let path = std::env::temp_dir().join(format!("sph-io-plot-doc-{}.png", std::process::id()));
/// let err: Vec<(f64, f64)> = (0..6).map(|i| (10f64.powi(i), 10f64.powi(-i))).collect();
/// let opts = PlotOptions {
///     title: "L2 error".into(),
///     x_label: "wall time [s]".into(),
///     y_label: "error".into(),
///     log_x: true,
///     log_y: true,
///     ..PlotOptions::default()
/// };
/// line_plot(&path, &opts, &[Series::line_markers("WCSPH", &err)])?;
/// # std::fs::remove_file(&path).ok();
/// # Ok(())
/// # }
/// ```
///
/// # Errors
/// [`IoError::EmptyData`] when there is no series or no drawable point at
/// all, [`IoError::InvalidRange`] for a non-finite, reversed or empty fixed
/// range (or a non-positive one on a log axis),
/// [`IoError::InvalidParameter`] for image sizes outside `100..=MAX_SIDE`
/// or too small for the labels; [`IoError::Io`] when the file cannot be
/// written.
pub fn line_plot(path: &Path, opts: &PlotOptions, series: &[Series]) -> Result<(), IoError> {
    render_line_plot(opts, series)?.save_png(path)
}

/// Like [`line_plot`], but returns the picture instead of writing it.
pub fn render_line_plot(opts: &PlotOptions, series: &[Series]) -> Result<Canvas, IoError> {
    render_line_plot_axes(opts, series).map(|(c, _, _)| c)
}

/// [`render_line_plot`] that also returns the x and y axes (for tests).
pub(crate) fn render_line_plot_axes(
    opts: &PlotOptions,
    series: &[Series],
) -> Result<(Canvas, Axis, Axis), IoError> {
    if series.is_empty() {
        return Err(IoError::EmptyData {
            what: "no series to plot".to_string(),
        });
    }
    let (width, height) = (opts.width_px, opts.height_px);
    for (what, v) in [("width", width), ("height", height)] {
        if !(100..=MAX_SIDE).contains(&v) {
            return Err(IoError::InvalidParameter(format!(
                "plot {what} {v} px outside 100..={MAX_SIDE}"
            )));
        }
    }
    if let Some(r) = opts.x_range {
        check_range("x", r, opts.log_x)?;
    }
    if let Some(r) = opts.y_range {
        check_range("y", r, opts.log_y)?;
    }
    let valid = |p: &(f64, f64)| {
        p.0.is_finite()
            && p.1.is_finite()
            && (!opts.log_x || p.0 > 0.0)
            && (!opts.log_y || p.1 > 0.0)
    };
    let mut data_box = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| valid(p))
    {
        data_box.0 = data_box.0.min(p.0);
        data_box.1 = data_box.1.max(p.0);
        data_box.2 = data_box.2.min(p.1);
        data_box.3 = data_box.3.max(p.1);
    }
    if data_box.0 > data_box.1 {
        return Err(IoError::EmptyData {
            what: if opts.log_x || opts.log_y {
                "no finite (and positive on log axes) points in any series".to_string()
            } else {
                "no finite points in any series".to_string()
            },
        });
    }

    let s: u32 = if width.min(height) >= 360 { 2 } else { 1 };
    let th = Canvas::text_height(s) as i32;
    let pad = 4 * s as i32;
    let tl = tick_len(s);
    let top = if opts.title.is_empty() {
        3 * pad
    } else {
        th + 3 * pad
    };
    let x_label_h = if opts.x_label.is_empty() { 0 } else { th + pad };
    let bottom = tl + pad + th + pad + x_label_h + pad;
    let y_label_w = if opts.y_label.is_empty() { 0 } else { th + pad };
    let right = 2 * pad + Canvas::text_width("0.000", s) as i32 / 2;
    let ph = height as i32 - top - bottom;
    if ph < 40 {
        return Err(IoError::InvalidParameter(format!(
            "plot height {height} px leaves no room for the axes"
        )));
    }
    let y_target = (ph as usize / (3 * th as usize)).clamp(2, 10);
    let est_pw = (width as i32 - right - 120 * s as i32).max(40);
    let x_target = (est_pw as usize / (50 * s as usize)).clamp(3, 8);

    let (xlo, xhi) = match opts.x_range {
        Some(r) => r,
        None => auto_range(data_box.0, data_box.1, opts.log_x, x_target),
    };
    let (ylo, yhi) = match opts.y_range {
        Some(r) => r,
        None => auto_range(data_box.2, data_box.3, opts.log_y, y_target),
    };

    let mut ya = Axis::new(ylo, yhi, opts.log_y);
    (ya.p0, ya.p1) = (f64::from(top + ph), f64::from(top));
    let yt = fitting_y_ticks(&ya, y_target, s);
    let left = pad + y_label_w + Axis::max_label_width(&yt, s) as i32 + pad + tl + pad;
    let pw = width as i32 - left - right;
    if pw < 40 {
        return Err(IoError::InvalidParameter(format!(
            "plot width {width} px leaves no room for the axes"
        )));
    }
    let frame = Frame {
        left,
        top,
        width: pw as u32,
        height: ph as u32,
    };
    let mut xa = Axis::new(xlo, xhi, opts.log_x);
    (xa.p0, xa.p1) = (f64::from(frame.left), f64::from(frame.right()));
    let xt = fitting_x_ticks(&xa, x_target, s);

    let mut c = Canvas::try_new(width, height, WHITE)?;
    draw_grid(&mut c, &frame, &xa, &xt, &ya, &yt);

    let line_w = f64::from(s) + 0.5;
    let marker_r = 1.5 * f64::from(s) + 1.5;
    let colours: Vec<[u8; 3]> = series
        .iter()
        .enumerate()
        .map(|(i, sr)| {
            sr.colour
                .unwrap_or(SERIES_COLOURS[i % SERIES_COLOURS.len()])
        })
        .collect();
    for (sr, &col) in series.iter().zip(&colours) {
        let pix: Vec<Option<(f64, f64)>> = sr
            .points
            .iter()
            .map(|p| valid(p).then(|| (xa.map(p.0), ya.map(p.1))))
            .collect();
        if matches!(sr.style, SeriesStyle::Line | SeriesStyle::LineMarkers) {
            c.set_clip(frame.left, frame.top, frame.width, frame.height);
            for w in pix.windows(2) {
                if let (Some(a), Some(b)) = (w[0], w[1]) {
                    c.draw_thick_line(a.0, a.1, b.0, b.1, line_w, col);
                }
            }
        }
        if matches!(sr.style, SeriesStyle::Markers | SeriesStyle::LineMarkers) {
            // Markers may overhang the frame by their radius.
            let m = marker_r.ceil() as i32 + 1;
            c.set_clip(
                frame.left - m,
                frame.top - m,
                frame.width + 2 * m as u32,
                frame.height + 2 * m as u32,
            );
            for p in pix.iter().flatten() {
                c.draw_disc(p.0, p.1, marker_r, col);
            }
        }
        c.reset_clip();
    }

    draw_frame_and_ticks(&mut c, &frame, &xa, &xt, &ya, &yt, s);
    let cx = frame.left + frame.width as i32 / 2;
    if !opts.title.is_empty() {
        draw_text_centred(&mut c, cx, pad + pad / 2, &opts.title, TEXT, s);
    }
    if !opts.x_label.is_empty() {
        draw_text_centred(
            &mut c,
            cx,
            frame.bottom() + tl + pad + th + pad,
            &opts.x_label,
            TEXT,
            s,
        );
    }
    if !opts.y_label.is_empty() {
        let w = Canvas::text_width(&opts.y_label, s) as i32;
        let y = (frame.top + frame.height as i32 / 2 - w / 2).max(0);
        c.draw_text_vertical(pad, y, &opts.y_label, TEXT, s);
    }

    draw_legend(
        &mut c, &frame, series, &colours, s, line_w, marker_r, &xa, &ya, &valid,
    );
    Ok((c, xa, ya))
}

/// Range that contains `[lo, hi]`: rounded out to nice steps (linear) or to
/// whole decades (log); a single value is widened first.
fn auto_range(mut lo: f64, mut hi: f64, log: bool, target: usize) -> (f64, f64) {
    if log {
        // Pad by 5 % of the span in log space (at least 0.1 decade shown).
        let (la, lb) = (lo.log10(), hi.log10());
        let span = lb - la;
        let extra = ((0.1 - span) / 2.0).max(0.0);
        let pad = 0.05 * span.max(0.1) + extra;
        let (l, h) = (10f64.powf(la - pad).min(lo), 10f64.powf(lb + pad).max(hi));
        if l > 0.0 && h.is_finite() && l < h {
            return (l, h);
        }
        return (lo, hi);
    }
    if lo == hi {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        lo -= d;
        hi += d;
    }
    let step = nice_step(hi - lo, target);
    if step > 0.0 && step.is_finite() {
        let l = (lo / step).floor() * step;
        let h = (hi / step).ceil() * step;
        // Snap away floating-point noise (0.30000000000000004 -> 0.3).
        let clean = |v: f64| format!("{v:.12e}").parse().unwrap_or(v);
        let (l, h) = (clean(l), clean(h));
        if l.is_finite() && h.is_finite() && l < h {
            return (l.min(lo), h.max(hi));
        }
    }
    // Spans that overflow (values near f64::MAX): use the data range as is.
    (lo, hi)
}

/// Draws the legend box in the corner of the plot that covers the fewest
/// data points.
#[allow(clippy::too_many_arguments)]
fn draw_legend(
    c: &mut Canvas,
    f: &Frame,
    series: &[Series],
    colours: &[[u8; 3]],
    s: u32,
    line_w: f64,
    marker_r: f64,
    xa: &Axis,
    ya: &Axis,
    valid: &dyn Fn(&(f64, f64)) -> bool,
) {
    let entries: Vec<(usize, &Series)> = series
        .iter()
        .enumerate()
        .filter(|(_, sr)| !sr.name.is_empty())
        .collect();
    if entries.is_empty() {
        return;
    }
    let th = Canvas::text_height(s) as i32;
    let pad = 4 * s as i32;
    let sample_w = 12 * s as i32;
    let row_h = th + pad;
    let name_w = entries
        .iter()
        .map(|(_, sr)| Canvas::text_width(sr.name, s) as i32)
        .max()
        .unwrap_or(0);
    let box_w = pad + sample_w + pad + name_w + pad;
    let box_h = pad + entries.len() as i32 * row_h;
    let inset = 2 * pad;

    let corners = [
        (f.right() - inset - box_w, f.top + inset),
        (f.left + inset, f.top + inset),
        (f.right() - inset - box_w, f.bottom() - inset - box_h),
        (f.left + inset, f.bottom() - inset - box_h),
    ];
    // Count data points (and points along the lines) under each corner box.
    let mut hits = [0usize; 4];
    for sr in series {
        let pix: Vec<Option<(f64, f64)>> = sr
            .points
            .iter()
            .map(|p| valid(p).then(|| (xa.map(p.0), ya.map(p.1))))
            .collect();
        let mut samples: Vec<(f64, f64)> = pix.iter().flatten().copied().collect();
        if sr.style != SeriesStyle::Markers {
            for w in pix.windows(2) {
                if let (Some(a), Some(b)) = (w[0], w[1]) {
                    for k in 1..16 {
                        let t = f64::from(k) / 16.0;
                        samples.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                    }
                }
            }
        }
        for (i, &(bx, by)) in corners.iter().enumerate() {
            hits[i] += samples
                .iter()
                .filter(|p| {
                    p.0 >= f64::from(bx - pad)
                        && p.0 <= f64::from(bx + box_w + pad)
                        && p.1 >= f64::from(by - pad)
                        && p.1 <= f64::from(by + box_h + pad)
                })
                .count();
        }
    }
    let best = (0..4).min_by_key(|&i| (hits[i], i)).unwrap_or(0);
    let (bx, by) = corners[best];

    c.fill_rect(bx, by, box_w as u32, box_h as u32, WHITE);
    c.stroke_rect(bx, by, box_w as u32, box_h as u32, [160, 160, 160]);
    for (row, (i, sr)) in entries.iter().enumerate() {
        let y = by + pad + row as i32 * row_h;
        let mid = f64::from(y) + 3.5 * f64::from(s);
        let x0 = f64::from(bx + pad);
        let x1 = x0 + f64::from(sample_w);
        let col = colours[*i];
        if sr.style != SeriesStyle::Markers {
            c.draw_thick_line(x0, mid, x1, mid, line_w, col);
        }
        if sr.style != SeriesStyle::Line {
            c.draw_disc((x0 + x1) / 2.0, mid, marker_r, col);
        }
        c.draw_text(bx + pad + sample_w + pad, y, sr.name, TEXT, s);
    }
}
