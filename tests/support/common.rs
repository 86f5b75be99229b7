//! What the test binaries that check determinism share: the Martin & Moyce
//! dam break solver and a bit-for-bit comparison of two solvers' states.

use sph::core::{Integrator, Solver, SolverConfig};
use sph::eos::{Eos, Tait};
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::{Newtonian, Rheology};
use sph::scenes::MartinMoyce;

/// Martin & Moyce's column width a (m).
pub const A: f64 = 0.05715;

/// The Martin & Moyce dam break at spacing `dx` (h = 1.5 Δx, α = 0.02,
/// δ-SPH 0.1) on `threads` (`None`: rayon's global pool).
pub fn dam_break(
    dx: f64,
    threads: Option<usize>,
    integrator: Integrator,
) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    dam_break_with(dx, dam_break_config(threads, integrator))
}

/// The numerics of [`dam_break`].
pub fn dam_break_config(threads: Option<usize>, integrator: Integrator) -> SolverConfig {
    SolverConfig {
        integrator,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        threads,
        ..SolverConfig::default()
    }
}

/// The column of [`dam_break`] with the numerics `config`.
pub fn dam_break_with(dx: f64, config: SolverConfig) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    let scene = MartinMoyce { dx, a: A }.build::<Newtonian>().unwrap();
    Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap()
}

/// Asserts that `a` and `b` are at the same time with the same particles,
/// positions, velocities and densities, to the bit; `what` names the case.
pub fn assert_same_state<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    a: &Solver<K, E, R, D>,
    b: &Solver<K, E, R, D>,
    what: &str,
) {
    let (p1, p2) = (a.particles(), b.particles());
    assert_eq!(a.time().to_bits(), b.time().to_bits(), "{what}: time");
    assert_eq!(p1.id, p2.id, "{what}: particle order");
    for i in 0..p1.len() {
        for d in 0..D {
            assert_eq!(
                p1.position[i][d].to_bits(),
                p2.position[i][d].to_bits(),
                "{what}: position of particle {i}"
            );
            assert_eq!(
                p1.velocity[i][d].to_bits(),
                p2.velocity[i][d].to_bits(),
                "{what}: velocity of particle {i}"
            );
        }
        assert_eq!(
            p1.density[i].to_bits(),
            p2.density[i].to_bits(),
            "{what}: density of particle {i}"
        );
    }
}

/// u(y, t) for plates at y = 0 and y = L, body force F, from rest.
#[allow(dead_code)] // used by the integration binary, not by `threads`
pub fn poiseuille_u(y: f64, t: f64, f: f64, nu: f64, l: f64) -> f64 {
    let mut u = f / (2.0 * nu) * y * (l - y);
    for n in 0..200 {
        let k = (2 * n + 1) as f64;
        u -= 4.0 * f * l * l / (nu * std::f64::consts::PI.powi(3) * k.powi(3))
            * (k * std::f64::consts::PI * y / l).sin()
            * (-k * k * std::f64::consts::PI * std::f64::consts::PI * nu * t / (l * l)).exp();
    }
    u
}
