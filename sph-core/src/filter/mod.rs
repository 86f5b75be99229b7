//! Periodic density re-initialisation (density filters).
//!
//! Every `interval` steps the solver replaces each fluid particle's density
//! by a filtered value computed from its neighbours **of the same phase**
//! (the particle itself included), so that the density jump at an interface
//! between two fluids is not smeared:
//!
//! * [`Mls`]: first-order moving least squares (Colagrossi & Landrini 2003,
//!   shared/paper.md §2.2), reproduces linear density fields exactly;
//! * [`Shepard`]: zeroth order, reproduces constants;
//! * [`NoFilter`]: never runs.
//!
//! The solver gathers the neighbours into [`FilterSample`]s and calls
//! [`DensityFilter::filtered_density`] once per particle.

mod mls;
mod shepard;

pub use mls::Mls;
pub use shepard::Shepard;

use nalgebra::SVector;

/// One neighbour `b` of the particle `a` being filtered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSample<const D: usize> {
    /// `r_a − r_b` (m).
    pub offset: SVector<f64, D>,
    /// Kernel value `W_ab` (1/m^D).
    pub w: f64,
    /// Mass `m_b` (kg).
    pub mass: f64,
    /// Density `ρ_b` (kg/m³).
    pub density: f64,
}

/// How a filtered density was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FilterOutcome {
    /// The filter's own formula.
    Filtered(f64),
    /// A lower-order fallback was used (e.g. MLS → Shepard on an
    /// ill-conditioned moment matrix).
    Fallback(f64),
    /// The density was left unchanged (no usable neighbours).
    Unchanged,
}

impl FilterOutcome {
    /// The new density, or `current` when unchanged.
    pub fn density_or(self, current: f64) -> f64 {
        match self {
            FilterOutcome::Filtered(r) | FilterOutcome::Fallback(r) => r,
            FilterOutcome::Unchanged => current,
        }
    }
}

/// A density re-initialisation scheme.
pub trait DensityFilter<const D: usize>: Send + Sync + std::fmt::Debug {
    /// Short name for reports (`"mls"`, `"shepard"`, `"none"`).
    fn name(&self) -> &'static str;
    /// Apply every this many steps; `None` never.
    fn interval(&self) -> Option<usize>;
    /// New density of a particle from its same-phase neighbours, itself
    /// included (`offset = 0`). Must never return a non-finite value.
    fn filtered_density(&self, samples: &[FilterSample<D>], smoothing_length: f64)
        -> FilterOutcome;
}

/// No density filter: the solver skips the pass entirely.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoFilter;

impl<const D: usize> DensityFilter<D> for NoFilter {
    fn name(&self) -> &'static str {
        "none"
    }
    fn interval(&self) -> Option<usize> {
        None
    }
    fn filtered_density(&self, _samples: &[FilterSample<D>], _h: f64) -> FilterOutcome {
        FilterOutcome::Unchanged
    }
}

pub(crate) fn check_interval(interval: usize) -> Result<usize, crate::SolverError> {
    if interval == 0 {
        Err(crate::SolverError::InvalidConfig {
            name: "filter interval",
            requirement: ">= 1 step",
            value: 0.0,
        })
    } else {
        Ok(interval)
    }
}
