//! The rules every item of a [`SceneBuilder`] follows, in one place: its
//! phase, its memory (the estimate checked before particles are
//! allocated), its lattice (centred in its box), the domain, the overlap
//! with earlier items' regions and the Δx/2 clearance to particles of
//! unaligned lattices. Items reach the builder's particles only through
//! [`add_lattice`](SceneBuilder::add_lattice) or, for polygons, their own
//! push after these checks. Uses only the parent module's builder.

use super::{vec_of, Region, SceneBuilder};
use crate::error::SceneError;
use crate::material::PhaseId;
use crate::memory::MemoryEstimate;
use crate::particles::ParticleKind;
use crate::wall_geometry::SolidBox;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_rheology::Rheology;

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// [`memory_estimate`](Self::memory_estimate) with `extra` more
    /// particles filling `extra_volume` (m^D).
    pub(super) fn estimate(&self, extra: f64, extra_volume: f64) -> MemoryEstimate {
        let dx = self.spacing;
        let mut len = self.domain_max - self.domain_min;
        // The room above an open tank is part of the domain.
        len[D - 1] = self.top_with_room() - self.domain_min[D - 1];
        let cells_along = |d: usize, width: f64| (len[d] / width).floor().max(1.0);
        let grid: f64 = (0..D).map(|d| cells_along(d, 1.5 * dx)).product();
        let columns: f64 = (0..D - 1).map(|d| cells_along(d, dx)).product();
        let dx_d = dx.powi(D as i32);
        let n = self.particles.len() as f64;
        let grid_volume: f64 = (0..D).map(|d| len[d] / 1.5).product();
        MemoryEstimate::new(
            (
                n + extra,
                crate::footprint::solver_bytes_per_particle::<D>(true, R::NEEDS_STRAIN_RATE, false)
                    as f64,
            ),
            (grid + columns, 4.0 * grid + 8.0 * columns),
            (n * dx_d + extra_volume, 4.0 * grid_volume),
            dx,
            D,
        )
    }

    /// Refuses `extra` more particles filling `extra_volume` (m^D) for
    /// `item` when the scene would then pass a limit.
    pub(super) fn check_size(
        &self,
        item: &str,
        extra: f64,
        extra_volume: f64,
    ) -> Result<(), SceneError> {
        let estimate = self.estimate(extra, extra_volume);
        let limit = self.memory_limit.resolve();
        match estimate.exceeds(limit) {
            None => Ok(()),
            Some(passed) => Err(SceneError::TooLarge {
                item: item.into(),
                estimate: Box::new(estimate),
                limit: passed,
                fitting_spacing: estimate.fitting_spacing(limit),
            }),
        }
    }

    pub(super) fn check_phase(&self, item: &str, phase: PhaseId) -> Result<u8, SceneError> {
        if phase < self.materials.len() {
            Ok(phase as u8)
        } else {
            Err(SceneError::UnknownPhase {
                item: item.into(),
                phase,
                materials: self.materials.len(),
            })
        }
    }

    /// Lattice coordinates of a box `[lo, hi]` along one axis:
    /// `n = round((hi − lo)/Δx)` (at least 1) points Δx apart, centred in
    /// the box, `lo + c + (i + ½)Δx` with `c = ((hi − lo) − nΔx)/2` (zero
    /// when the length is a multiple of Δx to 1e-9 Δx). A box whose length
    /// is not a multiple overhangs or falls short by at most Δx/4 at each
    /// face, instead of up to Δx/2 at its upper face.
    fn axis_coords(&self, lo: f64, hi: f64) -> Vec<f64> {
        let n = self.axis_count(lo, hi);
        let c = self.centring(lo, hi, n);
        (0..n)
            .map(|i| lo + c + (i as f64 + 0.5) * self.spacing)
            .collect()
    }

    /// Lattice points along `[lo, hi]`: `round((hi − lo)/Δx)`, at least 1.
    pub(super) fn axis_count(&self, lo: f64, hi: f64) -> usize {
        (((hi - lo) / self.spacing).round() as usize).max(1)
    }

    /// The centring offset `((hi − lo) − nΔx)/2` of `n` points in `[lo, hi]`
    /// (zero when it is below 1e-9 Δx).
    pub(super) fn centring(&self, lo: f64, hi: f64, n: usize) -> f64 {
        let c = 0.5 * ((hi - lo) - n as f64 * self.spacing);
        if c.abs() < 1e-9 * self.spacing {
            0.0
        } else {
            c
        }
    }

    /// Checks the box `[lo, hi]` (non-empty, no overlap with an earlier
    /// item) and returns its lattice coordinates per axis.
    pub(super) fn check_box(
        &self,
        item: &str,
        lo: [f64; D],
        hi: [f64; D],
    ) -> Result<[Vec<f64>; D], SceneError> {
        let lo = SVector::from(lo);
        let hi = SVector::from(hi);
        if (0..D).any(|d| !(lo[d].is_finite() && hi[d].is_finite() && lo[d] < hi[d])) {
            return Err(SceneError::EmptyBox {
                item: item.into(),
                lo: vec_of(&lo),
                hi: vec_of(&hi),
            });
        }
        for r in &self.regions {
            let overlap =
                (0..D).all(|d| lo[d].max(r.lo[d]) < hi[d].min(r.hi[d]) - 1e-9 * self.spacing);
            if overlap {
                return Err(SceneError::Overlap {
                    item: item.into(),
                    other: r.name.clone(),
                });
            }
        }
        // Count before allocating: a spacing far too small for the box is
        // refused here, with the estimate, instead of failing to allocate.
        let total: f64 = (0..D)
            .map(|d| ((hi[d] - lo[d]) / self.spacing).round().max(1.0))
            .product();
        let volume: f64 = (0..D).map(|d| hi[d] - lo[d]).product();
        self.check_size(item, total, volume)?;
        Ok(std::array::from_fn(|d| self.axis_coords(lo[d], hi[d])))
    }

    /// The points of the lattice with coordinates `coords` per axis (the
    /// first axis fastest), each inside the domain.
    fn lattice(
        &self,
        item: &str,
        coords: &[Vec<f64>; D],
    ) -> Result<Vec<SVector<f64, D>>, SceneError> {
        let n: [usize; D] = std::array::from_fn(|d| coords[d].len());
        let total = n
            .iter()
            .try_fold(1usize, |t, &k| t.checked_mul(k))
            .unwrap_or(usize::MAX);
        let t = total as f64;
        self.check_size(item, t, t * self.spacing.powi(D as i32))?;
        let mut out = Vec::with_capacity(total);
        for k in 0..total {
            let mut rem = k;
            let mut p = SVector::<f64, D>::zeros();
            for d in 0..D {
                let i = rem % n[d];
                rem /= n[d];
                p[d] = coords[d][i];
            }
            self.check_inside(item, &p)?;
            out.push(p);
        }
        Ok(out)
    }

    pub(super) fn add_particles(
        &mut self,
        item: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        kind: ParticleKind,
        motion: u16,
    ) -> Result<usize, SceneError> {
        let coords = self.check_box(item, lo, hi)?;
        self.add_lattice(item, phase, lo, hi, &coords, kind, motion)
    }

    /// Adds the particles of the lattice `coords` as the item `[lo, hi]`
    /// (already checked by [`check_box`](Self::check_box)).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_lattice(
        &mut self,
        item: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        coords: &[Vec<f64>; D],
        kind: ParticleKind,
        motion: u16,
    ) -> Result<usize, SceneError> {
        let ph = self.check_phase(item, phase)?;
        let pts = self.lattice(item, coords)?;
        if !self.polygons.is_empty() {
            let polygon_particles: Vec<usize> = self
                .polygons
                .iter()
                .flat_map(|(_, r, _, _)| r.clone())
                .collect();
            self.check_clearance(item, &pts, &polygon_particles)?;
        }
        let (rho0, mass) = self.particle_mass(phase)?;
        if !kind.is_fluid() {
            let first = self.particles.len();
            self.solids.push((
                SolidBox::new(
                    SVector::from(lo),
                    SVector::from(hi),
                    (kind == ParticleKind::MovingWall).then_some(motion),
                ),
                first..first + pts.len(),
                item.to_string(),
            ));
        }
        for p in &pts {
            self.particles.push(*p, rho0, mass, ph, kind, motion);
        }
        self.regions.push(Region {
            name: item.into(),
            lo: SVector::from(lo),
            hi: SVector::from(hi),
        });
        Ok(pts.len())
    }

    /// Refuses zero wall layers (of a tank or a wall polygon).
    pub(super) fn check_layers(layers: usize) -> Result<(), SceneError> {
        if layers == 0 {
            return Err(SceneError::InvalidParameter {
                name: "layers",
                requirement: ">= 1",
                value: 0.0,
            });
        }
        Ok(())
    }

    /// Refuses a point of `item` outside the domain.
    pub(super) fn check_inside(&self, item: &str, p: &SVector<f64, D>) -> Result<(), SceneError> {
        if (0..D).all(|d| p[d] >= self.domain_min[d] && p[d] <= self.domain_max[d]) {
            return Ok(());
        }
        Err(SceneError::OutsideDomain {
            item: item.into(),
            position: vec_of(p),
            domain_min: vec_of(&self.domain_min),
            domain_max: vec_of(&self.domain_max),
        })
    }

    /// Rest density and particle mass `ρ0 Δx^D` of `phase` (checked by the
    /// caller), refused when the mass is not finite and positive.
    pub(super) fn particle_mass(&self, phase: PhaseId) -> Result<(f64, f64), SceneError> {
        let rho0 = self.materials[phase].rest_density();
        let mass = rho0 * self.spacing.powi(D as i32);
        if !(mass.is_finite() && mass > 0.0) {
            return Err(SceneError::InvalidParameter {
                name: "particle_spacing",
                requirement: "such that the particle mass rho0 dx^D is finite and > 0",
                value: self.spacing,
            });
        }
        Ok((rho0, mass))
    }

    /// Refuses `points` of `item` when one lies closer than Δx/2 to one of
    /// the existing particles `against` (their lattices are not aligned,
    /// so regions alone cannot tell).
    pub(super) fn check_clearance(
        &self,
        item: &str,
        points: &[SVector<f64, D>],
        against: &[usize],
    ) -> Result<(), SceneError> {
        let dx = self.spacing;
        let min2 = (0.5 * dx * (1.0 - 1e-9)).powi(2);
        let key = |p: &SVector<f64, D>| -> Vec<i64> {
            (0..D)
                .map(|d| ((p[d] - self.domain_min[d]) / dx).floor() as i64)
                .collect()
        };
        let mut cells: std::collections::HashMap<Vec<i64>, Vec<usize>> = Default::default();
        for &i in against {
            cells
                .entry(key(&self.particles.position[i]))
                .or_default()
                .push(i);
        }
        for p in points {
            let k = key(p);
            let mut offsets = vec![Vec::<i64>::new()];
            for _ in 0..D {
                offsets = offsets
                    .into_iter()
                    .flat_map(|o| (-1..=1).map(move |x| [o.clone(), vec![x]].concat()))
                    .collect();
            }
            for o in offsets {
                let c: Vec<i64> = k.iter().zip(&o).map(|(a, b)| a + b).collect();
                for &i in cells.get(&c).map_or(&[][..], |v| v.as_slice()) {
                    let q = self.particles.position[i];
                    if (p - q).norm_squared() < min2 {
                        return Err(SceneError::Overlap {
                            item: item.into(),
                            other: format!("the particle at {:?} (closer than dx/2)", vec_of(&q)),
                        });
                    }
                }
            }
        }
        Ok(())
    }
}
