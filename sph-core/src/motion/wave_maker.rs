//! Piston and flap wave makers driven by linear wave-maker theory.
//!
//! For a regular wave of height `H` (m) and period `T` (s) in still water
//! of depth `h` (m), the wavenumber `k` solves the linear dispersion
//! relation `ω² = g k tanh(k h)`, `ω = 2π/T`, and Biesel's transfer
//! functions give the paddle stroke `S` (m, peak to peak at the still-water
//! level; Dean & Dalrymple 1991, §6.3):
//!
//! ```text
//! piston:  H/S = m₁ = 2 (cosh 2kh − 1) / (sinh 2kh + 2kh)
//! flap:    H/S = 4 (sinh kh / kh) (kh sinh kh − cosh kh + 1) / (sinh 2kh + 2kh)
//!          (hinged at the bed)
//! ```
//!
//! The piston moves `X(t) = r(t) [S/2 sin ωt + a₂ sin 2ωt]`; with the
//! second-order correction of Madsen (1971, J. Geophys. Res. 76:8672–8683),
//! which cancels the spurious free second harmonic a purely sinusoidal
//! paddle radiates, `a₂ = H²/(32 h) (3 cosh kh / sinh³ kh − 2/m₁)`; at first
//! order `a₂ = 0`. The flap turns about its hinge by `θ = atan(X/h)`, so that
//! its face at the still-water level follows `X(t)` (first order only). The
//! ramp `r(t) = (1 − cos(π t/T_r))/2` for `t < T_r = n T` (then 1) starts the
//! paddle smoothly from rest over `n` periods.

use super::{check_finite, require, rotation_matrix, skew, Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;
use std::f64::consts::{PI, TAU};

/// The regular wave a wave maker is asked for, and the linear theory that
/// gives its wavenumber and the paddle's stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveMakerTheory {
    /// Wave height `H` (m, crest to trough).
    pub height: f64,
    /// Wave period `T` (s).
    pub period: f64,
    /// Still-water depth `h` at the paddle (m).
    pub depth: f64,
    /// Gravity `g` (m/s²).
    pub gravity: f64,
}

/// The order of the paddle signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveOrder {
    /// A sinusoidal stroke (Biesel).
    First,
    /// The piston's stroke with Madsen's (1971) second harmonic.
    Second,
}

impl WaveMakerTheory {
    /// A wave of `height` (m) and `period` (s) in `depth` (m) under `gravity` (m/s²).
    pub fn new(height: f64, period: f64, depth: f64, gravity: f64) -> Self {
        Self {
            height,
            period,
            depth,
            gravity,
        }
    }

    /// Angular frequency `ω = 2π/T` (rad/s).
    pub fn angular_frequency(&self) -> f64 {
        TAU / self.period
    }

    /// Wavenumber `k` (rad/m) of the linear dispersion relation, by Newton's
    /// method from the deep-water guess (converged to 1e-14 relative).
    pub fn wavenumber(&self) -> f64 {
        let (w, g, h) = (self.angular_frequency(), self.gravity, self.depth);
        // f(k) = g k tanh(kh) − ω²; start from the larger of the deep and
        // shallow guesses (f is convex in k, so Newton descends monotonically).
        let mut k = (w * w / g).max(w / (g * h).sqrt());
        for _ in 0..100 {
            let t = (k * h).tanh();
            let f = g * k * t - w * w;
            let df = g * t + g * k * h * (1.0 - t * t);
            let dk = f / df;
            k -= dk;
            if dk.abs() <= 1e-14 * k {
                break;
            }
        }
        k
    }

    /// Wavelength `L = 2π/k` (m).
    pub fn wavelength(&self) -> f64 {
        TAU / self.wavenumber()
    }

    /// Biesel's `H/S` of a piston.
    pub fn piston_ratio(&self) -> f64 {
        let kh = self.wavenumber() * self.depth;
        2.0 * ((2.0 * kh).cosh() - 1.0) / ((2.0 * kh).sinh() + 2.0 * kh)
    }

