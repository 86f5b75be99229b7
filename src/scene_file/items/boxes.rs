//! `kind = "fluid_box"` and `kind = "wall_box"`: a box `[min, max]` of
//! fluid or of fixed wall particles.

use super::Item;
use super::SceneFileError;
use crate::core::SceneBuilder;
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Item<'_, '_> {
    /// Adds the fluid or wall box `[lo, hi]` (m).
    pub(super) fn add_box<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<(), SceneFileError> {
        let g = self.spec;
        self.only("layers", g.layers.is_some())?;
        self.only("motion", g.motion.is_some())?;
        let r = if g.kind == "fluid_box" {
            b.fill_box(&g.name, self.phase, lo, hi)
        } else {
            b.add_wall_box(&g.name, self.phase, lo, hi)
        };
        self.added(r)
    }
}
