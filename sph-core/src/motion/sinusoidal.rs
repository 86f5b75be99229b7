//! A sinusoidal translation (a shaken tank, a piston of one frequency).

use super::{check_finite, check_window, local_time, require, Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;
use std::f64::consts::TAU;

/// Displacement `d(τ) = A (sin(ω τ + φ) − sin φ)` along the vector
/// amplitude `A` (m), with `ω = 2π f`, `τ = t − start` inside the window
/// `[start, end)`; at rest before it, frozen after it. Velocity
/// `A ω cos(ω τ + φ)` (m/s) inside the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinusoidalMotion<const D: usize> {
    /// Amplitude vector `A` (m).
    pub amplitude: SVector<f64, D>,
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Phase `φ` (rad) at the start.
    pub phase: f64,
    /// Start of the window (s).
    pub start_time: f64,
    /// End of the window (s; `None`: forever).
    pub end_time: Option<f64>,
}

impl<const D: usize> SinusoidalMotion<D> {
    /// Oscillates with `amplitude` (m) at `frequency` (Hz) from time 0,
    /// starting at phase 0 (at rest position, at its largest speed).
    pub fn new(amplitude: SVector<f64, D>, frequency: f64) -> Self {
        Self {
            amplitude,
            frequency,
            phase: 0.0,
            start_time: 0.0,
            end_time: None,
        }
    }

    /// Starts at phase `phase` (rad).
    pub fn with_phase(mut self, phase: f64) -> Self {
        self.phase = phase;
        self
    }

    /// Moves only in `[start, end)` (s).
    pub fn between(mut self, start: f64, end: Option<f64>) -> Self {
        self.start_time = start;
        self.end_time = end;
        self
    }
}

impl<const D: usize> Motion<D> for SinusoidalMotion<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let (tau, moving) = local_time(t, self.start_time, self.end_time);
        let w = TAU * self.frequency;
        let d = self.amplitude * ((w * tau + self.phase).sin() - self.phase.sin());
        let v = if moving {
            self.amplitude * (w * (w * tau + self.phase).cos())
        } else {
            SVector::zeros()
        };
        Pose::translation(d, v)
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, self.end_time)
    }

    fn check(&self) -> Result<(), SceneError> {
        check_window(self.start_time, self.end_time)?;
        check_finite("motion.amplitude", "finite", self.amplitude.iter().copied())?;
        check_finite("motion.phase", "finite", [self.phase])?;
        require(
            self.frequency.is_finite() && self.frequency > 0.0,
            "motion.frequency",
            "positive and finite (Hz)",
            self.frequency,
        )
    }
}