    /// Biesel's `H/S` of a flap hinged at the bed.
    pub fn flap_ratio(&self) -> f64 {
        let kh = self.wavenumber() * self.depth;
        4.0 * (kh.sinh() / kh) * (kh * kh.sinh() - kh.cosh() + 1.0) / ((2.0 * kh).sinh() + 2.0 * kh)
    }

    /// Madsen's second-harmonic amplitude `a₂` (m) of a piston.
    pub fn madsen_amplitude(&self) -> f64 {
        let kh = self.wavenumber() * self.depth;
        let m1 = self.piston_ratio();
        self.height * self.height / (32.0 * self.depth)
            * (3.0 * kh.cosh() / kh.sinh().powi(3) - 2.0 / m1)
    }

    fn check(&self) -> Result<(), SceneError> {
        for (name, v) in [
            ("wave_maker.height", self.height),
            ("wave_maker.period", self.period),
            ("wave_maker.depth", self.depth),
            ("wave_maker.gravity", self.gravity),
        ] {
            require(v.is_finite() && v > 0.0, name, "positive and finite", v)?;
        }
        // A wave steeper than the Miche limit H/L = 0.142 tanh(kh) breaks
        // at the paddle; linear theory does not describe it.
        let kh = self.wavenumber() * self.depth;
        let limit = 0.142 * kh.tanh() * self.wavelength();
        require(
            self.height < limit,
            "wave_maker.height",
            "below the breaking limit 0.142 L tanh(kh) of the wave (m)",
            self.height,
        )
    }
}

/// The paddle signal `X(τ)` (m) and its rate (m/s): the ramp times the
/// first- and second-harmonic strokes.
fn signal(a1: f64, a2: f64, w: f64, ramp: f64, tau: f64) -> (f64, f64) {
    let (s1, c1) = (w * tau).sin_cos();
    let (s2, c2) = (2.0 * w * tau).sin_cos();
    let x = a1 * s1 + a2 * s2;
    let dx = w * (a1 * c1 + 2.0 * a2 * c2);
    if tau < ramp {
        let r = 0.5 * (1.0 - (PI * tau / ramp).cos());
        let dr = 0.5 * PI / ramp * (PI * tau / ramp).sin();
        (r * x, dr * x + r * dx)
    } else {
        (x, dx)
    }
}

/// The paddle signal of a wave maker started at `start` (s) and ramped
/// over `ramp_periods` periods, at `t` (s): at rest before the start.
fn paddle_signal(
    theory: &WaveMakerTheory,
    start: f64,
    ramp_periods: f64,
    (a1, a2): (f64, f64),
    t: f64,
) -> (f64, f64) {
    let tau = t - start;
    if tau <= 0.0 {
        return (0.0, 0.0);
    }
    let ramp = ramp_periods * theory.period;
    signal(a1, a2, theory.angular_frequency(), ramp, tau)
}

/// The checks both paddles share: the wave, the start and the ramp.
fn check_paddle(theory: &WaveMakerTheory, start: f64, ramp_periods: f64) -> Result<(), SceneError> {
    theory.check()?;
    check_finite("wave_maker.start", "finite (s)", [start])?;
    require(
        ramp_periods.is_finite() && ramp_periods >= 0.0,
        "wave_maker.ramp_periods",
        "finite and not negative",
        ramp_periods,
    )
}

/// A piston wave maker: a wall moving along `x` by `X(t)` (module doc) from
/// `start_time` on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PistonWaveMaker {
    /// The wave asked for.
    pub theory: WaveMakerTheory,
    /// First or second order.
    pub order: WaveOrder,
    /// Ramp length in periods `n` (0: none).
    pub ramp_periods: f64,
    /// Time the paddle starts (s).
    pub start_time: f64,
}

