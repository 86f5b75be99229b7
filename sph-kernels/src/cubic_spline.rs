//! Cubic B-spline kernel (Monaghan & Lattanzio 1985).

use crate::{check_dimension, check_smoothing_length, f32x8, F64Lanes, Kernel, KernelError};
use std::f64::consts::PI;

/// Cubic spline: `W = σ_D (1 − 1.5q² + 0.75q³)` for `q < 1`,
/// `W = σ_D (2 − q)³ / 4` for `1 ≤ q < 2`, zero beyond (`q = r/h`).
///
/// `σ_1 = 2/(3h)`, `σ_2 = 10/(7πh²)`, `σ_3 = 1/(πh³)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline<const D: usize> {
    h: f64,
    inv_h: f64,
    sigma: f64,
}

impl<const D: usize> CubicSpline<D> {
    /// Builds the kernel for smoothing length `h` (m, finite, > 0).
    pub fn new(smoothing_length: f64) -> Result<Self, KernelError> {
        check_dimension(D)?;
        let h = check_smoothing_length(smoothing_length)?;
        let sigma = match D {
            1 => 2.0 / (3.0 * h),
            2 => 10.0 / (7.0 * PI * h * h),
            _ => 1.0 / (PI * h * h * h),
        };
        let inv_h = 1.0 / h;
        crate::check_coefficients(h, &[sigma, inv_h, sigma * inv_h * inv_h])?;
        Ok(Self { h, inv_h, sigma })
    }
}

impl<const D: usize> Kernel<D> for CubicSpline<D> {
    const NAME: &'static str = "cubic";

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
        let q = r * self.inv_h;
        if r >= 2.0 * self.h {
            0.0
        } else if q >= 1.0 {
            let t = (2.0 - q).max(0.0);
            0.25 * self.sigma * t * t * t
        } else {
            self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        }
    }

    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if r >= 2.0 * self.h {
            0.0
        } else if q >= 1.0 {
            let t = (2.0 - q).max(0.0);
            -0.75 * self.sigma * t * t * self.inv_h
        } else {
            self.sigma * (-3.0 * q + 2.25 * q * q) * self.inv_h
        }
    }

    #[inline(always)]
    fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let ih2 = self.inv_h * self.inv_h;
        if r >= 2.0 * self.h {
            0.0
        } else if q >= 1.0 {
            let t = (2.0 - q).max(0.0);
            -0.75 * self.sigma * t * t * ih2 / q
        } else {
            self.sigma * (-3.0 + 2.25 * q) * ih2
        }
    }

    #[inline(always)]
    fn w_lanes(&self, r: F64Lanes) -> F64Lanes {
        let s = F64Lanes::splat;
        let q = r * s(self.inv_h);
        let outside = r.simd_ge(s(2.0 * self.h));
        let outer = q.simd_ge(F64Lanes::ONE);
        let t = (s(2.0) - q).fast_max(F64Lanes::ZERO);
        let w_outer = s(0.25) * s(self.sigma) * t * t * t;
        let w_inner = s(self.sigma) * (F64Lanes::ONE - s(1.5) * q * q + s(0.75) * q * q * q);
        outside.select(F64Lanes::ZERO, outer.select(w_outer, w_inner))
    }

    #[inline(always)]
    fn f_lanes(&self, r: F64Lanes) -> F64Lanes {
        let s = F64Lanes::splat;
        let q = r * s(self.inv_h);
        let ih2 = s(self.inv_h * self.inv_h);
        let outside = r.simd_ge(s(2.0 * self.h));
        let outer = q.simd_ge(F64Lanes::ONE);
        let t = (s(2.0) - q).fast_max(F64Lanes::ZERO);
        // q is at least 1 in the lanes that keep the quotient.
        let f_outer = s(-0.75) * s(self.sigma) * t * t * ih2 / q;
        let f_inner = s(self.sigma) * (s(-3.0) + s(2.25) * q) * ih2;
        outside.select(F64Lanes::ZERO, outer.select(f_outer, f_inner))
    }

    #[inline(always)]
    fn w_lanes_f32(&self, r: f32x8) -> f32x8 {
        let s = f32x8::splat;
        let q = r * s(self.inv_h as f32);
        let outside = r.simd_ge(s((2.0 * self.h) as f32));
        let outer = q.simd_ge(f32x8::ONE);
        let t = (s(2.0) - q).fast_max(f32x8::ZERO);
        let sigma = s(self.sigma as f32);
        let w_outer = s(0.25) * sigma * t * t * t;
        let w_inner = sigma * (f32x8::ONE - s(1.5) * q * q + s(0.75) * q * q * q);
        outside.select(f32x8::ZERO, outer.select(w_outer, w_inner))
    }

    #[inline(always)]
    fn f_lanes_f32(&self, r: f32x8) -> f32x8 {
        let s = f32x8::splat;
        let q = r * s(self.inv_h as f32);
        let ih2 = s((self.inv_h * self.inv_h) as f32);
        let outside = r.simd_ge(s((2.0 * self.h) as f32));
        let outer = q.simd_ge(f32x8::ONE);
        let t = (s(2.0) - q).fast_max(f32x8::ZERO);
        let sigma = s(self.sigma as f32);
        // q is at least 1 in the lanes that keep the quotient.
        let f_outer = s(-0.75) * sigma * t * t * ih2 / q;
        let f_inner = sigma * (s(-3.0) + s(2.25) * q) * ih2;
        outside.select(f32x8::ZERO, outer.select(f_outer, f_inner))
    }
}
