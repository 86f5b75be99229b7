//! Direction weights that make the full-stress form's fourth kernel moment
//! isotropic around each particle.
//!
//! The full-stress form (`ViscousForm::FullStress`) is consistent with
//! `∇·(2μD)` only where `C = Σ_b w_b e e e e` (`w_b = V_b (−F(r)) r²`,
//! `e = r_ab/r`) is the isotropic `c (δδ + δδ + δδ)`. A particle lattice
//! is not: on a square lattice with h = 1.3 Δx the shear component is 0.81
//! of its isotropic value and the axial one 1.03, so the shear viscosity
//! along the lattice, and a frictional material's strength, are 19 % low.
//!
//! Each particle `a` gets a weight `g_a(e) = Σ_q c_q e^{m_q}` over the
//! monomials of degree four (5 in 2-D, 15 in 3-D; on the unit sphere they
//! span every even polynomial of degree ≤ 4), chosen so that the weighted
//! moment `Σ_b w_b g_a(e_b) e e e e` is isotropic with the trace of the
//! unweighted one: `M c = t`, `M_pq = Σ_b w_b e^{m_p + m_q}` (a Gram
//! matrix), `t_p = (Σ_b w_b)/(d(d + 2)) · I4_p`, where `I4_p` is the
//! component of `δδ + δδ + δδ` for the index multiset `m_p` (the product of
//! `(n − 1)!!` over the exponents, 0 if one is odd). A neighbourhood that
//! is already isotropic gets `g = 1`; the trace is kept, so the kernel's
//! truncation at a free surface is left as the Morris form has it. A pair
//! takes `g_ab = ½ (g_a(e) + g_b(e))` (`g_a(e)` for a wall neighbour),
//! which keeps the matrix symmetric, floored at 0, which keeps it positive
//! semi-definite. A singular `M` (too few distinct directions) leaves
//! `g = 1`.
//!
//! Hand-written: a 5 × 5 or 15 × 15 solve per particle, in the fixed order
//! of the grid (the same bits on any thread count).

/// The exponents of the monomials of degree four in `D` variables, in a
/// fixed order.
pub(crate) fn quartic_exponents<const D: usize>() -> Vec<[u8; D]> {
    let mut out = Vec::new();
    let mut e = [0u8; D];
    fn fill<const D: usize>(d: usize, left: u8, e: &mut [u8; D], out: &mut Vec<[u8; D]>) {
        if d == D - 1 {
            e[d] = left;
            out.push(*e);
            return;
        }
        for k in (0..=left).rev() {
            e[d] = k;
            fill(d + 1, left - k, e, out);
        }
    }
    fill(0, 4, &mut e, &mut out);
    out
}

/// `e^m = Π_i e_i^{m_i}`.
#[inline]
fn monomial<const D: usize>(e: &[f64; D], m: &[u8]) -> f64 {
    let mut p = 1.0;
    for (ei, &k) in e.iter().zip(m) {
        for _ in 0..k {
            p *= ei;
        }
    }
    p
}

/// `Π (n − 1)!!` over the exponents (0 if one is odd): the component of
/// `δ_ij δ_kl + δ_ik δ_jl + δ_il δ_jk` for the multiset `m`.
fn isotropic_component(m: &[u8]) -> f64 {
    let mut p = 1.0;
    for &n in m {
        if n % 2 == 1 {
            return 0.0;
        }
        let mut k = n as i32 - 1;
        while k > 1 {
            p *= k as f64;
            k -= 2;
        }
    }
    p
}

/// The coefficients of `g ≡ 1 = (e·e)²` in the quartic basis.
pub(crate) fn unit_weight<const D: usize>(exps: &[[u8; D]]) -> Vec<f64> {
    // (Σ e_i²)² = Σ over multisets of the multinomial 2!/(Π (n_i/2)!).
    exps.iter()
        .map(|m| {
            if m.iter().any(|&n| n % 2 == 1) {
                0.0
            } else {
                let halves: Vec<u8> = m.iter().map(|&n| n / 2).collect();
                let fact = |n: u8| (1..=n as u32).product::<u32>() as f64;
                2.0 / halves.iter().map(|&k| fact(k)).product::<f64>()
            }
        })
        .collect()
}

/// Most monomials of degree four (15, in 3-D).
const MAX_TERMS: usize = 15;

/// Accumulates one particle's moment system from its neighbours
/// (`(w_b, e_b)`) and solves it; writes the coefficients into `out`.
pub(crate) fn solve_weights<const D: usize>(
    exps: &[[u8; D]],
    neighbours: &[(f64, [f64; D])],
    out: &mut [f64],
) {
    let n = exps.len();
    assert!(n <= MAX_TERMS, "{n} quartic terms");
    // Stack arrays: this runs per particle and step.
    let mut m = [0.0; MAX_TERMS * MAX_TERMS];
    let mut t = [0.0; MAX_TERMS];
    let mut total = 0.0;
    let mut mono = [0.0; MAX_TERMS];
    for (w, e) in neighbours {
        total += w;
        for (p, mp) in mono[..n].iter_mut().zip(exps) {
            *p = monomial(e, mp);
        }
        for p in 0..n {
            let wp = w * mono[p];
            for q in p..n {
                m[p * n + q] += wp * mono[q];
            }
        }
    }
    for p in 0..n {
        for q in 0..p {
            m[p * n + q] = m[q * n + p];
        }
    }
    let scale = total / (D * (D + 2)) as f64;
    for (tp, mp) in t.iter_mut().zip(exps) {
        *tp = scale * isotropic_component(mp);
    }
    if total > 0.0 && gauss(&mut m[..n * n], &mut t[..n], n) {
        out.copy_from_slice(&t[..n]);
    } else {
        out.copy_from_slice(&unit_weight(exps));
    }
}

