//! The option groups of single examples, flattened into their `Args`:
//! probes ([`ProbeArgs`]), a mobile bed ([`BedArgs`]), the dam-break
//! column with its DualSPHysics preset ([`ColumnArgs`]) and the numerics
//! of the wave scenes' error budgets ([`WaveArgs`]). Built on the
//! parsers and choices of the parent module; touches no solver.

use super::{finite, non_negative, point, positive, CommonArgs, DensityChoice, IntegratorChoice};
use crate::core::{DiffusionHydrostatic, LeavePolicy, Shifting, SolverConfig};
use crate::runner::Runner;

/// Level and pressure probes.
#[derive(Debug, Clone, clap::Args)]
pub struct ProbeArgs {
    /// x positions (m) of level probes, comma-separated.
    #[arg(long, allow_hyphen_values = true, value_name = "X,..", value_delimiter = ',', value_parser = finite)]
    pub level_probe: Vec<f64>,
    /// Points x:y (m) of pressure probes, ';'-separated.
    #[arg(long, allow_hyphen_values = true, value_name = "X:Y;..", value_delimiter = ';', value_parser = point)]
    pub pressure_probe: Vec<Vec<f64>>,
}

/// The numerical terms a wave scene's error budget switches
/// (`wave_flume`, `periodic_wave`); each left out keeps the scene's own.
#[derive(Debug, Clone, clap::Args)]
pub struct WaveArgs {
    /// Artificial viscosity α (the flume's 0, the periodic wave's 0.01).
    #[arg(long, value_parser = non_negative)]
    pub alpha: Option<f64>,
    /// The water's dynamic viscosity μ (Pa·s; 10⁻³).
    #[arg(long, value_parser = positive)]
    pub viscosity: Option<f64>,
    /// Speed of sound over √(g h) (10).
    #[arg(long, value_parser = positive)]
    pub sound_factor: Option<f64>,
    /// Smoothing length over Δx (1.5).
    #[arg(long, value_parser = positive)]
    pub smoothing_factor: Option<f64>,
    /// Courant number (the solver's default).
    #[arg(long, value_parser = positive)]
    pub cfl: Option<f64>,
    /// δ-SPH coefficient (0.1; 0 turns it off).
    #[arg(long, value_parser = non_negative)]
    pub delta: Option<f64>,
    /// Fickian particle shifting (its defaults).
    #[arg(long)]
    pub shifting: bool,
}

impl WaveArgs {
    /// Sets α, the Courant number, δ and shifting where given.
    pub fn apply(&self, config: &mut SolverConfig) {
        if let Some(a) = self.alpha {
            config.artificial_viscosity = a;
        }
        if let Some(c) = self.cfl {
            config.cfl = c;
        }
        if let Some(d) = self.delta {
            config.density_diffusion = (d > 0.0).then_some(d);
        }
        if self.shifting {
            config.shifting = Some(Shifting::default());
        }
    }
}

/// What covers a mobile bed, and its material (`dam_break_bed`).
#[derive(Debug, Clone, clap::Args)]
pub struct BedArgs {
    /// What covers the bed: PEO, frictional sand, or the study's Bingham sand.
    #[arg(long = "bed", default_value = "peo", value_parser = ["peo", "sediment", "bingham"])]
    pub kind: String,
    /// Sediment bed density / water density [saturated sand: 0.53 x 2.683 + 0.47].
    #[arg(long, allow_hyphen_values = true, default_value_t = (0.53 * 2683.0 + 0.47 * 1000.0) / 1000.0, value_parser = positive)]
    pub density_ratio: f64,
    /// Frictional bed: friction angle φ (degrees).
    #[arg(long, allow_hyphen_values = true, default_value_t = 30.0, value_parser = non_negative)]
    pub friction_angle: f64,
    /// Bingham bed: yield stress (Pa).
    #[arg(long, allow_hyphen_values = true, default_value_t = 5.0, value_parser = non_negative)]
    pub yield_stress: f64,
    /// Bed plastic viscosity (Bingham μ, frictional K; Pa s).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.1, value_parser = positive)]
    pub bed_viscosity: f64,
    /// Regularisation: unyielded viscosity α μ (Bingham), cap α K (frictional).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1000.0, value_parser = positive)]
    pub alpha: f64,
}

impl ProbeArgs {
    /// Puts the probes on `runner`.
    pub fn apply(&self, runner: &mut Runner) {
        runner.level_probes = self.level_probe.clone();
        runner.pressure_probes = self.pressure_probe.clone();
    }
}

impl BedArgs {
    /// The bed: `sediment` the frictional sand (Papanastasiou m = 100 s,
    /// cap α K), `bingham` the study's constant-yield bed.
    pub fn bed(&self) -> crate::scenes::BedKind {
        use crate::scenes::BedKind;
        let (density, mu) = (1000.0 * self.density_ratio, self.bed_viscosity);
        match self.kind.as_str() {
            "bingham" => BedKind::Sediment {
                density,
                yield_stress: self.yield_stress,
                viscosity: mu,
                alpha: self.alpha,
            },
            "sediment" => BedKind::Granular {
                density,
                friction_deg: self.friction_angle,
                cohesion: 0.0,
                consistency: mu,
                exponent: 100.0,
                viscosity_cap: self.alpha * mu,
            },
            _ => BedKind::Peo,
        }
    }
}

