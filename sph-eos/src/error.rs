//! Errors of the equation-of-state crate.

/// Why an equation of state could not be built or inverted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EosError {
    /// A parameter is out of its valid range.
    #[error("{name} must be {requirement}, got {value}")]
    InvalidParameter {
        /// Parameter name, e.g. `"rest_density"`.
        name: &'static str,
        /// What it must satisfy, e.g. `"finite and > 0 kg/m^3"`.
        requirement: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// No positive density gives the requested pressure.
    #[error("no density gives pressure {pressure} Pa (overburden {overburden} Pa): {reason}")]
    NoDensityForPressure {
        /// Requested pressure in Pa.
        pressure: f64,
        /// Overburden pressure in Pa.
        overburden: f64,
        /// Why, in words.
        reason: &'static str,
    },
}
