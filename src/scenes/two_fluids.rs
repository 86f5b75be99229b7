//! Two fluids behind a thin middle wall, shared/paper.md §3.2.

use super::{snapshots_at, SceneRheology};
use crate::core::{Material, Scene, SceneBuilder, Solver};
use crate::eos::{Eos, Tait};
use crate::kernels::Kernel;
use crate::output::ColourBy;
use crate::rheology::Rheology;

/// Which fluids a [`TwoFluidsWall`] scene holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contents {
    /// Water left and mud right: the shared case.
    Both,
    /// Only the water column (mud compartment empty).
    WaterOnly,
    /// Only the mud column (water compartment empty).
    MudOnly,
}

impl Contents {
    /// Whether the scene holds fluid of `phase` ([`TwoFluidsWall::WATER`] or [`TwoFluidsWall::MUD`]).
    pub fn has(self, phase: usize) -> bool {
        match self {
            Contents::Both => phase <= TwoFluidsWall::MUD,
            Contents::WaterOnly => phase == TwoFluidsWall::WATER,
            Contents::MudOnly => phase == TwoFluidsWall::MUD,
        }
    }

    /// Short name for folders and tables (`both`, `water_only`, `mud_only`).
    pub fn label(self) -> &'static str {
        match self {
            Contents::Both => "both",
            Contents::WaterOnly => "water_only",
            Contents::MudOnly => "mud_only",
        }
    }
}

/// Two dam breaks side by side, water left and Bingham mud right, each in
/// its own compartment of one tank behind a thin middle wall
/// (shared/paper.md §3.2).
///
/// Layout (x to the right, z up; every wall face on the lattice):
///
/// ```text
///  |<-- compartment_length -->|<- T ->|<-- compartment_length -->|
///  |######                    |   ‖   |                    ######|
///  |water#                    |   ‖   |                    #mud##|
///  |######                    |   ‖   |                    ######|
/// =x=0=========================Lc=====Lc+T=====================tank_length=
/// ```
///
/// Water (phase 0) on the left, the Bingham mixture of §3.1 (phase 1) on
/// the right, each as a column against the outer wall of its compartment,
/// released at t = 0 and collapsing towards the middle wall, which it
/// reaches and runs up. The middle wall, T = `middle_wall_layers`·Δx thick,
/// is made of boundary particles; its left half, the left outer wall and
/// the floor under the left compartment use the water EOS, the rest the mud
/// EOS, so each fluid only ever meets wall particles of its own rest density.
///
/// Why columns against the outer walls (rather than against the middle
/// wall, collapsing outwards): both fluids then hit the middle wall from
/// both sides at about the same time (water at 0.14 s, mud at 0.16 s at
/// the default Δx) and press on it for the rest of the run, so the wall is
/// tested under impact, where DBC wall densities rise most, and not only
/// under a nearly hydrostatic load.
///
/// Isolation has two levels (support radius s = 2h = 3Δx with h = 1.5Δx):
/// 1. no fluid–fluid pair across the wall: the gap between the nearest
///    water and mud lattice sites, T + Δx, must exceed s (checked by
///    [`TwoFluidsWall::build`]; T ≥ 3Δx);
/// 2. no wall particle with fluid neighbours on both sides, because a DBC
///    wall particle's density (hence pressure) and its Adami no-slip velocity
///    are sums over all its fluid neighbours, so such a particle would
///    carry one fluid's impact to the other. As long as no fluid particle
///    crosses a wall face this needs T ≥ 2s = 6Δx ([`TwoFluidsWall::isolates`]),
///    the default. (With the DBC stand-off of about 0.8Δx, 4 layers were
///    enough in practice; 3 layers let a few wall particles see both fluids
///    and the runs then differ, by ~1e-6 m in the fronts.)
///
/// Each fluid can be built alone in the same geometry ([`Contents`]): the
/// material table and every wall particle are the same, only the other
/// fluid's particles are left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoFluidsWall {
    /// Particle spacing Δx (m).
    pub dx: f64,
    /// Width L of each column (m).
    pub column_width: f64,
    /// Height H of each column (m).
    pub column_height: f64,
    /// Inner length of each compartment, outer wall face to middle wall face (m).
    pub compartment_length: f64,
    /// Height of the outer and middle walls above the floor (m).
    pub wall_height: f64,
    /// Particle layers of the middle wall (its thickness T in Δx).
    pub middle_wall_layers: usize,
    /// Reference sound speed of both phases (m/s).
    pub sound_speed: f64,
    /// Mud density (kg/m³).
    pub mud_density: f64,
    /// Mud yield stress τ_y (Pa).
    pub mud_yield_stress: f64,
    /// Mud plastic viscosity μ (Pa·s).
    pub mud_viscosity: f64,
    /// Bingham regularisation α of the mud.
    pub mud_alpha: f64,
    /// Which fluids are in the tank.
    pub contents: Contents,
}

