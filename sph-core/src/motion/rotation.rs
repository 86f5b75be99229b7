//! A rotation about a fixed axis: a rotating tank, a rolling ship's tank, a
//! flap.

use super::{check_finite, check_window, local_time, require, rotation_matrix, skew, Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;
use std::f64::consts::TAU;

/// How the angle of a [`RotationMotion`] evolves with the time `τ` (s) into
/// its window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleLaw {
    /// `θ = ω τ` at the constant rate `ω` (rad/s).
    Constant {
        /// Rate `ω` (rad/s, positive anticlockwise about the axis).
        rate: f64,
    },
    /// `θ = A (sin(2π f τ + φ) − sin φ)` (rolling, pitching).
    Sinusoidal {
        /// Amplitude `A` (rad).
        amplitude: f64,
        /// Frequency `f` (Hz).
        frequency: f64,
        /// Phase `φ` (rad).
        phase: f64,
    },
}

impl AngleLaw {
    /// The angle (rad) and its rate (rad/s) at `tau`.
    pub fn at(&self, tau: f64) -> (f64, f64) {
        match *self {
            AngleLaw::Constant { rate } => (rate * tau, rate),
            AngleLaw::Sinusoidal {
                amplitude,
                frequency,
                phase,
            } => {
                let w = TAU * frequency;
                let (s, c) = (w * tau + phase).sin_cos();
                (amplitude * (s - phase.sin()), amplitude * w * c)
            }
        }
    }
}

/// A rotation by the angle `θ(τ)` of an [`AngleLaw`] about the axis through
/// `centre` (m) along the unit `axis` (3-D; in 2-D the rotation is in the
/// plane, about `z`), inside the window `[start, end)`; frozen after it:
///
/// ```text
/// x(t) = c + R(θ) (x(0) − c),   v(x) = θ̇ a × (x − c)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationMotion<const D: usize> {
    /// A point of the axis (m).
    pub centre: SVector<f64, D>,
    /// The unit axis (3-D; `[0, 0, 1]` in 2-D).
    pub axis: [f64; 3],
    /// The angle's law.
    pub angle: AngleLaw,
    /// Start of the window (s).
    pub start_time: f64,
    /// End of the window (s; `None`: forever).
    pub end_time: Option<f64>,
}

impl<const D: usize> RotationMotion<D> {
    /// Rotates about the axis through `centre` along `axis` (normalised
    /// here; `[0, 0, 1]` for 2-D) by `angle`, from time 0.
    pub fn new(centre: SVector<f64, D>, axis: [f64; 3], angle: AngleLaw) -> Self {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let axis = if n > 0.0 {
            [axis[0] / n, axis[1] / n, axis[2] / n]
        } else {
            axis
        };
        Self {
            centre,
            axis,
            angle,
            start_time: 0.0,
            end_time: None,
        }
    }

    /// Moves only in `[start, end)` (s).
    pub fn between(mut self, start: f64, end: Option<f64>) -> Self {
        self.start_time = start;
        self.end_time = end;
        self
    }
}

impl<const D: usize> Motion<D> for RotationMotion<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let (tau, moving) = local_time(t, self.start_time, self.end_time);
        let (theta, rate) = self.angle.at(tau);
        // In 2-D the axis is ±z: its sign sets the sense.
        let sense = if D == 3 { 1.0 } else { self.axis[2] };
        let (theta, rate) = (sense * theta, sense * rate);
        let r = rotation_matrix::<D>(&self.axis, theta);
        Pose {
            rotation: Some(r),
            offset: self.centre - r * self.centre,
            spin: moving.then(|| skew::<D>(&self.axis, rate)),
            centre: self.centre,
            velocity: SVector::zeros(),
        }
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, self.end_time)
    }

    fn rotates(&self) -> bool {
        true
    }

    fn check(&self) -> Result<(), SceneError> {
        check_window(self.start_time, self.end_time)?;
        check_finite("motion.centre", "finite", self.centre.iter().copied())?;
        check_finite("motion.axis", "finite", self.axis)?;
        if D == 3 {
            let n = self.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
            require(
                (n - 1.0).abs() < 1e-9,
                "motion.axis",
                "a non-zero vector",
                n,
            )?;
        } else {
            require(
                self.axis[0] == 0.0 && self.axis[1] == 0.0 && self.axis[2] != 0.0,
                "motion.axis",
                "along ±z in 2-D (rotations are in the plane)",
                self.axis[0].abs().max(self.axis[1].abs()),
            )?;
        }
        match self.angle {
            AngleLaw::Constant { rate } => check_finite("motion.rate", "finite (rad/s)", [rate]),
            AngleLaw::Sinusoidal {
                amplitude,
                frequency,
                phase,
            } => {
                check_finite("motion.amplitude", "finite (rad)", [amplitude])?;
                check_finite("motion.phase", "finite (rad)", [phase])?;
                require(
                    frequency.is_finite() && frequency > 0.0,
                    "motion.frequency",
                    "positive and finite (Hz)",
                    frequency,
                )
            }
        }
    }
}
