//! Benchmark scenes with references: the hydrostatic tank, plane channel
//! flows (Poiseuille, Couette; Newtonian or Bingham) and the Martin & Moyce
//! column. Shared by the tests, the examples and the validation report.

use super::SceneRheology;
use crate::core::{LinearMotion, Material, Scene, SceneBuilder, SceneError};
use crate::eos::Tait;
use nalgebra::Vector2;

/// Gravity (m/s²) used by the scenes.
pub const G: f64 = 9.81;

/// Water at rest in an open tank (3 wall layers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydrostaticTank {
    /// Particle spacing (m).
    pub dx: f64,
    /// Water depth H (m).
    pub depth: f64,
    /// Tank width (m).
    pub width: f64,
}

impl HydrostaticTank {
    /// Reference sound speed `10 sqrt(gH)` (m/s).
    pub fn sound_speed(&self) -> f64 {
        10.0 * (G * self.depth).sqrt()
    }
    /// Builds the scene (water, μ = 1e-3 Pa·s).
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let m = 4.0 * self.dx;
        let top = 1.4 * self.depth;
        let mut b = SceneBuilder::<2, Tait, R>::new(self.dx, [-m, -m], [self.width + m, top + m])?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, self.sound_speed())?,
            R::newtonian(1e-3)?,
        ))?;
        b.fill_box("water", water, [0.0, 0.0], [self.width, self.depth])?;
        b.add_tank("tank", water, [0.0, 0.0], [self.width, top], 3)?;
        Ok(b.build()?)
    }
}

/// What drives a plane channel flow between plates at y = 0 and y = L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChannelDrive {
    /// Body force per unit mass along x (m/s²): Poiseuille flow.
    BodyForce(f64),
    /// Upper plate moving at this speed along x (m/s) from t = 0: Couette flow.
    MovingLid(f64),
}

/// A periodic plane channel (x periodic, 3 wall layers per plate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// Gap L between the plates (m).
    pub gap: f64,
    /// Particles across the gap.
    pub rows: usize,
    /// Channel length in particle spacings (periodic).
    pub length_cells: usize,
    /// Density (kg/m³).
    pub density: f64,
    /// Dynamic (plastic) viscosity (Pa·s).
    pub viscosity: f64,
    /// Bingham yield stress and regularisation α; `None` for Newtonian.
    pub bingham: Option<(f64, f64)>,
    /// Driving.
    pub drive: ChannelDrive,
    /// Reference sound speed (m/s).
    pub sound_speed: f64,
}

impl Channel {
    /// Morris, Fox & Zhu (1997) Poiseuille parameters: L = 1 mm, ν = 1e-6 m²/s, F = 2e-4 m/s².
    pub fn morris_poiseuille(rows: usize) -> Self {
        Self {
            gap: 1e-3,
            rows,
            length_cells: 16,
            density: 1000.0,
            viscosity: 1e-3,
            bingham: None,
            drive: ChannelDrive::BodyForce(2e-4),
            sound_speed: 100.0 * 2.5e-5,
        }
    }
    /// Morris et al. Couette start-up: same fluid, upper plate at 2.5e-5 m/s.
    pub fn morris_couette(rows: usize) -> Self {
        Self {
            drive: ChannelDrive::MovingLid(2.5e-5),
            ..Self::morris_poiseuille(rows)
        }
    }
    /// Particle spacing (m).
    pub fn dx(&self) -> f64 {
        self.gap / self.rows as f64
    }
    /// Builds the scene: phase 0 the fluid.
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let dx = self.dx();
        let length = self.length_cells as f64 * dx;
        let layers = 3.0 * dx;
        let l = self.gap;
        let mut b =
            SceneBuilder::<2, Tait, R>::new(dx, [0.0, -layers - dx], [length, l + layers + dx])?;
        b.periodic_x(true);
        let rheology = match self.bingham {
            None => R::newtonian(self.viscosity)?,
            Some((ty, alpha)) => R::bingham(self.viscosity, ty, alpha)
                .ok_or("a Bingham channel needs a Bingham rheology")??,
        };
        let fluid = b.add_material(Material::new(
            "fluid",
            Tait::new(self.density, self.sound_speed)?,
            rheology,
        ))?;
        b.fill_box("fluid", fluid, [0.0, 0.0], [length, l])?;
        b.add_wall_box("lower plate", fluid, [0.0, -layers], [length, 0.0])?;
        match self.drive {
            ChannelDrive::BodyForce(f) => {
                b.gravity([f, 0.0])?;
                b.add_wall_box("upper plate", fluid, [0.0, l], [length, l + layers])?;
            }
            ChannelDrive::MovingLid(v) => {
                b.gravity([0.0, 0.0])?;
                let lid = b.add_motion("lid", LinearMotion::new(0.0, Vector2::new(v, 0.0)))?;
                b.add_moving_box("upper plate", fluid, [0.0, l], [length, l + layers], lid)?;
            }
        }
        Ok(b.build()?)
    }
}