/// Gauges of one fluid of a [`TwoFluidsWall`] scene at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidGauges {
    /// Runout (m): distance from the fluid's outer (back) wall face to its
    /// leading edge, i.e. the particle farthest towards the middle wall
    /// (with at least `gauge_min_neighbours` neighbours) plus Δx/2. Starts
    /// at the column width L; water and mud are measured the same way.
    /// NaN when no particle qualifies (before the first force evaluation).
    pub front: f64,
    /// Highest point (m): largest z of such a particle plus Δx/2.
    pub max_height: f64,
}

/// How close the two fluids come to each other and to the walls at one
/// instant (see [`TwoFluidsWall::separation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// Smallest distance between a water and a mud particle (m); infinite
    /// when the scene holds one fluid only.
    pub min_fluid_distance: f64,
    /// Boundary particles with fluid of both phases within the support radius.
    pub walls_seeing_both: usize,
    /// Largest distance by which a fluid particle centre lies beyond a face
    /// of its own compartment (outer walls, floor, middle wall) (m);
    /// negative while every particle is inside (−Δx/2 on the initial lattice).
    pub penetration: f64,
}

/// Gauges of both fluids sampled during a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GaugeTrace {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Gauges at each sample, indexed by phase.
    pub gauges: Vec<[FluidGauges; 2]>,
}

/// Largest difference of one gauge between two runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// Largest |a(t) − b(t)| over the samples of `a` (m).
    pub max_abs: f64,
    /// Time of the largest difference (s).
    pub at_time: f64,
    /// Largest |b(t) − b(t0)| over the samples: how far the gauge of the
    /// reference run `b` moved from its first finite value (m).
    pub reference_excursion: f64,
    /// Samples compared.
    pub samples: usize,
}

impl Difference {
    /// `max_abs` relative to the reference run's excursion.
    pub fn relative(&self) -> f64 {
        self.max_abs / self.reference_excursion
    }
}

impl GaugeTrace {
    /// Appends the gauges of `solver` at its current time.
    pub fn record<K: Kernel<2>, E: Eos, R: Rheology>(
        &mut self,
        case: &TwoFluidsWall,
        solver: &Solver<K, E, R, 2>,
    ) {
        self.time.push(solver.time());
        self.gauges.push(case.gauges(solver));
    }

    fn value_at(&self, t: f64, phase: usize, f: &impl Fn(&FluidGauges) -> f64) -> f64 {
        let k = self.time.partition_point(|&s| s < t);
        if k < self.time.len() && self.time[k] == t {
            return f(&self.gauges[k][phase]);
        }
        if k == 0 || k == self.time.len() {
            return f64::NAN;
        }
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        let (v0, v1) = (f(&self.gauges[k - 1][phase]), f(&self.gauges[k][phase]));
        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    }

    /// Largest difference of gauge `f` of `phase` between this run and the
    /// `reference` run, over this run's samples (the reference linearly
    /// interpolated in time where the sample times differ; samples where
    /// either value is NaN are skipped).
    pub fn max_difference(
        &self,
        reference: &GaugeTrace,
        phase: usize,
        f: impl Fn(&FluidGauges) -> f64,
    ) -> Difference {
        let mut d = Difference {
            max_abs: 0.0,
            at_time: f64::NAN,
            reference_excursion: 0.0,
            samples: 0,
        };
        for (&t, g) in self.time.iter().zip(&self.gauges) {
            let a = f(&g[phase]);
            let b = reference.value_at(t, phase, &f);
            if a.is_finite() && b.is_finite() {
                d.samples += 1;
                if (a - b).abs() > d.max_abs || d.at_time.is_nan() {
                    d.max_abs = (a - b).abs();
                    d.at_time = t;
                }
            }
        }
        let mut first = None;
        for g in &reference.gauges {
            let v = f(&g[phase]);
            if v.is_finite() {
                let v0 = *first.get_or_insert(v);
                d.reference_excursion = d.reference_excursion.max((v - v0).abs());
            }
        }
        d
    }
}

