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
use crate::forces::{chunks_in_runs, hsum, lane_mask, load, Packed, PackedRun, LANES};
use crate::grid::{NeighbourGrid, Runs};
use crate::parts::{part_count, run_parts};
use nalgebra::SVector;
use sph_kernels::{F64Lanes, Kernel};

/// Smallest kernel sum `Σ V W` at the ghost node for the linear fit; below
/// it (a ghost near the free surface or under a thin front) the Shepard
/// mean is used. A ghost Δx/2 inside a resting fluid has about 0.6; at the
/// free surface it is about ½.
pub const MIN_KERNEL_SUM: f64 = 0.4;

/// Largest 1-norm condition number of the (scaled) moment matrix for the
/// linear fit; a full support gives about 10, a half-filled one about 100.
pub const MAX_CONDITION: f64 = 1e3;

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
    /// Fitted value at the point (ρ/ρ0 in the pass, Pa for a pressure probe).
    pub value: f64,
    /// Its gradient (1/m; zero for the Shepard fallback).
    pub gradient: SVector<f64, D>,
    /// Fitted velocity at the point (m/s), when asked for.
    pub velocity: SVector<f64, D>,
    /// 0 linear, 1 Shepard, 2 no fluid near.
    pub order: u8,
}

/// The upper triangle of the (D + 1) × (D + 1) moment matrix, flat.
const fn triangle(d: usize) -> &'static [(usize, usize)] {
    match d {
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
    }
}

/// The sums of a linear fit, [`LANES`] at a time: the upper triangle of
/// `A`, the fitted field's and the velocity's right-hand sides.
struct FitSums<const D: usize> {
    am: [F64Lanes; 10],
    rhs: [F64Lanes; 4],
    vrhs: [[F64Lanes; 4]; D],
    inv_h: F64Lanes,
}

impl<const D: usize> FitSums<D> {
    fn new(h: f64) -> Self {
        Self {
            am: [F64Lanes::ZERO; 10],
            rhs: [F64Lanes::ZERO; 4],
            vrhs: [[F64Lanes::ZERO; 4]; D],
            inv_h: F64Lanes::splat(1.0 / h),
        }
    }

    /// Adds two samples at offsets `r = r_g − r_f` with weights `w = V W`
    /// (zero in masked lanes), field values `f` and velocities `v`.
    #[inline(always)]
    fn add(&mut self, r: &[F64Lanes; D], w: F64Lanes, f: F64Lanes, v: Option<[F64Lanes; D]>) {
        // Basis (1, (r_g − r_f)/h).
        let mut p = [F64Lanes::ONE; 4];
        for d in 0..D {
            p[d + 1] = r[d] * self.inv_h;
        }
        let mut wp = [F64Lanes::ZERO; 4];
        for i in 0..=D {
            wp[i] = p[i] * w;
        }
        for (m, &(i, j)) in self.am.iter_mut().zip(triangle(D)) {
            *m += wp[i] * p[j];
        }
        for i in 0..=D {
            self.rhs[i] += wp[i] * f;
        }
        if let Some(v) = v {
            for d in 0..D {
                for i in 0..=D {
                    self.vrhs[d][i] += wp[i] * v[d];
                }
            }
        }
    }

    /// The fit at the point (see the module doc for the fallbacks).
    fn solve(&self, h: f64, with_velocity: bool) -> GhostFit<D> {
        let n = D + 1;
        let mut a = [[0.0; 4]; 4];
        for (m, &(i, j)) in self.am.iter().zip(triangle(D)) {
            let v = hsum(*m);
            a[i][j] = v;
            a[j][i] = v;
        }
        let b: [f64; 4] = std::array::from_fn(|i| if i < n { hsum(self.rhs[i]) } else { 0.0 });
        let vb: [[f64; 4]; D] = std::array::from_fn(|d| {
            std::array::from_fn(|i| if i < n { hsum(self.vrhs[d][i]) } else { 0.0 })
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
                let beta: [f64; 4] =
                    std::array::from_fn(|i| (0..n).map(|j| inv[i][j] * b[j]).sum());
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
}

/// Linear fit of `field` (per lane, from the sorted index of its first
/// lane) over the fluid particles in the support of `point`, from the
/// packed arrays in cell order, two candidates at a time (for probes; the
/// pass uses [`FluidArrays`]).
#[inline]
pub(crate) fn fit_at<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &PackedRun<'_, D>,
    point: &SVector<f64, D>,
    runs: &mut Runs,
    field: impl Fn(usize) -> F64Lanes,
) -> GhostFit<D> {
    let kernel = *kernel;
    let h = kernel.smoothing_length();
    let mut sums = FitSums::<D>::new(h);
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
            let w = fluid.select(kernel.w_lanes(r2.sqrt()), F64Lanes::ZERO) * load(pk.volume, k);
            sums.add(r, w, field(k), None);
        },
    );
    sums.solve(h, false)
}

