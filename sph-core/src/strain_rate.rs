//! The velocity gradient of every fluid particle, each pair visited once.
//!
//! `(∇v)_a = Σ_b V_b (ṽ_b − ṽ_a) ⊗ ∇_a W_ab`, with `ṽ` the velocity in
//! the viscous terms (a fluid particle's own, a wall's no-slip velocity).
//! Since `∇_b W_ba = −∇_a W_ab`, a pair gives `(ṽ_b − ṽ_a) ⊗ r_ab F` times
//! `V_b` to `a` and times `V_a` to `b`: one kernel evaluation serves both,
//! as in the fluid sweep (`sweep/`), whose bands and order this pass
//! shares, so its sums are accumulated in the same order on any number of
//! threads. Pairs of two walls are skipped (a wall's gradient is not used);
//! a wall's sums are written but not read. Only the symmetric part is
//! summed, `D = ½(∇v + ∇vᵀ)`: the D diagonal terms and, for `i < j`,
//! `(∇v)_ij + (∇v)_ji` (3 sums in 2-D, 6 in 3-D, against 4 and 9).
//!
//! A per-particle gather that visited each pair from both sides cost the
//! Bingham scenes 66–75 % more than the Newtonian ones.

use crate::forces::{hsum, load, separation, Packed, PackedRun, LANES};
use crate::grid::{NeighbourGrid, Runs};
use crate::sweep::{add_lanes, plan_bands, sweep_bands, Band, BandLoad, BandView, MAX_COLOURS};
use nalgebra::{SMatrix, SVector};
use sph_kernels::{F64Lanes, Kernel};
use std::sync::atomic::AtomicU64;

/// Strain-rate sums in the grid's cell order, padded by [`LANES`]: with
/// `g_ij = Σ_b (ṽ_b − ṽ_a)_i (r_ab F V_b)_j`, first `g_ii` for each axis,
/// then `g_ij + g_ji` for each `i < j` (row by row).
#[derive(Debug, Default)]
pub(crate) struct GradientSums<const D: usize> {
    g: Vec<Vec<f64>>,
    bands: [Vec<Band>; MAX_COLOURS],
    band_ns: Vec<AtomicU64>,
}

impl<const D: usize> GradientSums<D> {
    /// Sums for `n` particles.
    pub fn new(n: usize) -> Self {
        Self {
            g: (0..Self::ARRAYS).map(|_| vec![0.0; n + LANES]).collect(),
            ..Self::default()
        }
    }

    /// Number of `f64` arrays (for the memory report).
    pub const ARRAYS: usize = D * (D + 1) / 2;

    /// As [`new`](Self::new)`(n)`, keeping the allocations (see `refit`).
    pub fn resize(&mut self, n: usize) {
        for v in &mut self.g {
            crate::parts::refit(v, n, LANES);
        }
    }

    /// The strain-rate tensor `D = ½(∇v + ∇vᵀ)` of the particle at sorted
    /// index `k`.
    #[inline(always)]
    pub fn strain_rate(&self, k: usize) -> SMatrix<f64, D, D> {
        let mut d = SMatrix::<f64, D, D>::zeros();
        let mut c = D;
        for i in 0..D {
            d[(i, i)] = self.g[i][k];
            for j in i + 1..D {
                d[(i, j)] = 0.5 * self.g[c][k];
                d[(j, i)] = d[(i, j)];
                c += 1;
            }
        }
        d
    }
}

/// The sums of a range of sorted indices from `base` (also the view of the
/// gradient correction's moment pass, `gradient_correction.rs`).
pub(crate) struct View<'a> {
    /// First sorted index of the view.
    pub(crate) base: usize,
    /// One slice per summed array, from `base`.
    pub(crate) g: Vec<&'a mut [f64]>,
}

impl BandView for View<'_> {
    fn empty() -> Self {
        View {
            base: 0,
            g: Vec::new(),
        }
    }
    fn split_at(self, at: usize) -> (Self, Self) {
        let m = at - self.base;
        let (mut lo, mut hi) = (
            Vec::with_capacity(self.g.len()),
            Vec::with_capacity(self.g.len()),
        );
        for s in self.g {
            let (l, h) = s.split_at_mut(m);
            lo.push(l);
            hi.push(h);
        }
        (
            View {
                base: self.base,
                g: lo,
            },
            View { base: at, g: hi },
        )
    }
}

/// Fills `sums` with the velocity gradient of every fluid particle (the
/// packed arrays' viscous velocities must be set).
pub(crate) fn velocity_gradients<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    sums: &mut GradientSums<D>,
) -> BandLoad {
    let n = grid.sorted().len();
    if sums.g.first().is_none_or(|g| g.len() < n + LANES) {
        *sums = GradientSums::new(n);
    }
    let GradientSums { g, bands, band_ns } = sums;
    let timing = plan_bands(grid, bands, band_ns);
    let lanes = pk.lanes(n);
    for colour in 0..timing.colours {
        let view = View {
            base: 0,
            g: g.iter_mut().map(|v| &mut v[..]).collect(),
        };
        sweep_bands(
            grid,
            &pk.fluid_before,
            &bands[colour],
            view,
            &timing,
            |band, v| gradient_band(kernel, grid, &lanes, band, v),
        );
    }
    timing.load()
}

/// The particles of one band and their forward pairs.
fn gradient_band<K: Kernel<D>, const D: usize>(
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
            let va: [F64Lanes; D] = std::array::from_fn(|d| F64Lanes::splat(p.visc_vel[d][ka]));
            let vola = F64Lanes::splat(p.volume[ka]);
            // Room for the 3-D sums, the most there are.
            const { assert!(GradientSums::<D>::ARRAYS <= 6) };
            let mut ga = [F64Lanes::ZERO; 6];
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
                    if !fa {
                        active &= load(p.tag, k).simd_ge(F64Lanes::ZERO);
                    }
                    if active.any() {
                        let f = active.select(kernel.f_lanes(r2.sqrt()), F64Lanes::ZERO);
                        let volb = load(p.volume, k);
                        let dv: [F64Lanes; D] =
                            std::array::from_fn(|i| load(p.visc_vel[i], k) - va[i]);
                        let w: [F64Lanes; D] = std::array::from_fn(|j| r[j] * f);
                        let i_b = k - base;
                        let full = rem >= LANES || i_b + LANES <= g[0].len();
                        let mut c = D;
                        for i in 0..D {
                            let t = dv[i] * w[i];
                            if fa {
                                ga[i] += t * volb;
                            }
                            add_lanes(g[i], i_b, rem, full, t * vola);
                            for j in i + 1..D {
                                let t = dv[i] * w[j] + dv[j] * w[i];
                                if fa {
                                    ga[c] += t * volb;
                                }
                                add_lanes(g[c], i_b, rem, full, t * vola);
                                c += 1;
                            }
                        }
                    }
                    k += LANES;
                }
            }
            if fa {
                let ia = ka - base;
                for (c, s) in g.iter_mut().enumerate() {
                    s[ia] += hsum(ga[c]);
                }
            }
        }
    });
}