/// Fluid positions of one phase sorted by x, for range queries.
struct SortedX(Vec<[f64; 2]>);

impl SortedX {
    fn new(pos: impl Iterator<Item = [f64; 2]>) -> Self {
        let mut v: Vec<[f64; 2]> = pos.collect();
        v.sort_by(|a, b| a[0].total_cmp(&b[0]));
        Self(v)
    }

    /// Smallest distance from `p` to a point, searching only within `limit`.
    fn nearest(&self, p: [f64; 2], limit: f64) -> f64 {
        let mut best = limit;
        let start = self.0.partition_point(|q| q[0] < p[0] - best);
        for q in &self.0[start..] {
            if q[0] > p[0] + best {
                break;
            }
            let d = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            best = best.min(d);
        }
        best
    }
}

impl TwoFluidsWall {
    /// Phase index of the water.
    pub const WATER: usize = 0;
    /// Phase index of the mud.
    pub const MUD: usize = 1;
    /// Layers of the outer walls and the floor.
    pub const LAYERS: usize = 3;

    /// The study's set-up: two 0.1 m × 0.1 m columns (the §3.1 column) in
    /// 0.25 m compartments, walls 0.3 m high, a 6-layer middle wall,
    /// Δx = 2.5 mm (5 276 particles), c0 = 15 m/s (about 10 sqrt(2 g H)),
    /// mud ρ = 1452 kg/m³, τ_y = 25 Pa, μ = 0.07 Pa·s, α = 1000.
    pub fn study() -> Self {
        Self {
            dx: 0.0025,
            column_width: 0.1,
            column_height: 0.1,
            compartment_length: 0.25,
            wall_height: 0.3,
            middle_wall_layers: 6,
            sound_speed: 15.0,
            mud_density: 1452.0,
            mud_yield_stress: 25.0,
            mud_viscosity: 0.07,
            mud_alpha: 1000.0,
            contents: Contents::Both,
        }
    }

    /// The same scene with other contents.
    pub fn with_contents(mut self, contents: Contents) -> Self {
        self.contents = contents;
        self
    }

    /// Middle wall thickness T (m).
    pub fn middle_wall_thickness(&self) -> f64 {
        self.middle_wall_layers as f64 * self.dx
    }

    /// x of the middle wall's left (water) and right (mud) faces (m).
    pub fn middle_wall(&self) -> (f64, f64) {
        let lc = self.compartment_length;
        (lc, lc + self.middle_wall_thickness())
    }

    /// Inner tank length, left outer wall face (x = 0) to right outer wall face (m).
    pub fn tank_length(&self) -> f64 {
        2.0 * self.compartment_length + self.middle_wall_thickness()
    }

    /// Distance between the nearest water and mud lattice sites across the
    /// middle wall, T + Δx (m).
    pub fn fluid_gap(&self) -> f64 {
        self.middle_wall_thickness() + self.dx
    }

    /// Whether no fluid particle on one side can have a neighbour on the
    /// other on the initial lattice: `T + Δx > support_radius`.
    pub fn separates(&self, support_radius: f64) -> bool {
        self.fluid_gap() > support_radius
    }

    /// Whether no middle-wall particle can have fluid neighbours on both
    /// sides while every fluid particle stays on its side of the wall
    /// faces and below the wall top: for each layer k (centre at
    /// (k + ½)Δx from the left face), the distance to one of the faces is
    /// at least `support_radius`. [`separation`](Self::separation) counts
    /// such particles during a run.
    pub fn isolates(&self, support_radius: f64) -> bool {
        let n = self.middle_wall_layers;
        (0..n).all(|k| {
            let left = (k as f64 + 0.5) * self.dx;
            let right = (n as f64 - k as f64 - 0.5) * self.dx;
            left.max(right) >= support_radius * (1.0 - 1e-12)
        })
    }