impl PistonWaveMaker {
    /// A first-order piston for `theory`, ramped over two periods.
    pub fn new(theory: WaveMakerTheory) -> Self {
        Self {
            theory,
            order: WaveOrder::First,
            ramp_periods: 2.0,
            start_time: 0.0,
        }
    }

    /// The stroke `S = H/m₁` (m).
    pub fn stroke(&self) -> f64 {
        self.theory.height / self.theory.piston_ratio()
    }

    /// The paddle's displacement (m) and speed (m/s) at `t` (s).
    pub fn displacement(&self, t: f64) -> (f64, f64) {
        let a2 = match self.order {
            WaveOrder::First => 0.0,
            WaveOrder::Second => self.theory.madsen_amplitude(),
        };
        paddle_signal(
            &self.theory,
            self.start_time,
            self.ramp_periods,
            (0.5 * self.stroke(), a2),
            t,
        )
    }
}

impl<const D: usize> Motion<D> for PistonWaveMaker {
    fn pose(&self, t: f64) -> Pose<D> {
        let (x, v) = self.displacement(t);
        let mut d = SVector::zeros();
        let mut u = SVector::zeros();
        d[0] = x;
        u[0] = v;
        Pose::translation(d, u)
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, None)
    }

    fn check(&self) -> Result<(), SceneError> {
        check_paddle(&self.theory, self.start_time, self.ramp_periods)
    }
}

/// A flap wave maker hinged at the bed: a wall turning about the hinge
/// (m; in 3-D about the axis through it along `y`) by `θ = atan(X(t)/h)`,
/// so that its face at the still-water level follows `X(t)` (first order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlapWaveMaker<const D: usize> {
    /// The wave asked for.
    pub theory: WaveMakerTheory,
    /// The hinge, on the bed (m).
    pub hinge: SVector<f64, D>,
    /// Ramp length in periods `n` (0: none).
    pub ramp_periods: f64,
    /// Time the paddle starts (s).
    pub start_time: f64,
}

impl<const D: usize> FlapWaveMaker<D> {
    /// A flap for `theory` hinged at `hinge`, ramped over two periods.
    pub fn new(theory: WaveMakerTheory, hinge: SVector<f64, D>) -> Self {
        Self {
            theory,
            hinge,
            ramp_periods: 2.0,
            start_time: 0.0,
        }
    }

    /// The stroke `S` (m) at the still-water level.
    pub fn stroke(&self) -> f64 {
        self.theory.height / self.theory.flap_ratio()
    }

    /// The flap's angle (rad, positive with its top towards `+x`) and rate
    /// (rad/s) at `t` (s).
    pub fn angle(&self, t: f64) -> (f64, f64) {
        let (x, dx) = paddle_signal(
            &self.theory,
            self.start_time,
            self.ramp_periods,
            (0.5 * self.stroke(), 0.0),
            t,
        );
        let l = self.theory.depth;
        (x.atan2(l), dx * l / (l * l + x * x))
    }
}

impl<const D: usize> Motion<D> for FlapWaveMaker<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let (theta, rate) = self.angle(t);
        // Top towards +x: clockwise about z in 2-D, about +y in 3-D.
        let (axis, sense) = if D == 3 {
            ([0.0, 1.0, 0.0], 1.0)
        } else {
            ([0.0, 0.0, 1.0], -1.0)
        };
        let r = rotation_matrix::<D>(&axis, sense * theta);
        Pose {
            rotation: Some(r),
            offset: self.hinge - r * self.hinge,
            spin: Some(skew::<D>(&axis, sense * rate)),
            centre: self.hinge,
            velocity: SVector::zeros(),
        }
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.start_time, None)
    }

    fn rotates(&self) -> bool {
        true
    }

    fn check(&self) -> Result<(), SceneError> {
        check_paddle(&self.theory, self.start_time, self.ramp_periods)?;
        check_finite("wave_maker.hinge", "finite (m)", self.hinge.iter().copied())
    }
}
