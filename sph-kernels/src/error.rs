//! Errors raised when a kernel is built from bad parameters.

/// Why a kernel could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KernelError {
    /// The smoothing length must be finite and > 0 (metres).
    #[error("smoothing_length must be finite and > 0 m, got {value}")]
    InvalidSmoothingLength {
        /// The rejected value in metres.
        value: f64,
    },
    /// Only 1, 2 and 3 dimensions have a normalisation.
    #[error("dimension must be 1, 2 or 3, got {dimension}")]
    UnsupportedDimension {
        /// The rejected dimension.
        dimension: usize,
    },
}
