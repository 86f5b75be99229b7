//! An RGB raster with simple drawing primitives and PNG output.

use std::path::Path;

use crate::atomic::write_atomic;
use crate::font;
use crate::IoError;

/// Largest width or height of a [`Canvas`], in pixels.
pub const MAX_SIDE: u32 = 16384;

/// An 8-bit RGB raster image.
///
/// Pixel `(x, y)` covers the square `[x, x + 1) x [y, y + 1)`; `(0, 0)` is
/// the top-left corner and `y` grows downwards. All drawing is clipped to the
/// canvas (and to the optional clip rectangle, see [`Canvas::set_clip`]), so
/// drawing outside it is harmless.
///
/// ```
/// use sph_io::image::Canvas;
/// let mut c = Canvas::new(64, 32, [255, 255, 255]);
/// c.draw_disc(20.0, 16.0, 6.0, [200, 0, 0]);
/// c.draw_line(0, 31, 63, 0, [0, 0, 0]);
/// c.draw_text(30, 4, "Hi", [0, 0, 255], 2);
/// assert_eq!(c.pixel(20, 16), Some([200, 0, 0]));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Canvas {
    width: u32,
    height: u32,
    data: Vec<u8>,
    /// Clip rectangle: x0, y0 (inclusive), x1, y1 (exclusive).
    clip: (i64, i64, i64, i64),
}

