//! The pair sweep in single precision ([`Precision::F32`](crate::Precision)):
//! the same pairs, bands, terms and order as `sweep.rs`, with the pair
//! arithmetic in `f32`, eight candidates at a time ([`f32x8`]).
//!
//! - **What is `f32`.** The packed neighbour arrays the sweep reads
//!   (velocities, volume, pressure, density, mass, viscosity, α c₀, phase
//!   tag: [`Packed32`], rounded from the `f64` ones once per evaluation),
//!   the pair terms and the per-particle sums ([`Sums32`]). The sums are
//!   widened to `f64` before the rates, so the time step, the integration,
//!   the checks and everything after them run as in `f64`.
//! - **Positions.** The separation `r_ab = x_a − x_b` is formed in `f64` from
//!   the `f64` positions and rounded once to `f32`: its relative error is
//!   one rounding (6·10⁻⁸) of `|r_ab|`, whatever the domain's size or the
//!   pair's place in it. Rounding the positions instead would lose
//!   `|x|·6·10⁻⁸` — a millionth of the spacing 10 m from the origin at
//!   1 cm spacing, a tenth of it 100 km away. Positions relative to their
//!   cell would do as well but need the cell offsets in the loop; the `f64`
//!   difference costs two loads per axis and one conversion.
//! - **What stays `f64`.** The neighbour grid, the strain-rate pass, the
//!   wall no-slip velocities, mDBC, the density filters, the implicit
//!   viscous step, the overburden and the gauges: passes that are a small
//!   share of a step or that solve systems, where `f32` would cost accuracy
//!   for little time.
//! - **Determinism.** Each particle's sums are accumulated in cell order,
//!   in fixed lanes, and the bands are those of the `f64` sweep: the results
//!   are the same on any number of threads, as in `f64`.
//!
//! - **Eight lanes, not four.** Measured with `sph compare` (the two
//!   precisions alternating in one process) on an AMD EPYC host, two
//!   threads: four `f32` lanes ran the DualSPHysics 2-D preset 1.16× and
//!   one thread 1.07× *slower* than two `f64` lanes, the runs of a few
//!   candidates leaving the extra lanes idle while the loads, stores and
//!   loop overhead per chunk stayed; eight lanes (256-bit, one instruction
//!   per operation on this CPU) ran it in 0.78× the `f64` wall time over
//!   its whole 0.5 s, `dam_break_bed` (1 s) in 0.84× and the 3-D
//!   `CaseDambreak` (1.6 s) in 0.75× (`docs/performance.md`).
//! - **On AVX-512 hosts** the `f64` sweep runs eight lanes as well (one
//!   512-bit register, [`sph_kernels::F64Lanes`]), and this sweep gains
//!   nothing: 0.91–1.06× the `f64` wall time on the same three cases
//!   (Zen 5). Sixteen `f32` lanes were slower still (`dam_break_bed`
//!   1.107× the `f64` wall), so eight are kept.
//!
//! Written by hand because it is the `f64` pair loop (`sweep::pair_sums`)
//! at another width: a generic lane type would have to abstract `wide`'s
//! two vector types and their masks, for two instantiations.

use crate::forces::{FluidParams, Packed, PackedRun};
use crate::grid::Runs;
use crate::parts::{part_len, run_parts};
use crate::sweep::{plan_bands, sweep_bands, Band, BandLoad, BandView, Sums, SweepInput};
use sph_kernels::{f32x8, Kernel};

/// SIMD width of the single-precision pair loop.
const LANES: usize = 8;

/// Array `k`'s lanes `k..k + 4` (the arrays are padded by [`LANES`]).
#[inline(always)]
fn load(s: &[f32], k: usize) -> f32x8 {
    let a: [f32; LANES] = s[k..k + LANES].try_into().expect("padded array");
    f32x8::new(a)
}

/// Lanes `0..rem` set (all when `rem ≥ 4`).
#[inline(always)]
fn lane_mask(rem: usize) -> f32x8 {
    f32x8::new([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]).simd_lt(f32x8::splat(rem as f32))
}

/// Sum of the lanes, in a fixed order.
#[inline(always)]
fn hsum(v: f32x8) -> f32 {
    let a = v.to_array();
    ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
}

