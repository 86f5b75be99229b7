//! `kind = "moving_box"`: a box `[min, max]` of wall particles following
//! its `motion` (a velocity from `start` to `end`, s), such as a gate.

use super::Item;
use super::SceneFileError;
use crate::core::{LinearMotion, SceneBuilder};
use crate::eos::Tait;
use crate::scene_file::MotionSpec;
use crate::scenes::SceneRheology;

impl Item<'_, '_> {
    /// Adds the moving box `[lo, hi]` (m) and its motion.
    pub(super) fn add_moving_box<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<(), SceneFileError> {
        let (g, key) = (self.spec, &self.key);
        self.only("layers", g.layers.is_some())?;
        let m = g
            .motion
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}.motion: missing")))?;
        let motion = self.motion::<D>(m)?;
        let id = b
            .add_motion(&g.name, motion)
            .map_err(|e| self.err(format!("{key}.motion: {e}")))?;
        self.added(b.add_moving_box(&g.name, self.phase, lo, hi, id))
    }

    /// The linear motion `m` of the item.
    fn motion<const D: usize>(&self, m: &MotionSpec) -> Result<LinearMotion<D>, SceneFileError> {
        let (case, key) = (self.case, &self.key);
        let v = case.vector::<D>(&format!("{key}.motion.velocity"), &m.velocity)?;
        let start = case.opt(&format!("{key}.motion.start"), &m.start, 0.0)?;
        let mut motion = LinearMotion::new(start, v.into());
        if let Some(end) = &m.end {
            motion = motion.until(case.num(&format!("{key}.motion.end"), end)?);
        }
        Ok(motion)
    }
}
