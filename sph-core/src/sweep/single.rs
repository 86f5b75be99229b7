//! The single-precision side of the pair sweep
//! ([`Precision::F32`](crate::Precision)): the `f32` copies of the arrays
//! the pair loop reads ([`Packed32`], rounded by [`round_packed`]), its
//! `f32` sums and their widening back to `f64` ([`SinglePrecision`]). The
//! pairs, bands, terms and order are those of the `f64` sweep: the one
//! pair loop (`pair.rs`) runs on eight `f32` lanes ([`f32x8`], `lanes.rs`).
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

use super::lanes::{PairArrays, PairLanes, PairSource};
use super::views::SumArrays;
use super::Sums;
use crate::forces::Packed;
use crate::parts::{part_len, run_parts};
use sph_kernels::f32x8;

/// SIMD width of the single-precision pair loop (the arrays' padding).
const LANES: usize = <f32x8 as PairLanes>::LANES;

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
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// The correction components (empty while it is off).
    correction: Vec<Vec<f32>>,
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
                correction: Vec::new(),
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
        for v in &mut p.correction {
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
        correction,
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
    // The correction matrices, allocated on their first rounding.
    correction.resize_with(pk.correction.len(), Vec::new);
    for (o, src) in correction.iter_mut().zip(&pk.correction) {
        if o.len() != n + LANES {
            o.resize(n + LANES, 0.0);
        }
        pairs.push((&mut o[..n], &src[..n]));
    }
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

impl<const D: usize> SinglePrecision<D> {
    /// Rounds the arrays of `pk` the sweep reads (first `n` entries; the
    /// viscous ones when `visc`, the excesses when `rest`, see
    /// [`round_packed`]), then returns where the pair loop reads them
    /// and the `f32` sums.
    pub(super) fn round<'a>(
        &'a mut self,
        pk: &'a Packed<D>,
        n: usize,
        visc: bool,
        rest: Option<&[f64]>,
    ) -> (Rounded<'a, D>, SumArrays<'a, f32, D>) {
        round_packed(pk, &mut self.packed, n, visc, rest);
        let s = &mut self.sums;
        let sums = SumArrays {
            acc: &mut s.acc,
            drho: &mut s.drho,
            xs: &mut s.xs,
            mu: &mut s.mu,
            nb: &mut s.nb,
        };
        let src = Rounded {
            pk,
            packed: &self.packed,
        };
        (src, sums)
    }

    /// Widens the `f32` sums of the first `n` particles into the `f64` ones
    /// the rates read (the XSPH ones when `xsph`).
    pub(super) fn widen(&self, sums: &mut Sums<D>, n: usize, xsph: bool) {
        let s32 = &self.sums;
        let (out, ..) = sums.arrays();
        let SumArrays {
            acc,
            drho,
            xs,
            mu,
            nb,
        } = out;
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
    }
}

/// The rounded arrays with the `f64` packing (its positions and fluid
/// counts), where the `f32` pair loop reads.
pub(super) struct Rounded<'a, const D: usize> {
    pk: &'a Packed<D>,
    packed: &'a Packed32<D>,
}

impl<const D: usize> PairSource<f32, D> for Rounded<'_, D> {
    #[inline(always)]
    fn arrays(&self, n: usize) -> PairArrays<'_, f32, D> {
        let (pk, p) = (self.pk, self.packed);
        let e = n + LANES - 1;
        PairArrays {
            fluid: pk.lanes(n),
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
            corr: super::lanes::correction_slices(&p.correction, e),
        }
    }
}
