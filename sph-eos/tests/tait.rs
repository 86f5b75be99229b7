//! Physical and property tests of the Tait equation of state
//! `p(ρ) = B((ρ/ρ0)^γ − 1) + P_back + χ − Cρ²`, `B = c0²ρ0/γ`
//! (shared/paper.md §1 and §2.1).

use proptest::prelude::*;
use sph_eos::{Eos, EosError, Tait};

/// Relative difference `|a − b| / |b|`.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The cohesion for which `dp/dρ` has fallen to `(1 − frac)` of its
/// cohesion-free value at the weakest point of `[x_lo, x_hi] ρ0`:
/// `dp/dρ = c0² x^(γ−1) − 2Cρ0 x > 0` for all x in the range iff
/// `C < c0² min_x x^(γ−2) / (2ρ0)`. `frac` in [0, 1) keeps `dp/dρ > 0`.
fn safe_cohesion(rho0: f64, c0: f64, gamma: f64, frac: f64, x_lo: f64, x_hi: f64) -> f64 {
    let m = x_lo.powf(gamma - 2.0).min(x_hi.powf(gamma - 2.0));
    frac * c0 * c0 * m / (2.0 * rho0)
}

/// The material: rest density of water to sediment, c0 from 10 to 100 m/s.
fn material() -> impl Strategy<Value = (f64, f64)> {
    (900.0f64..2700.0, 10.0f64..100.0)
}

