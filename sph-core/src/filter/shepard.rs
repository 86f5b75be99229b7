//! Shepard (zeroth-order) density filter.

use super::{check_interval, DensityFilter, FilterOutcome, FilterSample};

/// Shepard filter: `ρ_a = Σ_b m_b W_ab / Σ_b (m_b/ρ_b) W_ab`.
/// Reproduces a constant density field exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shepard {
    interval: usize,
}

impl Shepard {
    /// Shepard filter applied every `interval` steps (≥ 1).
    pub fn new(interval: usize) -> Result<Self, crate::SolverError> {
        Ok(Self {
            interval: check_interval(interval)?,
        })
    }

    /// The Shepard sum, shared with the MLS fallback.
    pub(crate) fn sum<const D: usize>(samples: &[FilterSample<D>]) -> FilterOutcome {
        let mut num = 0.0;
        let mut den = 0.0;
        for s in samples {
            num += s.mass * s.w;
            den += s.mass / s.density * s.w;
        }
        let r = num / den;
        if den > 0.0 && r.is_finite() && r > 0.0 {
            FilterOutcome::Filtered(r)
        } else {
            FilterOutcome::Unchanged
        }
    }
}

impl<const D: usize> DensityFilter<D> for Shepard {
    fn name(&self) -> &'static str {
        "shepard"
    }
    fn interval(&self) -> Option<usize> {
        Some(self.interval)
    }
    fn filtered_density(&self, samples: &[FilterSample<D>], _h: f64) -> FilterOutcome {
        Self::sum(samples)
    }
}