/// The fluid particles alone, in cell order (index `fluid_before[k]` for
/// the fluid particle at sorted index `k`), padded by [`LANES`]: what the
/// ghost-node fits read, without the boundary particles' lanes that a fit
/// over the packed arrays masks out (about 40 % of the candidates of a
/// floor particle's ghost).
#[derive(Debug, Clone)]
pub(crate) struct FluidArrays<const D: usize> {
    pos: [Vec<f64>; D],
    vel: [Vec<f64>; D],
    volume: Vec<f64>,
    /// ρ/ρ0.
    relative: Vec<f64>,
}

impl<const D: usize> Default for FluidArrays<D> {
    fn default() -> Self {
        Self {
            pos: std::array::from_fn(|_| Vec::new()),
            vel: std::array::from_fn(|_| Vec::new()),
            volume: Vec::new(),
            relative: Vec::new(),
        }
    }
}

impl<const D: usize> FluidArrays<D> {
    /// Gathers the fluid particles of `pk` (`n` sorted indices).
    fn gather(&mut self, pk: &PackedRun<'_, D>, n: usize, fluid_rest: &[f64]) {
        let nf = pk.fluid_before[n] as usize;
        let len = nf + LANES;
        for v in self
            .pos
            .iter_mut()
            .chain(self.vel.iter_mut())
            .chain([&mut self.volume, &mut self.relative])
        {
            v.resize(len, 0.0);
        }
        // In parts of whole sorted ranges; part c writes the compact range
        // of its fluid particles.
        let parts = part_count().max(1);
        let step = n.div_ceil(parts).max(1);
        let mut bounds: Vec<(usize, usize)> = (0..n.div_ceil(step))
            .map(|c| (c * step, ((c + 1) * step).min(n)))
            .collect();
        if bounds.is_empty() {
            bounds.push((0, 0));
        }
        let Self {
            pos,
            vel,
            volume,
            relative,
        } = self;
        // Split every compact array at the parts' fluid counts.
        let mut rest_pos: [&mut [f64]; D] = pos.each_mut().map(|v| &mut v[..nf]);
        let mut rest_vel: [&mut [f64]; D] = vel.each_mut().map(|v| &mut v[..nf]);
        let (mut rest_vol, mut rest_rel) = (&mut volume[..nf], &mut relative[..nf]);
        let mut jobs = Vec::with_capacity(bounds.len());
        for &(k0, k1) in &bounds {
            let take = (pk.fluid_before[k1] - pk.fluid_before[k0]) as usize;
            let mut p: [&mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
            let mut v: [&mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
            for d in 0..D {
                let (h, t) = std::mem::take(&mut rest_pos[d]).split_at_mut(take);
                p[d] = h;
                rest_pos[d] = t;
                let (h, t) = std::mem::take(&mut rest_vel[d]).split_at_mut(take);
                v[d] = h;
                rest_vel[d] = t;
            }
            let (vo, t) = std::mem::take(&mut rest_vol).split_at_mut(take);
            rest_vol = t;
            let (re, t) = std::mem::take(&mut rest_rel).split_at_mut(take);
            rest_rel = t;
            jobs.push((k0, k1, p, v, vo, re));
        }
        run_parts(jobs.into_iter(), |(k0, k1, p, v, vo, re)| {
            let mut j = 0;
            for k in k0..k1 {
                let t = pk.tag[k];
                if t >= 0.0 {
                    for d in 0..D {
                        p[d][j] = pk.pos[d][k];
                        v[d][j] = pk.vel[d][k];
                    }
                    vo[j] = pk.volume[k];
                    re[j] = pk.density[k] / fluid_rest[t as usize];
                    j += 1;
                }
            }
        });
    }

    /// The linear fit of ρ/ρ0 (and, with `with_velocity`, of the velocity)
    /// at `point` over the fluid in its support.
    #[inline]
    fn fit<K: Kernel<D>>(
        &self,
        kernel: &K,
        grid: &NeighbourGrid<D>,
        fluid_before: &[u32],
        point: &SVector<f64, D>,
        runs: &mut Runs,
        with_velocity: bool,
    ) -> GhostFit<D> {
        let kernel = *kernel;
        let h = kernel.smoothing_length();
        let s2 = F64Lanes::splat(grid.support_squared());
        let mut sums = FitSums::<D>::new(h);
        runs.clear();
        grid.for_each_segment(point, |k0, k1, shift| {
            let (f0, f1) = (fluid_before[k0] as usize, fluid_before[k1] as usize);
            if f1 > f0 {
                runs.push(f0, f1, shift);
            }
        });
        for &(k0, k1, shift) in runs.as_slice() {
            let (k0, k1) = (k0 as usize, k1 as usize);
            let origin = shift.origin(point);
            let mut k = k0;
            while k < k1 {
                let mut r = [F64Lanes::ZERO; D];
                for d in 0..D {
                    r[d] = F64Lanes::splat(origin[d]) - load(&self.pos[d], k);
                }
                r[0] += F64Lanes::splat(shift.x());
                let mut r2 = r[0] * r[0];
                for d in 1..D {
                    r2 += r[d] * r[d];
                }
                let mut inside = r2.simd_lt(s2);
                if k1 - k < LANES {
                    inside &= lane_mask(k1 - k);
                }
                if inside.any() {
                    let w = inside.select(kernel.w_lanes(r2.sqrt()), F64Lanes::ZERO)
                        * load(&self.volume, k);
                    let v = with_velocity.then(|| std::array::from_fn(|d| load(&self.vel[d], k)));
                    sums.add(&r, w, load(&self.relative, k), v);
                }
                k += LANES;
            }
        }
        sums.solve(h, with_velocity)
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
    fluid: &mut FluidArrays<D>,
) -> MdbcStats {
    let n = grid.sorted().len();
    let lanes = pk.lanes(n);
    let pk = &lanes;
    fluid.gather(pk, n, fluid_rest);
    let fluid = &*fluid;
    let with_velocity = slip.is_some();
    // Fluid particles keep their own velocity in the viscous terms.
    if with_velocity {
        for d in 0..D {
            vel_out[d][..n].copy_from_slice(&pk.vel[d][..n]);
        }
    }
    // The boundary particles to fit, split evenly into one part per thread
    // (they come in clusters in cell order, the floor first: chunks of the
    // sorted range left a thread idle a third of the pass).
    let mut stats = MdbcStats::default();
    let mut todo: Vec<u32> = Vec::new();
    for k in 0..n {
        if pk.tag[k] < 0.0 {
            if wanted(k) {
                todo.push(k as u32);
            } else {
                // No fluid near: rest density, its own velocity (2 v_w − v_w).
                rho_out[k] = wall_rest(k);
                stats.dry += 1;
            }
        }
    }
    let len = todo.len().div_ceil(part_count()).max(1);
    let results = run_parts(todo.chunks(len), |ks| {
        let mut st = MdbcStats::default();
        let mut runs = Runs::default();
        let out: Vec<(f64, SVector<f64, D>)> = ks
            .iter()
            .map(|&k| {
                let k = k as usize;
                let vw = SVector::<f64, D>::from_fn(|d, _| pk.vel[d][k]);
                let rb = SVector::<f64, D>::from_fn(|d, _| pk.pos[d][k]);
                let off = ghost(k);
                let fit = fluid.fit(
                    kernel,
                    grid,
                    pk.fluid_before,
                    &(rb + off),
                    &mut runs,
                    with_velocity,
                );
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
                let rho = wall_rest(k)
                    * if value.is_finite() {
                        value.max(1.0)
                    } else {
                        value
                    };
                let v = match slip {
                    None | Some(Slip::NoSlip) => vw * 2.0 - vg,
                    Some(Slip::FreeSlip) => {
                        let len = off.norm();
                        if len > 0.0 {
                            let nrm = off / len;
                            vg + nrm * (2.0 * (vw - vg).dot(&nrm))
                        } else {
                            vw * 2.0 - vg
                        }
                    }
                };
                (rho, v)
            })
            .collect();
        (st, out)
    });
    for ((st, out), ks) in results.into_iter().flatten().zip(todo.chunks(len)) {
        stats = stats.merge(st);
        for (&k, (rho, v)) in ks.iter().zip(out) {
            let k = k as usize;
            rho_out[k] = rho;
            if with_velocity {
                for d in 0..D {
                    vel_out[d][k] = v[d];
                }
            }
        }
    }
    stats
}
