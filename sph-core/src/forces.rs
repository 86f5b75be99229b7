//! The pair loops of one force evaluation, two neighbour candidates at a
//! time.
//!
//! Everything the loops read about a neighbour is gathered once per
//! evaluation into [`Packed`], a structure of arrays in the grid's cell
//! order: the candidates of a particle then come in a few contiguous runs
//! (one per row of cells, see [`NeighbourGrid::for_each_segment`]) that are
//! loaded [`LANES`] at a time ([`F64Lanes`]). A lane is masked out when it lies
//! past the end of its run or outside the kernel support; masked lanes add
//! exact zeros. Each particle accumulates its own sums (one partial sum per
//! lane, added in a fixed order at the end), so the result does not depend
//! on the number of threads.
//!
//! The width follows the CPU the build targets ([`sph_kernels::F64Lanes`]):
//! - **Two lanes** without AVX-512. On the CPU this was tuned on (first
//!   generation Zen, whose 256-bit operations are two 128-bit halves) the
//!   pair arithmetic costs the same per lane with two or four, and the runs
//!   of a few candidates waste fewer lanes two at a time (DualSPHysics
//!   preset, one thread: 434 → 316 ns per particle and step).
//! - **Eight lanes** with AVX-512 (Zen 5 here: 512-bit operations at the
//!   issue rate of 128-bit ones). A run of a few candidates then takes one
//!   or two chunks instead of three to six, with fewer branches that a
//!   disordered flow mispredicts: the preset's last tenth, one thread,
//!   104 → 82 ns per particle and step, its first 75 → 70 ns. Four lanes
//!   gave 92 ns in the last tenth.

use crate::grid::{NeighbourGrid, Runs};
use crate::parts::{part_len, run_parts};
use nalgebra::SVector;

use sph_kernels::{F64Lanes, Kernel};

/// SIMD width of the pair loops.
pub(crate) const LANES: usize = sph_kernels::F64_LANES;

/// Tag of a boundary particle in [`Packed::tag`] (fluids carry their phase).
const WALL_TAG: f64 = -1.0;

/// Loads lanes `k..k + LANES` of `s` (which is padded by [`LANES`]).
#[inline(always)]
pub(crate) fn load(s: &[f64], k: usize) -> F64Lanes {
    let a: [f64; LANES] = s[k..k + LANES].try_into().expect("padded array");
    F64Lanes::new(a)
}

/// Lanes `0..rem` set (all when `rem ≥ LANES`).
#[inline(always)]
pub(crate) fn lane_mask(rem: usize) -> F64Lanes {
    F64Lanes::new(std::array::from_fn(|l| l as f64)).simd_lt(F64Lanes::splat(rem as f64))
}

/// Sum of the lanes.
#[inline(always)]
pub(crate) fn hsum(v: F64Lanes) -> f64 {
    v.to_array().iter().fold(0.0, |s, &x| s + x)
}

/// Smallest lane.
#[inline(always)]
pub(crate) fn hmin(v: F64Lanes) -> f64 {
    v.to_array().iter().fold(f64::INFINITY, |s, &x| s.min(x))
}

/// What the pair loops read about a neighbour, one array per quantity, in
/// the grid's cell order and padded by [`LANES`] zeros.
#[derive(Debug, Clone)]
pub(crate) struct Packed<const D: usize> {
    /// Position components, m.
    pub pos: [Vec<f64>; D],
    /// Velocity components, m/s.
    pub vel: [Vec<f64>; D],
    /// Velocity in the viscous terms (the no-slip velocity on walls), m/s.
    pub visc_vel: [Vec<f64>; D],
    /// Volume m/ρ, m^D.
    pub volume: Vec<f64>,
    /// Pressure, Pa.
    pub pressure: Vec<f64>,
    /// Density, kg/m^D.
    pub density: Vec<f64>,
    /// 1/density.
    pub inv_density: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Effective dynamic viscosity, Pa·s (0 on walls).
    pub viscosity: Vec<f64>,
    /// α c0 of the particle's phase (Monaghan's α times its reference
    /// sound speed), m/s.
    pub alpha_c: Vec<f64>,
    /// Phase index of a fluid particle, [`WALL_TAG`] for a boundary one.
    pub tag: Vec<f64>,
    /// Number of fluid particles before each sorted index (`n + 1`
    /// entries): a run `k0..k1` holds fluid iff the two counts differ.
    pub fluid_before: Vec<u32>,
    /// δ-SPH's local hydrostatic gradient `|g| ρ/c(ρ)²` of each fluid
    /// particle, s²/m^(D−1)·kg/m^D per m, and half its derivative in ρ,
    /// `½ |g| d(ρ/c²)/dρ` ([`DiffusionHydrostatic::Local`]
    /// (crate::DiffusionHydrostatic::Local) only; empty otherwise).
    pub hydro: [Vec<f64>; 2],
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// The correction matrix `L` of each particle's pressure gradient, its
    /// `D(D+1)/2` upper-triangle components
    /// (`gradient_correction::sym`), each padded by [`LANES`]; empty
    /// while the correction is off.
    pub correction: Vec<Vec<f64>>,
}