    /// The middle wall against the support radius `s` (m), as a line: its
    /// layers and thickness T, the fluid gap T + Δx against the support,
    /// and whether a wall particle can see both fluids.
    pub fn wall_line(&self, s: f64) -> String {
        format!(
            "  middle wall {} layers = {:.4} m: fluid gap T + dx = {:.4} m {} support; wall particles {} (T >= 2 support = {:.4} m needed)",
            self.middle_wall_layers, self.middle_wall_thickness(), self.fluid_gap(),
            if self.separates(s) { ">" } else { "<=" },
            if self.isolates(s) { "cannot see both fluids" } else { "CAN see both fluids" },
            2.0 * s
        )
    }

    /// The snapshot window (m): the tank and its walls with 2 cm margins.
    pub fn snapshot_box(&self) -> ((f64, f64), (f64, f64)) {
        let l = self.tank_length();
        ((-0.02, l + 0.02), (-0.02, self.wall_height + 0.02))
    }

    /// The study's snapshot instants (s).
    pub const INSTANTS: [f64; 6] = [0.0, 0.1, 0.3, 0.6, 0.75, 1.2];

    /// Snapshots at the study's instants up to `t_end` (s), coloured by
    /// horizontal velocity and by phase.
    pub fn snapshots(t_end: f64) -> Vec<(f64, ColourBy)> {
        snapshots_at(
            &Self::INSTANTS,
            t_end + 1e-9,
            [ColourBy::HorizontalVelocity, ColourBy::Phase],
        )
    }

    /// One fixed time step (s) safe for both fluids, so that the shared and
    /// the solo runs can take the same steps: 0.8 × the smaller of the mud's
    /// viscous limit 0.125 h² ρ/μ_max (μ_max = (1 + α)μ, the largest
    /// regularised Bingham viscosity) and the acoustic limit
    /// 0.2 h/(c0 + 4 sqrt(2 g H)) (the limit's max_ab |h v_ab·r_ab|/(r² + η²)
    /// reaches about twice the dam-break front speed 2 sqrt(g H) at impact).
    pub fn common_time_step(&self, smoothing_length: f64) -> f64 {
        let h = smoothing_length;
        let mu_max = if self.mud_yield_stress > 0.0 {
            (1.0 + self.mud_alpha) * self.mud_viscosity
        } else {
            self.mud_viscosity
        };
        let viscous = 0.125 * h * h * self.mud_density / mu_max;
        let u = 4.0 * (2.0 * 9.81 * self.column_height).sqrt();
        let acoustic = 0.2 * h / (self.sound_speed + u);
        0.8 * viscous.min(acoustic)
    }

