//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while writing output.
///
/// No function of this crate panics on bad user input: invalid sizes, ranges
/// and lengths are reported through this type.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// An operating-system I/O error (creating, writing or renaming a file or
    /// directory).
    #[error("I/O error on `{}`: {source}", path.display())]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An output folder cannot be created or written.
    #[error("output folder `{}` {reason}", path.display())]
    Unwritable {
        /// The folder.
        path: PathBuf,
        /// Why (a file in the way, the operating system's error).
        reason: String,
    },
    /// The PNG encoder rejected the image.
    #[error("PNG encoding failed for `{}`: {message}", path.display())]
    Png {
        /// The file that was being written (empty when encoding in memory).
        path: PathBuf,
        /// The encoder's description of the problem.
        message: String,
    },
    /// Two arrays that must have the same length do not.
    #[error("length mismatch for `{field}`: expected {expected} values, got {actual}")]
    LengthMismatch {
        /// The array whose length is wrong (a data-array or series name).
        field: String,
        /// The required length (usually the number of positions).
        expected: usize,
        /// The length that was given.
        actual: usize,
    },
    /// There is nothing to draw or write.
    #[error("empty data: {what}")]
    EmptyData {
        /// What was empty.
        what: String,
    },
    /// An axis or value range is not finite, is reversed or is degenerate
    /// (or is not positive on a logarithmic axis).
    #[error("invalid range for {axis}: ({min}, {max})")]
    InvalidRange {
        /// Which range (`"x"`, `"y"`, `"value"`).
        axis: String,
        /// The lower bound that was given.
        min: f64,
        /// The upper bound that was given.
        max: f64,
    },
    /// Any other invalid argument (image size, names, non-finite time, ...).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}

impl IoError {
    /// Wraps an [`std::io::Error`] together with the path it happened on.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        IoError::Io {
            path: path.into(),
            source,
        }
    }
}
