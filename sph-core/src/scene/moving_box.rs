//! Moving boxes: boundary particles following a prescribed motion (a
//! gate), through the shared rules of `placement`. Moving polygons are in
//! `polygons`.

use super::SceneBuilder;
use crate::error::SceneError;
use crate::material::PhaseId;
use crate::particles::ParticleKind;
use sph_eos::Eos;
use sph_rheology::Rheology;

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// Fills the box `[lo, hi]` with boundary particles following `motion`
    /// (an index from [`add_motion`](Self::add_motion)).
    pub fn add_moving_box(
        &mut self,
        name: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        motion: usize,
    ) -> Result<usize, SceneError> {
        self.check_motion(motion)?;
        self.add_particles(name, phase, lo, hi, ParticleKind::MovingWall, motion as u16)
    }

    /// Refuses a motion index that [`add_motion`](Self::add_motion) did not
    /// return.
    pub(super) fn check_motion(&self, motion: usize) -> Result<(), SceneError> {
        if motion >= self.motions.len() {
            return Err(SceneError::InvalidParameter {
                name: "motion index",
                requirement: "an index returned by add_motion",
                value: motion as f64,
            });
        }
        Ok(())
    }
}
