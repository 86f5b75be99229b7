//! The periodic wrap of positions along x into `[x_min, x_max)`. Writes
//! positions only: one given, or the half state's.

use super::Solver;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn wrap(&self, x: &mut SVector<f64, D>) {
        wrap_x(x, self.domain_min[0], self.domain_max[0]);
    }

    pub(super) fn wrap_periodic_half(&mut self) {
        if self.periodic_x {
            let mut pos = std::mem::take(&mut self.half.position);
            pos.iter_mut().for_each(|x| self.wrap(x));
            self.half.position = pos;
        }
    }
}

/// Wraps `x` into `[lo, hi)` along the periodic x axis.
#[inline(always)]
pub(super) fn wrap_x<const D: usize>(x: &mut SVector<f64, D>, lo: f64, hi: f64) {
    let len = hi - lo;
    if x[0] < lo {
        x[0] += len;
    } else if x[0] >= hi {
        x[0] -= len;
    }
}
