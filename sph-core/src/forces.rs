//! The pair loops of one force evaluation, four neighbour candidates at a
//! time.
//!
//! Everything the loops read about a neighbour is gathered once per
//! evaluation into [`Packed`], a structure of arrays in the grid's cell
//! order: the candidates of a particle then come in a few contiguous runs
//! (one per row of cells, see [`NeighbourGrid::for_each_segment`]) that are
//! loaded four lanes at a time ([`f64x4`]). A lane is masked out when it lies
//! past the end of its run or outside the kernel support; masked lanes add
//! exact zeros. Each particle accumulates its own sums (one lane-wise partial
//! sum per lane, added in a fixed order at the end), so the result does not
//! depend on the number of threads.

use crate::grid::NeighbourGrid;
use crate::solver::Rates;
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;
use sph_kernels::{f64x4, Kernel};

/// SIMD width of the pair loops.
pub(crate) const LANES: usize = 4;

/// Tag of a boundary particle in [`Packed::tag`] (fluids carry their phase).
const WALL_TAG: f64 = -1.0;

/// Loads lanes `k..k + 4` of `s` (which is padded by [`LANES`]).
#[inline(always)]
fn load(s: &[f64], k: usize) -> f64x4 {
    let a: [f64; LANES] = s[k..k + LANES].try_into().expect("padded array");
    f64x4::new(a)
}

/// Lanes `0..rem` set (all of them when `rem ≥ 4`).
#[inline(always)]
fn lane_mask(rem: usize) -> f64x4 {
    f64x4::new([0.0, 1.0, 2.0, 3.0]).simd_lt(f64x4::splat(rem as f64))
}

/// Sum of the four lanes in a fixed order.
#[inline(always)]
fn hsum(v: f64x4) -> f64 {
    let a = v.to_array();
    (a[0] + a[1]) + (a[2] + a[3])
}

/// Largest lane.
#[inline(always)]
fn hmax(v: f64x4) -> f64 {
    let a = v.to_array();
    a[0].max(a[1]).max(a[2].max(a[3]))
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
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Effective dynamic viscosity, Pa·s (0 on walls).
    pub viscosity: Vec<f64>,
    /// Sound speed of the particle's phase, m/s.
    pub sound_speed: Vec<f64>,
    /// Phase index of a fluid particle, [`WALL_TAG`] for a boundary one.
    pub tag: Vec<f64>,
}

impl<const D: usize> Packed<D> {
    pub fn new(n: usize) -> Self {
        let v = || vec![0.0; n + LANES];
        Self {
            pos: std::array::from_fn(|_| v()),
            vel: std::array::from_fn(|_| v()),
            visc_vel: std::array::from_fn(|_| v()),
            volume: v(),
            pressure: v(),
            density: v(),
            mass: v(),
            viscosity: v(),
            sound_speed: v(),
            tag: v(),
        }
    }

    /// Number of `f64` arrays (for the memory report).
    pub const ARRAYS: usize = 3 * D + 7;
}

