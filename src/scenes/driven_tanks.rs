//! Closed tanks whose walls move by a prescribed rigid motion, with the
//! free surface that the physics gives in the tank's frame:
//!
//! - [`AcceleratedTank`] (2-D): pushed along +x by a uniform acceleration
//!   `a`, reached over a half-cosine ramp; once the sloshing is averaged
//!   out the surface is the plane of slope `tan θ = a/g`, high at the back.
//! - [`TurningTank`] (3-D): a square tank turning about its vertical axis
//!   at `ω`, its water in the same solid-body rotation; in equilibrium the
//!   surface is the paraboloid `z = z0 + ω² r² / (2g)`. The water starts
//!   either in that equilibrium (the lattice's columns filled to the
//!   paraboloid, hydrostatic densities per column): the run measures that
//!   the turning walls hold it; or flat: the surface then oscillates about
//!   the paraboloid, and the run's mean approaches it only as the
//!   oscillation averages out.

use crate::core::{
    AcceleratedMotion, AngleLaw, BoundaryModel, Material, Motion, ParticleKind, RotationMotion,
    SceneBuilder, Slip, Solver, SolverConfig,
};
use crate::eos::Tait;
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use nalgebra::{Matrix2, SVector, Vector2, Vector3};

/// Gravity (m/s²).
const G: f64 = 9.81;

/// Water, 1000 kg/m³, μ = 10⁻³ Pa·s, of sound speed `c0` (m/s).
fn water<const D: usize>(
    b: &mut SceneBuilder<D, Tait, Newtonian>,
    c0: f64,
) -> Result<usize, Box<dyn std::error::Error>> {
    Ok(b.add_material(Material::new(
        "water",
        Tait::new(1000.0, c0)?,
        Newtonian::new(1e-3)?,
    ))?)
}

/// δ-SPH 0.1 and the wall model, Symplectic, the other numerics default.
fn config(boundary: BoundaryModel, threads: Option<usize>) -> SolverConfig {
    SolverConfig {
        density_diffusion: Some(0.1),
        boundary,
        threads,
        ..SolverConfig::default()
    }
}

/// The 2-D solver of the tanks.
pub type TankSolver2 = Solver<WendlandC2<2>, Tait, Newtonian, 2>;
/// The 3-D solver of the tanks.
pub type TankSolver3 = Solver<WendlandC2<3>, Tait, Newtonian, 3>;

/// A 2-D tank `length` long holding water `depth` deep, with walls three
/// layers thick and `height` high, pushed along +x by a uniform
/// acceleration reached over `ramp` seconds (`AcceleratedMotion`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceleratedTank {
    /// Inner length (m).
    pub length: f64,
    /// Still-water depth (m).
    pub depth: f64,
    /// Wall height above the floor (m).
    pub height: f64,
    /// Acceleration held after the ramp (m/s²).
    pub acceleration: f64,
    /// Ramp time (s).
    pub ramp: f64,
    /// Particles over the depth (Δx = depth / rows).
    pub rows: usize,
    /// The wall model.
    pub boundary: BoundaryModel,
}

/// A finished [`AcceleratedTank`] run.
pub struct TiltRun {
    /// The solver at the end.
    pub solver: TankSolver2,
    /// The surface slope `(η_back − η_front) / (x_front − x_back)` between
    /// the probes at 0.1 and 0.9 of the length (in the tank's frame),
    /// sampled every 5 ms over the measuring window: `(t, slope)`.
    pub slopes: Vec<(f64, f64)>,
}

impl TiltRun {
    /// The mean slope over the window.
    pub fn mean_slope(&self) -> f64 {
        self.slopes.iter().map(|p| p.1).sum::<f64>() / self.slopes.len().max(1) as f64
    }
}

impl AcceleratedTank {
    /// A 0.5 m tank with 0.15 m of water pushed at 0.2 g, reached over 1 s
    /// (about one period of the first sloshing mode, 0.93 s), 15 particles
    /// over the depth, DBC.
    pub fn new() -> Self {
        Self {
            length: 0.5,
            depth: 0.15,
            height: 0.35,
            acceleration: 0.2 * G,
            ramp: 1.0,
            rows: 15,
            boundary: BoundaryModel::Dbc,
        }
    }

    /// Particle spacing Δx (m).
    pub fn dx(&self) -> f64 {
        self.depth / self.rows as f64
    }

    /// The slope the surface takes, `a / g`.
    pub fn expected_slope(&self) -> f64 {
        self.acceleration / G
    }

    /// Period of the first sloshing mode, `2π / √(g k tanh kh)` with
    /// `k = π / length` (s).
    pub fn sloshing_period(&self) -> f64 {
        let k = std::f64::consts::PI / self.length;
        std::f64::consts::TAU / (G * k * (k * self.depth).tanh()).sqrt()
    }

    /// The measuring window (s): one sloshing period, starting one ramp
    /// time after the ramp ends.
    pub fn window(&self) -> (f64, f64) {
        let t0 = 2.0 * self.ramp;
        (t0, t0 + self.sloshing_period())
    }

