//! `kind = "tank"`: an open-topped tank of `layers` wall layers around the
//! inner box `[min, max]`.

use super::Item;
use super::SceneFileError;
use crate::core::SceneBuilder;
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Item<'_, '_> {
    /// Adds the tank around the inner box `[lo, hi]` (m).
    pub(super) fn add_tank<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<(), SceneFileError> {
        self.only("motion", self.spec.motion.is_some())?;
        let layers = self.layers("wall layers of the tank")?;
        self.added(b.add_tank(&self.spec.name, self.phase, lo, hi, layers))
    }
}