/// Zeros after the positions: the single-precision sweep loads eight at a
/// time (`sweep_f32`).
pub(crate) const POS_PAD: usize = 8;

impl<const D: usize> Packed<D> {
    pub fn new(n: usize) -> Self {
        let v = || vec![0.0; n + LANES];
        Self {
            pos: std::array::from_fn(|_| vec![0.0; n + POS_PAD]),
            vel: std::array::from_fn(|_| v()),
            visc_vel: std::array::from_fn(|_| v()),
            volume: v(),
            pressure: v(),
            density: v(),
            inv_density: v(),
            mass: v(),
            viscosity: v(),
            alpha_c: v(),
            tag: v(),
            fluid_before: vec![0; n + 1],
            hydro: [Vec::new(), Vec::new()],
            correction: Vec::new(),
        }
    }

    /// Allocates the correction arrays for `n` particles (the kernel-
    /// gradient correction is on).
    pub fn enable_correction(&mut self, n: usize) {
        self.correction = (0..crate::gradient_correction::components::<D>())
            .map(|_| vec![0.0; n + LANES])
            .collect();
    }

    /// Number of `f64` arrays (for the memory report).
    pub const ARRAYS: usize = 3 * D + 8;

    /// As [`new`](Self::new)`(n)`, keeping the allocations (see `refit`).
    pub fn resize(&mut self, n: usize) {
        use crate::parts::refit;
        for d in 0..D {
            refit(&mut self.pos[d], n, POS_PAD);
            refit(&mut self.vel[d], n, LANES);
            refit(&mut self.visc_vel[d], n, LANES);
        }
        for v in [
            &mut self.volume,
            &mut self.pressure,
            &mut self.density,
            &mut self.inv_density,
            &mut self.mass,
            &mut self.viscosity,
            &mut self.alpha_c,
            &mut self.tag,
        ] {
            refit(v, n, LANES);
        }
        refit(&mut self.fluid_before, n, 1);
        for v in &mut self.correction {
            refit(v, n, LANES);
        }
    }

    /// Every array over its first `n + LANES − 1` entries (one common
    /// length), so that loops load lanes with one bounds check per chunk
    /// for all arrays.
    #[inline(always)]
    pub fn lanes(&self, n: usize) -> PackedRun<'_, D> {
        let e = n + LANES - 1;
        PackedRun {
            pos: std::array::from_fn(|d| &self.pos[d][..e]),
            vel: std::array::from_fn(|d| &self.vel[d][..e]),
            visc_vel: std::array::from_fn(|d| &self.visc_vel[d][..e]),
            volume: &self.volume[..e],
            pressure: &self.pressure[..e],
            density: &self.density[..e],
            inv_density: &self.inv_density[..e],
            mass: &self.mass[..e],
            viscosity: &self.viscosity[..e],
            alpha_c: &self.alpha_c[..e],
            tag: &self.tag[..e],
            fluid_before: &self.fluid_before,
        }
    }
}