    /// The solver: c0 = 10 √(g depth), h = 1.5 Δx. The domain reaches as
    /// far along +x as the tank travels by the window's end.
    pub fn solver(
        &self,
        threads: Option<usize>,
    ) -> Result<TankSolver2, Box<dyn std::error::Error>> {
        let dx = self.dx();
        let w = 3.0 * dx;
        let motion = AcceleratedMotion::new(Vector2::new(self.acceleration, 0.0), self.ramp);
        let travel = motion.pose(self.window().1).offset.x;
        let mut b = SceneBuilder::<2, Tait, Newtonian>::new(
            dx,
            [-w - 2.0 * dx, -w - 2.0 * dx],
            [self.length + w + travel + 2.0 * dx, self.height + 2.0 * dx],
        )?;
        let water = water(&mut b, 10.0 * (G * self.depth).sqrt())?;
        b.fill_box("water", water, [0.0, 0.0], [self.length, self.depth])?;
        let push = b.add_motion("push", motion)?;
        for (name, lo, hi) in [
            ("floor", [-w, -w], [self.length + w, 0.0]),
            ("back wall", [-w, 0.0], [0.0, self.height]),
            (
                "front wall",
                [self.length, 0.0],
                [self.length + w, self.height],
            ),
        ] {
            b.add_moving_box(name, water, lo, hi, push)?;
        }
        let kernel = WendlandC2::new(1.5 * dx)?;
        Ok(Solver::new(
            b.build()?,
            kernel,
            config(self.boundary, threads),
        )?)
    }

    /// Runs to the window's end, sampling the slope every 5 ms inside it.
    pub fn run(&self, threads: Option<usize>) -> Result<TiltRun, Box<dyn std::error::Error>> {
        let mut solver = self.solver(threads)?;
        let motion = solver.motions().0[0].clone();
        let (t0, t1) = self.window();
        let (back, front) = (0.1 * self.length, 0.9 * self.length);
        let mut slopes = Vec::new();
        let mut next = t0;
        solver.run_until(t1, |s| {
            if s.time() >= next {
                let shift = motion.pose(s.time()).offset.x;
                let slope = (s.level_at(shift + back) - s.level_at(shift + front)) / (front - back);
                slopes.push((s.time(), slope));
                next += 0.005;
            }
        })?;
        Ok(TiltRun { solver, slopes })
    }
}

impl Default for AcceleratedTank {
    fn default() -> Self {
        Self::new()
    }
}

/// A 3-D square tank of inner half-width `half` holding water `depth`
/// deep, walls three layers thick and `height` high, turning about its
/// vertical axis (through the origin) at `omega`, its water started in the
/// same solid-body rotation with a flat surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurningTank {
    /// Inner half-width (m).
    pub half: f64,
    /// Still-water depth (m).
    pub depth: f64,
    /// Wall height above the floor (m).
    pub height: f64,
    /// Turning rate ω (rad/s).
    pub omega: f64,
    /// Particles over the depth (Δx = depth / rows).
    pub rows: usize,
    /// The wall model.
    pub boundary: BoundaryModel,
    /// End of the run (s).
    pub t_end: f64,
    /// Start of the averaging window (s).
    pub start: f64,
    /// The water starts with the paraboloid's surface (`true`) or flat.
    pub paraboloid_start: bool,
}

/// A finished [`TurningTank`] run.
pub struct ParaboloidRun {
    /// The solver at the end.
    pub solver: TankSolver3,
    /// The radii of the probes (m) and the mean level at each over the
    /// window (m; the four probes at a radius, on ±x and ±y, averaged).
    pub profile: Vec<(f64, f64)>,
    /// The least-squares fit `η = z0 + c r²` of the profile: `(z0, c)`.
    pub fit: (f64, f64),
}

impl TurningTank {
    /// A 0.2 m square tank with 0.1 m of water on average turning at
    /// 8 rad/s (the paraboloid rises 20.9 mm from the axis to r = 0.08 m),
    /// 10 particles over the depth, mDBC (its ghosts turn with the walls),
    /// started in equilibrium and averaged over 0.25–1 s.
    pub fn new() -> Self {
        Self {
            half: 0.1,
            depth: 0.1,
            height: 0.2,
            omega: 8.0,
            rows: 10,
            boundary: BoundaryModel::Mdbc { slip: Slip::NoSlip },
            t_end: 1.0,
            start: 0.25,
            paraboloid_start: true,
        }
    }

    /// Particle spacing Δx (m).
    pub fn dx(&self) -> f64 {
        self.depth / self.rows as f64
    }

    /// The paraboloid's coefficient `ω² / (2g)` (1/m).
    pub fn expected_curvature(&self) -> f64 {
        self.omega * self.omega / (2.0 * G)
    }

    /// The probes' radii: 0, 0.2, 0.4, 0.6 and 0.8 of the half-width.
    pub fn radii(&self) -> Vec<f64> {
        (0..5).map(|k| 0.2 * k as f64 * self.half).collect()
    }

