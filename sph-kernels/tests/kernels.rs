//! Analytical and property tests of the smoothing kernels.
//!
//! Every kernel (Wendland C2, cubic spline) is checked in 1, 2 and 3
//! dimensions against the mathematical properties an SPH kernel must have:
//!
//! * normalisation `∫ W dV = 1` (radial Gauss–Legendre quadrature),
//! * `W ≥ 0`, `dW/dr ≤ 0`, and `W = dW/dr = F = 0` for `r ≥ 2h`,
//! * `grad_w`, `dw_dr` and `f` consistent with finite differences of `w`,
//! * rejection of invalid smoothing lengths and dimensions.
//!
//! The discrete (particle-lattice) consistency checks live in `lattice.rs`.

use nalgebra::SVector;
use proptest::prelude::*;
use sph_kernels::{CubicSpline, Kernel, KernelError, WendlandC2};

/// Nodes and weights of the 8-point Gauss–Legendre rule on [−1, 1]
/// (exact for polynomials up to degree 15).
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// `∫_a^b g(r) dr` by composite 8-point Gauss–Legendre on `n` panels.
fn gauss_legendre(g: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let width = (b - a) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        let mid = a + (i as f64 + 0.5) * width;
        for &(x, wt) in &GL8 {
            sum += wt * g(mid + 0.5 * width * x);
        }
    }
    0.5 * width * sum
}

/// Surface measure of the sphere of radius `r` in `D` dimensions:
/// 2 (two points) in 1-D, `2πr` in 2-D, `4πr²` in 3-D.
fn shell_measure(d: usize, r: f64) -> f64 {
    use std::f64::consts::PI;
    match d {
        1 => 2.0,
        2 => 2.0 * PI * r,
        _ => 4.0 * PI * r * r,
    }
}

/// `∫ W dV` over all of R^D by radial quadrature. The interval `[0, 2h]` is
/// split at `r = h`, where the cubic spline switches polynomial piece, so the
/// Gauss rule only ever sees a smooth integrand (both kernels are piecewise
/// polynomials of degree ≤ 5 times a measure of degree ≤ 2, so the rule is
/// exact up to rounding).
fn volume_integral<K: Kernel<D>, const D: usize>(k: &K) -> f64 {
    let h = k.smoothing_length();
    let g = |r: f64| k.w(r) * shell_measure(D, r);
    gauss_legendre(g, 0.0, h, 32) + gauss_legendre(g, h, 2.0 * h, 32)
}

/// Relative error `|a − b| / |b|`.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A unit vector in `D` dimensions from three raw components in [−1, 1].
fn unit<const D: usize>(raw: [f64; 3]) -> Option<SVector<f64, D>> {
    let v = SVector::<f64, D>::from_fn(|i, _| raw[i]);
    let n = v.norm();
    (n > 0.1).then(|| v / n)
}

/// Log-uniform smoothing length in [1e-3, 10] m.
fn smoothing_length() -> impl Strategy<Value = f64> {
    (-3.0f64..1.0).prop_map(|e| 10f64.powf(e))
}

/// Normalisation, for a fixed and a range of smoothing lengths: `∫ W dV = 1`
/// to 1e-6 relative (the quadrature itself is accurate to ~1e-14, so a wrong
/// `σ_D` or a wrong power of `h` in it fails by orders of magnitude).
fn check_normalisation<K: Kernel<D>, const D: usize>(h: f64, k: K) {
    let integral = volume_integral(&k);
    assert!(
        rel(integral, 1.0) <= 1e-6,
        "{} D={D} h={h}: ∫W dV = {integral:.15}, expected 1",
        K::NAME
    );
}

/// `W ≥ 0` and `dW/dr ≤ 0` inside the support, and `W`, `dW/dr`, `F` all
/// exactly zero at and beyond the support radius `2h`, for `q = r/h` in
/// [0, 3]. Also checked right at the cut-off: the float just below `2h`
/// must not give a negative value, and `r = 2h` must give exactly 0.
fn check_support<K: Kernel<D>, const D: usize>(k: K, q: f64) -> Result<(), TestCaseError> {
    let h = k.smoothing_length();
    prop_assert_eq!(k.support_radius(), 2.0 * h);
    let r = q * h;
    let w = k.w(r);
    prop_assert!(w >= 0.0, "W({r}) = {w} < 0 (h = {h})");
    prop_assert!(k.dw_dr(r) <= 0.0, "dW/dr({r}) = {} > 0", k.dw_dr(r));
    if r >= k.support_radius() {
        prop_assert_eq!(w, 0.0);
        prop_assert_eq!(k.dw_dr(r), 0.0);
        prop_assert_eq!(k.f(r), 0.0);
    } else if q <= 1.9 {
        prop_assert!(w > 0.0, "W({r}) = 0 inside the support (h = {h})");
    }
    let s = k.support_radius();
    for r in [s, f64::from_bits(s.to_bits() + 1), 1.5 * s, 1e300] {
        prop_assert_eq!(k.w(r), 0.0, "W({}) ≠ 0 beyond the support 2h = {}", r, s);
        prop_assert_eq!(k.dw_dr(r), 0.0);
        prop_assert_eq!(k.f(r), 0.0);
    }
    let below = f64::from_bits(s.to_bits() - 1);
    prop_assert!(k.w(below) >= 0.0, "W just below 2h = {} < 0", k.w(below));
    prop_assert!(k.dw_dr(below) <= 0.0);
    prop_assert!(k.f(below) <= 0.0);
    Ok(())
}

