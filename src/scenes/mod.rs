//! The study's scenes (shared/paper.md §3) as reusable builders, shared by
//! the examples and the tests. One file per scene.

mod benchmarks;
mod bingham_column;
mod cost_case;
mod dam_break_bed;
mod driven_tanks;
mod dsph_dambreak_3d;
mod erosional_dam_break;
mod granular_column;
mod inclined_layer;
mod lobovsky;
mod periodic_wave;
mod spheric_test2;
mod taylor_green;
mod two_fluids;
mod wave_analysis;
mod wave_flume;

pub use benchmarks::{Channel, ChannelDrive, HydrostaticTank, MartinMoyce, TwoLayerTank, G};
pub use bingham_column::BinghamColumn;
pub use cost_case::{CostCase, CostFeature, CostSample};
pub use dam_break_bed::{BedKind, DamBreakBed};
pub use driven_tanks::{
    AcceleratedTank, ParaboloidRun, TankSolver2, TankSolver3, TiltRun, TurningTank,
};
pub use dsph_dambreak_3d::DsphDamBreak3d;
pub use erosional_dam_break::{ErosionRecord, ErosionalDamBreak, Grains, Profiles};
pub use granular_column::{ColumnSolver, Deposit, GranularColumn};
pub use inclined_layer::InclinedLayer;
pub use lobovsky::Lobovsky;
pub use periodic_wave::{PeriodicWave, PeriodicWaveRun, PeriodicWaveSolver, WaveForm, WaveSample};
pub use spheric_test2::SphericTest2;
pub use taylor_green::TaylorGreen;
pub use two_fluids::{Contents, Difference, FluidGauges, GaugeTrace, Separation, TwoFluidsWall};
pub use wave_analysis::{
    first_harmonic, goda_suzuki, wave_record, Reflection, SeparationError, WaveRecord,
};
pub use wave_flume::{FlumeRun, FlumeSolver, Paddle, WaveFlume};

use crate::output::ColourBy;
use crate::rheology::{Bingham, Newtonian, Rheology, RheologyError, Viscoplastic};

/// Rheology of a scene phase built from parameters: lets one scene be run
/// with a Newtonian-only type (no strain-rate pass) or with Bingham.
pub trait SceneRheology: Rheology {
    /// A Newtonian fluid of dynamic viscosity `mu` (Pa·s).
    fn newtonian(mu: f64) -> Result<Self, RheologyError>;
    /// A regularised Bingham fluid; `None` when the type cannot represent one.
    fn bingham(mu: f64, yield_stress: f64, alpha: f64) -> Option<Result<Self, RheologyError>>;
    /// A frictional Herschel–Bulkley–Papanastasiou material; `None` when
    /// the type cannot represent one.
    fn viscoplastic(_law: Viscoplastic) -> Option<Self> {
        None
    }
}

impl SceneRheology for Newtonian {
    fn newtonian(mu: f64) -> Result<Self, RheologyError> {
        Newtonian::new(mu)
    }
    fn bingham(_: f64, _: f64, _: f64) -> Option<Result<Self, RheologyError>> {
        None
    }
}

impl SceneRheology for Bingham {
    fn newtonian(mu: f64) -> Result<Self, RheologyError> {
        Bingham::new(mu, 0.0, Bingham::DEFAULT_ALPHA)
    }
    fn bingham(mu: f64, yield_stress: f64, alpha: f64) -> Option<Result<Self, RheologyError>> {
        Some(Bingham::new(mu, yield_stress, alpha))
    }
}

/// Water as `K = μ`, `n = 1` without yield stress (exactly Newtonian); a
/// Bingham fluid as the Papanastasiou-regularised plastic with `K = μ`,
/// `m = (α − 1)μ/τ_y` (the unyielded viscosity αμ of [`Bingham`]) and the
/// cap `(1 + α)μ` (its largest viscosity).
impl SceneRheology for Viscoplastic {
    fn newtonian(mu: f64) -> Result<Self, RheologyError> {
        Viscoplastic::newtonian(mu)
    }
    fn bingham(mu: f64, yield_stress: f64, alpha: f64) -> Option<Result<Self, RheologyError>> {
        if yield_stress == 0.0 {
            return Some(Viscoplastic::newtonian(mu));
        }
        Some(Viscoplastic::herschel_bulkley(
            yield_stress,
            mu,
            1.0,
            (alpha - 1.0) * mu / yield_stress,
            (1.0 + alpha) * mu,
        ))
    }
    fn viscoplastic(law: Viscoplastic) -> Option<Self> {
        Some(law)
    }
}

/// Snapshots at each of `instants` up to `until` (s), one per colouring
/// of `by`, in time order.
fn snapshots_at(instants: &[f64], until: f64, by: [ColourBy; 2]) -> Vec<(f64, ColourBy)> {
    instants
        .iter()
        .filter(|&&t| t <= until)
        .flat_map(|&t| by.map(|b| (t, b)))
        .collect()
}
