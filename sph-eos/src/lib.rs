//! Equations of state for weakly-compressible SPH.
//!
//! The study's two-phase form (shared/paper.md §2.1) is
//!
//! ```text
//! p(ρ) = B ((ρ/ρ0)^γ − 1) + P_back + χ − C ρ²,    B = c0² ρ0 / γ
//! ```
//!
//! with `ρ0` the rest density of the particle's phase (kg/m³), `c0` its
//! reference sound speed (m/s), `γ` the polytropic index (7 for water),
//! `P_back` a constant background pressure (Pa), `C` a cohesion constant
//! (Pa·m⁶/kg², zero turns it off) and `χ` the overburden pressure (Pa) that
//! the solver supplies per particle (for a sediment particle `χ = γ' d'`, see
//! `sph-core`).
//!
//! ```
//! use sph_eos::{Eos, Tait};
//! let water = Tait::new(1000.0, 20.0).unwrap();
//! assert_eq!(water.pressure(1000.0, 0.0), 0.0);
//! let rho = water.density(981.0, 0.0).unwrap(); // 0.1 m of water
//! assert!((water.pressure(rho, 0.0) - 981.0).abs() < 1e-9);
//! ```

mod error;
mod tait;

pub use error::EosError;
pub use tait::Tait;

/// A barotropic equation of state `p = p(ρ; χ)` for one phase.
pub trait Eos: Copy + Send + Sync + std::fmt::Debug {
    /// Rest density `ρ0` in kg/m³.
    fn rest_density(&self) -> f64;
    /// Reference sound speed `c0` in m/s (used for the acoustic time step).
    fn reference_sound_speed(&self) -> f64;
    /// Pressure in Pa at density `density` (kg/m³) and overburden `overburden` (Pa).
    fn pressure(&self, density: f64, overburden: f64) -> f64;
    /// The inverse: the density (kg/m³) at which `pressure(ρ, overburden) = pressure`,
    /// taken on the branch where `dp/dρ > 0`.
    ///
    /// Fails with [`EosError::NoDensityForPressure`] (never a panic or NaN)
    /// when no positive density on that branch gives that pressure (for
    /// example a tension below `−B + P_back + χ` for [`Tait`] without
    /// cohesion), or when a request is not finite.
    fn density(&self, pressure: f64, overburden: f64) -> Result<f64, EosError>;
    /// Sound speed `c = sqrt(dp/dρ)` in m/s at `density`; zero where
    /// `dp/dρ ≤ 0` (possible with a large cohesion term).
    fn sound_speed(&self, density: f64) -> f64;
    /// `dp/dρ = c²` (m²/s², may be negative) and its derivative
    /// `d²p/dρ²` (m^5/(kg s²)) at `density`: the hydrostatic density
    /// gradient `ρ g/c²` and how it changes along a column. By default a
    /// central difference of [`sound_speed`](Self::sound_speed)`²` with a
    /// relative step of 1e-4 (truncation error about 1e-7 of the
    /// derivative); [`Tait`] gives both in closed form.
    fn compressibility(&self, density: f64) -> (f64, f64) {
        let c2 = |r: f64| {
            let c = self.sound_speed(r);
            c * c
        };
        let e = 1e-4 * density;
        (c2(density), (c2(density + e) - c2(density - e)) / (2.0 * e))
    }
}
