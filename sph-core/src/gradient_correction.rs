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
//! The sums `Σ_b V_b F r ⊗ r` are taken pair by pair on the bands of the
//! pair sweep (as the strain-rate pass, `strain_rate.rs`): one kernel
//! evaluation serves both particles (`V_b` to `a`, `V_a` to `b`), and the
//! bands fix the order of every sum, so the results are the same on any
//! number of threads. Then each particle turns its own sums into `L` in
//! place. A per-particle gather that visited each pair from both sides
//! (the shifting pass's loop, `FirstMoment`) cost as much as the rest of a
//! step (`sph compare`, 2-D dam break with mDBC: 1.96× the wall time).
//! Only the eigenvalue, the solve and the inverse are shared with the
//! shifting pass (`first_moment.rs`). `D(D+1)/2` arrays of `f64` per
//! particle while on, no other storage.

use crate::config::GradientCorrection;
use crate::first_moment::{inverse, smallest_eigenvalue};
use crate::forces::{hsum, load, separation, Packed, PackedRun, LANES};
use crate::grid::{NeighbourGrid, Runs};
use crate::parts::{part_len, run_parts};
use crate::strain_rate::View;
use crate::sweep::{add_lanes, plan_bands, sweep_bands, Band, BandLoad, MAX_COLOURS};
use nalgebra::{SMatrix, SVector};
use sph_kernels::{F64Lanes, Kernel};
use std::sync::atomic::AtomicU64;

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

/// The bands of the moment pass and their timing (the order of its sums;
/// empty while the correction is off).
#[derive(Debug, Default)]
pub(crate) struct CorrectionBands {
    bands: [Vec<Band>; MAX_COLOURS],
    band_ns: Vec<AtomicU64>,
}

/// Fills `pk.correction` (cell order) for the first `n` particles: the
/// moment sums pair by pair on the sweep's bands, then `L` from each
/// particle's own sums in place.
pub(crate) fn correction_pass<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &mut Packed<D>,
    gc: &GradientCorrection,
    bands: &mut CorrectionBands,
) -> BandLoad {
    let n = grid.sorted().len();
    let mut out = std::mem::take(&mut pk.correction);
    let load = {
        let lanes = pk.lanes(n);
        let CorrectionBands { bands, band_ns } = bands;
        let timing = plan_bands(grid, bands, band_ns);
        for colour in 0..timing.colours {
            let view = View {
                base: 0,
                g: out.iter_mut().map(|v| &mut v[..]).collect(),
            };
            sweep_bands(
                grid,
                &pk.fluid_before,
                &bands[colour],
                view,
                &timing,
                |band, v| moment_band(kernel, grid, &lanes, band, v),
            );
        }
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
                let l = if lanes.tag[k0 + j] >= 0.0 {
                    // M = −Σ V_b F r ⊗ r from the sums Σ V_b F r ⊗ r.
                    let m = SMatrix::<f64, D, D>::from_fn(|d, e| -slices[sym::<D>(d, e)][j]);
                    correction_matrix(&m, gc)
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
        timing.load()
    };
    pk.correction = out;
    load
}

/// The particles of one band and their forward pairs: `Σ_b V_b F r_i r_j`
/// into each fluid particle's sums, both sides of a pair from one kernel
/// evaluation (a wall's sums are not kept: it pairs with fluid only).
fn moment_band<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    p: &PackedRun<'_, D>,
    (k0, z0, z1, zero_end): Band,
    mut view: View<'_>,
) {
    let base = view.base;
    if zero_end > k0 {
        for s in view.g.iter_mut() {
            s[k0 - base..zero_end - base].fill(0.0);
        }
    }
    // One common length: one bounds check per chunk for every array.
    let len = view.g.first().map_or(0, |s| s.len());
    let g: &mut [&mut [f64]] = &mut view.g;
    for s in g.iter_mut() {
        *s = &mut std::mem::take(s)[..len];
    }
    let (mut own, mut rows) = (Runs::default(), Runs::default());
    let kernel = *kernel;
    let s2 = grid.support_squared();
    grid.for_each_cell_in_layers(z0, z1, |_, ca, k0, k1| {
        grid.forward_rows_into(ca, &mut rows);
        for ka in k0..k1 {
            grid.own_row_forward_into(ka, ca, &mut own);
            let fa = p.tag[ka] >= 0.0;
            let pos_a = SVector::<f64, D>::from_fn(|d, _| p.pos[d][ka]);
            let vola = F64Lanes::splat(p.volume[ka]);
            // Room for the 3-D sums, the most there are.
            const { assert!(components::<D>() <= 6) };
            let mut ma = [F64Lanes::ZERO; 6];
            for &(r0, r1, shift) in own.as_slice().iter().chain(rows.as_slice()) {
                let (r0, r1) = (r0 as usize, r1 as usize);
                // A wall pairs with fluid only.
                if !fa && p.dry(r0, r1) {
                    continue;
                }
                let origin = shift.origin(&pos_a);
                let mut k = r0;
                while k < r1 {
                    let rem = r1 - k;
                    let (r, r2, mut active) = separation(p, &origin, k, rem, shift.x(), s2);
                    let fb = load(p.tag, k).simd_ge(F64Lanes::ZERO);
                    if !fa {
                        active &= fb;
                    }
                    if active.any() {
                        let f = active.select(kernel.f_lanes(r2.sqrt()), F64Lanes::ZERO);
                        let volb = load(p.volume, k);
                        // b's side only where b is fluid.
                        let vol_to_b = fb.select(vola, F64Lanes::ZERO);
                        let i_b = k - base;
                        let full = rem >= LANES || i_b + LANES <= g[0].len();
                        for d in 0..D {
                            let fr = r[d] * f;
                            for e in d..D {
                                let c = sym::<D>(d, e);
                                let t = fr * r[e];
                                if fa {
                                    ma[c] += t * volb;
                                }
                                add_lanes(g[c], i_b, rem, full, t * vol_to_b);
                            }
                        }
                    }
                    k += LANES;
                }
            }
            if fa {
                let ia = ka - base;
                for (c, s) in g.iter_mut().enumerate() {
                    s[ia] += hsum(ma[c]);
                }
            }
        }
    });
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
