//! The implicit viscous step: backward Euler in the laminar term of Morris
//! et al. (1997), for stiff viscosities (a viscoplastic law's unyielded
//! branch, μ_max up to 10⁵–10⁶ Pa·s) whose explicit limit
//! `Δt ≤ 0.125 h² ρ/μ` would need millions of steps.
//!
//! With the viscosities `μ_a` of the last evaluation held fixed (lagged),
//! the laminar term is linear in the velocities:
//!
//! `m_a dv_a/dt = −Σ_b k_ab (v_a − v_b)`,
//! `k_ab = −m_a m_b 2μ̃_ab F(r) r²/((r² + η²) ρ_a ρ_b) ≥ 0`,
//!
//! (`∇_a W_ab = F(r) r_ab`, `F ≤ 0`, `μ̃_ab` the harmonic mean, a wall taking
//! its fluid partner's viscosity and its no-slip velocity `v_w` as in the
//! explicit sweep). After the integrator has advanced the velocities
//! without it to `v*`, the step solves for every fluid particle
//!
//! `m_a v_a + Δt Σ_b k_ab (v_a − v_b) = m_a v*_a`
//!
//! (wall velocities known, moved to the right-hand side): `A = M + Δt L`
//! with `L` a weighted graph Laplacian, symmetric positive definite, one
//! system per velocity component with the same matrix. It is solved by
//! conjugate gradients with a Jacobi preconditioner from `v*`, to a
//! relative residual `‖b − A v‖ ≤ tol ‖b‖`. The step is unconditionally
//! stable in the viscous term and first order in time (Lie splitting); it
//! conserves momentum (`L` has zero row sums over fluid pairs) and only
//! dissipates kinetic energy.
//!
//! Under [`ViscousForm::FullStress`] each pair's coefficient acts along
//! the pair only, `k_ab (v_a − v_b) → (d + 2) k_ab e (e·(v_a − v_b))`
//! (`e = r_ab/r`, `d` the dimension), times the pair's direction weight
//! `g_ab ≥ 0` that makes the kernel's fourth moment isotropic
//! (`moment_correction.rs`, computed per step before the assembly): the
//! velocity components couple, the
//! matrix has `d × d` blocks `(d + 2) Δt k_ab e eᵀ` and stays symmetric
//! positive definite (its quadratic form is `Σ_m m v² + Δt Σ_pairs (d + 2)
//! k_ab (e·(v_a − v_b))²`). It is solved as one system, with the
//! components' dot products summed together and the inverse diagonal
//! blocks as preconditioner.
//!
//! The pairs are found once per step from the grid and packed arrays of the
//! last evaluation (the half step under Symplectic) and stored as rows of a
//! sparse matrix in cell order; every product and every dot product is
//! summed in a fixed order (rows in order, dot products over fixed blocks
//! then in block order), so the result is the same on any number of
//! threads. Hand-written: no sparse-solver crate of the ecosystem gives
//! thread-count-independent sums, and the matrix is rebuilt every step
//! from the SPH pairs, so the assembly is the work and the solver is a
//! few lines.

use crate::config::ViscousForm;
use crate::forces::{for_each_neighbour, PackedRun};
use crate::grid::NeighbourGrid;
use crate::moment_correction::{quartic_exponents, solve_weights, weight};
use rayon::prelude::*;
use sph_kernels::Kernel;

/// Counters of the implicit viscous solves of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ImplicitViscosityStats {
    /// Solves (steps).
    pub solves: u64,
    /// Conjugate-gradient iterations summed over the solves.
    pub iterations: u64,
    /// Most iterations of one solve.
    pub max_iterations: usize,
    /// Largest final relative residual of a solve.
    pub max_residual: f64,
}

impl ImplicitViscosityStats {
    /// Mean iterations per solve (0 before the first).
    pub fn mean_iterations(&self) -> f64 {
        if self.solves == 0 {
            0.0
        } else {
            self.iterations as f64 / self.solves as f64
        }
    }
}

/// Rows per block of the parallel loops and of the dot products (a fixed
/// size: the blocks, and so the sums, do not depend on the thread count).
const BLOCK: usize = 512;

