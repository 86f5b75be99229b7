//! Tait (Cole) equation of state with background pressure, overburden and cohesion.

use crate::{Eos, EosError};

/// Tait equation of state
/// `p = B((ρ/ρ0)^γ − 1) + P_back + χ − Cρ²`, `B = c0²ρ0/γ`.
///
/// Units: densities kg/m³, pressures Pa, `c0` m/s, cohesion `C` Pa·m⁶/kg².
///
/// * `p(ρ0; χ = 0) = P_back − Cρ0²`, so without cohesion the rest state is at
///   the background pressure, and `c(ρ0) = c0`.
/// * `dp/dρ = c0² (ρ/ρ0)^(γ−1) − 2Cρ` ([`Tait::dp_drho`]). Cohesion lowers
///   it; for `γ > 2` the pressure has a minimum at
///   `ρ* = ρ0 (2Cρ0/c0²)^(1/(γ−2))` and only `ρ > ρ*` is the physical
///   (stable, `dp/dρ > 0`) branch. Keep `C < c0²/(2ρ0)` (times
///   `(ρ/ρ0)^(γ−2)` at the lowest density expected) so that the whole
///   working range lies on it.
/// * [`Eos::density`] inverts on that branch only: in closed form without
///   cohesion, otherwise by a bracketed Newton iteration that converges to
///   a few ulp (round trip `ρ → p → ρ` better than 1e-12 relative wherever
///   `dp/dρ` is not close to zero). It fails with
///   [`EosError::NoDensityForPressure`] for pressures the branch does not
///   reach: a tension below `−B + P_back + χ` without cohesion, below
///   `p(ρ*; χ)` with it.
///
/// ```
/// use sph_eos::{Eos, Tait};
/// // Sediment with a little cohesion, 5 cm below the top of the bed.
/// let bed = Tait::with_parameters(2650.0, 30.0, 7.0, 0.0, 0.01).unwrap();
/// let chi = (2650.0 - 1000.0) * 9.81 * 0.05; // overburden γ' d' in Pa
/// let p = bed.pressure(2660.0, chi);
/// let rho = bed.density(p, chi).unwrap();
/// assert!((rho - 2660.0).abs() < 1e-12 * 2660.0);
/// assert!(bed.sound_speed(2660.0) > 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tait {
    rest_density: f64,
    sound_speed: f64,
    gamma: f64,
    background_pressure: f64,
    cohesion: f64,
    b: f64,
}

fn check(
    name: &'static str,
    requirement: &'static str,
    value: f64,
    ok: bool,
) -> Result<f64, EosError> {
    if value.is_finite() && ok {
        Ok(value)
    } else {
        Err(EosError::InvalidParameter {
            name,
            requirement,
            value,
        })
    }
}

impl Tait {
    /// Tait with `γ = 7`, no background pressure and no cohesion.
    pub fn new(rest_density: f64, sound_speed: f64) -> Result<Self, EosError> {
        Self::with_parameters(rest_density, sound_speed, 7.0, 0.0, 0.0)
    }

    /// Full constructor: rest density `ρ0` (kg/m³, > 0), reference sound
    /// speed `c0` (m/s, > 0), polytropic index `1 ≤ γ ≤ 100`, background pressure
    /// `P_back` (Pa, any sign) and cohesion `C ≥ 0` (Pa·m⁶/kg²), all finite,
    /// and `B = c0²ρ0/γ` must be finite.
    ///
    /// # Errors
    /// [`EosError::InvalidParameter`] naming the first offending parameter
    /// (`"rest_density"`, `"sound_speed"`, `"gamma"`,
    /// `"background_pressure"` or `"cohesion"`) and carrying its value.
    pub fn with_parameters(
        rest_density: f64,
        sound_speed: f64,
        gamma: f64,
        background_pressure: f64,
        cohesion: f64,
    ) -> Result<Self, EosError> {
        let rest_density = check(
            "rest_density",
            "finite and > 0 kg/m^3",
            rest_density,
            rest_density > 0.0,
        )?;
        let sound_speed = check(
            "sound_speed",
            "finite and > 0 m/s",
            sound_speed,
            sound_speed > 0.0,
        )?;
        // Above 100, (ρ/ρ0)^γ overflows within the densities a run admits.
        let gamma = check(
            "gamma",
            "in [1, 100]",
            gamma,
            (1.0..=100.0).contains(&gamma),
        )?;
        let background_pressure = check(
            "background_pressure",
            "finite (Pa)",
            background_pressure,
            true,
        )?;
        let cohesion = check(
            "cohesion",
            "finite and >= 0 Pa m^6/kg^2",
            cohesion,
            cohesion >= 0.0,
        )?;
        let b = sound_speed * sound_speed * rest_density / gamma;
        check(
            "sound_speed",
            "small enough that B = c0^2 rho0 / gamma is finite and > 0 Pa",
            sound_speed,
            b.is_finite() && b > 0.0,
        )?;
        Ok(Self {
            rest_density,
            sound_speed,
            gamma,
            background_pressure,
            cohesion,
            b,
        })
    }

