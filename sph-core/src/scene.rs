//! Scene builder: fluid blocks, walls, moving gates, materials and the
//! hydrostatic initial state, validated when the scene is built.

use crate::error::SceneError;
use crate::material::{Material, PhaseId};
use crate::memory::{MemoryEstimate, MemoryLimit};
use crate::motion::LinearMotion;
use crate::overburden::Columns;
use crate::particles::{ParticleKind, Particles, NO_MOTION};
use crate::polygon::Polygon;
use crate::wall_geometry::{ghost_offsets, SolidBox};
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::{Kernel, WendlandC2};
use sph_rheology::Rheology;

/// A built scene: particles in their initial state plus everything the
/// solver needs to know about the set-up.
#[derive(Debug, Clone)]
pub struct Scene<const D: usize, E, R> {
    /// Particles (hydrostatic initial densities, at rest).
    pub particles: Particles<D>,
    /// Material table, indexed by phase.
    pub materials: Vec<Material<E, R>>,
    /// Prescribed motions, indexed by [`Particles::motion`].
    pub motions: Vec<LinearMotion<D>>,
    /// Names of the motions (e.g. `"gate"`).
    pub motion_names: Vec<String>,
    /// Domain lower corner (m).
    pub domain_min: SVector<f64, D>,
    /// Domain upper corner (m).
    pub domain_max: SVector<f64, D>,
    /// Whether x is periodic with period `domain_max.x − domain_min.x`.
    pub periodic_x: bool,
    /// Lattice spacing Δx (m).
    pub particle_spacing: f64,
    /// Gravity (m/s²); the vertical axis is the last one.
    pub gravity: SVector<f64, D>,
    /// Ghost-node offset `r_g − r_b` (m) of each particle, by creation
    /// index ([`Particles::id`]): the mirror image of a boundary particle
    /// through its wall face, for modified dynamic boundaries (zero for
    /// fluid particles; see `wall_geometry`).
    pub wall_ghost: Vec<SVector<f64, D>>,
}

#[derive(Debug, Clone)]
struct Region<const D: usize> {
    name: String,
    lo: SVector<f64, D>,
    hi: SVector<f64, D>,
}

/// Builds a [`Scene`] step by step; every call validates its input.
///
/// ```
/// use sph_core::{Material, SceneBuilder};
/// use sph_eos::Tait;
/// use sph_rheology::Newtonian;
/// let mut b = SceneBuilder::<2, Tait, Newtonian>::new(0.01, [-0.05, -0.05], [1.05, 1.0]).unwrap();
/// let water = b.add_material(Material::new("water", Tait::new(1000.0, 20.0).unwrap(), Newtonian::new(1e-3).unwrap())).unwrap();
/// b.fill_box("column", water, [0.0, 0.0], [0.3, 0.6]).unwrap();
/// b.add_tank("tank", water, [0.0, 0.0], [1.0, 0.9], 3).unwrap();
/// let scene = b.build().unwrap();
/// assert_eq!(scene.particles.len(), 30 * 60 + 2 * 3 * 90 + 3 * 106);
/// ```
#[derive(Debug, Clone)]
pub struct SceneBuilder<const D: usize, E, R> {
    spacing: f64,
    domain_min: SVector<f64, D>,
    domain_max: SVector<f64, D>,
    periodic_x: bool,
    gravity: SVector<f64, D>,
    materials: Vec<Material<E, R>>,
    motions: Vec<LinearMotion<D>>,
    motion_names: Vec<String>,
    particles: Particles<D>,
    regions: Vec<Region<D>>,
    /// The wall boxes and the particles each made (creation indices).
    solids: Vec<(SolidBox<D>, std::ops::Range<usize>)>,
    /// The polygons (2-D) and the particles each made, and whether they
    /// are walls.
    polygons: Vec<(Polygon, std::ops::Range<usize>, bool)>,
    memory_limit: MemoryLimit,
}

