//! The rules of periodic axes, checked when the scene is built: a periodic
//! axis is at least 6 Δx long (3 support radii of the smallest sensible
//! support, 2 Δx; the solver re-checks with its kernel), and a wall near
//! its faces spans the whole period along it. A wall that ends within a
//! support radius of a periodic face (a tank's side wall, a floor across
//! a periodic vertical, a wall box or polygon that stops short of the
//! face) would act through the face on the fluid at the other side; one
//! that spans the period (a plate of a periodic channel) goes on across
//! the face, its lattice continued by its own image. The least distance
//! from the faces to a particle of a wall that does not span the period is
//! kept in [`Scene::periodic_wall_gap`](super::Scene::periodic_wall_gap)
//! for the solver's check against its support radius. Reads the builder's
//! items only.

use super::SceneBuilder;
use crate::error::SceneError;
use sph_eos::Eos;
use sph_rheology::Rheology;

/// Axis names for the errors.
const AXES: [char; 3] = ['x', 'y', 'z'];

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// Refuses a periodic axis shorter than 6 Δx and a wall closer than
    /// 2 Δx to its faces that does not span the period; returns the least
    /// such distance per axis (infinite where none, or not periodic).
    pub(super) fn check_periodic(&self) -> Result<[f64; D], SceneError> {
        let mut gaps = [f64::INFINITY; D];
        let min_support = 2.0 * self.spacing;
        for d in (0..D).filter(|&d| self.periodic[d]) {
            let axis = AXES[d.min(2)];
            let (lo, hi) = (self.domain_min[d], self.domain_max[d]);
            let len = hi - lo;
            if len < 3.0 * min_support {
                return Err(SceneError::PeriodicTooShort {
                    axis,
                    length: len,
                    min: 3.0 * min_support,
                });
            }
            let tol = 1e-6 * self.spacing;
            let gap_of = |range: std::ops::Range<usize>| {
                range
                    .map(|i| {
                        let x = self.particles.position[i][d];
                        (x - lo).min(hi - x)
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let boxes = self
                .solids
                .iter()
                .filter(|(b, _, _)| !(b.lo[d] <= lo + tol && b.hi[d] >= hi - tol))
                .map(|(_, range, name)| (gap_of(range.clone()), name.as_str()));
            // A polygon's lattice is not continued by its image: walls of
            // polygons keep off the faces whatever their extent.
            let polygons = self
                .polygons
                .iter()
                .filter(|(_, _, wall, _)| *wall)
                .map(|(_, range, _, name)| (gap_of(range.clone()), name.as_str()));
            let nearest = boxes.chain(polygons).min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((gap, item)) = nearest {
                if gap < min_support {
                    return Err(SceneError::WallAcrossPeriodic {
                        item: item.to_string(),
                        axis,
                        distance: gap,
                        min: min_support,
                    });
                }
                gaps[d] = gap;
            }
        }
        Ok(gaps)
    }
}