/// Background pressure: none half the time, otherwise up to ±1e5 Pa.
fn background() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e4f64..1e5]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Density → pressure → density returns the same density to 1e-12
    /// relative, without cohesion (closed-form inverse), for densities within
    /// ±10 % of rest, overburden 0–1e4 Pa, with and without background
    /// pressure. The problem is well conditioned: `dρ/ρ = dp/(ρ dp/dρ)` and
    /// `ρ dp/dρ ≥ γB·0.9^(γ−1)`, so rounding in `p` costs only a few ulps.
    #[test]
    fn round_trip_without_cohesion(
        (rho0, c0) in material(),
        x in 0.9f64..1.1,
        chi in 0.0f64..1e4,
        p_back in background(),
    ) {
        let eos = Tait::with_parameters(rho0, c0, 7.0, p_back, 0.0).unwrap();
        let rho = x * rho0;
        let p = eos.pressure(rho, chi);
        let back = eos.density(p, chi).unwrap();
        prop_assert!(rel(back, rho) <= 1e-12, "ρ = {rho}, p = {p}, back {back} (rel {:e})", rel(back, rho));
    }

    /// The same with a cohesion term `C > 0` (iterative, bracketed Newton
    /// inverse) kept small enough that `dp/dρ > 0` over the whole density
    /// range, also for non-integer and small `γ` (where the stable branch
    /// of the cohesive EOS lies below, not above, the turning point).
    #[test]
    fn round_trip_with_cohesion(
        (rho0, c0) in material(),
        x in 0.9f64..1.1,
        chi in 0.0f64..1e4,
        p_back in background(),
        frac in 0.0f64..0.9,
        gamma in prop_oneof![Just(7.0), Just(2.0), 1.0f64..8.0],
    ) {
        let c = safe_cohesion(rho0, c0, gamma, frac, 0.9, 1.1);
        let eos = Tait::with_parameters(rho0, c0, gamma, p_back, c).unwrap();
        let rho = x * rho0;
        prop_assert!(eos.dp_drho(rho) > 0.0);
        let p = eos.pressure(rho, chi);
        let back = eos.density(p, chi).unwrap();
        prop_assert!(rel(back, rho) <= 1e-12, "γ = {gamma}, C = {c}: ρ = {rho}, back {back} (rel {:e})", rel(back, rho));
    }

    /// Far from rest, on the stable branch of a strongly cohesive EOS: for
    /// γ = 7 and a cohesion `C` up to the value that makes `dp/dρ = 0` at
    /// 0.9ρ0, `p(ρ)` has its minimum at `ρ* = ρ0 (2Cρ0/c0²)^(1/5)` and every
    /// pressure above `p(ρ*)` has exactly one density `ρ ≥ ρ*`. The inverse
    /// must find it, to 1e-12 relative wherever the problem allows it:
    /// the round-off bound is `eps |p terms| / (ρ dp/dρ)`, which is allowed for
    /// in the tolerance.
    #[test]
    fn inverse_finds_the_stable_branch_of_a_cohesive_eos(
        (rho0, c0) in material(),
        frac in 0.01f64..1.0,
        t in 0.02f64..1.0,
        chi in 0.0f64..1e4,
    ) {
        let c = safe_cohesion(rho0, c0, 7.0, frac, 0.9, 0.9);
        let eos = Tait::with_parameters(rho0, c0, 7.0, 0.0, c).unwrap();
        let rho_star = rho0 * (2.0 * c * rho0 / (c0 * c0)).powf(0.2);
        prop_assert!(eos.dp_drho(rho_star).abs() <= 1e-9 * c0 * c0, "dp/dρ(ρ*) = {}", eos.dp_drho(rho_star));
        let rho = rho_star + t * (1.1 * rho0 - rho_star);
        let p = eos.pressure(rho, chi);
        let back = eos.density(p, chi).unwrap();
        let terms = eos.stiffness() * ((rho / rho0).powi(7) + 1.0) + chi + c * rho * rho;
        let cond = terms / (rho * eos.dp_drho(rho));
        prop_assert!(
            rel(back, rho) <= 1e-12 + 16.0 * f64::EPSILON * cond,
            "C = {c}, ρ* = {rho_star}: ρ = {rho}, back {back} (rel {:e}, cond {cond:e})",
            rel(back, rho)
        );
        // Below the minimum there is no density on the stable branch.
        let p_min = eos.pressure(rho_star, chi);
        let below = p_min - 1e-6 * eos.stiffness();
        let none = matches!(eos.density(below, chi), Err(EosError::NoDensityForPressure { .. }));
        prop_assert!(none, "p = {below} < p(ρ*) = {p_min} was inverted");
    }

    /// Pressure increases with density wherever `dp/dρ > 0`: strictly
    /// increasing on [0.3, 3]ρ0 without cohesion, and on [0.9, 1.1]ρ0 with a
    /// cohesion kept below the turning point.
    #[test]
    fn pressure_increases_with_density(
        (rho0, c0) in material(),
        a in 0.3f64..3.0,
        b in 0.3f64..3.0,
        chi in 0.0f64..1e4,
        p_back in background(),
        frac in 0.0f64..0.99,
    ) {
        prop_assume!((a - b).abs() > 1e-6);
        let (lo, hi) = (a.min(b), a.max(b));
        let eos = Tait::with_parameters(rho0, c0, 7.0, p_back, 0.0).unwrap();
        prop_assert!(eos.pressure(lo * rho0, chi) < eos.pressure(hi * rho0, chi));
        let c = safe_cohesion(rho0, c0, 7.0, frac, 0.9, 1.1);
        let eos = Tait::with_parameters(rho0, c0, 7.0, p_back, c).unwrap();
        let (lo, hi) = (0.9 + 0.2 * (lo - 0.3) / 2.7, 0.9 + 0.2 * (hi - 0.3) / 2.7);
        prop_assert!(eos.pressure(lo * rho0, chi) < eos.pressure(hi * rho0, chi));
    }

    /// `c = sqrt(dp/dρ)`: the sound speed agrees with a central finite
    /// difference of the pressure (step 1e-5 ρ: truncation ~ (γ²/6)·1e-10,
    /// rounding ~ eps |p|/(1e-5 ρ c²), both far below 1e-6), with and without
    /// background pressure, overburden and cohesion.
    #[test]
    fn sound_speed_is_sqrt_dp_drho(
        (rho0, c0) in material(),
        x in 0.9f64..1.1,
        chi in 0.0f64..1e4,
        p_back in background(),
        frac in prop_oneof![Just(0.0), 0.0f64..0.9],
        gamma in prop_oneof![Just(7.0), 1.0f64..8.0],
    ) {
        let c = safe_cohesion(rho0, c0, gamma, frac, 0.9, 1.1);
        let eos = Tait::with_parameters(rho0, c0, gamma, p_back, c).unwrap();
        let rho = x * rho0;
        let d = 1e-5 * rho;
        let fd = (eos.pressure(rho + d, chi) - eos.pressure(rho - d, chi)) / (2.0 * d);
        prop_assert!(rel(eos.sound_speed(rho), fd.sqrt()) <= 1e-6, "c = {}, sqrt(FD) = {}", eos.sound_speed(rho), fd.sqrt());
        prop_assert!(rel(eos.dp_drho(rho), fd) <= 2e-6);
    }

    /// At rest density and zero overburden the pressure is the background
    /// pressure, exactly (`(ρ0/ρ0)^γ = 1`), and the inverse returns `ρ0`
    /// exactly; with overburden χ the rest-density pressure is `P_back + χ`.
    #[test]
    fn rest_state_is_the_background_pressure(
        (rho0, c0) in material(),
        p_back in background(),
        chi in 0.0f64..1e4,
        gamma in prop_oneof![Just(7.0), 1.0f64..8.0],
    ) {
        let eos = Tait::with_parameters(rho0, c0, gamma, p_back, 0.0).unwrap();
        prop_assert_eq!(eos.pressure(rho0, 0.0), p_back);
        prop_assert_eq!(eos.density(p_back, 0.0).unwrap(), rho0);
        prop_assert!((eos.pressure(rho0, chi) - (p_back + chi)).abs() <= 1e-12 * (p_back.abs() + chi));
        prop_assert!(rel(eos.density(p_back + chi, chi).unwrap(), rho0) <= 1e-14);
        // c(ρ0) = c0 without cohesion: dp/dρ(ρ0) = γB/ρ0 = c0².
        prop_assert!(rel(eos.sound_speed(rho0), c0) <= 1e-14);
        prop_assert_eq!(eos.reference_sound_speed(), c0);
        prop_assert_eq!(eos.rest_density(), rho0);
    }

    /// Without cohesion, a tension below `−B + P_back + χ` (the Tait
    /// pressure at zero density) has no density; with cohesion the lowest
    /// attainable pressure on the stable branch is `p(ρ*)`, below that
    /// value. Beyond either limit the inverse returns `NoDensityForPressure`
    /// carrying the request, and never panics or returns NaN.
    #[test]
    fn tension_below_the_minimum_has_no_density(
        (rho0, c0) in material(),
        p_back in background(),
        chi in 0.0f64..1e4,
        excess in prop_oneof![1e-9f64..1e-3, 1e-3f64..1e3],
        frac in prop_oneof![Just(0.0), 0.0f64..0.9],
    ) {
        let c = safe_cohesion(rho0, c0, 7.0, frac, 0.9, 1.1);
        let eos = Tait::with_parameters(rho0, c0, 7.0, p_back, c).unwrap();
        let b = eos.stiffness();
        let p_min = if c == 0.0 {
            -b + p_back + chi
        } else {
            let rho_star = rho0 * (2.0 * c * rho0 / (c0 * c0)).powf(0.2);
            eos.pressure(rho_star, chi)
        };
        prop_assert!(p_min <= -b + p_back + chi);
        let p = p_min - excess * b;
        match eos.density(p, chi) {
            Err(EosError::NoDensityForPressure { pressure, overburden, reason }) => {
                prop_assert_eq!(pressure, p);
                prop_assert_eq!(overburden, chi);
                prop_assert!(!reason.is_empty());
            }
            other => prop_assert!(false, "p = {p} (B = {b}, C = {c}): {other:?}"),
        }
        // Just above the limit there is a density on the stable branch.
        let rho = eos.density(p_min + 1e-6 * b, chi).unwrap();
        prop_assert!(rho > 0.0 && rho < rho0 && rho.is_finite());
        prop_assert!(c == 0.0 || eos.dp_drho(rho) > 0.0);
    }
}