fn vec_of<const D: usize>(v: &SVector<f64, D>) -> Vec<f64> {
    v.iter().copied().collect()
}

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// New scene with lattice spacing `particle_spacing` (m) in the domain
    /// `[domain_min, domain_max]` (m). Gravity defaults to −9.81 m/s² along
    /// the last axis.
    pub fn new(
        particle_spacing: f64,
        domain_min: [f64; D],
        domain_max: [f64; D],
    ) -> Result<Self, SceneError> {
        if !(particle_spacing.is_finite() && particle_spacing > 0.0) {
            return Err(SceneError::InvalidParameter {
                name: "particle_spacing",
                requirement: "finite and > 0 m",
                value: particle_spacing,
            });
        }
        let lo = SVector::from(domain_min);
        let hi = SVector::from(domain_max);
        if (0..D).any(|d| !(lo[d].is_finite() && hi[d].is_finite() && lo[d] < hi[d])) {
            return Err(SceneError::EmptyBox {
                item: "domain".into(),
                lo: vec_of(&lo),
                hi: vec_of(&hi),
            });
        }
        let mut gravity = SVector::zeros();
        gravity[D - 1] = -9.81;
        Ok(Self {
            spacing: particle_spacing,
            domain_min: lo,
            domain_max: hi,
            periodic_x: false,
            gravity,
            materials: Vec::new(),
            motions: Vec::new(),
            motion_names: Vec::new(),
            particles: Particles::default(),
            regions: Vec::new(),
            solids: Vec::new(),
            polygons: Vec::new(),
            memory_limit: MemoryLimit::default(),
        })
    }

    /// Sets the memory the scene may use (default: [`MemoryLimit::default`],
    /// the memory available on the machine when each item is added unless
    /// the process default was changed). Every item added after this
    /// call is checked against it, before its particles are allocated,
    /// with the estimate of [`memory_estimate`](Self::memory_estimate).
    pub fn memory_limit(&mut self, limit: MemoryLimit) -> &mut Self {
        self.memory_limit = limit;
        self
    }

    /// What the scene built so far needs once a solver runs it: the
    /// particles at the solver's bytes per particle (with the modified
    /// dynamic boundary's arrays, the larger case), the neighbour grid of
    /// the domain for cells of 1.5 Δx (a kernel with h = 1.5 Δx; the solver
    /// re-checks with its own kernel) and the overburden columns Δx wide.
    pub fn memory_estimate(&self) -> MemoryEstimate {
        self.estimate(0.0, 0.0)
    }

    /// [`memory_estimate`](Self::memory_estimate) with `extra` more
    /// particles filling `extra_volume` (m^D).
    fn estimate(&self, extra: f64, extra_volume: f64) -> MemoryEstimate {
        let dx = self.spacing;
        let len = self.domain_max - self.domain_min;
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
    fn check_size(&self, item: &str, extra: f64, extra_volume: f64) -> Result<(), SceneError> {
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

    /// Sets gravity (m/s²). Hydrostatics and levels use the last axis as vertical.
    pub fn gravity(&mut self, gravity: [f64; D]) -> Result<&mut Self, SceneError> {
        if let Some(&g) = gravity.iter().find(|g| !g.is_finite()) {
            return Err(SceneError::InvalidParameter {
                name: "gravity",
                requirement: "finite (m/s^2)",
                value: g,
            });
        }
        self.gravity = SVector::from(gravity);
        Ok(self)
    }

    /// Makes x periodic with period `domain_max.x − domain_min.x`.
    pub fn periodic_x(&mut self, periodic: bool) -> &mut Self {
        self.periodic_x = periodic;
        self
    }

    /// Adds a material and returns its phase index.
    pub fn add_material(&mut self, material: Material<E, R>) -> Result<PhaseId, SceneError> {
        if self.materials.len() >= 255 {
            return Err(SceneError::TooManyMaterials { max: 255 });
        }
        if let Some(w) = material.overburden_unit_weight {
            if !(w.is_finite() && w >= 0.0) {
                return Err(SceneError::InvalidParameter {
                    name: "overburden_unit_weight",
                    requirement: "finite and >= 0 N/m^3",
                    value: w,
                });
            }
        }
        self.materials.push(material);
        Ok(self.materials.len() - 1)
    }

    /// Adds a prescribed motion and returns its index.
    pub fn add_motion(&mut self, name: &str, motion: LinearMotion<D>) -> Result<usize, SceneError> {
        let bad = [motion.start_time, motion.end_time.unwrap_or(0.0)]
            .into_iter()
            .chain(motion.velocity.iter().copied())
            .find(|v| !v.is_finite());
        if let Some(v) = bad {
            return Err(SceneError::InvalidParameter {
                name: "motion",
                requirement: "finite start time, end time and velocity",
                value: v,
            });
        }
        self.motions.push(motion);
        self.motion_names.push(name.to_string());
        Ok(self.motions.len() - 1)
    }

    fn check_phase(&self, item: &str, phase: PhaseId) -> Result<u8, SceneError> {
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
    fn axis_count(&self, lo: f64, hi: f64) -> usize {
        (((hi - lo) / self.spacing).round() as usize).max(1)
    }

    /// The centring offset `((hi − lo) − nΔx)/2` of `n` points in `[lo, hi]`
    /// (zero when it is below 1e-9 Δx).
    fn centring(&self, lo: f64, hi: f64, n: usize) -> f64 {
        let c = 0.5 * ((hi - lo) - n as f64 * self.spacing);
        if c.abs() < 1e-9 * self.spacing {
            0.0
        } else {
            c
        }
    }

    /// Lattice coordinates along a horizontal axis of a tank's floor (and
    /// of the side walls that span it), `[lo − t, hi + t]` with `t` the wall
    /// thickness: the `layers` wall layers on each side aligned with the
    /// faces `lo` and `hi`, as the side walls are, and the inner points
    /// centred in `[lo, hi]` as [`axis_coords`](Self::axis_coords) puts
    /// them (the far layers shifted by `2c` onto `hi`). When `hi − lo` is a
    /// multiple of Δx this is the plain lattice `lo − t + (k + ½)Δx`.
    fn tank_axis_coords(&self, lo: f64, hi: f64, layers: usize) -> Vec<f64> {
        let dx = self.spacing;
        let base = lo - layers as f64 * dx;
        let n = self.axis_count(lo, hi);
        let c = self.centring(lo, hi, n);
        let at = |k: usize, shift: f64| base + (k as f64 + 0.5) * dx + shift;
        (0..layers)
            .map(|k| at(k, 0.0))
            .chain((layers..layers + n).map(|k| at(k, c)))
            .chain((layers + n..2 * layers + n).map(|k| at(k, 2.0 * c)))
            .collect()
    }

    /// Adds the tank slab `[lo, hi]` as wall particles, its lattice along
    /// the horizontal axes before `spanned` laid as the tank's floor
    /// ([`tank_axis_coords`](Self::tank_axis_coords) of the tank's inner
    /// box `[inner_lo, inner_hi]`).
    #[allow(clippy::too_many_arguments)]
    fn add_tank_slab(
        &mut self,
        item: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        inner_lo: [f64; D],
        inner_hi: [f64; D],
        layers: usize,
        spanned: usize,
    ) -> Result<usize, SceneError> {
        let mut coords = self.check_box(item, lo, hi)?;
        for (d, c) in coords.iter_mut().enumerate().take(spanned) {
            *c = self.tank_axis_coords(inner_lo[d], inner_hi[d], layers);
        }
        self.add_lattice(item, phase, lo, hi, &coords, ParticleKind::Wall, NO_MOTION)
    }

    /// Checks the box `[lo, hi]` (non-empty, no overlap with an earlier
    /// item) and returns its lattice coordinates per axis.
    fn check_box(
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

    fn add_particles(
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
    fn add_lattice(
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
                .flat_map(|(_, r, _)| r.clone())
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
        if motion >= self.motions.len() {
            return Err(SceneError::InvalidParameter {
                name: "motion index",
                requirement: "an index returned by add_motion",
                value: motion as f64,
            });
        }
        self.add_particles(name, phase, lo, hi, ParticleKind::MovingWall, motion as u16)
    }

    /// An open-topped tank around the inner box `[lo, hi]`: a floor and
    /// side walls (and in 3-D front/back walls) of `layers` particle layers
    /// outside it.
    pub fn add_tank(
        &mut self,
        name: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        layers: usize,
    ) -> Result<usize, SceneError> {
        if layers == 0 {
            return Err(SceneError::InvalidParameter {
                name: "layers",
                requirement: ">= 1",
                value: 0.0,
            });
        }
        let t = layers as f64 * self.spacing;
        let z = D - 1;
        let mut count = 0;
        // Floor spans the full outer footprint.
        let mut flo = lo;
        let mut fhi = hi;
        for d in 0..z {
            flo[d] -= t;
            fhi[d] += t;
        }
        fhi[z] = lo[z];
        flo[z] = lo[z] - t;
        // The floor's wall layers under the side walls are aligned with
        // them (the inner lattice centred between the faces), so the edges
        // hold no seam where fluid could slip in when the tank's size is
        // not a multiple of Δx.
        let floor = format!("{name} floor");
        count += self.add_tank_slab(&floor, phase, flo, fhi, lo, hi, layers, z)?;
        // Only the inner faces (and the tops of the side walls) may hold
        // fluid: the outside of a tank is dry.
        let mut wet = [[false; 2]; D];
        wet[z][1] = true;
        self.last_solid_wet(wet);
        // Side walls: for each horizontal axis, two slabs; later axes span
        // the earlier axes' walls so corners are filled exactly once.
        for d in 0..z {
            for side in 0..2 {
                let mut wlo = lo;
                let mut whi = hi;
                for e in 0..d {
                    wlo[e] -= t;
                    whi[e] += t;
                }
                if side == 0 {
                    whi[d] = lo[d];
                    wlo[d] = lo[d] - t;
                } else {
                    wlo[d] = hi[d];
                    whi[d] = hi[d] + t;
                }
                let item = format!("{name} wall {d}{side}");
                count += self.add_tank_slab(&item, phase, wlo, whi, lo, hi, layers, d)?;
                let mut wet = [[false; 2]; D];
                wet[z][1] = true;
                wet[d][1 - side] = true;
                self.last_solid_wet(wet);
            }
        }
        Ok(count)
    }

    fn last_solid_wet(&mut self, wet: [[bool; 2]; D]) {
        if let Some((b, _)) = self.solids.last_mut() {
            b.wet = wet;
        }
    }

    /// Refuses a point of `item` outside the domain.
    fn check_inside(&self, item: &str, p: &SVector<f64, D>) -> Result<(), SceneError> {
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
    fn particle_mass(&self, phase: PhaseId) -> Result<(f64, f64), SceneError> {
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
    fn check_clearance(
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
        self.push_polygon(poly, &pts, rm, ph, false);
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
        if layers == 0 {
            return Err(SceneError::InvalidParameter {
                name: "layers",
                requirement: ">= 1",
                value: 0.0,
            });
        }
        let depth = layers as f64 * self.spacing;
        let (poly, pts, ph) = self.polygon_points(name, phase, vertices, depth)?;
        let rm = self.particle_mass(phase)?;
        self.push_polygon(poly, &pts, rm, ph, true);
        Ok(pts.len())
    }

    fn push_polygon(
        &mut self,
        poly: Polygon,
        pts: &[SVector<f64, D>],
        (rho0, mass): (f64, f64),
        ph: u8,
        wall: bool,
    ) {
        let first = self.particles.len();
        let kind = if wall {
            ParticleKind::Wall
        } else {
            ParticleKind::Fluid
        };
        for p in pts {
            self.particles.push(*p, rho0, mass, ph, kind, NO_MOTION);
        }
        self.polygons.push((poly, first..first + pts.len(), wall));
    }

    /// Validates everything and sets the hydrostatic initial state:
    /// the pressure of each fluid particle is the weight of the fluid above
    /// it in its column, `p = |g| Σ_above m_b/Δx^(D−1)` (half its own weight
    /// included), so a layered tank starts in equilibrium; its density is
    /// the EOS inverse of that pressure (with the overburden χ for bed
    /// phases). Boundary particles take the pressure extrapolated from the
    /// fluid around them, `p_w = Σ W (p_b + ρ_b |g| (z_b − z_w)) / Σ W`.
    pub fn build(self) -> Result<Scene<D, E, R>, SceneError> {
        let mut particles = self.particles;
        if !particles.kind.iter().any(|k| k.is_fluid()) {
            return Err(SceneError::NoFluid);
        }
        if self.periodic_x {
            // Checked against the smallest sensible support (2 Δx); the
            // solver re-checks with the kernel's support radius.
            let len = self.domain_max[0] - self.domain_min[0];
            if len < 6.0 * self.spacing {
                return Err(SceneError::PeriodicTooShort {
                    length: len,
                    min: 6.0 * self.spacing,
                });
            }
        }
        let n = particles.len();
        let z = D - 1;
        let g = self.gravity[z].abs();
        let dx = self.spacing;
        let col_area = dx.powi(D as i32 - 1);
        // Column pressure: sort fluid particles by column then height.
        let cols: Columns<D> = Columns::new(self.domain_min, self.domain_max, dx);
        let mut key: Vec<(usize, f64, usize)> = (0..n)
            .filter(|&i| particles.kind[i].is_fluid())
            .map(|i| {
                (
                    cols.column_index(&particles.position[i]),
                    particles.position[i][z],
                    i,
                )
            })
            .collect();
        key.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2)));
        let mut pressure = vec![0.0; n];
        let mut k = 0;
        while k < key.len() {
            let col = key[k].0;
            let mut above = 0.0;
            while k < key.len() && key[k].0 == col {
                let i = key[k].2;
                let w = g * particles.mass[i] / col_area;
                pressure[i] = above + 0.5 * w;
                above += w;
                k += 1;
            }
        }
        let unit_weight: Vec<Option<f64>> = self
            .materials
            .iter()
            .map(|m| m.overburden_unit_weight)
            .collect();
        let mut chi = vec![0.0; n];
        let mut cols2: Columns<D> = Columns::new(self.domain_min, self.domain_max, 2.0 * dx);
        cols2.compute(
            &particles.position,
            &particles.phase,
            &particles.kind,
            &unit_weight,
            dx,
            &mut chi,
        );
        for i in 0..n {
            if particles.kind[i].is_fluid() {
                let eos = &self.materials[particles.phase[i] as usize].eos;
                particles.density[i] =
                    eos.density(pressure[i], chi[i])
                        .map_err(|source| SceneError::Hydrostatic {
                            position: vec_of(&particles.position[i]),
                            source,
                        })?;
            }
        }
        // Boundary particles: extrapolate from nearby fluid (brute force over
        // a cell grid would be nicer; this runs once per scene).
        let kernel = WendlandC2::<D>::new(1.5 * dx).map_err(|_| SceneError::InvalidParameter {
            name: "particle_spacing",
            requirement: "finite and > 0 m",
            value: dx,
        })?;
        let support = kernel.support_radius();
        let mut grid = crate::grid::NeighbourGrid::new(
            self.domain_min,
            self.domain_max,
            support,
            self.periodic_x,
        );
        grid.build(&particles.position)
            .map_err(|e| SceneError::OutsideDomain {
                item: "particle".into(),
                position: vec_of(&particles.position[e.particle]),
                domain_min: vec_of(&self.domain_min),
                domain_max: vec_of(&self.domain_max),
            })?;
        for i in 0..n {
            if particles.kind[i].is_fluid() {
                continue;
            }
            let (mut num, mut den) = (0.0, 0.0);
            grid.for_each_neighbour(&particles.position, i, |b, r, _| {
                if particles.kind[b].is_fluid() {
                    let w = kernel.w(r.norm());
                    // r = r_w − r_b, so z_b − z_w = −r[z].
                    num += w * (pressure[b] + particles.density[b] * g * (-r[z]));
                    den += w;
                }
            });
            let p = if den > 0.0 { (num / den).max(0.0) } else { 0.0 };
            let eos = &self.materials[particles.phase[i] as usize].eos;
            particles.density[i] =
                eos.density(p, 0.0)
                    .map_err(|source| SceneError::Hydrostatic {
                        position: vec_of(&particles.position[i]),
                        source,
                    })?;
        }
        particles.density_prev.clone_from(&particles.density);
        // Wall-face geometry (see `wall_geometry`): the ghost of each
        // boundary particle; ties between opposite faces go to the side with
        // more fluid within the support of the builder's kernel.
        let boxes: Vec<SolidBox<D>> = self.solids.iter().map(|(b, _)| *b).collect();
        let walls: Vec<(SVector<f64, D>, usize)> = self
            .solids
            .iter()
            .enumerate()
            .flat_map(|(j, (_, range))| range.clone().map(move |i| (i, j)))
            .map(|(i, j)| (particles.position[i], j))
            .collect();
        let fluid_near = |point: &SVector<f64, D>| {
            let mut count = 0;
            grid.for_each_near(&particles.position, point, &mut |b, _, _| {
                count += particles.kind[b].is_fluid() as usize;
            });
            count
        };
        let offsets = ghost_offsets(
            &walls,
            &boxes,
            (self.domain_min, self.domain_max),
            dx,
            self.periodic_x,
            fluid_near,
        );
        let mut wall_ghost = vec![SVector::zeros(); n];
        for (i, off) in self
            .solids
            .iter()
            .flat_map(|(_, range)| range.clone())
            .zip(offsets)
        {
            wall_ghost[i] = off;
        }
        // Polygon walls: the mirror image through the nearest boundary point.
        for (poly, range, wall) in &self.polygons {
            if *wall {
                for i in range.clone() {
                    let p = particles.position[i];
                    let (q, _) = poly.nearest([p[0], p[1]]);
                    wall_ghost[i][0] = 2.0 * (q[0] - p[0]);
                    wall_ghost[i][1] = 2.0 * (q[1] - p[1]);
                }
            }
        }
        Ok(Scene {
            wall_ghost,
            particles,
            materials: self.materials,
            motions: self.motions,
            motion_names: self.motion_names,
            domain_min: self.domain_min,
            domain_max: self.domain_max,
            periodic_x: self.periodic_x,
            particle_spacing: dx,
            gravity: self.gravity,
        })
    }
}
