//! Prescribed rigid motions of boundary particles: gates, pistons, flaps,
//! rolling and rotating tanks.
//!
//! A motion is a [`Motion`]: for every time `t` (s) it gives the wall's
//! [`Pose`], the rigid map from its particles' positions at `t = 0` to their
//! positions at `t`,
//!
//! ```text
//! x(t) = R(t) x(0) + b(t)          (R a rotation, b an offset, m)
//! v(x, t) = Ω(t) (x − c(t)) + u(t)  (Ω = Ṙ Rᵀ the spin, 1/s; c a point of
//!                                    the body, u its velocity, m/s)
//! ```
//!
//! The solver advances a moving particle from `t0` to `t1` by the rigid map
//! between the two poses, `x1 = R1 R0ᵀ (x0 − b0) + b1` (for a translation,
//! `x1 = x0 + (b1 − b0)`), so the motion is exact whatever the time step and
//! no state beyond the particles' positions is needed (a checkpoint resumes
//! it to the bit). The mDBC ghost offsets of a rotating wall turn with it,
//! `g(t) = R(t) g(0)`.
//!
//! The motions shipped: [`LinearMotion`] (constant velocity in a window),
//! [`SinusoidalMotion`], [`AcceleratedMotion`] (a uniform acceleration with a
//! smooth ramp), [`RotationMotion`] (about an axis, at a constant rate or
//! sinusoidally), [`TabulatedMotion`] (piecewise-linear displacements of a
//! time series), [`MotionSequence`] (several in turn), and the wave makers
//! [`PistonWaveMaker`] and [`FlapWaveMaker`] (`wave_maker.rs`).

mod accelerated;
mod linear;
mod rotation;
mod sequence;
mod sinusoidal;
mod table;
mod wave_maker;

pub use accelerated::AcceleratedMotion;
pub use linear::LinearMotion;
pub use rotation::{AngleLaw, RotationMotion};
pub use sequence::MotionSequence;
pub use sinusoidal::SinusoidalMotion;
pub use table::TabulatedMotion;
pub use wave_maker::{FlapWaveMaker, PistonWaveMaker, WaveMakerTheory, WaveOrder};

use crate::error::SceneError;
use nalgebra::{SMatrix, SVector};
use std::fmt::Debug;

/// A prescribed rigid motion of a set of boundary particles.
///
/// Implementations give the pose at any time from the state at `t = 0`; a
/// motion of one's own plugs into [`SceneBuilder::add_motion`](crate::SceneBuilder::add_motion)
/// as the shipped ones do.
pub trait Motion<const D: usize>: Debug + Send + Sync {
    /// The pose at time `t` (s), relative to the particles' positions at 0.
    fn pose(&self, t: f64) -> Pose<D>;

    /// The time window `[start, end)` (s; `None`: forever) in which the
    /// motion moves; before it the pose is the identity, after it the pose
    /// stays that at `end` (used to chain motions in a [`MotionSequence`]).
    fn window(&self) -> (f64, Option<f64>);

    /// Whether the pose can rotate (the solver then turns the mDBC ghost
    /// offsets of its particles).
    fn rotates(&self) -> bool {
        false
    }

    /// Checks the parameters: the first one that is not finite or out of
    /// range, by name and value.
    fn check(&self) -> Result<(), SceneError>;
}

/// The rigid pose of a moving wall at one time: `x(t) = R x(0) + b` and the
/// velocity field `v(x) = Ω (x − c) + u` (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose<const D: usize> {
    /// Rotation `R` (`None`: the identity).
    pub rotation: Option<SMatrix<f64, D, D>>,
    /// Offset `b` (m): for a translation, the displacement.
    pub offset: SVector<f64, D>,
    /// Spin `Ω = Ṙ Rᵀ` (1/s; `None`: no rotation rate).
    pub spin: Option<SMatrix<f64, D, D>>,
    /// A point `c` of the body at this time (m), the centre of the spin.
    pub centre: SVector<f64, D>,
    /// Velocity `u` of the point `c` (m/s).
    pub velocity: SVector<f64, D>,
}

impl<const D: usize> Pose<D> {
    /// The pose at rest where it started.
    pub fn identity() -> Self {
        Self::translation(SVector::zeros(), SVector::zeros())
    }

    /// A translation by `displacement` (m) moving at `velocity` (m/s).
    pub fn translation(displacement: SVector<f64, D>, velocity: SVector<f64, D>) -> Self {
        Self {
            rotation: None,
            offset: displacement,
            spin: None,
            centre: SVector::zeros(),
            velocity,
        }
    }

    /// The velocity (m/s) of the body's point at `x` (m).
    #[inline(always)]
    pub fn velocity_at(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        match &self.spin {
            None => self.velocity,
            Some(w) => w * (x - self.centre) + self.velocity,
        }
    }

    /// The image of the position `x0` (m) at time 0.
    pub fn apply(&self, x0: &SVector<f64, D>) -> SVector<f64, D> {
        match &self.rotation {
            None => x0 + self.offset,
            Some(r) => r * x0 + self.offset,
        }
    }

    /// A direction (a ghost offset) of time 0 turned to this pose.
    #[inline(always)]
    pub fn turn(&self, g: &SVector<f64, D>) -> SVector<f64, D> {
        match &self.rotation {
            None => *g,
            Some(r) => r * g,
        }
    }

