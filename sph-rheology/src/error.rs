//! Errors of the rheology crate.

/// Why a rheology could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RheologyError {
    /// A parameter is out of its valid range.
    #[error("{name} must be {requirement}, got {value}")]
    InvalidParameter {
        /// Parameter name, e.g. `"viscosity"`.
        name: &'static str,
        /// What it must satisfy.
        requirement: &'static str,
        /// The rejected value.
        value: f64,
    },
}
