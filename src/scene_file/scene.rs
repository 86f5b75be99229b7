//! The scene of a case, built through [`SceneBuilder`] in the file's
//! order: `[scene]` (spacing, domain, memory, gravity, periodicity), then
//! the materials (`materials`) and the geometry items (`items`). Uses
//! `case`.

use super::case::Case;
use super::SceneFileError;
use crate::core::{Scene, SceneBuilder};
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Case<'_> {
    /// The scene alone (for tests and inspection): what [`run`](super::run)
    /// builds before its solver.
    pub fn scene_for_tests<R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<Scene<D, Tait, R>, SceneFileError> {
        self.scene::<R, D>()
    }

    /// The scene, built through [`SceneBuilder`] item by item.
    pub(super) fn scene<R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<Scene<D, Tait, R>, SceneFileError> {
        let f = &self.file;
        let dx = self.num("scene.spacing", &f.scene.spacing)?;
        let lo = self.vector::<D>("scene.domain.min", &f.scene.domain.min)?;
        let hi = self.vector::<D>("scene.domain.max", &f.scene.domain.max)?;
        let mut b = SceneBuilder::<D, Tait, R>::new(dx, lo, hi)
            .map_err(|e| self.err(format!("[scene]: {e}")))?;
        b.memory_limit(self.memory_limit()?);
        if let Some(g) = &f.scene.gravity {
            let g = self.vector::<D>("scene.gravity", g)?;
            b.gravity(g)
                .map_err(|e| self.err(format!("scene.gravity: {e}")))?;
        }
        b.particle_mass_rule(match f.scene.particle_mass {
            super::ParticleMassSpec::Tiled => crate::core::ParticleMass::Tiled,
            super::ParticleMassSpec::Rest => crate::core::ParticleMass::Rest,
        });
        b.periodic(self.periodic_axes::<D>()?);
        if let Some(room) = &f.scene.room_above {
            let room = self.num("scene.room_above", room)?;
            b.room_above(room)
                .map_err(|e| self.err(format!("scene.room_above: {e}")))?;
        }
        self.add_materials(&mut b)?;
        for (k, g) in f.geometry.iter().enumerate() {
            self.add_item(&mut b, k, g)?;
        }
        b.build()
            .map_err(|e| self.err(format!("building the scene: {e}")))
    }

    /// `scene.periodic` (axis names) and `scene.periodic_x` as one flag
    /// per axis; an unknown name, or an axis the dimension does not have,
    /// is refused by name.
    fn periodic_axes<const D: usize>(&self) -> Result<[bool; D], SceneFileError> {
        let f = &self.file;
        let mut periodic = [false; D];
        periodic[0] = f.scene.periodic_x;
        for name in &f.scene.periodic {
            let d = match name.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => {
                    return Err(self.err(format!(
                    "scene.periodic: no axis named {name:?} (the axes are \"x\", \"y\" and \"z\")"
                )))
                }
            };
            if d >= D {
                return Err(self.err(format!(
                    "scene.periodic: {name:?} is not an axis of a {D}-D scene"
                )));
            }
            periodic[d] = true;
        }
        Ok(periodic)
    }
}
