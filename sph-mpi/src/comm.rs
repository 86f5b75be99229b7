//! The communicator trait: what the driver needs from MPI (or threads).

/// A group of ranks that exchange byte messages collectively: every rank
/// calls the same collectives in the same order.
pub trait Comm {
    /// This rank (0-based).
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// Sends `send[r]` to rank `r` (this rank's own entry included) and
    /// returns what every rank sent to this one, in rank order.
    fn all_to_all(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>>;
    /// Every rank's `bytes`, in rank order, on every rank.
    fn all_gather(&self, bytes: &[u8]) -> Vec<Vec<u8>>;

    /// Every rank's `x`, in rank order.
    fn gather_f64(&self, x: f64) -> Vec<f64> {
        self.all_gather(&x.to_le_bytes())
            .iter()
            .map(|b| f64::from_le_bytes(b[..8].try_into().expect("8 bytes")))
            .collect()
    }

    /// Every rank's `x`, in rank order.
    fn gather_u64(&self, x: u64) -> Vec<u64> {
        self.all_gather(&x.to_le_bytes())
            .iter()
            .map(|b| u64::from_le_bytes(b[..8].try_into().expect("8 bytes")))
            .collect()
    }

    /// The largest `x` over the ranks.
    fn max_f64(&self, x: f64) -> f64 {
        self.gather_f64(x)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The sum of `x` over the ranks (exact).
    fn sum_u64(&self, x: u64) -> u64 {
        self.gather_u64(x).into_iter().sum()
    }
}

/// What a rank sent and waited for (counted by the driver).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommStats {
    /// Bytes this rank sent to other ranks in particle exchanges.
    pub bytes_sent: u64,
    /// Particle records sent to other ranks (own and halo).
    pub records_sent: u64,
    /// Wall time in collectives (s): waiting for the slowest rank included.
    pub wait: f64,
    /// Re-cuts of the slabs.
    pub rebalances: u64,
}
