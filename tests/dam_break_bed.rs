//! The study's dam break over a mobile bed at a coarse resolution: phase
//! masses, walls and gate hold; the density-ratio-2.5 sediment bed is stable
//! with the MLS filter.

use sph::core::{Integrator, Mls, ParticleKind, Solver, SolverConfig, SolverError};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::{Bingham, Newtonian};
use sph::scenes::{BedKind, DamBreakBed, SceneRheology};

fn config() -> SolverConfig {
    SolverConfig {
        integrator: Integrator::Verlet { euler_interval: 40 },
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    }
}

/// Runs to `t_end`, checking at every step that no fluid particle is past
/// the centre line of the first wall layer (Δx/2 behind a wall face) or
/// inside the gate. Returns the run's result and the first violation.
/// Outcome of a checked run: result, first wall violation, solver, initial phase masses.
type Checked<R> = (
    Result<(), SolverError>,
    Option<String>,
    Solver<WendlandC2<2>, Tait, R, 2>,
    Vec<f64>,
);

fn run_checked<R: SceneRheology>(case: &DamBreakBed, mls: bool, t_end: f64) -> Checked<R> {
    let scene = case.build::<R>().unwrap();
    let mut s = Solver::new(scene, WendlandC2::new(1.5 * case.dx).unwrap(), config()).unwrap();
    if mls {
        s = s.with_density_filter(Box::new(Mls::new(30).unwrap()));
    }
    let mass0: Vec<f64> = s.phase_gauges().iter().map(|g| g.mass).collect();
    let half = 0.5 * case.dx;
    let (l, x0, x1) = (case.tank_length(), case.reservoir_length, case.gate_face());
    let mut violation = None;
    let r = s.run_until(t_end, |s| {
        if violation.is_some() {
            return;
        }
        let p = s.particles();
        // Current extent of the gate particles.
        let (mut gy0, mut gy1) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..p.len() {
            if p.kind[i] == ParticleKind::MovingWall {
                gy0 = gy0.min(p.position[i][1]);
                gy1 = gy1.max(p.position[i][1]);
            }
        }
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            let x = p.position[i];
            let in_gate = x[0] > x0 + half && x[0] < x1 - half && x[1] > gy0 && x[1] < gy1;
            if x[0] < -half || x[0] > l + half || x[1] < -half || in_gate {
                violation = Some(format!(
                    "t = {:.4} s: particle {} of phase {} at {:?}",
                    s.time(),
                    p.id[i],
                    p.phase[i],
                    x.as_slice()
                ));
            }
        }
    });
    (r, violation, s, mass0)
}

#[test]
fn peo_bed_conserves_each_phase_and_nothing_crosses_walls_or_gate() {
    let mut case = DamBreakBed::study(0.015);
    case.dx = 0.015 / 2.0;
    let (r, violation, s, mass0) = run_checked::<Newtonian>(&case, false, 0.4);
    r.unwrap();
    assert_eq!(violation, None);
    let g = s.phase_gauges();
    // Each phase keeps its mass exactly (no particle changes phase or is lost).
    assert_eq!(g[0].mass, mass0[0]);
    assert_eq!(g[1].mass, mass0[1]);
    // The water has left the reservoir and runs over the bed.
    println!(
        "PEO bed, dx = {} m: water front {:.3} m past the gate at 0.4 s; {}",
        case.dx,
        g[0].front_x - case.gate_face(),
        s.summary()
    );
    assert!(g[0].front_x - case.gate_face() > 0.2);
}

#[test]
fn density_ratio_2_5_sediment_bed_is_stable_with_mls() {
    let mut case = DamBreakBed::study(0.015);
    case.dx = 0.015 / 2.0;
    case.bed = BedKind::Sediment {
        density: 2500.0,
        yield_stress: 5.0,
        viscosity: 0.1,
        alpha: 1000.0,
    };
    let (r, violation, s, mass0) = run_checked::<Bingham>(&case, true, 0.4);
    r.unwrap();
    assert_eq!(violation, None);
    assert_eq!(s.phase_gauges()[1].mass, mass0[1]);
    let fs = s.filter_stats();
    println!("ratio 2.5 with MLS: stable to 0.4 s, filter ran {} times ({} MLS updates, {} Shepard fallbacks); {}", fs.applications, fs.filtered, fs.fallbacks, s.summary());
    assert!(fs.applications > 10 && fs.filtered > fs.fallbacks);
    // Without MLS: recorded, not required (the study found it unstable).
    let (r, violation, s, _) = run_checked::<Bingham>(&case, false, 0.4);
    match r {
        Ok(()) => println!(
            "ratio 2.5 without MLS: completed 0.4 s ({} steps), wall violation: {violation:?}",
            s.steps()
        ),
        Err(e) => println!("ratio 2.5 without MLS: stopped with the documented error: {e}"),
    }
}

#[test]
fn gate_lifted_fast_at_5_m_per_s_holds_the_water() {
    let mut case = DamBreakBed::study(0.015);
    case.dx = 0.015 / 2.0;
    case.gate_speed = 5.0;
    let (r, violation, s, mass0) = run_checked::<Newtonian>(&case, false, 0.2);
    r.unwrap();
    assert_eq!(violation, None);
    assert_eq!(s.phase_gauges()[0].mass, mass0[0]);
    println!("gate at 5 m/s: no penetration to 0.2 s; {}", s.summary());
}
