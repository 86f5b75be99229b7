//! A linear gravity wave in a channel periodic along x, one wavelength
//! long, over a wall bed, started from linear theory (z from the bed,
//! ω² = g k tanh(kh)):
//!
//! - standing, `η = a cos(kx) sin(ωt)`: the water starts flat and
//!   hydrostatic with `u = −a ω cosh(kz)/sinh(kh) sin(kx)`,
//!   `w = a ω sinh(kz)/sinh(kh) cos(kx)`;
//! - progressive, `η = a cos(kx − ωt)`: each lattice column is stretched
//!   to the surface `h + a cos(kx)` (its particles' volumes and masses
//!   with it), hydrostatic under it, with `u = a ω cosh(kz)/sinh(kh)
//!   cos(kx)`, `w = a ω sinh(kz)/sinh(kh) sin(kx)`.
//!
//! Water's own viscosity damps the amplitude as `e^{−2νk² t}` (3·10⁻⁵ per
//! period here), so what the run loses per period is the scheme's
//! numerical dissipation of a gravity wave: no paddle, no damping zone, no
//! side walls and no gauge window between it and the measurement. It is
//! the error budget of the wave flume's height loss
//! (`docs/driven_flows.md`).

use super::TaylorGreen;
use crate::core::{BoundaryModel, Material, Scene, SceneBuilder, Solver, SolverConfig};
use crate::eos::{Eos, Tait};
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;

/// The solver of a [`PeriodicWave`].
pub type PeriodicWaveSolver = Solver<WendlandC2<2>, Tait, Newtonian, 2>;

/// Gravity (m/s²).
const G: f64 = 9.81;

/// Standing or progressive ([`PeriodicWave::form`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveForm {
    /// `η = a cos(kx) sin(ωt)`, started flat.
    Standing,
    /// `η = a cos(kx − ωt)`, travelling along +x.
    Progressive,
}

/// A wave of amplitude `a` in water `depth` deep, one wavelength
/// `wavelength` long and periodic along x, over a bed of three wall layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicWave {
    /// Standing or progressive.
    pub form: WaveForm,
    /// Still-water depth h (m).
    pub depth: f64,
    /// Wavelength L, the period of the channel (m).
    pub wavelength: f64,
    /// Amplitude a of the standing wave (m): the surface at an antinode
    /// swings between `h − a` and `h + a`.
    pub amplitude: f64,
    /// Particles over the depth (Δx = h/rows).
    pub rows: usize,
    /// The wall model of the bed.
    pub boundary: BoundaryModel,
    /// The water's dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
    /// Speed of sound over the shallow-water celerity, c0 / √(g h).
    pub sound_factor: f64,
    /// Smoothing length over the spacing, h / Δx.
    pub smoothing_factor: f64,
}

impl PeriodicWave {
    /// The wave flume's wave as a standing wave: h = 0.3 m, L = 1.770 m
    /// (T = 1.2 s, kh = 1.065), a = 0.025 m (the flume's H/2), 10 rows,
    /// DBC, μ = 10⁻³ Pa·s, c0 = 10 √(g h), h = 1.5 Δx.
    pub fn new() -> Self {
        Self {
            form: WaveForm::Standing,
            depth: 0.3,
            wavelength: 1.770_156,
            amplitude: 0.025,
            rows: 10,
            boundary: BoundaryModel::Dbc,
            viscosity: 1e-3,
            sound_factor: 10.0,
            smoothing_factor: 1.5,
        }
    }

    /// Particle spacing Δx (m): the depth over the rows, adjusted so that
    /// a whole number of columns fills the wavelength.
    pub fn dx(&self) -> f64 {
        let dx = self.depth / self.rows as f64;
        self.wavelength / (self.wavelength / dx).round()
    }

    /// Wavenumber k = 2π/L (1/m).
    pub fn wavenumber(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.wavelength
    }

    /// Angular frequency ω = √(g k tanh(kh)) (rad/s).
    pub fn angular_frequency(&self) -> f64 {
        let k = self.wavenumber();
        (G * k * (k * self.depth).tanh()).sqrt()
    }

