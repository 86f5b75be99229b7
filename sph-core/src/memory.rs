//! Size and memory guards: what a scene will hold, estimated from counts
//! before anything is allocated, and the limit it is held to.
//!
//! A scene's storage scales with its particle count `N` and with the cells
//! of the neighbour grid and of the overburden columns, both fixed by the
//! domain and the spacing Δx:
//!
//! `bytes ≈ N · b_p + C · b_c`, with `b_p` the solver's bytes per particle
//! ([`Solver::bytes_per_particle`](crate::Solver::bytes_per_particle): 492 B
//! in 2-D and 628 B in 3-D with DBC walls, 24 B and 32 B more with mDBC) and `b_c` the bytes per cell (4 B per grid cell, 8 B per
//! column).
//!
//! Both `N` and `C` scale as `Δx^−D` for a fixed geometry, so the spacing
//! that fits a limit `L` is `Δx · (bytes / L)^(1/D)`: the figure the errors
//! suggest.
//!
//! The particle and cell indices are 32-bit (ids, cell numbers and the
//! sorted index of the grid), so neither count may exceed `u32::MAX`
//! whatever the memory limit.
//!
//! The available memory is read through `sysinfo` (the operating system's
//! available memory, and the control group's free memory where a container
//! sets one), once per check.

use std::fmt;

/// The largest particle or cell count the 32-bit indices hold.
pub const MAX_INDEX: u64 = u32::MAX as u64;

/// The memory a scene may use.
///
/// [`MemoryLimit::default`] is the process-wide default that new scene
/// builders and solver configurations take: [`MemoryLimit::Available`]
/// unless [`set_as_default`](Self::set_as_default) changed it (as the
/// examples' `--memory-limit` does).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemoryLimit {
    /// The memory available on the machine when the check runs: the
    /// operating system's available memory, or the control group's free
    /// memory when that is smaller.
    Available,
    /// At most this many bytes.
    Bytes(u64),
    /// No memory limit (the 32-bit index limits still apply).
    Unlimited,
}

static DEFAULT: std::sync::Mutex<MemoryLimit> = std::sync::Mutex::new(MemoryLimit::Available);

impl Default for MemoryLimit {
    fn default() -> Self {
        *DEFAULT.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl MemoryLimit {
    /// Makes this limit the process-wide default of the builders and
    /// solver configurations created afterwards.
    pub fn set_as_default(self) {
        *DEFAULT.lock().unwrap_or_else(|e| e.into_inner()) = self;
    }

    /// The limit in bytes and what it is (`None` when unlimited).
    pub fn resolve(&self) -> Option<Limit> {
        match *self {
            MemoryLimit::Available => Some(Limit {
                bytes: available_memory(),
                source: "memory available on this machine",
            }),
            MemoryLimit::Bytes(b) => Some(Limit {
                bytes: b,
                source: "memory limit set",
            }),
            MemoryLimit::Unlimited => None,
        }
    }
}

/// A memory limit could not be read from text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("memory limit must be `available`, `none` or a size such as `100MB`, `8GiB` or `2e9` (bytes), got {0:?}")]
pub struct ParseLimitError(pub String);

impl std::str::FromStr for MemoryLimit {
    type Err = ParseLimitError;

    /// `available`, `none` (or `unlimited`), or a size: a number with an
    /// optional unit `B`, `kB`, `MB`, `GB`, `TB` (powers of 1000) or `KiB`,
    /// `MiB`, `GiB`, `TiB` (powers of 1024), case-insensitive.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let t = text.trim().to_ascii_lowercase();
        match t.as_str() {
            "available" => return Ok(MemoryLimit::Available),
            "none" | "unlimited" => return Ok(MemoryLimit::Unlimited),
            _ => {}
        }
        // The unit is the trailing run of letters ("2e9" has none).
        let split = t.trim_end_matches(|c: char| c.is_ascii_alphabetic()).len();
        let (number, unit) = t.split_at(split);
        let scale = match unit.trim() {
            "" | "b" => 1.0,
            "kb" => 1e3,
            "mb" => 1e6,
            "gb" => 1e9,
            "tb" => 1e12,
            "kib" => 1024.0,
            "mib" => 1024.0 * 1024.0,
            "gib" => 1024.0 * 1024.0 * 1024.0,
            "tib" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
            _ => return Err(ParseLimitError(text.into())),
        };
        let v: f64 = number
            .trim()
            .parse()
            .map_err(|_| ParseLimitError(text.into()))?;
        let b = v * scale;
        if !(0.0..1.8e19).contains(&b) {
            return Err(ParseLimitError(text.into()));
        }
        Ok(MemoryLimit::Bytes(b.round() as u64))
    }
}

/// A resolved memory limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    /// Bytes.
    pub bytes: u64,
    /// Where it comes from (`"memory available on this machine"`, `"limit set"`).
    pub source: &'static str,
}

