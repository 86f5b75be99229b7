//! Newtonian fluid.

use crate::{check, Rheology, RheologyError};

/// Newtonian fluid: `τ = 2 μ D`, `μ` the dynamic viscosity in Pa·s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newtonian {
    viscosity: f64,
}

impl Newtonian {
    /// Builds a Newtonian fluid of dynamic viscosity `μ ≥ 0` (Pa·s).
    pub fn new(viscosity: f64) -> Result<Self, RheologyError> {
        Ok(Self {
            viscosity: check(
                "viscosity",
                "finite and >= 0 Pa s",
                viscosity,
                viscosity >= 0.0,
            )?,
        })
    }
    /// An inviscid fluid (`μ = 0`), for scenes with artificial viscosity only.
    pub fn inviscid() -> Self {
        Self { viscosity: 0.0 }
    }
    /// Dynamic viscosity `μ` in Pa·s.
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }
}

impl Rheology for Newtonian {
    const NEEDS_STRAIN_RATE: bool = false;
    #[inline(always)]
    fn effective_viscosity(&self, _strain_rate_magnitude: f64) -> f64 {
        self.viscosity
    }
    #[inline(always)]
    fn max_viscosity(&self) -> f64 {
        self.viscosity
    }
}
