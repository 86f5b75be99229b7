//! Wendland C2 kernel (Wendland 1995), the "quintic" kernel of SPHysics and
//! DualSPHysics.

use crate::{check_dimension, check_smoothing_length, f32x8, F64Lanes, Kernel, KernelError};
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
    /// `0.5/h`, so that `1 − q/2 = 1 − r·(0.5/h)` (the same bits: halving
    /// is exact).
    half_inv_h: f64,
    /// `−5σ/h²`, the factor of `F = −5σ/h² (1 − q/2)³`.
    f_coef: f64,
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
        let inv_h = 1.0 / h;
        let f_coef = -5.0 * sigma * inv_h * inv_h;
        crate::check_coefficients(h, &[sigma, inv_h, f_coef])?;
        Ok(Self {
            h,
            inv_h,
            sigma,
            half_inv_h: 0.5 * inv_h,
            f_coef,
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

    /// `F = −5σ/h² t³`, `t = 1 − q/2`; exactly 0 from `r = 2h` on.
    #[inline(always)]
    fn f(&self, r: f64) -> f64 {
        if r >= 2.0 * self.h {
            return 0.0;
        }
        let t = (1.0 - r * self.half_inv_h).max(0.0);
        self.f_coef * t * (t * t)
    }

    #[inline(always)]
    fn w_lanes(&self, r: F64Lanes) -> F64Lanes {
        let outside = r.simd_ge(F64Lanes::splat(2.0 * self.h));
        let q = r * F64Lanes::splat(self.inv_h);
        let t = (F64Lanes::ONE - F64Lanes::splat(0.5) * q).fast_max(F64Lanes::ZERO);
        let t2 = t * t;
        let w = F64Lanes::splat(self.sigma) * t2 * t2 * (F64Lanes::splat(2.0) * q + F64Lanes::ONE);
        outside.select(F64Lanes::ZERO, w)
    }

    #[inline(always)]
    fn f_lanes(&self, r: F64Lanes) -> F64Lanes {
        let outside = r.simd_ge(F64Lanes::splat(2.0 * self.h));
        let t = (F64Lanes::ONE - r * F64Lanes::splat(self.half_inv_h)).fast_max(F64Lanes::ZERO);
        outside.select(F64Lanes::ZERO, F64Lanes::splat(self.f_coef) * t * (t * t))
    }

    #[inline(always)]
    fn w_lanes_f32(&self, r: f32x8) -> f32x8 {
        let s = f32x8::splat;
        let outside = r.simd_ge(s((2.0 * self.h) as f32));
        let q = r * s(self.inv_h as f32);
        let t = (f32x8::ONE - s(0.5) * q).fast_max(f32x8::ZERO);
        let t2 = t * t;
        let w = s(self.sigma as f32) * t2 * t2 * (s(2.0) * q + f32x8::ONE);
        outside.select(f32x8::ZERO, w)
    }

    #[inline(always)]
    fn f_lanes_f32(&self, r: f32x8) -> f32x8 {
        let s = f32x8::splat;
        let outside = r.simd_ge(s((2.0 * self.h) as f32));
        let t = (f32x8::ONE - r * s(self.half_inv_h as f32)).fast_max(f32x8::ZERO);
        outside.select(f32x8::ZERO, s(self.f_coef as f32) * t * (t * t))
    }
}
