//! scratch
use sph_core::*;
use sph_eos::Tait;
use sph_kernels::WendlandC2;
use sph_rheology::Newtonian;
fn main() {
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let dx = 0.01;
    let h_depth = 0.4;
    let w = 0.2;
    let mut b =
        SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.05, -0.05], [w + 0.05, 0.6]).unwrap();
    let c0 = 10.0 * (9.81f64 * h_depth).sqrt();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("water", water, [0.0, 0.0], [w, h_depth])
        .unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [w, 0.55], 3).unwrap();
    let scene = b.build().unwrap();
    let k = WendlandC2::<2>::new(env("HF", 1.3) * dx).unwrap();
    let integ = if std::env::args().any(|a| a == "verlet") {
        Integrator::Verlet { euler_interval: 40 }
    } else {
        Integrator::Symplectic
    };
    let delta = env("DELTA", 0.0);
    let cfg = SolverConfig {
        reorder_interval: env("REORDER", 20.0) as usize,
        artificial_viscosity: env("ALPHA", 0.02),
        integrator: integ,
        density_diffusion: (delta > 0.0).then_some(delta),
        ..Default::default()
    };
    let mut s = Solver::new(scene, k, cfg).unwrap();
    let mut next = 0.0;
    let r = s.run_until(std::env::var("TEND").ok().and_then(|v| v.parse().ok()).unwrap_or(2.0), |s| {
        if s.time() >= next {
            next += std::env::var("OUT").ok().and_then(|v| v.parse().ok()).unwrap_or(0.25);
            let p = s.particles();
            let (vmax, im) = (0..p.len()).filter(|&i| p.kind[i].is_fluid()).map(|i| (p.velocity[i].norm(), i)).fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
            let pb = s.pressure_at(&nalgebra::Vector2::new(w / 2.0, 0.5 * dx)).unwrap_or(f64::NAN);
            println!("t {:.3} vmax {:.4e} ({:.3}% of sqrt(gH)) p_bottom {:.1} vs {:.1} (at dx/2: {:.1}) dt {:.2e}", s.time(), vmax, 100.0 * vmax / (9.81f64 * h_depth).sqrt(), pb, 1000.0 * 9.81 * h_depth, 1000.0*9.81*(h_depth-0.5*dx), s.time_step_limits().dt); println!("   at {:?} KE {:.3e}", p.position[im].as_slice(), s.phase_gauges()[0].kinetic_energy);
        }
    });
    println!("{:?}", r.err());
    println!("{}", s.summary());
}