/// Fills `out[k] = value(k)` for every `k < n`, in parallel.
pub(crate) fn gather<F: Fn(usize) -> f64 + Sync>(out: &mut [f64], n: usize, value: F) {
    const CHUNK: usize = 4096;
    out[..n]
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            for (j, o) in chunk.iter_mut().enumerate() {
                *o = value(c * CHUNK + j);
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
fn separation<const D: usize>(
    pk: &Packed<D>,
    pos_a: &SVector<f64, D>,
    k: usize,
    rem: usize,
    shift: f64,
    support2: f64,
) -> ([f64x4; D], f64x4, f64x4) {
    let mut r = [f64x4::ZERO; D];
    for d in 0..D {
        r[d] = f64x4::splat(pos_a[d]) - load(&pk.pos[d], k);
    }
    r[0] += f64x4::splat(shift);
    let mut r2 = r[0] * r[0];
    for d in 1..D {
        r2 += r[d] * r[d];
    }
    let inside = lane_mask(rem) & r2.simd_lt(f64x4::splat(support2));
    (r, r2, inside)
}

/// Scratch list of candidate runs `(k0, k1, shift)`, one per worker.
pub(crate) type Runs = Vec<(u32, u32, f64)>;

/// A new scratch list (room for the 75 runs of a periodic 3-D particle).
pub(crate) fn new_runs() -> Runs {
    Vec::with_capacity(75)
}

/// Visits the candidate chunks of particle `pos_a` that hold at least one
/// neighbour: `body(k, r_ab, r², inside)`.
#[inline(always)]
fn for_each_chunk<const D: usize, F>(
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    pos_a: &SVector<f64, D>,
    runs: &mut Runs,
    mut body: F,
) where
    F: FnMut(usize, &[f64x4; D], f64x4, f64x4),
{
    let s2 = grid.support_squared();
    grid.segments_into(pos_a, runs);
    for &(k0, k1, shift) in runs.iter() {
        let (k0, k1) = (k0 as usize, k1 as usize);
        let mut k = k0;
        while k < k1 {
            let (r, r2, inside) = separation(pk, pos_a, k, k1 - k, shift, s2);
            if inside.any() {
                body(k, &r, r2, inside);
            }
            k += LANES;
        }
    }
}

/// Boundary particles: density rate from their fluid neighbours (dynamic
/// boundary condition, `dρ_a/dt = ρ_a Σ_b V_b v_ab·∇_a W_ab`), and with
/// `wall_velocity` the no-slip velocity of Adami et al. (2012),
/// `v_w = 2 v_a − ṽ`, ṽ the Shepard average of the fluid velocity around.
#[allow(clippy::too_many_arguments)]
pub(crate) fn boundary_pass<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    fluid: impl Fn(usize) -> bool + Sync,
    pos: &[SVector<f64, D>],
    vel: &[SVector<f64, D>],
    rho: &[f64],
    rates: &mut [Rates<D>],
    wall_velocity: Option<&mut [SVector<f64, D>]>,
) {
    let needs_wall_velocity = wall_velocity.is_some();
    let one_pass = |runs: &mut Runs, a: usize, out: &mut Rates<D>| -> SVector<f64, D> {
        let va = vel[a];
        let mut drho = f64x4::ZERO;
        let mut nb = f64x4::ZERO;
        let mut vsum = [f64x4::ZERO; D];
        let mut wsum = f64x4::ZERO;
        for_each_chunk(grid, pk, &pos[a], runs, |k, r, r2, inside| {
            let m = inside & load(&pk.tag, k).simd_ge(f64x4::ZERO);
            let rr = r2.sqrt();
            let f = m.select(kernel.f_lanes(rr), f64x4::ZERO);
            let mut vdotgw = f64x4::ZERO;
            for d in 0..D {
                let vb = load(&pk.vel[d], k);
                vdotgw += (f64x4::splat(va[d]) - vb) * (r[d] * f);
            }
            drho += load(&pk.volume, k) * vdotgw;
            nb += m & f64x4::ONE;
            if needs_wall_velocity {
                let w = m.select(kernel.w_lanes(rr), f64x4::ZERO);
                for d in 0..D {
                    vsum[d] += load(&pk.vel[d], k) * w;
                }
                wsum += w;
            }
        });
        *out = Rates {
            density_rate: rho[a] * hsum(drho),
            neighbours: hsum(nb) as u32,
            ..Rates::default()
        };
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
    match wall_velocity {
        Some(wv) => rates
            .par_iter_mut()
            .zip(wv.par_iter_mut())
            .enumerate()
            .for_each_init(new_runs, |runs, (a, (out, vw))| {
                if !fluid(a) {
                    *vw = one_pass(runs, a, out);
                }
            }),
        None => rates
            .par_iter_mut()
            .enumerate()
            .for_each_init(new_runs, |runs, (a, out)| {
                if !fluid(a) {
                    one_pass(runs, a, out);
                }
            }),
    }
}

/// Velocity gradient of fluid particle `a`,
/// `(∇v)_a = Σ_b V_b (v_b − v_a) ⊗ ∇_a W_ab` (walls with their no-slip
/// velocity); the solver turns its symmetric part into a viscosity.
#[inline(always)]
pub(crate) fn velocity_gradient<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    pos_a: &SVector<f64, D>,
    va: &SVector<f64, D>,
    runs: &mut Runs,
) -> SMatrix<f64, D, D> {
    let mut gv = [[f64x4::ZERO; D]; D];
    for_each_chunk(grid, pk, pos_a, runs, |k, r, r2, inside| {
        let f = inside.select(kernel.f_lanes(r2.sqrt()), f64x4::ZERO);
        let volb = load(&pk.volume, k);
        let mut gwv = [f64x4::ZERO; D];
        for j in 0..D {
            gwv[j] = r[j] * f * volb;
        }
        for i in 0..D {
            let dv = load(&pk.visc_vel[i], k) - f64x4::splat(va[i]);
            for j in 0..D {
                gv[i][j] += dv * gwv[j];
            }
        }
    });
    SMatrix::<f64, D, D>::from_fn(|i, j| hsum(gv[i][j]))
}

/// Parameters of the fluid pair loop that are the same for every particle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FluidParams<const D: usize> {
    /// Smoothing length h, m.
    pub h: f64,
    /// Regularisation η² = 0.01 h², m².
    pub eta2: f64,
    /// Monaghan artificial viscosity α.
    pub alpha: f64,
    /// δ-SPH coefficient (0: off).
    pub delta: f64,
    /// XSPH ε (0: off).
    pub xsph: f64,
    /// Whether any phase has a physical viscosity.
    pub any_viscosity: bool,
    /// Gravity, m/s².
    pub gravity: SVector<f64, D>,
}

