//! Discrete consistency of the kernels on particle lattices.
//!
//! For a particle `a` inside a lattice of spacing `dx` (square in 2-D, cubic
//! in 3-D, a line in 1-D) with particle volumes `V_b = dx^D` and a support that
//! is completely filled, SPH interpolation relies on three sums:
//!
//! * partition of unity   `Σ_b W_ab V_b ≈ 1`,
//! * vanishing gradient   `Σ_b ∇_a W_ab V_b ≈ 0`,
//! * linear consistency   `Σ_b (r_b − r_a) ⊗ ∇_a W_ab V_b ≈ I`.
//!
//! (Sign of the last one: with `u = r_b − r_a`, `∇_a W_ab = −∇W(u)`, and
//! `−∫ u ⊗ ∇W(u) du = +I ∫ W du = I` by parts. Written with `r_ab = r_a − r_b`
//! it reads `−Σ_b r_ab ⊗ ∇_a W_ab V_b ≈ I`.)
//!
//! Two kinds of test:
//!
//! 1. Perfect lattice, `a` on a node, `h/dx` swept over [1.2, 2.0] in steps of
//!    0.01: the sums are pure lattice-quadrature errors of the kernel.
//!    By symmetry the gradient sum is zero to rounding.
//! 2. Jittered lattice (every particle, `a` included, moved by an independent
//!    uniform random offset of up to ±0.1 dx per coordinate), proptest over
//!    `h/dx` in [1.2, 2.0] and the jitter seed. Jitter adds a quadrature
//!    *noise* that is first order in the offsets and much larger than the
//!    lattice error at small `h/dx` (see `noise` below): with ±0.1 dx the
//!    partition of unity alone scatters by σ ≈ 3–4 % at h/dx = 1.2 in 2-D, for
//!    any normalised kernel. A fixed tolerance of 2 % cannot hold there, so
//!    the test checks instead that the jittered sums stay within 6 σ of the
//!    perfect-lattice sums, σ being the first-order noise predicted from the
//!    kernel itself, and that σ itself is below a bound derived from it.
//!
//! `cargo test --release -p sph-kernels --test lattice -- --ignored --nocapture`
//! prints the worst cases over a dense sweep (`lattice_report`).

use nalgebra::SVector;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sph_kernels::{CubicSpline, Kernel, WendlandC2};

/// Maximum jitter, as a fraction of `dx`, per coordinate.
const JITTER: f64 = 0.1;
/// Lattice spacing (m); all results are scale-free in `h/dx`.
const DX: f64 = 0.01;
/// Number of sums: 1 (Σ W V) + D (Σ ∇W V) + D² (Σ u ⊗ ∇W V), D ≤ 3.
const NQ: usize = 13;

/// SplitMix64: a small, fast, deterministic generator for the jitter.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    fn symmetric(&mut self) -> f64 {
        2.0 * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// Offsets `u_b = r_b − r_a` from the centre particle `a` to every other
/// particle of a lattice of `(2n+1)^D` nodes, `n` chosen so that the support
/// `2h` (plus the jitter) lies well inside. `jitter` is the maximum offset per
/// coordinate as a fraction of `dx`, applied to `a` and to every `b`.
fn neighbour_offsets<const D: usize>(h: f64, jitter: f64, seed: u64) -> Vec<SVector<f64, D>> {
    let mut rng = SplitMix64(seed);
    let n = (2.0 * h / DX).ceil() as i64 + 2;
    let side = (2 * n + 1) as usize;
    let ra = SVector::<f64, D>::from_fn(|_, _| jitter * DX * rng.symmetric());
    let mut out = Vec::with_capacity(side.pow(D as u32));
    for idx in 0..side.pow(D as u32) {
        let mut rest = idx;
        let mut node = SVector::<f64, D>::zeros();
        for d in 0..D {
            node[d] = ((rest % side) as i64 - n) as f64;
            rest /= side;
        }
        let rb = SVector::<f64, D>::from_fn(|d, _| (node[d] + jitter * rng.symmetric()) * DX);
        if node != SVector::<f64, D>::zeros() {
            out.push(rb - ra);
        }
    }
    out
}

/// Contribution of one neighbour at offset `u = r_b − r_a` to the sums:
/// `[W V, (∇_a W V)_j, (u_i (∇_a W)_j V)]`, with `∇_a W_ab = grad_w(r_ab)`,
/// `r_ab = −u`.
fn terms<K: Kernel<D>, const D: usize>(k: &K, u: &SVector<f64, D>) -> [f64; NQ] {
    let v = DX.powi(D as i32);
    let mut out = [0.0; NQ];
    out[0] = v * k.w(u.norm());
    let g = k.grad_w(&(-u));
    for j in 0..D {
        out[1 + j] = v * g[j];
        for i in 0..D {
            out[1 + D + i * D + j] = v * u[i] * g[j];
        }
    }
    out
}

