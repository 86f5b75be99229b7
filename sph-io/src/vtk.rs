//! VTK XML output for ParaView: one `.vtu` file per output step and a `.pvd`
//! collection that ties the steps into a time series.
//!
//! Files are `UnstructuredGrid`s with one `VTK_VERTEX` cell per particle.
//! Arrays are stored inline as base64-encoded little-endian binary with a
//! `UInt64` size header (`format="binary"`, `header_type="UInt64"`),
//! positions and real-valued fields as `Float64`.
//!
//! ```
//! use sph_io::vtk::{write_vtu, PointData};
//! # fn main() -> Result<(), sph_io::IoError> {
//! let path = std::env::temp_dir().join(format!("sph-io-vtk-doc-{}.vtu", std::process::id()));
//! let positions = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]];
//! let rho = [1000.0, 1001.5];
//! write_vtu(&path, &positions, &[PointData::Scalar { name: "density", values: &rho }])?;
//! # std::fs::remove_file(&path).ok();
//! # Ok(())
//! # }
//! ```

use std::collections::HashSet;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::atomic::write_atomic;
use crate::base64::Base64Writer;
use crate::IoError;

/// One per-particle data array to store in a `.vtu` file.
///
/// Each array must have exactly one entry per position.
#[derive(Debug, Clone, Copy)]
pub enum PointData<'a> {
    /// A real scalar field (density, pressure, ...), stored as `Float64`.
    Scalar {
        /// Array name shown in ParaView.
        name: &'a str,
        /// One value per particle.
        values: &'a [f64],
    },
    /// An integer field (phase index, particle id, ...), stored as `UInt32`.
    ScalarU32 {
        /// Array name shown in ParaView.
        name: &'a str,
        /// One value per particle.
        values: &'a [u32],
    },
    /// A 3-component vector field (velocity, force, ...), stored as
    /// `Float64` with `NumberOfComponents="3"`. 2-D runs set z to 0.
    Vector {
        /// Array name shown in ParaView.
        name: &'a str,
        /// One vector per particle.
        values: &'a [[f64; 3]],
    },
}

impl PointData<'_> {
    /// The array's name.
    pub fn name(&self) -> &str {
        match self {
            PointData::Scalar { name, .. }
            | PointData::ScalarU32 { name, .. }
            | PointData::Vector { name, .. } => name,
        }
    }

    /// Number of entries (particles) in the array.
    pub fn len(&self) -> usize {
        match self {
            PointData::Scalar { values, .. } => values.len(),
            PointData::ScalarU32 { values, .. } => values.len(),
            PointData::Vector { values, .. } => values.len(),
        }
    }

    /// Whether the array has no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Components per entry (1 for scalars, 3 for vectors).
    pub fn components(&self) -> usize {
        match self {
            PointData::Vector { .. } => 3,
            _ => 1,
        }
    }

    fn vtk_type(&self) -> &'static str {
        match self {
            PointData::ScalarU32 { .. } => "UInt32",
            _ => "Float64",
        }
    }
}

/// Escapes a string for use inside a double-quoted XML attribute.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Checks array names and lengths against the number of positions.
fn validate(n: usize, data: &[PointData]) -> Result<(), IoError> {
    let mut seen = HashSet::new();
    for d in data {
        let name = d.name();
        if name.trim().is_empty() {
            return Err(IoError::InvalidParameter(
                "point-data array with an empty name".into(),
            ));
        }
        if name.chars().any(|c| c.is_control()) {
            return Err(IoError::InvalidParameter(format!(
                "point-data array name {name:?} contains control characters"
            )));
        }
        if !seen.insert(name) {
            return Err(IoError::InvalidParameter(format!(
                "duplicate point-data array name `{name}`"
            )));
        }
        if d.len() != n {
            return Err(IoError::LengthMismatch {
                field: name.to_string(),
                expected: n,
                actual: d.len(),
            });
        }
    }
    Ok(())
}

