//! The damping zone's pass ([`DampingZone`]): after the integrator (and the
//! shift), each fluid particle's new velocity is scaled by
//! `exp(−σ(s) Δt)` at its new position. Reads the next positions and the
//! kinds; writes the next velocities. Per particle, no neighbours: the same
//! bits on any thread or rank count.

use super::Solver;
use crate::config::DampingZone;
use crate::particles::ParticleKind;
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn damp_next(&mut self, zone: &DampingZone, dt: f64) {
        let kind = &self.particles.kind;
        let next = &mut self.next;
        let axis = zone.axis;
        next.velocity
            .par_iter_mut()
            .zip(next.position.par_iter())
            .enumerate()
            .for_each(|(i, (v, x))| {
                if kind[i] == ParticleKind::Fluid {
                    let sigma = zone.rate_at(x[axis]);
                    if sigma > 0.0 {
                        *v *= (-sigma * dt).exp();
                    }
                }
            });
    }
}