    /// Polytropic index `γ`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
    /// Stiffness `B = c0² ρ0 / γ` in Pa.
    pub fn stiffness(&self) -> f64 {
        self.b
    }
    /// Background pressure `P_back` in Pa.
    pub fn background_pressure(&self) -> f64 {
        self.background_pressure
    }
    /// Cohesion constant `C` in Pa·m⁶/kg².
    pub fn cohesion(&self) -> f64 {
        self.cohesion
    }

    #[inline(always)]
    fn ratio_pow(&self, density: f64) -> f64 {
        let x = density / self.rest_density;
        if self.gamma == 7.0 {
            let x2 = x * x;
            x2 * x2 * x2 * x
        } else {
            x.powf(self.gamma)
        }
    }

    /// `dp/dρ = c0² (ρ/ρ0)^(γ−1) − 2Cρ` in m²/s² at `density` (kg/m³); may
    /// be negative with cohesion. Independent of the overburden.
    #[inline(always)]
    pub fn dp_drho(&self, density: f64) -> f64 {
        self.b * self.gamma / density * self.ratio_pow(density) - 2.0 * self.cohesion * density
    }

    /// The density interval `(lo, hi)` on which `dp/dρ > 0` (the stable,
    /// physical branch), `hi` possibly infinite; `None` when it is empty.
    ///
    /// `dp/dρ = x (c0² x^(γ−2) − 2Cρ0)` with `x = ρ/ρ0`, which vanishes at
    /// `x* = (2Cρ0/c0²)^(1/(γ−2))`. For `γ > 2` the pressure has a minimum
    /// there and rises beyond it, for `γ < 2` it has a maximum and rises
    /// below it; for `γ = 2` it rises everywhere iff `2Cρ0 < c0²`.
    fn stable_branch(&self) -> Option<(f64, f64)> {
        if self.cohesion == 0.0 {
            return Some((0.0, f64::INFINITY));
        }
        let k = 2.0 * self.cohesion * self.rest_density / (self.sound_speed * self.sound_speed);
        let (lo, hi) = if self.gamma == 2.0 {
            if k < 1.0 {
                (0.0, f64::INFINITY)
            } else {
                return None;
            }
        } else {
            let turn = self.rest_density * k.powf(1.0 / (self.gamma - 2.0));
            if self.gamma > 2.0 {
                (turn, f64::INFINITY)
            } else {
                (0.0, turn)
            }
        };
        (lo < hi && lo.is_finite()).then_some((lo, hi))
    }

