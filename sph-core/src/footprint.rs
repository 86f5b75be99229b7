//! Bytes of per-particle storage of a solver, for the memory estimate that
//! both the scene builder (before any particle is made) and the solver
//! report. A room of its own so that `scene` and `solver` need not import
//! each other.

use crate::forces::Packed;
use crate::particles::Particles;
use crate::rates::Rates;
use crate::strain_rate::GradientSums;
use crate::sweep::SinglePrecision;
use crate::sweep::Sums;
use nalgebra::SVector;

/// Bytes of per-particle storage of a `D`-dimensional solver (see
/// [`Solver::bytes_per_particle`](crate::Solver::bytes_per_particle)), with the modified dynamic boundary's
/// arrays when `mdbc` and the velocity-gradient sums when `strain_rate`.
pub(crate) fn solver_bytes_per_particle<const D: usize>(
    mdbc: bool,
    strain_rate: bool,
    single: bool,
) -> usize {
    let v = std::mem::size_of::<SVector<f64, D>>();
    Particles::<D>::bytes_per_particle()
        + 3 * 8 // pressure, overburden, viscosity
        + v // viscous-term velocity scratch (D arrays in cell order)
        + Packed::<D>::ARRAYS * 8 // packed neighbour arrays
        + Sums::<D>::ARRAYS * 8 // pair sums
        + 2 * std::mem::size_of::<Rates<D>>()
        + 2 * (2 * v + 8) // half and next states
        + 3 * 4 // grid: cell of, sorted, cursor share
        + if mdbc { v + 8 } else { 0 } // mDBC ghosts, densities
        + if strain_rate { GradientSums::<D>::ARRAYS * 8 } else { 0 }
        + if single { SinglePrecision::<D>::ARRAYS * 4 } else { 0 }
}
