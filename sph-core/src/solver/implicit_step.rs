//! The implicit viscous step of the Symplectic scheme (`implicit_viscosity.rs`)
//! on the velocities of the next state, over the pairs of the half-step
//! evaluation. Reads the grid and the packed arrays; writes the next state's
//! velocities and positions, the implicit system with its counters and the
//! viscosity share of the profile.

use super::Solver;
use crate::error::SolverError;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::time::Instant;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// The implicit viscous step (`implicit_viscosity.rs`) on the velocities
    /// of `next`, over the pairs of the half-step evaluation; the position
    /// update `x = x_n + Δt (v_n + v)/2` follows the corrected velocity.
    pub(super) fn implicit_viscous_step(
        &mut self,
        dt: f64,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<(), SolverError> {
        let clock = Instant::now();
        let n = self.particles.len();
        let sorted = self.grid.sorted();
        let next_v = &self.next.velocity;
        let solved = self.implicit.solve(
            &self.kernel,
            &self.grid,
            &self.packed.lanes(n),
            dt,
            |k| {
                let v = &next_v[sorted[k] as usize];
                std::array::from_fn(|d| v[d])
            },
            tolerance,
            max_iterations,
            self.config.viscous_form,
        );
        solved.map_err(|e| SolverError::ViscousSolve {
            step: self.step,
            time: self.time,
            iterations: e.iterations,
            residual: e.residual,
        })?;
        let next = &mut self.next;
        let hdt = 0.5 * dt;
        for (k, v) in self.implicit.solution() {
            let i = sorted[k] as usize;
            for d in 0..D {
                let dv = v[d] - next.velocity[i][d];
                next.velocity[i][d] = v[d];
                next.position[i][d] += hdt * dv;
            }
        }
        self.profile.viscosity += clock.elapsed().as_secs_f64();
        Ok(())
    }
}
