//! Smoothing kernels for smoothed particle hydrodynamics.
//!
//! A kernel `W(r, h)` is a small value built once from the smoothing length
//! `h` (metres) with its normalisation precomputed, so that
//! `∫ W dV = 1` in the dimension `D` it is built for. Both kernels here have
//! compact support of radius `2h`: `W`, `dW/dr` and `F` are exactly zero for
//! every `r ≥ support_radius()` (the test is made on `r` itself, so rounding
//! in `q = r/h` cannot leak a tiny value past the cut-off), and `W ≥ 0`
//! everywhere.
//!
//! | kernel | formula (q = r/h, 0 ≤ q < 2) | σ_D (1-D, 2-D, 3-D) |
//! |---|---|---|
//! | [`WendlandC2`] | `σ (1 − q/2)⁴ (2q + 1)` | `3/(4h)`, `7/(4πh²)`, `21/(16πh³)` |
//! | [`CubicSpline`] | `σ (1 − 1.5q² + 0.75q³)` for q < 1, `σ (2 − q)³/4` for 1 ≤ q < 2 | `2/(3h)`, `10/(7πh²)`, `1/(πh³)` |
//!
//! The gradient with respect to the first particle is
//! `∇_a W_ab = (r_ab / r) dW/dr`, with `r_ab = r_a − r_b`. Kernels also expose
//! `F(r) = (1/r) dW/dr`, which is finite at `r = 0` and lets the solver form
//! the gradient as `F(r) r_ab` without dividing by `r`.
//!
//! On a particle lattice of spacing `dx` (volumes `V_b = dx^D`) the discrete
//! sums approximate their continuum values `Σ_b W_ab V_b ≈ 1`,
//! `Σ_b ∇_a W_ab V_b ≈ 0` and `Σ_b (r_b − r_a) ⊗ ∇_a W_ab V_b ≈ I` (note the
//! sign: `−Σ_b r_ab ⊗ ∇_a W_ab V_b ≈ I`). On a perfect lattice with
//! `h/dx ∈ [1.2, 2]` the partition of unity is within 1.8 % (Wendland) and
//! 0.5 % (cubic spline) in 1-, 2- and 3-D; the identity within 2.4 % for the
//! cubic spline, while the more sharply peaked Wendland kernel reaches
//! 3.6 % (2-D) and 5.8 % (1-D) at `h/dx = 1.2` and is within 3 % only from
//! `h/dx ≈ 1.28` (2-D) / 1.34 (1-D). Disordered particles add a
//! quadrature noise that dominates at small `h/dx`: see
//! `tests/lattice.rs`.
//!
//! ```
//! use sph_kernels::{Kernel, WendlandC2};
//! let k = WendlandC2::<2>::new(0.01).unwrap();
//! assert_eq!(k.support_radius(), 0.02);
//! assert!(k.w(0.0) > k.w(0.005));
//! assert_eq!(k.w(0.02), 0.0);
//! ```

mod cubic_spline;
mod error;
mod wendland;

pub use cubic_spline::CubicSpline;
pub use error::KernelError;
pub use wendland::WendlandC2;
/// Eight `f32` lanes, the SIMD width of the single-precision pair sweep
/// (re-exported from the `wide` crate).
pub use wide::f32x8;
/// Two `f64` lanes (re-exported from the `wide` crate): the [`F64Lanes`]
/// of builds without AVX-512.
pub use wide::f64x2;
/// The `f64` lanes of the pair loops: eight (one 512-bit register) where
/// the build targets AVX-512, else two.
///
/// On an AVX-512 CPU (measured on AMD Zen 5) eight lanes make a step of
/// the 2-D DualSPHysics preset 21 % cheaper per particle in its splashing
/// last tenth and 7 % in its first (one thread); without AVX-512,
/// `f64x8` is two or four narrower operations and the two lanes the loops
/// were tuned with are kept (see `docs/performance.md`). The sums of a
/// particle's pairs are added lane by lane, so results differ in their
/// last bits between the two widths (not between thread counts).
#[cfg(target_feature = "avx512f")]
pub type F64Lanes = wide::f64x8;
/// The `f64` lanes of the pair loops: eight (one 512-bit register) where
/// the build targets AVX-512, else two (see the AVX-512 form's doc).
#[cfg(not(target_feature = "avx512f"))]
pub type F64Lanes = wide::f64x2;
/// Number of [`F64Lanes`] lanes.
pub const F64_LANES: usize = std::mem::size_of::<F64Lanes>() / std::mem::size_of::<f64>();

