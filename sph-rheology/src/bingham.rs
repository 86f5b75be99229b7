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
/// regularisation factor (1000 in the study), `|D| = sqrt(½ D:D)`.
///
/// * Above yield, in simple shear at rate γ̇ (`|D| = γ̇/2`), this is the
///   textbook Bingham law `τ_xy = τ_y + μγ̇`.
/// * The stress magnitude `|τ|` is non-decreasing in `|D|`. It is
///   continuous except at the switch, where it jumps from `τ_y` to
///   `τ_y (1 + 1/α)` (0.1 % of `τ_y` for α = 1000): the regularisation is
///   "continuous" only up to that `τ_y/α`.
/// * The effective viscosity is `αμ` below the switch and jumps to its
///   largest value `(1 + α)μ` just above it ([`Rheology::max_viscosity`]),
///   then decreases towards `μ`.
/// * With `τ_y = 0` it is the Newtonian law exactly (bitwise).
/// * The stress is objective: `τ(QDQᵀ) = Q τ(D) Qᵀ` for any rotation `Q`.
///
/// ```
/// use nalgebra::Matrix2;
/// use sph_rheology::{Bingham, Rheology};
/// let mud = Bingham::new(0.07, 25.0, Bingham::DEFAULT_ALPHA).unwrap();
/// // Yield strain rate τ_y/(2αμ) ≈ 0.179 1/s; well below it, μ_eff = αμ.
/// assert!((mud.effective_viscosity(0.01) - 70.0).abs() < 1e-12);
/// let slow = Matrix2::new(0.0, 0.01, 0.01, 0.0);
/// assert!((mud.stress(&slow)[(0, 1)] - 2.0 * 70.0 * 0.01).abs() < 1e-12);
/// ```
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

    /// Builds a Bingham fluid: plastic viscosity `μ ≥ 0` Pa·s, yield stress
    /// `τ_y ≥ 0` Pa, regularisation factor `α ≥ 1`, all finite; `μ > 0`
    /// whenever `τ_y > 0` (the unyielded viscosity is `αμ`).
    ///
    /// # Errors
    /// [`RheologyError::InvalidParameter`] naming the offending parameter
    /// (`"viscosity"`, `"yield_stress"` or `"alpha"`) and carrying its value.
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
        if !(alpha * viscosity).is_finite() {
            return Err(RheologyError::InvalidParameter {
                name: "alpha",
                requirement: "such that the unyielded viscosity alpha*viscosity is finite",
                value: alpha,
            });
        }
        let threshold = if yield_stress > 0.0 {
            yield_stress / (2.0 * alpha * viscosity)
        } else {
            0.0
        };
        let max = viscosity + yield_stress / (2.0 * threshold);
        if yield_stress > 0.0 && !(threshold > 0.0 && threshold.is_finite() && max.is_finite()) {
            return Err(RheologyError::InvalidParameter {
                name: "yield_stress",
                requirement: "such that the yield strain rate yield_stress/(2*alpha*viscosity) and the viscosity at it are finite and > 0",
                value: yield_stress,
            });
        }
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
    /// `μ` without yield stress, else `(1 + α)μ`: the supremum of `μ_eff`,
    /// reached just above the switch (`μ + τ_y/(2|D|)` as `|D|` tends to
    /// `τ_y/(2αμ)` from above), not the unyielded `αμ`.
    #[inline(always)]
    fn max_viscosity(&self) -> f64 {
        if self.yield_stress == 0.0 {
            self.viscosity
        } else {
            // Written with the stored threshold so that it bounds
            // `effective_viscosity` exactly, rounding included.
            (self.viscosity + self.yield_stress / (2.0 * self.threshold))
                .max(self.alpha * self.viscosity)
        }
    }
}
