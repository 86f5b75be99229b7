//! The symmetric pair sweep: each pair of particles within the support is
//! evaluated once and both of its contributions are added, the one to the
//! forward neighbour `b` straight into its sums, [`LANES`] at a time.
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

use crate::forces::{hmin, hsum, load, separation, FluidParams, Packed, PackedRun, LANES};
use nalgebra::SVector;

/// Sub-slices `k0..k1` of the sums of a view (exactly the run).
struct RunSums<'a, const D: usize> {
    acc: [&'a mut [f64]; D],
    drho: &'a mut [f64],
    xs: [&'a mut [f64]; D],
    mu: &'a mut [f64],
    nb: &'a mut [f64],
}
use crate::grid::{NeighbourGrid, Runs};
use crate::parts::{lock, part_len};
use sph_kernels::{F64Lanes, Kernel};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Cell layers past its own that a band's forward pairs write into.
const REACH: usize = 2;

/// Most colours of a band plan (one-layer bands).
pub(crate) const MAX_COLOURS: usize = 3;

/// A band of the sweep: first sorted index, first layer, end layer, and
/// the end of the sorted range it zeroes (from its first index) before its
/// pairs.
pub(crate) type Band = (usize, usize, usize, usize);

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

    /// The bands and their timing, for a sweep that writes other sums
    /// (`sweep_f32`).
    pub(crate) fn band_scratch(&mut self) -> (&mut [Vec<Band>; MAX_COLOURS], &mut Vec<AtomicU64>) {
        (&mut self.bands, &mut self.band_ns)
    }
}

/// Mutable views of the sums over a range of sorted indices starting at
/// `base`.
struct View<'a, const D: usize> {
    base: usize,
    acc: [&'a mut [f64]; D],
    drho: &'a mut [f64],
    xs: [&'a mut [f64]; D],
    mu: &'a mut [f64],
    nb: &'a mut [f64],
}

/// Per-particle sums over a range of sorted indices that the bands of a
/// sweep split between them (each band writes into its own part only).
pub(crate) trait BandView: Sized + Send {
    /// A view of nothing.
    fn empty() -> Self;
    /// Splits at sorted index `at` (≥ the view's first index).
    fn split_at(self, at: usize) -> (Self, Self);
}

impl<const D: usize> BandView for View<'_, D> {
    fn empty() -> Self {
        View::empty()
    }
    fn split_at(self, at: usize) -> (Self, Self) {
        View::split_at(self, at)
    }
}

