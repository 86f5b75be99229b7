//! Distributed runs of [`sph_core::Solver`]: the domain cut into slabs, one
//! per process (rank), each rank stepping its own particles with the halo
//! of its neighbours' particles it received.
//!
//! # Design
//!
//! * **Slabs along the longest horizontal axis**, cut by particle count.
//!   Slabs rather than recursive bisection: a dam break is long and low,
//!   so slabs of equal count stay thick (many cells) up to hundreds of
//!   ranks in 3-D, each rank has at most two neighbours, and the vertical
//!   overburden columns of the sediment laws stay whole on a rank. The cuts
//!   move ([`DistributedOptions::imbalance`]) when the largest rank holds
//!   more than the stated share above the mean, so a dam break that carries
//!   its mass along the tank stays balanced.
//! * **An overlapping halo, exchanged once a step.** Each rank holds copies
//!   of every particle within the halo width `W` of its slab and steps them
//!   with its own. A halo particle near the halo's outer edge misses some
//!   of its neighbours, so its rates are wrong; the error moves inwards by
//!   one support radius per pass that reads neighbours. `W` is the number
//!   of such passes in a step (two evaluations for Symplectic, one for
//!   Verlet; doubled for laws that read strain rates; one more for a
//!   density filter; the ghost-node reach for mDBC) times the support
//!   radius, plus one support radius for the motion within a step
//!   ([`halo_width`]). The rank's own particles are then computed from
//!   complete neighbourhoods, and after the step the halo is dropped and
//!   received again from the owners. Halo particles do not count for the
//!   time step (the owners' do), which is the smallest over the ranks.
//! * **The same sums in the same order.** The driver sets
//!   [`CellOrder::Id`](sph_core::CellOrder) and a reorder every step, so
//!   every rank orders its particles by (cell, id), a subsequence of the
//!   whole domain's order; every rank's solver uses the whole domain's grid
//!   and band axis. The own particles' sums are then the whole domain's,
//!   term by term and in the same order: a run on N ranks gives the same
//!   bits as on one rank, and as a plain [`Solver`](sph_core::Solver) with
//!   those two settings (tested on 1, 2 and 3 ranks in 2-D and 3-D).
//! * **Migration with the halo, in one exchange.** After a step the rank
//!   that owned a particle decides where it goes: to its new owner as own,
//!   to every other rank within `W` as halo (itself included), so no rank
//!   waits for a second round.
//! * **Removals agreed by every rank.** Under
//!   [`LeavePolicy::Remove`](sph_core::LeavePolicy) a step is integrated
//!   ([`Solver::advance_step`](sph_core::Solver::advance_step)), every
//!   rank's own particles leaving it are gathered with the step's outcome
//!   and added to the run's counters in id order (as one domain adds
//!   them), the limit is checked alike on every rank, and only then does
//!   every rank commit.
//! * **Errors stop every rank.** The time step and the step's outcome are
//!   gathered every step; a failure on one rank stops all with the rank,
//!   step, time and the solver's message, and each rank's last good state
//!   can be written.
//!
//! The communicator is a trait ([`Comm`]): [`ThreadComm`] runs the ranks
//! as threads of one process (the default build's tests, no MPI needed);
//! with the `mpi` feature, `MpiComm` runs them as MPI processes (rsmpi).
//! Plain byte messages (the particle records of [`record`]) keep the trait
//! small; what MPI offers beyond all-to-all and all-gather is not needed.

mod comm;
mod driver;
mod error;
#[cfg(feature = "mpi")]
mod mpi_comm;
pub mod record;
mod slabs;
mod thread_comm;

pub use comm::{Comm, CommStats};
pub use driver::{halo_width, Distributed, DistributedOptions, GlobalState};
pub use error::DistributedError;
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use slabs::Slabs;
pub use thread_comm::{run_ranks, ThreadComm};