/// Smallest lane.
#[inline(always)]
fn hmin(v: f32x8) -> f32 {
    let a = v.to_array();
    a.iter().fold(f32::INFINITY, |m, &x| m.min(x))
}

/// Adds lanes `v` to `s[i..i + rem]` (all eight when `rem ≥ 8`). The
/// lanes past a run's end hold exact zeros (their kernel factor is
/// selected to 0 and multiplies every contribution), so they are added
/// too, eight at a time, wherever the view extends that far (`full`): a
/// run of one to seven candidates then costs one vector add instead of
/// that many scalar ones.
#[inline(always)]
fn add_lanes(s: &mut [f32], i: usize, rem: usize, full: bool, v: f32x8) {
    if full {
        let cur = load(s, i);
        s[i..i + LANES].copy_from_slice((cur + v).as_array());
    } else {
        let v = v.to_array();
        for l in 0..rem {
            s[i + l] += v[l];
        }
    }
}

/// The `f32` copies of the packed arrays the sweep reads, in cell order,
/// padded by eight zeros.
#[derive(Debug, Clone)]
pub(crate) struct Packed32<const D: usize> {
    vel: [Vec<f32>; D],
    visc_vel: [Vec<f32>; D],
    volume: Vec<f32>,
    pressure: Vec<f32>,
    density: Vec<f32>,
    /// `ρ − ρ0` of the particle's phase (0 on walls), for the δ-SPH term.
    excess: Vec<f32>,
    inv_density: Vec<f32>,
    mass: Vec<f32>,
    viscosity: Vec<f32>,
    alpha_c: Vec<f32>,
    tag: Vec<f32>,
}

/// The sweep's per-particle sums in `f32`, as [`Sums`].
#[derive(Debug, Clone)]
pub(crate) struct Sums32<const D: usize> {
    acc: [Vec<f32>; D],
    drho: Vec<f32>,
    xs: [Vec<f32>; D],
    mu: Vec<f32>,
    nb: Vec<f32>,
}

/// What the single-precision sweep holds beyond the `f64` solver: empty
/// (no memory) unless the solver runs in `f32`.
#[derive(Debug, Clone)]
pub(crate) struct SinglePrecision<const D: usize> {
    packed: Packed32<D>,
    sums: Sums32<D>,
}

impl<const D: usize> Default for SinglePrecision<D> {
    fn default() -> Self {
        Self::with_len(0)
    }
}

impl<const D: usize> SinglePrecision<D> {
    /// Arrays for `n` particles.
    pub fn new(n: usize) -> Self {
        Self::with_len(n + LANES)
    }

    /// Every array `len` long (0: no storage).
    fn with_len(len: usize) -> Self {
        let v = || vec![0.0f32; len];
        Self {
            packed: Packed32 {
                vel: std::array::from_fn(|_| v()),
                visc_vel: std::array::from_fn(|_| v()),
                volume: v(),
                pressure: v(),
                density: v(),
                excess: v(),
                inv_density: v(),
                mass: v(),
                viscosity: v(),
                alpha_c: v(),
                tag: v(),
            },
            sums: Sums32 {
                acc: std::array::from_fn(|_| v()),
                drho: v(),
                xs: std::array::from_fn(|_| v()),
                mu: v(),
                nb: v(),
            },
        }
    }

    /// Number of `f32` arrays (for the memory report).
    pub const ARRAYS: usize = 2 * D + 9 + 2 * D + 3;

    /// As [`new`](Self::new)`(n)` when it holds arrays (`f32`), keeping the
    /// allocations (see `refit`); empty stays empty.
    pub fn resize(&mut self, n: usize) {
        use crate::parts::refit;
        if self.packed.mass.is_empty() {
            return;
        }
        let (p, s) = (&mut self.packed, &mut self.sums);
        for d in 0..D {
            refit(&mut p.vel[d], n, LANES);
            refit(&mut p.visc_vel[d], n, LANES);
            refit(&mut s.acc[d], n, LANES);
            refit(&mut s.xs[d], n, LANES);
        }
        for v in [
            &mut p.volume,
            &mut p.pressure,
            &mut p.density,
            &mut p.excess,
            &mut p.inv_density,
            &mut p.mass,
            &mut p.viscosity,
            &mut p.alpha_c,
            &mut p.tag,
            &mut s.drho,
            &mut s.mu,
            &mut s.nb,
        ] {
            refit(v, n, LANES);
        }
    }
}

