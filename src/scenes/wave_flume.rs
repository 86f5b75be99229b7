//! A 2-D wave flume: a piston or flap paddle at `x = 0` makes regular waves
//! of height `H` and period `T` in still water of depth `h` (linear
//! wave-maker theory, `core::WaveMakerTheory`), a damping zone over the far
//! end takes them out, and level gauges along the flume measure them
//! against the height asked for.

use super::wave_analysis::{first_harmonic, goda_suzuki, Reflection, SeparationError};
use crate::core::{
    BoundaryModel, DampingZone, FlapWaveMaker, GradientCorrection, Material, PistonWaveMaker,
    Scene, SceneBuilder, Solver, SolverConfig, WaveMakerTheory, WaveOrder,
};
use crate::eos::Tait;
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use nalgebra::Vector2;

/// The solver of a [`WaveFlume`].
pub type FlumeSolver = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

/// The paddle of a [`WaveFlume`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Paddle {
    /// A piston, first order (Biesel).
    Piston,
    /// A piston with Madsen's second-order correction.
    PistonSecondOrder,
    /// A flap hinged at the bed (first order).
    Flap,
}

impl Paddle {
    /// Parses `piston`, `piston2` or `flap`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "piston" => Some(Self::Piston),
            "piston2" => Some(Self::PistonSecondOrder),
            "flap" => Some(Self::Flap),
            _ => None,
        }
    }
}

/// A flume of still-water depth `h`, a paddle at `x = 0` (three wall
/// layers behind `x = 0`, from the bed to `h + 4H`), the bed and an end wall
/// at `x = length` (three layers), open above, and a damping zone over the
/// last `damping_length` before the end wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveFlume {
    /// Still-water depth h (m).
    pub depth: f64,
    /// Wave height H asked for (m).
    pub height: f64,
    /// Wave period T (s).
    pub period: f64,
    /// From the paddle to the end wall, in wavelengths.
    pub length_waves: f64,
    /// The damping zone's length, in wavelengths (0: none).
    pub damping_waves: f64,
    /// The paddle.
    pub paddle: Paddle,
    /// Particles over the depth (Δx = h/rows).
    pub rows: usize,
    /// Ramp of the paddle, in periods.
    pub ramp_periods: f64,
    /// The wall model.
    pub boundary: BoundaryModel,
    /// The water's dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Speed of sound over the shallow-water celerity, c0 / √(g h).
    pub sound_factor: f64,
    /// Smoothing length over the spacing, h / Δx.
    pub smoothing_factor: f64,
}

/// Gravity (m/s²).
const G: f64 = 9.81;

impl WaveFlume {
    /// The default flume: h = 0.3 m, H = 0.05 m, T = 1.2 s (a wavelength of
    /// 1.770 m, kh = 1.065, H/L = 0.028), 4 wavelengths to the end wall of
    /// which the last 1.5 damp, 20 particles over the depth.
    pub fn new(paddle: Paddle) -> Self {
        Self {
            depth: 0.3,
            height: 0.05,
            period: 1.2,
            length_waves: 4.0,
            damping_waves: 1.5,
            paddle,
            rows: 20,
            ramp_periods: 2.0,
            boundary: BoundaryModel::Dbc,
            viscosity: 1e-3,
            sound_factor: 10.0,
            smoothing_factor: 1.5,
        }
    }

    /// Particle spacing Δx (m).
    pub fn dx(&self) -> f64 {
        self.depth / self.rows as f64
    }

    /// The wave asked for.
    pub fn theory(&self) -> WaveMakerTheory {
        WaveMakerTheory::new(self.height, self.period, self.depth, G)
    }

    /// From the paddle to the end wall (m).
    pub fn length(&self) -> f64 {
        self.length_waves * self.theory().wavelength()
    }

    /// Where the damping zone begins (m).
    pub fn damping_start(&self) -> f64 {
        self.length() - self.damping_waves * self.theory().wavelength()
    }

    /// Speed of sound c0 = [`sound_factor`](Self::sound_factor) √(g h)
    /// (10 √(g h) by default, m/s).
    pub fn c0(&self) -> f64 {
        self.sound_factor * (G * self.depth).sqrt()
    }

    /// The level gauges (x, m): at 0.5, 1 and 1.5 wavelengths from the
    /// paddle, before the damping zone.
    pub fn gauges(&self) -> Vec<f64> {
        let l = self.theory().wavelength();
        [0.5, 1.0, 1.5]
            .into_iter()
            .map(|k| k * l)
            .filter(|&x| x < self.damping_start().max(0.0) || self.damping_waves == 0.0)
            .collect()
    }