    /// This pose, frozen, followed by `later` (moving): the composition
    /// `later ∘ self`, with the velocity field of `later`.
    pub fn then(&self, later: &Pose<D>) -> Pose<D> {
        let rotation = match (&later.rotation, &self.rotation) {
            (None, None) => None,
            (Some(a), None) => Some(*a),
            (None, Some(b)) => Some(*b),
            (Some(a), Some(b)) => Some(a * b),
        };
        Pose {
            rotation,
            offset: later.turn(&self.offset) + later.offset,
            spin: later.spin,
            centre: later.centre,
            velocity: later.velocity,
        }
    }
}

/// The rigid map of one motion from the pose at `t0` to that at `t1`, worked
/// out once per motion and step and applied to each of its particles.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RigidStep<const D: usize> {
    /// `R1 R0ᵀ`, or `None` for a translation.
    turn: Option<SMatrix<f64, D, D>>,
    /// `b1 − b0` for a translation, else `b0`.
    from: SVector<f64, D>,
    /// `b1`.
    to: SVector<f64, D>,
    /// The pose at `t1` (for the velocities).
    end: Pose<D>,
}

impl<const D: usize> RigidStep<D> {
    /// The map from the pose at `t0` to that at `t1` of `motion`.
    pub(crate) fn of(motion: &dyn Motion<D>, t0: f64, t1: f64) -> Self {
        let (p0, p1) = (motion.pose(t0), motion.pose(t1));
        match (&p0.rotation, &p1.rotation) {
            (None, None) => Self {
                turn: None,
                from: p1.offset - p0.offset,
                to: p1.offset,
                end: p1,
            },
            (r0, r1) => {
                let eye = SMatrix::<f64, D, D>::identity();
                let (r0, r1) = (r0.unwrap_or(eye), r1.unwrap_or(eye));
                Self {
                    turn: Some(r1 * r0.transpose()),
                    from: p0.offset,
                    to: p1.offset,
                    end: p1,
                }
            }
        }
    }

    /// Position and velocity at `t1` of the particle at `x0` at `t0`.
    #[inline(always)]
    pub(crate) fn advance(&self, x0: &SVector<f64, D>) -> (SVector<f64, D>, SVector<f64, D>) {
        let x1 = match &self.turn {
            None => x0 + self.from,
            Some(m) => m * (x0 - self.from) + self.to,
        };
        (x1, self.end.velocity_at(&x1))
    }
}

/// The rotation by `angle` (rad) about the unit `axis` (in 2-D the axis is
/// `z`, and `axis` is ignored): Rodrigues' formula
/// `R = cos θ I + sin θ [a]× + (1 − cos θ) a aᵀ`.
pub(crate) fn rotation_matrix<const D: usize>(axis: &[f64; 3], angle: f64) -> SMatrix<f64, D, D> {
    let (s, c) = angle.sin_cos();
    let w = skew::<D>(axis, 1.0);
    SMatrix::from_fn(|i, j| {
        let eye = if i == j { 1.0 } else { 0.0 };
        let outer = if D == 3 { axis[i] * axis[j] } else { 0.0 };
        c * eye + s * w[(i, j)] + (1.0 - c) * outer
    })
}

/// The spin matrix of a rotation rate `rate` (rad/s) about the unit `axis`:
/// `rate [a]×` in 3-D, `rate [[0, −1], [1, 0]]` in 2-D.
pub(crate) fn skew<const D: usize>(axis: &[f64; 3], rate: f64) -> SMatrix<f64, D, D> {
    SMatrix::from_fn(|i, j| {
        let w = if D == 3 {
            match (i, j) {
                (0, 1) => -axis[2],
                (1, 0) => axis[2],
                (0, 2) => axis[1],
                (2, 0) => -axis[1],
                (1, 2) => -axis[0],
                (2, 1) => axis[0],
                _ => 0.0,
            }
        } else {
            match (i, j) {
                (0, 1) => -1.0,
                (1, 0) => 1.0,
                _ => 0.0,
            }
        };
        rate * w
    })
}

/// The time `t` (s) into the window `[start, end)`: 0 before it, `end −
/// start` after it, and whether the motion moves at `t`.
pub(crate) fn local_time(t: f64, start: f64, end: Option<f64>) -> (f64, bool) {
    let end = end.unwrap_or(f64::INFINITY);
    let moving = t >= start && t < end;
    ((t.min(end) - start).max(0.0), moving)
}

/// The first value of `values` that is not finite, as the error of `name`.
pub(crate) fn check_finite(
    name: &'static str,
    requirement: &'static str,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), SceneError> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(value) => Err(SceneError::InvalidParameter {
            name,
            requirement,
            value,
        }),
        None => Ok(()),
    }
}

/// `Err` naming `name` unless `ok`.
pub(crate) fn require(
    ok: bool,
    name: &'static str,
    requirement: &'static str,
    value: f64,
) -> Result<(), SceneError> {
    if ok {
        Ok(())
    } else {
        Err(SceneError::InvalidParameter {
            name,
            requirement,
            value,
        })
    }
}

/// The window `[start, end)` checked: finite, `end > start`.
pub(crate) fn check_window(start: f64, end: Option<f64>) -> Result<(), SceneError> {
    check_finite("motion.start", "finite", [start])?;
    if let Some(e) = end {
        check_finite("motion.end", "finite", [e])?;
        require(e > start, "motion.end", "after motion.start", e)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
