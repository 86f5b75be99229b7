//! Shared axis machinery for snapshots and line plots: mapping data to
//! pixels, tick generation with labels, and drawing the frame.

use super::canvas::Canvas;
use super::ticks::{
    format_decade, format_sig, format_ticks, log_minor_ticks, log_ticks_max, nice_ticks_with_step,
    LogTickKind,
};
use crate::IoError;

pub(crate) const BLACK: [u8; 3] = [0, 0, 0];
pub(crate) const WHITE: [u8; 3] = [255, 255, 255];
pub(crate) const GRID: [u8; 3] = [225, 225, 225];
pub(crate) const TEXT: [u8; 3] = [20, 20, 20];

/// Checks that a user-supplied range is finite, increasing and (for log
/// axes) positive.
pub(crate) fn check_range(axis: &str, r: (f64, f64), log: bool) -> Result<(), IoError> {
    let (min, max) = r;
    let ok = min.is_finite() && max.is_finite() && min < max && (!log || min > 0.0);
    if ok {
        Ok(())
    } else {
        Err(IoError::InvalidRange {
            axis: axis.to_string(),
            min,
            max,
        })
    }
}

/// One axis: a data interval mapped onto a pixel interval.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// Pixel coordinate of `lo`.
    pub p0: f64,
    /// Pixel coordinate of `hi`.
    pub p1: f64,
}

/// Major ticks with their labels, and unlabelled minor ticks.
#[derive(Debug, Clone, Default)]
pub(crate) struct Ticks {
    pub major: Vec<(f64, String)>,
    pub minor: Vec<f64>,
}

impl Axis {
    pub fn new(lo: f64, hi: f64, log: bool) -> Self {
        Axis {
            lo,
            hi,
            log,
            p0: 0.0,
            p1: 1.0,
        }
    }