impl Canvas {
    /// A canvas of `width` x `height` pixels filled with `background`.
    ///
    /// Sizes are clamped to `1..=MAX_SIDE`; use [`Canvas::try_new`] to get an
    /// error instead.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        let width = width.clamp(1, MAX_SIDE);
        let height = height.clamp(1, MAX_SIDE);
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(n * 3);
        for _ in 0..n {
            data.extend_from_slice(&background);
        }
        Canvas {
            width,
            height,
            data,
            clip: (0, 0, i64::from(width), i64::from(height)),
        }
    }

    /// Like [`Canvas::new`], but a size of zero or above [`MAX_SIDE`] is an
    /// [`IoError::InvalidParameter`].
    pub fn try_new(width: u32, height: u32, background: [u8; 3]) -> Result<Self, IoError> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(IoError::InvalidParameter(format!(
                "canvas size {width} x {height} outside 1..={MAX_SIDE}"
            )));
        }
        Ok(Canvas::new(width, height, background))
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The raw pixels, row by row, 3 bytes (R, G, B) per pixel.
    pub fn as_rgb(&self) -> &[u8] {
        &self.data
    }

    /// The colour of pixel `(x, y)`, or `None` outside the canvas.
    pub fn pixel(&self, x: i32, y: i32) -> Option<[u8; 3]> {
        if x < 0 || y < 0 || x as u32 >= self.width || y as u32 >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }

    /// Restricts all further drawing to the rectangle with top-left corner
    /// `(x, y)` and size `w` x `h` (intersected with the canvas).
    pub fn set_clip(&mut self, x: i32, y: i32, w: u32, h: u32) {
        let (x0, y0) = (i64::from(x).max(0), i64::from(y).max(0));
        let x1 = (i64::from(x) + i64::from(w)).min(i64::from(self.width));
        let y1 = (i64::from(y) + i64::from(h)).min(i64::from(self.height));
        self.clip = (x0, y0, x1.max(x0), y1.max(y0));
    }

    /// Removes the clip rectangle (drawing is clipped to the canvas only).
    pub fn reset_clip(&mut self) {
        self.clip = (0, 0, i64::from(self.width), i64::from(self.height));
    }

    #[inline]
    fn index(&self, x: i64, y: i64) -> Option<usize> {
        let (x0, y0, x1, y1) = self.clip;
        if x < x0 || y < y0 || x >= x1 || y >= y1 {
            return None;
        }
        Some(3 * (y as usize * self.width as usize + x as usize))
    }

    /// Sets pixel `(x, y)` to `colour` (ignored outside the canvas or clip).
    pub fn set_pixel(&mut self, x: i32, y: i32, colour: [u8; 3]) {
        self.put(i64::from(x), i64::from(y), colour);
    }

    #[inline]
    fn put(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if let Some(i) = self.index(x, y) {
            self.data[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// Blends `colour` over pixel `(x, y)` with opacity `alpha` in `[0, 1]`.
    pub fn blend_pixel(&mut self, x: i32, y: i32, colour: [u8; 3], alpha: f64) {
        self.blend(i64::from(x), i64::from(y), colour, alpha);
    }

    #[inline]
    fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f64) {
        if alpha.is_nan() || alpha <= 0.0 {
            return;
        }
        if alpha >= 1.0 {
            return self.put(x, y, colour);
        }
        if let Some(i) = self.index(x, y) {
            for k in 0..3 {
                let old = f64::from(self.data[i + k]);
                let new = f64::from(colour[k]);
                self.data[i + k] = (old + (new - old) * alpha).round().clamp(0.0, 255.0) as u8;
            }
        }
    }

    /// Fills the `w` x `h` rectangle whose top-left pixel is `(x, y)`.
    pub fn fill_rect(&mut self, x: i32, y: i32, w: u32, h: u32, colour: [u8; 3]) {
        let (cx0, cy0, cx1, cy1) = self.clip;
        let x0 = i64::from(x).max(cx0);
        let y0 = i64::from(y).max(cy0);
        let x1 = (i64::from(x) + i64::from(w)).min(cx1);
        let y1 = (i64::from(y) + i64::from(h)).min(cy1);
        for yy in y0..y1 {
            for xx in x0..x1 {
                self.put(xx, yy, colour);
            }
        }
    }

    /// Draws the 1-pixel outline of the `w` x `h` rectangle whose top-left
    /// pixel is `(x, y)`.
    pub fn stroke_rect(&mut self, x: i32, y: i32, w: u32, h: u32, colour: [u8; 3]) {
        if w == 0 || h == 0 {
            return;
        }
        let right =
            (i64::from(x) + i64::from(w) - 1).clamp(i64::from(i32::MIN), i64::from(i32::MAX));
        let bottom =
            (i64::from(y) + i64::from(h) - 1).clamp(i64::from(i32::MIN), i64::from(i32::MAX));
        self.fill_rect(x, y, w, 1, colour);
        self.fill_rect(x, bottom as i32, w, 1, colour);
        self.fill_rect(x, y, 1, h, colour);
        self.fill_rect(right as i32, y, 1, h, colour);
    }

    /// Draws a 1-pixel line from `(x0, y0)` to `(x1, y1)`, both ends included
    /// (Bresenham's algorithm).
    pub fn draw_line(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, colour: [u8; 3]) {
        // Clip to the canvas first so that far-away end points cost nothing.
        let (cx0, cy0, cx1, cy1) = self.clip;
        let Some((ax, ay, bx, by)) = clip_segment(
            (f64::from(x0), f64::from(y0)),
            (f64::from(x1), f64::from(y1)),
            (cx0 as f64 - 1.0, cy0 as f64 - 1.0, cx1 as f64, cy1 as f64),
        ) else {
            return;
        };
        let (mut x, mut y) = (ax.round() as i64, ay.round() as i64);
        let (xe, ye) = (bx.round() as i64, by.round() as i64);
        let dx = (xe - x).abs();
        let dy = -(ye - y).abs();
        let sx = if x < xe { 1 } else { -1 };
        let sy = if y < ye { 1 } else { -1 };
        let mut err = dx + dy;
        loop {
            self.put(x, y, colour);
            if x == xe && y == ye {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// Draws an anti-aliased line of the given `width` (pixels) with round
    /// caps between two points in continuous pixel coordinates.
    ///
    /// Non-finite coordinates or widths draw nothing.
    pub fn draw_thick_line(
        &mut self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        width: f64,
        colour: [u8; 3],
    ) {
        if !(width.is_finite() && width > 0.0) {
            return;
        }
        let r = width / 2.0;
        let (cx0, cy0, cx1, cy1) = self.clip;
        let Some((ax, ay, bx, by)) = clip_segment(
            (x0, y0),
            (x1, y1),
            (
                cx0 as f64 - r - 1.0,
                cy0 as f64 - r - 1.0,
                cx1 as f64 + r + 1.0,
                cy1 as f64 + r + 1.0,
            ),
        ) else {
            return;
        };
        let xmin = ((ax.min(bx) - r - 1.0).floor() as i64).max(cx0);
        let xmax = ((ax.max(bx) + r + 1.0).ceil() as i64).min(cx1 - 1);
        let ymin = ((ay.min(by) - r - 1.0).floor() as i64).max(cy0);
        let ymax = ((ay.max(by) + r + 1.0).ceil() as i64).min(cy1 - 1);
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        for py in ymin..=ymax {
            for px in xmin..=xmax {
                let (qx, qy) = (px as f64 + 0.5, py as f64 + 0.5);
                let t = if len2 > 0.0 {
                    (((qx - ax) * dx + (qy - ay) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ex, ey) = (qx - (ax + t * dx), qy - (ay + t * dy));
                let d = (ex * ex + ey * ey).sqrt();
                self.blend(px, py, colour, (r + 0.5 - d).min(1.0));
            }
        }
    }

    /// Draws a filled, anti-aliased disc centred at `(cx, cy)` (continuous
    /// pixel coordinates: the centre of pixel `(i, j)` is `(i + 0.5, j + 0.5)`).
    ///
    /// Non-finite or non-positive radii draw nothing.
    pub fn draw_disc(&mut self, cx: f64, cy: f64, radius: f64, colour: [u8; 3]) {
        if !(radius.is_finite() && radius > 0.0 && cx.is_finite() && cy.is_finite()) {
            return;
        }
        let (cx0, cy0, cx1, cy1) = self.clip;
        let xmin = ((cx - radius - 1.0).floor().max(cx0 as f64)) as i64;
        let xmax = ((cx + radius + 1.0).ceil().min(cx1 as f64 - 1.0)) as i64;
        let ymin = ((cy - radius - 1.0).floor().max(cy0 as f64)) as i64;
        let ymax = ((cy + radius + 1.0).ceil().min(cy1 as f64 - 1.0)) as i64;
        for py in ymin..=ymax {
            let dy = py as f64 + 0.5 - cy;
            for px in xmin..=xmax {
                let dx = px as f64 + 0.5 - cx;
                let d = (dx * dx + dy * dy).sqrt();
                self.blend(px, py, colour, (radius + 0.5 - d).min(1.0));
            }
        }
    }

    /// Width in pixels of `text` drawn at `scale` (the widest line when the
    /// text has several lines).
    pub fn text_width(text: &str, scale: u32) -> u32 {
        let scale = scale.clamp(1, 16);
        text.split('\n')
            .map(|line| {
                let n = line.chars().count() as u32;
                if n == 0 {
                    0
                } else {
                    (n * font::ADVANCE - 1) * scale
                }
            })
            .max()
            .unwrap_or(0)
    }

    /// Height in pixels of one line of text at `scale`, descenders included.
    pub fn text_height(scale: u32) -> u32 {
        font::GLYPH_HEIGHT * scale.clamp(1, 16)
    }

    /// Draws `text` with the built-in 5x9 bitmap font, each font pixel
    /// enlarged to `scale` x `scale` screen pixels (`scale` is clamped to
    /// `1..=16`; 2 is a good size for labels).
    ///
    /// `(x, y)` is the top-left corner of the first character cell; capitals
    /// occupy the top 7 rows of the 9-row cell. `'\n'` starts a new line.
    /// Characters outside printable ASCII are drawn as a hollow box.
    pub fn draw_text(&mut self, x: i32, y: i32, text: &str, colour: [u8; 3], scale: u32) {
        self.text_impl(x, y, text, colour, scale, false);
    }

    /// Draws `text` rotated 90 degrees counter-clockwise (reading from bottom
    /// to top), as for a y-axis label. `(x, y)` is the top-left corner of the
    /// rotated text's bounding box, which is
    /// [`text_height`](Canvas::text_height) wide and
    /// [`text_width`](Canvas::text_width) tall.
    pub fn draw_text_vertical(&mut self, x: i32, y: i32, text: &str, colour: [u8; 3], scale: u32) {
        self.text_impl(x, y, text, colour, scale, true);
    }

    fn text_impl(
        &mut self,
        x: i32,
        y: i32,
        text: &str,
        colour: [u8; 3],
        scale: u32,
        vertical: bool,
    ) {
        let s = i64::from(scale.clamp(1, 16));
        let total = i64::from(Canvas::text_width(text, scale));
        for (line_no, line) in text.split('\n').enumerate() {
            let line_off = line_no as i64 * i64::from(font::LINE_HEIGHT) * s;
            for (i, c) in line.chars().enumerate() {
                let g = font::glyph(c);
                let char_off = i as i64 * i64::from(font::ADVANCE) * s;
                for (row, bits) in g.iter().enumerate() {
                    for col in 0..font::GLYPH_WIDTH {
                        if bits & (0b10000 >> col) == 0 {
                            continue;
                        }
                        // Position of this font pixel in unrotated text space.
                        let u = char_off + i64::from(col) * s;
                        let v = line_off + row as i64 * s;
                        for a in 0..s {
                            for b in 0..s {
                                let (px, py) = if vertical {
                                    // Rotate 90 degrees counter-clockwise.
                                    (i64::from(x) + v + b, i64::from(y) + total - 1 - (u + a))
                                } else {
                                    (i64::from(x) + u + a, i64::from(y) + v + b)
                                };
                                self.put(px, py, colour);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Encodes the canvas as an 8-bit RGB PNG in memory.
    pub fn encode_png(&self) -> Result<Vec<u8>, IoError> {
        let mut out = Vec::new();
        let err = |e: png::EncodingError| IoError::Png {
            path: Default::default(),
            message: e.to_string(),
        };
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(err)?;
            writer.write_image_data(&self.data).map_err(err)?;
            writer.finish().map_err(err)?;
        }
        Ok(out)
    }

    /// Writes the canvas to `path` as a PNG (atomically: through a temporary
    /// file in the same directory).
    pub fn save_png(&self, path: &Path) -> Result<(), IoError> {
        let bytes = self.encode_png().map_err(|e| match e {
            IoError::Png { message, .. } => IoError::Png {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })?;
        write_atomic(path, |w| std::io::Write::write_all(w, &bytes))
    }
}

/// Clips the segment `a`-`b` to the rectangle `(x0, y0, x1, y1)`
/// (Liang-Barsky). `None` when nothing is inside or a coordinate is not
/// finite.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    rect: (f64, f64, f64, f64),
) -> Option<(f64, f64, f64, f64)> {
    if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
        return None;
    }
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let checks = [
        (-dx, a.0 - rect.0),
        (dx, rect.2 - a.0),
        (-dy, a.1 - rect.1),
        (dy, rect.3 - a.1),
    ];
    for (p, q) in checks {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((a.0 + t0 * dx, a.1 + t0 * dy, a.0 + t1 * dx, a.1 + t1 * dy))
}