/// [`Packed`] with all arrays of one length, see [`Packed::lanes`].
pub(crate) struct PackedRun<'a, const D: usize> {
    pub pos: [&'a [f64]; D],
    pub vel: [&'a [f64]; D],
    pub visc_vel: [&'a [f64]; D],
    pub volume: &'a [f64],
    pub pressure: &'a [f64],
    pub density: &'a [f64],
    pub inv_density: &'a [f64],
    pub mass: &'a [f64],
    pub viscosity: &'a [f64],
    pub alpha_c: &'a [f64],
    pub tag: &'a [f64],
    pub fluid_before: &'a [u32],
}

impl<const D: usize> PackedRun<'_, D> {
    /// Whether the run `k0..k1` holds no fluid particle.
    #[inline(always)]
    pub fn dry(&self, k0: usize, k1: usize) -> bool {
        self.fluid_before[k1] == self.fluid_before[k0]
    }
}

/// Fills `out[k] = value(k)` for every `k < n`, in parallel.
pub(crate) fn gather<F: Fn(usize) -> f64 + Sync>(out: &mut [f64], n: usize, value: F) {
    let len = part_len(n);
    run_parts(out[..n].chunks_mut(len).enumerate(), |(c, chunk)| {
        for (j, o) in chunk.iter_mut().enumerate() {
            *o = value(c * len + j);
        }
    });
}

/// Visits, in the grid's fixed order, every particle within the kernel
/// support of the particle at sorted index `k` (itself only when
/// `include_self`): `f(kb, r_ab, r²)` with `kb` the neighbour's sorted
/// index and `r_ab = x_a − x_b` (periodic shift included). A
/// scalar loop for the per-particle passes that run on few particles or
/// once per step (the implicit viscous step's assembly, the suspension's
/// volume fraction).
pub(crate) fn for_each_neighbour<const D: usize, F: FnMut(usize, [f64; D], f64)>(
    grid: &NeighbourGrid<D>,
    pk: &PackedRun<'_, D>,
    k: usize,
    include_self: bool,
    mut f: F,
) {
    let s2 = grid.support_squared();
    let xa: [f64; D] = std::array::from_fn(|d| pk.pos[d][k]);
    let cell = grid.cell_coords(grid.cell_of()[grid.sorted()[k] as usize] as usize);
    grid.for_each_segment_of_cell(&cell, |k0, k1, shift| {
        let origin: [f64; D] = shift.origin(&SVector::from(xa)).into();
        for kb in k0..k1 {
            if kb == k && shift.is_none() && !include_self {
                continue;
            }
            let mut r2 = 0.0;
            let mut r = [0.0; D];
            for d in 0..D {
                let mut rd = origin[d] - pk.pos[d][kb];
                if d == 0 {
                    rd += shift.x();
                }
                r[d] = rd;
                r2 += rd * rd;
            }
            if r2 < s2 {
                f(kb, r, r2);
            }
        }
    });
}

/// Fills a tag array: the phase of fluid particles, [`WALL_TAG`] otherwise.
pub(crate) fn tag_of(fluid: bool, phase: u8) -> f64 {
    if fluid {
        phase as f64
    } else {
        WALL_TAG
    }
}

/// Lane-wise position differences `r_ab = x_a − x_b` (+ the periodic
/// `shift` on x) for candidates `k..k + 4`, their squared length and the
/// mask of lanes inside the run (`rem` lanes) and inside the support.
#[inline(always)]
pub(crate) fn separation<const D: usize>(
    pk: &PackedRun<'_, D>,
    pos_a: &SVector<f64, D>,
    k: usize,
    rem: usize,
    shift: f64,
    support2: f64,
) -> ([F64Lanes; D], F64Lanes, F64Lanes) {
    let mut r = [F64Lanes::ZERO; D];
    for d in 0..D {
        r[d] = F64Lanes::splat(pos_a[d]) - load(pk.pos[d], k);
    }
    r[0] += F64Lanes::splat(shift);
    let mut r2 = r[0] * r[0];
    for d in 1..D {
        r2 += r[d] * r[d];
    }
    let inside = r2.simd_lt(F64Lanes::splat(support2));
    // Only a run's last chunk can stick out of it.
    let inside = if rem < LANES {
        inside & lane_mask(rem)
    } else {
        inside
    };
    (r, r2, inside)
}

/// A new scratch list of candidate runs, one per worker task.
pub(crate) fn new_runs() -> Runs {
    Runs::default()
}

/// Visits the candidate chunks in `runs` of particle `pos_a` that hold at
/// least one neighbour: `body(k, r_ab, r², inside)`; with `FLUID_ONLY`, the
/// mask holds fluid neighbours only and chunks without one are skipped.
#[inline(always)]
pub(crate) fn chunks_in_runs<const D: usize, const FLUID_ONLY: bool, F>(
    pk: &PackedRun<'_, D>,
    pos_a: &SVector<f64, D>,
    runs: &Runs,
    s2: f64,
    mut body: F,
) where
    F: FnMut(usize, &[F64Lanes; D], F64Lanes, F64Lanes),
{
    for &(k0, k1, shift) in runs.as_slice() {
        let (k0, k1) = (k0 as usize, k1 as usize);
        let origin = shift.origin(pos_a);
        let mut k = k0;
        while k < k1 {
            let (r, r2, mut inside) = separation(pk, &origin, k, k1 - k, shift.x(), s2);
            if FLUID_ONLY {
                inside &= load(pk.tag, k).simd_ge(F64Lanes::ZERO);
            }
            if inside.any() {
                body(k, &r, r2, inside);
            }
            k += LANES;
        }
    }
}

/// The velocity of every particle in the viscous terms, in cell order, into
/// `out` (padded like [`Packed`]): its own for fluid particles and, for
/// boundary particles, the no-slip velocity of Adami et al. (2012),
/// `v_w = 2 v_a − ṽ`, ṽ the Shepard average of the fluid velocity around
/// (`v_a` where no fluid is near).
pub(crate) fn viscous_velocity_pass<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    out: &mut [Vec<f64>; D],
) {
    let n = grid.sorted().len();
    let lanes = pk.lanes(n);
    let out: [&mut [f64]; D] = out.each_mut().map(|v| &mut v[..n]);
    viscous_velocity_range(kernel, grid, &lanes, 0, out);
}

