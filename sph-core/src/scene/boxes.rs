//! Fluid boxes and fixed wall boxes: a lattice filling `[lo, hi]`, through
//! the shared rules of `placement`.

use super::SceneBuilder;
use crate::error::SceneError;
use crate::material::PhaseId;
use crate::particles::{ParticleKind, NO_MOTION};
use sph_eos::Eos;
use sph_rheology::Rheology;

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// Fills the box `[lo, hi]` (m) with fluid of `phase` on the lattice
    /// `lo + (i + ½)Δx` (round((hi − lo)/Δx) particles per axis, centred in
    /// the box when its length is not a multiple of Δx). Returns the number
    /// of particles added.
    pub fn fill_box(
        &mut self,
        name: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<usize, SceneError> {
        self.add_particles(name, phase, lo, hi, ParticleKind::Fluid, NO_MOTION)
    }

    /// Fills the box `[lo, hi]` with fixed boundary particles that use the
    /// EOS of `phase`.
    pub fn add_wall_box(
        &mut self,
        name: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<usize, SceneError> {
        self.add_particles(name, phase, lo, hi, ParticleKind::Wall, NO_MOTION)
    }
}