/// One block of matrix rows as built in parallel.
#[derive(Default)]
struct RowBlock<const D: usize> {
    /// Number of off-diagonal entries of each row.
    counts: Vec<u32>,
    /// Column (unknown index) of each off-diagonal entry.
    cols: Vec<u32>,
    /// `Δt k_ab` of each off-diagonal entry (times `d + 2` under the
    /// full-stress form).
    coef: Vec<f64>,
    /// The pair's direction `e` of each entry (full-stress form only).
    dir: Vec<[f64; D]>,
    /// Diagonal `m_a + Δt Σ_b k_ab` (Morris form).
    diag: Vec<f64>,
    /// Diagonal block `m_a I + Δt Σ_b (d + 2) k_ab e eᵀ` (full-stress form).
    block: Vec<[[f64; D]; D]>,
    /// Right-hand side `m_a v*_a + Δt Σ_walls k_ab v_w`.
    rhs: Vec<[f64; D]>,
}

/// The sparse system of one step and the solver's scratch.
#[derive(Debug, Default)]
pub(crate) struct ImplicitViscosity<const D: usize> {
    start: Vec<usize>,
    cols: Vec<u32>,
    coef: Vec<f64>,
    dir: Vec<[f64; D]>,
    diag: Vec<f64>,
    /// Diagonal blocks and their inverses (full-stress form).
    block: Vec<[[f64; D]; D]>,
    inv_block: Vec<[[f64; D]; D]>,
    /// The preconditioned residual (full-stress form).
    z: Vec<[f64; D]>,
    /// Whether the last system was assembled in the full-stress form.
    coupled: bool,
    /// The full-stress form's direction-weight coefficients, per unknown.
    moment: Vec<f64>,
    b: Vec<[f64; D]>,
    x: Vec<[f64; D]>,
    r: Vec<[f64; D]>,
    p: Vec<[f64; D]>,
    q: Vec<[f64; D]>,
    /// Sorted index of each unknown (the fluid particles in cell order).
    unknown_at: Vec<u32>,
    /// Counters over the run.
    pub stats: ImplicitViscosityStats,
}

/// A solve that did not reach its tolerance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NotConverged {
    pub iterations: usize,
    pub residual: f64,
}

