//! Slabs along one axis: rank `r` owns `[cut[r−1], cut[r])` (the first
//! and last slabs are open to the domain's ends).

/// The cuts of a slab decomposition.
#[derive(Debug, Clone, PartialEq)]
pub struct Slabs {
    /// The axis the slabs are cut along.
    pub axis: usize,
    /// `size − 1` increasing cut coordinates (m).
    pub cuts: Vec<f64>,
}

impl Slabs {
    /// Cuts that give each of `size` ranks about the same number of the
    /// `coords` (their positions along `axis`, m).
    pub fn balanced(axis: usize, size: usize, coords: &[f64]) -> Self {
        let mut sorted = coords.to_vec();
        sorted.sort_unstable_by(f64::total_cmp);
        let n = sorted.len();
        let cuts = (1..size)
            .map(|k| {
                let i = (k * n / size).min(n.saturating_sub(1));
                if n == 0 {
                    0.0
                } else if i == 0 {
                    sorted[0]
                } else {
                    0.5 * (sorted[i - 1] + sorted[i])
                }
            })
            .collect();
        Self { axis, cuts }
    }

    /// Cuts from a histogram of particle counts in `bins` equal bins over
    /// `[lo, hi]` along `axis`: each cut at the first bin edge where the
    /// count to its left reaches the rank's share. Every rank computes the
    /// same cuts from the same summed histogram.
    pub fn from_histogram(axis: usize, size: usize, lo: f64, hi: f64, counts: &[u64]) -> Self {
        let total: u64 = counts.iter().sum();
        let width = (hi - lo) / counts.len().max(1) as f64;
        let mut cuts = Vec::with_capacity(size.saturating_sub(1));
        let mut below = 0u64;
        let mut bin = 0usize;
        for k in 1..size {
            let share = (k as u64 * total).div_ceil(size as u64);
            while bin < counts.len() && below < share {
                below += counts[bin];
                bin += 1;
            }
            cuts.push(lo + bin as f64 * width);
        }
        Self { axis, cuts }
    }

    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.cuts.len() + 1
    }

    /// The rank that owns coordinate `x` along the axis.
    pub fn owner(&self, x: f64) -> usize {
        self.cuts.partition_point(|&c| c <= x)
    }

    /// Whether `x` lies within `width` of rank `r`'s slab (inside it too).
    pub fn near(&self, r: usize, x: f64, width: f64) -> bool {
        let lo = if r == 0 {
            f64::NEG_INFINITY
        } else {
            self.cuts[r - 1]
        };
        let hi = self.cuts.get(r).copied().unwrap_or(f64::INFINITY);
        x >= lo - width && x < hi + width
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_cuts_share_the_particles_evenly() {
        let coords: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin()).collect();
        let s = Slabs::balanced(0, 3, &coords);
        let mut counts = [0usize; 3];
        for &x in &coords {
            counts[s.owner(x)] += 1;
        }
        assert!(
            counts.iter().all(|&c| (332..=335).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn histogram_cuts_follow_the_mass() {
        // All the mass in the left quarter: both cuts land there.
        let mut counts = vec![0u64; 100];
        for c in counts.iter_mut().take(25) {
            *c = 10;
        }
        let s = Slabs::from_histogram(0, 3, 0.0, 1.0, &counts);
        assert_eq!(s.cuts.len(), 2);
        assert!(s.cuts[0] > 0.07 && s.cuts[0] < 0.1, "{:?}", s.cuts);
        assert!(s.cuts[1] > 0.15 && s.cuts[1] < 0.18, "{:?}", s.cuts);
    }

    #[test]
    fn owner_and_near_agree_on_the_cuts() {
        let s = Slabs {
            axis: 0,
            cuts: vec![1.0, 2.0],
        };
        assert_eq!(s.owner(0.5), 0);
        assert_eq!(s.owner(1.0), 1);
        assert_eq!(s.owner(5.0), 2);
        assert!(s.near(1, 0.8, 0.25) && !s.near(1, 0.7, 0.25));
        assert!(s.near(0, -100.0, 0.0) && s.near(2, 100.0, 0.0));
    }
}