    /// Period T = 2π/ω (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.angular_frequency()
    }

    /// Speed of sound c0 = [`sound_factor`](Self::sound_factor) √(g h) (m/s).
    pub fn c0(&self) -> f64 {
        self.sound_factor * (G * self.depth).sqrt()
    }

    /// The velocity of the wave at `t = 0` at `(x, z)`, z from the bed
    /// (m/s).
    pub fn velocity(&self, x: f64, z: f64) -> [f64; 2] {
        let (k, w, a, h) = (
            self.wavenumber(),
            self.angular_frequency(),
            self.amplitude,
            self.depth,
        );
        let s = (k * h).sinh();
        let (ch, sh) = ((k * z).cosh() / s, (k * z).sinh() / s);
        match self.form {
            WaveForm::Standing => [-a * w * ch * (k * x).sin(), a * w * sh * (k * x).cos()],
            WaveForm::Progressive => [a * w * ch * (k * x).cos(), a * w * sh * (k * x).sin()],
        }
    }

    /// The surface at `t = 0` above the bed (m).
    pub fn surface(&self, x: f64) -> f64 {
        match self.form {
            WaveForm::Standing => self.depth,
            WaveForm::Progressive => self.depth + self.amplitude * (self.wavenumber() * x).cos(),
        }
    }

    /// The scene: water (1000 kg/m³) from the bed to
    /// [`surface`](Self::surface) over the period, hydrostatic, moving with
    /// [`velocity`](Self::velocity).
    pub fn build(&self) -> Result<Scene<2, Tait, Newtonian>, Box<dyn std::error::Error>> {
        let (dx, h, l) = (self.dx(), self.depth, self.wavelength);
        let wall = 3.0 * dx;
        let mut b = SceneBuilder::<2, Tait, Newtonian>::new(
            dx,
            [0.0, -wall - 4.0 * dx],
            [l, h + 6.0 * self.amplitude + 4.0 * dx],
        )?;
        b.periodic([true, false]);
        let eos = Tait::new(1000.0, self.c0())?;
        let water = b.add_material(Material::new("water", eos, Newtonian::new(self.viscosity)?))?;
        b.fill_box("water", water, [0.0, 0.0], [l, h])?;
        b.add_wall_box("bed", water, [0.0, -wall], [l, 0.0])?;
        let mut scene = b.build()?;
        let p = &mut scene.particles;
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                let x = p.position[i][0];
                let top = self.surface(x);
                if self.form == WaveForm::Progressive {
                    // The column stretched to its surface: z and the volume
                    // scale by top/h (the tiled mass `ρ Δx² top/h`),
                    // hydrostatic under it.
                    let stretch = top / h;
                    let z = p.position[i][1] * stretch;
                    p.position[i][1] = z;
                    let rho = eos.density(1000.0 * G * (top - z), 0.0)?;
                    p.density[i] = rho;
                    p.density_prev[i] = rho;
                    p.mass[i] = rho * dx * dx * stretch;
                }
                let v = self.velocity(x, p.position[i][1]);
                p.velocity[i] = v.into();
                p.velocity_prev[i] = p.velocity[i];
            }
        }
        Ok(scene)
    }

    /// The numerics of the wave flume: Symplectic, δ-SPH 0.1, α = 0.01.
    pub fn config(&self) -> SolverConfig {
        SolverConfig {
            density_diffusion: Some(0.1),
            boundary: self.boundary,
            ..SolverConfig::default()
        }
    }

    /// Runs `config` to `t_end` (s), sampling every T/40 the kinetic energy
    /// of the water and the level at the antinode `x = L/2`.
    pub fn run_with(
        &self,
        config: SolverConfig,
        t_end: f64,
        threads: Option<usize>,
    ) -> Result<PeriodicWaveRun, Box<dyn std::error::Error>> {
        let kernel = WendlandC2::new(self.smoothing_factor * self.dx())?;
        let config = SolverConfig { threads, ..config };
        let mut solver = Solver::new(self.build()?, kernel, config)?;
        let every = self.period() / 40.0;
        let mut samples = Vec::new();
        let mut next = 0.0;
        let x = 0.5 * self.wavelength;
        solver.run_until(t_end, |s| {
            if s.time() >= next {
                samples.push(WaveSample {
                    time: s.time(),
                    kinetic: TaylorGreen::kinetic_energy(s),
                    level: s.level_at(x),
                });
                next += every;
            }
        })?;
        Ok(PeriodicWaveRun {
            solver,
            samples,
            period: self.period(),
            depth: self.depth,
        })
    }
}

impl Default for PeriodicWave {
    fn default() -> Self {
        Self::new()
    }
}

/// One sample of a [`PeriodicWaveRun`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveSample {
    /// Time (s).
    pub time: f64,
    /// Kinetic energy of the water (J/m).
    pub kinetic: f64,
    /// Level at the antinode above the bed (m).
    pub level: f64,
}