impl<'a, const D: usize> View<'a, D> {
    /// All the view's arrays re-sliced to one common length, so that one
    /// bounds check per chunk serves every array.
    #[inline(always)]
    fn whole(&mut self) -> RunSums<'_, D> {
        let len = self.drho.len();
        let mut acc = self.acc.iter_mut();
        let mut xs = self.xs.iter_mut();
        RunSums {
            acc: std::array::from_fn(|_| &mut acc.next().expect("D arrays")[..len]),
            drho: &mut self.drho[..len],
            xs: std::array::from_fn(|_| &mut xs.next().expect("D arrays")[..len]),
            mu: &mut self.mu[..len],
            nb: &mut self.nb[..len],
        }
    }

    /// A view of nothing.
    fn empty() -> Self {
        View {
            base: 0,
            acc: std::array::from_fn(|_| <&mut [f64]>::default()),
            drho: <&mut [f64]>::default(),
            xs: std::array::from_fn(|_| <&mut [f64]>::default()),
            mu: <&mut [f64]>::default(),
            nb: <&mut [f64]>::default(),
        }
    }

    /// Splits at sorted index `at` (≥ base).
    fn split_at(self, at: usize) -> (Self, Self) {
        let m = at - self.base;
        let mut acc = self.acc;
        let mut xs = self.xs;
        let mut acc_r: [&'a mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
        let mut xs_r: [&'a mut [f64]; D] = std::array::from_fn(|_| <&mut [f64]>::default());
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
            View {
                base: self.base,
                acc,
                drho: drho_l,
                xs,
                mu: mu_l,
                nb: nb_l,
            },
            View {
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

/// Adds lanes `v` to `s[i..i + rem]` (all of them when `full`). The lanes
/// past a run's end hold exact zeros (their kernel factor is selected to 0
/// and multiplies every contribution), so they are added too, a whole
/// vector at a time, wherever the view extends that far (`full`): a run's
/// last chunk then costs one vector add instead of up to `LANES − 1`
/// scalar ones, each a branch of its own.
#[inline(always)]
pub(crate) fn add_lanes(s: &mut [f64], i: usize, rem: usize, full: bool, v: F64Lanes) {
    if full {
        let cur = load(s, i);
        s[i..i + LANES].copy_from_slice((cur + v).as_array());
    } else {
        // Not full: a run's last chunk, so rem < LANES.
        debug_assert!(rem < LANES);
        let v = v.to_array();
        for l in 0..rem {
            s[i + l] += v[l];
        }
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
}

/// Runs the sweep: fills `sums` (cell order) with the pair sums of every
/// particle. Fluid particles get all terms; boundary particles only their
/// density rate from fluid neighbours (dynamic boundary condition).
pub(crate) fn sweep<K: Kernel<D>, const D: usize>(
    inp: &SweepInput<'_, K, D>,
    sums: &mut Sums<D>,
) -> BandLoad {
    let n = inp.grid.sorted().len();
    let Sums {
        acc,
        drho,
        xs,
        mu,
        nb,
        bands,
        band_ns,
    } = sums;
    debug_assert!(drho.len() >= n + LANES);
    let timing = plan_bands(inp.grid, bands, band_ns);
    for colour in 0..timing.colours {
        let view = View {
            base: 0,
            acc: {
                let mut it = acc.iter_mut();
                std::array::from_fn(|_| &mut it.next().expect("D arrays")[..])
            },
            drho: &mut drho[..],
            xs: {
                let mut it = xs.iter_mut();
                std::array::from_fn(|_| &mut it.next().expect("D arrays")[..])
            },
            mu: &mut mu[..],
            nb: &mut nb[..],
        };
        let (visc, delta, xsph) = (
            inp.prm.any_viscosity,
            inp.prm.delta > 0.0,
            inp.prm.xsph > 0.0,
        );
        // One specialised loop per combination of the optional terms: no
        // flag is tested per pair, and the accumulators of an absent term
        // take no register.
        macro_rules! run {
            ($($v:literal $d:literal $x:literal),*) => {
                match (visc, delta, xsph) {
                    $(($v, $d, $x) => sweep_bands(
                        inp.grid,
                        &inp.pk.fluid_before,
                        &bands[colour],
                        view,
                        &timing,
                        |band, v| sweep_band::<K, D, $v, $d, $x>(inp, band, v),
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
}

/// Cuts the grid's layers into the bands of a sweep and sizes `band_ns`
/// for their timing. Bands of [`band_layers`](NeighbourGrid::band_layers)
/// layers take turns in `1 + ⌈2/layers⌉` colours (two for two-layer
/// bands, three for one-layer bands), so that a band's writes (its layers
/// and the [`REACH`] after them) never meet those of another band of its
/// colour; the colours run one after the other.
///
/// Each band zeroes the sums it is the first to write, before its pairs
/// (no separate pass): the layers of its write range that no non-empty
/// band of an earlier colour writes. These always start at its own first
/// layer; with two-layer bands, a band of the first colour zeroes its
/// layers and the next band's, and one of the second colour its own only
/// when the band before it is empty.
pub(crate) fn plan_bands<'t, const D: usize>(
    grid: &NeighbourGrid<D>,
    bands: &mut [Vec<Band>; MAX_COLOURS],
    band_ns: &'t mut Vec<AtomicU64>,
) -> Timing<'t> {
    // One band (one task) in 1-D, where a periodic x wraps the slowest axis.
    let layers = grid.layers();
    let band_layers = if D == 1 {
        layers.max(1)
    } else {
        grid.band_layers()
    };
    let colours = if D == 1 {
        1
    } else {
        1 + REACH.div_ceil(band_layers)
    };
    let band_count = layers.div_ceil(band_layers);
    if band_ns.len() != band_count {
        *band_ns = (0..band_count).map(|_| AtomicU64::new(0)).collect();
    }
    for b in bands.iter_mut() {
        b.clear();
    }
    let start = |z: usize| grid.layer_start(z.min(layers));
    let writes = |j: usize| {
        let z = j * band_layers;
        (z, (z + band_layers + REACH).min(layers))
    };
    let non_empty = |j: usize| {
        let z = j * band_layers;
        start((z + band_layers).min(layers)) > start(z)
    };
    // The first colour that writes layer `l` (`colours` where none does):
    // its writers are the few bands whose write range holds it.
    let first = |l: usize| {
        let lowest = (l + 1)
            .saturating_sub(band_layers + REACH)
            .div_ceil(band_layers);
        (lowest..=l / band_layers)
            .filter(|&j| non_empty(j))
            .map(|j| j % colours)
            .min()
            .unwrap_or(colours)
    };
    for j in (0..band_count).filter(|&j| non_empty(j)) {
        let (z, z1) = (j * band_layers, ((j + 1) * band_layers).min(layers));
        let colour = j % colours;
        let (_, w1) = writes(j);
        let mut end = z;
        while end < w1 && first(end) == colour {
            end += 1;
        }
        debug_assert!(
            (end..w1).all(|l| first(l) != colour || start(l + 1) == start(l)),
            "band {j} would leave a non-empty layer of its own unzeroed"
        );
        bands[colour].push((start(z), z, z1, start(end)));
    }
    Timing {
        band_ns,
        band_layers,
        colours,
        busy_ns: AtomicU64::new(0),
        capacity_ns: AtomicU64::new(0),
    }
}

/// The bands' times in the last sweep (they set the order of the next;
/// results do not depend on it), and the sweep's load: the time its
/// threads spent in bands against the threads times the sweep's wall time.
pub(crate) struct Timing<'a> {
    band_ns: &'a [AtomicU64],
    band_layers: usize,
    /// Colours of the plan: the passes run `bands[0..colours]` in turn.
    pub colours: usize,
    busy_ns: AtomicU64,
    capacity_ns: AtomicU64,
}

/// What a banded sweep kept its threads busy with: `busy` the seconds
/// spent inside bands summed over the threads, `capacity` the threads
/// times the sweep's wall seconds (their ratio is the sweep's parallel
/// balance; 1 when no thread waits).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct BandLoad {
    pub busy: f64,
    pub capacity: f64,
}

impl Timing<'_> {
    /// The load of the colours swept so far.
    pub(crate) fn load(&self) -> BandLoad {
        BandLoad {
            busy: self.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9,
            capacity: self.capacity_ns.load(Ordering::Relaxed) as f64 * 1e-9,
        }
    }

    fn slot(&self, band: &Band) -> &AtomicU64 {
        &self.band_ns[band.1 / self.band_layers]
    }

    fn last(&self, band: &Band) -> u64 {
        self.slot(band).load(Ordering::Relaxed)
    }

    fn record(&self, band: &Band, t: std::time::Duration) {
        self.slot(band)
            .store(t.as_nanos() as u64, Ordering::Relaxed);
    }
}

/// Runs the bands of one colour in parallel, longest first (by their time
/// in the last sweep). Each thread first takes its own bands, those whose
/// particles its part of the packing wrote (see `parts`), then any band
/// left, each time the longest left (greedy longest-first list
/// scheduling, so that the colour ends on short bands).
///
/// - With the bands halved recursively instead, a thread often waited for
///   the other's last long band: 12 % of the sweep's thread time over
///   `dam_break_bed`'s 1 s, against 5 % longest first.
/// - Own bands first keeps the packed arrays and the sums on the core that
///   writes them: the packing, which stores into arrays the other core
///   read in the last sweep, took 17 % less time; the DualSPHysics preset
///   132 against 146 ns per particle and step, `dam_break_bed`'s first
///   0.3 s 3 % less (5.51–5.54 against 5.65–5.73 s) and its 1 s about 1 %
///   less (its few heavy bands leave less choice). The idle share is 4 %.
/// - The lock of a band is released before the band runs: held, it made
///   the other thread wait there in its pass over the list.
///
/// The bands' write ranges do not overlap, and each band is computed alone,
/// so the results do not depend on which thread runs which band, nor on
/// the order.
pub(crate) fn sweep_bands<const D: usize, V: BandView, F: Fn(Band, V) + Sync>(
    grid: &NeighbourGrid<D>,
    fluid_before: &[u32],
    bands: &[Band],
    view: V,
    timing: &Timing<'_>,
    band: F,
) {
    let len = bands.len();
    if len == 0 {
        return;
    }
    // A band's cost: its time in the last sweep, else (before the first
    // one, or when it was empty) its particles, a fluid one counting as
    // three walls (about its share of pairs).
    let cost = |band: &Band| {
        let (k0, k1) = (band.0, grid.layer_start(band.2));
        let fluid = (fluid_before[k1] - fluid_before[k0]) as u64;
        let estimate = 3 * fluid + (k1 - k0) as u64 - fluid;
        (timing.last(band), estimate)
    };
    // Each band's view, from its first index to the next band's, with its
    // cost (one allocation per colour and step).
    type Job<V> = (
        (std::cmp::Reverse<(u64, u64)>, usize),
        usize,
        Mutex<Option<(Band, V)>>,
    );
    // A band's own thread: the one whose part of the packing (see `parts`)
    // holds the band's middle, which wrote what the band reads.
    let part = part_len(grid.sorted().len());
    let owner = |band: &Band| (band.0 + grid.layer_start(band.2)) / 2 / part;
    let mut jobs: Vec<Job<V>> = Vec::with_capacity(len);
    let mut rest = view;
    for (j, &band) in bands.iter().enumerate() {
        let mine = match bands.get(j + 1) {
            Some(next) => {
                let (mine, after) = rest.split_at(next.0);
                rest = after;
                mine
            }
            None => std::mem::replace(&mut rest, V::empty()),
        };
        // Largest first; equal costs in band order (first indices differ).
        let key = (std::cmp::Reverse(cost(&band)), band.0);
        jobs.push((key, owner(&band), Mutex::new(Some((band, mine)))));
    }
    jobs.sort_unstable_by_key(|(key, ..)| *key);
    let threads = rayon::current_num_threads().min(len);
    let start = std::time::Instant::now();
    let run = |(b, v): (Band, V)| {
        let t0 = std::time::Instant::now();
        band(b, v);
        let t = t0.elapsed();
        timing.record(&b, t);
        timing
            .busy_ns
            .fetch_add(t.as_nanos() as u64, Ordering::Relaxed);
    };
    // The colour's capacity: every pool thread, for its whole wall time.
    let capacity = || {
        let wall = start.elapsed().as_nanos() as u64;
        timing.capacity_ns.fetch_add(
            wall * rayon::current_num_threads() as u64,
            Ordering::Relaxed,
        );
    };
    // The lock is released before the band runs.
    let take = |m: &Mutex<Option<_>>| lock(m).take();
    let work = || {
        let me = rayon::current_thread_index().unwrap_or(0);
        // Its own bands first, then any left, each longest first.
        for (_, owner, m) in &jobs {
            if *owner == me {
                if let Some(job) = take(m) {
                    run(job);
                }
            }
        }
        for (.., m) in &jobs {
            if let Some(job) = take(m) {
                run(job);
            }
        }
    };
    if threads <= 1 {
        work();
        capacity();
        return;
    }
    rayon::scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| work());
        }
        work();
    });
    capacity();
}

/// The particles of one band (layers `z0..z1`, cell order) and their
/// forward pairs; the forward rows are found once per cell.
fn sweep_band<
    K: Kernel<D>,
    const D: usize,
    const VISC: bool,
    const DELTA: bool,
    const XSPH: bool,
>(
    inp: &SweepInput<'_, K, D>,
    (k0, z0, z1, zero_end): Band,
    mut view: View<'_, D>,
) {
    let grid = inp.grid;
    let mut own = Runs::default();
    let mut rows = Runs::default();
    // Every array over the same length: one bounds check per chunk.
    let p = inp.pk.lanes(grid.sorted().len());
    let base = view.base;
    let mut o = view.whole();
    if zero_end > k0 {
        let (z0, z1) = (k0 - base, zero_end - base);
        for d in 0..D {
            o.acc[d][z0..z1].fill(0.0);
            if XSPH {
                o.xs[d][z0..z1].fill(0.0);
            }
        }
        o.drho[z0..z1].fill(0.0);
        o.mu[z0..z1].fill(0.0);
        o.nb[z0..z1].fill(0.0);
    }
    grid.for_each_cell_in_layers(z0, z1, |_, ca, k0, k1| {
        grid.forward_rows_into(ca, &mut rows);
        for ka in k0..k1 {
            grid.own_row_forward_into(ka, ca, &mut own);
            // Fluid particles get every term; a wall only the terms of
            // its fluid neighbours and its own density rate.
            if p.tag[ka] >= 0.0 {
                pair_sums::<K, D, true, VISC, DELTA, XSPH>(inp, &p, &mut o, base, ka, &own, &rows);
            } else {
                pair_sums::<K, D, false, VISC, false, false>(
                    inp, &p, &mut o, base, ka, &own, &rows,
                );
            }
        }
    });
}

/// Both contributions of every forward pair of particle `ka`: `FA` whether
/// `ka` is fluid, `VISC`, `DELTA` and `XSPH` whether the viscous, δ-SPH and
/// XSPH terms are on.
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
    p: &PackedRun<'_, D>,
    o: &mut RunSums<'_, D>,
    base: usize,
    ka: usize,
    own: &Runs,
    rows: &Runs,
) {
    // A local copy: its constants stay in registers (a reference could
    // alias the sums written in the loop).
    let kernel = *inp.kernel;
    let (pk, prm) = (p, inp.prm);
    let s = F64Lanes::splat;
    let z = D - 1;
    let support2 = inp.grid.support_squared();
    let tag_a = pk.tag[ka];
    let fa = FA;
    let (use_delta, use_xsph, any_visc) = (FA && DELTA, FA && XSPH, VISC);
    let rho_a = pk.density[ka];
    let (rhoa, vola, massa) = (s(rho_a), s(pk.volume[ka]), s(pk.mass[ka]));
    let neg_massa = s(-pk.mass[ka]);
    let inv_rho_a = 1.0 / rho_a;
    let (inv_rhoa, pra, mua) = (s(inv_rho_a), s(pk.pressure[ka]), s(pk.viscosity[ka]));
    let two_inv_rhoa = s(2.0 * inv_rho_a);
    let (h, eta2) = (s(prm.h), s(prm.eta2));
    let alpha_c0a = s(pk.alpha_c[ka]);
    let (diff_coef, hydro) = if use_delta {
        let rho0 = inp.rest_density[tag_a as usize];
        let c0a = inp.sound_speed[tag_a as usize];
        (
            s(-2.0 * prm.delta * prm.h * c0a),
            s(rho0 * prm.gravity[z].abs() / (c0a * c0a)),
        )
    } else {
        (F64Lanes::ZERO, F64Lanes::ZERO)
    };
    let tag_av = s(tag_a);
    let pos_a = SVector::<f64, D>::from_fn(|d, _| pk.pos[d][ka]);
    let va: [F64Lanes; D] = std::array::from_fn(|d| s(pk.vel[d][ka]));
    let vva: [F64Lanes; D] = std::array::from_fn(|d| s(pk.visc_vel[d][ka]));
    let mut nb_a = 0u32;
    let mut acc_a = [F64Lanes::ZERO; D];
    let mut drho_a = F64Lanes::ZERO;
    let mut xs_a = [F64Lanes::ZERO; D];
    // The most negative μ_ab (−max |μ_ab|).
    let mut mu_a = F64Lanes::ZERO;
    for &(k0, k1, shift) in own.as_slice().iter().chain(rows.as_slice()) {
        let (k0, k1) = (k0 as usize, k1 as usize);
        // A wall pairs with fluid only.
        if !fa && p.dry(k0, k1) {
            continue;
        }
        let mut k = k0;
        while k < k1 {
            let rem = k1 - k;
            let i = k - base;
            let full = rem >= LANES || i + LANES <= o.drho.len();
            let (r, r2, mut active) = separation(p, &pos_a, k, rem, shift, support2);
            let tag_b = load(p.tag, k);
            let fb = tag_b.simd_ge(F64Lanes::ZERO);
            if !fa {
                active &= fb;
            }
            if active.any() {
                nb_a += active.to_bitmask().count_ones();
                add_lanes(o.nb, i, rem, full, active & F64Lanes::ONE);
                let rr = r2.sqrt();
                let f = active.select(kernel.f_lanes(rr), F64Lanes::ZERO);
                let volb = load(p.volume, k);
                let rhob = load(p.density, k);
                let massb = load(p.mass, k);
                let mut vab = [F64Lanes::ZERO; D];
                let mut vdotr = F64Lanes::ZERO;
                for d in 0..D {
                    vab[d] = va[d] - load(p.vel[d], k);
                    vdotr += vab[d] * r[d];
                }
                // One division for 1/(r² + η²) and 1/(ρ_a + ρ_b).
                let r2e = r2 + eta2;
                let rho_sum = rhoa + rhob;
                let inv = F64Lanes::ONE / (r2e * rho_sum);
                let inv_r2e = inv * rho_sum;
                // Monaghan: m Π with μ_ab = h min(v·r, 0)/(r² + η²),
                // α c̄ 2/(ρ_a + ρ_b) = α (c_a + c_b)/(ρ_a + ρ_b).
                let mu_ab = h * vdotr.fast_min(F64Lanes::ZERO) * inv_r2e;
                mu_a = mu_a.fast_min(active.select(mu_ab, F64Lanes::ZERO));
                let cv = (alpha_c0a + load(p.alpha_c, k)) * mu_ab * (inv * r2e);
                let inv_rhob = load(p.inv_density, k);
                // Pressure and Π: with V = m/ρ, the ∇_a W coefficients are
                // m_b g for a and −m_a g for b (∇_b W = −∇_a W), where
                // g = (Π-part − (P_a + P_b)/(ρ_a ρ_b)) F.
                let g = (cv - (pra + load(p.pressure, k)) * inv_rhob * inv_rhoa) * f;
                let ca = massb * g;
                let cb = neg_massa * g;
                let mut acc_b = [F64Lanes::ZERO; D];
                for d in 0..D {
                    // A wall's own acceleration is not used.
                    if FA {
                        acc_a[d] += r[d] * ca;
                    }
                    acc_b[d] = r[d] * cb;
                }
                if any_visc {
                    let mub = load(p.viscosity, k);
                    // μ_a, μ_b with a wall taking its fluid partner's value;
                    // harmonic mean, equal values kept as they are.
                    let m1 = if fa { mua } else { mub };
                    let m2 = fb.select(mub, m1);
                    let equal = m2.simd_eq(m1);
                    // Inside one fluid every lane is equal: no division.
                    let mu_pair = if equal.all() {
                        m1
                    } else {
                        equal.select(m1, s(2.0) * m1 * m2 / (m1 + m2))
                    };
                    // 2 μ r² F/((r² + η²) ρ_a ρ_b), times m_b for a and
                    // m_a for b.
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
                // Continuity ρ_a V_b v_ab·∇_a W (and ρ_b V_a v_ab·∇_a W for
                // b), with the δ-SPH term u of Fourtakas et al. (2019):
                // −2δhc0 (ρ_b − ρ_a − ρ0 g (z_a − z_b)/c0²) F, same phase
                // only (the hydrostatic part of ρ_b − ρ_a removed).
                let (mut dpa, mut dpb) = (rhoa * vdotr, rhob * vdotr);
                if use_delta || use_xsph {
                    let same = tag_b.simd_eq(tag_av);
                    if use_delta {
                        let u =
                            same.select(diff_coef * ((rhob - rhoa) - hydro * r[z]), F64Lanes::ZERO);
                        dpa += u;
                        dpb -= u;
                    }
                    if use_xsph {
                        let w = (same & active).select(kernel.w_lanes(rr), F64Lanes::ZERO);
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
    o.nb[ia] += nb_a as f64;
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Particles in some layers of a 2-D grid, others left empty.
    fn grid(band_layers: usize, empty: &[usize]) -> NeighbourGrid<2> {
        let support = 0.2;
        let mut g = NeighbourGrid::new(Vector2::zeros(), Vector2::new(1.0, 2.0), support, false);
        g.set_band_layers(band_layers);
        let cell = 0.5 * support;
        let mut pos = Vec::new();
        for z in 0..20 {
            if empty.contains(&z) {
                continue;
            }
            for i in 0..3 {
                let x = 0.05 + 0.3 * i as f64;
                pos.push(Vector2::new(x, (z as f64 + 0.5) * cell));
            }
        }
        g.build(&pos).unwrap();
        g
    }

    /// Every plan zeroes each particle's sums exactly once, from the first
    /// band (in colour order) that writes them, and no two bands of one
    /// colour write the same layer: with one-layer and two-layer bands, and
    /// with empty layers in places that move the first writer.
    #[test]
    fn bands_zero_each_sum_once_before_its_first_write() {
        let cases: [&[usize]; 5] = [&[], &[0, 1], &[3], &[4, 5, 6], &[2, 7, 8, 12, 19]];
        for band_layers in [1, 2] {
            for empty in cases {
                let g = grid(band_layers, empty);
                let layers = g.layers();
                let mut bands = Default::default();
                let mut ns = Vec::new();
                let t = plan_bands(&g, &mut bands, &mut ns);
                assert_eq!(t.colours, if band_layers == 1 { 3 } else { 2 });
                let n = g.sorted().len();
                let layer_of = |k: usize| (0..layers).find(|&z| g.layer_start(z + 1) > k).unwrap();
                // Replays the plan: per particle, whether zeroed, written.
                let (mut zeroed, mut written) = (vec![0; n], vec![false; n]);
                for colour in &bands[..t.colours] {
                    let mut wrote = vec![false; layers];
                    for &(k0, z0, z1, zero_end) in colour {
                        assert_eq!(k0, g.layer_start(z0));
                        for k in k0..zero_end {
                            assert!(
                                !written[k],
                                "layers {band_layers}, empty {empty:?}: {k} zeroed after a write"
                            );
                            zeroed[k] += 1;
                        }
                        let w1 = (z1 + REACH).min(layers);
                        for z in z0..w1 {
                            assert!(!wrote[z], "layers {band_layers}, empty {empty:?}: layer {z} written twice in one colour");
                            wrote[z] = true;
                        }
                        for k in g.layer_start(z0)..g.layer_start(w1) {
                            assert!(zeroed[k] == 1, "layers {band_layers}, empty {empty:?}: {k} (layer {}) written unzeroed", layer_of(k));
                            written[k] = true;
                        }
                    }
                }
                assert!(
                    zeroed.iter().all(|&z| z == 1),
                    "layers {band_layers}, empty {empty:?}: {zeroed:?}"
                );
            }
        }
    }
}
