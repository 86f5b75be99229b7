//! The dam break used to measure cost: size and features chosen so that
//! each feature's price is visible (`bench_table`, `cargo bench`).

use super::{SceneRheology, G};
use crate::core::{Integrator, Material, Mls, SceneBuilder, Solver, SolverConfig};
use crate::eos::Tait;
use crate::kernels::WendlandC2;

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
            ..SolverConfig::default()
        };
        let mut s = Solver::new(b.build()?, WendlandC2::new(2f64.sqrt() * dx)?, config)?;
        if self.mls {
            s = s.with_density_filter(Box::new(Mls::new(30)?));
        }
        Ok(s)
    }
}
