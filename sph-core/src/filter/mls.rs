//! First-order moving-least-squares density filter (Colagrossi & Landrini 2003).

use super::{check_interval, DensityFilter, FilterOutcome, FilterSample, Shepard};
use nalgebra::{SMatrix, SVector};

/// MLS density re-initialisation (shared/paper.md §2.2):
///
/// ```text
/// ρ_a = Σ_b m_b W^MLS_ab,   W^MLS_ab = β(r_a)·(1, r_a − r_b) W_ab,
/// β = A⁻¹ (1, 0, …)ᵀ,       A = Σ_b W_ab Ã_ab m_b/ρ_b,
/// Ã_ab = [[1, Δᵀ], [Δ, Δ Δᵀ]],  Δ = r_a − r_b.
/// ```
///
/// It reproduces linear density fields exactly, also where the support is
/// cut by a free surface. Offsets are scaled by `1/h` before `A` is formed,
/// so its condition number is dimensionless; when `A` is singular or its
/// 1-norm condition number exceeds [`Mls::max_condition`] (few neighbours,
/// collinear particles, isolated spray) the filter falls back to
/// [`Shepard`] and reports [`FilterOutcome::Fallback`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mls {
    interval: usize,
    max_condition: f64,
}

type M4 = SMatrix<f64, 4, 4>;

impl Mls {
    /// Condition-number limit above which MLS falls back to Shepard.
    pub const DEFAULT_MAX_CONDITION: f64 = 1e6;

    /// MLS applied every `interval` steps (30 recommended by Colagrossi 2005).
    pub fn new(interval: usize) -> Result<Self, crate::SolverError> {
        Ok(Self {
            interval: check_interval(interval)?,
            max_condition: Self::DEFAULT_MAX_CONDITION,
        })
    }

    /// Sets the condition-number limit (must be > 1).
    pub fn with_max_condition(mut self, max_condition: f64) -> Result<Self, crate::SolverError> {
        if !(max_condition.is_finite() && max_condition > 1.0) {
            return Err(crate::SolverError::InvalidConfig {
                name: "max_condition",
                requirement: "finite and > 1",
                value: max_condition,
            });
        }
        self.max_condition = max_condition;
        Ok(self)
    }

    /// Condition-number limit.
    pub fn max_condition(&self) -> f64 {
        self.max_condition
    }

    fn basis<const D: usize>(offset: &SVector<f64, D>, inv_h: f64) -> SVector<f64, 4> {
        let mut p = SVector::<f64, 4>::zeros();
        p[0] = 1.0;
        for d in 0..D {
            p[d + 1] = offset[d] * inv_h;
        }
        p
    }
}

