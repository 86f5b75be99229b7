//! Wendland C2 kernel (Wendland 1995), the "quintic" kernel of SPHysics and
//! DualSPHysics.

use crate::{check_dimension, check_smoothing_length, f64x4, Kernel, KernelError};
use std::f64::consts::PI;

/// Wendland C2 kernel: `W(q) = σ_D (1 − q/2)⁴ (2q + 1)` for `q = r/h < 2`,
/// zero for `r ≥ 2h`.
///
/// `σ_1 = 3/(4h)`, `σ_2 = 7/(4πh²)`, `σ_3 = 21/(16πh³)`, which make
/// `∫ W dV = 1` in each dimension.
/// `dW/dr = −5 σ_D q (1 − q/2)³ / h`, `F = (1/r) dW/dr = −5 σ_D (1 − q/2)³ / h²`.
///
/// The same radial profile is used in 1-D (where it is positive definite but
/// not Wendland's minimal 1-D C2 function `(1 − q/2)³(1.5q + 1)`); only its
/// normalisation changes with the dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WendlandC2<const D: usize> {
    h: f64,
    inv_h: f64,
    sigma: f64,
}

impl<const D: usize> WendlandC2<D> {
    /// Builds the kernel for smoothing length `h` (m, finite, > 0).
    pub fn new(smoothing_length: f64) -> Result<Self, KernelError> {
        check_dimension(D)?;
        let h = check_smoothing_length(smoothing_length)?;
        let sigma = match D {
            1 => 3.0 / (4.0 * h),
            2 => 7.0 / (4.0 * PI * h * h),
            _ => 21.0 / (16.0 * PI * h * h * h),
        };
        Ok(Self {
            h,
            inv_h: 1.0 / h,
            sigma,
        })
    }
}

impl<const D: usize> Kernel<D> for WendlandC2<D> {
    const NAME: &'static str = "wendland";

    #[inline(always)]
    fn smoothing_length(&self) -> f64 {
        self.h
    }

    #[inline(always)]
    fn support_radius(&self) -> f64 {
        2.0 * self.h
    }

    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        if r >= 2.0 * self.h {
            return 0.0;
        }
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        self.sigma * t2 * t2 * (2.0 * q + 1.0)
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        if r >= 2.0 * self.h {
            return 0.0;
        }
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        -5.0 * self.sigma * q * t * t * t * self.inv_h
    }

    #[inline(always)]
    fn f(&self, r: f64) -> f64 {
        if r >= 2.0 * self.h {
            return 0.0;
        }
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        -5.0 * self.sigma * t * t * t * self.inv_h * self.inv_h
    }

    #[inline(always)]
    fn w_lanes(&self, r: f64x4) -> f64x4 {
        let outside = r.simd_ge(f64x4::splat(2.0 * self.h));
        let q = r * f64x4::splat(self.inv_h);
        let t = (f64x4::ONE - f64x4::splat(0.5) * q).fast_max(f64x4::ZERO);
        let t2 = t * t;
        let w = f64x4::splat(self.sigma) * t2 * t2 * (f64x4::splat(2.0) * q + f64x4::ONE);
        outside.select(f64x4::ZERO, w)
    }

    #[inline(always)]
    fn f_lanes(&self, r: f64x4) -> f64x4 {
        let outside = r.simd_ge(f64x4::splat(2.0 * self.h));
        let q = r * f64x4::splat(self.inv_h);
        let t = (f64x4::ONE - f64x4::splat(0.5) * q).fast_max(f64x4::ZERO);
        let f = f64x4::splat(-5.0 * self.sigma)
            * t
            * t
            * t
            * f64x4::splat(self.inv_h)
            * f64x4::splat(self.inv_h);
        outside.select(f64x4::ZERO, f)
    }
}