/// Writes one binary data array: the 8-byte little-endian size header and the
/// data, base64-encoded as one stream.
fn write_binary_array<W: Write, T: Copy, const N: usize>(
    out: &mut W,
    values: &[T],
    to_bytes: impl Fn(T) -> [u8; N],
) -> io::Result<()> {
    let n_bytes = (values.len() as u64) * (N as u64);
    let mut enc = Base64Writer::new(out);
    enc.push(&n_bytes.to_le_bytes())?;
    let mut chunk = Vec::with_capacity(N * 1024);
    for block in values.chunks(1024) {
        chunk.clear();
        for &v in block {
            chunk.extend_from_slice(&to_bytes(v));
        }
        enc.push(&chunk)?;
    }
    enc.finish()
}

fn vec3_bytes(v: [f64; 3]) -> [u8; 24] {
    let mut b = [0u8; 24];
    for (k, c) in v.iter().enumerate() {
        b[8 * k..8 * k + 8].copy_from_slice(&c.to_le_bytes());
    }
    b
}

fn write_vtu_body<W: Write>(
    out: &mut W,
    positions: &[[f64; 3]],
    data: &[PointData],
) -> io::Result<()> {
    let n = positions.len();
    writeln!(out, "<?xml version=\"1.0\"?>")?;
    writeln!(
        out,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(out, "  <UnstructuredGrid>")?;
    writeln!(
        out,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    )?;

    // Active attributes: the first scalar and the first vector array.
    let first_scalar = data.iter().find(|d| d.components() == 1);
    let first_vector = data.iter().find(|d| d.components() == 3);
    write!(out, "      <PointData")?;
    if let Some(s) = first_scalar {
        write!(out, " Scalars=\"{}\"", xml_escape(s.name()))?;
    }
    if let Some(v) = first_vector {
        write!(out, " Vectors=\"{}\"", xml_escape(v.name()))?;
    }
    writeln!(out, ">")?;
    for d in data {
        write!(
            out,
            "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">",
            d.vtk_type(),
            xml_escape(d.name()),
            d.components()
        )?;
        match d {
            PointData::Scalar { values, .. } => {
                write_binary_array(out, values, |v: f64| v.to_le_bytes())?
            }
            PointData::ScalarU32 { values, .. } => {
                write_binary_array(out, values, |v: u32| v.to_le_bytes())?
            }
            PointData::Vector { values, .. } => write_binary_array(out, values, vec3_bytes)?,
        }
        writeln!(out, "</DataArray>")?;
    }
    writeln!(out, "      </PointData>")?;

    writeln!(out, "      <Points>")?;
    write!(
        out,
        "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"binary\">"
    )?;
    write_binary_array(out, positions, vec3_bytes)?;
    writeln!(out, "</DataArray>")?;
    writeln!(out, "      </Points>")?;

    // One VTK_VERTEX (type 1) cell per point: connectivity i, offsets i + 1.
    writeln!(out, "      <Cells>")?;
    write!(
        out,
        "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">"
    )?;
    let ids: Vec<i64> = (0..n as i64).collect();
    write_binary_array(out, &ids, |v: i64| v.to_le_bytes())?;
    writeln!(out, "</DataArray>")?;
    write!(
        out,
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">"
    )?;
    write_binary_array(out, &ids, |v: i64| (v + 1).to_le_bytes())?;
    writeln!(out, "</DataArray>")?;
    write!(
        out,
        "        <DataArray type=\"UInt8\" Name=\"types\" format=\"binary\">"
    )?;
    let types = vec![1u8; n];
    write_binary_array(out, &types, |v: u8| [v])?;
    writeln!(out, "</DataArray>")?;
    writeln!(out, "      </Cells>")?;

    writeln!(out, "    </Piece>")?;
    writeln!(out, "  </UnstructuredGrid>")?;
    writeln!(out, "</VTKFile>")?;
    Ok(())
}

/// Writes particles and their data as a VTK XML `UnstructuredGrid` (`.vtu`).
///
/// Every data array must have one entry per position, array names must be
/// non-empty and unique. Zero particles is allowed (an empty but valid file).
/// Non-finite values are written as they are (ParaView shows NaN as such).
///
/// The file is written to a temporary file in the same directory and renamed
/// over `path`, so readers never see a partial file.
///
/// # Errors
/// [`IoError::LengthMismatch`] when an array's length differs from the number
/// of positions, [`IoError::InvalidParameter`] for empty or duplicate names,
/// [`IoError::Io`] when the file cannot be written.
pub fn write_vtu(path: &Path, positions: &[[f64; 3]], data: &[PointData]) -> Result<(), IoError> {
    validate(positions.len(), data)?;
    write_atomic(path, |w| write_vtu_body(w, positions, data))
}

/// Writes a parallel `.pvtu` file that ties the `.vtu` pieces of one
/// frame (one per process of a distributed run, written with
/// [`write_vtu`] and the same arrays) into one data set: ParaView opens it
/// as a whole. `pieces` are file names relative to the `.pvtu`'s
/// directory; `data` gives the arrays' names, types and components (their
/// values are not read).
///
/// # Errors
/// [`IoError::InvalidParameter`] for no pieces or for empty or duplicate
/// array names, [`IoError::Io`] when the file cannot be written.
pub fn write_pvtu(path: &Path, pieces: &[String], data: &[PointData]) -> Result<(), IoError> {
    if pieces.is_empty() {
        return Err(IoError::InvalidParameter(
            "a .pvtu needs at least one piece".into(),
        ));
    }
    let mut seen = HashSet::new();
    for d in data {
        if d.name().trim().is_empty() || !seen.insert(d.name()) {
            return Err(IoError::InvalidParameter(format!(
                "array name {:?} is empty or repeated",
                d.name()
            )));
        }
    }
    write_atomic(path, |out| {
        writeln!(out, "<?xml version=\"1.0\"?>")?;
        writeln!(
            out,
            "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        )?;
        writeln!(out, "  <PUnstructuredGrid GhostLevel=\"0\">")?;
        writeln!(out, "    <PPointData>")?;
        for d in data {
            writeln!(
                out,
                "      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>",
                d.vtk_type(),
                xml_escape(d.name()),
                d.components()
            )?;
        }
        writeln!(out, "    </PPointData>")?;
        writeln!(out, "    <PPoints>")?;
        writeln!(
            out,
            "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>"
        )?;
        writeln!(out, "    </PPoints>")?;
        for piece in pieces {
            writeln!(out, "    <Piece Source=\"{}\"/>", xml_escape(piece))?;
        }
        writeln!(out, "  </PUnstructuredGrid>")?;
        writeln!(out, "</VTKFile>")?;
        Ok(())
    })
}

/// A ParaView time series: numbered `.vtu` frames plus a `.pvd` collection
/// that lists them with their times.
///
/// The `.pvd` file is rewritten after every frame, so the series on disk is
/// always complete up to the last frame written, even if the run stops.
///
/// ```
/// use sph_io::vtk::{PointData, PvdSeries};
/// # fn main() -> Result<(), sph_io::IoError> {
/// let dir = std::env::temp_dir().join(format!("sph-io-pvd-doc-{}", std::process::id()));
/// let mut series = PvdSeries::new(&dir, "dam_break")?;
/// let path = series.write_frame(0.0, &[[0.0, 0.0, 0.0]], &[])?;
/// assert!(path.ends_with("dam_break_00000.vtu"));
/// assert!(dir.join("dam_break.pvd").exists());
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok(())
/// # }
/// ```
#[derive(Debug, Clone)]
pub struct PvdSeries {
    dir: PathBuf,
    base_name: String,
    /// (time, file name relative to `dir`) for every frame written.
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// Starts a new series in `dir` (created if missing) with files named
    /// `<base_name>_<NNNNN>.vtu` and `<base_name>.pvd`.
    ///
    /// Existing files with these names are overwritten as frames are written.
    ///
    /// # Errors
    /// [`IoError::InvalidParameter`] when `base_name` is empty or contains a
    /// path separator or control characters; [`IoError::Io`] when the
    /// directory cannot be created.
    pub fn new(dir: &Path, base_name: &str) -> Result<Self, IoError> {
        if base_name.is_empty()
            || base_name == "."
            || base_name == ".."
            || base_name
                .chars()
                .any(|c| c == '/' || c == '\\' || c.is_control())
        {
            return Err(IoError::InvalidParameter(format!(
                "invalid series base name {base_name:?} (must be a plain file-name stem)"
            )));
        }
        crate::atomic::writable_dir(dir)?;
        Ok(PvdSeries {
            dir: dir.to_path_buf(),
            base_name: base_name.to_string(),
            entries: Vec::new(),
        })
    }

    /// Goes on with the series `<base_name>.pvd` in `dir` for a run resumed
    /// at time `t0`: the frames it lists up to `t0` (whose `.vtu` files
    /// exist) are kept, later ones dropped, and the next frame takes the
    /// number after the last kept one, so that the series reads as the
    /// uninterrupted run's. Without a `.pvd` file it starts a new series.
    ///
    /// The `.pvd` is read as this type writes it (one `<DataSet …/>` per
    /// line); it is not a general XML reader.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn resume(dir: &Path, base_name: &str, t0: f64) -> Result<Self, IoError> {
        let mut series = Self::new(dir, base_name)?;
        let text = std::fs::read_to_string(series.pvd_path()).unwrap_or_default();
        let attribute = |line: &str, name: &str| -> Option<String> {
            let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
            let len = line[start..].find('"')?;
            Some(line[start..start + len].to_string())
        };
        let eps = 1e-9 * t0.abs().max(1e-9);
        for line in text
            .lines()
            .filter(|l| l.trim_start().starts_with("<DataSet"))
        {
            let (Some(time), Some(file)) = (attribute(line, "timestep"), attribute(line, "file"))
            else {
                continue;
            };
            let expected = format!("{}_{:05}.vtu", base_name, series.entries.len());
            match time.parse::<f64>() {
                Ok(t) if t <= t0 + eps && file == expected && dir.join(&file).is_file() => {
                    series.entries.push((t, file));
                }
                _ => break,
            }
        }
        series.write_pvd()?;
        Ok(series)
    }

    /// Writes the next frame at simulation time `time` and rewrites the
    /// `.pvd` file; returns the path of the new `.vtu` file.
    ///
    /// # Errors
    /// As [`write_vtu`], plus [`IoError::InvalidParameter`] for a non-finite
    /// `time`. On error the frame is not counted and the `.pvd` file still
    /// lists exactly the earlier frames.
    pub fn write_frame(
        &mut self,
        time: f64,
        positions: &[[f64; 3]],
        data: &[PointData],
    ) -> Result<PathBuf, IoError> {
        if !time.is_finite() {
            return Err(IoError::InvalidParameter(format!(
                "frame time must be finite, got {time}"
            )));
        }
        let file_name = format!("{}_{:05}.vtu", self.base_name, self.entries.len());
        let path = self.dir.join(&file_name);
        write_vtu(&path, positions, data)?;
        self.entries.push((time, file_name));
        if let Err(e) = self.write_pvd() {
            self.entries.pop();
            return Err(e);
        }
        Ok(path)
    }

    /// Adds a frame written by other means (a `.pvtu` of a distributed
    /// run, say) at simulation time `time`, `file` relative to the series'
    /// directory, and rewrites the `.pvd` file.
    ///
    /// # Errors
    /// [`IoError::InvalidParameter`] for a non-finite `time`; [`IoError::Io`]
    /// when the `.pvd` cannot be written (the frame is then not counted).
    pub fn add_frame_file(&mut self, time: f64, file: &str) -> Result<(), IoError> {
        if !time.is_finite() {
            return Err(IoError::InvalidParameter(format!(
                "frame time must be finite, got {time}"
            )));
        }
        self.entries.push((time, file.to_string()));
        if let Err(e) = self.write_pvd() {
            self.entries.pop();
            return Err(e);
        }
        Ok(())
    }

    /// The base name of the series' files.
    pub fn base_name(&self) -> &str {
        &self.base_name
    }

    /// Number of frames written so far.
    pub fn frames(&self) -> usize {
        self.entries.len()
    }

    /// Path of the `.pvd` collection file.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.base_name))
    }

    /// The directory that holds the series.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn write_pvd(&self) -> Result<(), IoError> {
        write_atomic(&self.pvd_path(), |out| {
            writeln!(out, "<?xml version=\"1.0\"?>")?;
            writeln!(
                out,
                "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
            )?;
            writeln!(out, "  <Collection>")?;
            for (time, file) in &self.entries {
                writeln!(
                    out,
                    "    <DataSet timestep=\"{time:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
                    xml_escape(file)
                )?;
            }
            writeln!(out, "  </Collection>")?;
            writeln!(out, "</VTKFile>")?;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests;
