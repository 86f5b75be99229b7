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
    /// The smoothing length is so small or so large that the kernel's
    /// normalisation `σ/h^D` or its gradient factor `σ/h^(D+2)` is not a
    /// finite, non-zero `f64`.
    #[error("smoothing_length {value} m is out of the range where the kernel's normalisation and gradient are finite and non-zero (about 1e-60 to 1e60 m)")]
    SmoothingLengthOutOfRange {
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