fn norm1(m: &M4) -> f64 {
    (0..4)
        .map(|j| (0..4).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl<const D: usize> DensityFilter<D> for Mls {
    fn name(&self) -> &'static str {
        "mls"
    }
    fn interval(&self) -> Option<usize> {
        Some(self.interval)
    }
    fn filtered_density(&self, samples: &[FilterSample<D>], h: f64) -> FilterOutcome {
        debug_assert!(D <= 3);
        let inv_h = 1.0 / h;
        // Moment matrix in the (D+1)-dimensional block; unused rows/columns
        // of the 4x4 storage hold the identity.
        let mut a = M4::zeros();
        for s in samples {
            let p = Self::basis(&s.offset, inv_h);
            a += (p * p.transpose()) * (s.w * s.mass / s.density);
        }
        for d in (D + 1)..4 {
            a[(d, d)] = 1.0;
        }
        let fallback = || match Shepard::sum(samples) {
            FilterOutcome::Filtered(r) => FilterOutcome::Fallback(r),
            other => other,
        };
        let Some(inv) = a.try_inverse() else {
            return fallback();
        };
        let cond = norm1(&a) * norm1(&inv);
        if !(cond.is_finite() && cond <= self.max_condition) {
            return fallback();
        }
        let beta = inv.column(0).into_owned();
        let mut rho = 0.0;
        for s in samples {
            let p = Self::basis(&s.offset, inv_h);
            rho += s.mass * s.w * beta.dot(&p);
        }
        if rho.is_finite() && rho > 0.0 {
            FilterOutcome::Filtered(rho)
        } else {
            fallback()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};
    use proptest::prelude::*;
    use sph_kernels::{Kernel, WendlandC2};

    /// Jittered lattice around the origin; density field `rho(x)`; masses
    /// `m_b = ρ_b V_b` with the lattice volume. Keeps points with `keep(x)`.
    fn samples_2d(
        h_over_dx: f64,
        jitter: &[(f64, f64)],
        rho: impl Fn(Vector2<f64>) -> f64,
        keep: impl Fn(Vector2<f64>) -> bool,
    ) -> (Vec<FilterSample<2>>, f64, f64) {
        let dx = 0.01;
        let h = h_over_dx * dx;
        let k = WendlandC2::<2>::new(h).unwrap();
        let n = (k.support_radius() / dx).ceil() as i32 + 1;
        let mut out = Vec::new();
        let mut idx = 0;
        for i in -n..=n {
            for j in -n..=n {
                let (jx, jy) = if i == 0 && j == 0 {
                    (0.0, 0.0)
                } else {
                    jitter[idx % jitter.len()]
                };
                idx += 1;
                let x = Vector2::new((i as f64 + jx) * dx, (j as f64 + jy) * dx);
                if !keep(x) {
                    continue;
                }
                let r = x.norm();
                if r < k.support_radius() {
                    let rb = rho(x);
                    out.push(FilterSample {
                        offset: -x,
                        w: k.w(r),
                        mass: rb * dx * dx,
                        density: rb,
                    });
                }
            }
        }
        (out, h, rho(Vector2::zeros()))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn mls_reproduces_linear_density_interior_and_at_free_surface(
            h_over_dx in 1.2f64..2.0,
            jitter in prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2), 8..40),
            gx in -2000.0f64..2000.0,
            gy in -2000.0f64..2000.0,
            cut in prop::option::of(-0.005f64..0.01),
        ) {
            let rho = |x: Vector2<f64>| 1000.0 + gx * x[0] + gy * x[1];
            // Free surface: drop everything above y = cut (support cut off).
            let keep = |x: Vector2<f64>| cut.is_none_or(|c| x[1] <= c);
            let (s, h, exact) = samples_2d(h_over_dx, &jitter, rho, keep);
            let out = Mls::new(30).unwrap().filtered_density(&s, h);
            match out {
                FilterOutcome::Filtered(r) => prop_assert!(((r - exact) / exact).abs() < 1e-10, "{} vs {}", r, exact),
                other => prop_assert!(false, "unexpected {:?}", other),
            }
        }

        #[test]
        fn shepard_reproduces_constant_density(
            h_over_dx in 1.2f64..2.0,
            jitter in prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2), 8..40),
            rho0 in 500.0f64..3000.0,
        ) {
            let (s, h, _) = samples_2d(h_over_dx, &jitter, |_| rho0, |x| x[1] <= 0.003);
            let r = Shepard::new(1).unwrap().filtered_density(&s, h).density_or(f64::NAN);
            prop_assert!(((r - rho0) / rho0).abs() < 1e-12);
        }
    }

    #[test]
    fn mls_reproduces_linear_density_in_3d() {
        let dx = 0.01;
        let h = 1.3 * dx;
        let k = WendlandC2::<3>::new(h).unwrap();
        let rho = |x: Vector3<f64>| 1500.0 + 300.0 * x[0] - 700.0 * x[1] + 1000.0 * x[2];
        let mut s = Vec::new();
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3
        };
        for i in -3..=3 {
            for j in -3..=3 {
                for l in -3..=1 {
                    let x = Vector3::new(
                        (i as f64 + rnd()) * dx,
                        (j as f64 + rnd()) * dx,
                        (l as f64 + rnd()) * dx,
                    );
                    let x = if i == 0 && j == 0 && l == 0 {
                        Vector3::zeros()
                    } else {
                        x
                    };
                    if x.norm() < k.support_radius() {
                        s.push(FilterSample {
                            offset: -x,
                            w: k.w(x.norm()),
                            mass: rho(x) * dx.powi(3),
                            density: rho(x),
                        });
                    }
                }
            }
        }
        let r = Mls::new(30).unwrap().filtered_density(&s, h);
        let FilterOutcome::Filtered(r) = r else {
            panic!("{r:?}")
        };
        assert!(((r - 1500.0) / 1500.0).abs() < 1e-10, "{r}");
    }

    #[test]
    fn mls_falls_back_to_shepard_for_isolated_and_collinear_particles() {
        let h = 0.013;
        let k = WendlandC2::<2>::new(h).unwrap();
        let f = Mls::new(30).unwrap();
        // A lone droplet: only itself.
        let alone = [FilterSample {
            offset: Vector2::zeros(),
            w: k.w(0.0),
            mass: 0.1,
            density: 1010.0,
        }];
        let out = f.filtered_density(&alone, h);
        assert_eq!(out, FilterOutcome::Fallback(1010.0));
        // Collinear particles along x: A is singular in the y direction.
        let line: Vec<_> = (-2..=2)
            .map(|i| {
                let x = Vector2::new(i as f64 * 0.01, 0.0);
                FilterSample {
                    offset: -x,
                    w: k.w(x.norm()),
                    mass: 0.1,
                    density: 1000.0 + i as f64,
                }
            })
            .collect();
        let out = f.filtered_density(&line, h);
        let FilterOutcome::Fallback(r) = out else {
            panic!("{out:?}")
        };
        assert!(r.is_finite() && (r - 1000.0).abs() < 2.0);
        // Nothing at all: unchanged, never NaN.
        assert_eq!(
            DensityFilter::<2>::filtered_density(&f, &[], h),
            FilterOutcome::Unchanged
        );
        assert_eq!(FilterOutcome::Unchanged.density_or(999.0), 999.0);
    }

    #[test]
    fn zero_interval_is_rejected() {
        assert!(matches!(
            Mls::new(0),
            Err(crate::SolverError::InvalidConfig {
                name: "filter interval",
                ..
            })
        ));
        assert!(Shepard::new(0).is_err());
        assert!(Mls::new(30).unwrap().with_max_condition(0.5).is_err());
    }
}
