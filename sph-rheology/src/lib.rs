//! Rheology: from the strain-rate tensor to the deviatoric stress.
//!
//! With the strain-rate tensor `D = ½(∇v + ∇vᵀ)` (1/s) and its magnitude
//! `|D| = sqrt(½ D:D)` (so that simple shear at rate γ̇ gives `|D| = γ̇/2`),
//! a generalised Newtonian fluid has deviatoric stress `τ = 2 μ_eff(|D|) D`
//! (Pa), with `μ_eff` the effective dynamic viscosity (Pa·s).
//!
//! * [`Newtonian`]: `μ_eff = μ`.
//! * [`Bingham`], regularised as in shared/paper.md §2.3:
//!   `τ = 2αμ D` for `|D| ≤ τ_y/(2αμ)`, `τ = (τ_y/|D| + 2μ) D` above, i.e.
//!   `μ_eff = αμ` in the unyielded region and `μ_eff = μ + τ_y/(2|D|)` in the
//!   yielded one. In simple shear above yield this is `τ_xy = τ_y + μγ̇`.
//!   `|τ|` is non-decreasing in `|D|` but jumps by `τ_y/α` at the switch
//!   (from `τ_y` to `τ_y(1 + 1/α)`), and `μ_eff` peaks at `(1 + α)μ` just
//!   above it, which is what [`Rheology::max_viscosity`] reports.
//!
//! [`Rheology::NEEDS_STRAIN_RATE`] tells the solver whether it has to compute
//! strain rates at all: a Newtonian fluid's viscosity does not depend on them.
//!
//! ```
//! use nalgebra::Matrix2;
//! use sph_rheology::{Bingham, Rheology};
//! let mud = Bingham::new(0.07, 25.0, 1000.0).unwrap();
//! let shear_rate = 10.0; // 1/s
//! let d = Matrix2::new(0.0, shear_rate / 2.0, shear_rate / 2.0, 0.0);
//! let tau = mud.stress(&d);
//! assert!((tau[(0, 1)] - (25.0 + 0.07 * shear_rate)).abs() < 1e-12);
//! ```

mod bingham;
mod error;
mod newtonian;

pub use bingham::Bingham;
pub use error::RheologyError;
pub use newtonian::Newtonian;

use nalgebra::SMatrix;

/// `|D| = sqrt(½ D:D)` for a (symmetric) strain-rate tensor, in 1/s.
#[inline(always)]
pub fn strain_rate_magnitude<const D: usize>(d: &SMatrix<f64, D, D>) -> f64 {
    (0.5 * d.component_mul(d).sum()).sqrt()
}

/// A generalised-Newtonian constitutive law.
pub trait Rheology: Copy + Send + Sync + std::fmt::Debug {
    /// Whether the effective viscosity depends on the strain rate. When
    /// `false` the solver skips the strain-rate pass entirely.
    const NEEDS_STRAIN_RATE: bool;
    /// Effective dynamic viscosity `μ_eff` in Pa·s at strain-rate magnitude
    /// `|D|` (1/s, as from [`strain_rate_magnitude`]).
    fn effective_viscosity(&self, strain_rate_magnitude: f64) -> f64;
    /// Largest effective viscosity this law can return, Pa·s (bounds the
    /// viscous time step before strain rates are known).
    fn max_viscosity(&self) -> f64;
    /// Deviatoric stress `τ = 2 μ_eff(|D|) D` in Pa.
    #[inline]
    fn stress<const D: usize>(&self, strain_rate: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
        let mu = self.effective_viscosity(strain_rate_magnitude(strain_rate));
        strain_rate * (2.0 * mu)
    }
}

pub(crate) fn check(
    name: &'static str,
    requirement: &'static str,
    value: f64,
    ok: bool,
) -> Result<f64, RheologyError> {
    if value.is_finite() && ok {
        Ok(value)
    } else {
        Err(RheologyError::InvalidParameter {
            name,
            requirement,
            value,
        })
    }
}
