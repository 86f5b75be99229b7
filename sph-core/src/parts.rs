//! Static splitting of the cheap, memory-bound passes of a step: every
//! pass cuts its index range into the same contiguous parts, one per
//! thread, and part `t` runs on pool thread `t` when that thread is free.
//!
//! On the 2-core machines this was tuned on, reading data the other core
//! wrote last costs about three times as much as reading one's own: a
//! packing pass that took 8 ns per particle on one thread took 23 ns on
//! one of two threads, right after a pass that had split the same arrays
//! differently. Keeping each thread on the same part of the arrays from
//! pass to pass keeps more of the data in its core's cache: with the
//! packing, pressure, rates and integration passes cut this way,
//! `dam_break_bed` ran 5 % faster (211 against 222 ns per particle and step
//! over its first 0.3 s, alternating runs). A thread that finds its own
//! part taken runs another, so a part never waits for a busy thread.
//!
//! Results do not depend on the split: each index is computed alone, and
//! reductions merge the parts in index order.
//!
//! Two helpers serve the same cache and wake-up costs: [`keep_pool_awake`]
//! runs a serial section while another pool thread spins, so that the pass
//! after it does not wait for a sleeping thread, and [`store_changed`]
//! skips the stores that would not change an array's bits.

use std::sync::Mutex;

/// Resizes a padded per-particle array (`n` entries, then `pad` zeros)
/// to `n_new` entries: the first entries keep their values (scratch the
/// next pass overwrites), new entries and the padding are zero, as in an
/// array allocated for `n_new` particles, and the allocation is kept.
pub(crate) fn refit<T: Copy + Default>(v: &mut Vec<T>, n_new: usize, pad: usize) {
    let keep = v.len().saturating_sub(pad).min(n_new);
    v.truncate(keep);
    v.resize(n_new + pad, T::default());
}

/// Most parts a pass is cut into.
pub(crate) const MAX_PARTS: usize = 8;

/// Number of parts for the current pool.
pub(crate) fn part_count() -> usize {
    rayon::current_num_threads().clamp(1, MAX_PARTS)
}

/// Length of each part (the last may be shorter) for `n` indices.
pub(crate) fn part_len(n: usize) -> usize {
    n.div_ceil(part_count()).max(1)
}

/// Locks `m`, also after a panic elsewhere (the data are plain slots).
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `f` on each item (at most [`MAX_PARTS`], in index order), item `i`
/// preferably on pool thread `i`; returns the results by item index.
pub(crate) fn run_parts<A: Send, R: Send>(
    items: impl Iterator<Item = A>,
    f: impl Fn(A) -> R + Sync,
) -> [Option<R>; MAX_PARTS] {
    let slots: [Mutex<Option<A>>; MAX_PARTS] = std::array::from_fn(|_| Mutex::new(None));
    let mut count = 0;
    for (i, a) in items.enumerate() {
        assert!(i < MAX_PARTS, "more than MAX_PARTS parts");
        *lock(&slots[i]) = Some(a);
        count += 1;
    }
    let results: [Mutex<Option<R>>; MAX_PARTS] = std::array::from_fn(|_| Mutex::new(None));
    let job = || {
        let me = rayon::current_thread_index().unwrap_or(0);
        // One's own part first, then any other left.
        let taken = (0..count)
            .map(|j| (me + j) % count)
            .find_map(|i| lock(&slots[i]).take().map(|a| (i, a)));
        if let Some((i, a)) = taken {
            let r = f(a);
            *lock(&results[i]) = Some(r);
        }
    };
    if count > 1 {
        rayon::scope(|s| {
            for _ in 1..count {
                s.spawn(|_| job());
            }
            job();
        });
    } else {
        job();
    }
    results.map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
}

/// Runs the serial `f` while another pool thread, if one is free, spins
/// until it is done. A thread that finds no work sleeps after a few
/// microseconds, and waking it for the next pass costs more on this kind
/// of virtual machine than the pass it joins; kept spinning, it takes its
/// part of that pass at once.
pub(crate) fn keep_pool_awake<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    use std::sync::atomic::{AtomicBool, Ordering};
    if rayon::current_num_threads() < 2 {
        return f();
    }
    let done = AtomicBool::new(false);
    let (r, ()) = rayon::join(
        || {
            let r = f();
            done.store(true, Ordering::Release);
            r
        },
        || {
            while !done.load(Ordering::Acquire) {
                std::hint::spin_loop();
            }
        },
    );
    r
}

/// A value whose stores [`store_changed`] can skip.
pub(crate) trait SameBits: Copy {
    /// Whether `self` and `other` are the same bits (for `f64`, `-0.0`
    /// and `0.0` differ and a NaN equals itself).
    fn same_bits(self, other: Self) -> bool;
}

impl SameBits for f64 {
    #[inline(always)]
    fn same_bits(self, other: Self) -> bool {
        self.to_bits() == other.to_bits()
    }
}

impl SameBits for u32 {
    #[inline(always)]
    fn same_bits(self, other: Self) -> bool {
        self == other
    }
}

/// Stores `v` into `slot` only if it changes the bits there. For arrays
/// that every thread reads and that change little from step to step (the
/// grid's cell starts, the packed masses): a store takes the cache line
/// away from the other cores' caches, a load that finds it unchanged does
/// not.
#[inline(always)]
pub(crate) fn store_changed<T: SameBits>(slot: &mut T, v: T) {
    if !slot.same_bits(v) {
        *slot = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every part runs exactly once and its result lands at its index,
    /// whatever the pool size (including more threads than parts).
    #[test]
    fn each_part_runs_once_and_results_keep_their_index() {
        for threads in [1, 2, 3, 12] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            pool.install(|| {
                let n = 1001;
                let mut data = vec![0u32; n];
                let len = part_len(n);
                let out = run_parts(data.chunks_mut(len).enumerate(), |(c, chunk)| {
                    for (j, x) in chunk.iter_mut().enumerate() {
                        *x += (c * len + j) as u32;
                    }
                    chunk.len()
                });
                assert!(data.iter().enumerate().all(|(i, &x)| x == i as u32));
                let parts = n.div_ceil(len);
                assert_eq!(parts, part_count());
                for (i, r) in out.iter().enumerate() {
                    let want = (i < parts).then(|| len.min(n - i * len));
                    assert_eq!(*r, want, "part {i} on {threads} threads");
                }
            });
        }
    }
}