/// [`viscous_velocity_pass`] over sorted indices `k0..k0 + out.len()`,
/// halved in parallel down to runs of 64 (boundary particles come in
/// clusters, the bottom wall first, so the work is uneven); a range
/// without walls is copied whole (this pass's share of `dam_break_bed`
/// went from 8.0 to 7.3–7.4 %).
fn viscous_velocity_range<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &PackedRun<'_, D>,
    k0: usize,
    out: [&mut [f64]; D],
) {
    const RUN: usize = 64;
    let len = out[0].len();
    // A range without walls is a copy: no need to split it.
    if pk.fluid_before[k0 + len] - pk.fluid_before[k0] == len as u32 {
        for d in 0..D {
            out[d].copy_from_slice(&pk.vel[d][k0..k0 + len]);
        }
        return;
    }
    if len > RUN {
        let mid = (len / 2).next_multiple_of(RUN).min(len);
        let mut lo: [&mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
        let mut hi: [&mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
        for (d, o) in out.into_iter().enumerate() {
            (lo[d], hi[d]) = o.split_at_mut(mid);
        }
        rayon::join(
            || viscous_velocity_range(kernel, grid, pk, k0, lo),
            || viscous_velocity_range(kernel, grid, pk, k0 + mid, hi),
        );
        return;
    }
    let kernel = *kernel;
    let s2 = grid.support_squared();
    let (sorted, cell_of) = (grid.sorted(), grid.cell_of());
    // The candidate runs holding fluid, found once per cell: every
    // particle of a cell has the same.
    let mut runs = new_runs();
    let mut runs_cell = u32::MAX;
    for j in 0..len {
        let k = k0 + j;
        let va = SVector::<f64, D>::from_fn(|d, _| pk.vel[d][k]);
        let v = if pk.tag[k] >= 0.0 {
            va
        } else {
            let cell = cell_of[sorted[k] as usize];
            if cell != runs_cell {
                runs_cell = cell;
                runs.clear();
                grid.for_each_segment_of_cell(&grid.cell_coords(cell as usize), |k0, k1, shift| {
                    if !pk.dry(k0, k1) {
                        runs.push(k0, k1, shift);
                    }
                });
            }
            let pos_a = SVector::<f64, D>::from_fn(|d, _| pk.pos[d][k]);
            let mut vsum = [F64Lanes::ZERO; D];
            let mut wsum = F64Lanes::ZERO;
            chunks_in_runs::<D, true, _>(pk, &pos_a, &runs, s2, |kb, _r, r2, fluid_b| {
                let w = fluid_b.select(kernel.w_lanes(r2.sqrt()), F64Lanes::ZERO);
                for d in 0..D {
                    vsum[d] += load(pk.vel[d], kb) * w;
                }
                wsum += w;
            });
            let wsum = hsum(wsum);
            if wsum > 0.0 {
                let mut avg = SVector::<f64, D>::zeros();
                for d in 0..D {
                    avg[d] = hsum(vsum[d]) / wsum;
                }
                va * 2.0 - avg
            } else {
                va
            }
        };
        for d in 0..D {
            out[d][j] = v[d];
        }
    }
}

/// Parameters of the fluid pair loop that are the same for every particle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FluidParams<const D: usize> {
    /// Smoothing length h, m.
    pub h: f64,
    /// Regularisation η² = 0.01 h², m².
    pub eta2: f64,
    /// δ-SPH coefficient (0: off).
    pub delta: f64,
    /// XSPH ε (0: off).
    pub xsph: f64,
    /// Whether any phase has a physical viscosity.
    pub any_viscosity: bool,
    /// Gravity, m/s².
    pub gravity: SVector<f64, D>,
    /// The Riemann pressure term's limiter coefficient η
    /// ([`PressureTerm::Riemann`](crate::PressureTerm::Riemann); 0: the
    /// standard term).
    pub riemann_eta: f64,
    /// Its cap `c̄` on β: the smallest reference sound speed of the
    /// phases, m/s.
    pub riemann_cap: f64,
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// Whether the pressure term reads the corrected gradient
    /// ([`Packed::correction`]).
    pub gradient_correction: bool,
}
