//! The dam break of Lobovsky et al. (2014, "Experimental investigation of
//! dynamic pressure loads during dam break", J. Fluids Struct. 48:407–434),
//! H = 0.3 m case: a column 0.6 m long and 0.3 m high against the back wall
//! of a tank 1.61 m long, pressure sensors on the far wall.
//!
//! Geometry as in `shared/validation/lobovsky_2014_H0.3_*.csv` (from
//! TNL-SPH's damBreak2D set-up, which places the sensors on the far wall at
//! 3, 15, 30 and 80 mm above the floor); the tank is 0.6 m high (the
//! column's length; the flow never reaches its top in the first impact).

use super::{SceneRheology, G};
use crate::core::{Material, Scene, SceneBuilder};
use crate::eos::Tait;

/// The Lobovsky et al. (2014) H = 0.3 m dam break in 2-D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lobovsky {
    /// Particle spacing (m).
    pub dx: f64,
}

impl Lobovsky {
    /// Water column height H (m).
    pub const H: f64 = 0.3;
    /// Water column length (m).
    pub const COLUMN: f64 = 0.6;
    /// Tank length (m): the far wall's face is at x = 1.61 m.
    pub const TANK: f64 = 1.61;
    /// Tank height (m).
    pub const TANK_HEIGHT: f64 = 0.6;
    /// Heights of the far-wall sensors 1–4 above the floor (m).
    pub const SENSORS: [f64; 4] = [0.003, 0.015, 0.030, 0.080];

    /// Reference sound speed `20 sqrt(g H)` (m/s), about ten times the
    /// largest flow speed `2 sqrt(g H)`.
    pub fn sound_speed(&self) -> f64 {
        20.0 * (G * Self::H).sqrt()
    }

    /// The point of sensor `k` (0-based) on the far wall's face (m).
    pub fn sensor(k: usize) -> [f64; 2] {
        [Self::TANK, Self::SENSORS[k]]
    }

    /// Builds the scene (water, μ = 1e-3 Pa·s, 3 wall layers).
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let dx = self.dx;
        let m = 4.0 * dx;
        let mut b =
            SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [Self::TANK + m, Self::TANK_HEIGHT + m])?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, self.sound_speed())?,
            R::newtonian(1e-3)?,
        ))?;
        b.fill_box("column", water, [0.0, 0.0], [Self::COLUMN, Self::H])?;
        let (tank, height) = (Self::TANK, Self::TANK_HEIGHT);
        b.add_tank("tank", water, [0.0, 0.0], [tank, height], 3)?;
        Ok(b.build()?)
    }
}
