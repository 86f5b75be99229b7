//! Dam break over a mobile (wet) bed, shared/paper.md §3.3.

use super::{snapshots_at, SceneRheology};
use crate::core::{LinearMotion, Material, Scene, SceneBuilder};
use crate::eos::Tait;
use crate::output::ColourBy;
use crate::rheology::{Viscoplastic, YieldCriterion};
use nalgebra::Vector2;

/// What lies on the channel bed downstream of the gate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BedKind {
    /// PEO solution (density of water, ν = 0.935e-6 m²/s), as in the study.
    Peo,
    /// Saturated sand as a regularised Bingham fluid of constant yield
    /// stress, with overburden χ (the study's bed).
    Sediment {
        /// Bed density (kg/m³): 1890 for sand of grain density 2683 kg/m³ at porosity 0.47.
        density: f64,
        /// Yield stress τ_y (Pa).
        yield_stress: f64,
        /// Plastic viscosity μ (Pa·s).
        viscosity: f64,
        /// Regularisation α.
        alpha: f64,
    },
    /// Saturated sand that yields by friction: a Herschel–Bulkley–
    /// Papanastasiou fluid (flow index 1) whose yield stress is
    /// `c + p′ tan φ` with the skeleton pressure `p′ = χ = γ′ d′`
    /// ([`crate::rheology::Viscoplastic`]): strong at depth, weak at its
    /// surface.
    Granular {
        /// Bed density (kg/m³).
        density: f64,
        /// Friction angle φ (degrees).
        friction_deg: f64,
        /// Cohesion c (Pa).
        cohesion: f64,
        /// Consistency K (Pa·s).
        consistency: f64,
        /// Papanastasiou's exponent m (s).
        exponent: f64,
        /// Viscosity cap μ_max (Pa·s).
        viscosity_cap: f64,
    },
}

impl BedKind {
    /// Saturated Spinewine & Zech (2007) sand (grains 2683 kg/m³,
    /// porosity 0.47, φ = 30°, no cohesion: 1892 kg/m³ saturated) with
    /// K = 0.1 Pa·s, m = 100 s and the cap 100 Pa·s (the unyielded
    /// viscosity αμ of the constant-yield bed, so the same viscous time
    /// step).
    pub fn sand() -> Self {
        BedKind::Granular {
            density: 0.53 * 2683.0 + 0.47 * 1000.0,
            friction_deg: 30.0,
            cohesion: 0.0,
            consistency: 0.1,
            exponent: 100.0,
            viscosity_cap: 100.0,
        }
    }
}

/// Dam break over a mobile (wet) bed, shared/paper.md §3.3 (Janosi et al.
/// 2004, SPHERIC test 5): reservoir 0.38 m × 0.15 m behind a gate lifted at
/// 1.5 m/s, a bed layer downstream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamBreakBed {
    /// Particle spacing (m).
    pub dx: f64,
    /// Reservoir length (m).
    pub reservoir_length: f64,
    /// Reservoir water depth h0 (m).
    pub water_depth: f64,
    /// Bed layer depth (m).
    pub bed_depth: f64,
    /// Channel length downstream of the gate (m).
    pub channel_length: f64,
    /// Gate lift speed (m/s).
    pub gate_speed: f64,
    /// Reference sound speed of every phase (m/s).
    pub sound_speed: f64,
    /// Bed material.
    pub bed: BedKind,
}

impl DamBreakBed {
    /// Wall layers.
    pub const LAYERS: usize = 3;

    /// The study's set-up with the given bed depth; Δx chosen so the bed has
    /// a whole number of particle layers near 3.4 mm (about 7 000 particles).
    pub fn study(bed_depth: f64) -> Self {
        let layers = (bed_depth / 0.0034).round().max(2.0);
        Self {
            dx: bed_depth / layers,
            reservoir_length: 0.38,
            water_depth: 0.15,
            bed_depth,
            channel_length: 1.5,
            gate_speed: 1.5,
            sound_speed: 15.0,
            bed: BedKind::Peo,
        }
    }

    /// x of the gate's downstream face (m): where the bed starts.
    pub fn gate_face(&self) -> f64 {
        self.reservoir_length + Self::LAYERS as f64 * self.dx
    }