/// The dam-break column (`dam_break`): Martin & Moyce's, or with
/// `--preset dualsphysics-val2d` DualSPHysics' 2-D case.
#[derive(Debug, Clone, clap::Args)]
pub struct ColumnArgs {
    /// dualsphysics-val2d: 1 m x 2 m column in a 4 m x 3 m tank, dx 0.01, Verlet.
    #[arg(long, value_parser = ["dualsphysics-val2d"])]
    pub preset: Option<String>,
    /// Column width a (m) [0.05715; preset 1].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub column_width: Option<f64>,
    /// Column height (m) [2 a].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub column_height: Option<f64>,
    /// Tank length (m) [6a; preset 4].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub tank_length: Option<f64>,
    /// Smoothing length / dx [1.5; preset sqrt 2].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub h_factor: Option<f64>,
    /// Integrator [symplectic; preset verlet].
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorChoice>,
    /// Density treatment.
    #[arg(long, value_enum, default_value = "delta")]
    pub density: DensityChoice,
    /// Artificial viscosity α.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.02, value_parser = non_negative)]
    pub alpha: f64,
    /// Water's dynamic viscosity (Pa s) [1e-3; preset 0, α only, as DualSPHysics' case].
    #[arg(long, allow_hyphen_values = true, value_parser = non_negative)]
    pub viscosity: Option<f64>,
    /// Speed of sound c0 (m/s) [10 sqrt(2 g H); preset 20 sqrt(g H)].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub sound_speed: Option<f64>,
}

/// The column, tank and numerics [`ColumnArgs`] chose (lengths in m).
#[derive(Debug, Clone)]
pub struct ColumnRun {
    /// The DualSPHysics preset is on.
    pub preset: bool,
    /// Column width a.
    pub a: f64,
    /// Column height H.
    pub height: f64,
    /// Tank length.
    pub tank: f64,
    /// Tank height: 3 m with the preset, else 2 H.
    pub tank_height: f64,
    /// Particle spacing Δx.
    pub dx: f64,
    /// Simulated time (s).
    pub t_end: f64,
    /// Smoothing length h.
    pub h: f64,
    /// Speed of sound c0 (m/s).
    pub c0: f64,
    /// Water's dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// The solver's settings (CFL 0.2).
    pub config: SolverConfig,
}

impl ColumnArgs {
    /// The run the options (and `common`'s `--dx`, `--t-end`, `--quick`,
    /// `--f32`, `--boundary`) choose; the preset's values where an option
    /// is not given.
    pub fn resolve(&self, common: &CommonArgs) -> ColumnRun {
        let dsph = self.preset.is_some();
        let pick =
            |v: Option<f64>, preset: f64, own: f64| v.unwrap_or(if dsph { preset } else { own });
        let (a, g) = (pick(self.column_width, 1.0, 0.05715), 9.81);
        let height = self.column_height.unwrap_or(2.0 * a);
        let dx = pick(common.dx, 0.01, common.dx_or(a / 40.0, a / 12.0));
        let integrator = self.integrator.unwrap_or(if dsph {
            IntegratorChoice::Verlet
        } else {
            IntegratorChoice::Symplectic
        });
        ColumnRun {
            preset: dsph,
            a,
            height,
            tank: pick(self.tank_length, 4.0, 6.0 * a),
            tank_height: if dsph { 3.0 } else { 2.0 * height },
            dx,
            t_end: pick(common.t_end, 0.5, common.t_end_or(0.2, 0.06)),
            h: pick(self.h_factor, 2f64.sqrt(), 1.5) * dx,
            c0: pick(
                self.sound_speed,
                20.0 * (g * height).sqrt(),
                10.0 * (2.0 * g * height).sqrt(),
            ),
            viscosity: pick(self.viscosity, 0.0, 1e-3),
            config: common.config(SolverConfig {
                integrator: integrator.integrator(),
                cfl: 0.2,
                artificial_viscosity: self.alpha,
                density_diffusion: self.density.diffusion(),
                // DualSPHysics' δ-SPH is linearised at rest.
                diffusion_hydrostatic: if dsph {
                    DiffusionHydrostatic::Linear
                } else {
                    DiffusionHydrostatic::Local
                },
                // The preset removes leaving particles without a limit, as
                // DualSPHysics' PartsOutMax = 1, and takes the peer's time
                // step, signal speed at least 10 |v|max (docs/long_runs.md,
                // "Verlet").
                leave_domain: if dsph {
                    LeavePolicy::Remove {
                        max_removed_fraction: 1.0,
                    }
                } else {
                    LeavePolicy::default()
                },
                time_step_speed_factor: dsph.then_some(10.0),
                ..SolverConfig::default()
            }),
        }
    }
}