    /// Builds the scene: phase 0 water, phase 1 mud (both always in the
    /// material table), the columns [`contents`](Self::contents) asks for.
    ///
    /// # Errors
    /// A [`SceneError`](crate::core::SceneError) for bad sizes, a rheology
    /// error for bad mud parameters, and a refusal when the middle wall is
    /// too thin to keep the fluids out of each other's kernel support with
    /// h = 1.5Δx (`T + Δx ≤ 3Δx`), when a column does not fit its
    /// compartment or when `R` cannot represent a Bingham fluid.
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let dx = self.dx;
        if !self.separates(3.0 * dx) {
            return Err(format!(
                "middle wall of {} layers is too thin: the gap between the fluids, T + dx = {:.3e} m, must exceed the kernel support 3 dx = {:.3e} m (h = 1.5 dx)",
                self.middle_wall_layers,
                self.fluid_gap(),
                3.0 * dx
            )
            .into());
        }
        if !(self.column_width <= self.compartment_length && self.column_height < self.wall_height)
        {
            return Err(format!(
                "the {} m × {} m columns must fit in compartments {} m long with walls {} m high",
                self.column_width, self.column_height, self.compartment_length, self.wall_height
            )
            .into());
        }
        let l = self.tank_length();
        let hw = self.wall_height;
        let t = Self::LAYERS as f64 * dx;
        let m = (Self::LAYERS + 1) as f64 * dx;
        let mut b = SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [l + m, 2.0 * hw])?;
        let c0 = self.sound_speed;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, c0)?,
            R::newtonian(1e-3)?,
        ))?;
        let rh = R::bingham(self.mud_viscosity, self.mud_yield_stress, self.mud_alpha)
            .ok_or("the mud needs a Bingham rheology")??;
        let mud = b.add_material(Material::new("mud", Tait::new(self.mud_density, c0)?, rh))?;
        debug_assert_eq!((water, mud), (Self::WATER, Self::MUD));
        let (w0, w1) = self.middle_wall();
        // The middle wall splits between the phases: its left layers take
        // the water EOS, its right ones the mud EOS.
        let n = self.middle_wall_layers;
        let split = w0 + (n - n / 2) as f64 * dx;
        let (lw, hc) = (self.column_width, self.column_height);
        if self.contents.has(water) {
            b.fill_box("water column", water, [0.0, 0.0], [lw, hc])?;
        }
        if self.contents.has(mud) {
            b.fill_box("mud column", mud, [l - lw, 0.0], [l, hc])?;
        }
        b.add_wall_box("floor, water side", water, [-t, -t], [split, 0.0])?;
        b.add_wall_box("floor, mud side", mud, [split, -t], [l + t, 0.0])?;
        b.add_wall_box("left wall", water, [-t, 0.0], [0.0, hw])?;
        b.add_wall_box("middle wall, water side", water, [w0, 0.0], [split, hw])?;
        if n / 2 > 0 {
            b.add_wall_box("middle wall, mud side", mud, [split, 0.0], [w1, hw])?;
        }
        b.add_wall_box("right wall", mud, [l, 0.0], [l + t, hw])?;
        Ok(b.build()?)
    }

    /// Runout from the back wall face for a leading edge at `x` (m).
    fn runout(&self, phase: usize, x: f64) -> f64 {
        if phase == Self::WATER {
            x
        } else {
            self.tank_length() - x
        }
    }

    /// Front (runout) and maximum height of each fluid, indexed by phase.
    pub fn gauges<K: Kernel<2>, E: Eos, R: Rheology>(
        &self,
        solver: &Solver<K, E, R, 2>,
    ) -> [FluidGauges; 2] {
        let p = solver.particles();
        let rates = solver.rates();
        let min_nb = solver.config().gauge_min_neighbours as u32;
        let half = 0.5 * solver.particle_spacing();
        let mut out = [FluidGauges {
            front: f64::NEG_INFINITY,
            max_height: f64::NEG_INFINITY,
        }; 2];
        for i in 0..p.len() {
            let ph = p.phase[i] as usize;
            if !p.kind[i].is_fluid() || ph > Self::MUD || rates[i].neighbours < min_nb {
                continue;
            }
            let x = p.position[i];
            // The edge of the particle's lattice cell towards the middle wall.
            let edge = if ph == Self::WATER {
                x[0] + half
            } else {
                x[0] - half
            };
            let g = &mut out[ph];
            g.front = g.front.max(self.runout(ph, edge));
            g.max_height = g.max_height.max(x[1] + half);
        }
        for g in &mut out {
            if g.front == f64::NEG_INFINITY {
                g.front = f64::NAN;
                g.max_height = f64::NAN;
            }
        }
        out
    }

    /// Distances between the fluids and to the walls at the current state
    /// of `solver` (a scene of this builder), with the kernel's support radius.
    pub fn separation<K: Kernel<2>, E: Eos, R: Rheology>(
        &self,
        solver: &Solver<K, E, R, 2>,
    ) -> Separation {
        let p = solver.particles();
        let s = solver.kernel().support_radius();
        let fluid_of = |phase: usize| {
            SortedX::new(
                (0..p.len())
                    .filter(move |&i| p.kind[i].is_fluid() && p.phase[i] as usize == phase)
                    .map(move |i| [p.position[i][0], p.position[i][1]]),
            )
        };
        let water = fluid_of(Self::WATER);
        let mud = fluid_of(Self::MUD);
        let mut min_fluid_distance = f64::INFINITY;
        for q in &water.0 {
            min_fluid_distance = mud.nearest(*q, min_fluid_distance);
        }
        let walls_seeing_both = (0..p.len())
            .filter(|&i| !p.kind[i].is_fluid())
            .filter(|&i| {
                let q = [p.position[i][0], p.position[i][1]];
                water.nearest(q, s) < s && mud.nearest(q, s) < s
            })
            .count();
        let (w0, w1) = self.middle_wall();
        let l = self.tank_length();
        let mut penetration = f64::NEG_INFINITY;
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            let x = p.position[i];
            let beyond = if p.phase[i] as usize == Self::WATER {
                (-x[0]).max(x[0] - w0)
            } else {
                (w1 - x[0]).max(x[0] - l)
            };
            penetration = penetration.max(beyond.max(-x[1]));
        }
        Separation {
            min_fluid_distance,
            walls_seeing_both,
            penetration,
        }
    }
}