/// `g(e) = Σ_q c_q e^{m_q}`.
#[inline]
pub(crate) fn weight<const D: usize>(exps: &[[u8; D]], c: &[f64], e: &[f64; D]) -> f64 {
    exps.iter().zip(c).map(|(m, c)| c * monomial(e, m)).sum()
}

/// Solves `a x = b` in place (`b` becomes `x`) by Gaussian elimination with
/// partial pivoting; false when a pivot is below 10⁻¹⁰ of the largest
/// diagonal entry (singular).
fn gauss(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    let big = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    if big <= 0.0 {
        return false;
    }
    for c in 0..n {
        let piv = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .unwrap_or(c);
        if a[piv * n + c].abs() < 1e-10 * big {
            return false;
        }
        if piv != c {
            for j in 0..n {
                a.swap(c * n + j, piv * n + j);
            }
            b.swap(c, piv);
        }
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            if f != 0.0 {
                for j in c..n {
                    a[r * n + j] -= f * a[c * n + j];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for j in c + 1..n {
            s -= a[c * n + j] * b[j];
        }
        b[c] = s / a[c * n + c];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directions of a square lattice around a particle, Wendland-like
    /// weights: the corrected moment is isotropic, the shear component
    /// equal to a third of the axial one.
    #[test]
    fn lattice_moment_becomes_isotropic() {
        let exps = quartic_exponents::<2>();
        assert_eq!(exps.len(), 5);
        let h = 1.3;
        let mut nb = Vec::new();
        for i in -3i32..=3 {
            for j in -3i32..=3 {
                let r = ((i * i + j * j) as f64).sqrt();
                if r > 0.0 && r < 2.0 * h {
                    let q = r / h;
                    let w = q * q * (1.0 - 0.5 * q).powi(3);
                    nb.push((w, [i as f64 / r, j as f64 / r]));
                }
            }
        }
        let moment = |c: &[f64], m: [u8; 2]| -> f64 {
            nb.iter()
                .map(|(w, e)| w * weight(&exps, c, e) * monomial(e, &m))
                .sum()
        };
        let one = unit_weight(&exps);
        let (xxxx, xxyy) = (moment(&one, [4, 0]), moment(&one, [2, 2]));
        assert!(
            (xxyy / (xxxx / 3.0) - 1.0).abs() > 0.1,
            "the lattice is anisotropic"
        );
        let mut c = vec![0.0; 5];
        solve_weights(&exps, &nb, &mut c);
        let (cxxxx, cxxyy, cxxxy) = (moment(&c, [4, 0]), moment(&c, [2, 2]), moment(&c, [3, 1]));
        assert!(
            (cxxyy / (cxxxx / 3.0) - 1.0).abs() < 1e-12,
            "{cxxyy} {cxxxx}"
        );
        assert!(cxxxy.abs() < 1e-12);
        // The trace is kept.
        assert!(
            (cxxxx + 2.0 * cxxyy + moment(&c, [0, 4]) - (xxxx + 2.0 * xxyy + moment(&one, [0, 4])))
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn an_isotropic_ring_keeps_unit_weights() {
        let exps = quartic_exponents::<2>();
        // 24 directions at equal angles: an isotropic fourth moment.
        let nb: Vec<(f64, [f64; 2])> = (0..24)
            .map(|k| {
                let t = k as f64 * std::f64::consts::PI / 12.0;
                (0.7, [t.cos(), t.sin()])
            })
            .collect();
        let mut c = vec![0.0; 5];
        solve_weights(&exps, &nb, &mut c);
        for (_, e) in &nb {
            assert!(
                (weight(&exps, &c, e) - 1.0).abs() < 1e-12,
                "{}",
                weight(&exps, &c, e)
            );
        }
    }

    #[test]
    fn a_cubic_lattice_moment_becomes_isotropic() {
        let exps = quartic_exponents::<3>();
        assert_eq!(exps.len(), 15);
        let mut nb = Vec::new();
        for i in -2i32..=2 {
            for j in -2i32..=2 {
                for k in -2i32..=2 {
                    let r = ((i * i + j * j + k * k) as f64).sqrt();
                    if r > 0.0 && r < 2.6 {
                        let q = r / 1.3;
                        let w = q * q * (1.0 - 0.5 * q).powi(3);
                        nb.push((w, [i as f64 / r, j as f64 / r, k as f64 / r]));
                    }
                }
            }
        }
        let mut c = vec![0.0; 15];
        solve_weights(&exps, &nb, &mut c);
        let moment = |m: [u8; 3]| -> f64 {
            nb.iter()
                .map(|(w, e)| w * weight(&exps, &c, e) * monomial(e, &m))
                .sum()
        };
        let (xxxx, xxyy, xxyz) = (moment([4, 0, 0]), moment([2, 2, 0]), moment([2, 1, 1]));
        assert!((xxyy / (xxxx / 3.0) - 1.0).abs() < 1e-10, "{xxyy} {xxxx}");
        assert!(xxyz.abs() < 1e-12 && (moment([0, 0, 4]) / xxxx - 1.0).abs() < 1e-10);
    }
}
