//! Modified dynamic boundary conditions (mDBC, English et al. 2022,
//! Comput. Part. Mech. 9:1–15): the density (and, for the viscous terms,
//! the velocity) of each boundary particle from the fluid around its ghost
//! node.
//!
//! For a boundary particle `b` with ghost node `r_g` (its mirror image
//! through the wall face, see `wall_geometry`), over the fluid particles
//! `f` within the kernel support of `r_g`, with `ω_f = V_f W(|r_g − r_f|)`
//! and the scaled linear basis `p_f = (1, (r_f − r_g)/h)`:
//!
//! ```text
//! A = Σ_f ω_f p_f p_fᵀ                    (the moment matrix of the MLS filter)
//! β = A⁻¹ Σ_f ω_f ρ̂_f p_f,  ρ̂ = ρ/ρ0      (linear fit of the relative density)
//! ρ̂_g = β_0,   ∇ρ̂_g = (β_1 … β_D)/h
//! ρ_b = ρ0_b · max(1, ρ̂_g + (r_b − r_g)·∇ρ̂_g)
//! ```
//!
//! The fit reproduces linear fields exactly (the hydrostatic density of a
//! tank at rest), also where the free surface cuts the support. Where the
//! support is too empty for a fit to be extrapolated safely (kernel sum
//! `Σ ω` below [`MIN_KERNEL_SUM`], or `A` singular or with a 1-norm
//! condition number above [`MAX_CONDITION`]: the ghost of a floor particle
//! under a thin surge front), `ρ̂_g` is the Shepard mean `Σ ω ρ̂ / Σ ω` and
//! the gradient is dropped (without that limit a floor particle under the
//! front of the Martin & Moyce column took 2.3 ρ0 at 0.016 s); where no
//! fluid is near, the boundary particle is at rest density. The relative
//! density ρ/ρ0 is what is fitted, so that a wall touching fluids of
//! different rest densities takes a density of its own phase (exactly the
//! plain `ρ` fit for one fluid). Boundary particles never go below their
//! rest density (no suction, as for DBC).
//!
//! The velocity at the ghost node, `v_g`, is the value of the same fit
//! (Shepard where it falls back, the wall's own where no fluid is near);
//! the boundary particle's velocity in the viscous terms is `2 v_w − v_g`
//! (no-slip) or `v_g + 2((v_w − v_g)·n) n` (free slip), `n` the unit
//! normal along `r_g − r_b`. Its velocity in the continuity equation and
//! the artificial viscosity stays the wall's own.

use crate::config::Slip;
use crate::forces::Packed;
use crate::grid::{NeighbourGrid, Runs};
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;
use sph_kernels::Kernel;

type M4 = SMatrix<f64, 4, 4>;

/// Smallest kernel sum `Σ V W` at the ghost node for the linear fit; below
/// it (a ghost near the free surface or under a thin front) the Shepard
/// mean is used. A ghost Δx/2 inside a resting fluid has about 0.6; at the
/// free surface it is about ½.
pub const MIN_KERNEL_SUM: f64 = 0.4;

/// Largest 1-norm condition number of the (scaled) moment matrix for the
/// linear fit; a full support gives about 10, a half-filled one about 100.
pub const MAX_CONDITION: f64 = 1e3;

/// Particles per task of the pass (boundary particles come in clusters).
const CHUNK: usize = 256;

/// 1-norm of a 4×4 matrix.
fn norm1(m: &M4) -> f64 {
    (0..4)
        .map(|j| (0..4).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Counters of one mDBC pass.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MdbcStats {
    /// Boundary particles set by the linear fit.
    pub linear: u64,
    /// Boundary particles set by the Shepard mean (singular fit).
    pub shepard: u64,
    /// Boundary particles without fluid near their ghost (rest density).
    pub dry: u64,
}

impl MdbcStats {
    pub(crate) fn merge(self, o: Self) -> Self {
        Self {
            linear: self.linear + o.linear,
            shepard: self.shepard + o.shepard,
            dry: self.dry + o.dry,
        }
    }
}

/// What the ghost-node fit gives for one point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GhostFit<const D: usize> {
    /// Fitted relative density at the point (ρ/ρ0).
    pub value: f64,
    /// Its gradient (1/m; zero for the Shepard fallback).
    pub gradient: SVector<f64, D>,
    /// Fitted velocity at the point (m/s), when asked for.
    pub velocity: SVector<f64, D>,
    /// 0 linear, 1 Shepard, 2 no fluid near.
    pub order: u8,
}

/// Linear fit of `field(k)` (and, with `with_velocity`, of the fluid
/// velocity) over the fluid particles in the support of `point`, from the
/// packed arrays in cell order.
#[inline]
pub(crate) fn fit_at<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    point: &SVector<f64, D>,
    runs: &mut Runs,
    field: impl Fn(usize) -> f64,
    with_velocity: bool,
) -> GhostFit<D> {
    let inv_h = 1.0 / kernel.smoothing_length();
    let s2 = grid.support_squared();
    let mut a = M4::zeros();
    let mut rhs = SVector::<f64, 4>::zeros();
    let mut vrhs = [SVector::<f64, 4>::zeros(); D];
    grid.segments_into(point, runs);
    for &(k0, k1, shift) in runs.as_slice() {
        let (k0, k1) = (k0 as usize, k1 as usize);
        if pk.fluid_before[k1] == pk.fluid_before[k0] {
            continue;
        }
        for k in k0..k1 {
            if pk.tag[k] < 0.0 {
                continue;
            }
            // r = r_k − r_g (the periodic shift is added to r_g − r_k).
            let mut r = SVector::<f64, D>::zeros();
            for d in 0..D {
                r[d] = pk.pos[d][k] - point[d];
            }
            r[0] -= shift;
            let r2 = r.norm_squared();
            if r2 >= s2 {
                continue;
            }
            let w = kernel.w(r2.sqrt()) * pk.volume[k];
            let mut p = SVector::<f64, 4>::zeros();
            p[0] = 1.0;
            for d in 0..D {
                p[d + 1] = r[d] * inv_h;
            }
            let wp = p * w;
            a += wp * p.transpose();
            rhs += wp * field(k);
            if with_velocity {
                for d in 0..D {
                    vrhs[d] += wp * pk.vel[d][k];
                }
            }
        }
    }
    let wsum = a[(0, 0)];
    if wsum <= 0.0 {
        return GhostFit {
            value: f64::NAN,
            gradient: SVector::zeros(),
            velocity: SVector::zeros(),
            order: 2,
        };
    }
    for d in (D + 1)..4 {
        a[(d, d)] = 1.0;
    }
    let inverse = if wsum >= MIN_KERNEL_SUM {
        a.try_inverse()
            .filter(|inv| (norm1(&a) * norm1(inv)) <= MAX_CONDITION)
    } else {
        None
    };
    match inverse {
        Some(inv) => {
            let beta = inv * rhs;
            let velocity = if with_velocity {
                SVector::from_fn(|d, _| (inv * vrhs[d])[0])
            } else {
                SVector::zeros()
            };
            GhostFit {
                value: beta[0],
                gradient: SVector::from_fn(|d, _| beta[d + 1] * inv_h),
                velocity,
                order: 0,
            }
        }
        None => GhostFit {
            value: rhs[0] / wsum,
            gradient: SVector::zeros(),
            velocity: SVector::from_fn(|d, _| vrhs[d][0] / wsum),
            order: 1,
        },
    }
}

