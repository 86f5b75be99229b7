//! The kernel-gradient correction of the pressure term (Bonet & Lok 1999,
//! Comput. Methods Appl. Mech. Engrg. 180:97–115), its per-particle pass:
//! before the pair sweep, every fluid particle gets the correction matrix
//! `L_a`, stored in cell order in [`Packed::correction`] (its `D(D+1)/2`
//! upper-triangle components, see [`sym`]). Reads the packed positions,
//! volumes and tags (after the mDBC wall densities); writes only the
//! correction arrays. Off ([`SolverConfig::gradient_correction`] `None`)
//! the arrays are empty and the pass is never called.
//!
//! # The correction
//!
//! With `r_ab = x_a − x_b` (m), `V_b = m_b/ρ_b` (m^D) and
//! `∇_a W_ab = F(r) r_ab`, the first-moment matrix of `first_moment.rs`,
//!
//! `M_a = Σ_b V_b (x_b − x_a) ⊗ ∇_a W_ab` (dimensionless),
//!
//! is summed over every neighbour the sweep's pressure term sees: fluid of
//! every phase and wall particles. All phases, not the particle's own: the
//! pressure sum runs over both sides of an interface, so the operator it
//! corrects is the all-phase one (a same-phase moment would read about 0.5
//! normal to an interface and double the pressure gradient across it).
//! Walls count with their volumes of this evaluation (under mDBC, from the
//! ghost-node densities), as they do in the sweep.
//!
//! `L_a = M_a⁻¹` makes `Σ_b V_b (φ_b − φ_a) L_a ∇_a W_ab` exact for a
//! linear `φ`: on a square lattice with Wendland C2 at h = 1.5 Δx
//! (`M = 0.9974 I`) the uncorrected pressure gradient reads 0.26 % low
//! everywhere, which is what a tank at rest shows as bottom pressure
//! 0.26 % high.
//!
//! # Where `M_a` is ill-conditioned
//!
//! At a free surface the support is half empty (`λ_a`, the smallest
//! eigenvalue of `M_a`, about 0.5), and `M_a⁻¹` would double the gradient
//! normal to the surface. There the correction is blended out:
//! `L_a = I + s (M_a⁻¹ − I)`, `s = t² (3 − 2t)`,
//! `t = clamp((λ_a − λ_id)/(λ_full − λ_id), 0, 1)`
//! ([`GradientCorrection`]; λ_id = 0.55, λ_full = 0.85 by default), a
//! smooth step, so a particle moving through the surface band sees no
//! jump; a singular `M_a` (a lone particle) gets `I`. Wall particles get
//! `I` (their own acceleration is not used; see the sweep for the pair
//! rule).
//!
//! # Determinism and cost
//!
//! Each particle sums its own neighbours in the grid's fixed order
//! (`forces::for_each_neighbour`) and writes only its own entries: the same
//! bits on 1 and N threads. One scalar neighbour pass per force evaluation;
//! `D(D+1)/2` arrays of `f64` per particle while on.

use crate::config::GradientCorrection;
use crate::first_moment::{inverse, smallest_eigenvalue, FirstMoment};
use crate::forces::{for_each_neighbour, Packed};
use crate::grid::NeighbourGrid;
use crate::parts::{part_len, run_parts};
use nalgebra::{SMatrix, SVector};
use sph_kernels::Kernel;

/// Index of component `(d, e)`, `d ≤ e`, of a symmetric `D × D` matrix in
/// its upper triangle taken row by row (2-D: xx, xy, yy; 3-D: xx, xy, xz,
/// yy, yz, zz).
#[inline(always)]
pub(crate) const fn sym<const D: usize>(d: usize, e: usize) -> usize {
    let (d, e) = if d <= e { (d, e) } else { (e, d) };
    d * D - d * (d.saturating_sub(1)) / 2 + (e - d)
}

/// Number of stored components, `D(D+1)/2`.
pub(crate) const fn components<const D: usize>() -> usize {
    D * (D + 1) / 2
}

