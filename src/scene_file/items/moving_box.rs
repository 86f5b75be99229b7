//! `kind = "moving_box"`: a box `[min, max]` of wall particles following
//! its `motion` (any kind of `motion.rs`: a gate, a piston, a flap, a
//! shaken or rotating tank wall).

use super::Item;
use super::SceneFileError;
use crate::core::SceneBuilder;
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Item<'_, '_> {
    /// Adds the moving box `[lo, hi]` (m) and its motion.
    pub(super) fn add_moving_box<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<(), SceneFileError> {
        self.only("layers", self.spec.layers.is_some())?;
        let id = self.add_item_motion(b)?;
        self.added(b.add_moving_box(&self.spec.name, self.phase, lo, hi, id))
    }

    /// Adds the item's `motion` (refused when absent) to `b`, under the
    /// item's name; returns its index.
    pub(super) fn add_item_motion<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
    ) -> Result<usize, SceneFileError> {
        let (g, key) = (self.spec, &self.key);
        let m = g
            .motion
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}.motion: missing")))?;
        let motion = self.motion::<D>(m, b.gravity_vector().norm())?;
        b.add_shared_motion(&g.name, motion)
            .map_err(|e| self.err(format!("{key}.motion: {e}")))
    }
}