    /// The solver: c0 = 10 max(√(g depth), ω √2 half) (the corners' speed
    /// counts), h = 1.5 Δx.
    pub fn solver(
        &self,
        threads: Option<usize>,
    ) -> Result<TankSolver3, Box<dyn std::error::Error>> {
        let dx = self.dx();
        let w = self.half + 3.0 * dx;
        let (half, top) = (self.half, self.height);
        let margin = 2.0 * dx;
        let mut b = SceneBuilder::<3, Tait, Newtonian>::new(
            dx,
            [-2.0 * w, -2.0 * w, -3.0 * dx - margin],
            [2.0 * w, 2.0 * w, top + margin],
        )?;
        let c0 = 10.0 * (G * self.depth).sqrt().max(self.omega * half * 2f64.sqrt());
        let water = water(&mut b, c0)?;
        if self.paraboloid_start {
            // Each lattice column filled to the paraboloid of the same
            // volume, z0 = depth − c ⟨r²⟩ with ⟨r²⟩ = 2 half²/3 over the
            // square, rounded to whole particles.
            let c = self.expected_curvature();
            let z0 = self.depth - c * 2.0 * half * half / 3.0;
            let n = (2.0 * half / dx).round() as usize;
            for i in 0..n {
                for j in 0..n {
                    let (x, y) = (-half + i as f64 * dx, -half + j as f64 * dx);
                    let (xc, yc) = (x + 0.5 * dx, y + 0.5 * dx);
                    let level = z0 + c * (xc * xc + yc * yc);
                    let top = (level / dx).round().max(1.0) * dx;
                    b.fill_box("water", water, [x, y, 0.0], [x + dx, y + dx, top])?;
                }
            }
        } else {
            b.fill_box(
                "water",
                water,
                [-half, -half, 0.0],
                [half, half, self.depth],
            )?;
        }
        let spin = b.add_motion(
            "spin",
            RotationMotion::new(
                SVector::<f64, 3>::zeros(),
                [0.0, 0.0, 1.0],
                AngleLaw::Constant { rate: self.omega },
            ),
        )?;
        for (name, lo, hi) in [
            ("floor", [-w, -w, -3.0 * dx], [w, w, 0.0]),
            ("wall -x", [-w, -w, 0.0], [-half, w, top]),
            ("wall +x", [half, -w, 0.0], [w, w, top]),
            ("wall -y", [-half, -w, 0.0], [half, -half, top]),
            ("wall +y", [-half, half, 0.0], [half, w, top]),
        ] {
            b.add_moving_box(name, water, lo, hi, spin)?;
        }
        let mut scene = b.build()?;
        let p = &mut scene.particles;
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::Fluid {
                let x = p.position[i];
                p.velocity[i] = Vector3::new(-self.omega * x[1], self.omega * x[0], 0.0);
            }
        }
        let kernel = WendlandC2::new(1.5 * dx)?;
        Ok(Solver::new(scene, kernel, config(self.boundary, threads))?)
    }

    /// Runs to `t_end`, sampling the levels at the probes every 10 ms
    /// from `start`, and fits the paraboloid to their means.
    pub fn run(&self, threads: Option<usize>) -> Result<ParaboloidRun, Box<dyn std::error::Error>> {
        let mut solver = self.solver(threads)?;
        let radii = self.radii();
        let mut sums = vec![0.0; radii.len()];
        let mut samples = 0usize;
        let mut next = self.start;
        solver.run_until(self.t_end, |s| {
            if s.time() >= next {
                for (sum, &r) in sums.iter_mut().zip(&radii) {
                    let probes: &[[f64; 2]] = if r == 0.0 {
                        &[[0.0, 0.0]]
                    } else {
                        &[[r, 0.0], [-r, 0.0], [0.0, r], [0.0, -r]]
                    };
                    *sum += probes
                        .iter()
                        .map(|q| s.level_at_point(&Vector3::new(q[0], q[1], 0.0)))
                        .sum::<f64>()
                        / probes.len() as f64;
                }
                samples += 1;
                next += 0.01;
            }
        })?;
        let profile: Vec<(f64, f64)> = radii
            .iter()
            .zip(&sums)
            .map(|(&r, &sum)| (r, sum / samples.max(1) as f64))
            .collect();
        // Least squares of η = z0 + c r².
        let (mut m, mut v) = (Matrix2::zeros(), Vector2::zeros());
        for &(r, eta) in &profile {
            let f = Vector2::new(1.0, r * r);
            m += f * f.transpose();
            v += f * eta;
        }
        let fit = m
            .lu()
            .solve(&v)
            .map(|c| (c[0], c[1]))
            .unwrap_or((f64::NAN, f64::NAN));
        Ok(ParaboloidRun {
            solver,
            profile,
            fit,
        })
    }
}

impl Default for TurningTank {
    fn default() -> Self {
        Self::new()
    }
}