/// The mDBC pass over every particle in cell order: for boundary particles
/// the density from the ghost-node fit into `rho_out[k]` and, with `slip`,
/// the velocity in the viscous terms into `vel_out` (fluid particles: their
/// own velocity; their `rho_out` entries are left as they are).
///
/// `ghost(k)` is the ghost offset `r_g − r_b` of sorted index `k`,
/// `wall_rest(k)` the rest density of its phase, `fluid_rest[phase]` the
/// fluids'. Each particle is computed alone, so the result does not depend
/// on the number of threads.
#[allow(clippy::too_many_arguments)]
pub(crate) fn mdbc_pass<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    ghost: impl Fn(usize) -> SVector<f64, D> + Sync,
    wall_rest: impl Fn(usize) -> f64 + Sync,
    fluid_rest: &[f64],
    slip: Option<Slip>,
    rho_out: &mut [f64],
    vel_out: &mut [Vec<f64>; D],
) -> MdbcStats {
    let n = grid.sorted().len();
    let rel = |k: usize| pk.density[k] / fluid_rest[pk.tag[k] as usize];
    let with_velocity = slip.is_some();
    // The velocity arrays are split into the same chunks as the densities.
    let mut vel_chunks: Vec<[&mut [f64]; D]> = Vec::with_capacity(n.div_ceil(CHUNK));
    {
        let mut rest: [&mut [f64]; D] = vel_out.each_mut().map(|v| &mut v[..n]);
        while !rest[0].is_empty() {
            let take = rest[0].len().min(CHUNK);
            let mut head: [&mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
            for d in 0..D {
                let (h, t) = std::mem::take(&mut rest[d]).split_at_mut(take);
                head[d] = h;
                rest[d] = t;
            }
            vel_chunks.push(head);
        }
    }
    rho_out[..n]
        .par_chunks_mut(CHUNK)
        .zip(vel_chunks.into_par_iter())
        .enumerate()
        .map(|(c, (rhos, mut vels))| {
            let mut st = MdbcStats::default();
            let mut runs = Runs::default();
            for (j, rho) in rhos.iter_mut().enumerate() {
                let k = c * CHUNK + j;
                let vw = SVector::<f64, D>::from_fn(|d, _| pk.vel[d][k]);
                if pk.tag[k] >= 0.0 {
                    if with_velocity {
                        for d in 0..D {
                            vels[d][j] = vw[d];
                        }
                    }
                    continue;
                }
                let rb = SVector::<f64, D>::from_fn(|d, _| pk.pos[d][k]);
                let off = ghost(k);
                let rg = rb + off;
                let fit = fit_at(kernel, grid, pk, &rg, &mut runs, rel, with_velocity);
                let rho0 = wall_rest(k);
                let (value, vg) = match fit.order {
                    2 => {
                        st.dry += 1;
                        (1.0, vw)
                    }
                    o => {
                        if o == 0 {
                            st.linear += 1;
                        } else {
                            st.shepard += 1;
                        }
                        (fit.value - fit.gradient.dot(&off), fit.velocity)
                    }
                };
                *rho = rho0
                    * if value.is_finite() {
                        value.max(1.0)
                    } else {
                        value
                    };
                if let Some(slip) = slip {
                    let v = match slip {
                        Slip::NoSlip => vw * 2.0 - vg,
                        Slip::FreeSlip => {
                            let len = off.norm();
                            if len > 0.0 {
                                let nrm = off / len;
                                vg + nrm * (2.0 * (vw - vg).dot(&nrm))
                            } else {
                                vw * 2.0 - vg
                            }
                        }
                    };
                    for d in 0..D {
                        vels[d][j] = v[d];
                    }
                }
            }
            let _ = &mut vels;
            st
        })
        .reduce(MdbcStats::default, MdbcStats::merge)
}
