//! Fickian particle shifting, a separate neighbour pass at the end of a
//! step (after the integrator and its state check, before the commit):
//! every fluid particle of the next state moves down the gradient of its
//! particle concentration, and its density and velocity follow to first
//! order. Reads the next state, the masses, phases and kinds; writes the
//! grid (built on the next positions), the next positions, velocities and
//! densities, and under Verlet the previous velocities and densities
//! (after the commit, [`Solver::shift_previous`]).
//!
//! # The shift (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys.
//! 231:1499–1523, with the coefficient of Skillen, Lind, Stansby & Rogers
//! 2013, Comput. Methods Appl. Mech. Engrg. 265:163–173)
//!
//! With `V_j = m_j/ρ_j`, `∇W_ij = F(r) r_ij` (`r_ij = x_i − x_j`, m), over
//! the fluid neighbours of the particle's own phase and the boundary
//! particles (so that walls repel, and another phase counts as empty space):
//!
//! * `∇C_i = Σ_j V_j [1 + R (W_ij/W(Δx))^n] ∇W_ij` (1/m), with Monaghan's
//!   tensile term `R = 0.2`, `n = 4` (as Lind et al. and the δ+-SPH of Sun,
//!   Colagrossi, Marrone & Zhang 2017, Comput. Methods Appl. Mech. Engrg.
//!   315:25–49): pairs closer than Δx push apart harder, against clumping;
//! * `δr_i = −D_i ∇C_i`, `D_i = A h |u_i| Δt` (m², A = 2 by default), or
//!   with [`ShiftingSpeed::Largest`](crate::ShiftingSpeed::Largest)
//!   `D = A h max_j |u_j| Δt` (the δ+-SPH coefficient at A = 4);
//! * `|δr_i| ≤ max_shift · Δx` (0.1 Δx by default): a particle cannot be
//!   carried through a wall (three layers, and itself a neighbour in `∇C`)
//!   in one step.
//!
//! The Skillen coefficient is chosen over the δ+-SPH one,
//! `CFL · Ma · (2h)²` with `Ma = U_max/c0`: it needs no reference speed per
//! scene, scales with the time step actually taken (a step held short by
//! the viscous limit of a stiff viscoplastic phase shifts as little as it
//! advects) and with the local speed, so fluid at rest is left at rest.
//!
//! # Free surfaces and interfaces (after Sun et al. 2017, with the
//! detection of Marrone et al. 2010, J. Comput. Phys. 229:3652–3663)
//!
//! `λ_i` is the smallest eigenvalue of the first-moment matrix
//! `M_i = Σ_j V_j (x_j − x_i) ⊗ ∇W_ij` over the same neighbours (`M = I`
//! in a full support, `λ ≈ 0.5` at a flat surface). The normal is the
//! renormalised gradient of the kernel sum, `n_i = ν/|ν|`,
//! `ν = −M_i⁻¹ Σ_j V_j ∇W_ij` (unrenormalised where `M_i` is singular).
//! Then
//!
//! * `λ_i < 0.4` (spray, a corner of fluid): no shift;
//! * `λ_i < λ_s` (`surface_threshold`, 0.55), or any same-phase fluid
//!   neighbour within the support (2h) has `λ_j < λ_s`: only the tangential
//!   part, `δr ← (I − n⊗n) δr` (none where `ν = 0`);
//! * otherwise the whole shift.
//!
//! Since another phase is empty space to these sums, an interface between
//! two phases is a free surface to each: its particles shift only along it,
//! and the phases keep apart.
//!
//! # The shifted quantities
//!
//! `ψ_i ← ψ_i + δr_i · ∇ψ_i` for the density and each velocity component,
//! `∇ψ_i = Σ_j V_j (ψ_j − ψ_i) ∇W_ij` over the fluid neighbours of the
//! same phase, all taken at the positions before the shift. Masses are not
//! touched. Under Verlet the previous density and velocity (the other
//! leap-frog solution) get the same increments after the commit.
//!
//! # Determinism and cost
//!
//! Two passes, each particle summing its own neighbours in the grid's fixed
//! order (no atomics, no pair-once scatter): the same bits on 1 and N
//! threads. Off (`SolverConfig::shifting = None`) the step never calls it.
//! It adds no state: a checkpoint holds everything a shifted run reads.

use super::Solver;
use crate::config::Shifting;
use crate::error::SolverError;
use crate::first_moment::{smallest_eigenvalue, solve, FirstMoment};
use nalgebra::{SMatrix, SVector};
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

/// Monaghan's tensile coefficient `R` in the concentration gradient.
const TENSILE_R: f64 = 0.2;
/// Below this λ a particle is isolated (spray): it is not shifted.
const ISOLATED_LAMBDA: f64 = 0.4;

/// What the first pass finds at one particle.
#[derive(Debug, Clone, Copy)]
pub(super) struct Local<const D: usize> {
    /// Smallest eigenvalue of the first-moment matrix (1 for a boundary
    /// particle, which is never shifted).
    lambda: f64,
    /// Concentration gradient with the tensile term (1/m).
    grad_c: SVector<f64, D>,
    /// Renormalised kernel-sum gradient, outwards (1/m).
    normal: SVector<f64, D>,
    /// Density gradient (kg/m⁴).
    grad_rho: SVector<f64, D>,
    /// Velocity gradient `∂v_k/∂x_l` (1/s).
    grad_v: SMatrix<f64, D, D>,
}

/// One particle's increments: position (m), velocity (m/s), density (kg/m³).
#[derive(Debug, Clone, Copy)]
pub(super) struct Increment<const D: usize> {
    dx: SVector<f64, D>,
    dv: SVector<f64, D>,
    drho: f64,
}