/// The three sums over a set of neighbours, plus the self term `W(0) V`.
fn sums<K: Kernel<D>, const D: usize>(k: &K, offsets: &[SVector<f64, D>]) -> [f64; NQ] {
    let mut s = [0.0; NQ];
    s[0] = k.w(0.0) * DX.powi(D as i32);
    for u in offsets {
        for (acc, t) in s.iter_mut().zip(terms(k, u)) {
            *acc += t;
        }
    }
    s
}

/// The exact continuum values of the sums: 1, 0, I.
fn ideal<const D: usize>() -> [f64; NQ] {
    let mut s = [0.0; NQ];
    s[0] = 1.0;
    for i in 0..D {
        s[1 + D + i * D + i] = 1.0;
    }
    s
}

/// First-order standard deviation of each sum under independent uniform
/// jitter `±δ` (`δ = jitter·dx`) of `a` and of every `b`.
///
/// Each sum is `S = Σ_b T(u_b)` with `u_b = x_b − x_a + δ_b − δ_a`, so to first
/// order `ΔS = Σ_b J_b·δ_b − (Σ_b J_b)·δ_a`, `J_b = ∇_u T(x_b − x_a)`. With
/// independent components of variance `δ²/3` this gives
/// `σ² = (δ²/3) (Σ_b |J_b|² + |Σ_b J_b|²)`. `J_b` is taken by central
/// differences of `T` on the perfect lattice.
fn noise<K: Kernel<D>, const D: usize>(
    k: &K,
    lattice: &[SVector<f64, D>],
    jitter: f64,
) -> [f64; NQ] {
    let eps = 1e-6 * k.smoothing_length();
    let mut sum_sq = [0.0; NQ];
    let mut sum_j = [[0.0; 3]; NQ];
    for u in lattice {
        for c in 0..D {
            let mut up = *u;
            let mut um = *u;
            up[c] += eps;
            um[c] -= eps;
            let (tp, tm) = (terms(k, &up), terms(k, &um));
            for q in 0..NQ {
                let j = (tp[q] - tm[q]) / (2.0 * eps);
                sum_sq[q] += j * j;
                sum_j[q][c] += j;
            }
        }
    }
    let var = (jitter * DX).powi(2) / 3.0;
    std::array::from_fn(|q| {
        (var * (sum_sq[q] + sum_j[q].iter().map(|j| j * j).sum::<f64>())).sqrt()
    })
}

/// Errors of a set of sums: `(|Σ W V − 1|, h |Σ ∇W V|, max_ij |M − I|_ij)`.
fn errors<const D: usize>(s: &[f64; NQ], h: f64) -> (f64, f64, f64) {
    let id = ideal::<D>();
    let pu = (s[0] - id[0]).abs();
    let grad = h * (1..=D).map(|q| s[q] * s[q]).sum::<f64>().sqrt();
    let m = (1 + D..1 + D + D * D)
        .map(|q| (s[q] - id[q]).abs())
        .fold(0.0, f64::max);
    (pu, grad, m)
}

/// Perfect-lattice tolerances per kernel, dimension and `h/dx`:
/// `(partition of unity, h |Σ ∇W V|, max |M − I|)`.
///
/// The partition of unity meets 2 % and the gradient vanishes by symmetry
/// (to rounding) for both kernels in every dimension over the whole range.
/// The linear-consistency matrix meets 3 % everywhere except for the
/// Wendland C2 kernel at the bottom of the range: its error is 3.6 % at
/// h/dx = 1.2 in 2-D (below 3 % from h/dx ≈ 1.28) and 5.8 % at h/dx = 1.2 in
/// 1-D (below 3 % from h/dx ≈ 1.34); 3-D stays below 2.2 %. The Wendland
/// kernel is more sharply peaked than the cubic spline for the same `h` and
/// needs more neighbours per `h` (DualSPHysics for example uses `h ≈ 1.7 dx`
/// in 2-D). Below h/dx = 1.35 it therefore gets 4 % in 2-D and 6 % in 1-D,
/// stated here rather than hidden.
fn lattice_tolerances(name: &str, d: usize, h_over_dx: f64) -> (f64, f64, f64) {
    let m = match (name, d) {
        ("wendland", 1) if h_over_dx < 1.35 => 0.06,
        ("wendland", 2) if h_over_dx < 1.35 => 0.04,
        _ => 0.03,
    };
    (0.02, 1e-12, m)
}

