//! The bands of the pair sweep and of the other banded passes: the plan
//! that cuts the grid's cell layers into bands and colours
//! ([`plan_bands`]), their timing and load ([`Timing`], [`BandLoad`]) and
//! the scheduling of one colour's bands over the threads
//! ([`sweep_bands`]). Reads the neighbour grid and the parts of the
//! packing; knows nothing of what a band computes.

use crate::grid::NeighbourGrid;
use crate::parts::{lock, part_len};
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

/// Per-particle sums over a range of sorted indices that the bands of a
/// sweep split between them (each band writes into its own part only).
pub(crate) trait BandView: Sized + Send {
    /// A view of nothing.
    fn empty() -> Self;
    /// Splits at sorted index `at` (≥ the view's first index).
    fn split_at(self, at: usize) -> (Self, Self);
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
    // One band (one task) where the slowest axis is periodic (its last
    // layers' forward pairs reach its first ones), as in 1-D.
    let one_band = D == 1 || grid.wraps_slowest();
    let layers = grid.layers();
    let band_layers = if one_band {
        layers.max(1)
    } else {
        grid.band_layers()
    };
    let colours = if one_band {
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
