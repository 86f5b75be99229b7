//! The periodic wrap of positions into `[min, max)` along each periodic
//! axis. Writes positions only: one given, or the half state's.

use super::Solver;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Whether any axis is periodic.
    pub(super) fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// The periodic box of the wrap, `None` without a periodic axis.
    pub(super) fn period_box(&self) -> Option<PeriodBox<D>> {
        self.any_periodic().then_some(PeriodBox {
            periodic: self.periodic,
            lo: self.domain_min,
            hi: self.domain_max,
        })
    }

    pub(super) fn wrap_periodic_half(&mut self) {
        if let Some(b) = self.period_box() {
            self.half.position.iter_mut().for_each(|x| b.wrap(x));
        }
    }
}

/// The periodic axes of the domain `[lo, hi]` (m).
#[derive(Debug, Clone, Copy)]
pub(super) struct PeriodBox<const D: usize> {
    pub periodic: [bool; D],
    pub lo: SVector<f64, D>,
    pub hi: SVector<f64, D>,
}

impl<const D: usize> PeriodBox<D> {
    /// Wraps `x` into `[lo, hi)` along every periodic axis (one period at
    /// most: a particle moves less than a support radius in a step).
    #[inline(always)]
    pub fn wrap(&self, x: &mut SVector<f64, D>) {
        for d in 0..D {
            if self.periodic[d] {
                wrap_axis(x, d, self.lo[d], self.hi[d]);
            }
        }
    }
}

/// Wraps `x[d]` into `[lo, hi)`.
#[inline(always)]
fn wrap_axis<const D: usize>(x: &mut SVector<f64, D>, d: usize, lo: f64, hi: f64) {
    let len = hi - lo;
    if x[d] < lo {
        x[d] += len;
    } else if x[d] >= hi {
        x[d] -= len;
    }
}
