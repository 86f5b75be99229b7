//! DualSPHysics' shipped 3-D dam break, `examples/main/01_DamBreak`
//! (`CaseDambreak_Def.xml`), as a preset to time the two codes on one
//! case: a tank 1.6 × 0.67 × 0.4 m (open top), water 0.4 × 0.67 × 0.3 m
//! against its x = 0 wall, a column 0.12 × 0.12 × 0.45 m at x = 0.9 m,
//! y = 0.24 m (corner), one boundary layer.
//!
//! Numerics of the XML: cubic spline, `h = coefh sqrt(3) Δx` with
//! coefh = 1.0, `c0 = coefsound sqrt(g hswl)` with coefsound = 20 and
//! hswl the water depth 0.3 m (GenCase's automatic value), γ = 7,
//! ρ0 = 1000 kg/m³, CFL 0.2, Verlet with an Euler step every 40,
//! artificial viscosity α = 0.1 (no laminar viscosity), density diffusion
//! 0.1 (Fourtakas' term in DualSPHysics, δ-SPH here), no shifting. The
//! shipped case uses Δx = 0.0085 m; the preset's default is 0.02 m.

use super::G;
use crate::core::{
    DiffusionHydrostatic, Integrator, Material, ParticleMass, Scene, SceneBuilder, SolverConfig,
};
use crate::eos::Tait;
use crate::rheology::Newtonian;

/// DualSPHysics' `CaseDambreak` (3-D) at spacing `dx`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DsphDamBreak3d {
    /// Particle spacing (m).
    pub dx: f64,
}

impl DsphDamBreak3d {
    /// Tank inner size (m).
    pub const TANK: [f64; 3] = [1.6, 0.67, 0.4];
    /// Water block (m), from the origin.
    pub const WATER: [f64; 3] = [0.4, 0.67, 0.3];
    /// The column: lower and upper corners (m).
    pub const COLUMN: ([f64; 3], [f64; 3]) = ([0.9, 0.24, 0.0], [1.02, 0.36, 0.45]);
    /// Run length of the shipped case, `TimeMax` (s).
    pub const TIME_MAX: f64 = 1.6;

    /// Smoothing length `sqrt(3) Δx` (m).
    pub fn h(&self) -> f64 {
        3f64.sqrt() * self.dx
    }

    /// Sound speed `20 sqrt(g 0.3)` (m/s).
    pub fn sound_speed(&self) -> f64 {
        20.0 * (G * Self::WATER[2]).sqrt()
    }

    /// The XML's numerics (the boundary model left to the caller).
    pub fn config() -> SolverConfig {
        SolverConfig {
            integrator: Integrator::Verlet { euler_interval: 40 },
            cfl: 0.2,
            artificial_viscosity: 0.1,
            density_diffusion: Some(0.1),
            // DualSPHysics' δ-SPH is linearised at rest.
            diffusion_hydrostatic: DiffusionHydrostatic::Linear,
            ..SolverConfig::default()
        }
    }

    /// Builds the scene: water without laminar viscosity, one wall layer.
    pub fn build(&self) -> Result<Scene<3, Tait, Newtonian>, Box<dyn std::error::Error>> {
        let dx = self.dx;
        let m = 2.0 * dx;
        let [lx, ly, lz] = Self::TANK;
        let top = Self::COLUMN.1[2].max(lz);
        let mut b =
            SceneBuilder::<3, Tait, Newtonian>::new(dx, [-m, -m, -m], [lx + m, ly + m, top + m])?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, self.sound_speed())?,
            Newtonian::new(0.0)?,
        ))?;
        b.fill_box("water", water, [0.0; 3], Self::WATER)?;
        b.add_tank("tank", water, [0.0; 3], Self::TANK, 1)?;
        b.add_wall_box("column", water, Self::COLUMN.0, Self::COLUMN.1)?;
        // Masses ρ0 Δx^D, as DualSPHysics sets them.
        b.particle_mass_rule(ParticleMass::Rest);
        Ok(b.build()?)
    }
}