/// Non-finite requests fail cleanly (no panic, no NaN).
#[test]
fn non_finite_requests_fail() {
    for c in [0.0, 0.01] {
        let eos = Tait::with_parameters(1000.0, 20.0, 7.0, 0.0, c).unwrap();
        for (p, chi) in [
            (f64::NAN, 0.0),
            (f64::INFINITY, 0.0),
            (f64::NEG_INFINITY, 0.0),
            (0.0, f64::NAN),
            (0.0, f64::INFINITY),
        ] {
            assert!(
                matches!(
                    eos.density(p, chi),
                    Err(EosError::NoDensityForPressure { .. })
                ),
                "C = {c}, p = {p}, χ = {chi}: {:?}",
                eos.density(p, chi)
            );
        }
        // Huge but finite pressures either give a finite density or fail.
        for p in [1e300, -1e300] {
            match eos.density(p, 0.0) {
                Ok(rho) => assert!(rho.is_finite() && rho > 0.0),
                Err(EosError::NoDensityForPressure { .. }) => {}
                Err(e) => panic!("{e}"),
            }
        }
    }
}

/// The documented example of the crate: 0.1 m of water, and the overburden
/// of a sediment particle (`χ = (ρ_s − ρ_w) g d'`) shifts the pressure
/// but not the density at which the Tait part vanishes.
#[test]
fn overburden_shifts_pressure() {
    let sediment = Tait::new(2650.0, 30.0).unwrap();
    let chi = (2650.0 - 1000.0) * 9.81 * 0.05;
    assert_eq!(sediment.pressure(2650.0, chi), chi);
    let rho = sediment.density(chi + 500.0, chi).unwrap();
    assert!(rel(rho, sediment.density(500.0, 0.0).unwrap()) <= 1e-15);
}

