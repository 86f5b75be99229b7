//! A constant velocity in a time window (a gate lifted, a lid dragged).

use super::{Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;

/// A piecewise-linear prescribed motion: at rest until `start_time`, then a
/// constant `velocity` (m/s) until `end_time` (s, `None` = forever), at rest after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearMotion<const D: usize> {
    /// Time the motion starts (s).
    pub start_time: f64,
    /// Time the motion stops (s); `None` for never.
    pub end_time: Option<f64>,
    /// Velocity while moving (m/s).
    pub velocity: SVector<f64, D>,
}

impl<const D: usize> LinearMotion<D> {
    /// Moves at `velocity` from `start_time` on.
    pub fn new(start_time: f64, velocity: SVector<f64, D>) -> Self {
        Self {
            start_time,
            end_time: None,
            velocity,
        }
    }

    /// Stops the motion at `end_time` (s).
    pub fn until(mut self, end_time: f64) -> Self {
        self.end_time = Some(end_time);
        self
    }

    /// Velocity at time `t` (m/s).
    pub fn velocity_at(&self, t: f64) -> SVector<f64, D> {
        let moving = t >= self.start_time && self.end_time.is_none_or(|e| t < e);
        if moving {
            self.velocity
        } else {
            SVector::zeros()
        }
    }

    /// Displacement accumulated from time 0 to `t` (m).
    pub fn displacement_at(&self, t: f64) -> SVector<f64, D> {
        let end = self.end_time.unwrap_or(f64::INFINITY);
        let moved = (t.min(end) - self.start_time).max(0.0);
        self.velocity * moved
    }
}

impl<const D: usize> Motion<D> for LinearMotion<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        Pose::translation(self.displacement_at(t), self.velocity_at(t))
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, self.end_time)
    }

    fn check(&self) -> Result<(), SceneError> {
        super::check_finite(
            "motion",
            "finite start time, end time and velocity",
            [self.start_time, self.end_time.unwrap_or(0.0)]
                .into_iter()
                .chain(self.velocity.iter().copied()),
        )
    }
}
