//! The dam break used to measure cost: size and features chosen so that
//! each feature's price is visible (`bench_table`, `cargo bench`), the
//! features of the cost table ([`CostFeature`]) and the timed measurement
//! ([`CostCase::measure`]).

use super::{SceneRheology, G};
use crate::core::{
    DiffusionHydrostatic, Integrator, Material, Mls, SceneBuilder, Solver, SolverConfig,
};
use crate::eos::Tait;
use crate::kernels::WendlandC2;
use crate::rheology::{Bingham, Newtonian};
use std::time::Instant;

/// A column a × 2a (a = 1 m) in a 4a × 3a tank with about
/// `fluid_particles` fluid particles and the DualSPHysics preset's
/// numerics: Wendland h = 1.414 Δx, c0 = 20 sqrt(2 g a), Verlet, δ-SPH 0.1,
/// α = 0.02, three wall layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostCase {
    /// Target number of fluid particles.
    pub fluid_particles: usize,
    /// Water's laminar viscosity 1e-3 Pa·s (Morris term, wall no-slip
    /// velocity); `false` is the preset's artificial viscosity only.
    pub laminar: bool,
    /// Lower half of the column a second fluid (same density; Bingham
    /// with τ_y = 1 Pa when `bingham`).
    pub two_phases: bool,
    /// The column (its lower half with `two_phases`) is a regularised
    /// Bingham fluid (μ = 1e-3 Pa·s, τ_y = 1 Pa, α = 1000): the strain-rate
    /// pass runs.
    pub bingham: bool,
    /// MLS density re-initialisation every 30 steps.
    pub mls: bool,
}

impl CostCase {
    /// The plain Newtonian single-phase case of `fluid_particles`.
    pub fn newtonian(fluid_particles: usize) -> Self {
        Self {
            fluid_particles,
            laminar: true,
            two_phases: false,
            bingham: false,
            mls: false,
        }
    }

    /// Column width a (m).
    pub const COLUMN_WIDTH: f64 = 1.0;

    /// Particle spacing (m) that fills the a × 2a column with about
    /// `fluid_particles` particles.
    pub fn dx(&self) -> f64 {
        let a = Self::COLUMN_WIDTH;
        (2.0 * a * a / self.fluid_particles as f64).sqrt()
    }

    /// Builds the solver (rheology type `R` must represent Bingham when
    /// `bingham` is set).
    pub fn solver<R: SceneRheology>(
        &self,
    ) -> Result<Solver<WendlandC2<2>, Tait, R, 2>, Box<dyn std::error::Error>> {
        if self.fluid_particles == 0 {
            return Err("fluid_particles must be positive, got 0".into());
        }
        let a = Self::COLUMN_WIDTH;
        let dx = self.dx();
        let m = 4.0 * dx;
        let c0 = 20.0 * (G * 2.0 * a).sqrt();
        let mut b = SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [4.0 * a + m, 3.0 * a + m])?;
        let mu = if self.laminar { 1e-3 } else { 0.0 };
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, c0)?,
            R::newtonian(mu)?,
        ))?;
        let mud = if self.bingham {
            R::bingham(1e-3, 1.0, 1000.0).ok_or("a Bingham rheology type is needed")??
        } else {
            R::newtonian(mu)?
        };
        if self.two_phases {
            let lower = b.add_material(Material::new("lower", Tait::new(1000.0, c0)?, mud))?;
            b.fill_box("lower", lower, [0.0, 0.0], [a, a])?;
            b.fill_box("upper", water, [0.0, a], [a, 2.0 * a])?;
        } else {
            let column = if self.bingham {
                b.add_material(Material::new("mud", Tait::new(1000.0, c0)?, mud))?
            } else {
                water
            };
            b.fill_box("column", column, [0.0, 0.0], [a, 2.0 * a])?;
        }
        b.add_tank("tank", water, [0.0, 0.0], [4.0 * a, 3.0 * a], 3)?;
        let config = SolverConfig {
            integrator: Integrator::Verlet { euler_interval: 40 },
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            // The DualSPHysics preset's δ-SPH, linearised at rest (and the
            // form the pair-sweep tests' brute force reproduces).
            diffusion_hydrostatic: DiffusionHydrostatic::Linear,
            ..SolverConfig::default()
        };
        let mut s = Solver::new(b.build()?, WendlandC2::new(2f64.sqrt() * dx)?, config)?;
        if self.mls {
            s = s.with_density_filter(Box::new(Mls::new(30)?));
        }
        Ok(s)
    }

    /// Times `steps` steps after 20 warm-up steps, on the rheology type the
    /// case needs (Bingham when `bingham`, else Newtonian).
    pub fn measure(&self, steps: usize) -> Result<CostSample, Box<dyn std::error::Error>> {
        if self.bingham {
            self.measure_with::<Bingham>(steps)
        } else {
            self.measure_with::<Newtonian>(steps)
        }
    }

    fn measure_with<R: SceneRheology>(
        &self,
        steps: usize,
    ) -> Result<CostSample, Box<dyn std::error::Error>> {
        let mut s = self.solver::<R>()?;
        for _ in 0..20 {
            s.step()?;
        }
        let p0 = s.profile();
        let t0 = Instant::now();
        for _ in 0..steps {
            s.step()?;
        }
        let wall = t0.elapsed().as_secs_f64();
        let p1 = s.profile();
        let np = s.particles().len();
        Ok(CostSample {
            particles: np,
            ns_per_particle_step: wall * 1e9 / (np * steps) as f64,
            grid_share: (p1.grid - p0.grid) / (p1.total() - p0.total()).max(1e-300),
            bytes_per_particle: s.bytes_per_particle(),
        })
    }
}