/// Above a critical cohesion `dp/dρ ≤ 0` at rest density; the sound speed is
/// then reported as zero rather than NaN. With `γ = 2` and `C ≥ c0²/(2ρ0)`
/// the EOS never increases: no pressure can be inverted.
#[test]
fn excessive_cohesion() {
    let c0: f64 = 20.0;
    let rho0 = 1000.0;
    // dp/dρ(ρ0) = c0² − 2Cρ0 < 0 for C > c0²/(2ρ0) = 0.2.
    let eos = Tait::with_parameters(rho0, c0, 7.0, 0.0, 0.3).unwrap();
    assert!(eos.dp_drho(rho0) < 0.0);
    assert_eq!(eos.sound_speed(rho0), 0.0);
    // The stable branch starts above ρ0 now; its densities still invert.
    let rho = 1.5 * rho0;
    assert!(eos.dp_drho(rho) > 0.0);
    let back = eos.density(eos.pressure(rho, 0.0), 0.0).unwrap();
    assert!(rel(back, rho) <= 1e-12, "back {back}");

    let flat = Tait::with_parameters(rho0, c0, 2.0, 0.0, 0.2).unwrap();
    assert!(flat.dp_drho(rho0).abs() <= 1e-12);
    for p in [-1e5, 0.0, 1e5] {
        assert!(matches!(
            flat.density(p, 0.0),
            Err(EosError::NoDensityForPressure { .. })
        ));
    }
    // γ = 2 with C below the limit: p increases on all of (0, ∞).
    let ok = Tait::with_parameters(rho0, c0, 2.0, 0.0, 0.1).unwrap();
    for x in [0.1, 0.9, 1.0, 1.1, 5.0] {
        let back = ok.density(ok.pressure(x * rho0, 0.0), 0.0).unwrap();
        assert!(rel(back, x * rho0) <= 1e-12, "x = {x}: back {back}");
    }
}

/// With `γ < 2` and cohesion the EOS rises to a maximum and then falls; the
/// stable branch lies below that maximum. Pressures above it fail.
#[test]
fn small_gamma_with_cohesion_has_a_maximum() {
    let (rho0, c0, gamma, c) = (1000.0, 20.0, 1.5, 0.1);
    let eos = Tait::with_parameters(rho0, c0, gamma, 0.0, c).unwrap();
    // dp/dρ = 0 where x^(γ−2) = 2Cρ0/c0² = 0.5, i.e. x = 0.5^(−2) = 4.
    let rho_max = rho0 * (2.0 * c * rho0 / (c0 * c0)).powf(1.0 / (gamma - 2.0));
    assert!(rel(rho_max, 4000.0) <= 1e-14);
    assert!(eos.dp_drho(rho_max).abs() <= 1e-9);
    for x in [0.2, 1.0, 2.0, 3.9] {
        let back = eos.density(eos.pressure(x * rho0, 0.0), 0.0).unwrap();
        assert!(rel(back, x * rho0) <= 1e-11, "x = {x}: back {back}");
    }
    let p_max = eos.pressure(rho_max, 0.0);
    assert!(matches!(
        eos.density(p_max + 1.0, 0.0),
        Err(EosError::NoDensityForPressure { .. })
    ));
}