/// The Martin & Moyce (1952) column: width a, height 2a, tank 6a × 4a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MartinMoyce {
    /// Particle spacing (m).
    pub dx: f64,
    /// Column width a (m).
    pub a: f64,
}

impl MartinMoyce {
    /// The experiment's a = 2.25 in = 0.05715 m.
    pub const A: f64 = 0.05715;
    /// Reference sound speed `10 sqrt(2 g H)` (m/s).
    pub fn sound_speed(&self) -> f64 {
        10.0 * (2.0 * G * 2.0 * self.a).sqrt()
    }
    /// Builds the scene (water, μ = 1e-3 Pa·s).
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, SceneError> {
        let (a, dx) = (self.a, self.dx);
        let tank = 6.0 * a;
        let m = 4.0 * dx;
        let mut b = SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [tank + m, 4.0 * a + m])?;
        let eos =
            Tait::new(1000.0, self.sound_speed()).map_err(|_| SceneError::InvalidParameter {
                name: "column width",
                requirement: "finite and > 0 m",
                value: a,
            })?;
        let mu = R::newtonian(1e-3).map_err(|_| SceneError::InvalidParameter {
            name: "viscosity",
            requirement: ">= 0",
            value: 1e-3,
        })?;
        let water = b.add_material(Material::new("water", eos, mu))?;
        b.fill_box("column", water, [0.0, 0.0], [a, 2.0 * a])?;
        b.add_tank("tank", water, [0.0, 0.0], [tank, 4.0 * a], 3)?;
        b.build()
    }
}

/// Two fluids at rest in a tank 0.1 m wide: a heavy lower layer of density
/// `ratio`·1000 kg/m³ (viscosity scaled alike) under 0.05 m of water. The
/// tank walls use the heavy phase's EOS. Phase 0 water, phase 1 heavy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLayerTank {
    /// Particle spacing (m).
    pub dx: f64,
    /// Density ratio heavy/water.
    pub ratio: f64,
}

impl TwoLayerTank {
    /// Tank width (m).
    pub const WIDTH: f64 = 0.1;
    /// Depth of each layer (m).
    pub const LAYER: f64 = 0.05;
    /// Builds the scene.
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let (w, h, dx) = (Self::WIDTH, Self::LAYER, self.dx);
        let c0 = 10.0 * (G * 2.0 * h).sqrt();
        let m = 4.0 * dx;
        let mut b = SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [w + m, 0.2])?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, c0)?,
            R::newtonian(1e-3)?,
        ))?;
        let heavy = b.add_material(Material::new(
            "heavy",
            Tait::new(1000.0 * self.ratio, c0)?,
            R::newtonian(1e-3 * self.ratio)?,
        ))?;
        b.fill_box("lower", heavy, [0.0, 0.0], [w, h])?;
        b.fill_box("upper", water, [0.0, h], [w, 2.0 * h])?;
        b.add_tank("tank", heavy, [0.0, 0.0], [w, 0.15], 3)?;
        Ok(b.build()?)
    }
}
