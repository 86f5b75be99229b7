//! `kind = "fluid_polygon"`, `kind = "wall_polygon"` and
//! `kind = "moving_polygon"` (2-D): a polygon of `vertices` filled with
//! fluid, or `layers` wall layers inside its edges, standing or following
//! its `motion` (any kind of `motion.rs`).

use super::Item;
use super::SceneFileError;
use crate::core::SceneBuilder;
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Item<'_, '_> {
    /// Adds the polygon item (any kind ending in `_polygon`).
    pub(super) fn add_polygon<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
    ) -> Result<(), SceneFileError> {
        let (g, key) = (self.spec, &self.key);
        self.only("min", g.min.is_some())?;
        self.only("max", g.max.is_some())?;
        let vertices = self.vertices()?;
        if g.kind != "moving_polygon" {
            self.only("motion", g.motion.is_some())?;
        }
        let r = match g.kind.as_str() {
            "fluid_polygon" => {
                self.only("layers", g.layers.is_some())?;
                b.fill_polygon(&g.name, self.phase, &vertices)
            }
            "wall_polygon" => {
                let layers = self.layers("wall layers inside the edges")?;
                b.add_wall_polygon(&g.name, self.phase, &vertices, layers)
            }
            "moving_polygon" => {
                let layers = self.layers("wall layers inside the edges")?;
                let id = self.add_item_motion(b)?;
                b.add_moving_polygon(&g.name, self.phase, &vertices, layers, id)
            }
            o => {
                return Err(self.err(format!(
                    "{key}.kind must be \"fluid_polygon\", \"wall_polygon\" or \"moving_polygon\", got {o:?}"
                )))
            }
        };
        self.added(r)
    }

    /// The vertices `[[x, y], …]` (m), refused when absent.
    fn vertices(&self) -> Result<Vec<[f64; 2]>, SceneFileError> {
        let key = &self.key;
        let vs = self
            .spec
            .vertices
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}.vertices: missing")))?;
        let mut vertices = Vec::with_capacity(vs.len());
        for (j, v) in vs.iter().enumerate() {
            vertices.push(self.case.vector::<2>(&format!("{key}.vertices[{j}]"), v)?);
        }
        Ok(vertices)
    }
}
