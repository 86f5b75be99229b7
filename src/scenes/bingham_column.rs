//! Bingham dam break (collapse of a yield-stress column), shared/paper.md §3.1.

use super::SceneRheology;
use crate::core::{Material, Scene, SceneBuilder};
use crate::eos::Tait;
use crate::reference::bingham_arrested_runout;

/// Collapse of a column of a yield-stress fluid, shared/paper.md §3.1
/// (Komatina & Jovanovic 1997 as reported in Capone 2010): a column of
/// height H and width L of a water–kaolinite mixture (ρ = 1452 kg/m³,
/// τ_y = 25 Pa, μ = 0.07 Pa·s, regularised Bingham with α = 1000) stands
/// against the left wall of an open tank (3 wall layers, floor at y = 0,
/// left wall face at x = 0) and is released at t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinghamColumn {
    /// Particle spacing Δx (m).
    pub dx: f64,
    /// Column height H (m).
    pub column_height: f64,
    /// Column width L (m).
    pub column_width: f64,
    /// Inner length of the tank (m), from the left wall face.
    pub tank_length: f64,
    /// Rest density ρ (kg/m³).
    pub density: f64,
    /// Yield stress τ_y (Pa).
    pub yield_stress: f64,
    /// Plastic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Regularisation α (unyielded viscosity αμ).
    pub alpha: f64,
    /// Reference sound speed c0 (m/s).
    pub sound_speed: f64,
}

impl BinghamColumn {
    /// Wall layers.
    pub const LAYERS: usize = 3;
    /// Gravity (m/s²), as set by the scene builder.
    pub const G: f64 = 9.81;

    /// The study's mixture in an H × L column, Δx = H/30, c0 = 10 sqrt(2gH),
    /// and the [default tank](Self::default_tank_length).
    pub fn study(column_height: f64, column_width: f64) -> Self {
        let mut c = Self {
            dx: column_height / 30.0,
            column_height,
            column_width,
            tank_length: 0.0,
            density: 1452.0,
            yield_stress: 25.0,
            viscosity: 0.07,
            alpha: 1000.0,
            sound_speed: 10.0 * (2.0 * Self::G * column_height).sqrt(),
        };
        c.tank_length = c.default_tank_length();
        c
    }

    /// 2.5 × the shallow arrested runout for the current yield stress, at
    /// least 4 L (8 L for τ_y = 0, where nothing arrests). The slump
    /// overshoots that runout (about 1.9 x_f for the study's column at
    /// Δx = H/40), so 2.5 x_f keeps the deposit off the far wall.
    pub fn default_tank_length(&self) -> f64 {
        if self.yield_stress > 0.0 {
            (2.5 * self.arrested_runout()).max(4.0 * self.column_width)
        } else {
            8.0 * self.column_width
        }
    }

    /// Column area A = H·L (m² per unit width).
    pub fn area(&self) -> f64 {
        self.column_height * self.column_width
    }

    /// Height below which a column of this yield stress does not collapse,
    /// about 3.8 τ_y/(ρg) (m).
    pub fn critical_height(&self) -> f64 {
        3.8 * self.yield_stress / (self.density * Self::G)
    }

    /// Runout x_f (m from the left wall) of the arrested yield-stress slump
    /// of the same area, shallow limit (infinite for τ_y = 0).
    pub fn arrested_runout(&self) -> f64 {
        if self.yield_stress > 0.0 {
            bingham_arrested_runout(self.area(), self.yield_stress, self.density, Self::G)
        } else {
            f64::INFINITY
        }
    }

    /// Height of the tank walls (m): 1.5 H.
    pub fn wall_height(&self) -> f64 {
        1.5 * self.column_height
    }

    /// Builds the scene: phase 0 the mixture, `R::bingham(μ, τ_y, α)` when
    /// `R` can represent a Bingham fluid, else Newtonian with viscosity μ
    /// (so `build::<Newtonian>()` is the τ_y = 0 reference column).
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let dx = self.dx;
        let (h, l) = (self.column_height, self.column_width);
        if self.tank_length < l {
            return Err(format!(
                "tank_length must be >= column_width ({l} m), got {} m",
                self.tank_length
            )
            .into());
        }
        let m = (Self::LAYERS + 1) as f64 * dx;
        let mut b =
            SceneBuilder::<2, Tait, R>::new(dx, [-m, -m], [self.tank_length + m, 2.5 * h + m])?;
        let rheology = match R::bingham(self.viscosity, self.yield_stress, self.alpha) {
            Some(r) => r?,
            None => R::newtonian(self.viscosity)?,
        };
        let mud = b.add_material(Material::new(
            "mud",
            Tait::new(self.density, self.sound_speed)?,
            rheology,
        ))?;
        b.fill_box("column", mud, [0.0, 0.0], [l, h])?;
        b.add_tank(
            "tank",
            mud,
            [0.0, 0.0],
            [self.tank_length, self.wall_height()],
            Self::LAYERS,
        )?;
        Ok(b.build()?)
    }
}