/// A finished [`PeriodicWave`] run.
pub struct PeriodicWaveRun {
    /// The solver at the end.
    pub solver: PeriodicWaveSolver,
    /// Samples every T/40.
    pub samples: Vec<WaveSample>,
    /// The linear period T (s).
    pub period: f64,
    /// The still-water depth (m).
    pub depth: f64,
}

impl PeriodicWaveRun {
    /// The largest `value` of the samples in each half-period window
    /// `[c − T/4, c + T/4)`, `c = (n + shift) T/2` for `n = 0, 1, …`
    /// (whole windows only): `(t, value)` at the largest.
    fn half_period_peaks(&self, shift: f64, value: impl Fn(&WaveSample) -> f64) -> Vec<(f64, f64)> {
        let half = 0.5 * self.period;
        let end = self.samples.last().map_or(0.0, |s| s.time);
        let mut peaks = Vec::new();
        let mut n = 0;
        loop {
            let c = (n as f64 + shift) * half;
            let (lo, hi) = (c - 0.5 * half, c + 0.5 * half);
            if hi > end {
                return peaks;
            }
            let best = self
                .samples
                .iter()
                .filter(|s| s.time >= lo && s.time < hi)
                .map(|s| (s.time, value(s)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            peaks.extend(best);
            n += 1;
        }
    }

    /// The amplitude of each half period `n = 1, 2, …`: the square root of
    /// the largest kinetic energy within `T/4` of `nT/2` (where the
    /// standing wave's velocity peaks), relative to its value at `n = 1`;
    /// `(t_n, ratio)`.
    pub fn kinetic_amplitudes(&self) -> Vec<(f64, f64)> {
        let peaks = self.half_period_peaks(1.0, |s| s.kinetic.sqrt());
        let first = peaks.first().map_or(1.0, |p| p.1);
        peaks.into_iter().map(|(t, a)| (t, a / first)).collect()
    }

    /// The level's swing at the antinode in each half period, within `T/4`
    /// of `(n + ½) T/2`, `n = 0, 1, …` (the standing wave's surface is at
    /// its extremes at odd quarter periods): the largest `|η − h|` in it;
    /// `(t_n, |η − h|)` in metres.
    pub fn level_amplitudes(&self) -> Vec<(f64, f64)> {
        self.half_period_peaks(0.5, |s| (s.level - self.depth).abs())
    }

    /// Per whole period `[nT, (n+1)T)`, `n = 1, 2, …` (the first period,
    /// with the start's transient, left out): the square root of the mean
    /// kinetic energy relative to that of `n = 1`, and the level's range at
    /// `x = L/2` (m), at the period's middle `(t, √E/√E_1, H)`. Either form's
    /// amplitude, standing or progressive.
    pub fn per_period(&self) -> Vec<(f64, f64, f64)> {
        let t = self.period;
        let end = self.samples.last().map_or(0.0, |s| s.time);
        let mut out = Vec::new();
        let mut n = 1;
        while (n + 1) as f64 * t <= end {
            let (lo, hi) = (n as f64 * t, (n + 1) as f64 * t);
            let window: Vec<&WaveSample> = self
                .samples
                .iter()
                .filter(|s| s.time >= lo && s.time < hi)
                .collect();
            if !window.is_empty() {
                let ke = window.iter().map(|s| s.kinetic).sum::<f64>() / window.len() as f64;
                let (mn, mx) = window
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                        (a.min(s.level), b.max(s.level))
                    });
                out.push((0.5 * (lo + hi), ke.sqrt(), mx - mn));
            }
            n += 1;
        }
        let first = out.first().map_or(1.0, |p| p.1);
        out.into_iter().map(|(t, a, h)| (t, a / first, h)).collect()
    }

    /// The loss of amplitude per period, `1 − e^{−γT}`, from a least-squares
    /// fit of `ln a = c − γ t` to the `(t, a)` peaks; `None` for fewer than
    /// two.
    pub fn loss_per_period(&self, peaks: &[(f64, f64)]) -> Option<f64> {
        if peaks.len() < 2 {
            return None;
        }
        let n = peaks.len() as f64;
        let (st, sy) = peaks
            .iter()
            .fold((0.0, 0.0), |(a, b), &(t, y)| (a + t, b + y.ln()));
        let (mt, my) = (st / n, sy / n);
        let (num, den) = peaks.iter().fold((0.0, 0.0), |(a, b), &(t, y)| {
            (a + (t - mt) * (y.ln() - my), b + (t - mt) * (t - mt))
        });
        let gamma = -num / den;
        Some(1.0 - (-gamma * self.period).exp())
    }
}