/// Rounds every array of `pk` the sweep reads into `out` (first `n`
/// entries), in the parts of the other passes (see `parts`).
///
/// With `rest` (the phases' rest densities, when δ-SPH is on), also each
/// fluid particle's `ρ − ρ0`, rounded from its `f64` value: the δ-SPH term
/// reads `ρ_b − ρ_a`, whose hydrostatic part over one spacing
/// (`ρ0 g Δx/c0²`, 0.01 kg/m³ in a tank 0.1 m deep) is a few `f32` ulps of
/// ρ itself, so the difference of the rounded densities would miss it by
/// several per cent; the difference of the rounded excesses does not.
fn round_packed<const D: usize>(
    pk: &Packed<D>,
    out: &mut Packed32<D>,
    n: usize,
    visc: bool,
    rest: Option<&[f64]>,
) {
    let Packed32 {
        vel,
        visc_vel,
        volume,
        pressure,
        density,
        excess,
        inv_density,
        mass,
        viscosity,
        alpha_c,
        tag,
    } = out;
    let mut pairs: Vec<(&mut [f32], &[f64])> = Vec::with_capacity(2 * D + 8);
    for (o, src) in vel.iter_mut().zip(&pk.vel) {
        pairs.push((&mut o[..n], &src[..n]));
    }
    if visc {
        for (o, src) in visc_vel.iter_mut().zip(&pk.visc_vel) {
            pairs.push((&mut o[..n], &src[..n]));
        }
        pairs.push((&mut viscosity[..n], &pk.viscosity[..n]));
    }
    pairs.push((&mut volume[..n], &pk.volume[..n]));
    pairs.push((&mut pressure[..n], &pk.pressure[..n]));
    pairs.push((&mut density[..n], &pk.density[..n]));
    pairs.push((&mut inv_density[..n], &pk.inv_density[..n]));
    pairs.push((&mut mass[..n], &pk.mass[..n]));
    pairs.push((&mut alpha_c[..n], &pk.alpha_c[..n]));
    pairs.push((&mut tag[..n], &pk.tag[..n]));
    // One pass with the conversions (no second wake-up of the pool).
    let len = part_len(n);
    let mut parts: Vec<RoundPart<'_>> = excess[..n]
        .chunks_mut(len)
        .enumerate()
        .map(|(c, e)| (c * len, Vec::new(), e))
        .collect();
    for (out, src) in pairs {
        for (c, (o, s)) in out.chunks_mut(len).zip(src.chunks(len)).enumerate() {
            parts[c].1.push((o, s));
        }
    }
    run_parts(parts.into_iter(), |(k0, pairs, excess)| {
        for (o, s) in pairs {
            for (o, &s) in o.iter_mut().zip(s.iter()) {
                *o = s as f32;
            }
        }
        if let Some(rest) = rest {
            for (j, o) in excess.iter_mut().enumerate() {
                let k = k0 + j;
                let tag = pk.tag[k];
                *o = if tag >= 0.0 {
                    (pk.density[k] - rest[tag as usize]) as f32
                } else {
                    0.0
                };
            }
        }
    });
}

/// One part of [`round_packed`]'s pass: its first index, its pieces of the
/// arrays to round, and its piece of the excesses.
type RoundPart<'a> = (usize, Vec<(&'a mut [f32], &'a [f64])>, &'a mut [f32]);

/// Runs `f(out[k], src[k])` over every pair of arrays, cut into the parts
/// of the other passes (one part per thread, every array at once).
fn convert_in_parts<A: Send, B: Sync, F: Fn(&mut A, &B) + Sync>(
    pairs: Vec<(&mut [A], &[B])>,
    n: usize,
    f: F,
) {
    let len = part_len(n);
    let mut parts: Vec<Vec<(&mut [A], &[B])>> = (0..n.div_ceil(len)).map(|_| Vec::new()).collect();
    for (out, src) in pairs {
        for (c, (o, s)) in out.chunks_mut(len).zip(src.chunks(len)).enumerate() {
            parts[c].push((o, s));
        }
    }
    run_parts(parts.into_iter(), |part| {
        for (o, s) in part {
            for (o, s) in o.iter_mut().zip(s.iter()) {
                f(o, s);
            }
        }
    });
}

