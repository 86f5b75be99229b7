//! The symmetric pair sweep: each pair of particles within the support is
//! evaluated once and both of its contributions are added, the one to the
//! forward neighbour `b` straight into its sums, a vector of lanes at a
//! time.
//!
//! Work is split into bands of cell layers along the slowest axis (y in
//! 2-D, z or the widest axis in 3-D). A particle's forward neighbours lie
//! in its own layer and the next two, so a band writes only into itself
//! and the two layers after it: with two-layer bands all even bands run in
//! parallel, then all odd bands; with one-layer bands (a fluid spanning
//! few layers, `SolverConfig::band_layers`) three colours take turns. The
//! bands do not depend on the number of threads, and inside a band the
//! particles are taken in cell order, so every sum is accumulated in the
//! same order whatever the thread count.
//!
//! Both precisions run the one pair loop of `pair.rs`, generic over its
//! lane type (`lanes.rs`): [`sweep`] on the `f64` lanes of the packing,
//! [`sweep_f32`] on eight `f32` lanes through the rounded arrays of
//! `single.rs`. The bands and their scheduling are in `bands.rs`, the
//! views of the sums the bands write in `views.rs`.

mod bands;
mod lanes;
mod pair;
mod single;
mod views;

pub(crate) use bands::{plan_bands, sweep_bands, Band, BandLoad, BandView, MAX_COLOURS};
pub(crate) use single::SinglePrecision;
pub(crate) use views::add_lanes;

use crate::forces::{FluidParams, Packed, LANES};
use crate::grid::NeighbourGrid;
use lanes::{PairLanes, PairSource};
use sph_kernels::{f32x8, F64Lanes, Kernel};
use std::sync::atomic::AtomicU64;
use views::SumArrays;

/// Per-particle sums of the sweep in cell order, padded by [`LANES`].
#[derive(Debug)]
pub(crate) struct Sums<const D: usize> {
    /// Σ of the force terms without gravity, m/s².
    pub acc: [Vec<f64>; D],
    /// Density rate (continuity + δ-SPH), kg/m^D/s.
    pub drho: Vec<f64>,
    /// XSPH velocity correction before ε, m/s.
    pub xs: [Vec<f64>; D],
    /// Largest |μ_ab| of the pairs evaluated from the particle, m/s.
    pub mu: Vec<f64>,
    /// Neighbour count (as f64 lanes).
    pub nb: Vec<f64>,
    /// Bands of the last sweep, per colour.
    bands: [Vec<Band>; MAX_COLOURS],
    /// Wall time (ns) each band (by first layer / band layers) took in the
    /// last sweep, the order of the next one.
    band_ns: Vec<AtomicU64>,
}

impl<const D: usize> Sums<D> {
    pub fn new(n: usize) -> Self {
        let v = || vec![0.0; n + LANES];
        Self {
            acc: std::array::from_fn(|_| v()),
            drho: v(),
            xs: std::array::from_fn(|_| v()),
            mu: v(),
            nb: v(),
            bands: Default::default(),
            band_ns: Vec::new(),
        }
    }

    /// Number of `f64` arrays (for the memory report).
    pub const ARRAYS: usize = 2 * D + 3;

    /// As [`new`](Self::new)`(n)`, keeping the allocations and the bands'
    /// timings (see `refit`).
    pub fn resize(&mut self, n: usize) {
        use crate::parts::refit;
        for d in 0..D {
            refit(&mut self.acc[d], n, LANES);
            refit(&mut self.xs[d], n, LANES);
        }
        for v in [&mut self.drho, &mut self.mu, &mut self.nb] {
            refit(v, n, LANES);
        }
    }

    /// The sums, and the bands and their timing.
    pub(crate) fn arrays(
        &mut self,
    ) -> (
        SumArrays<'_, f64, D>,
        &mut [Vec<Band>; MAX_COLOURS],
        &mut Vec<AtomicU64>,
    ) {
        let sums = SumArrays {
            acc: &mut self.acc,
            drho: &mut self.drho,
            xs: &mut self.xs,
            mu: &mut self.mu,
            nb: &mut self.nb,
        };
        (sums, &mut self.bands, &mut self.band_ns)
    }
}