/// The state of fluid particle `a` that its pair loop reads.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FluidSelf<const D: usize> {
    pub pos: SVector<f64, D>,
    pub vel: SVector<f64, D>,
    pub density: f64,
    pub pressure: f64,
    pub viscosity: f64,
    pub sound_speed: f64,
    pub rest_density: f64,
    pub phase: u8,
}

/// Rates of fluid particle `a`: continuity with δ-SPH diffusion (Fourtakas
/// et al. 2019, hydrostatic part removed), the symmetric pressure gradient
/// `−(1/ρ_a) Σ_b (P_a + P_b) V_b ∇_a W_ab`, Monaghan's artificial viscosity,
/// the Morris laminar viscosity with the harmonic mean of the two
/// viscosities, and XSPH.
#[inline(always)]
pub(crate) fn fluid_rates<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &Packed<D>,
    prm: &FluidParams<D>,
    a: &FluidSelf<D>,
    runs: &mut Runs,
) -> Rates<D> {
    let s = f64x4::splat;
    let z = D - 1;
    let c0a = a.sound_speed;
    let inv_rhoa = 1.0 / a.density;
    let (use_delta, use_xsph, any_visc) = (prm.delta > 0.0, prm.xsph > 0.0, prm.any_viscosity);
    let (h, eta2) = (s(prm.h), s(prm.eta2));
    let (rhoa, mua) = (s(a.density), s(a.viscosity));
    // Folded per-pair factors: the 1/ρ_a of the pressure and laminar terms,
    // α c̄ m_b for Monaghan's, ρ_a and δ h c0 for the continuity equation.
    let pra = s(a.pressure);
    let inv_rho = s(inv_rhoa);
    let alpha = s(prm.alpha);
    let alpha_c0a = s(prm.alpha * c0a);
    let diff_coef = s(-2.0 * prm.delta * prm.h * c0a);
    let hydro = s(a.rest_density * prm.gravity[z].abs() / (c0a * c0a));
    let pha = s(a.phase as f64);
    let va: [f64x4; D] = std::array::from_fn(|d| s(a.vel[d]));
    let mut nb = 0u32;
    // Σ_b [−(P_a + P_b)/ρ_a V_b − m_b Π_ab] ∇_a W_ab + laminar term (m/s²).
    let mut acc = [f64x4::ZERO; D];
    // ρ_a Σ_b V_b v_ab·∇_a W_ab + δ-SPH diffusion (kg/m^D/s).
    let mut drho = f64x4::ZERO;
    let mut xs = [f64x4::ZERO; D];
    let mut mu_max = f64x4::ZERO;
    for_each_chunk(grid, pk, &a.pos, runs, |k, r, r2, inside| {
        // The particle itself (r = 0) adds nothing to any sum below except
        // the neighbour count, corrected after the loop.
        nb += inside.to_bitmask().count_ones();
        let rr = r2.sqrt();
        let f = inside.select(kernel.f_lanes(rr), f64x4::ZERO);
        let volb = load(&pk.volume, k);
        let rhob = load(&pk.density, k);
        let mut vab = [f64x4::ZERO; D];
        let mut vdotgw = f64x4::ZERO;
        let mut vdotr = f64x4::ZERO;
        for d in 0..D {
            vab[d] = va[d] - load(&pk.vel[d], k);
            vdotgw += vab[d] * r[d];
            vdotr += vab[d] * r[d];
        }
        vdotgw *= f;
        // One division for 1/(r² + η²) and 1/(ρ_a + ρ_b).
        let r2e = r2 + eta2;
        let rho_sum = rhoa + rhob;
        let inv = f64x4::ONE / (r2e * rho_sum);
        let inv_r2e = inv * rho_sum;
        // Monaghan term, approaching pairs only (v·r < 0):
        // −m_b Π_ab = m_b α c̄ μ_ab 2/(ρ_a + ρ_b), μ_ab = h v·r/(r² + η²).
        let mu_ab = h * vdotr.fast_min(f64x4::ZERO) * inv_r2e;
        mu_max = mu_max.fast_max(inside.select(-mu_ab, f64x4::ZERO));
        // α c̄ 2 = α (c_a + c_b).
        let alpha_c = alpha_c0a + alpha * load(&pk.sound_speed, k);
        let c_visc = load(&pk.mass, k) * alpha_c * (mu_ab * inv * r2e);
        let c_p = (pra + load(&pk.pressure, k)) * volb * inv_rho;
        let c_gw = (c_visc - c_p) * f;
        for d in 0..D {
            acc[d] += r[d] * c_gw;
        }
        let tag = load(&pk.tag, k);
        if any_visc {
            let mub = tag.simd_ge(f64x4::ZERO).select(load(&pk.viscosity, k), mua);
            // Harmonic mean; equal viscosities (and two zeros) keep μ_a.
            let mu_pair = mub
                .simd_eq(mua)
                .select(mua, s(2.0) * mua * mub / (mua + mub));
            let cl = s(2.0) * mu_pair * volb * f * r2 * inv_r2e * inv_rho;
            for d in 0..D {
                acc[d] += (va[d] - load(&pk.visc_vel[d], k)) * cl;
            }
        }
        let mut drho_pair = rhoa * volb * vdotgw;
        if use_delta || use_xsph {
            let same = tag.simd_eq(pha);
            if use_delta {
                // Fourtakas et al. (2019): remove the hydrostatic part
                // ρ0 g (z_a − z_b)/c0² of the density difference.
                let dyn_diff = (rhob - rhoa) - hydro * r[z];
                drho_pair += same.select(diff_coef * dyn_diff * f * volb, f64x4::ZERO);
            }
            if use_xsph {
                let w = (same & inside).select(kernel.w_lanes(rr), f64x4::ZERO);
                let cx = load(&pk.mass, k) * s(2.0) * inv * r2e * w;
                for d in 0..D {
                    xs[d] -= vab[d] * cx;
                }
            }
        }
        drho += drho_pair;
    });
    let mut accel = prm.gravity;
    let mut xsph = SVector::<f64, D>::zeros();
    for d in 0..D {
        accel[d] += hsum(acc[d]);
        xsph[d] = hsum(xs[d]) * prm.xsph;
    }
    Rates {
        acceleration: accel,
        density_rate: hsum(drho),
        xsph,
        max_mu: hmax(mu_max),
        neighbours: nb.saturating_sub(1),
    }
}