/// Upper bounds on the first-order jitter noise σ (±0.1 dx) of the three
/// sums, as a function of `dx/h`. A sum of `N ~ (h/dx)^D` independent terms,
/// each of size `~ V/h^D = (dx/h)^D` and each moved by `~ δ/h = 0.1 (dx/h)`
/// relative, scatters by `σ ~ √N (dx/h)^D 0.1 (dx/h) = c (dx/h)^(D/2 + 1)`.
/// The constants `c` are the measured maxima of `σ / (dx/h)^(D/2+1)` over
/// the range in 1-, 2- and 3-D (`lattice_report`), rounded up by ~25 %.
/// For the Wendland kernel at h/dx = 1.2 in 2-D this gives σ ≤ 4.9 %
/// (partition of unity),
/// 0.12/h (gradient) and 5.6 % (identity).
fn noise_bound(name: &str, d: usize, dx_over_h: f64) -> (f64, f64, f64) {
    let s = dx_over_h.powf(d as f64 / 2.0 + 1.0);
    let (cp, cg, cm) = match name {
        "wendland" => (0.07, 0.17, 0.08),
        _ => (0.06, 0.14, 0.09),
    };
    (cp * s, cg * s, cm * s)
}

/// Perfect-lattice check at one `h/dx`.
fn check_perfect<K: Kernel<D>, const D: usize>(k: K) {
    let h = k.smoothing_length();
    let lattice = neighbour_offsets::<D>(h, 0.0, 0);
    let (pu, grad, m) = errors::<D>(&sums(&k, &lattice), h);
    let ratio = h / DX;
    let (tp, tg, tm) = lattice_tolerances(K::NAME, D, ratio);
    assert!(
        pu <= tp,
        "{} D={D} h/dx={ratio:.2}: |ΣWV − 1| = {pu:.3e} > {tp}",
        K::NAME
    );
    assert!(
        grad <= tg,
        "{} D={D} h/dx={ratio:.2}: h|Σ∇WV| = {grad:.3e} > {tg}",
        K::NAME
    );
    assert!(
        m <= tm,
        "{} D={D} h/dx={ratio:.2}: max|M − I| = {m:.3e} > {tm}",
        K::NAME
    );
}

/// Jittered-lattice check for one `h/dx` and seed: every sum within 6 σ of
/// its perfect-lattice value, and σ within the derived bound. A 6 σ band on a
/// sum of many independent terms has a false-alarm rate far below 1e-6 per
/// case; the proptest seed is fixed in addition, so the test is reproducible.
fn check_jittered<K: Kernel<D>, const D: usize>(k: K, seed: u64) -> Result<(), TestCaseError> {
    let h = k.smoothing_length();
    let ratio = h / DX;
    let lattice = neighbour_offsets::<D>(h, 0.0, 0);
    let jittered = neighbour_offsets::<D>(h, JITTER, seed);
    let s0 = sums(&k, &lattice);
    let s1 = sums(&k, &jittered);
    let sigma = noise(&k, &lattice, JITTER);
    for q in 0..1 + D + D * D {
        let dev = (s1[q] - s0[q]).abs();
        prop_assert!(
            dev <= 6.0 * sigma[q],
            "{} D={D} h/dx={ratio:.3} seed={seed}: sum #{q} moved by {dev:.3e} = {:.2} σ",
            K::NAME,
            dev / sigma[q]
        );
    }
    let (bp, bg, bm) = noise_bound(K::NAME, D, DX / h);
    let sp = sigma[0];
    let sg = h * (1..=D).map(|q| sigma[q]).fold(0.0, f64::max);
    let sm = (1 + D..1 + D + D * D).map(|q| sigma[q]).fold(0.0, f64::max);
    prop_assert!(
        sp <= bp && sg <= bg && sm <= bm,
        "σ = ({sp:.3e}, {sg:.3e}, {sm:.3e}) above bound ({bp:.3e}, {bg:.3e}, {bm:.3e})"
    );
    // Perfect-lattice part must hold as well (this particle's own support).
    let (tp, _, tm) = lattice_tolerances(K::NAME, D, ratio);
    let (pu, grad, m) = errors::<D>(&s1, h);
    prop_assert!(pu <= tp + 6.0 * sp, "ΣWV − 1 = {pu:.3e}");
    prop_assert!(grad <= 6.0 * (D as f64).sqrt() * sg, "h|Σ∇WV| = {grad:.3e}");
    prop_assert!(m <= tm + 6.0 * sm, "max|M − I| = {m:.3e}");
    Ok(())
}

fn ratios() -> impl Iterator<Item = f64> {
    (0..=80).map(|i| 1.2 + 0.01 * i as f64)
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed_1a77_1ce5),
        ..ProptestConfig::default()
    }
}

