//! Writing a solver's state: VTK frames for ParaView, PNG snapshots.

use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{
    material_colour, render_snapshot, Colormap, Picture, SnapshotOptions, WALL_COLOUR,
};
use crate::io::vtk::{PointData, PvdSeries};
use crate::io::IoError;
use crate::kernels::Kernel;
use crate::rheology::Rheology;
use std::path::{Path, PathBuf};

/// A VTK time series (`<dir>/<name>.pvd` + one `.vtu` per frame) with
/// position, velocity, pressure, density, phase, kind, id, viscosity and
/// overburden per particle.
pub struct VtkOutput {
    series: PvdSeries,
}

fn pad3<const D: usize>(v: &nalgebra::SVector<f64, D>) -> [f64; 3] {
    let mut o = [0.0; 3];
    for d in 0..D.min(3) {
        o[d] = v[d];
    }
    o
}

impl VtkOutput {
    /// Creates the folder and the series.
    pub fn new(dir: &Path, name: &str) -> Result<Self, IoError> {
        Ok(Self {
            series: PvdSeries::new(dir, name)?,
        })
    }

    /// Goes on with the series of a run resumed at time `t0`
    /// ([`PvdSeries::resume`]): frames up to `t0` kept, numbering continued.
    pub fn resume(dir: &Path, name: &str, t0: f64) -> Result<Self, IoError> {
        Ok(Self {
            series: PvdSeries::resume(dir, name, t0)?,
        })
    }

    /// Writes the solver's current state as one frame.
    pub fn write<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        s: &Solver<K, E, R, D>,
    ) -> Result<PathBuf, IoError> {
        let p = s.particles();
        let pos: Vec<[f64; 3]> = p.position.iter().map(pad3).collect();
        let vel: Vec<[f64; 3]> = p.velocity.iter().map(pad3).collect();
        let phase: Vec<u32> = p.phase.iter().map(|&x| x as u32).collect();
        let kind: Vec<u32> = p.kind.iter().map(|&k| k as u32).collect();
        let data = [
            PointData::Vector {
                name: "velocity",
                values: &vel,
            },
            PointData::Scalar {
                name: "pressure",
                values: s.pressure(),
            },
            PointData::Scalar {
                name: "density",
                values: &p.density,
            },
            PointData::ScalarU32 {
                name: "phase",
                values: &phase,
            },
            PointData::ScalarU32 {
                name: "kind",
                values: &kind,
            },
            PointData::ScalarU32 {
                name: "id",
                values: &p.id,
            },
            PointData::Scalar {
                name: "viscosity",
                values: s.viscosity(),
            },
            PointData::Scalar {
                name: "overburden",
                values: s.overburden(),
            },
        ];
        self.series.write_frame(s.time(), &pos, &data)
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.series.frames()
    }
}

/// What a snapshot is coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourBy {
    /// Phase (walls grey).
    Phase,
    /// Horizontal velocity `u` along x (m/s).
    HorizontalVelocity,
    /// Speed `|v|` (m/s).
    Speed,
}

impl ColourBy {
    /// Tag of the quantity in file names.
    pub fn tag(self) -> &'static str {
        match self {
            ColourBy::Phase => "phase",
            ColourBy::HorizontalVelocity => "u",
            ColourBy::Speed => "speed",
        }
    }
}

/// What a snapshot shows: two axes of the positions over a window, the
/// particles of a slab only (a slice of a 3-D run), drawn in the order of
/// a depth axis (the nearest on top).
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Name in file names (`snapshot_<name>_<quantity>_t<t>.png`; empty:
    /// `snapshot_<quantity>_t<t>.png`).
    pub name: String,
    /// The axes drawn horizontally and vertically (0 = x, 1 = y, 2 = z).
    pub axes: [usize; 2],
    /// Window along the two axes (m).
    pub window: ((f64, f64), (f64, f64)),
    /// Only particles with `lo <= x[axis] < hi`: `(axis, lo, hi)`.
    pub slab: Option<(usize, f64, f64)>,
    /// Particles drawn by increasing coordinate along this axis, so that
    /// the highest (a plan view along z) is on top; `None`: storage order.
    pub depth: Option<usize>,
}

impl View {
    /// The x–y plane of a 2-D run over `x_range × y_range` (m).
    pub fn plane(x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        Self {
            name: String::new(),
            axes: [0, 1],
            window: (x_range, y_range),
            slab: None,
            depth: None,
        }
    }

    /// A side view of a 3-D run (x horizontal, z up) of the slab
    /// `y_lo <= y < y_hi`.
    pub fn side(x_range: (f64, f64), z_range: (f64, f64), y_lo: f64, y_hi: f64) -> Self {
        Self {
            name: "side".into(),
            axes: [0, 2],
            window: (x_range, z_range),
            slab: Some((1, y_lo, y_hi)),
            depth: None,
        }
    }

    /// A plan view of a 3-D run from above (x horizontal, y up), the
    /// highest particle of each column on top.
    pub fn plan(x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        Self {
            name: "plan".into(),
            axes: [0, 1],
            window: (x_range, y_range),
            slab: None,
            depth: Some(2),
        }
    }
}

/// The velocity scale of a run's snapshots (m/s): `√(2 g H)`, the speed of
/// a fall through the height `H` of the view's window, so that every
/// snapshot of a run (and of a resumed run) shares one colour scale; u is
/// drawn over ±U, |v| over [0, U].
pub fn free_fall_scale(g: f64, window_height: f64) -> f64 {
    (2.0 * g.abs() * window_height.abs()).sqrt()
}

