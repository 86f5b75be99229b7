//! The communicator over MPI (rsmpi), with the `mpi` feature.
//!
//! Each collective is two MPI calls: the byte counts first
//! (`MPI_Alltoall` / `MPI_Allgather` of one `i32` each), then the bytes
//! (`MPI_Alltoallv` / `MPI_Allgatherv`). MPI counts are `i32`, so one
//! message holds at most 2 GiB: about 14 million 3-D particle records per
//! neighbour and step, far above what a slab's halo sends.

use crate::comm::Comm;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

/// The world communicator of an MPI run. Dropping it finalises MPI.
pub struct MpiComm {
    world: SimpleCommunicator,
    // Finalises MPI when dropped, after the communicator.
    _universe: mpi::environment::Universe,
}

impl MpiComm {
    /// Initialises MPI; `None` when it was initialised already.
    pub fn init() -> Option<Self> {
        let universe = mpi::initialize()?;
        let world = universe.world();
        Some(Self {
            world,
            _universe: universe,
        })
    }
}

fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |at, &c| {
            let d = *at;
            *at += c;
            Some(d)
        })
        .collect()
}

fn count(len: usize) -> Count {
    Count::try_from(len).expect("an MPI message below 2 GiB")
}

impl Comm for MpiComm {
    fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn all_to_all(&self, send: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let size = self.size();
        assert_eq!(send.len(), size, "one message per rank");
        if size == 1 {
            return send;
        }
        let send_counts: Vec<Count> = send.iter().map(|m| count(m.len())).collect();
        let mut recv_counts = vec![0 as Count; size];
        self.world
            .all_to_all_into(&send_counts[..], &mut recv_counts[..]);
        // MPI refuses the dangling pointer of an empty buffer: one byte
        // more than the counts use.
        let mut flat: Vec<u8> = send.concat();
        flat.push(0);
        let send_displs = displacements(&send_counts);
        let recv_displs = displacements(&recv_counts);
        let total: usize = recv_counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total + 1];
        {
            let sp = Partition::new(&flat[..], &send_counts[..], &send_displs[..]);
            let mut rp = PartitionMut::new(&mut buf[..], &recv_counts[..], &recv_displs[..]);
            self.world.all_to_all_varcount_into(&sp, &mut rp);
        }
        recv_counts
            .iter()
            .zip(&recv_displs)
            .map(|(&c, &d)| buf[d as usize..(d + c) as usize].to_vec())
            .collect()
    }

    fn all_gather(&self, bytes: &[u8]) -> Vec<Vec<u8>> {
        let size = self.size();
        if size == 1 {
            return vec![bytes.to_vec()];
        }
        let mut counts = vec![0 as Count; size];
        self.world
            .all_gather_into(&count(bytes.len()), &mut counts[..]);
        let displs = displacements(&counts);
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total + 1];
        let mut send = bytes.to_vec();
        send.push(0);
        {
            let mut rp = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            self.world
                .all_gather_varcount_into(&send[..bytes.len()], &mut rp);
        }
        counts
            .iter()
            .zip(&displs)
            .map(|(&c, &d)| buf[d as usize..(d + c) as usize].to_vec())
            .collect()
    }
}