impl<const D: usize> ImplicitViscosity<D> {
    /// Builds the system for the step `dt` from the grid and packed arrays
    /// of the last evaluation, with `v_star(k)` the velocity the integrator
    /// gave the fluid particle at sorted index `k`, and solves it (the new
    /// velocities in [`solution`](Self::solution)).
    #[allow(clippy::too_many_arguments)]
    pub fn solve<K: Kernel<D>, V: Fn(usize) -> [f64; D] + Sync>(
        &mut self,
        kernel: &K,
        grid: &NeighbourGrid<D>,
        pk: &PackedRun<'_, D>,
        dt: f64,
        v_star: V,
        tolerance: f64,
        max_iterations: usize,
        form: ViscousForm,
    ) -> Result<(), NotConverged> {
        let coupled = form == ViscousForm::FullStress;
        // The full-stress form's weight of a pair along its direction.
        let along = (D + 2) as f64;
        let n = grid.sorted().len();
        let nf = pk.fluid_before[n] as usize;
        self.unknown_at.clear();
        self.unknown_at
            .extend((0..n).filter(|&k| pk.tag[k] >= 0.0).map(|k| k as u32));
        let h = kernel.smoothing_length();
        let eta2 = 0.01 * h * h;
        let unknown_at = &self.unknown_at;
        // The full-stress form's direction weights (`moment_correction.rs`),
        // per fluid particle by its unknown index.
        let exps = quartic_exponents::<D>();
        let nq = exps.len();
        if coupled {
            self.moment.resize(nf * nq, 0.0);
            let exps = &exps;
            self.moment
                .par_chunks_mut(BLOCK * nq)
                .enumerate()
                .for_each(|(blk, out)| {
                    let mut nb: Vec<(f64, [f64; D])> = Vec::new();
                    for (j, c) in out.chunks_mut(nq).enumerate() {
                        let ka = unknown_at[blk * BLOCK + j] as usize;
                        nb.clear();
                        for_each_neighbour(grid, pk, ka, false, |kb, rv, r2| {
                            let r = r2.sqrt();
                            let w = -pk.volume[kb] * kernel.f(r) * r2;
                            nb.push((w, std::array::from_fn(|d| rv[d] / r)));
                        });
                        solve_weights(exps, &nb, c);
                    }
                });
        }
        let moment = &self.moment;
        let exps = &exps;
        let blocks: Vec<RowBlock<D>> = (0..nf.div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let mut out = RowBlock::<D>::default();
                for &ka in &unknown_at[blk * BLOCK..((blk + 1) * BLOCK).min(nf)] {
                    let ka = ka as usize;
                    let (ma, ra, mua) = (pk.mass[ka], pk.density[ka], pk.viscosity[ka]);
                    let vs = v_star(ka);
                    let mut diag = ma;
                    let mut block: [[f64; D]; D] = std::array::from_fn(|i| {
                        std::array::from_fn(|j| if i == j { ma } else { 0.0 })
                    });
                    let mut rhs: [f64; D] = std::array::from_fn(|d| ma * vs[d]);
                    let mut count = 0u32;
                    for_each_neighbour(grid, pk, ka, false, |kb, rv, r2| {
                        let fluid_b = pk.tag[kb] >= 0.0;
                        let mub = if fluid_b { pk.viscosity[kb] } else { mua };
                        // The sweep's pairwise viscosity (harmonic mean,
                        // equal values kept).
                        let mu = if mub == mua {
                            mua
                        } else {
                            2.0 * mua * mub / (mua + mub)
                        };
                        if mu == 0.0 {
                            return;
                        }
                        let f = kernel.f(r2.sqrt());
                        // Products in an order symmetric in a and b, so
                        // that k_ab = k_ba to the bit.
                        let k = -(ma * pk.mass[kb]) * (2.0 * mu) * (f * r2)
                            / ((r2 + eta2) * (ra * pk.density[kb]));
                        let c = dt * k;
                        if coupled {
                            let r = r2.sqrt();
                            let e: [f64; D] = std::array::from_fn(|d| rv[d] / r);
                            // The pair's direction weight, the mean of its
                            // two ends' (its fluid end's for a wall).
                            let ia = pk.fluid_before[ka] as usize * nq;
                            let ga = weight(exps, &moment[ia..ia + nq], &e);
                            let g = if fluid_b {
                                let ib = pk.fluid_before[kb] as usize * nq;
                                0.5 * (ga + weight(exps, &moment[ib..ib + nq], &e))
                            } else {
                                ga
                            };
                            let c = along * c * g.max(0.0);
                            for (i, row) in block.iter_mut().enumerate() {
                                for (j, bij) in row.iter_mut().enumerate() {
                                    *bij += c * e[i] * e[j];
                                }
                            }
                            if fluid_b {
                                out.cols.push(pk.fluid_before[kb]);
                                out.coef.push(c);
                                out.dir.push(e);
                                count += 1;
                            } else {
                                let ev: f64 = (0..D).map(|d| e[d] * pk.visc_vel[d][kb]).sum();
                                for (d, rd) in rhs.iter_mut().enumerate() {
                                    *rd += c * ev * e[d];
                                }
                            }
                            return;
                        }
                        diag += c;
                        if fluid_b {
                            out.cols.push(pk.fluid_before[kb]);
                            out.coef.push(c);
                            count += 1;
                        } else {
                            for (d, rd) in rhs.iter_mut().enumerate() {
                                *rd += c * pk.visc_vel[d][kb];
                            }
                        }
                    });
                    out.counts.push(count);
                    out.diag.push(diag);
                    if coupled {
                        out.block.push(block);
                    }
                    out.rhs.push(rhs);
                }
                out
            })
            .collect();
        // Concatenated in block order.
        self.start.clear();
        self.cols.clear();
        self.coef.clear();
        self.dir.clear();
        self.diag.clear();
        self.block.clear();
        self.b.clear();
        self.start.push(0);
        for blk in blocks {
            for c in blk.counts {
                let last = *self.start.last().expect("start holds 0");
                self.start.push(last + c as usize);
            }
            self.cols.extend(blk.cols);
            self.coef.extend(blk.coef);
            self.dir.extend(blk.dir);
            self.diag.extend(blk.diag);
            self.block.extend(blk.block);
            self.b.extend(blk.rhs);
        }
        self.coupled = coupled;
        self.inv_block.clear();
        self.inv_block.extend(self.block.iter().map(invert));
        self.x.clear();
        self.x
            .extend(unknown_at.iter().map(|&k| v_star(k as usize)));
        let iterations = self.conjugate_gradients(tolerance, max_iterations)?;
        self.stats.solves += 1;
        self.stats.iterations += iterations as u64;
        self.stats.max_iterations = self.stats.max_iterations.max(iterations);
        Ok(())
    }

    /// The sorted index and the new velocity of every unknown of the last
    /// solve.
    pub fn solution(&self) -> impl Iterator<Item = (usize, &[f64; D])> {
        self.unknown_at.iter().map(|&k| k as usize).zip(&self.x)
    }

    /// Jacobi-preconditioned conjugate gradients on the `D` systems at once
    /// from `x`; returns the iterations taken.
    fn conjugate_gradients(
        &mut self,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<usize, NotConverged> {
        let nf = self.diag.len();
        let zero = [0.0; D];
        self.r.resize(nf, zero);
        self.p.resize(nf, zero);
        self.q.resize(nf, zero);
        self.z.resize(if self.coupled { nf } else { 0 }, zero);
        let Self {
            start,
            cols,
            coef,
            dir,
            diag,
            block,
            inv_block,
            z,
            coupled,
            b,
            x,
            r,
            p,
            q,
            stats,
            ..
        } = self;
        let coupled = *coupled;
        let (start, cols, coef, dir, diag) = (&*start, &*cols, &*coef, &*dir, &*diag);
        let (block, inv_block) = (&*block, &*inv_block);
        // y = A x, rows in parallel blocks, each row in its stored order.
        let apply = |x: &[[f64; D]], y: &mut [[f64; D]]| {
            y.par_chunks_mut(BLOCK).enumerate().for_each(|(blk, ys)| {
                for (j, y) in ys.iter_mut().enumerate() {
                    let a = blk * BLOCK + j;
                    if coupled {
                        let mut s: [f64; D] = std::array::from_fn(|i| {
                            (0..D).map(|j| block[a][i][j] * x[a][j]).sum::<f64>()
                        });
                        for e in start[a]..start[a + 1] {
                            let (xb, u) = (&x[cols[e] as usize], &dir[e]);
                            let c = coef[e] * (0..D).map(|d| u[d] * xb[d]).sum::<f64>();
                            for d in 0..D {
                                s[d] -= c * u[d];
                            }
                        }
                        *y = s;
                        continue;
                    }
                    let mut s: [f64; D] = std::array::from_fn(|d| diag[a] * x[a][d]);
                    for e in start[a]..start[a + 1] {
                        let xb = &x[cols[e] as usize];
                        for d in 0..D {
                            s[d] -= coef[e] * xb[d];
                        }
                    }
                    *y = s;
                }
            });
        };
        // The full-stress form solves one coupled system: its dot products
        // are summed over the components.
        let join = |v: [f64; D]| -> [f64; D] {
            if coupled {
                [v.iter().sum::<f64>(); D]
            } else {
                v
            }
        };
        // z = B⁻¹ r with B the diagonal blocks (full-stress form).
        let precondition = |r: &[[f64; D]], z: &mut [[f64; D]]| {
            z.par_iter_mut()
                .zip(r.par_iter())
                .zip(inv_block.par_iter())
                .for_each(|((z, r), m)| {
                    *z = std::array::from_fn(|i| (0..D).map(|j| m[i][j] * r[j]).sum::<f64>())
                });
        };
        // Σ f(u) over the unknowns per component, in fixed blocks.
        let sum = |f: &(dyn Fn(usize) -> [f64; D] + Sync)| -> [f64; D] {
            let parts: Vec<[f64; D]> = (0..nf.div_ceil(BLOCK))
                .into_par_iter()
                .map(|blk| {
                    let mut s = [0.0; D];
                    for a in blk * BLOCK..((blk + 1) * BLOCK).min(nf) {
                        let v = f(a);
                        for d in 0..D {
                            s[d] += v[d];
                        }
                    }
                    s
                })
                .collect();
            parts.iter().fold([0.0; D], |mut acc, s| {
                for d in 0..D {
                    acc[d] += s[d];
                }
                acc
            })
        };
        apply(x, q);
        r.par_iter_mut()
            .zip(b.par_iter())
            .zip(q.par_iter())
            .for_each(|((r, b), q)| *r = std::array::from_fn(|d| b[d] - q[d]));
        let bb = {
            let b = &*b;
            join(sum(&|a| std::array::from_fn(|d| b[a][d] * b[a][d])))
        };
        let goal: [f64; D] = std::array::from_fn(|d| tolerance * tolerance * bb[d]);
        let residual = |rr: &[f64; D]| -> f64 {
            (0..D)
                .map(|d| {
                    if bb[d] > 0.0 {
                        (rr[d] / bb[d]).sqrt()
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max)
        };
        // z = r / diag, p = z.
        if coupled {
            precondition(r, p);
        } else {
            p.par_iter_mut()
                .zip(r.par_iter())
                .zip(diag.par_iter())
                .for_each(|((p, r), g)| *p = std::array::from_fn(|d| r[d] / g));
        }
        let mut rz = {
            let (r, p) = (&*r, &*p);
            join(sum(&|a| std::array::from_fn(|d| r[a][d] * p[a][d])))
        };
        let mut rr = {
            let r = &*r;
            join(sum(&|a| std::array::from_fn(|d| r[a][d] * r[a][d])))
        };
        let mut it = 0;
        loop {
            if !rr.iter().all(|v| v.is_finite()) {
                return Err(NotConverged {
                    iterations: it,
                    residual: f64::NAN,
                });
            }
            let done: [bool; D] = std::array::from_fn(|d| rr[d] <= goal[d]);
            if done.iter().all(|&x| x) {
                stats.max_residual = stats.max_residual.max(residual(&rr));
                return Ok(it);
            }
            if it >= max_iterations {
                return Err(NotConverged {
                    iterations: it,
                    residual: residual(&rr),
                });
            }
            it += 1;
            apply(p, q);
            let pq = {
                let (p, q) = (&*p, &*q);
                join(sum(&|a| std::array::from_fn(|d| p[a][d] * q[a][d])))
            };
            // A converged component is left as it is.
            let alpha: [f64; D] = std::array::from_fn(|d| {
                if done[d] || pq[d] <= 0.0 {
                    0.0
                } else {
                    rz[d] / pq[d]
                }
            });
            x.par_iter_mut()
                .zip(r.par_iter_mut())
                .zip(p.par_iter().zip(q.par_iter()))
                .for_each(|((x, r), (p, q))| {
                    for d in 0..D {
                        x[d] += alpha[d] * p[d];
                        r[d] -= alpha[d] * q[d];
                    }
                });
            if coupled {
                precondition(r, z);
            }
            let (rz_new, rr_new) = {
                let (r, z) = (&*r, &*z);
                let rz = if coupled {
                    join(sum(&|a| std::array::from_fn(|d| r[a][d] * z[a][d])))
                } else {
                    sum(&|a| std::array::from_fn(|d| r[a][d] * r[a][d] / diag[a]))
                };
                (
                    rz,
                    join(sum(&|a| std::array::from_fn(|d| r[a][d] * r[a][d]))),
                )
            };
            // A converged component's direction is left at its residual.
            let beta: [f64; D] = std::array::from_fn(|d| {
                if done[d] || rz[d] <= 0.0 {
                    0.0
                } else {
                    rz_new[d] / rz[d]
                }
            });
            if coupled {
                p.par_iter_mut().zip(z.par_iter()).for_each(|(p, z)| {
                    for d in 0..D {
                        p[d] = z[d] + beta[d] * p[d];
                    }
                });
            } else {
                p.par_iter_mut()
                    .zip(r.par_iter())
                    .zip(diag.par_iter())
                    .for_each(|((p, r), g)| {
                        for d in 0..D {
                            p[d] = r[d] / g + beta[d] * p[d];
                        }
                    });
            }
            rz = rz_new;
            rr = rr_new;
        }
    }
}

/// The inverse of a symmetric positive-definite `D × D` block (Gauss–Jordan
/// without pivoting, which such a matrix does not need).
fn invert<const D: usize>(m: &[[f64; D]; D]) -> [[f64; D]; D] {
    let mut a = *m;
    let mut inv: [[f64; D]; D] =
        std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    for c in 0..D {
        let pivot = a[c][c];
        for j in 0..D {
            a[c][j] /= pivot;
            inv[c][j] /= pivot;
        }
        for r in 0..D {
            if r != c {
                let f = a[r][c];
                for j in 0..D {
                    a[r][j] -= f * a[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::invert;

    #[test]
    fn block_inverse_times_block_is_identity() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inv = invert(&m);
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3).map(|k| m[i][k] * inv[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-14, "({i}, {j}): {p}");
            }
        }
    }
}