/// Mutable views of the `f32` sums over a range of sorted indices starting
/// at `base` (as `sweep::View`).
struct View32<'a, const D: usize> {
    base: usize,
    acc: [&'a mut [f32]; D],
    drho: &'a mut [f32],
    xs: [&'a mut [f32]; D],
    mu: &'a mut [f32],
    nb: &'a mut [f32],
}

impl<const D: usize> BandView for View32<'_, D> {
    fn empty() -> Self {
        View32 {
            base: 0,
            acc: std::array::from_fn(|_| <&mut [f32]>::default()),
            drho: <&mut [f32]>::default(),
            xs: std::array::from_fn(|_| <&mut [f32]>::default()),
            mu: <&mut [f32]>::default(),
            nb: <&mut [f32]>::default(),
        }
    }

    fn split_at(self, at: usize) -> (Self, Self) {
        let m = at - self.base;
        let mut acc = self.acc;
        let mut xs = self.xs;
        let mut acc_r: [&mut [f32]; D] = std::array::from_fn(|_| <&mut [f32]>::default());
        let mut xs_r: [&mut [f32]; D] = std::array::from_fn(|_| <&mut [f32]>::default());
        for d in 0..D {
            let (l, r) = std::mem::take(&mut acc[d]).split_at_mut(m);
            acc[d] = l;
            acc_r[d] = r;
            let (l, r) = std::mem::take(&mut xs[d]).split_at_mut(m);
            xs[d] = l;
            xs_r[d] = r;
        }
        let (drho_l, drho_r) = self.drho.split_at_mut(m);
        let (mu_l, mu_r) = self.mu.split_at_mut(m);
        let (nb_l, nb_r) = self.nb.split_at_mut(m);
        (
            View32 {
                base: self.base,
                acc,
                drho: drho_l,
                xs,
                mu: mu_l,
                nb: nb_l,
            },
            View32 {
                base: at,
                acc: acc_r,
                drho: drho_r,
                xs: xs_r,
                mu: mu_r,
                nb: nb_r,
            },
        )
    }
}

/// A view's arrays re-sliced to one common length, so that one bounds
/// check per chunk serves every array (as `sweep::RunSums`).
struct RunSums32<'a, const D: usize> {
    acc: [&'a mut [f32]; D],
    drho: &'a mut [f32],
    xs: [&'a mut [f32]; D],
    mu: &'a mut [f32],
    nb: &'a mut [f32],
}

impl<const D: usize> View32<'_, D> {
    #[inline(always)]
    fn whole(&mut self) -> RunSums32<'_, D> {
        let len = self.drho.len();
        let mut acc = self.acc.iter_mut();
        let mut xs = self.xs.iter_mut();
        RunSums32 {
            acc: std::array::from_fn(|_| &mut acc.next().expect("D arrays")[..len]),
            drho: &mut self.drho[..len],
            xs: std::array::from_fn(|_| &mut xs.next().expect("D arrays")[..len]),
            mu: &mut self.mu[..len],
            nb: &mut self.nb[..len],
        }
    }
}

