//! `[[geometry]]`: each item of the file added to the scene, one file per
//! kind of item (`boxes`: `fluid_box` and `wall_box`, `tank`,
//! `moving_box`, `polygons`: `fluid_polygon`, `wall_polygon` and
//! `moving_polygon`), all
//! dispatched from [`add_item`](Case::add_item). A new kind of item is a
//! new file here and an arm of the dispatch. Uses `case`.

mod boxes;
mod motion;
mod moving_box;
mod polygons;
mod tank;

use super::case::Case;
use super::expr::Num;
use super::{GeometrySpec, SceneFileError};
use crate::core::{PhaseId, SceneBuilder, SceneError};
use crate::eos::Tait;
use crate::scenes::SceneRheology;

/// One `[[geometry]]` item being added: its key path (`geometry[k]
/// ("name")`, the prefix of its errors), its spec and its material's
/// phase.
struct Item<'c, 'a> {
    case: &'c Case<'a>,
    spec: &'c GeometrySpec,
    key: String,
    phase: PhaseId,
}

impl Case<'_> {
    /// Adds the `k`-th `[[geometry]]` item `g` to `b`.
    pub(super) fn add_item<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        k: usize,
        g: &GeometrySpec,
    ) -> Result<(), SceneFileError> {
        let item = Item::new(self, k, g)?;
        if g.kind.ends_with("_polygon") {
            return item.add_polygon(b);
        }
        item.add_cornered(b)
    }
}

impl<'c, 'a> Item<'c, 'a> {
    /// The item `g`, the `k`-th of the file, its material looked up.
    fn new(case: &'c Case<'a>, k: usize, g: &'c GeometrySpec) -> Result<Self, SceneFileError> {
        let key = format!("geometry[{k}] ({:?})", g.name);
        let materials = &case.file.material;
        let phase = materials
            .iter()
            .position(|m| m.name == g.material)
            .ok_or_else(|| {
                let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                case.err(format!(
                    "{key}.material: no material named {:?} (materials: {known:?})",
                    g.material
                ))
            })?;
        Ok(Self {
            case,
            spec: g,
            key,
            phase,
        })
    }

    /// An error of this item.
    fn err(&self, message: impl Into<String>) -> SceneFileError {
        self.case.err(message)
    }

    /// Refuses the key `field` when `present`: it is not one of this kind.
    fn only(&self, field: &str, present: bool) -> Result<(), SceneFileError> {
        if present {
            Err(self.err(format!(
                "{}.{field}: not a key of kind {:?}",
                self.key, self.spec.kind
            )))
        } else {
            Ok(())
        }
    }

    /// The wall layers of the item, refused when absent (`what`: what
    /// they are, for the message).
    fn layers(&self, what: &str) -> Result<usize, SceneFileError> {
        self.spec
            .layers
            .ok_or_else(|| self.err(format!("{}.layers: missing ({what})", self.key)))
    }

    /// The builder's answer for this item, its error prefixed by the key.
    fn added(&self, r: Result<usize, SceneError>) -> Result<(), SceneFileError> {
        r.map(|_| ())
            .map_err(|e| self.err(format!("{}: {e}", self.key)))
    }

    /// The corner `field` (`min` or `max`, m), refused when absent.
    fn corner<const D: usize>(
        &self,
        field: &str,
        v: &Option<Vec<Num>>,
    ) -> Result<[f64; D], SceneFileError> {
        let key = &self.key;
        let v = v
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}.{field}: missing")))?;
        self.case.vector::<D>(&format!("{key}.{field}"), v)
    }

    /// An item given by its corners `min` and `max`: a box, a tank or a
    /// moving box.
    fn add_cornered<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
    ) -> Result<(), SceneFileError> {
        let g = self.spec;
        self.only("vertices", g.vertices.is_some())?;
        let lo = self.corner::<D>("min", &g.min)?;
        let hi = self.corner::<D>("max", &g.max)?;
        match g.kind.as_str() {
            "fluid_box" | "wall_box" => self.add_box(b, lo, hi),
            "tank" => self.add_tank(b, lo, hi),
            "moving_box" => self.add_moving_box(b, lo, hi),
            o => Err(self.err(format!(
                "{}.kind must be \"fluid_box\", \"wall_box\", \"tank\", \"moving_box\", \"fluid_polygon\", \"wall_polygon\" or \"moving_polygon\", got {o:?}",
                self.key
            ))),
        }
    }
}