/// Writes a PNG snapshot of a 2-D run (fluid and boundary particles) over
/// the box `x_range × y_range` (m), velocities on the free-fall scale of
/// that box ([`free_fall_scale`]).
pub fn snapshot<K: Kernel<2>, E: Eos, R: Rheology>(
    s: &Solver<K, E, R, 2>,
    path: &Path,
    colour_by: ColourBy,
    x_range: (f64, f64),
    y_range: (f64, f64),
    title: &str,
) -> Result<(), IoError> {
    let u = free_fall_scale(s.gravity().norm(), y_range.1 - y_range.0);
    snapshot_view(
        s,
        path,
        colour_by,
        &View::plane(x_range, y_range),
        title,
        Some(u),
    )
}

/// Writes a PNG snapshot (1200 px wide) of a run in any dimension as
/// `view` shows it; see [`snapshot_picture`].
pub fn snapshot_view<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    s: &Solver<K, E, R, D>,
    path: &Path,
    colour_by: ColourBy,
    view: &View,
    title: &str,
    velocity_scale: Option<f64>,
) -> Result<(), IoError> {
    snapshot_picture(s, colour_by, view, title, 1200, velocity_scale)?.save_png(path)
}

/// A snapshot of a run as `view` shows it, `width_px` wide: fluid
/// particles coloured by `colour_by` (walls grey), each a disc of its
/// spacing. Phases take the colour of their material's name
/// ([`material_colour`]), the same in every run; velocities take the scale
/// `velocity_scale` (u over ±U, |v| over [0, U]; `None`: this frame's
/// range), stated under the colour bar.
pub fn snapshot_picture<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    s: &Solver<K, E, R, D>,
    colour_by: ColourBy,
    view: &View,
    title: &str,
    width_px: u32,
    velocity_scale: Option<f64>,
) -> Result<Picture, IoError> {
    let p = s.particles();
    let [ax, ay] = view.axes;
    for (what, a) in [("horizontal", ax), ("vertical", ay)] {
        if a >= D {
            return Err(IoError::InvalidParameter(format!(
                "snapshot {what} axis {a} of a {D}-D run"
            )));
        }
    }
    let mut order: Vec<usize> = (0..p.len())
        .filter(|&i| match view.slab {
            Some((a, lo, hi)) if a < D => {
                let x = p.position[i][a];
                x >= lo && x < hi
            }
            _ => true,
        })
        .collect();
    if let Some(a) = view.depth.filter(|&a| a < D) {
        // Stable: ties keep the storage order, so the picture is the same
        // whatever the thread count.
        order.sort_by(|&i, &j| p.position[i][a].total_cmp(&p.position[j][a]));
    }
    let pos: Vec<[f64; 2]> = order
        .iter()
        .map(|&i| [p.position[i][ax], p.position[i][ay]])
        .collect();
    let nphase = s.materials().len();
    let fluid_or_nan = |i: usize, v: f64| if p.kind[i].is_fluid() { v } else { f64::NAN };
    let scale = velocity_scale.filter(|u| u.is_finite() && *u > 0.0);
    // U is √(2 g H) of the window unless the run set its own.
    let note = |u: f64| format!("fixed for the run:\nU = {u:.3} m/s");
    let per_frame = "this frame's range".to_string();
    let mut categories = Vec::new();
    let (values, colormap, label, range, scale_note) = match colour_by {
        ColourBy::Phase => {
            categories = s
                .materials()
                .iter()
                .enumerate()
                .map(|(k, m)| (m.name.clone(), material_colour(&m.name, k)))
                .collect();
            categories.push(("walls".to_string(), WALL_COLOUR));
            (
                order
                    .iter()
                    .map(|&i| {
                        if p.kind[i].is_fluid() {
                            p.phase[i] as f64
                        } else {
                            nphase as f64
                        }
                    })
                    .collect(),
                Colormap::Phases,
                String::new(),
                None,
                String::new(),
            )
        }
        ColourBy::HorizontalVelocity => (
            order
                .iter()
                .map(|&i| fluid_or_nan(i, p.velocity[i][0]))
                .collect::<Vec<f64>>(),
            Colormap::Coolwarm,
            "u (m/s)".to_string(),
            scale.map(|u| (-u, u)),
            scale.map_or(per_frame, note),
        ),
        ColourBy::Speed => (
            order
                .iter()
                .map(|&i| fluid_or_nan(i, p.velocity[i].norm()))
                .collect(),
            Colormap::Viridis,
            "|v| (m/s)".to_string(),
            scale.map(|u| (0.0, u)),
            scale.map_or(per_frame, note),
        ),
    };
    const NAMES: [&str; 3] = ["x (m)", "y (m)", "z (m)"];
    let opts = SnapshotOptions {
        width_px,
        title: format!("{title}   t = {:.3} s", s.time()),
        x_range: view.window.0,
        y_range: view.window.1,
        colormap,
        value_range: range,
        value_label: label,
        scale_note,
        marker_radius_m: 0.5 * s.particle_spacing(),
        axis_labels: (NAMES[ax].to_string(), NAMES[ay].to_string()),
        categories,
    };
    render_snapshot(&opts, &pos, &values)
}
