//! Several motions in turn (a gate that lifts, then a tank that starts
//! rolling; a paddle's ramp, then its signal).

use super::{require, Motion, Pose};
use crate::error::SceneError;
use std::sync::Arc;

/// Motions played one after another: each one's window begins at or after
/// the end of the one before (every motion but the last has an end), and
/// each moves the wall from where the ones before left it. Centres and axes
/// of a later rotation are given where they are when it starts. The pose is
/// the composition `P_k ∘ … ∘ P_1` of the poses of the motions begun, with
/// the velocity of the one moving (none between windows).
#[derive(Debug, Clone)]
pub struct MotionSequence<const D: usize> {
    parts: Vec<Arc<dyn Motion<D>>>,
}

impl<const D: usize> MotionSequence<D> {
    /// The motions `parts` in turn; their windows are checked when the
    /// motion is added to a scene ([`Motion::check`]).
    pub fn new(parts: Vec<Arc<dyn Motion<D>>>) -> Self {
        Self { parts }
    }

    /// The motions in turn.
    pub fn parts(&self) -> &[Arc<dyn Motion<D>>] {
        &self.parts
    }
}

impl<const D: usize> Motion<D> for MotionSequence<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let mut pose = Pose::identity();
        for m in &self.parts {
            if t < m.window().0 {
                break;
            }
            pose = pose.then(&m.pose(t));
        }
        pose
    }

    fn window(&self) -> (f64, Option<f64>) {
        let start = self.parts.first().map_or(0.0, |m| m.window().0);
        let end = self.parts.last().and_then(|m| m.window().1);
        (start, end)
    }

    fn rotates(&self) -> bool {
        self.parts.iter().any(|m| m.rotates())
    }

    fn check(&self) -> Result<(), SceneError> {
        require(
            !self.parts.is_empty(),
            "motion.sequence",
            "at least one motion",
            0.0,
        )?;
        let mut end_before: Option<f64> = None;
        for (k, m) in self.parts.iter().enumerate() {
            m.check()?;
            let (start, end) = m.window();
            if let Some(e) = end_before {
                require(
                    start >= e,
                    "motion.sequence start",
                    "at or after the end of the motion before it",
                    start,
                )?;
            }
            if k + 1 < self.parts.len() {
                require(
                    end.is_some(),
                    "motion.sequence end",
                    "set for every motion but the last (s)",
                    k as f64,
                )?;
            }
            end_before = end;
        }
        Ok(())
    }
}
