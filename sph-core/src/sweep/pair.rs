//! The one pair loop of the sweep, generic over its lane type
//! ([`PairLanes`]): a band's particles in cell order ([`sweep_band`]) and,
//! for each, both contributions of every forward pair ([`pair_sums`]). The
//! pair terms are written here once for both precisions; what differs
//! between them is a method of the lane type. Reads the grid and the
//! arrays of [`PairArrays`], writes a band's [`View`] of the sums.

use super::bands::Band;
use super::lanes::{LaneMask, PairArrays, PairLanes, PairSource, SweepFloat};
use super::views::{add_lanes, RunSums, View};
use super::SweepInput;
use crate::grid::Runs;
use nalgebra::SVector;
use sph_kernels::Kernel;

/// The particles of one band (layers `z0..z1`, cell order) and their
/// forward pairs; the forward rows are found once per cell.
pub(super) fn sweep_band<
    L: PairLanes,
    K: Kernel<D>,
    const D: usize,
    const VISC: bool,
    const DELTA: bool,
    const XSPH: bool,
    const RIEMANN: bool,
    const KGC: bool,
>(
    inp: &SweepInput<'_, K, D>,
    src: &impl PairSource<L::Scalar, D>,
    (k0, z0, z1, zero_end): Band,
    mut view: View<'_, L::Scalar, D>,
) {
    let grid = inp.grid;
    let mut own = Runs::default();
    let mut rows = Runs::default();
    let base = view.base;
    // Every array over the same length: one bounds check per chunk.
    let arrays = src.arrays(grid.sorted().len());
    let p = &arrays;
    let mut o = view.whole();
    if zero_end > k0 {
        let (z0, z1) = (k0 - base, zero_end - base);
        let zero = L::Scalar::ZERO;
        for d in 0..D {
            o.acc[d][z0..z1].fill(zero);
            if XSPH {
                o.xs[d][z0..z1].fill(zero);
            }
        }
        o.drho[z0..z1].fill(zero);
        o.mu[z0..z1].fill(zero);
        o.nb[z0..z1].fill(zero);
    }
    grid.for_each_cell_in_layers(z0, z1, |_, ca, k0, k1| {
        grid.forward_rows_into(ca, &mut rows);
        for ka in k0..k1 {
            grid.own_row_forward_into(ka, ca, &mut own);
            // Fluid particles get every term; a wall only the terms of
            // its fluid neighbours and its own density rate.
            if p.tag[ka] >= L::Scalar::ZERO {
                pair_sums::<L, K, D, true, VISC, DELTA, XSPH, RIEMANN, KGC>(
                    inp, p, &mut o, base, ka, &own, &rows,
                );
            } else {
                pair_sums::<L, K, D, false, VISC, false, false, RIEMANN, KGC>(
                    inp, p, &mut o, base, ka, &own, &rows,
                );
            }
        }
    });
}

/// Both contributions of every forward pair of particle `ka`: `FA` whether
/// `ka` is fluid, `VISC`, `DELTA` and `XSPH` whether the viscous, δ-SPH and
/// XSPH terms are on, `RIEMANN` whether the pressure term is the Riemann
/// one ([`PressureTerm::Riemann`](crate::PressureTerm::Riemann)), `KGC`
/// whether the pressure term reads the corrected kernel gradient
/// ([`GradientCorrection`](crate::GradientCorrection)).
#[inline(always)]
fn pair_sums<
    L: PairLanes,
    K: Kernel<D>,
    const D: usize,
    const FA: bool,
    const VISC: bool,
    const DELTA: bool,
    const XSPH: bool,
    const RIEMANN: bool,
    const KGC: bool,