/// Bytes of memory available to this process now: the operating system's
/// available memory, or the control group's free memory when a container
/// limit is smaller (0 where neither can be read).
pub fn available_memory() -> u64 {
    let mut sys = sysinfo::System::new();
    sys.refresh_memory();
    let os = sys.available_memory();
    match sys.cgroup_limits() {
        Some(c) if c.total_memory > 0 => os.min(c.free_memory),
        _ => os,
    }
}

/// What a scene needs, counted before it is allocated.
///
/// Counts are `f64`: an estimate never overflows (a count beyond `f64`
/// reads as infinite), and the counts of the allocation itself are checked
/// integers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryEstimate {
    /// Particles.
    pub particles: f64,
    /// Neighbour-grid cells and overburden columns.
    pub cells: f64,
    /// Their bytes (4 per grid cell, 8 per column).
    pub cell_bytes: f64,
    /// Estimated bytes.
    pub bytes: f64,
    /// Particle spacing Δx (m) the counts are for.
    pub spacing: f64,
    /// Spatial dimension `D`.
    pub dimension: usize,
    /// `particles · Δx^D` and `cell_bytes · Δx^D` from the geometry (m^D
    /// and B m^D): what the needs scale from at another spacing, finite for
    /// any spacing.
    pub volumes: (f64, f64),
    /// Bytes per particle the estimate uses.
    pub bytes_per_particle: f64,
}

impl MemoryEstimate {
    /// The estimate for `particles` particles of `bytes_per_particle` bytes
    /// and `cells` cells holding `cell_bytes` bytes, at spacing `spacing` in
    /// `dimension` dimensions; `volumes` = (particles, cell bytes) · Δx^D
    /// from the geometry.
    pub fn new(
        (particles, bytes_per_particle): (f64, f64),
        (cells, cell_bytes): (f64, f64),
        volumes: (f64, f64),
        spacing: f64,
        dimension: usize,
    ) -> Self {
        Self {
            particles,
            cells,
            cell_bytes,
            bytes: particles * bytes_per_particle + cell_bytes,
            spacing,
            dimension,
            volumes,
            bytes_per_particle,
        }
    }

    /// The first limit this estimate exceeds: bytes above `limit`, else a
    /// count beyond the 32-bit index.
    pub fn exceeds(&self, limit: Option<Limit>) -> Option<SizeLimit> {
        // NaN counts pass no check: they exceed every limit.
        let within = |v: f64, max: f64| v.partial_cmp(&max).is_some_and(|o| o.is_le());
        if let Some(l) = limit.filter(|l| !within(self.bytes, l.bytes as f64)) {
            return Some(SizeLimit::Memory(l));
        }
        if !within(self.particles, MAX_INDEX as f64) {
            return Some(SizeLimit::Index { what: "particles" });
        }
        (!within(self.cells, MAX_INDEX as f64)).then_some(SizeLimit::Index { what: "grid cells" })
    }

    /// The spacing (m) at which every limit holds for the same geometry:
    /// counts scale as `Δx^−D`, so it is `(V / L)^(1/D)` for each need `V`
    /// (a count or the bytes, times Δx^D) and its limit `L`, the largest of
    /// them and the spacing itself, plus 1 % for the rounding of lattice
    /// counts.
    pub fn fitting_spacing(&self, limit: Option<Limit>) -> f64 {
        let (vp, vb) = self.volumes;
        let inv_d = 1.0 / self.dimension.max(1) as f64;
        let mut fit = self.spacing;
        let max = MAX_INDEX as f64;
        fit = fit.max((vp / max).powf(inv_d));
        // At least 4 B per cell: the cells' share of the index.
        fit = fit.max((vb / 4.0 / max).powf(inv_d));
        if let Some(l) = limit {
            let need = vp * self.bytes_per_particle + vb;
            fit = fit.max((need / (l.bytes.max(1)) as f64).powf(inv_d));
        }
        fit * 1.01
    }
}

impl fmt::Display for MemoryEstimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} particles and {} grid cells at Δx = {:e} m, about {}",
            count(self.particles),
            count(self.cells),
            self.spacing,
            bytes_f(self.bytes)
        )
    }
}