/// What [`CostCase::measure`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostSample {
    /// Particles (fluid and wall).
    pub particles: usize,
    /// Wall nanoseconds per particle and step.
    pub ns_per_particle_step: f64,
    /// The grid build's share of the solver's time.
    pub grid_share: f64,
    /// Memory per particle (bytes).
    pub bytes_per_particle: usize,
}

/// A row of the cost table: the plain case, or one feature added to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostFeature {
    /// Artificial viscosity α only (no laminar term).
    Inviscid,
    /// Newtonian, one phase.
    Plain,
    /// MLS every 30 steps.
    Mls,
    /// Bingham rheology (the strain-rate pass).
    Bingham,
    /// Two phases (the lower half a second fluid).
    TwoPhases,
    /// Two phases, the lower one Bingham.
    TwoPhaseBingham,
}

impl CostFeature {
    /// The table's rows, in order.
    pub const ALL: [CostFeature; 6] = [
        CostFeature::Plain,
        CostFeature::Inviscid,
        CostFeature::Mls,
        CostFeature::Bingham,
        CostFeature::TwoPhases,
        CostFeature::TwoPhaseBingham,
    ];

    /// The row's name in the table.
    pub fn name(self) -> &'static str {
        match self {
            CostFeature::Inviscid => "− laminar term (artificial viscosity α only)",
            CostFeature::Plain => "Newtonian, one phase",
            CostFeature::Mls => "+ MLS every 30 steps",
            CostFeature::Bingham => "+ Bingham rheology (strain-rate pass)",
            CostFeature::TwoPhases => "+ two phases (lower half a second fluid)",
            CostFeature::TwoPhaseBingham => "+ two phases, lower one Bingham",
        }
    }

    /// The case of about `n` fluid particles with this feature.
    pub fn case(self, n: usize) -> CostCase {
        let plain = CostCase::newtonian(n);
        match self {
            CostFeature::Inviscid => CostCase {
                laminar: false,
                ..plain
            },
            CostFeature::Plain => plain,
            CostFeature::Mls => CostCase { mls: true, ..plain },
            CostFeature::Bingham => CostCase {
                bingham: true,
                ..plain
            },
            CostFeature::TwoPhases => CostCase {
                two_phases: true,
                ..plain
            },
            CostFeature::TwoPhaseBingham => CostCase {
                two_phases: true,
                bingham: true,
                ..plain
            },
        }
    }
}
