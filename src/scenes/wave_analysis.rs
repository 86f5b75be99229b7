//! Statistics of regular waves from level series: zero-up-crossing heights
//! and periods, the first harmonic at the paddle's frequency, and the
//! separation of the incident and reflected waves from two gauges (Goda &
//! Suzuki 1976, "Estimation of incident and reflected waves in random wave
//! experiments", Proc. 15th Coastal Eng. Conf., 828–845).
//!
//! Written here rather than through an FFT crate: for a regular train the
//! only component wanted is the one at the paddle's known frequency, and a
//! three-term least-squares fit over the window gives it without the
//! windowing, padding and bin interpolation an FFT would need.

use nalgebra::{Complex, Matrix3, Vector3};

/// Zero-up-crossing statistics of a level series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveRecord {
    /// Waves counted.
    pub waves: usize,
    /// Mean crest-to-trough height (m).
    pub height: f64,
    /// Mean period between up-crossings (s).
    pub period: f64,
}

/// The samples of `(t, η)` within `[t0, t1]` (s).
fn window(series: &[(f64, f64)], t0: f64, t1: f64) -> Vec<(f64, f64)> {
    series
        .iter()
        .copied()
        .filter(|&(t, _)| t >= t0 && t <= t1)
        .collect()
}

/// The zero-up-crossing waves of the level series `(t, η)` within
/// `[t0, t1]` (s), about its mean over the window; `None` with fewer than
/// two up-crossings.
pub fn wave_record(series: &[(f64, f64)], t0: f64, t1: f64) -> Option<WaveRecord> {
    let w = window(series, t0, t1);
    if w.len() < 3 {
        return None;
    }
    let mean = w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64;
    // Up-crossings, by linear interpolation between samples.
    let mut ups = Vec::new();
    for (k, p) in w.windows(2).enumerate() {
        let (a, b) = (p[0].1 - mean, p[1].1 - mean);
        if a < 0.0 && b >= 0.0 {
            let f = -a / (b - a);
            ups.push((k, p[0].0 + f * (p[1].0 - p[0].0)));
        }
    }
    if ups.len() < 2 {
        return None;
    }
    let (mut height, mut period) = (0.0, 0.0);
    for u in ups.windows(2) {
        let seg = &w[u[0].0..=u[1].0 + 1];
        let hi = seg.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let lo = seg.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        height += hi - lo;
        period += u[1].1 - u[0].1;
    }
    let n = ups.len() - 1;
    Some(WaveRecord {
        waves: n,
        height: height / n as f64,
        period: period / n as f64,
    })
}

/// The complex amplitude `Z` (m) of the component at angular frequency
/// `omega` (rad/s) of the level series `(t, η)` within `[t0, t1]`:
/// the least-squares fit `η(t) ≈ η̄ + Re[Z e^{iωt}]`, i.e.
/// `η̄ + A cos ωt + B sin ωt` with `Z = A − iB`, so `|Z|` is the amplitude.
/// `None` when the window holds fewer than half a period of samples or
/// the fit is singular.
pub fn first_harmonic(series: &[(f64, f64)], omega: f64, t0: f64, t1: f64) -> Option<Complex<f64>> {
    let w = window(series, t0, t1);
    let span = w.last()?.0 - w.first()?.0;
    if w.len() < 4 || omega * span < std::f64::consts::PI {
        return None;
    }
    let mut m = Matrix3::zeros();
    let mut r = Vector3::zeros();
    for &(t, eta) in &w {
        let f = Vector3::new(1.0, (omega * t).cos(), (omega * t).sin());
        m += f * f.transpose();
        r += f * eta;
    }
    let c = m.lu().solve(&r)?;
    Some(Complex::new(c[1], -c[2]))
}

/// Incident and reflected amplitudes of a regular wave from two gauges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reflection {
    /// Amplitude of the wave travelling in +x (m).
    pub incident: f64,
    /// Amplitude of the wave travelling in −x (m).
    pub reflected: f64,
}

impl Reflection {
    /// The reflection coefficient K_r = a_R / a_I.
    pub fn coefficient(&self) -> f64 {
        self.reflected / self.incident
    }
}

/// Why two gauges cannot separate the waves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SeparationError {
    /// The spacing is outside Goda and Suzuki's range 0.05 < Δl/L < 0.45
    /// (modulo half a wavelength), where `sin kΔl` is too small.
    Spacing {
        /// Δl / L.
        ratio: f64,
    },
}