/// Checks that a constructor call fails naming `name` and carrying `value`.
fn assert_rejects(result: Result<Tait, EosError>, name: &str, value: f64) {
    match result {
        Err(EosError::InvalidParameter {
            name: n,
            requirement,
            value: v,
        }) => {
            assert_eq!(n, name);
            assert!(
                v.to_bits() == value.to_bits() || (v.is_nan() && value.is_nan()),
                "{name}: error carries {v}, expected {value}"
            );
            assert!(!requirement.is_empty());
            let msg = result.unwrap_err().to_string();
            assert!(msg.contains(name), "message does not name {name}: {msg}");
        }
        other => panic!("{name} = {value}: expected rejection, got {other:?}"),
    }
}

/// Every invalid parameter is rejected, naming the parameter and its value.
#[test]
fn constructor_rejections() {
    let full = |rho0, c0, gamma, p_back, c| Tait::with_parameters(rho0, c0, gamma, p_back, c);
    for v in [
        0.0,
        -0.0,
        -1000.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        assert_rejects(Tait::new(v, 20.0), "rest_density", v);
        assert_rejects(full(v, 20.0, 7.0, 0.0, 0.0), "rest_density", v);
    }
    for v in [0.0, -20.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_rejects(Tait::new(1000.0, v), "sound_speed", v);
    }
    for v in [0.999, 0.0, -7.0, f64::NAN, f64::INFINITY] {
        assert_rejects(full(1000.0, 20.0, v, 0.0, 0.0), "gamma", v);
    }
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_rejects(full(1000.0, 20.0, 7.0, v, 0.0), "background_pressure", v);
    }
    for v in [-1e-12, -1.0, f64::NAN, f64::INFINITY] {
        assert_rejects(full(1000.0, 20.0, 7.0, 0.0, v), "cohesion", v);
    }
    // A stiffness B = c0²ρ0/γ that overflows is rejected too.
    assert_rejects(Tait::new(1000.0, 1e200), "sound_speed", 1e200);
    // Boundary values that are valid.
    assert!(full(1000.0, 20.0, 1.0, 0.0, 0.0).is_ok());
    assert!(full(1000.0, 20.0, 7.0, -1e5, 0.0).is_ok());
    assert!(full(1e-3, 1e-3, 7.0, 0.0, 0.0).is_ok());
    let eos = full(1000.0, 20.0, 7.0, 1e5, 0.01).unwrap();
    assert_eq!(eos.gamma(), 7.0);
    assert_eq!(eos.background_pressure(), 1e5);
    assert_eq!(eos.cohesion(), 0.01);
    assert!(rel(eos.stiffness(), 20.0 * 20.0 * 1000.0 / 7.0) <= 1e-15);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// `compressibility` gives `dp/dρ = c²` and `d²p/dρ²`: the first equals
    /// the sound speed squared, and the second a central difference of
    /// `dp/dρ` (step 1e-5 ρ: truncation ~1e-10, rounding ~1e-10 relative),
    /// with and without cohesion, γ from 1.5 to 7.
    #[test]
    fn compressibility_is_dp_drho_and_its_derivative(
        (rho0, c0) in material(),
        gamma in 1.5f64..7.0,
        x in 0.95f64..1.05,
        frac in prop_oneof![Just(0.0), 0.0f64..0.5],
    ) {
        let cohesion = safe_cohesion(rho0, c0, gamma, frac, 0.9, 1.1);
        let eos = Tait::with_parameters(rho0, c0, gamma, 0.0, cohesion).unwrap();
        let rho = x * rho0;
        let (c2, dc2) = eos.compressibility(rho);
        let c = eos.sound_speed(rho);
        prop_assert!(rel(c2, c * c) < 1e-12, "c² {} vs {}", c2, c * c);
        let e = 1e-5 * rho;
        let fd = (eos.dp_drho(rho + e) - eos.dp_drho(rho - e)) / (2.0 * e);
        prop_assert!((dc2 - fd).abs() < 1e-6 * fd.abs().max(c0 * c0 / rho0), "d²p/dρ² {} vs {}", dc2, fd);
    }
}