    /// The two gauges (x, m) that separate the incident and reflected waves
    /// ([`goda_suzuki`]): at 1 and 1.25 wavelengths, a quarter wavelength
    /// apart (the middle of Goda and Suzuki's range).
    pub fn reflection_gauges(&self) -> [f64; 2] {
        let l = self.theory().wavelength();
        [l, 1.25 * l]
    }

    /// The window (s) over which the reflection is measured: from the time
    /// the fully ramped train, reflected at the end wall, is back at the
    /// first reflection gauge (the ramp, two periods, then travel at the
    /// group velocity to the second gauge, to the end wall and back), to
    /// `t_end`. Empty (`t0 = t_end`) when the run ends before.
    pub fn reflection_window(&self, t_end: f64) -> (f64, f64) {
        let [x1, x2] = self.reflection_gauges();
        let (t_arrival, _) = self.steady_window(x2, f64::INFINITY);
        let t0 = t_arrival + 2.0 * (self.length() - x1) / self.group_velocity();
        (t0.min(t_end), t_end)
    }

    /// Group velocity c_g = c (1 + 2kh / sinh 2kh) / 2 (m/s).
    pub fn group_velocity(&self) -> f64 {
        let th = self.theory();
        let kh = th.wavenumber() * self.depth;
        let c = th.wavelength() / self.period;
        0.5 * c * (1.0 + 2.0 * kh / (2.0 * kh).sinh())
    }

    /// The scene (water, 1000 kg/m³, of viscosity [`viscosity`](Self::viscosity)).
    pub fn build(&self) -> Result<Scene<2, Tait, Newtonian>, Box<dyn std::error::Error>> {
        let (dx, h, big_h) = (self.dx(), self.depth, self.height);
        let theory = self.theory();
        let stroke = match self.paddle {
            Paddle::Flap => theory.height / theory.flap_ratio(),
            _ => theory.height / theory.piston_ratio(),
        };
        let l = self.length();
        let wall = 3.0 * dx;
        let top = h + 4.0 * big_h;
        let m = 4.0 * dx;
        let mut b = SceneBuilder::<2, Tait, Newtonian>::new(
            dx,
            [-wall - stroke - m, -wall - m],
            [l + wall + m, top + 2.0 * big_h],
        )?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, self.c0())?,
            Newtonian::new(self.viscosity)?,
        ))?;
        b.fill_box("water", water, [0.0, 0.0], [l, h])?;
        // The bed from under the paddle's farthest back position to the end
        // wall, and the end wall.
        let back = -wall - stroke;
        let bed_lo = [dx * (back / dx).floor(), -wall];
        b.add_wall_box("bed", water, bed_lo, [l + wall, 0.0])?;
        b.add_wall_box("end wall", water, [l, 0.0], [l + wall, top])?;
        let motion = match self.paddle {
            Paddle::Piston | Paddle::PistonSecondOrder => {
                let mut p = PistonWaveMaker::new(theory);
                p.ramp_periods = self.ramp_periods;
                if self.paddle == Paddle::PistonSecondOrder {
                    p.order = WaveOrder::Second;
                }
                b.add_motion("paddle", p)?
            }
            Paddle::Flap => {
                let mut f = FlapWaveMaker::new(theory, Vector2::new(0.0, 0.0));
                f.ramp_periods = self.ramp_periods;
                b.add_motion("paddle", f)?
            }
        };
        b.add_moving_box("paddle", water, [-wall, 0.0], [0.0, top], motion)?;
        Ok(b.build()?)
    }

    /// The numerics: Symplectic, δ-SPH 0.1, the kernel-gradient-corrected
    /// pressure term and no artificial viscosity (α = 0), the damping zone
    /// at the relaxation rate 2ω over the zone's far end.
    ///
    /// Why KGC and α = 0 (the error budget of `docs/driven_flows.md`, by
    /// the periodic wave of [`PeriodicWave`](super::PeriodicWave)): with
    /// the solver's defaults the wave loses 4 % of its amplitude per period
    /// at h/10. Half is α = 0.01, which damps it as water of kinematic
    /// viscosity `α h c0/8` would (first order in Δx); the other half, 2 %
    /// per period at every resolution, is the uncorrected pressure
    /// gradient's error, which the correction removes.
    pub fn config(&self) -> SolverConfig {
        SolverConfig {
            density_diffusion: Some(0.1),
            artificial_viscosity: 0.0,
            gradient_correction: Some(GradientCorrection::default()),
            boundary: self.boundary,
            damping: (self.damping_waves > 0.0).then(|| DampingZone {
                axis: 0,
                start: self.damping_start(),
                end: self.length(),
                rate: 2.0 * self.theory().angular_frequency(),
            }),
            ..SolverConfig::default()
        }
    }

    /// The solver, h = [`smoothing_factor`](Self::smoothing_factor) Δx (1.5 Δx by default).
    pub fn solver(
        &self,
        threads: Option<usize>,
    ) -> Result<FlumeSolver, Box<dyn std::error::Error>> {
        let kernel = WendlandC2::new(self.smoothing_factor * self.dx())?;
        let config = SolverConfig {
            threads,
            ..self.config()
        };
        Ok(Solver::new(self.build()?, kernel, config)?)
    }
}

