//! The two-dimensional Taylor–Green vortex: a doubly periodic square
//! `[0, L]²` without gravity or walls, started from the decaying exact
//! solution of the Navier–Stokes equations (`shared/validation/README.txt`;
//! Taylor & Green 1937; the SPH set-up of Adami, Hu & Adams 2012, J.
//! Comput. Phys. 241:292–307: L = 1 m, U = 1 m/s, Re = 100, ρ0 = 1 kg/m³,
//! c0 = 10 U):
//!
//! ```text
//! u = −U cos(kx) sin(ky) e^{−2νk²t},  v = U sin(kx) cos(ky) e^{−2νk²t},
//! p = −(ρ0 U²/4)(cos 2kx + cos 2ky) e^{−4νk²t},   k = 2π/L,  ν = U L/Re,
//! ```
//!
//! so the kinetic energy decays as `E_k(t)/E_k(0) = e^{−4νk²t}`
//! (`e^{−16π²t/Re}` for L = U = 1). The initial density is the Tait
//! inverse of the background pressure plus `p`, and each particle's mass
//! `ρ Δx²`, so that every particle starts with the lattice's volume Δx².

use super::SceneRheology;
use crate::core::{Material, Scene, SceneBuilder, Solver};
use crate::eos::{Eos, Tait};
use crate::kernels::Kernel;
use crate::rheology::Rheology;
use std::f64::consts::PI;

/// The Taylor–Green vortex in a periodic square of `n × n` particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorGreen {
    /// Particles per side.
    pub n: usize,
    /// Side L of the periodic square (m).
    pub length: f64,
    /// Velocity scale U (m/s).
    pub speed: f64,
    /// Reynolds number U L/ν.
    pub reynolds: f64,
    /// Rest density ρ0 (kg/m³).
    pub density: f64,
    /// Reference sound speed c0 (m/s).
    pub sound_speed: f64,
    /// Background pressure of the Tait EOS (Pa): the pressure at rest
    /// density, added to the analytic `p`.
    pub background_pressure: f64,
}

impl TaylorGreen {
    /// The Adami et al. (2012) set-up at `n` particles per side: L = 1 m,
    /// U = 1 m/s, Re = 100, ρ0 = 1 kg/m³, c0 = 10 U, no background
    /// pressure.
    pub fn re100(n: usize) -> Self {
        Self {
            n,
            length: 1.0,
            speed: 1.0,
            reynolds: 100.0,
            density: 1.0,
            sound_speed: 10.0,
            background_pressure: 0.0,
        }
    }

    /// Particle spacing L/n (m).
    pub fn dx(&self) -> f64 {
        self.length / self.n as f64
    }

    /// Wavenumber k = 2π/L (1/m).
    pub fn wavenumber(&self) -> f64 {
        2.0 * PI / self.length
    }

    /// Kinematic viscosity ν = U L/Re (m²/s).
    pub fn kinematic_viscosity(&self) -> f64 {
        self.speed * self.length / self.reynolds
    }

    /// The exact velocity at `x` (m) and time `t` (s), m/s.
    pub fn velocity(&self, x: [f64; 2], t: f64) -> [f64; 2] {
        let k = self.wavenumber();
        let f = self.speed * (-2.0 * self.kinematic_viscosity() * k * k * t).exp();
        [
            -f * (k * x[0]).cos() * (k * x[1]).sin(),
            f * (k * x[0]).sin() * (k * x[1]).cos(),
        ]
    }

    /// The exact pressure at `x` (m) and time `t` (s) about the mean, Pa.
    pub fn pressure(&self, x: [f64; 2], t: f64) -> f64 {
        let k = self.wavenumber();
        let f = (-4.0 * self.kinematic_viscosity() * k * k * t).exp();
        -0.25
            * self.density
            * self.speed
            * self.speed
            * ((2.0 * k * x[0]).cos() + (2.0 * k * x[1]).cos())
            * f
    }

    /// The exact kinetic-energy ratio `E_k(t)/E_k(0) = e^{−4νk²t}`.
    pub fn energy_ratio(&self, t: f64) -> f64 {
        let k = self.wavenumber();
        (-4.0 * self.kinematic_viscosity() * k * k * t).exp()
    }

    /// The Tait EOS of the fluid (γ = 7, the background pressure).
    pub fn eos(&self) -> Result<Tait, Box<dyn std::error::Error>> {
        Ok(Tait::with_parameters(
            self.density,
            self.sound_speed,
            7.0,
            self.background_pressure,
            0.0,
        )?)
    }

    /// Builds the scene (phase 0 the fluid, dynamic viscosity ρ0 ν).
    pub fn build<R: SceneRheology>(&self) -> Result<Scene<2, Tait, R>, Box<dyn std::error::Error>> {
        let (dx, l) = (self.dx(), self.length);
        let mut b = SceneBuilder::<2, Tait, R>::new(dx, [0.0, 0.0], [l, l])?;
        b.periodic([true, true]);
        b.gravity([0.0, 0.0])?;
        let eos = self.eos()?;
        let fluid = b.add_material(Material::new(
            "fluid",
            eos,
            R::newtonian(self.density * self.kinematic_viscosity())?,
        ))?;
        b.fill_box("fluid", fluid, [0.0, 0.0], [l, l])?;
        let mut scene = b.build()?;
        let p = &mut scene.particles;
        for i in 0..p.len() {
            let x = [p.position[i][0], p.position[i][1]];
            let v = self.velocity(x, 0.0);
            p.velocity[i] = v.into();
            p.velocity_prev[i] = p.velocity[i];
            let rho = eos.density(self.background_pressure + self.pressure(x, 0.0), 0.0)?;
            p.density[i] = rho;
            p.density_prev[i] = rho;
            p.mass[i] = rho * dx * dx;
        }
        Ok(scene)
    }

    /// Kinetic energy `½ Σ m |v|²` of the fluid (J per metre of depth).
    pub fn kinetic_energy<K: Kernel<2>, R: Rheology>(s: &Solver<K, Tait, R, 2>) -> f64 {
        let p = s.particles();
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| 0.5 * p.mass[i] * p.velocity[i].norm_squared())
            .sum()
    }
}