use nalgebra::SVector;

/// A radially symmetric SPH smoothing kernel in `D` dimensions.
///
/// Implementations are small `Copy` values (smoothing length and
/// normalisation) so the solver can be generic over them and the compiler can
/// inline every call.
pub trait Kernel<const D: usize>: Copy + Send + Sync + std::fmt::Debug {
    /// Short lower-case name, e.g. `"wendland"`.
    const NAME: &'static str;
    /// Smoothing length `h` in metres.
    fn smoothing_length(&self) -> f64;
    /// Radius beyond which `W = 0`, in metres (here `2h`).
    fn support_radius(&self) -> f64;
    /// Kernel value `W(r)` in 1/m^D; zero for `r ≥ support_radius()`.
    fn w(&self, r: f64) -> f64;
    /// Radial derivative `dW/dr` in 1/m^(D+1); zero beyond the support.
    fn dw_dr(&self, r: f64) -> f64;
    /// `F(r) = (1/r) dW/dr` in 1/m^(D+2), finite at `r = 0`.
    fn f(&self, r: f64) -> f64;
    /// `W` at [`F64_LANES`] distances at once, for SIMD pair loops. Each lane equals
    /// [`Kernel::w`] bit for bit (the default evaluates lane by lane;
    /// implementations override it with branch-free lane arithmetic).
    #[inline(always)]
    fn w_lanes(&self, r: F64Lanes) -> F64Lanes {
        F64Lanes::new(r.to_array().map(|x| self.w(x)))
    }
    /// `F = (1/r) dW/dr` at [`F64_LANES`] distances at once; each lane equals
    /// [`Kernel::f`] bit for bit.
    #[inline(always)]
    fn f_lanes(&self, r: F64Lanes) -> F64Lanes {
        F64Lanes::new(r.to_array().map(|x| self.f(x)))
    }
    /// `W` at eight distances in single precision, for the `f32` pair sweep.
    /// The default rounds [`Kernel::w`] lane by lane; implementations
    /// override it with the same formula in `f32` lane arithmetic (relative
    /// error of a few `f32` ulps, about 10⁻⁷).
    #[inline(always)]
    fn w_lanes_f32(&self, r: f32x8) -> f32x8 {
        f32x8::new(r.to_array().map(|x| self.w(x as f64) as f32))
    }
    /// `F = (1/r) dW/dr` at eight distances in single precision (see
    /// [`Kernel::w_lanes_f32`]).
    #[inline(always)]
    fn f_lanes_f32(&self, r: f32x8) -> f32x8 {
        f32x8::new(r.to_array().map(|x| self.f(x as f64) as f32))
    }
    /// Gradient `∇_a W(r_a − r_b) = F(|r_ab|) r_ab` for `r_ab = r_a − r_b`.
    #[inline(always)]
    fn grad_w(&self, r_ab: &SVector<f64, D>) -> SVector<f64, D> {
        r_ab * self.f(r_ab.norm())
    }
}

/// Validates a smoothing length: finite and strictly positive.
pub(crate) fn check_smoothing_length(h: f64) -> Result<f64, KernelError> {
    if h.is_finite() && h > 0.0 {
        Ok(h)
    } else {
        Err(KernelError::InvalidSmoothingLength { value: h })
    }
}

/// Checks that a kernel's derived coefficients (normalisation, gradient
/// factor) are finite and non-zero for the smoothing length `h`.
pub(crate) fn check_coefficients(h: f64, coefficients: &[f64]) -> Result<(), KernelError> {
    if coefficients.iter().all(|c| c.is_finite() && *c != 0.0) {
        Ok(())
    } else {
        Err(KernelError::SmoothingLengthOutOfRange { value: h })
    }
}

/// Dimension check shared by the kernels: 1, 2 or 3.
pub(crate) fn check_dimension(d: usize) -> Result<(), KernelError> {
    if (1..=3).contains(&d) {
        Ok(())
    } else {
        Err(KernelError::UnsupportedDimension { dimension: d })
    }
}