/// The `f32` arrays over one common length (one bounds check per chunk).
struct Run32<'a, const D: usize> {
    pos: [&'a [f64]; D],
    vel: [&'a [f32]; D],
    visc_vel: [&'a [f32]; D],
    volume: &'a [f32],
    pressure: &'a [f32],
    density: &'a [f32],
    excess: &'a [f32],
    inv_density: &'a [f32],
    mass: &'a [f32],
    viscosity: &'a [f32],
    alpha_c: &'a [f32],
    tag: &'a [f32],
}

impl<'a, const D: usize> Run32<'a, D> {
    fn new(pk: &'a Packed<D>, p: &'a Packed32<D>, n: usize) -> Self {
        let e = n + LANES - 1;
        Self {
            pos: std::array::from_fn(|d| &pk.pos[d][..e]),
            vel: std::array::from_fn(|d| &p.vel[d][..e]),
            visc_vel: std::array::from_fn(|d| &p.visc_vel[d][..e]),
            volume: &p.volume[..e],
            pressure: &p.pressure[..e],
            density: &p.density[..e],
            excess: &p.excess[..e],
            inv_density: &p.inv_density[..e],
            mass: &p.mass[..e],
            viscosity: &p.viscosity[..e],
            alpha_c: &p.alpha_c[..e],
            tag: &p.tag[..e],
        }
    }
}

/// The single-precision sweep: fills `sums` (cell order, `f64`) as
/// `sweep::sweep` does, through the `f32` arrays of `sp`.
pub(crate) fn sweep_f32<K: Kernel<D>, const D: usize>(
    inp: &SweepInput<'_, K, D>,
    sp: &mut SinglePrecision<D>,
    sums: &mut Sums<D>,
) -> BandLoad {
    let n = inp.grid.sorted().len();
    let (visc, delta, xsph) = (
        inp.prm.any_viscosity,
        inp.prm.delta > 0.0,
        inp.prm.xsph > 0.0,
    );
    round_packed(
        inp.pk,
        &mut sp.packed,
        n,
        visc,
        delta.then_some(inp.rest_density),
    );
    let SinglePrecision { packed, sums: s32 } = sp;
    let run = Run32::new(inp.pk, packed, n);
    let load = {
        let (bands, band_ns) = sums.band_scratch();
        let timing = plan_bands(inp.grid, bands, band_ns);
        for colour in 0..timing.colours {
            let view = View32 {
                base: 0,
                acc: {
                    let mut it = s32.acc.iter_mut();
                    std::array::from_fn(|_| &mut it.next().expect("D arrays")[..])
                },
                drho: &mut s32.drho[..],
                xs: {
                    let mut it = s32.xs.iter_mut();
                    std::array::from_fn(|_| &mut it.next().expect("D arrays")[..])
                },
                mu: &mut s32.mu[..],
                nb: &mut s32.nb[..],
            };
            macro_rules! run {
                ($($v:literal $d:literal $x:literal),*) => {
                    match (visc, delta, xsph) {
                        $(($v, $d, $x) => sweep_bands(
                            inp.grid,
                            &inp.pk.fluid_before,
                            &bands[colour],
                            view,
                            &timing,
                            |band, v| sweep_band::<K, D, $v, $d, $x>(inp, &run, band, v),
                        ),)*
                    }
                };
            }
            run!(
                false false false, false false true, false true false, false true true,
                true false false, true false true, true true false, true true true
            );
        }
        timing.load()
    };
    // Widened into the f64 sums the rates read.
    let Sums {
        acc,
        drho,
        xs,
        mu,
        nb,
        ..
    } = sums;
    let mut pairs: Vec<(&mut [f64], &[f32])> = Vec::with_capacity(2 * D + 3);
    for (o, s) in acc.iter_mut().zip(&s32.acc) {
        pairs.push((&mut o[..n], &s[..n]));
    }
    if xsph {
        for (o, s) in xs.iter_mut().zip(&s32.xs) {
            pairs.push((&mut o[..n], &s[..n]));
        }
    }
    pairs.push((&mut drho[..n], &s32.drho[..n]));
    pairs.push((&mut mu[..n], &s32.mu[..n]));
    pairs.push((&mut nb[..n], &s32.nb[..n]));
    convert_in_parts(pairs, n, |o: &mut f64, &x: &f32| *o = x as f64);
    load
}

/// The particles of one band and their forward pairs (as
/// `sweep::sweep_band`).
fn sweep_band<
    K: Kernel<D>,
    const D: usize,
    const VISC: bool,
    const DELTA: bool,
    const XSPH: bool,
>(
    inp: &SweepInput<'_, K, D>,
    p: &Run32<'_, D>,
    (k0, z0, z1, zero_end): Band,
    mut view: View32<'_, D>,
) {
    let grid = inp.grid;
    let mut own = Runs::default();
    let mut rows = Runs::default();
    let base = view.base;
    let fluid = inp.pk.lanes(grid.sorted().len());
    if zero_end > k0 {
        let (z0, z1) = (k0 - base, zero_end - base);
        for d in 0..D {
            view.acc[d][z0..z1].fill(0.0);
            if XSPH {
                view.xs[d][z0..z1].fill(0.0);
            }
        }
        view.drho[z0..z1].fill(0.0);
        view.mu[z0..z1].fill(0.0);
        view.nb[z0..z1].fill(0.0);
    }
    let mut o = view.whole();
    grid.for_each_cell_in_layers(z0, z1, |_, ca, k0, k1| {
        grid.forward_rows_into(ca, &mut rows);
        for ka in k0..k1 {
            grid.own_row_forward_into(ka, ca, &mut own);
            if p.tag[ka] >= 0.0 {
                pair_sums::<K, D, true, VISC, DELTA, XSPH>(
                    inp, p, &fluid, &mut o, base, ka, &own, &rows,
                );
            } else {
                pair_sums::<K, D, false, VISC, false, false>(
                    inp, p, &fluid, &mut o, base, ka, &own, &rows,
                );
            }
        }
    });
}

/// Both contributions of every forward pair of particle `ka`, in `f32`
/// (the terms and their order as `sweep::pair_sums`).
#[inline(always)]
fn pair_sums<
    K: Kernel<D>,
    const D: usize,
    const FA: bool,
    const VISC: bool,
    const DELTA: bool,
    const XSPH: bool,
>(
    inp: &SweepInput<'_, K, D>,
    p: &Run32<'_, D>,
    fluid: &PackedRun<'_, D>,
    o: &mut RunSums32<'_, D>,
    base: usize,
    ka: usize,
    own: &Runs,
    rows: &Runs,
) {
    let kernel = *inp.kernel;
    let prm: &FluidParams<D> = inp.prm;
    let s = f32x8::splat;
    let z = D - 1;
    let support2 = inp.grid.support_squared();
    let tag_a = p.tag[ka];
    let fa = FA;
    let (use_delta, use_xsph, any_visc) = (FA && DELTA, FA && XSPH, VISC);
    let rho_a = p.density[ka];
    let (rhoa, vola, massa) = (s(rho_a), s(p.volume[ka]), s(p.mass[ka]));
    let neg_massa = s(-p.mass[ka]);
    let inv_rho_a = 1.0 / rho_a;
    let (inv_rhoa, pra, mua) = (s(inv_rho_a), s(p.pressure[ka]), s(p.viscosity[ka]));
    let two_inv_rhoa = s(2.0 * inv_rho_a);
    let (h, eta2) = (s(prm.h as f32), s(prm.eta2 as f32));
    let alpha_c0a = s(p.alpha_c[ka]);
    let (diff_coef, hydro) = if use_delta {
        let rho0 = inp.rest_density[tag_a as usize];
        let c0a = inp.sound_speed[tag_a as usize];
        (
            s((-2.0 * prm.delta * prm.h * c0a) as f32),
            s((rho0 * prm.gravity[z].abs() / (c0a * c0a)) as f32),
        )
    } else {
        (f32x8::ZERO, f32x8::ZERO)
    };
    let tag_av = s(tag_a);
    let excess_a = s(p.excess[ka]);
    let pos_a: [f64; D] = std::array::from_fn(|d| p.pos[d][ka]);
    let va: [f32x8; D] = std::array::from_fn(|d| s(p.vel[d][ka]));
    let vva: [f32x8; D] = std::array::from_fn(|d| s(p.visc_vel[d][ka]));
    let support2v = f32x8::splat(support2 as f32);
    let mut nb_a = 0u32;
    let mut acc_a = [f32x8::ZERO; D];
    let mut drho_a = f32x8::ZERO;
    let mut xs_a = [f32x8::ZERO; D];
    let mut mu_a = f32x8::ZERO;
    for &(k0, k1, shift) in own.as_slice().iter().chain(rows.as_slice()) {
        let (k0, k1) = (k0 as usize, k1 as usize);
        if !fa && fluid.dry(k0, k1) {
            continue;
        }
        let mut k = k0;
        while k < k1 {
            let rem = k1 - k;
            let i = k - base;
            let full = rem >= LANES || i + LANES <= o.drho.len();
            // r_ab in f64, rounded once (see the module doc).
            let mut r = [f32x8::ZERO; D];
            for d in 0..D {
                let xb: [f64; LANES] = p.pos[d][k..k + LANES].try_into().expect("padded");
                let sh = if d == 0 { shift } else { 0.0 };
                r[d] = f32x8::new(xb.map(|x| (pos_a[d] - x + sh) as f32));
            }
            let mut r2 = r[0] * r[0];
            for d in 1..D {
                r2 += r[d] * r[d];
            }
            let mut active = r2.simd_lt(support2v);
            if rem < LANES {
                active &= lane_mask(rem);
            }
            let tag_b = load(p.tag, k);
            let fb = tag_b.simd_ge(f32x8::ZERO);
            if !fa {
                active &= fb;
            }
            if active.any() {
                nb_a += active.to_bitmask().count_ones();
                add_lanes(o.nb, i, rem, full, active & f32x8::ONE);
                let rr = r2.sqrt();
                let f = active.select(kernel.f_lanes_f32(rr), f32x8::ZERO);
                let volb = load(p.volume, k);
                let rhob = load(p.density, k);
                let massb = load(p.mass, k);
                let mut vab = [f32x8::ZERO; D];
                let mut vdotr = f32x8::ZERO;
                for d in 0..D {
                    vab[d] = va[d] - load(p.vel[d], k);
                    vdotr += vab[d] * r[d];
                }
                let r2e = r2 + eta2;
                let rho_sum = rhoa + rhob;
                let inv = f32x8::ONE / (r2e * rho_sum);
                let inv_r2e = inv * rho_sum;
                let mu_ab = h * vdotr.fast_min(f32x8::ZERO) * inv_r2e;
                mu_a = mu_a.fast_min(active.select(mu_ab, f32x8::ZERO));
                let cv = (alpha_c0a + load(p.alpha_c, k)) * mu_ab * (inv * r2e);
                let inv_rhob = load(p.inv_density, k);
                let g = (cv - (pra + load(p.pressure, k)) * inv_rhob * inv_rhoa) * f;
                let ca = massb * g;
                let cb = neg_massa * g;
                let mut acc_b = [f32x8::ZERO; D];
                for d in 0..D {
                    if FA {
                        acc_a[d] += r[d] * ca;
                    }
                    acc_b[d] = r[d] * cb;
                }
                if any_visc {
                    let mub = load(p.viscosity, k);
                    let m1 = if fa { mua } else { mub };
                    let m2 = fb.select(mub, m1);
                    let equal = m2.simd_eq(m1);
                    let mu_pair = if equal.all() {
                        m1
                    } else {
                        equal.select(m1, s(2.0) * m1 * m2 / (m1 + m2))
                    };
                    let cl = mu_pair * (f * r2) * inv_r2e * inv_rhob * two_inv_rhoa;
                    let cla = cl * massb;
                    let clb = cl * massa;
                    for d in 0..D {
                        if FA {
                            acc_a[d] += (va[d] - load(p.visc_vel[d], k)) * cla;
                        }
                        acc_b[d] += (load(p.vel[d], k) - vva[d]) * clb;
                    }
                }
                let (mut dpa, mut dpb) = (rhoa * vdotr, rhob * vdotr);
                if use_delta || use_xsph {
                    let same = tag_b.simd_eq(tag_av);
                    if use_delta {
                        let u = same.select(
                            diff_coef * ((load(p.excess, k) - excess_a) - hydro * r[z]),
                            f32x8::ZERO,
                        );
                        dpa += u;
                        dpb -= u;
                    }
                    if use_xsph {
                        let w = (same & active).select(kernel.w_lanes_f32(rr), f32x8::ZERO);
                        let cx = s(2.0) * (inv * r2e) * w;
                        for d in 0..D {
                            xs_a[d] -= vab[d] * (massb * cx);
                            let xb = vab[d] * (massa * cx);
                            add_lanes(o.xs[d], i, rem, full, xb);
                        }
                    }
                }
                drho_a += dpa * f * volb;
                add_lanes(o.drho, i, rem, full, dpb * f * vola);
                for d in 0..D {
                    add_lanes(o.acc[d], i, rem, full, acc_b[d]);
                }
            }
            k += LANES;
        }
    }
    let ia = ka - base;
    for d in 0..D {
        if FA {
            o.acc[d][ia] += hsum(acc_a[d]);
        }
        if use_xsph {
            o.xs[d][ia] += hsum(xs_a[d]);
        }
    }
    o.drho[ia] += hsum(drho_a);
    o.mu[ia] = o.mu[ia].max(-hmin(mu_a));
    o.nb[ia] += nb_a as f32;
}