/// The limit a size exceeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SizeLimit {
    /// A count beyond the 32-bit index ([`MAX_INDEX`]).
    Index {
        /// `"particles"` or `"grid cells"`.
        what: &'static str,
    },
    /// The bytes exceed the memory limit.
    Memory(Limit),
}

impl fmt::Display for SizeLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SizeLimit::Index { what } => {
                write!(f, "more {what} than the 32-bit index holds ({MAX_INDEX})")
            }
            SizeLimit::Memory(l) => write!(f, "above the {} ({})", l.source, bytes(l.bytes)),
        }
    }
}

/// A count for messages: exact below 10⁷, else in scientific notation.
fn count(n: f64) -> String {
    if !n.is_finite() {
        "more than 1e308".into()
    } else if n < 1e7 {
        format!("{n:.0}")
    } else {
        format!("{n:.3e}")
    }
}

/// Bytes in decimal SI units (`"104.5 GB"`).
pub fn bytes(b: u64) -> String {
    bytes_f(b as f64)
}

fn bytes_f(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    if !b.is_finite() || b >= 1e21 {
        return format!("{b:.1e} B");
    }
    let mut v = b;
    let mut k = 0;
    while v >= 1000.0 && k + 1 < units.len() {
        v /= 1000.0;
        k += 1;
    }
    if k == 0 {
        format!("{b:.0} B")
    } else {
        format!("{v:.1} {}", units[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_read_in_decimal_units() {
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes_f(f64::INFINITY), "inf B");
        assert_eq!(bytes(104_515_920_000), "104.5 GB");
        assert_eq!(bytes(100_000_000), "100.0 MB");
    }

    /// A 2-D estimate of `n` particles and `c` cells at spacing `dx`.
    fn estimate(n: f64, c: f64, dx: f64) -> MemoryEstimate {
        let a = dx * dx;
        MemoryEstimate::new((n, 300.0), (c, 4.0 * c), (n * a, 4.0 * c * a), dx, 2)
    }

    #[test]
    fn the_fitting_spacing_brings_the_bytes_under_the_limit() {
        // 2-D, bytes ∝ Δx^−2: at the suggested spacing the same geometry
        // needs at most the limit.
        let dx = 1e-4;
        let e = estimate(4e6, 1e6, dx);
        let limit = Some(Limit {
            bytes: 100_000_000,
            source: "memory limit set",
        });
        assert!(matches!(e.exceeds(limit), Some(SizeLimit::Memory(_))));
        let fit = e.fitting_spacing(limit);
        let scale = (dx / fit).powi(2);
        assert!(e.bytes * scale <= 1e8);
        assert!(e.bytes * scale > 0.9e8);
        // Within the limit, the spacing itself fits.
        let e = estimate(1000.0, 1000.0, dx);
        assert_eq!(e.exceeds(limit), None);
        assert!((e.fitting_spacing(limit) / dx - 1.01).abs() < 1e-12);
    }

    #[test]
    fn counts_past_the_index_exceed_it_whatever_the_memory() {
        let e = estimate(MAX_INDEX as f64 + 1.0, 0.0, 1e-3);
        assert_eq!(
            e.exceeds(None),
            Some(SizeLimit::Index { what: "particles" })
        );
        assert!(e.fitting_spacing(None) > 1e-3);
        let e = estimate(10.0, 5e9, 1e-3);
        assert_eq!(
            e.exceeds(None),
            Some(SizeLimit::Index { what: "grid cells" })
        );
        assert_eq!(estimate(10.0, 10.0, 1e-3).exceeds(None), None);
        // Infinite and NaN counts never pass as fitting.
        assert!(estimate(f64::INFINITY, 0.0, 1e-3).exceeds(None).is_some());
        assert!(estimate(f64::NAN, 0.0, 1e-3).exceeds(None).is_some());
    }

    #[test]
    fn limits_read_from_text() {
        let p = |t: &str| t.parse::<MemoryLimit>();
        assert_eq!(p("100MB"), Ok(MemoryLimit::Bytes(100_000_000)));
        assert_eq!(p("8 GiB"), Ok(MemoryLimit::Bytes(8 << 30)));
        assert_eq!(p("2e9"), Ok(MemoryLimit::Bytes(2_000_000_000)));
        assert_eq!(p("None"), Ok(MemoryLimit::Unlimited));
        assert_eq!(p("available"), Ok(MemoryLimit::Available));
        for bad in ["", "-1MB", "12 parsecs", "NaN", "1e30"] {
            assert!(p(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn the_available_memory_is_read() {
        assert!(available_memory() > 1_000_000);
    }
}