/// Derivatives against central finite differences of `w`, with step
/// `ε = 3e-6 h`: truncation (`~ε² W'''/W'`) and rounding (`~eps W/(ε W')`)
/// errors are both below 1e-7 for `q` in (0.05, 1.95), so a 1e-6 relative
/// tolerance catches any wrong factor or sign. Checked:
/// * `dw_dr(r)` vs `(w(r+ε) − w(r−ε)) / 2ε`,
/// * `grad_w(r_ab)` (vector) vs the central difference of `w(|r_ab|)` in each
///   coordinate, measured in the Euclidean norm,
/// * `f(r) r == dw_dr(r)` to rounding (1e-13 relative).
fn check_derivatives<K: Kernel<D>, const D: usize>(
    k: K,
    q: f64,
    dir: SVector<f64, D>,
) -> Result<(), TestCaseError> {
    let h = k.smoothing_length();
    let r = q * h;
    let eps = 3e-6 * h;

    let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
    let dwdr = k.dw_dr(r);
    prop_assert!(
        rel(dwdr, fd) <= 1e-6,
        "{} D={D} q={q}: dW/dr = {dwdr:e}, finite difference {fd:e}",
        K::NAME
    );
    prop_assert!(
        rel(k.f(r) * r, dwdr) <= 1e-13,
        "F r = {:e} vs dW/dr = {dwdr:e}",
        k.f(r) * r
    );

    let r_ab = dir * r;
    let grad = k.grad_w(&r_ab);
    let mut fd_grad = SVector::<f64, D>::zeros();
    for i in 0..D {
        let mut plus = r_ab;
        let mut minus = r_ab;
        plus[i] += eps;
        minus[i] -= eps;
        fd_grad[i] = (k.w(plus.norm()) - k.w(minus.norm())) / (2.0 * eps);
    }
    let err = (grad - fd_grad).norm() / fd_grad.norm();
    prop_assert!(
        err <= 1e-6,
        "{} D={D} q={q}: grad_w = {grad:?}, finite difference {fd_grad:?} (rel {err:e})",
        K::NAME
    );
    // The gradient points from b to a times dW/dr < 0: towards b.
    prop_assert!(grad.dot(&r_ab) < 0.0);
    Ok(())
}

/// At `r = 0`: `F(0)` is finite, equals the limit of `(1/r) dW/dr`, and the
/// gradient vanishes (no self-force).
fn check_origin<K: Kernel<D>, const D: usize>(k: K) {
    let h = k.smoothing_length();
    let f0 = k.f(0.0);
    assert!(f0.is_finite() && f0 < 0.0, "F(0) = {f0}");
    let r = 1e-7 * h;
    assert!(rel(f0, k.dw_dr(r) / r) <= 1e-6, "F(0) = {f0} vs limit");
    assert_eq!(
        k.grad_w(&SVector::<f64, D>::zeros()),
        SVector::<f64, D>::zeros()
    );
    assert_eq!(k.dw_dr(0.0), 0.0);
    assert!(k.w(0.0) > 0.0 && k.w(0.0).is_finite());
}

/// Every invalid smoothing length is rejected with the value it was given.
fn check_rejections<K: Kernel<D> + PartialEq, const D: usize>(
    new: fn(f64) -> Result<K, KernelError>,
) {
    for h in [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match new(h) {
            Err(KernelError::InvalidSmoothingLength { value }) => {
                assert!(
                    value.to_bits() == h.to_bits() || (h.is_nan() && value.is_nan()),
                    "error carries {value}, expected {h}"
                );
                let msg = new(h).unwrap_err().to_string();
                assert!(msg.contains("smoothing_length"), "message: {msg}");
            }
            other => panic!("{} D={D}: h = {h} gave {other:?}", K::NAME),
        }
    }
    assert!(new(1e-9).is_ok() && new(1e9).is_ok());
}