/// `L` of a particle with first-moment matrix `m` (see the module doc).
pub(crate) fn correction_matrix<const D: usize>(
    m: &SMatrix<f64, D, D>,
    gc: &GradientCorrection,
) -> SMatrix<f64, D, D> {
    let id = SMatrix::<f64, D, D>::identity();
    let lambda = smallest_eigenvalue(m);
    let t = ((lambda - gc.lambda_identity) / (gc.lambda_full - gc.lambda_identity)).clamp(0.0, 1.0);
    // A non-finite moment (NaN) keeps I.
    if t.is_nan() || t <= 0.0 {
        return id;
    }
    let Some(inv) = inverse(m) else {
        return id;
    };
    if t >= 1.0 {
        return inv;
    }
    let s = t * t * (3.0 - 2.0 * t);
    id + (inv - id) * s
}

/// Fills `pk.correction` (cell order) for the first `n` particles.
pub(crate) fn correction_pass<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &mut Packed<D>,
    gc: &GradientCorrection,
) {
    let n = grid.sorted().len();
    let mut out = std::mem::take(&mut pk.correction);
    {
        let lanes = pk.lanes(n);
        let len = part_len(n);
        let mut chunks: Vec<_> = out.iter_mut().map(|v| v[..n].chunks_mut(len)).collect();
        let parts = (0..n.div_ceil(len)).map(|c| {
            let slices: Vec<&mut [f64]> = chunks
                .iter_mut()
                .map(|it| it.next().expect("one chunk per part"))
                .collect();
            (c * len, slices)
        });
        run_parts(parts, |(k0, mut slices)| {
            for j in 0..slices[0].len() {
                let k = k0 + j;
                let l = if lanes.tag[k] >= 0.0 {
                    let mut m = FirstMoment::<D>::zeros();
                    for_each_neighbour(grid, &lanes, k, false, |kb, r, r2| {
                        let r = SVector::<f64, D>::from(r);
                        let grad = r * (kernel.f(r2.sqrt()) * lanes.volume[kb]);
                        m.add(&grad, &r);
                    });
                    correction_matrix(&m.matrix(), gc)
                } else {
                    SMatrix::identity()
                };
                for d in 0..D {
                    for e in d..D {
                        slices[sym::<D>(d, e)][j] = l[(d, e)];
                    }
                }
            }
        });
    }
    pk.correction = out;
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    #[test]
    fn symmetric_indices_cover_the_upper_triangle() {
        assert_eq!([sym::<2>(0, 0), sym::<2>(0, 1), sym::<2>(1, 1)], [0, 1, 2]);
        assert_eq!(sym::<2>(1, 0), 1);
        let all: Vec<usize> = (0..3)
            .flat_map(|d| (d..3).map(move |e| sym::<3>(d, e)))
            .collect();
        assert_eq!(all, vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(components::<3>(), 6);
    }

    #[test]
    fn the_blend_runs_from_the_identity_to_the_inverse() {
        let gc = GradientCorrection::DEFAULT;
        // Full support: the inverse.
        let m = Matrix2::new(0.9974, 0.0, 0.0, 0.9974);
        let l = correction_matrix(&m, &gc);
        assert!((l * m - Matrix2::identity()).norm() < 1e-14);
        // A flat surface (λ = 0.5 along y): the identity.
        let m = Matrix2::new(1.0, 0.0, 0.0, 0.5);
        assert_eq!(correction_matrix(&m, &gc), Matrix2::identity());
        // Half way (λ = 0.7): s = 1/2 exactly.
        let m = Matrix2::new(1.0, 0.0, 0.0, 0.7);
        let l = correction_matrix(&m, &gc);
        assert!((l[(1, 1)] - (1.0 + 0.5 * (1.0 / 0.7 - 1.0))).abs() < 1e-14);
        assert!((l[(0, 0)] - 1.0).abs() < 1e-15);
        // Singular or not finite: the identity.
        assert_eq!(
            correction_matrix(&Matrix2::zeros(), &gc),
            Matrix2::identity()
        );
        let nan = Matrix2::new(f64::NAN, 0.0, 0.0, 1.0);
        assert_eq!(correction_matrix(&nan, &gc), Matrix2::identity());
    }
}
