//! The time-derivatives and per-particle diagnostics that one force
//! evaluation gives each particle ([`Rates`]).

use nalgebra::SVector;

/// Time-derivatives and per-particle diagnostics of one force evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Rates<const D: usize> {
    /// Acceleration (m/s²).
    pub acceleration: SVector<f64, D>,
    /// Density rate (kg/m³/s).
    pub density_rate: f64,
    /// XSPH velocity correction (m/s).
    pub xsph: SVector<f64, D>,
    /// max |h v_ab·r_ab/(r² + η²)| (m/s) over the pairs evaluated from this
    /// particle, for the acoustic time step. Each pair is evaluated from
    /// one of its two particles, so the maximum over all particles is the
    /// maximum over all pairs.
    pub max_mu: f64,
    /// Number of neighbours (itself excluded).
    pub neighbours: u32,
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Self {
            acceleration: SVector::zeros(),
            density_rate: 0.0,
            xsph: SVector::zeros(),
            max_mu: 0.0,
            neighbours: 0,
        }
    }
}