macro_rules! kernel_tests {
    ($modname:ident, $kernel:ident, $d:literal) => {
        mod $modname {
            use super::*;
            type K = $kernel<$d>;

            #[test]
            fn integral_is_one() {
                for h in [1e-3, 0.01, 0.37, 1.0, 12.5] {
                    check_normalisation(h, K::new(h).unwrap());
                }
            }

            #[test]
            fn finite_at_origin() {
                check_origin(K::new(0.02).unwrap());
            }

            #[test]
            fn rejects_bad_smoothing_length() {
                check_rejections::<K, $d>(K::new);
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(32))]
                #[test]
                fn integral_is_one_for_any_h(h in smoothing_length()) {
                    check_normalisation(h, K::new(h).unwrap());
                }
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(256))]
                #[test]
                fn non_negative_and_compact(h in smoothing_length(), q in 0.0f64..3.0) {
                    check_support(K::new(h).unwrap(), q)?;
                }

                #[test]
                fn derivatives_match_finite_differences(
                    h in smoothing_length(),
                    q in 0.05f64..1.95,
                    raw in prop::array::uniform3(-1.0f64..1.0),
                ) {
                    // Stay clear of the cubic spline's knot at q = 1, where
                    // W''' jumps (W'' is continuous, so even there the
                    // difference is O(ε²); this only keeps the bound clean).
                    prop_assume!((q - 1.0).abs() > 0.01);
                    let dir = unit::<$d>(raw);
                    prop_assume!(dir.is_some());
                    check_derivatives(K::new(h).unwrap(), q, dir.unwrap())?;
                }
            }
        }
    };
}

kernel_tests!(wendland_1d, WendlandC2, 1);
kernel_tests!(wendland_2d, WendlandC2, 2);
kernel_tests!(wendland_3d, WendlandC2, 3);
kernel_tests!(cubic_1d, CubicSpline, 1);
kernel_tests!(cubic_2d, CubicSpline, 2);
kernel_tests!(cubic_3d, CubicSpline, 3);

/// Closed-form values: `W(0) = σ_D` for the Wendland kernel and `σ_D` for the
/// cubic spline, and the cubic spline's `W(h) = σ_D/4`. This pins the
/// normalisation constants of the documentation table exactly.
#[test]
fn documented_normalisation_constants() {
    use std::f64::consts::PI;
    let h = 0.5;
    let close = |a: f64, b: f64| rel(a, b) <= 1e-15;
    assert!(close(
        WendlandC2::<1>::new(h).unwrap().w(0.0),
        3.0 / (4.0 * h)
    ));
    assert!(close(
        WendlandC2::<2>::new(h).unwrap().w(0.0),
        7.0 / (4.0 * PI * h * h)
    ));
    assert!(close(
        WendlandC2::<3>::new(h).unwrap().w(0.0),
        21.0 / (16.0 * PI * h.powi(3))
    ));
    assert!(close(
        CubicSpline::<1>::new(h).unwrap().w(0.0),
        2.0 / (3.0 * h)
    ));
    assert!(close(
        CubicSpline::<2>::new(h).unwrap().w(0.0),
        10.0 / (7.0 * PI * h * h)
    ));
    assert!(close(
        CubicSpline::<3>::new(h).unwrap().w(0.0),
        1.0 / (PI * h.powi(3))
    ));
    assert!(close(
        CubicSpline::<2>::new(h).unwrap().w(h),
        10.0 / (7.0 * PI * h * h) / 4.0
    ));
}

/// The cubic spline is C² at the knot `q = 1`: value, slope and `F` agree
/// from both sides (to rounding).
#[test]
fn cubic_spline_is_smooth_at_the_knot() {
    let k = CubicSpline::<3>::new(0.1).unwrap();
    let h = 0.1;
    let below = h * (1.0 - 1e-12);
    let above = h * (1.0 + 1e-12);
    assert!(rel(k.w(below), k.w(above)) < 1e-10);
    assert!(rel(k.dw_dr(below), k.dw_dr(above)) < 1e-10);
    assert!(rel(k.f(below), k.f(above)) < 1e-10);
}

/// Only 1, 2 and 3 dimensions have a normalisation.
#[test]
fn rejects_unsupported_dimensions() {
    assert_eq!(
        WendlandC2::<0>::new(1.0).unwrap_err(),
        KernelError::UnsupportedDimension { dimension: 0 }
    );
    assert_eq!(
        WendlandC2::<4>::new(1.0).unwrap_err(),
        KernelError::UnsupportedDimension { dimension: 4 }
    );
    assert_eq!(
        CubicSpline::<4>::new(1.0).unwrap_err(),
        KernelError::UnsupportedDimension { dimension: 4 }
    );
    assert!(CubicSpline::<5>::new(1.0)
        .unwrap_err()
        .to_string()
        .contains("dimension"));
}

