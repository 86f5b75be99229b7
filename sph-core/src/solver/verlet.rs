//! Leap-frog Verlet with a periodic Euler step: the next state from the
//! current rates, wrapped along the periodic axes and checked in the same pass.
//! Reads the particles and the rates; writes only the next state.

use super::validate::StateCheck;
use super::wall_motion::boundary_state;
use super::Solver;
use crate::particles::ParticleKind;
use crate::parts::{part_len, run_parts};
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Leap-frog Verlet with a periodic Euler step; writes into `next`,
    /// wraps periodic positions and returns the first particle whose new
    /// state is invalid (checked in the same pass).
    pub(super) fn verlet(&mut self, dt: f64, euler_interval: usize) -> Option<usize> {
        let t = self.time;
        let euler = self.step % euler_interval as u64 == 0;
        let p = &self.particles;
        let rates = &self.rates;
        let steps = self.motion_steps(t, t + dt);
        let motions = &steps;
        let xsph = self.config.xsph.is_some();
        let rho0 = &self.phases.rest_density;
        let check = StateCheck {
            density_limits: self.config.density_limits,
            rest_density: &self.phases.rest_density,
            lo: self.domain_min,
            hi: self.domain_max,
            fluid_may_leave: self.removes_leaving(),
        };
        let period = self.period_box();
        let next = &mut self.next;
        let len = part_len(p.len());
        let parts = next
            .position
            .chunks_mut(len)
            .zip(next.velocity.chunks_mut(len))
            .zip(next.density.chunks_mut(len))
            .enumerate();
        run_parts(parts, |(c, ((xs, vs), rhos))| {
            let mut bad = None;
            for (j, ((x, v), rho)) in xs.iter_mut().zip(vs).zip(rhos).enumerate() {
                let i = c * len + j;
                let r = &rates[i];
                let (v_base, rho_base, f) = if euler {
                    (p.velocity[i], p.density[i], 1.0)
                } else {
                    (p.velocity_prev[i], p.density_prev[i], 2.0)
                };
                match p.kind[i] {
                    ParticleKind::Fluid => {
                        let mut vel = p.velocity[i];
                        if xsph {
                            vel += r.xsph;
                        }
                        *x = p.position[i] + vel * dt + r.acceleration * (0.5 * dt * dt);
                        *v = v_base + r.acceleration * (f * dt);
                    }
                    ParticleKind::Wall | ParticleKind::MovingWall => {
                        (*x, *v) = boundary_state(p, motions, i);
                    }
                }
                *rho = rho_base + r.density_rate * (f * dt);
                if !p.kind[i].is_fluid() {
                    *rho = rho.max(rho0[p.phase[i] as usize]);
                }
                if let Some(b) = &period {
                    b.wrap(x);
                }
                if bad.is_none() && !check.ok(x, v, *rho, p.phase[i], p.kind[i].is_fluid()) {
                    bad = Some(i);
                }
            }
            bad
        })
        .into_iter()
        .flatten()
        .flatten()
        .min()
    }
}