impl std::fmt::Display for SeparationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Spacing { ratio } => write!(
                f,
                "gauge spacing Δl/L = {ratio:.3} is outside Goda and Suzuki's 0.05–0.45 (modulo 0.5)"
            ),
        }
    }
}

impl std::error::Error for SeparationError {}

/// Goda and Suzuki's two-gauge separation. With `Z1`, `Z2` the complex
/// amplitudes ([`first_harmonic`]) at gauges `Δl` apart (the second
/// farther along +x) and `k` the wavenumber (rad/m), the level is
/// `Z(x) = a_I e^{−ikx} + a_R e^{ikx}` (x from the first gauge), so
///
/// ```text
/// a_R = (Z2 − Z1 e^{−ikΔl}) / (2i sin kΔl),   a_I = (Z1 e^{ikΔl} − Z2) / (2i sin kΔl).
/// ```
pub fn goda_suzuki(
    z1: Complex<f64>,
    z2: Complex<f64>,
    k: f64,
    spacing: f64,
) -> Result<Reflection, SeparationError> {
    let ratio = spacing * k / std::f64::consts::TAU;
    let folded = ratio.rem_euclid(0.5);
    if !(0.05..=0.45).contains(&folded) {
        return Err(SeparationError::Spacing { ratio });
    }
    let phase = Complex::from_polar(1.0, k * spacing);
    let d = Complex::new(0.0, 2.0 * (k * spacing).sin());
    Ok(Reflection {
        incident: ((z1 * phase - z2) / d).norm(),
        reflected: ((z2 - z1 * phase.conj()) / d).norm(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_sampled_sine_gives_its_height_and_period() {
        let s: Vec<(f64, f64)> = (0..4000)
            .map(|k| {
                let t = k as f64 * 0.005;
                (t, 0.3 + 0.02 * (TAU * t / 1.3).sin())
            })
            .collect();
        let r = wave_record(&s, 2.0, 18.0).unwrap();
        assert!(r.waves >= 11);
        assert!((r.height - 0.04).abs() < 1e-4, "{r:?}");
        assert!((r.period - 1.3).abs() < 1e-4, "{r:?}");
    }

    /// The level at x of an incident wave a_I cos(ωt − kx) and a reflected
    /// a_R cos(ωt + kx + φ), sampled every T/40 over 10 periods.
    fn partial_standing(a_i: f64, a_r: f64, phi: f64, x: f64) -> Vec<(f64, f64)> {
        let (omega, k) = (TAU / 1.2, TAU / 1.77);
        (0..=400)
            .map(|n| {
                let t = n as f64 * 0.03;
                let eta = 0.3
                    + a_i * (omega * t - k * x).cos()
                    + a_r * (omega * t + k * x + phi).cos()
                    + 0.002 * (2.0 * (omega * t - k * x)).cos();
                (t, eta)
            })
            .collect()
    }

    #[test]
    fn two_gauges_separate_an_incident_and_a_reflected_wave() {
        // A second harmonic rides along (bound waves do): over whole
        // periods (400 samples, 10 periods) the fit at ω ignores it.
        let k = TAU / 1.77;
        for &(a_r, phi) in &[(0.0, 0.0), (0.005, 0.7), (0.0125, -2.1)] {
            for &(x1, dl) in &[(1.77, 0.4425), (0.885, 0.3), (2.0, 0.7)] {
                let z1 = first_harmonic(
                    &partial_standing(0.025, a_r, phi, x1),
                    TAU / 1.2,
                    0.0,
                    11.99,
                )
                .unwrap();
                let z2 = first_harmonic(
                    &partial_standing(0.025, a_r, phi, x1 + dl),
                    TAU / 1.2,
                    0.0,
                    11.99,
                )
                .unwrap();
                let r = goda_suzuki(z1, z2, k, dl).unwrap();
                assert!((r.incident - 0.025).abs() < 1e-9, "{r:?}");
                assert!((r.reflected - a_r).abs() < 1e-9, "{r:?}");
            }
        }
    }

    #[test]
    fn gauges_half_a_wavelength_apart_cannot_separate_and_say_so() {
        let z = Complex::new(0.02, 0.0);
        let k = TAU / 1.77;
        for dl in [0.885, 1.77, 0.02] {
            let e = goda_suzuki(z, z, k, dl).unwrap_err();
            assert!(e.to_string().contains("Δl/L"), "{e}");
        }
    }
}