/// A finished flume run: the solver and each gauge's level series
/// `(t, η)` (η the level above the bed, m).
pub struct FlumeRun {
    /// The solver at the end.
    pub solver: FlumeSolver,
    /// The gauges' positions (m).
    pub gauges: Vec<f64>,
    /// The level series of each gauge, sampled every T/40.
    pub levels: Vec<Vec<(f64, f64)>>,
    /// The level series of the two reflection gauges
    /// ([`WaveFlume::reflection_gauges`]), sampled with the others.
    pub reflection_levels: [Vec<(f64, f64)>; 2],
}

impl FlumeRun {
    /// The incident and reflected waves at the reflection gauges over
    /// `[t0, t1]` (s), by Goda and Suzuki's two-gauge separation of the
    /// component at the paddle's frequency; `None` when the window holds
    /// less than half a period.
    pub fn reflection(
        &self,
        flume: &WaveFlume,
        t0: f64,
        t1: f64,
    ) -> Result<Option<Reflection>, SeparationError> {
        let th = flume.theory();
        let omega = th.angular_frequency();
        let [x1, x2] = flume.reflection_gauges();
        let z = |s: &[(f64, f64)]| first_harmonic(s, omega, t0, t1);
        match (z(&self.reflection_levels[0]), z(&self.reflection_levels[1])) {
            (Some(z1), Some(z2)) => goda_suzuki(z1, z2, th.wavenumber(), x2 - x1).map(Some),
            _ => Ok(None),
        }
    }
}

impl WaveFlume {
    /// Runs to `t_end` (s), sampling the gauges every T/40.
    pub fn run(
        &self,
        t_end: f64,
        threads: Option<usize>,
    ) -> Result<FlumeRun, Box<dyn std::error::Error>> {
        self.run_with(self.config(), t_end, threads)
    }

    /// [`run`](Self::run) with the numerics `config` instead of
    /// [`config`](Self::config)'s (an error budget switches them one by one).
    pub fn run_with(
        &self,
        config: SolverConfig,
        t_end: f64,
        threads: Option<usize>,
    ) -> Result<FlumeRun, Box<dyn std::error::Error>> {
        let kernel = WendlandC2::new(self.smoothing_factor * self.dx())?;
        let config = SolverConfig { threads, ..config };
        let mut solver = Solver::new(self.build()?, kernel, config)?;
        let gauges = self.gauges();
        let mut levels = vec![Vec::new(); gauges.len()];
        let pair = self.reflection_gauges();
        let mut reflection_levels = [Vec::new(), Vec::new()];
        let every = self.period / 40.0;
        let mut next = 0.0;
        solver.run_until(t_end, |s| {
            if s.time() >= next {
                for (series, &x) in levels.iter_mut().zip(&gauges) {
                    series.push((s.time(), s.level_at(x)));
                }
                for (series, &x) in reflection_levels.iter_mut().zip(&pair) {
                    series.push((s.time(), s.level_at(x)));
                }
                next += every;
            }
        })?;
        Ok(FlumeRun {
            solver,
            gauges,
            levels,
            reflection_levels,
        })
    }

    /// The window (s) of the waves measured at `x` (m): from the arrival
    /// of the front of the fully ramped train (the ramp, then travel at the
    /// group velocity, plus two periods) to `t_end`.
    pub fn steady_window(&self, x: f64, t_end: f64) -> (f64, f64) {
        let t0 = (self.ramp_periods + 2.0) * self.period + x / self.group_velocity();
        (t0.min(t_end), t_end)
    }
}
