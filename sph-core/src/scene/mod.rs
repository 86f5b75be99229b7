//! Scene builder: fluid blocks, walls, moving gates, materials and the
//! hydrostatic initial state, validated when the scene is built.
//!
//! One file per kind of item, each an `impl` block of [`SceneBuilder`]
//! over the shared rules of `placement` (lattices, overlap, clearance,
//! domain, size): `boxes` (fluid and wall boxes), `moving_box`, `tank`,
//! `polygons` (2-D polygons), and the rules of periodic axes (`periodic`).
//! This file holds the builder itself, the
//! scene-wide settings (gravity, periodicity, materials, motions, memory)
//! and [`build`](SceneBuilder::build), the hydrostatic initial state.

mod boxes;
mod moving_box;
mod periodic;
mod placement;
mod polygons;
mod tank;

use crate::error::SceneError;
use crate::material::{Material, PhaseId};
use crate::memory::{MemoryEstimate, MemoryLimit};
use crate::motion::Motion;
use crate::overburden::Columns;
use crate::particles::Particles;
use crate::polygon::Polygon;
use crate::wall_geometry::{ghost_offsets, SolidBox};
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::{Kernel, WendlandC2};
use sph_rheology::Rheology;
use std::sync::Arc;

/// A built scene: particles in their initial state plus everything the
/// solver needs to know about the set-up.
#[derive(Debug, Clone)]
pub struct Scene<const D: usize, E, R> {
    /// Particles (hydrostatic initial densities, at rest).
    pub particles: Particles<D>,
    /// Material table, indexed by phase.
    pub materials: Vec<Material<E, R>>,
    /// Prescribed motions, indexed by [`Particles::motion`].
    pub motions: Vec<Arc<dyn Motion<D>>>,
    /// Names of the motions (e.g. `"gate"`).
    pub motion_names: Vec<String>,
    /// Domain lower corner (m).
    pub domain_min: SVector<f64, D>,
    /// Domain upper corner (m).
    pub domain_max: SVector<f64, D>,
    /// Whether each axis is periodic, with period `domain_max − domain_min`
    /// along it.
    pub periodic: [bool; D],
    /// Per periodic axis, the least distance (m) from its periodic faces to
    /// a particle of a wall that does not span the whole period along it
    /// (infinite where there is none, and along axes that do not wrap): the
    /// solver refuses less than its kernel's support radius.
    pub periodic_wall_gap: [f64; D],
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
    periodic: [bool; D],
    gravity: SVector<f64, D>,
    materials: Vec<Material<E, R>>,
    motions: Vec<Arc<dyn Motion<D>>>,
    motion_names: Vec<String>,
    particles: Particles<D>,
    regions: Vec<Region<D>>,
    /// The wall boxes, the particles each made (creation indices) and
    /// their item names.
    solids: Vec<(SolidBox<D>, std::ops::Range<usize>, String)>,
    /// The polygons (2-D), the particles each made, whether they are walls
    /// and their item names.
    /// are walls.
    polygons: Vec<(Polygon, std::ops::Range<usize>, bool, String)>,
    memory_limit: MemoryLimit,

    // --- Room above open tanks ---
    /// The room kept above an open tank, over the height of the scene's
    /// particles ([`room_above`](Self::room_above)).
    room_above: f64,
    /// Whether a tank (open at the top) was added.
    open_top: bool,
    particle_mass: ParticleMass,
}

/// How the builder sets each particle's mass (kg; kg/m in 2-D).
///
/// The particles sit on a lattice of spacing Δx, each standing for the
/// volume Δx^D, while their hydrostatic initial density ρ_i is above ρ0
/// by `p_i/c0²` (about 1 % at the floor of a tank at c0 = 10 sqrt(gH)).
/// The SPH operators use the volumes `V_i = m_i/ρ_i`: with the rest mass
/// `ρ0 Δx^D` these no longer tile the lattice (`V_i = Δx^D ρ0/ρ_i`), the
/// kernel sum and the first moment `Σ_j V_j (x_j − x_i) ⊗ ∇W_ij` fall short
/// of their lattice values by `ρ0/ρ` and the pressure gradient reads low by
/// as much, so the fluid carries its weight on a pressure that is too high:
/// +2.0 % at the floor of a tank at c0 = 10 sqrt(gH), at every resolution
/// (docs/accuracy.md has the error budget).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParticleMass {
    /// `m_i = ρ_i Δx^D` with `ρ_i` the hydrostatic initial density: the
    /// volumes tile the lattice and the tank starts in the discrete
    /// equilibrium. The column's weight is that of the compressed fluid.
    #[default]
    Tiled,
    /// `m_i = ρ0 Δx^D` for every particle (as DualSPHysics sets it): the
    /// column weighs `ρ0 g H` per unit area, the volumes do not tile.
    Rest,
}