/// Everything a sweep reads.
pub(crate) struct SweepInput<'a, K, const D: usize> {
    pub kernel: &'a K,
    pub grid: &'a NeighbourGrid<D>,
    pub pk: &'a Packed<D>,
    pub prm: &'a FluidParams<D>,
    /// Rest density of each phase, kg/m^D.
    pub rest_density: &'a [f64],
    /// Reference sound speed of each phase, m/s.
    pub sound_speed: &'a [f64],
    /// δ-SPH's local hydrostatic gradient and half its derivative per
    /// particle in cell order (`Packed::hydro`), or `None` for the
    /// gradient linearised at rest, `|g| ρ0/c0²` per phase.
    pub hydro: Option<&'a [Vec<f64>; 2]>,
}

/// Runs the sweep: fills `sums` (cell order) with the pair sums of every
/// particle. Fluid particles get all terms; boundary particles only their
/// density rate from fluid neighbours (dynamic boundary condition).
pub(crate) fn sweep<K: Kernel<D>, const D: usize>(
    inp: &SweepInput<'_, K, D>,
    sums: &mut Sums<D>,
) -> BandLoad {
    let n = inp.grid.sorted().len();
    debug_assert!(sums.drho.len() >= n + LANES);
    let (out, bands, band_ns) = sums.arrays();
    sweep_colours::<F64Lanes, K, D>(inp, inp.pk, out, bands, band_ns)
}

/// The single-precision sweep: fills `sums` (cell order, `f64`) as
/// [`sweep`] does, through the `f32` arrays of `sp`.
pub(crate) fn sweep_f32<K: Kernel<D>, const D: usize>(
    inp: &SweepInput<'_, K, D>,
    sp: &mut SinglePrecision<D>,
    sums: &mut Sums<D>,
) -> BandLoad {
    let n = inp.grid.sorted().len();
    let (visc, delta) = (inp.prm.any_viscosity, inp.prm.delta > 0.0);
    let rest = delta.then_some(inp.rest_density);
    let (src, out) = sp.round(inp.pk, n, visc, rest);
    let (_, bands, band_ns) = sums.arrays();
    let load = sweep_colours::<f32x8, K, D>(inp, &src, out, bands, band_ns);
    // Widened into the f64 sums the rates read.
    sp.widen(sums, n, inp.prm.xsph > 0.0);
    load
}

/// Plans the bands and runs their colours in turn, each band through the
/// pair loop on the lanes `L`, into `out`.
fn sweep_colours<L: PairLanes, K: Kernel<D>, const D: usize>(
    inp: &SweepInput<'_, K, D>,
    src: &impl PairSource<L::Scalar, D>,
    mut out: SumArrays<'_, L::Scalar, D>,
    bands: &mut [Vec<Band>; MAX_COLOURS],
    band_ns: &mut Vec<AtomicU64>,
) -> BandLoad {
    let timing = plan_bands(inp.grid, bands, band_ns);
    let (visc, delta, xsph, riemann) = (
        inp.prm.any_viscosity,
        inp.prm.delta > 0.0,
        inp.prm.xsph > 0.0,
        inp.prm.riemann_eta > 0.0,
    );
    let kgc = inp.prm.gradient_correction;
    for colour in 0..timing.colours {
        let view = out.view();
        // One specialised loop per combination of the optional terms: no
        // flag is tested per pair, and the accumulators of an absent term
        // take no register.
        macro_rules! run {
            ($($v:literal $d:literal $x:literal $r:literal),*) => {
                match (visc, delta, xsph, riemann, kgc) {
                    $(($v, $d, $x, $r, false) => sweep_bands(
                        inp.grid,
                        &inp.pk.fluid_before,
                        &bands[colour],
                        view,
                        &timing,
                        |band, v| pair::sweep_band::<L, K, D, $v, $d, $x, $r, false>(inp, src, band, v),
                    ),
                    ($v, $d, $x, $r, true) => sweep_bands(
                        inp.grid,
                        &inp.pk.fluid_before,
                        &bands[colour],
                        view,
                        &timing,
                        |band, v| pair::sweep_band::<L, K, D, $v, $d, $x, $r, true>(inp, src, band, v),
                    ),)*
                }
            };
        }
        run!(
            false false false false, false false true false, false true false false,
            false true true false, true false false false, true false true false,
            true true false false, true true true false,
            false false false true, false false true true, false true false true,
            false true true true, true false false true, true false true true,
            true true false true, true true true true
        );
    }
    timing.load()
}