    /// Fraction of the way from `lo` to `hi` (NaN for values that cannot be
    /// shown, such as non-positive values on a log axis).
    pub fn frac(&self, v: f64) -> f64 {
        if self.log {
            if v > 0.0 {
                (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
            } else {
                f64::NAN
            }
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// Pixel coordinate of value `v`.
    pub fn map(&self, v: f64) -> f64 {
        self.p0 + self.frac(v) * (self.p1 - self.p0)
    }

    /// Ticks aiming at `target` intervals (linear) or at most `target + 1`
    /// labelled decades (log).
    pub fn ticks(&self, target: usize) -> Ticks {
        if self.log {
            let (vals, kind) = log_ticks_max(self.lo, self.hi, target + 1);
            let plain = vals.iter().all(|&v| (1e-2..=1e3).contains(&v));
            let labels: Vec<String> = match kind {
                LogTickKind::Decades { .. } => {
                    vals.iter().map(|&v| format_decade(v, plain)).collect()
                }
                LogTickKind::Mantissas => vals.iter().map(|&v| format_sig(v, 3)).collect(),
                LogTickKind::Linear => {
                    format_ticks(&vals, nice_ticks_with_step(self.lo, self.hi, 3).1)
                }
            };
            let minor = log_minor_ticks(self.lo, self.hi, kind, &vals);
            Ticks {
                major: vals.into_iter().zip(labels).collect(),
                minor,
            }
        } else {
            let (vals, step) = nice_ticks_with_step(self.lo, self.hi, target);
            let labels = format_ticks(&vals, step);
            Ticks {
                major: vals.into_iter().zip(labels).collect(),
                minor: Vec::new(),
            }
        }
    }

    /// Largest label width in pixels at `scale`.
    pub fn max_label_width(ticks: &Ticks, scale: u32) -> u32 {
        ticks
            .major
            .iter()
            .map(|(_, l)| Canvas::text_width(l, scale))
            .max()
            .unwrap_or(0)
    }
}

/// Chooses x ticks whose labels do not overlap: starts at `target` and
/// reduces it until the labels fit the spacing.
pub(crate) fn fitting_x_ticks(axis: &Axis, target: usize, scale: u32) -> Ticks {
    let gap = 4.0 * f64::from(scale) * 2.0;
    let mut t = target.max(2);
    loop {
        let ticks = axis.ticks(t);
        let fits = ticks.major.windows(2).all(|w| {
            let a = axis.map(w[0].0);
            let b = axis.map(w[1].0);
            let wa = f64::from(Canvas::text_width(&w[0].1, scale));
            let wb = f64::from(Canvas::text_width(&w[1].1, scale));
            (b - a).abs() >= (wa + wb) / 2.0 + gap
        });
        if fits || t <= 2 {
            return ticks;
        }
        t -= 1;
    }
}

/// Chooses y ticks whose labels (one text line each) do not overlap.
pub(crate) fn fitting_y_ticks(axis: &Axis, target: usize, scale: u32) -> Ticks {
    let need = f64::from(Canvas::text_height(scale)) * 1.6;
    let mut t = target.max(2);
    loop {
        let ticks = axis.ticks(t);
        let fits = ticks
            .major
            .windows(2)
            .all(|w| (axis.map(w[1].0) - axis.map(w[0].0)).abs() >= need);
        if fits || t <= 2 {
            return ticks;
        }
        t -= 1;
    }
}

/// The plot area in pixels.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    pub left: i32,
    pub top: i32,
    pub width: u32,
    pub height: u32,
}

impl Frame {
    pub fn right(&self) -> i32 {
        self.left + self.width as i32
    }
    pub fn bottom(&self) -> i32 {
        self.top + self.height as i32
    }
}

/// Length of major tick marks at text `scale`.
pub(crate) fn tick_len(scale: u32) -> i32 {
    3 * scale as i32 + 1
}

/// Draws light grid lines at the major ticks (inside the frame).
pub(crate) fn draw_grid(c: &mut Canvas, f: &Frame, x: &Axis, xt: &Ticks, y: &Axis, yt: &Ticks) {
    for (v, _) in &xt.major {
        let px = x.map(*v).round() as i32;
        if px > f.left && px < f.right() - 1 {
            c.draw_line(px, f.top, px, f.bottom() - 1, GRID);
        }
    }
    for (v, _) in &yt.major {
        let py = y.map(*v).round() as i32;
        if py > f.top && py < f.bottom() - 1 {
            c.draw_line(f.left, py, f.right() - 1, py, GRID);
        }
    }
}

/// Draws the frame, tick marks and tick labels (x below, y left), skipping
/// labels that would overlap their neighbour.
pub(crate) fn draw_frame_and_ticks(
    c: &mut Canvas,
    f: &Frame,
    x: &Axis,
    xt: &Ticks,
    y: &Axis,
    yt: &Ticks,
    scale: u32,
) {
    c.reset_clip();
    c.stroke_rect(f.left - 1, f.top - 1, f.width + 2, f.height + 2, BLACK);
    let tl = tick_len(scale);
    let minor_len = (tl / 2).max(2);
    let mw = scale.clamp(1, 2);
    let th = Canvas::text_height(scale) as i32;
    let pad = 2 * scale as i32;

    // x axis.
    for &v in &xt.minor {
        let px = x.map(v).round() as i32;
        c.draw_line(px, f.bottom(), px, f.bottom() + minor_len - 1, BLACK);
    }
    let mut last_right = i32::MIN;
    for (v, label) in &xt.major {
        let px = x.map(*v).round() as i32;
        c.fill_rect(px - mw as i32 / 2, f.bottom(), mw, tl as u32, BLACK);
        let w = Canvas::text_width(label, scale) as i32;
        let lx = (px - w / 2).clamp(0, (c.width() as i32 - w).max(0));
        if lx > last_right + pad * 2 {
            c.draw_text(lx, f.bottom() + tl + pad, label, TEXT, scale);
            last_right = lx + w;
        }
    }

    // y axis.
    for &v in &yt.minor {
        let py = y.map(v).round() as i32;
        c.draw_line(f.left - minor_len, py, f.left - 1, py, BLACK);
    }
    let cap = (crate::font::CAP_HEIGHT * scale) as i32;
    let mut last_top = i32::MAX;
    for (v, label) in &yt.major {
        let py = y.map(*v).round() as i32;
        c.fill_rect(f.left - tl, py - mw as i32 / 2, tl as u32, mw, BLACK);
        let w = Canvas::text_width(label, scale) as i32;
        // Centre the capitals/digits (7 of the 9 rows) on the tick.
        let ly = py - cap / 2;
        if ly + th <= last_top {
            c.draw_text(f.left - tl - pad - w, ly, label, TEXT, scale);
            last_top = ly - pad;
        }
    }
}

/// Draws `text` centred horizontally on `cx`.
pub(crate) fn draw_text_centred(
    c: &mut Canvas,
    cx: i32,
    y: i32,
    text: &str,
    colour: [u8; 3],
    scale: u32,
) {
    let w = Canvas::text_width(text, scale) as i32;
    c.draw_text(cx - w / 2, y, text, colour, scale);
}
