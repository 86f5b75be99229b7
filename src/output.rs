//! Writing a solver's state: VTK frames for ParaView, PNG snapshots.

use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{particle_snapshot, Colormap, SnapshotOptions};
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
    /// Horizontal velocity (m/s).
    HorizontalVelocity,
}

/// Writes a PNG snapshot of a 2-D run (fluid and boundary particles) over
/// the box `x_range × y_range` (m).
pub fn snapshot<K: Kernel<2>, E: Eos, R: Rheology>(
    s: &Solver<K, E, R, 2>,
    path: &Path,
    colour_by: ColourBy,
    x_range: (f64, f64),
    y_range: (f64, f64),
    title: &str,
) -> Result<(), IoError> {
    let p = s.particles();
    let pos: Vec<[f64; 2]> = p.position.iter().map(|x| [x[0], x[1]]).collect();
    let nphase = s.materials().len();
    let (values, colormap, label, range): (Vec<f64>, Colormap, String, Option<(f64, f64)>) =
        match colour_by {
            ColourBy::Phase => (
                (0..p.len())
                    .map(|i| {
                        if p.kind[i].is_fluid() {
                            p.phase[i] as f64
                        } else {
                            nphase as f64
                        }
                    })
                    .collect(),
                Colormap::Phases,
                format!("phase ({} = walls)", nphase),
                Some((0.0, nphase as f64)),
            ),
            ColourBy::HorizontalVelocity => (
                (0..p.len())
                    .map(|i| {
                        if p.kind[i].is_fluid() {
                            p.velocity[i][0]
                        } else {
                            f64::NAN
                        }
                    })
                    .collect(),
                Colormap::Coolwarm,
                "u (m/s)".to_string(),
                None,
            ),
        };
    let opts = SnapshotOptions {
        width_px: 1200,
        title: format!("{title}   t = {:.3} s", s.time()),
        x_range,
        y_range,
        colormap,
        value_range: range,
        value_label: label,
        marker_radius_m: 0.5 * s.particle_spacing(),
    };
    particle_snapshot(path, &opts, &pos, &values)
}
