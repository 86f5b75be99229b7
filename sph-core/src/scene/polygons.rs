//! 2-D polygon items: fluid polygons and wall polygons (slopes, weirs,
//! steps) on their bounding box's lattice, through the shared rules of
//! `placement`; the geometry itself is `crate::polygon`.

use super::SceneBuilder;
use crate::error::SceneError;
use crate::material::PhaseId;
use crate::particles::{ParticleKind, NO_MOTION};
use crate::polygon::Polygon;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_rheology::Rheology;

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// The lattice points of a 2-D polygon item: its bounding box's lattice
    /// `lo + (i + ½)Δx` inside the polygon, at a distance `d` from its
    /// boundary with `Δx/2 ≤ d < max_depth` (less 1e-9 Δx), after the
    /// checks every item has (phase, size, domain, clearance).
    fn polygon_points(
        &mut self,
        item: &str,
        phase: PhaseId,
        vertices: &[[f64; 2]],
        max_depth: f64,
    ) -> Result<(Polygon, Vec<SVector<f64, D>>, u8), SceneError> {
        if D != 2 {
            return Err(SceneError::InvalidPolygon {
                item: item.into(),
                reason: format!("polygons are 2-D; this scene is {D}-D"),
            });
        }
        let poly = Polygon::new(vertices).map_err(|p| SceneError::InvalidPolygon {
            item: item.into(),
            reason: p.to_string(),
        })?;
        let ph = self.check_phase(item, phase)?;
        let (lo, hi) = poly.bounds();
        let dx = self.spacing;
        let n: [f64; 2] = std::array::from_fn(|d| ((hi[d] - lo[d]) / dx).ceil().max(1.0));
        let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
        self.check_size(item, n[0] * n[1], area)?;
        let tol = 1e-9 * dx;
        let mut pts = Vec::new();
        for j in 0..n[1] as usize {
            for i in 0..n[0] as usize {
                let q = [lo[0] + (i as f64 + 0.5) * dx, lo[1] + (j as f64 + 0.5) * dx];
                if !poly.contains(q) {
                    continue;
                }
                let depth = poly.nearest(q).1;
                if depth >= 0.5 * dx - tol && depth < max_depth - tol {
                    let mut p = SVector::<f64, D>::zeros();
                    p[0] = q[0];
                    p[1] = q[1];
                    if let Some(r) = self
                        .regions
                        .iter()
                        .find(|r| (0..D).all(|d| p[d] > r.lo[d] + tol && p[d] < r.hi[d] - tol))
                    {
                        return Err(SceneError::Overlap {
                            item: item.into(),
                            other: r.name.clone(),
                        });
                    }
                    self.check_inside(item, &p)?;
                    pts.push(p);
                }
            }
        }
        if pts.is_empty() {
            return Err(SceneError::InvalidPolygon {
                item: item.into(),
                reason: format!("no lattice point of spacing {dx} m lies inside it"),
            });
        }
        let all: Vec<usize> = (0..self.particles.len()).collect();
        self.check_clearance(item, &pts, &all)?;
        Ok((poly, pts, ph))
    }

    /// 2-D: fills the polygon `vertices` (m, either orientation, closed
    /// implicitly) with fluid of `phase`: the lattice of its bounding box,
    /// `lo + (i + ½)Δx`, at the points at least Δx/2 inside its edges. A
    /// particle closer than Δx/2 to an existing one is refused as an
    /// overlap. Returns the number of particles added.
    pub fn fill_polygon(
        &mut self,
        name: &str,
        phase: PhaseId,
        vertices: &[[f64; 2]],
    ) -> Result<usize, SceneError> {
        let (poly, pts, ph) = self.polygon_points(name, phase, vertices, f64::INFINITY)?;
        let rm = self.particle_mass(phase)?;
        self.push_polygon(name, poly, &pts, rm, ph, ParticleKind::Fluid, NO_MOTION);
        Ok(pts.len())
    }

    /// 2-D: a solid polygon (a slope, a weir, a step) as `layers` layers of
    /// fixed boundary particles inside its edges: the lattice points of its
    /// bounding box inside it at a distance `d` from its boundary with
    /// `Δx/2 ≤ d < layers·Δx`. Their mDBC ghost node is the mirror image
    /// through the nearest point of the polygon's boundary.
    pub fn add_wall_polygon(
        &mut self,
        name: &str,
        phase: PhaseId,
        vertices: &[[f64; 2]],
        layers: usize,
    ) -> Result<usize, SceneError> {
        Self::check_layers(layers)?;
        let depth = layers as f64 * self.spacing;
        let (poly, pts, ph) = self.polygon_points(name, phase, vertices, depth)?;
        let rm = self.particle_mass(phase)?;
        self.push_polygon(name, poly, &pts, rm, ph, ParticleKind::Wall, NO_MOTION);
        Ok(pts.len())
    }

    /// 2-D: a solid polygon of `layers` wall layers, as
    /// [`add_wall_polygon`](Self::add_wall_polygon), whose particles follow
    /// `motion` (an index from [`add_motion`](Self::add_motion)): a gate of
    /// any shape, a wedge, a paddle with a profile. Its mDBC ghost nodes
    /// are the mirror images through the polygon's boundary as built, and
    /// turn with the motion as every moving wall's do.
    pub fn add_moving_polygon(
        &mut self,
        name: &str,
        phase: PhaseId,
        vertices: &[[f64; 2]],
        layers: usize,
        motion: usize,
    ) -> Result<usize, SceneError> {
        self.check_motion(motion)?;
        Self::check_layers(layers)?;
        let depth = layers as f64 * self.spacing;
        let (poly, pts, ph) = self.polygon_points(name, phase, vertices, depth)?;
        let rm = self.particle_mass(phase)?;
        self.push_polygon(
            name,
            poly,
            &pts,
            rm,
            ph,
            ParticleKind::MovingWall,
            motion as u16,
        );
        Ok(pts.len())
    }

    #[allow(clippy::too_many_arguments)]
    fn push_polygon(
        &mut self,
        name: &str,
        poly: Polygon,
        pts: &[SVector<f64, D>],
        (rho0, mass): (f64, f64),
        ph: u8,
        kind: ParticleKind,
        motion: u16,
    ) {
        let first = self.particles.len();
        for p in pts {
            self.particles.push(*p, rho0, mass, ph, kind, motion);
        }
        self.polygons.push((
            poly,
            first..first + pts.len(),
            !kind.is_fluid(),
            name.to_string(),
        ));
    }
}
