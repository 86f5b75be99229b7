//! Tait (Cole) equation of state with background pressure, overburden and cohesion.

use crate::{Eos, EosError};

/// Tait equation of state
/// `p = B((ρ/ρ0)^γ − 1) + P_back + χ − Cρ²`, `B = c0²ρ0/γ`.
///
/// Units: densities kg/m³, pressures Pa, `c0` m/s, cohesion `C` Pa·m⁶/kg².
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

    /// Full constructor. Requires `ρ0 > 0`, `c0 > 0`, `γ ≥ 1`, `C ≥ 0`, all finite.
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
        let gamma = check("gamma", "finite and >= 1", gamma, gamma >= 1.0)?;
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
        Ok(Self {
            rest_density,
            sound_speed,
            gamma,
            background_pressure,
            cohesion,
            b: sound_speed * sound_speed * rest_density / gamma,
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

    /// `dp/dρ` in m²/s² (may be negative with cohesion).
    #[inline(always)]
    pub fn dp_drho(&self, density: f64) -> f64 {
        self.b * self.gamma / density * self.ratio_pow(density) - 2.0 * self.cohesion * density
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
        // Tait part alone: (ρ/ρ0)^γ = 1 + (p − P_back − χ)/B.
        let base = 1.0 + (pressure - self.background_pressure - overburden) / self.b;
        if self.cohesion == 0.0 {
            if base <= 0.0 {
                return Err(fail("tension exceeds the Tait stiffness B"));
            }
            return Ok(self.rest_density * base.powf(1.0 / self.gamma));
        }
        // With cohesion solve g(ρ) = p(ρ) − pressure = 0 on the branch where
        // dp/dρ > 0: bracket from the minimum of p(ρ) upward, then bisection
        // refined by Newton steps.
        let target = |rho: f64| self.pressure(rho, overburden) - pressure;
        // dp/dρ = 0 at ρ_min^(γ−1) = 2Cρ0^γ/(Bγ) (γ > 1); p increases beyond.
        let rho_min = if self.gamma > 1.0 {
            (2.0 * self.cohesion * self.rest_density.powf(self.gamma) / (self.b * self.gamma))
                .powf(1.0 / (self.gamma - 1.0))
        } else {
            0.0
        };
        let mut lo = rho_min.max(f64::MIN_POSITIVE);
        if target(lo) > 0.0 {
            return Err(fail("pressure below the minimum of the cohesive EOS"));
        }
        let mut hi = self.rest_density.max(lo * 2.0);
        let mut tries = 0;
        while target(hi) < 0.0 {
            hi *= 2.0;
            tries += 1;
            if tries > 200 || !hi.is_finite() {
                return Err(fail("no finite density reaches this pressure"));
            }
        }
        let mut rho = 0.5 * (lo + hi);
        for _ in 0..200 {
            let g = target(rho);
            if g == 0.0 {
                break;
            }
            if g < 0.0 {
                lo = rho;
            } else {
                hi = rho;
            }
            // Newton step, kept inside the bracket.
            let slope = self.dp_drho(rho);
            let newton = rho - g / slope;
            rho = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (hi - lo) <= 1e-15 * rho {
                break;
            }
        }
        Ok(rho)
    }

    #[inline(always)]
    fn sound_speed(&self, density: f64) -> f64 {
        self.dp_drho(density).max(0.0).sqrt()
    }
}