/// Names and accessors.
#[test]
fn accessors() {
    let k = WendlandC2::<2>::new(0.25).unwrap();
    assert_eq!(k.smoothing_length(), 0.25);
    assert_eq!(k.support_radius(), 0.5);
    assert_eq!(<WendlandC2<2> as Kernel<2>>::NAME, "wendland");
    assert_eq!(<CubicSpline<3> as Kernel<3>>::NAME, "cubic");
}

/// The SIMD lane forms are the scalar kernels bit for bit, including at and
/// beyond the support radius, for both kernels in 1-, 2- and 3-D.
fn lanes_match_scalar<const D: usize, K: Kernel<D>>(k: K) {
    let s = k.support_radius();
    let mut rs: Vec<f64> = (0..=2000).map(|i| 1.25 * s * i as f64 / 2000.0).collect();
    rs.extend([0.5 * s, s, s * (1.0 - 1e-15), s * (1.0 + 1e-15)]);
    const L: usize = sph_kernels::F64_LANES;
    while rs.len() % L != 0 {
        rs.push(0.0);
    }
    for c in rs.chunks(L) {
        let r = sph_kernels::F64Lanes::new(std::array::from_fn(|l| c[l]));
        let (w, f) = (k.w_lanes(r).to_array(), k.f_lanes(r).to_array());
        for l in 0..L {
            assert_eq!(
                w[l].to_bits(),
                k.w(c[l]).to_bits(),
                "{} w({})",
                K::NAME,
                c[l]
            );
            assert_eq!(
                f[l].to_bits(),
                k.f(c[l]).to_bits(),
                "{} f({})",
                K::NAME,
                c[l]
            );
        }
    }
}

#[test]
fn simd_lanes_equal_scalar_kernels() {
    let h = 0.0137;
    lanes_match_scalar(WendlandC2::<1>::new(h).unwrap());
    lanes_match_scalar(WendlandC2::<2>::new(h).unwrap());
    lanes_match_scalar(WendlandC2::<3>::new(h).unwrap());
    lanes_match_scalar(CubicSpline::<1>::new(h).unwrap());
    lanes_match_scalar(CubicSpline::<2>::new(h).unwrap());
    lanes_match_scalar(CubicSpline::<3>::new(h).unwrap());
}

/// The single-precision lane forms stay within 2·10⁻⁶ of the kernel's
/// largest value (`W(0)`, `|F(0)|`) at every distance, and are exactly 0 at
/// and beyond the support radius: what the `f32` pair sweep relies on. A
/// wrong coefficient or a lost branch would miss by orders of magnitude.
fn f32_lanes_match_f64<const D: usize, K: Kernel<D>>(k: K) {
    let s = k.support_radius();
    let (w0, f0) = (k.w(0.0), k.f(0.0).abs());
    let rs: Vec<f64> = (0..4000).map(|i| 1.25 * s * i as f64 / 3999.0).collect();
    for c in rs.chunks_exact(8) {
        let r = sph_kernels::f32x8::new(std::array::from_fn(|l| c[l] as f32));
        let (w, f) = (k.w_lanes_f32(r).to_array(), k.f_lanes_f32(r).to_array());
        for l in 0..8 {
            // The distance the lane saw, rounded to f32.
            let x = c[l] as f32 as f64;
            assert!(
                (w[l] as f64 - k.w(x)).abs() <= 2e-6 * w0,
                "{} {D}-D w({x}): {} against {}",
                K::NAME,
                w[l],
                k.w(x)
            );
            assert!(
                (f[l] as f64 - k.f(x)).abs() <= 2e-6 * f0,
                "{} {D}-D f({x}): {} against {}",
                K::NAME,
                f[l],
                k.f(x)
            );
            if x >= s {
                assert_eq!((w[l], f[l]), (0.0, 0.0), "{} beyond the support", K::NAME);
            }
        }
    }
}

#[test]
fn single_precision_lanes_follow_the_kernels() {
    for h in [0.0137, 2.5e-5, 3.0] {
        f32_lanes_match_f64(WendlandC2::<2>::new(h).unwrap());
        f32_lanes_match_f64(WendlandC2::<3>::new(h).unwrap());
        f32_lanes_match_f64(CubicSpline::<2>::new(h).unwrap());
        f32_lanes_match_f64(CubicSpline::<3>::new(h).unwrap());
    }
}
