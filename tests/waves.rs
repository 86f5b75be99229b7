//! Gravity waves keep their energy: a standing wave in a periodic channel
//! (`PeriodicWave`, the wave flume's wave, h/10) loses by the scheme only
//! what its artificial viscosity takes, once the pressure term reads the
//! corrected kernel gradient (the error budget in `docs/driven_flows.md`).

use sph::core::GradientCorrection;
use sph::scenes::PeriodicWave;

/// The amplitude lost per period from the kinetic-energy peaks of a run
/// of `periods` periods with the artificial viscosity `alpha` and the
/// kernel-gradient correction.
fn loss(alpha: f64, periods: f64) -> f64 {
    let wave = PeriodicWave::new();
    let mut config = wave.config();
    config.artificial_viscosity = alpha;
    config.gradient_correction = Some(GradientCorrection::default());
    let r = wave
        .run_with(config, periods * wave.period(), Some(2))
        .unwrap();
    let peaks = r.kinetic_amplitudes();
    assert!(peaks.len() >= 2 * periods as usize - 1, "{peaks:?}");
    r.loss_per_period(&peaks).unwrap()
}

/// Without artificial viscosity the wave keeps its amplitude: water's
/// own viscosity takes 3·10⁻⁵ per period, and the scheme may add no
/// more than 0.75 % (the uncorrected pressure term loses 2 % per period
/// here, at every resolution: the budget's finding).
#[test]
fn a_standing_wave_keeps_its_amplitude_without_artificial_viscosity() {
    let l = loss(0.0, 6.0);
    assert!(l.abs() < 0.0075, "amplitude lost per period {l}");
}

/// With α = 0.01 the wave decays as water of the artificial viscosity's
/// equivalent kinematic viscosity `ν = α h c0 / 8` (2-D, Monaghan 2005)
/// would, `a ∝ e^{−2νk²t}`: 2.9 % per period here, within 25 %.
#[test]
fn artificial_viscosity_damps_a_standing_wave_as_its_equivalent_viscosity() {
    let wave = PeriodicWave::new();
    let alpha = 0.01;
    let h = wave.smoothing_factor * wave.dx();
    let nu = alpha * h * wave.c0() / 8.0;
    let k = wave.wavenumber();
    let expected = 1.0 - (-2.0 * nu * k * k * wave.period()).exp();
    let l = loss(alpha, 6.0);
    assert!(
        (l / expected - 1.0).abs() < 0.25,
        "lost {l} per period, expected {expected}"
    );
}
