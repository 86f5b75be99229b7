//! Ranks as threads of one process, for tests and for machines without MPI.
//!
//! Every collective writes this rank's messages into a shared table, waits
//! at a barrier for every rank, reads what was sent to it and waits again,
//! so that no rank overwrites a slot before it was read. A rank that panics
//! leaves the others waiting at the barrier: for tests, where the panic is
//! reported, not for production runs (use MPI).

use crate::comm::Comm;
use std::sync::{Arc, Barrier, Mutex};

struct Shared {
    barrier: Barrier,
    /// `slots[from * size + to]`.
    slots: Mutex<Vec<Vec<u8>>>,
}

/// One rank of a group of threads (see [`run_ranks`]).
pub struct ThreadComm {
    rank: usize,
    size: usize,
    shared: Arc<Shared>,
}

/// Runs `f` on `size` ranks, one thread each, and returns their results in
/// rank order.
pub fn run_ranks<T: Send>(size: usize, f: impl Fn(ThreadComm) -> T + Sync) -> Vec<T> {
    let size = size.max(1);
    let shared = Arc::new(Shared {
        barrier: Barrier::new(size),
        slots: Mutex::new(vec![Vec::new(); size * size]),
    });
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..size)
            .map(|rank| {
                let comm = ThreadComm {
                    rank,
                    size,
                    shared: Arc::clone(&shared),
                };
                let f = &f;
                scope.spawn(move || f(comm))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

impl ThreadComm {
    fn slots(&self) -> std::sync::MutexGuard<'_, Vec<Vec<u8>>> {
        self.shared.slots.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Comm for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn all_to_all(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        assert_eq!(send.len(), self.size, "one message per rank");
        {
            let mut slots = self.slots();
            for (to, msg) in send.into_iter().enumerate() {
                slots[self.rank * self.size + to] = msg;
            }
        }
        self.shared.barrier.wait();
        let recv = {
            let mut slots = self.slots();
            (0..self.size)
                .map(|from| std::mem::take(&mut slots[from * self.size + self.rank]))
                .collect()
        };
        self.shared.barrier.wait();
        recv
    }

    fn all_gather(&self, bytes: &[u8]) -> Vec<Vec<u8>> {
        self.slots()[self.rank * self.size] = bytes.to_vec();
        self.shared.barrier.wait();
        let all = {
            let slots = self.slots();
            (0..self.size)
                .map(|r| slots[r * self.size].clone())
                .collect()
        };
        self.shared.barrier.wait();
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collectives_deliver_every_message_to_its_rank() {
        let out = run_ranks(3, |c| {
            let send = (0..3).map(|to| vec![c.rank() as u8, to as u8]).collect();
            let recv = c.all_to_all(send);
            let sum = c.sum_u64(c.rank() as u64 + 1);
            let max = c.max_f64(c.rank() as f64 * 0.5);
            (recv, sum, max)
        });
        for (rank, (recv, sum, max)) in out.into_iter().enumerate() {
            for (from, msg) in recv.iter().enumerate() {
                assert_eq!(msg, &vec![from as u8, rank as u8]);
            }
            assert_eq!(sum, 6);
            assert_eq!(max, 1.0);
        }
    }
}
