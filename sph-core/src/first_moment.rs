//! The first-moment matrix of the kernel gradient over a particle's
//! neighbours and the small dense algebra on it, shared by particle
//! shifting's free-surface test (`solver/shifting_pass.rs`, which sums it
//! per particle with [`FirstMoment`]) and the kernel-gradient correction
//! of the pressure term (`gradient_correction.rs`, which sums the same
//! matrix pair by pair on the sweep's bands and takes its smallest
//! eigenvalue and inverse here).
//!
//! With `r_ab = x_a − x_b` (m), `V_b = m_b/ρ_b` (m^D) and
//! `∇_a W_ab = F(r) r_ab` (`F = (1/r) dW/dr`, 1/m^(D+2)),
//!
//! `M_a = Σ_b V_b (x_b − x_a) ⊗ ∇_a W_ab = −Σ_b V_b F(r) r_ab ⊗ r_ab`
//!
//! (dimensionless, symmetric): the SPH gradient `Σ_b V_b (φ_b − φ_a) ∇_a W_ab`
//! of a linear field `φ = g·x` is `M_a g`. It is `I` for the exact
//! integral in a full support, `0.9974 I` on a square lattice with Wendland
//! C2 at h = 1.5 Δx, and its smallest eigenvalue `λ` falls to about 0.5 at
//! a flat free surface (half a support).
//!
//! Closed forms for D ≤ 3 (no iteration): the smallest eigenvalue (the
//! trigonometric form of Smith 1961, Commun. ACM 4:168, in 3-D) and
//! Cramer's rule.

use nalgebra::{SMatrix, SVector};

/// `M_a` summed one neighbour at a time ([`add`](Self::add)).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FirstMoment<const D: usize>(SMatrix<f64, D, D>);

impl<const D: usize> FirstMoment<D> {
    /// No neighbour yet.
    #[inline]
    pub(crate) fn zeros() -> Self {
        Self(SMatrix::zeros())
    }

    /// Adds the neighbour with `grad = V_b ∇_a W_ab` (1/m) at `r = r_ab` (m).
    #[inline]
    pub(crate) fn add(&mut self, grad: &SVector<f64, D>, r: &SVector<f64, D>) {
        self.0 -= grad * r.transpose();
    }

    /// The matrix, symmetrised (it is symmetric by construction up to
    /// rounding).
    #[inline]
    pub(crate) fn matrix(&self) -> SMatrix<f64, D, D> {
        (self.0 + self.0.transpose()) * 0.5
    }
}

/// Smallest eigenvalue of a symmetric `D × D` matrix (D ≤ 3; closed forms,
/// the trigonometric one of Smith 1961 in 3-D).
pub(crate) fn smallest_eigenvalue<const D: usize>(m: &SMatrix<f64, D, D>) -> f64 {
    match D {
        1 => m[(0, 0)],
        2 => {
            let (a, b, d) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
            0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt()
        }
        _ => {
            let p1 = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
            let q = (m[(0, 0)] + m[(1, 1)] + m[(2, 2)]) / 3.0;
            let p2 = (m[(0, 0)] - q).powi(2)
                + (m[(1, 1)] - q).powi(2)
                + (m[(2, 2)] - q).powi(2)
                + 2.0 * p1;
            if p2 <= 0.0 {
                return q;
            }
            let p = (p2 / 6.0).sqrt();
            let mut b = *m;
            for k in 0..3 {
                b[(k, k)] -= q;
            }
            let b = b / p;
            let r = (det3(&b) / 2.0).clamp(-1.0, 1.0);
            let phi = r.acos() / 3.0;
            // The smallest of q + 2p cos(φ + 2πk/3).
            q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
        }
    }
}

/// Determinant of the leading 3 × 3 block.
fn det3<const D: usize>(m: &SMatrix<f64, D, D>) -> f64 {
    m[(0, 0)] * (m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)])
        - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
        + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)])
}

/// `m⁻¹ b` for a `D × D` matrix (D ≤ 3, Cramer's rule), `None` where `m`
/// is singular to within 10⁻¹² of the product of its diagonal.
pub(crate) fn solve<const D: usize>(
    m: &SMatrix<f64, D, D>,
    b: &SVector<f64, D>,
) -> Option<SVector<f64, D>> {
    let det = match D {
        1 => m[(0, 0)],
        2 => m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        _ => det3(m),
    };
    let scale = (0..D).map(|k| m[(k, k)].abs()).product::<f64>();
    if !(det.abs() > 1e-12 * scale && det.is_finite()) {
        return None;
    }
    let mut x = SVector::<f64, D>::zeros();
    for c in 0..D {
        let mut mc = *m;
        for r in 0..D {
            mc[(r, c)] = b[r];
        }
        x[c] = match D {
            1 => mc[(0, 0)],
            2 => mc[(0, 0)] * mc[(1, 1)] - mc[(0, 1)] * mc[(1, 0)],
            _ => det3(&mc),
        } / det;
    }
    Some(x)
}

/// `M⁻¹` of a symmetric `m`, symmetrised; `None` where `m` is singular
/// (see [`solve`]).
pub(crate) fn inverse<const D: usize>(m: &SMatrix<f64, D, D>) -> Option<SMatrix<f64, D, D>> {
    let mut inv = SMatrix::<f64, D, D>::zeros();
    for c in 0..D {
        let col = solve(m, &SVector::<f64, D>::from_fn(|r, _| (r == c) as u8 as f64))?;
        inv.set_column(c, &col);
    }
    Some((inv + inv.transpose()) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::{inverse, smallest_eigenvalue, solve};
    use nalgebra::{Matrix2, Matrix3, Vector3};

    #[test]
    fn smallest_eigenvalues_of_symmetric_matrices() {
        let m2 = Matrix2::new(2.0, 1.0, 1.0, 2.0);
        assert!((smallest_eigenvalue(&m2) - 1.0).abs() < 1e-14);
        let m3 = Matrix3::new(2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 2.0);
        let exact = 2.0 - 2f64.sqrt();
        assert!((smallest_eigenvalue(&m3) - exact).abs() < 1e-12);
        assert_eq!(smallest_eigenvalue(&Matrix3::<f64>::identity()), 1.0);
        let d = Matrix3::new(0.5, 0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0);
        assert!((smallest_eigenvalue(&d) - 0.5).abs() < 1e-12);
        let x = solve(&m3, &Vector3::new(1.0, 0.0, 1.0)).unwrap();
        assert!((m3 * x - Vector3::new(1.0, 0.0, 1.0)).norm() < 1e-12);
        assert!(solve(&Matrix3::<f64>::zeros(), &Vector3::x()).is_none());
        let inv = inverse(&m3).unwrap();
        assert!((inv * m3 - Matrix3::identity()).norm() < 1e-12);
        assert!(inverse(&Matrix2::<f64>::zeros()).is_none());
    }
}