    /// Total tank length (m).
    pub fn tank_length(&self) -> f64 {
        self.gate_face() + self.channel_length
    }

    /// The study's comparison instants (s).
    pub const INSTANTS: [f64; 6] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];

    /// The snapshot window (m): the tank with 2 cm margins, up to twice
    /// the water depth.
    pub fn snapshot_box(&self) -> ((f64, f64), (f64, f64)) {
        let l = self.tank_length();
        ((-0.02, l + 0.02), (-0.02, 2.0 * self.water_depth))
    }

    /// Snapshots at the study's instants up to `t_end` (s), coloured by
    /// phase and by horizontal velocity.
    pub fn snapshots(t_end: f64) -> Vec<(f64, ColourBy)> {
        snapshots_at(
            &Self::INSTANTS,
            t_end,
            [ColourBy::Phase, ColourBy::HorizontalVelocity],
        )
    }

    /// The tracker of the bore against Stoker's solution (reservoir depth
    /// over the bed depth, from the gate's downstream face) at `instants`.
    pub fn bore_tracker(&self, instants: &[f64]) -> Result<crate::reference::BoreTracker, String> {
        crate::reference::BoreTracker::new(
            self.water_depth,
            self.bed_depth,
            self.gate_face(),
            self.tank_length(),
            self.dx,
            instants,
        )
    }

    /// Builds the scene: phase 0 water, phase 1 the bed.
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let dx = self.dx;
        let l = self.tank_length();
        let tank_h = 2.0 * self.water_depth;
        let m = (Self::LAYERS + 1) as f64 * dx;
        let mut b = SceneBuilder::<2, Tait, R>::new(
            dx,
            [-m, -m],
            [l + m, tank_h + 3.0 * self.water_depth],
        )?;
        let c0 = self.sound_speed;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, c0)?,
            R::newtonian(1e-3)?,
        ))?;
        let bed = match self.bed {
            BedKind::Peo => b.add_material(Material::new(
                "PEO",
                Tait::new(1000.0, c0)?,
                R::newtonian(0.935e-6 * 1000.0)?,
            ))?,
            BedKind::Sediment {
                density,
                yield_stress,
                viscosity,
                alpha,
            } => {
                let rh = R::bingham(viscosity, yield_stress, alpha)
                    .ok_or("the sediment bed needs a Bingham rheology")??;
                let unit_weight = (density - 1000.0) * 9.81;
                b.add_material(
                    Material::new("sediment", Tait::new(density, c0)?, rh)
                        .with_overburden(unit_weight.max(0.0)),
                )?
            }
            BedKind::Granular {
                density,
                friction_deg,
                cohesion,
                consistency,
                exponent,
                viscosity_cap,
            } => {
                let law = Viscoplastic::herschel_bulkley(
                    cohesion,
                    consistency,
                    1.0,
                    exponent,
                    viscosity_cap,
                )?
                .with_friction(friction_deg.to_radians(), YieldCriterion::Coulomb)?;
                let rh =
                    R::viscoplastic(law).ok_or("the granular bed needs a Viscoplastic rheology")?;
                let unit_weight = (density - 1000.0) * 9.81;
                b.add_material(
                    Material::new("sediment", Tait::new(density, c0)?, rh)
                        .with_overburden(unit_weight.max(0.0)),
                )?
            }
        };
        b.fill_box(
            "reservoir",
            water,
            [0.0, 0.0],
            [self.reservoir_length, self.water_depth],
        )?;
        b.fill_box("bed", bed, [self.gate_face(), 0.0], [l, self.bed_depth])?;
        b.add_tank("channel", water, [0.0, 0.0], [l, tank_h], Self::LAYERS)?;
        // The gate: 3 layers, from the floor to above the water; lifted from
        // t = 0 until it is well clear of the flow.
        let lift = 2.0 * self.water_depth / self.gate_speed;
        let gate = b.add_motion(
            "gate",
            LinearMotion::new(0.0, Vector2::new(0.0, self.gate_speed)).until(lift),
        )?;
        b.add_moving_box(
            "gate",
            water,
            [self.reservoir_length, 0.0],
            [self.gate_face(), self.water_depth + 3.0 * dx],
            gate,
        )?;
        Ok(b.build()?)
    }
}
