//! The boundary particles' prescribed motion: the moving walls' velocities
//! (and, for rotating walls under mDBC, their ghost offsets) at the current
//! time, and the position and velocity of a boundary particle at the end of
//! a step (fixed walls stay, moving walls follow their motion's rigid map,
//! `motion/mod.rs`). Writes only the moving walls' velocities and ghosts.

use super::Solver;
use crate::motion::{Pose, RigidStep};
use crate::particles::{ParticleKind, Particles};
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn set_wall_velocities_current(&mut self, t: f64) {
        if self.motions.is_empty() {
            return;
        }
        let poses: Vec<_> = self.motions.iter().map(|m| m.pose(t)).collect();
        let p = &mut self.particles;
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::MovingWall {
                p.velocity[i] = poses[p.motion[i] as usize].velocity_at(&p.position[i]);
            }
        }
        self.turn_ghosts_to(&poses);
    }

    /// Under mDBC with a rotating motion, the ghost offsets of its particles
    /// turned to their pose at `t`: `g(t) = R(t) g(0)`.
    pub(super) fn turn_ghosts(&mut self, t: f64) {
        if !self.mdbc.ghost_rest.is_empty() {
            let poses: Vec<_> = self.motions.iter().map(|m| m.pose(t)).collect();
            self.turn_ghosts_to(&poses);
        }
    }

    /// The ghost offsets turned to `poses` (one per motion). Every particle
    /// in storage is turned, halos included, so that under the distributed
    /// driver a wall held by another domain turns as in one domain.
    fn turn_ghosts_to(&mut self, poses: &[Pose<D>]) {
        if self.mdbc.ghost_rest.is_empty() {
            return;
        }
        let p = &self.particles;
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::MovingWall {
                let pose = &poses[p.motion[i] as usize];
                if pose.rotation.is_some() {
                    let id = p.id[i] as usize;
                    self.mdbc.ghost[id] = pose.turn(&self.mdbc.ghost_rest[id]);
                }
            }
        }
    }

    /// The rigid map of every motion from `t0` to `t1`.
    pub(super) fn motion_steps(&self, t0: f64, t1: f64) -> Vec<RigidStep<D>> {
        self.motions
            .iter()
            .map(|m| RigidStep::of(m.as_ref(), t0, t1))
            .collect()
    }
}

/// Position and velocity at the step's end of boundary particle `i`: fixed
/// walls stay, moving walls follow the rigid map of their motion over the
/// step (`steps`, from [`Solver::motion_steps`]).
#[inline(always)]
pub(super) fn boundary_state<const D: usize>(
    p: &Particles<D>,
    steps: &[RigidStep<D>],
    i: usize,
) -> (SVector<f64, D>, SVector<f64, D>) {
    if p.kind[i] == ParticleKind::MovingWall {
        steps[p.motion[i] as usize].advance(&p.position[i])
    } else {
        (p.position[i], p.velocity[i])
    }
}
