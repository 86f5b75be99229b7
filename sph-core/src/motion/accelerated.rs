//! A uniform acceleration reached through a smooth ramp (a tank pushed
//! sideways, a sled).

use super::{check_finite, check_window, local_time, require, Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;
use std::f64::consts::PI;

/// A translation from rest whose acceleration rises from 0 to `a` (m/s²)
/// over the ramp time `T_r` (s) as `a (1 − cos(π τ/T_r))/2`, then stays `a`,
/// inside the window `[start, end)`; frozen after it. For `τ ≤ T_r`:
///
/// ```text
/// v(τ) = a/2 (τ − (T_r/π) sin(π τ/T_r))
/// d(τ) = a/2 (τ²/2 − (T_r/π)² (1 − cos(π τ/T_r)))
/// ```
///
/// and beyond it `v = v(T_r) + a (τ − T_r)`, `d = d(T_r) + v(T_r)(τ − T_r) +
/// a (τ − T_r)²/2`. The ramp keeps the sloshing it excites small when `T_r`
/// spans a few sloshing periods; `T_r = 0` is a sudden start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceleratedMotion<const D: usize> {
    /// The acceleration `a` after the ramp (m/s²).
    pub acceleration: SVector<f64, D>,
    /// The ramp time `T_r` (s).
    pub ramp: f64,
    /// Start of the window (s).
    pub start_time: f64,
    /// End of the window (s; `None`: forever): after it, at rest.
    pub end_time: Option<f64>,
}

impl<const D: usize> AcceleratedMotion<D> {
    /// Accelerates at `acceleration` (m/s²) from time 0, reached over `ramp` (s).
    pub fn new(acceleration: SVector<f64, D>, ramp: f64) -> Self {
        Self {
            acceleration,
            ramp,
            start_time: 0.0,
            end_time: None,
        }
    }

    /// (speed factor, displacement factor) of the acceleration at `tau`.
    fn factors(&self, tau: f64) -> (f64, f64) {
        let tr = self.ramp;
        let ramp = |s: f64| {
            if tr > 0.0 {
                let k = tr / PI;
                let (sn, cs) = (s / k).sin_cos();
                (0.5 * (s - k * sn), 0.5 * (0.5 * s * s - k * k * (1.0 - cs)))
            } else {
                (0.0, 0.0)
            }
        };
        if tau <= tr {
            ramp(tau)
        } else {
            let (v, d) = ramp(tr);
            let s = tau - tr;
            (v + s, d + v * s + 0.5 * s * s)
        }
    }
}

impl<const D: usize> Motion<D> for AcceleratedMotion<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let (tau, moving) = local_time(t, self.start_time, self.end_time);
        let (v, d) = self.factors(tau);
        let v = if moving { v } else { 0.0 };
        Pose::translation(self.acceleration * d, self.acceleration * v)
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, self.end_time)
    }

    fn check(&self) -> Result<(), SceneError> {
        check_window(self.start_time, self.end_time)?;
        check_finite(
            "motion.acceleration",
            "finite",
            self.acceleration.iter().copied(),
        )?;
        require(
            self.ramp.is_finite() && self.ramp >= 0.0,
            "motion.ramp",
            "finite and not negative (s)",
            self.ramp,
        )
    }
}
