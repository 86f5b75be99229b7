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
use crate::forces::{chunks_in_runs, hsum, load, Packed, PackedRun};
use crate::grid::{NeighbourGrid, Runs};
use nalgebra::SVector;
use rayon::prelude::*;
use sph_kernels::{f64x2, Kernel};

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

/// 1-norm of the leading `n × n` block.
fn norm1(m: &[[f64; 4]; 4], n: usize) -> f64 {
    (0..n)
        .map(|j| (0..n).map(|i| m[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Inverse of the leading `n × n` block (n ≤ 4) by Gauss–Jordan elimination
/// with partial pivoting; `None` when a pivot vanishes. (A 3 × 3 or 4 × 4
/// system per boundary particle and evaluation: written out here, as the
/// general inverse of nalgebra's 4 × 4 storage cost about as much as the
/// sums.)
fn inverse(a: &[[f64; 4]; 4], n: usize) -> Option<[[f64; 4]; 4]> {
    let mut m = *a;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for c in 0..n {
        let mut p = c;
        for r in c + 1..n {
            if m[r][c].abs() > m[p][c].abs() {
                p = r;
            }
        }
        // A zero (or NaN) pivot: singular.
        if m[p][c].abs().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        m.swap(c, p);
        inv.swap(c, p);
        let d = 1.0 / m[c][c];
        for j in 0..n {
            m[c][j] *= d;
            inv[c][j] *= d;
        }
        for r in 0..n {
            if r != c {
                let f = m[r][c];
                if f != 0.0 {
                    for j in 0..n {
                        m[r][j] -= f * m[c][j];
                        inv[r][j] -= f * inv[c][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// `(M b)_0`, the first entry of a product with the leading block.
fn first_of(m: &[[f64; 4]; 4], b: &[f64; 4], n: usize) -> f64 {
    (0..n).map(|j| m[0][j] * b[j]).sum()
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

/// Linear fit of `field` (per lane, from the sorted index of its first
/// lane) and, with `with_velocity`, of the fluid velocity, over the fluid
/// particles in the support of `point`, from the packed arrays in cell
/// order, two candidates at a time.
#[inline]
pub(crate) fn fit_at<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &PackedRun<'_, D>,
    point: &SVector<f64, D>,
    runs: &mut Runs,
    field: impl Fn(usize) -> f64x2,
    with_velocity: bool,
) -> GhostFit<D> {
    let kernel = *kernel;
    let h = kernel.smoothing_length();
    let inv_h = f64x2::splat(1.0 / h);
    // Upper triangle of A over the D + 1 basis functions, the fitted
    // field's and the velocity's right-hand sides.
    let mut am = [f64x2::ZERO; 10];
    let mut rhs = [f64x2::ZERO; 4];
    let mut vrhs = [[f64x2::ZERO; 4]; D];
    // The upper triangle of the (D + 1) × (D + 1) moment matrix, flat.
    let tri: &[(usize, usize)] = match D {
        1 => &[(0, 0), (0, 1), (1, 1)],
        2 => &[(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)],
        _ => &[
            (0, 0),
            (0, 1),
            (0, 2),
            (0, 3),
            (1, 1),
            (1, 2),
            (1, 3),
            (2, 2),
            (2, 3),
            (3, 3),
        ],
    };
    runs.clear();
    grid.for_each_segment(point, |k0, k1, shift| {
        if !pk.dry(k0, k1) {
            runs.push(k0, k1, shift);
        }
    });
    chunks_in_runs::<D, true, _>(
        pk,
        point,
        runs,
        grid.support_squared(),
        |k, r, r2, fluid| {
            let w = fluid.select(kernel.w_lanes(r2.sqrt()), f64x2::ZERO) * load(pk.volume, k);
            // Basis (1, (r_g − r_f)/h): r is r_g − r_f here.
            let mut p = [f64x2::ONE; 4];
            for d in 0..D {
                p[d + 1] = r[d] * inv_h;
            }
            let mut wp = [f64x2::ZERO; 4];
            for i in 0..=D {
                wp[i] = p[i] * w;
            }
            for (m, &(i, j)) in am.iter_mut().zip(tri) {
                *m += wp[i] * p[j];
            }
            let f = field(k);
            for i in 0..=D {
                rhs[i] += wp[i] * f;
            }
            if with_velocity {
                for d in 0..D {
                    let v = load(pk.vel[d], k);
                    for i in 0..=D {
                        vrhs[d][i] += wp[i] * v;
                    }
                }
            }
        },
    );
    let n = D + 1;
    let mut a = [[0.0; 4]; 4];
    for (m, &(i, j)) in am.iter().zip(tri) {
        let v = hsum(*m);
        a[i][j] = v;
        a[j][i] = v;
    }
    let b: [f64; 4] = std::array::from_fn(|i| if i < n { hsum(rhs[i]) } else { 0.0 });
    let vb: [[f64; 4]; D] = std::array::from_fn(|d| {
        std::array::from_fn(|i| if i < n { hsum(vrhs[d][i]) } else { 0.0 })
    });
    let wsum = a[0][0];
    if wsum <= 0.0 {
        return GhostFit {
            value: f64::NAN,
            gradient: SVector::zeros(),
            velocity: SVector::zeros(),
            order: 2,
        };
    }
    let inv = if wsum >= MIN_KERNEL_SUM {
        inverse(&a, n).filter(|inv| norm1(&a, n) * norm1(inv, n) <= MAX_CONDITION)
    } else {
        None
    };
    match inv {
        Some(inv) => {
            let beta: [f64; 4] = std::array::from_fn(|i| (0..n).map(|j| inv[i][j] * b[j]).sum());
            let velocity = if with_velocity {
                SVector::from_fn(|d, _| first_of(&inv, &vb[d], n))
            } else {
                SVector::zeros()
            };
            // The basis holds r_g − r_f, so the gradient is −β/h.
            GhostFit {
                value: beta[0],
                gradient: SVector::from_fn(|d, _| -beta[d + 1] / h),
                velocity,
                order: 0,
            }
        }
        None => GhostFit {
            value: b[0] / wsum,
            gradient: SVector::zeros(),
            velocity: SVector::from_fn(|d, _| vb[d][0] / wsum),
            order: 1,
        },
    }
}

/// The mDBC pass over every particle in cell order: for boundary particles
/// the density from the ghost-node fit into `rho_out[k]` and, with `slip`,
/// the velocity in the viscous terms into `vel_out` (fluid particles: their
/// own velocity; their `rho_out` entries are left as they are).
///
/// A boundary particle is fitted where `wanted(k)`: the solver asks for
/// those that had a fluid neighbour in the last evaluation (all of them in
/// the first). The others have no fluid within their support, so their
/// density acts on nothing; they are left at rest density and counted as
/// dry. A particle the fluid reaches is fitted from the next evaluation on,
/// a time step later. (Leaving the outer layer of a 3-layer wall at rest
/// density for good, on geometry alone, moved the Lobovsky impulse at H/60
/// from −4 % to −10 %: in an impact the fluid comes within its reach.)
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
    wanted: impl Fn(usize) -> bool + Sync,
    wall_rest: impl Fn(usize) -> f64 + Sync,
    fluid_rest: &[f64],
    slip: Option<Slip>,
    rho_out: &mut [f64],
    vel_out: &mut [Vec<f64>; D],
    rel_scratch: &mut Vec<f64>,
) -> MdbcStats {
    let n = grid.sorted().len();
    let lanes = pk.lanes(n);
    let pk = &lanes;
    // ρ/ρ0 of the fluid lanes (walls are masked out); with one rest density
    // for every fluid no per-lane lookup, else a pass that writes it.
    let uniform = fluid_rest
        .iter()
        .all(|r| *r == fluid_rest[0])
        .then(|| f64x2::splat(1.0 / fluid_rest[0]));
    if uniform.is_none() {
        rel_scratch.resize(n + crate::forces::LANES, 0.0);
        rel_scratch[..n]
            .par_chunks_mut(4 * CHUNK)
            .enumerate()
            .for_each(|(c, out)| {
                for (j, o) in out.iter_mut().enumerate() {
                    let k = c * 4 * CHUNK + j;
                    let t = pk.tag[k];
                    *o = if t >= 0.0 {
                        pk.density[k] / fluid_rest[t as usize]
                    } else {
                        0.0
                    };
                }
            });
    }
    let rel_arr = &*rel_scratch;
    let rel = |k: usize| match uniform {
        Some(inv) => load(pk.density, k) * inv,
        None => load(rel_arr, k),
    };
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
                let fit = if wanted(k) {
                    fit_at(kernel, grid, pk, &(rb + off), &mut runs, rel, with_velocity)
                } else {
                    GhostFit {
                        value: f64::NAN,
                        gradient: SVector::zeros(),
                        velocity: SVector::zeros(),
                        order: 2,
                    }
                };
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