/// The scratch of the shifting pass (empty while it is off).
#[derive(Debug, Clone, Default)]
pub(super) struct ShiftScratch<const D: usize> {
    local: Vec<Local<D>>,
    increments: Vec<Increment<D>>,
}

impl<const D: usize> ShiftScratch<D> {
    /// Bytes per particle of the scratch.
    pub(super) const BYTES_PER_PARTICLE: usize =
        std::mem::size_of::<Local<D>>() + std::mem::size_of::<Increment<D>>();
}

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Shifts the fluid particles of the next state (see the module doc);
    /// the next state has been checked and wrapped.
    pub(super) fn shift_next(&mut self, shifting: Shifting, dt: f64) -> Result<(), SolverError> {
        self.grid
            .build(&self.next.position)
            .map_err(|e| self.left_domain(e.particle, &self.next.position))?;
        let p = &self.particles;
        let next = &self.next;
        let kernel = &self.kernel;
        let grid = &self.grid;
        let h = kernel.smoothing_length();
        let dx = self.spacing;
        let w_dx = kernel.w(dx);
        let (pos, vel, rho) = (&next.position, &next.velocity, &next.density);
        let scratch = &mut self.shifting;
        // Pass 1: λ, ∇C, the normal and the gradients of ρ and v.
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                let mut out = Local {
                    lambda: 1.0,
                    grad_c: SVector::zeros(),
                    normal: SVector::zeros(),
                    grad_rho: SVector::zeros(),
                    grad_v: SMatrix::zeros(),
                };
                if !p.kind[i].is_fluid() {
                    return out;
                }
                let phase = p.phase[i];
                let mut moment = FirstMoment::<D>::zeros();
                let mut grad_sum = SVector::<f64, D>::zeros();
                grid.for_each_neighbour(pos, i, |j, r, r2| {
                    let fluid = p.kind[j].is_fluid();
                    if fluid && p.phase[j] != phase {
                        return;
                    }
                    let dist = r2.sqrt();
                    let v_j = p.mass[j] / rho[j];
                    let grad = r * (kernel.f(dist) * v_j);
                    let ratio = kernel.w(dist) / w_dx;
                    out.grad_c += grad * (1.0 + TENSILE_R * (ratio * ratio) * (ratio * ratio));
                    grad_sum += grad;
                    moment.add(&grad, &r);
                    if fluid {
                        out.grad_rho += grad * (rho[j] - rho[i]);
                        out.grad_v += (vel[j] - vel[i]) * grad.transpose();
                    }
                });
                let moment = moment.matrix();
                out.lambda = smallest_eigenvalue(&moment);
                out.normal = -solve(&moment, &grad_sum).unwrap_or(grad_sum);
                out
            })
            .collect_into_vec(&mut scratch.local);
        let local = &scratch.local;
        // The largest fluid speed (a max: the same on any thread count).
        let largest = (shifting.speed == crate::config::ShiftingSpeed::Largest).then(|| {
            (0..p.len())
                .into_par_iter()
                .filter(|&i| p.kind[i].is_fluid())
                .map(|i| vel[i].norm())
                .reduce(|| 0.0, f64::max)
        });
        let threshold = shifting.surface_threshold;
        let cap = shifting.max_shift * dx;
        // Pass 2: the surface band, the shift and the increments.
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                let none = Increment {
                    dx: SVector::zeros(),
                    dv: SVector::zeros(),
                    drho: 0.0,
                };
                let l = &local[i];
                if !p.kind[i].is_fluid() || l.lambda < ISOLATED_LAMBDA {
                    return none;
                }
                let speed = largest.unwrap_or_else(|| vel[i].norm());
                if speed == 0.0 {
                    return none;
                }
                let mut dr = l.grad_c * (-shifting.coefficient * h * speed * dt);
                let phase = p.phase[i];
                let mut near = l.lambda < threshold;
                if !near {
                    grid.for_each_neighbour(pos, i, |j, _, _| {
                        near |= p.kind[j].is_fluid()
                            && p.phase[j] == phase
                            && local[j].lambda < threshold;
                    });
                }
                if near {
                    let norm = l.normal.norm();
                    if !(norm > 0.0 && norm.is_finite()) {
                        return none;
                    }
                    let n = l.normal / norm;
                    dr -= n * n.dot(&dr);
                }
                let len = dr.norm();
                if len > cap {
                    dr *= cap / len;
                }
                if !len.is_finite() {
                    return none;
                }
                Increment {
                    dx: dr,
                    dv: l.grad_v * dr,
                    drho: l.grad_rho.dot(&dr),
                }
            })
            .collect_into_vec(&mut scratch.increments);
        let inc = &self.shifting.increments;
        let next = &mut self.next;
        next.position
            .par_iter_mut()
            .zip(next.velocity.par_iter_mut())
            .zip(next.density.par_iter_mut())
            .zip(inc.par_iter())
            .for_each(|(((x, v), rho), d)| {
                *x += d.dx;
                *v += d.dv;
                *rho += d.drho;
            });
        Ok(())
    }

    /// Under Verlet, after the commit: the previous velocities and
    /// densities (the other leap-frog solution) get the increments of the
    /// shift just made.
    pub(super) fn shift_previous(&mut self) {
        let inc = &self.shifting.increments;
        let p = &mut self.particles;
        p.velocity_prev
            .par_iter_mut()
            .zip(p.density_prev.par_iter_mut())
            .zip(inc.par_iter())
            .for_each(|((v, rho), d)| {
                *v += d.dv;
                *rho += d.drho;
            });
    }
}