macro_rules! lattice_tests {
    ($modname:ident, $kernel:ident, $d:literal, $cases:expr) => {
        mod $modname {
            use super::*;
            type K = $kernel<$d>;

            #[test]
            fn perfect_lattice_sums() {
                for ratio in ratios() {
                    check_perfect(K::new(ratio * DX).unwrap());
                }
            }

            proptest! {
                #![proptest_config(config($cases))]
                #[test]
                fn jittered_lattice_sums(ratio in 1.2f64..=2.0, seed in any::<u64>()) {
                    check_jittered(K::new(ratio * DX).unwrap(), seed)?;
                }
            }
        }
    };
}

lattice_tests!(wendland_1d, WendlandC2, 1, 256);
lattice_tests!(wendland_2d, WendlandC2, 2, 128);
lattice_tests!(wendland_3d, WendlandC2, 3, 64);
lattice_tests!(cubic_1d, CubicSpline, 1, 256);
lattice_tests!(cubic_2d, CubicSpline, 2, 128);
lattice_tests!(cubic_3d, CubicSpline, 3, 64);

/// Worst cases over a dense sweep, printed (run with `--ignored --nocapture`).
fn report<K: Kernel<D>, const D: usize>(new: fn(f64) -> K, seeds: u64) {
    let mut perfect = (0.0f64, 0.0f64, 0.0f64);
    let mut at = (0.0, 0.0, 0.0);
    let mut jit = (0.0f64, 0.0f64, 0.0f64);
    let mut jat = (0.0, 0.0, 0.0);
    let mut zmax = 0.0f64;
    let mut c = (0.0f64, 0.0f64, 0.0f64);
    for ratio in ratios() {
        let k = new(ratio * DX);
        let h = k.smoothing_length();
        let lattice = neighbour_offsets::<D>(h, 0.0, 0);
        let s0 = sums(&k, &lattice);
        let e = errors::<D>(&s0, h);
        let upd = |best: &mut (f64, f64, f64), at: &mut (f64, f64, f64), e: (f64, f64, f64)| {
            if e.0 > best.0 {
                best.0 = e.0;
                at.0 = ratio;
            }
            if e.1 > best.1 {
                best.1 = e.1;
                at.1 = ratio;
            }
            if e.2 > best.2 {
                best.2 = e.2;
                at.2 = ratio;
            }
        };
        upd(&mut perfect, &mut at, e);
        let sigma = noise(&k, &lattice, JITTER);
        let s = (DX / h).powf(D as f64 / 2.0 + 1.0);
        c.0 = c.0.max(sigma[0] / s);
        c.1 =
            c.1.max(h * (1..=D).map(|q| sigma[q]).fold(0.0, f64::max) / s);
        c.2 =
            c.2.max((1 + D..1 + D + D * D).map(|q| sigma[q]).fold(0.0, f64::max) / s);
        for seed in 0..seeds {
            let s1 = sums(&k, &neighbour_offsets::<D>(h, JITTER, seed));
            upd(&mut jit, &mut jat, errors::<D>(&s1, h));
            for q in 0..1 + D + D * D {
                zmax = zmax.max((s1[q] - s0[q]).abs() / sigma[q]);
            }
        }
    }
    println!(
        "{:8} {D}-D perfect: |ΣWV−1| {:.2e} (h/dx {:.2}), h|Σ∇WV| {:.1e}, max|M−I| {:.2e} (h/dx {:.2})",
        K::NAME, perfect.0, at.0, perfect.1, perfect.2, at.2
    );
    println!(
        "{:8} {D}-D ±{JITTER}dx : |ΣWV−1| {:.2e} (h/dx {:.2}), h|Σ∇WV| {:.2e} (h/dx {:.2}), max|M−I| {:.2e} (h/dx {:.2}); max z {zmax:.2}; σ/(dx/h)^(D/2+1) ≤ ({:.3}, {:.3}, {:.3})",
        K::NAME, jit.0, jat.0, jit.1, jat.1, jit.2, jat.2, c.0, c.1, c.2
    );
}

#[test]
#[ignore = "prints a report; run with --ignored --nocapture"]
fn lattice_report() {
    report::<_, 1>(|h| WendlandC2::<1>::new(h).unwrap(), 200);
    report::<_, 2>(|h| WendlandC2::<2>::new(h).unwrap(), 100);
    report::<_, 3>(|h| WendlandC2::<3>::new(h).unwrap(), 25);
    report::<_, 1>(|h| CubicSpline::<1>::new(h).unwrap(), 200);
    report::<_, 2>(|h| CubicSpline::<2>::new(h).unwrap(), 100);
    report::<_, 3>(|h| CubicSpline::<3>::new(h).unwrap(), 25);
}
