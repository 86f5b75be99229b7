//! The Symplectic predictor–corrector: the half step from the current rates,
//! its evaluation, then the next state from the half-step rates (and the
//! implicit viscous step where configured). Reads the particles and the rates;
//! writes the half state, the half-step rates (by its evaluation) and the next
//! state, and swaps the half-step rates in as the current ones.

use super::wall_motion::boundary_state;
use super::Solver;
use crate::config::ViscousStep;
use crate::error::SolverError;
use crate::particles::ParticleKind;
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Symplectic predictor–corrector; writes the new state into `next`.
    pub(super) fn symplectic(&mut self, dt: f64) -> Result<(), SolverError> {
        let t = self.time;
        let hdt = 0.5 * dt;
        let steps = self.motion_steps(t, t + hdt);
        let motions = &steps;
        let p = &self.particles;
        let rates = &self.rates;
        let half = &mut self.half;
        half.position
            .par_iter_mut()
            .zip(half.velocity.par_iter_mut())
            .zip(half.density.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((x, v), rho))| {
                let r = &rates[i];
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        *x = p.position[i] + p.velocity[i] * hdt;
                        *v = p.velocity[i] + r.acceleration * hdt;
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i);
                    }
                }
                *rho = p.density[i] + r.density_rate * hdt;
            });
        self.wrap_periodic_half();
        self.flag_half_leaving();
        self.turn_ghosts(t + hdt);
        self.evaluate_state(true, true)?;
        self.check_rates(true)?;
        let p = &self.particles;
        let rates = &self.rates_half;
        let half = &self.half;
        let steps = self.motion_steps(t, t + dt);
        let motions = &steps;
        let xsph = self.config.xsph.is_some();
        let rho0 = &self.phases.rest_density;
        let next = &mut self.next;
        next.position
            .par_iter_mut()
            .zip(next.velocity.par_iter_mut())
            .zip(next.density.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((x, v), rho))| {
                let r = &rates[i];
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        *v = p.velocity[i] + r.acceleration * dt;
                        let mut vel = (*v + p.velocity[i]) * 0.5;
                        if xsph {
                            vel += r.xsph;
                        }
                        *x = p.position[i] + vel * dt;
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i);
                    }
                }
                let eps = -r.density_rate / half.density[i] * dt;
                *rho = p.density[i] * (2.0 - eps) / (2.0 + eps);
                if !p.kind[i].is_fluid() {
                    // Boundary particles never go below rest density: no
                    // suction that would glue fluid to a receding wall or gate
                    // (as DualSPHysics does for DBC).
                    *rho = rho.max(rho0[p.phase[i] as usize]);
                }
            });
        if let ViscousStep::Implicit {
            tolerance,
            max_iterations,
        } = self.config.viscous_step
        {
            if self.any_viscosity {
                self.implicit_viscous_step(dt, tolerance, max_iterations)?;
            }
        }
        std::mem::swap(&mut self.rates, &mut self.rates_half);
        Ok(())
    }
}
