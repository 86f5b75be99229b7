//! The boundary particles' prescribed motion: the moving walls' velocities at
//! the current time, and the position and velocity of a boundary particle at
//! the end of a step (fixed walls stay, moving walls follow their motion).
//! Writes only the moving walls' velocities.

use super::Solver;
use crate::motion::LinearMotion;
use crate::particles::{ParticleKind, Particles};
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn set_wall_velocities_current(&mut self, t: f64) {
        let p = &mut self.particles;
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::MovingWall {
                p.velocity[i] = self.motions[p.motion[i] as usize].velocity_at(t);
            }
        }
    }
}

/// Position and velocity at `t1` of boundary particle `i`, whose state is
/// at `t0`: fixed walls stay, moving walls follow their prescribed motion
/// exactly (piecewise-linear displacement).
#[inline(always)]
pub(super) fn boundary_state<const D: usize>(
    p: &Particles<D>,
    motions: &[LinearMotion<D>],
    i: usize,
    t0: f64,
    t1: f64,
) -> (SVector<f64, D>, SVector<f64, D>) {
    if p.kind[i] == ParticleKind::MovingWall {
        let m = &motions[p.motion[i] as usize];
        (
            p.position[i] + (m.displacement_at(t1) - m.displacement_at(t0)),
            m.velocity_at(t1),
        )
    } else {
        (p.position[i], p.velocity[i])
    }
}
