//! Regularised Bingham fluid (Hosseini et al. 2007; Capone 2010).

use crate::{check, Rheology, RheologyError};

/// Regularised Bingham plastic.
///
/// ```text
/// |D| ≤ τ_y/(2αμ):  τ = 2αμ D                (μ_eff = αμ)
/// |D| >  τ_y/(2αμ): τ = (τ_y/|D| + 2μ) D     (μ_eff = μ + τ_y/(2|D|))
/// ```
///
/// `μ` plastic viscosity (Pa·s), `τ_y` yield stress (Pa), `α ≥ 1` the
/// regularisation factor (1000 in the study). The stress magnitude jumps by
/// `τ_y/α` at the switch and is monotone in `|D|`; with `τ_y = 0` it is the
/// Newtonian law exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bingham {
    viscosity: f64,
    yield_stress: f64,
    alpha: f64,
    threshold: f64,
}

impl Bingham {
    /// Default regularisation factor of the study.
    pub const DEFAULT_ALPHA: f64 = 1000.0;

    /// Builds a Bingham fluid: `μ ≥ 0` Pa·s, `τ_y ≥ 0` Pa, `α ≥ 1`.
    pub fn new(viscosity: f64, yield_stress: f64, alpha: f64) -> Result<Self, RheologyError> {
        let viscosity = check(
            "viscosity",
            "finite and >= 0 Pa s",
            viscosity,
            viscosity >= 0.0,
        )?;
        let yield_stress = check(
            "yield_stress",
            "finite and >= 0 Pa",
            yield_stress,
            yield_stress >= 0.0,
        )?;
        let alpha = check("alpha", "finite and >= 1", alpha, alpha >= 1.0)?;
        if yield_stress > 0.0 && viscosity == 0.0 {
            return Err(RheologyError::InvalidParameter {
                name: "viscosity",
                requirement:
                    "> 0 Pa s when yield_stress > 0 (the unyielded viscosity is alpha*viscosity)",
                value: viscosity,
            });
        }
        let threshold = if yield_stress > 0.0 {
            yield_stress / (2.0 * alpha * viscosity)
        } else {
            0.0
        };
        Ok(Self {
            viscosity,
            yield_stress,
            alpha,
            threshold,
        })
    }
    /// Plastic viscosity `μ` in Pa·s.
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }
    /// Yield stress `τ_y` in Pa.
    pub fn yield_stress(&self) -> f64 {
        self.yield_stress
    }
    /// Regularisation factor `α`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Strain-rate magnitude `τ_y/(2αμ)` (1/s) below which the fluid is unyielded.
    pub fn yield_strain_rate(&self) -> f64 {
        self.threshold
    }
}

impl Rheology for Bingham {
    const NEEDS_STRAIN_RATE: bool = true;
    #[inline(always)]
    fn effective_viscosity(&self, strain_rate_magnitude: f64) -> f64 {
        if self.yield_stress == 0.0 {
            self.viscosity
        } else if strain_rate_magnitude <= self.threshold {
            self.alpha * self.viscosity
        } else {
            self.viscosity + self.yield_stress / (2.0 * strain_rate_magnitude)
        }
    }
    #[inline(always)]
    fn max_viscosity(&self) -> f64 {
        if self.yield_stress == 0.0 {
            self.viscosity
        } else {
            self.alpha * self.viscosity
        }
    }
}