>(
    inp: &SweepInput<'_, K, D>,
    p: &PairArrays<'_, L::Scalar, D>,
    o: &mut RunSums<'_, L::Scalar, D>,
    base: usize,
    ka: usize,
    own: &Runs,
    rows: &Runs,
) {
    // A local copy: its constants stay in registers (a reference could
    // alias the sums written in the loop).
    let kernel = *inp.kernel;
    let prm = inp.prm;
    let s = L::splat;
    // Quantities computed in f64 (exact in the f64 sweep).
    let c = |x: f64| L::splat(L::Scalar::from_f64(x));
    let (zero, one, two) = (L::ZERO, L::Scalar::ONE, L::Scalar::TWO);
    let lanes = L::LANES;
    let z = D - 1;
    let support2 = inp.grid.support_squared();
    let tag_a = p.tag[ka];
    let fa = FA;
    let (use_delta, use_xsph, any_visc) = (FA && DELTA, FA && XSPH, VISC);
    let rho_a = p.density[ka];
    let (rhoa, vola, massa) = (s(rho_a), s(p.volume[ka]), s(p.mass[ka]));
    let neg_massa = s(-p.mass[ka]);
    let inv_rho_a = one / rho_a;
    let (inv_rhoa, pra, mua) = (s(inv_rho_a), s(p.pressure[ka]), s(p.viscosity[ka]));
    let two_inv_rhoa = s(two * inv_rho_a);
    let (h, eta2) = (c(prm.h), c(prm.eta2));
    let alpha_c0a = s(p.alpha_c[ka]);
    // The Riemann term's η, its cap c̄ and 1/(2h) (unused when off).
    let (r_eta, r_cap, half_inv_h) = (c(prm.riemann_eta), c(prm.riemann_cap), c(0.5 / prm.h));
    // δ-SPH's hydrostatic gradient at the pair, `hydro + hydro_slope
    // (ρ_b − ρ_a)` (`DiffusionHydrostatic`): linearised at rest, the slope
    // 0 (and `x + 0·y` is `x`), or a's local one to second order.
    let (diff_coef, hydro, hydro_slope) = if use_delta {
        let phase = p.fluid.tag[ka] as usize;
        let rho0 = inp.rest_density[phase];
        let c0a = inp.sound_speed[phase];
        let coef = c(-2.0 * prm.delta * prm.h * c0a);
        match inp.hydro {
            Some([s, ds]) => (coef, c(s[ka]), c(ds[ka])),
            None => (coef, c(rho0 * prm.gravity[z].abs() / (c0a * c0a)), zero),
        }
    } else {
        (zero, zero, zero)
    };
    let tag_av = s(tag_a);
    let delta_a = L::density_ref(p, ka, rhoa);
    let pos_a = SVector::<f64, D>::from_fn(|d, _| p.pos[d][ka]);
    let va: [L; D] = std::array::from_fn(|d| s(p.vel[d][ka]));
    let vva: [L; D] = std::array::from_fn(|d| s(p.visc_vel[d][ka]));
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    // L_a of a fluid particle (unused when off or from a wall).
    let la: [[L; D]; D] = if KGC && FA {
        std::array::from_fn(|d| std::array::from_fn(|e| s(p.corr[d][e][ka])))
    } else {
        [[zero; D]; D]
    };
    let half = c(0.5);
    let mut nb_a = 0u32;
    let mut acc_a = [zero; D];
    let mut drho_a = zero;
    let mut xs_a = [zero; D];
    // The most negative μ_ab (−max |μ_ab|).
    let mut mu_a = zero;
    for &(k0, k1, shift) in own.as_slice().iter().chain(rows.as_slice()) {
        let (k0, k1) = (k0 as usize, k1 as usize);
        // A wall pairs with fluid only.
        if !fa && p.fluid.dry(k0, k1) {
            continue;
        }
        // The run's periodic image along y and z moves x_a, along x each
        // pair's r_ab (see `grid::Shift`).
        let origin = shift.origin(&pos_a);
        let mut k = k0;
        while k < k1 {
            let rem = k1 - k;
            let i = k - base;
            let full = rem >= lanes || i + lanes <= o.drho.len();
            let (r, r2, mut active) = L::separation(p, &origin, k, rem, shift.x(), support2);
            let tag_b = L::load(p.tag, k);
            let fb = tag_b.simd_ge(zero);
            if !fa {
                active &= fb;
            }
            if active.any() {
                nb_a += active.count();
                add_lanes(o.nb, i, rem, full, active.ones());
                let rr = r2.sqrt();
                let f = active.select(L::f_lanes(&kernel, rr), zero);
                let volb = L::load(p.volume, k);
                let rhob = L::load(p.density, k);
                let massb = L::load(p.mass, k);
                let mut vab = [zero; D];
                let mut vdotr = zero;
                for d in 0..D {
                    vab[d] = va[d] - L::load(p.vel[d], k);
                    vdotr += vab[d] * r[d];
                }
                // One division for 1/(r² + η²) and 1/(ρ_a + ρ_b).
                let r2e = r2 + eta2;
                let rho_sum = rhoa + rhob;
                let inv = L::ONE / (r2e * rho_sum);
                let inv_r2e = inv * rho_sum;
                // Monaghan: m Π with μ_ab = h min(v·r, 0)/(r² + η²),
                // α c̄ 2/(ρ_a + ρ_b) = α (c_a + c_b)/(ρ_a + ρ_b).
                let mu_ab = h * vdotr.fast_min(zero) * inv_r2e;
                mu_a = mu_a.fast_min(active.select(mu_ab, zero));
                let mut cv = (alpha_c0a + L::load(p.alpha_c, k)) * mu_ab * (inv * r2e);
                let inv_rhob = L::load(p.inv_density, k);
                // Between fluid particles only: on a wall pair the pair
                // line is slanted to the wall, and the term would drag
                // fluid sliding along it.
                if RIEMANN && FA {
                    // Zhang, Hu & Adams (2017): P* = P̄ + ½ β ρ̄ ΔU with
                    // ΔU⁺ = max(−v·r, 0)/r = −μ_ab r/h (regularised) and
                    // β = min(η ΔU⁺, c̄); its part of g is
                    // −2 (½ β ρ̄ ΔU)/(ρ_a ρ_b) = β μ_ab (r/2h)(1/ρ_a + 1/ρ_b).
                    let rh = rr * half_inv_h;
                    let beta = (r_eta * (zero - mu_ab) * (rh + rh)).fast_min(r_cap);
                    cv += fb.select(beta * mu_ab * rh * (inv_rhoa + inv_rhob), zero);
                }
                // Pressure and Π: with V = m/ρ, the ∇_a W coefficients are
                // m_b g for a and −m_a g for b (∇_b W = −∇_a W), where
                // g = (Π-part − (P_a + P_b)/(ρ_a ρ_b)) F.
                let mut acc_b = [zero; D];
                if KGC {
                    // Bonet & Lok (1999): the pressure part on
                    // ½ (L_a + L_b) ∇_a W (antisymmetric in the pair), on
                    // L_a ∇_a W against a wall and L_b ∇_a W from one; Π
                    // on ∇_a W.
                    let mut lm = [[zero; D]; D];
                    for d in 0..D {
                        for e in d..D {
                            let lb = L::load(p.corr[d][e], k);
                            let l = if FA {
                                fb.select((la[d][e] + lb) * half, la[d][e])
                            } else {
                                lb
                            };
                            lm[d][e] = l;
                            lm[e][d] = l;
                        }
                    }
                    let gv = cv * f;
                    let gp = (pra + L::load(p.pressure, k)) * inv_rhob * inv_rhoa * f;
                    for d in 0..D {
                        let mut lr = lm[d][0] * r[0];
                        for e in 1..D {
                            lr += lm[d][e] * r[e];
                        }
                        let t = r[d] * gv - lr * gp;
                        if FA {
                            acc_a[d] += t * massb;
                        }
                        acc_b[d] = t * neg_massa;
                    }
                } else {
                    let g = (cv - (pra + L::load(p.pressure, k)) * inv_rhob * inv_rhoa) * f;
                    let ca = massb * g;
                    let cb = neg_massa * g;
                    for d in 0..D {
                        // A wall's own acceleration is not used.
                        if FA {
                            acc_a[d] += r[d] * ca;
                        }
                        acc_b[d] = r[d] * cb;
                    }
                }
                if any_visc {
                    let mub = L::load(p.viscosity, k);
                    // μ_a, μ_b with a wall taking its fluid partner's value;
                    // harmonic mean, equal values kept as they are.
                    let m1 = if fa { mua } else { mub };
                    let m2 = fb.select(mub, m1);
                    let equal = m2.simd_eq(m1);
                    // Inside one fluid every lane is equal: no division.
                    let mu_pair = if equal.all() {
                        m1
                    } else {
                        equal.select(m1, s(two) * m1 * m2 / (m1 + m2))
                    };
                    // 2 μ r² F/((r² + η²) ρ_a ρ_b), times m_b for a and
                    // m_a for b.
                    let cl = mu_pair * (f * r2) * inv_r2e * inv_rhob * two_inv_rhoa;
                    let cla = cl * massb;
                    let clb = cl * massa;
                    for d in 0..D {
                        if FA {
                            acc_a[d] += (va[d] - L::load(p.visc_vel[d], k)) * cla;
                        }
                        acc_b[d] += (L::load(p.vel[d], k) - vva[d]) * clb;
                    }
                }
                // Continuity ρ_a V_b v_ab·∇_a W (and ρ_b V_a v_ab·∇_a W for
                // b), with the δ-SPH term u of Fourtakas et al. (2019):
                // −2δhc0 (ρ_b − ρ_a − s_ab g (z_a − z_b)) F, same phase
                // only (the hydrostatic part of ρ_b − ρ_a removed; s_ab
                // = ρ0/c0², or local: see `DiffusionHydrostatic`).
                let (mut dpa, mut dpb) = (rhoa * vdotr, rhob * vdotr);
                if use_delta || use_xsph {
                    let same = tag_b.simd_eq(tag_av);
                    if use_delta {
                        let diff = L::density_difference(p, k, rhob, delta_a);
                        let hyd = hydro + hydro_slope * diff;
                        let u = same.select(diff_coef * (diff - hyd * r[z]), zero);
                        dpa += u;
                        dpb -= u;
                    }
                    if use_xsph {
                        let w = (same & active).select(L::w_lanes(&kernel, rr), zero);
                        let cx = s(two) * (inv * r2e) * w;
                        for d in 0..D {
                            xs_a[d] -= vab[d] * (massb * cx);
                            let xb = vab[d] * (massa * cx);
                            add_lanes(o.xs[d], i, rem, full, xb);
                        }
                    }
                }
                drho_a += dpa * f * volb;
                add_lanes(o.drho, i, rem, full, dpb * f * vola);
                for d in 0..D {
                    add_lanes(o.acc[d], i, rem, full, acc_b[d]);
                }
            }
            k += lanes;
        }
    }
    let ia = ka - base;
    for d in 0..D {
        if FA {
            o.acc[d][ia] += acc_a[d].hsum();
        }
        if use_xsph {
            o.xs[d][ia] += xs_a[d].hsum();
        }
    }
    o.drho[ia] += drho_a.hsum();
    o.mu[ia] = o.mu[ia].max(-mu_a.hmin());
    o.nb[ia] += L::Scalar::from_count(nb_a);
}