/// The room above an open tank's scene, over the height of its particles:
/// 50 %, as DualSPHysics gives its 2-D dam break.
pub const DEFAULT_ROOM_ABOVE: f64 = 0.5;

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
            periodic: [false; D],
            gravity,
            materials: Vec::new(),
            motions: Vec::new(),
            motion_names: Vec::new(),
            particles: Particles::default(),
            regions: Vec::new(),
            solids: Vec::new(),
            polygons: Vec::new(),
            memory_limit: MemoryLimit::default(),
            particle_mass: ParticleMass::default(),
            room_above: DEFAULT_ROOM_ABOVE,
            open_top: false,
        })
    }

    /// Sets the room kept above a scene with an open tank
    /// ([`add_tank`](Self::add_tank)), as a fraction `f` of the height of
    /// its particles (default [`DEFAULT_ROOM_ABOVE`], 0.5; 0: none): the
    /// domain's top is raised at [`build`](Self::build) to at least
    /// `z_top + f (z_top − z_bottom)`, with `z_top` and `z_bottom` the
    /// highest and lowest particle faces (centres ± Δx/2), so that
    /// splashes stay inside. A domain already that tall is unchanged.
    pub fn room_above(&mut self, fraction: f64) -> Result<&mut Self, SceneError> {
        if !(fraction.is_finite() && (0.0..=100.0).contains(&fraction)) {
            return Err(SceneError::InvalidParameter {
                name: "room_above",
                requirement: "in [0, 100] (a fraction of the scene's height)",
                value: fraction,
            });
        }
        self.room_above = fraction;
        Ok(self)
    }

    /// The domain's top with the room above an open tank
    /// ([`room_above`](Self::room_above)) for the particles so far (m).
    pub(super) fn top_with_room(&self) -> f64 {
        let z = D - 1;
        let top = self.domain_max[z];
        if !self.open_top || self.room_above == 0.0 || self.particles.is_empty() {
            return top;
        }
        let half = 0.5 * self.spacing;
        let (lo, hi) = self
            .particles
            .position
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x[z] - half), hi.max(x[z] + half))
            });
        top.max(hi + self.room_above * (hi - lo))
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

    /// Sets how particle masses follow the initial density (default
    /// [`ParticleMass::Tiled`]).
    pub fn particle_mass_rule(&mut self, rule: ParticleMass) -> &mut Self {
        self.particle_mass = rule;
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

    /// The gravity vector (m/s²) set so far.
    pub fn gravity_vector(&self) -> SVector<f64, D> {
        self.gravity
    }

    /// Makes x periodic with period `domain_max.x − domain_min.x` (or not):
    /// the x entry of [`periodic`](Self::periodic).
    pub fn periodic_x(&mut self, periodic: bool) -> &mut Self {
        self.periodic[0] = periodic;
        self
    }

    /// Makes each axis `d` with `periodic[d]` periodic, with period
    /// `domain_max[d] − domain_min[d]`, and the others not. A periodic axis
    /// must be at least 3 support radii long, and walls near its faces
    /// must span the whole period along it (see [`build`](Self::build)).
    pub fn periodic(&mut self, periodic: [bool; D]) -> &mut Self {
        self.periodic = periodic;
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

    /// Adds a prescribed motion (any [`Motion`]: a [`LinearMotion`](crate::LinearMotion),
    /// a wave maker, one's own) and returns its index; its parameters are
    /// checked here ([`Motion::check`]).
    pub fn add_motion<M: Motion<D> + 'static>(
        &mut self,
        name: &str,
        motion: M,
    ) -> Result<usize, SceneError> {
        self.add_shared_motion(name, Arc::new(motion))
    }

    /// [`add_motion`](Self::add_motion) for a motion already shared (a
    /// [`MotionSequence`](crate::MotionSequence)'s part, one read from a scene file).
    pub fn add_shared_motion(
        &mut self,
        name: &str,
        motion: Arc<dyn Motion<D>>,
    ) -> Result<usize, SceneError> {
        motion.check()?;
        self.motions.push(motion);
        self.motion_names.push(name.to_string());
        Ok(self.motions.len() - 1)
    }

    /// Validates everything and sets the hydrostatic initial state (after
    /// raising the domain's top for the room above an open tank,
    /// [`room_above`](Self::room_above)):
    /// the pressure of each fluid particle is the weight of the fluid above
    /// it in its column, `p = |g| Σ_above m_b/Δx^(D−1)` (half its own weight
    /// included), so a layered tank starts in equilibrium; its density is
    /// the EOS inverse of that pressure (with the overburden χ for bed
    /// phases). Boundary particles take the pressure extrapolated from the
    /// fluid around them, `p_w = Σ W (p_b + ρ_b |g| (z_b − z_w)) / Σ W`.
    /// With [`ParticleMass::Tiled`] (the default) every mass is then
    /// `m = ρ Δx^D`; a fluid particle's mass, pressure and density are
    /// solved together from the top of its column down (a fixed point that
    /// contracts by `|g| Δx/(2 c²)` per pass, converged to the last bit).
    pub fn build(mut self) -> Result<Scene<D, E, R>, SceneError> {
        self.domain_max[D - 1] = self.top_with_room();
        if !self.particles.kind.iter().any(|k| k.is_fluid()) {
            return Err(SceneError::NoFluid);
        }
        let periodic_wall_gap = self.check_periodic()?;
        let mut particles = self.particles;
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
        let tiled = self.particle_mass == ParticleMass::Tiled;
        let cell_volume = dx.powi(D as i32);
        let mut pressure = vec![0.0; n];
        let mut k = 0;
        while k < key.len() {
            let col = key[k].0;
            let mut above = 0.0;
            while k < key.len() && key[k].0 == col {
                let i = key[k].2;
                let eos = &self.materials[particles.phase[i] as usize].eos;
                let density = |p: f64| {
                    eos.density(p, chi[i])
                        .map_err(|source| SceneError::Hydrostatic {
                            position: vec_of(&particles.position[i]),
                            source,
                        })
                };
                let mut mass = particles.mass[i];
                let mut w = g * mass / col_area;
                let mut p = above + 0.5 * w;
                let mut rho = density(p)?;
                if tiled {
                    for _ in 0..16 {
                        let m = rho * cell_volume;
                        if m == mass {
                            break;
                        }
                        mass = m;
                        w = g * mass / col_area;
                        p = above + 0.5 * w;
                        rho = density(p)?;
                    }
                }
                particles.mass[i] = mass;
                particles.density[i] = rho;
                pressure[i] = p;
                above += w;
                k += 1;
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
        let mut grid = crate::grid::NeighbourGrid::with_periodic(
            self.domain_min,
            self.domain_max,
            support,
            self.periodic,
            D - 1,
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
            if tiled {
                particles.mass[i] = particles.density[i] * cell_volume;
            }
        }
        particles.density_prev.clone_from(&particles.density);
        // Wall-face geometry (see `wall_geometry`): the ghost of each
        // boundary particle; ties between opposite faces go to the side with
        // more fluid within the support of the builder's kernel.
        let boxes: Vec<SolidBox<D>> = self.solids.iter().map(|(b, _, _)| *b).collect();
        let walls: Vec<(SVector<f64, D>, usize)> = self
            .solids
            .iter()
            .enumerate()
            .flat_map(|(j, (_, range, _))| range.clone().map(move |i| (i, j)))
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
            self.periodic,
            fluid_near,
        );
        let mut wall_ghost = vec![SVector::zeros(); n];
        for (i, off) in self
            .solids
            .iter()
            .flat_map(|(_, range, _)| range.clone())
            .zip(offsets)
        {
            wall_ghost[i] = off;
        }
        // Polygon walls: the mirror image through the nearest boundary point.
        for (poly, range, wall, _) in &self.polygons {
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
            periodic: self.periodic,
            periodic_wall_gap,
            particle_spacing: dx,
            gravity: self.gravity,
        })
    }
}