    /// Inverse of the cohesive EOS on its stable branch: bracket the root of
    /// `g(ρ) = p(ρ; χ) − pressure` inside the branch (where `g` is strictly
    /// increasing, so the root is unique), then Newton steps that fall back
    /// to bisection whenever they would leave the bracket. Converged when
    /// the Newton correction is below 2 ulp of `ρ` or the bracket has
    /// collapsed to 4 ulp.
    fn cohesive_density(&self, pressure: f64, overburden: f64) -> Result<f64, &'static str> {
        const MAX_ITER: usize = 500;
        let (mut lo, branch_hi) = self
            .stable_branch()
            .ok_or("cohesion too large: dp/drho <= 0 at every density")?;
        let g = |rho: f64| self.pressure(rho, overburden) - pressure;
        // Lower end: p(ρ*) for γ > 2, p(0+) = −B + P_back + χ otherwise.
        if lo > 0.0 {
            if g(lo) > 0.0 {
                return Err("pressure below the minimum of the cohesive EOS");
            }
        } else if -self.b + self.background_pressure + overburden - pressure >= 0.0 {
            return Err("tension exceeds the Tait stiffness B");
        }
        // Upper end: the maximum p(ρ*) for γ < 2, else grow until p ≥ pressure.
        let mut hi;
        if branch_hi.is_finite() {
            hi = branch_hi;
            if g(hi) < 0.0 {
                return Err("pressure above the maximum of the cohesive EOS");
            }
        } else {
            hi = self.rest_density.max(2.0 * lo);
            let mut doublings = 0;
            while g(hi) < 0.0 {
                hi *= 2.0;
                doublings += 1;
                if doublings > 2100 || !hi.is_finite() {
                    return Err("no finite density reaches this pressure");
                }
            }
        }
        // Start from the rest density when it lies in the bracket (the usual
        // weakly-compressible case, a few Newton steps from the root).
        let mut rho = if self.rest_density > lo && self.rest_density < hi {
            self.rest_density
        } else {
            0.5 * (lo + hi)
        };
        for _ in 0..MAX_ITER {
            let gr = g(rho);
            if gr == 0.0 {
                return Ok(rho);
            }
            if gr < 0.0 {
                lo = rho;
            } else {
                hi = rho;
            }
            let slope = self.dp_drho(rho);
            let step = gr / slope;
            if slope > 0.0 && step.abs() <= 2.0 * f64::EPSILON * rho {
                return Ok(rho - step);
            }
            let newton = rho - step;
            rho = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 4.0 * f64::EPSILON * hi {
                return Ok(rho);
            }
        }
        Err("the bracketed Newton iteration did not converge")
    }
}

impl Eos for Tait {
    #[inline(always)]
    fn rest_density(&self) -> f64 {
        self.rest_density
    }

    #[inline(always)]
    fn reference_sound_speed(&self) -> f64 {
        self.sound_speed
    }

    #[inline(always)]
    fn pressure(&self, density: f64, overburden: f64) -> f64 {
        self.b * (self.ratio_pow(density) - 1.0) + self.background_pressure + overburden
            - self.cohesion * density * density
    }

    fn density(&self, pressure: f64, overburden: f64) -> Result<f64, EosError> {
        let fail = |reason| EosError::NoDensityForPressure {
            pressure,
            overburden,
            reason,
        };
        if !(pressure.is_finite() && overburden.is_finite()) {
            return Err(fail("pressure and overburden must be finite"));
        }
        if self.cohesion == 0.0 {
            // Closed form: (ρ/ρ0)^γ = 1 + (p − P_back − χ)/B.
            let base = 1.0 + (pressure - self.background_pressure - overburden) / self.b;
            if base <= 0.0 {
                return Err(fail("tension exceeds the Tait stiffness B"));
            }
            let rho = self.rest_density * base.powf(1.0 / self.gamma);
            return if rho.is_finite() && rho > 0.0 {
                Ok(rho)
            } else {
                Err(fail("no finite positive density reaches this pressure"))
            };
        }
        self.cohesive_density(pressure, overburden).map_err(fail)
    }

    #[inline(always)]
    fn sound_speed(&self, density: f64) -> f64 {
        self.dp_drho(density).max(0.0).sqrt()
    }

    /// `dp/dρ = Bγ x^γ/ρ − 2Cρ` and `d²p/dρ² = Bγ(γ−1) x^γ/ρ² − 2C`,
    /// `x = ρ/ρ0`.
    #[inline(always)]
    fn compressibility(&self, density: f64) -> (f64, f64) {
        let bg = self.b * self.gamma * self.ratio_pow(density) / density;
        (
            bg - 2.0 * self.cohesion * density,
            bg * (self.gamma - 1.0) / density - 2.0 * self.cohesion,
        )
    }
}
