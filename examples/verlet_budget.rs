//! Error budget of the Verlet dam breaks (docs/long_runs.md, "Verlet: ..."):
//! DualSPHysics' 2-D dam break (1 m × 2 m column, 4 m × 3 m tank, Wendland
//! h = √2 Δx, c0 = 20 √(g H), α = 0.02, δ = 0.1, ρ0 Δx² masses) run step by
//! step with each suspect switchable, reporting the fluid density window
//! (min/max ρ, kg/m³), the first fluid particle outside 700–1300 kg/m³
//! (time, place, velocity, neighbours, distance to the nearest wall
//! particle), the removed particles, the surge front (time the front
//! reaches the far wall at x = 4 m) and the highest run-up.
//!
//! `cargo run --release --example verlet_budget -- --dx 0.02 --t-end 2 [--mdbc] [--layers 1]
//!  [--bed [--bed-depth 0.015] [--bed-layers 5]]
//!  [--euler 40] [--delta 0.1] [--alpha 0.02] [--cfl 0.2] [--f32] [--symplectic] [--limit 1]
//!  [--lo 0.5] [--hi 2.0] [--threads 1] [--shifting] [--speed-factor 10]`

use clap::Parser;
use sph::cli::{non_negative, positive, positive_count};
use sph::core::{
    BoundaryModel, Integrator, LeavePolicy, Material, ParticleMass, Precision, SceneBuilder,
    Shifting, Slip, Solver, SolverConfig,
};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::DamBreakBed;

#[derive(Parser)]
struct Args {
    /// Particle spacing (m).
    #[arg(long, default_value_t = 0.02, value_parser = positive)]
    dx: f64,
    /// End time (s).
    #[arg(long, default_value_t = 2.0, value_parser = positive)]
    t_end: f64,
    /// Wall layers.
    #[arg(long, default_value_t = 3, value_parser = positive_count)]
    layers: usize,
    /// Verlet's Euler step every this many steps.
    #[arg(long, default_value_t = 40, value_parser = positive_count)]
    euler: usize,
    /// δ-SPH coefficient (0: off).
    #[arg(long, default_value_t = 0.1, value_parser = non_negative)]
    delta: f64,
    /// Symplectic instead of Verlet.
    #[arg(long)]
    symplectic: bool,
    /// Courant number.
    #[arg(long, default_value_t = 0.2, value_parser = positive)]
    cfl: f64,
    /// Artificial viscosity α.
    #[arg(long, default_value_t = 0.02, value_parser = non_negative)]
    alpha: f64,
    /// mDBC walls (no-slip) instead of DBC.
    #[arg(long)]
    mdbc: bool,
    /// The f32 pair sweep.
    #[arg(long = "f32")]
    single: bool,
    /// Lower density limit over ρ0.
    #[arg(long, default_value_t = 0.5, value_parser = positive)]
    lo: f64,
    /// Upper density limit over ρ0.
    #[arg(long, default_value_t = 2.0, value_parser = positive)]
    hi: f64,
    /// Largest fraction of a phase's mass that may leave (%).
    #[arg(long, default_value_t = 1.0, value_parser = non_negative)]
    limit: f64,
    /// Fickian particle shifting.
    #[arg(long)]
    shifting: bool,
    /// Worker threads.
    #[arg(long, default_value_t = 1, value_parser = positive_count)]
    threads: usize,
    /// The time step's flow-speed floor k (0: off).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    speed_factor: f64,
    /// The wet-bed dam break instead.
    #[arg(long)]
    bed: bool,
    /// Bed depth (m).
    #[arg(long, default_value_t = 0.015, value_parser = positive)]
    bed_depth: f64,
    /// Particle layers over the bed depth.
    #[arg(long, default_value_t = 5.0, value_parser = positive)]
    bed_layers: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let (a, height, tank, tank_height, g): (f64, f64, f64, f64, f64) = (1.0, 2.0, 4.0, 3.0, 9.81);
    let dx = args.dx;
    let t_end = args.t_end;
    let layers = args.layers;
    let euler = args.euler;
    let delta = args.delta;
    let c0 = 20.0 * (g * height).sqrt();
    let config = SolverConfig {
        integrator: if args.symplectic {
            Integrator::Symplectic
        } else {
            Integrator::Verlet {
                euler_interval: euler,
            }
        },
        cfl: args.cfl,
        artificial_viscosity: args.alpha,
        density_diffusion: (delta > 0.0).then_some(delta),
        boundary: if args.mdbc {
            BoundaryModel::Mdbc { slip: Slip::NoSlip }
        } else {
            BoundaryModel::Dbc
        },
        precision: if args.single {
            Precision::F32
        } else {
            Precision::F64
        },
        density_limits: (args.lo, args.hi),
        leave_domain: LeavePolicy::Remove {
            max_removed_fraction: args.limit,
        },
        shifting: args.shifting.then_some(Shifting::DEFAULT),
        threads: Some(args.threads),
        time_step_speed_factor: (args.speed_factor > 0.0).then_some(args.speed_factor),
        ..SolverConfig::default()
    };
    let bed = args.bed;
    let (scene, h, tank) = if bed {
        // The `dam_break_bed` case (scenes/dam_break_bed.toml): 15 mm PEO
        // layer of `--bed-layers` particle layers.
        let depth = args.bed_depth;
        let mut case = DamBreakBed::study(depth);
        case.dx = depth / args.bed_layers;
        (
            case.build::<Newtonian>()?,
            1.5 * case.dx,
            case.tank_length(),
        )
    } else {
        let m = (layers as f64 + 1.0) * dx;
        let mut b =
            SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [tank + m, tank_height + m])?;
        let water = b.add_material(Material::new(
            "water",
            Tait::new(1000.0, c0)?,
            Newtonian::new(0.0)?,
        ))?;
        b.fill_box("water column", water, [0.0, 0.0], [a, height])?;
        b.add_tank("tank", water, [0.0, 0.0], [tank, tank_height], layers)?;
        b.particle_mass_rule(ParticleMass::Rest);
        (b.build()?, 2f64.sqrt() * dx, tank)
    };
    let dx = scene.particle_spacing;
    let mut s = Solver::new(scene, WendlandC2::new(h)?, config)?;
    let (lo_w, hi_w) = (700.0, 1300.0);
    let (mut rmin, mut rmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut first_out: Option<String> = None;
    let mut outside_ever = std::collections::BTreeSet::new();
    // The surge front's arrival at x = 2, 3 m and at the far wall's
    // wall less one spacing (x = 4 m − Δx).
    let marks = [2.0, 3.0, tank - dx];
    let mut surge = [f64::NAN; 3];
    let (mut runup, mut runup_t) = (0.0f64, 0.0);
    let mut next_report = 0.0;
    println!(
        "dx {dx} layers {layers} {:?} {:?} delta {delta} particles {}",
        s.config().integrator,
        s.config().boundary,
        s.particles().len()
    );
    let result = s.run_until(t_end, |s| {
        let p = s.particles();
        let (mut smin, mut smax, mut imin) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for i in (0..p.len()).filter(|&i| p.kind[i].is_fluid()) {
            let r = p.density[i];
            if r < smin {
                (smin, imin) = (r, i);
            }
            smax = smax.max(r);
            if !(lo_w..=hi_w).contains(&r) {
                outside_ever.insert(p.id[i]);
                if first_out.is_none() {
                    let x = p.position[i];
                    let wall = (0..p.len())
                        .filter(|&w| !p.kind[w].is_fluid())
                        .map(|w| (p.position[w] - x).norm())
                        .fold(f64::INFINITY, f64::min);
                    first_out = Some(format!(
                        "first outside 700-1300: id {} t {:.4} step {} x ({:.3}, {:.3}) v ({:.2}, {:.2}) rho {:.1} neighbours {} nearest wall {:.3} dx",
                        p.id[i], s.time(), s.steps(), x[0], x[1], p.velocity[i][0], p.velocity[i][1],
                        r, s.rates()[i].neighbours, wall / dx
                    ));
                    println!("{}", first_out.as_ref().unwrap());
                }
            }
        }
        rmin = rmin.min(smin);
        rmax = rmax.max(smax);
        if s.steps() % 10 != 0 && s.time() < next_report {
            return;
        }
        let gz = s.phase_gauges()[0];
        for (k, &xk) in marks.iter().enumerate() {
            if surge[k].is_nan() && gz.front_x >= xk {
                surge[k] = s.time();
            }
        }
        if gz.max_height > runup {
            (runup, runup_t) = (gz.max_height, s.time());
        }
        if s.time() >= next_report {
            let x = p.position[imin];
            println!(
                "t {:.3} step {} dt {:.2e} rho [{:.1} at ({:.2},{:.2}), {:.1}] removed {} front {:.3} top {:.3}",
                s.time(), s.steps(), s.time_step_limits().dt, smin, x[0], x[1], smax,
                s.removed().total_count(), gz.front_x, gz.max_height
            );
            next_report += 0.05;
        }
    });
    let sm = s.summary();
    println!(
        "end: {} t {:.4} steps {} wall {:.1} s, fluid rho min {rmin:.1} max {rmax:.1}, particles ever outside 700-1300: {}, removed {} ({:.3} %), surge front at x = 2, 3, 4 m − Δx: t = {:.3}, {:.3}, {:.3} s (t sqrt(g/a) = {:.2}, {:.2}, {:.2}), highest run-up {runup:.3} m at t = {runup_t:.3} s",
        match &result { Ok(()) => "ok".to_string(), Err(e) => format!("{e}") },
        s.time(), sm.steps, sm.wall_time, outside_ever.len(), sm.removed_particles,
        100.0 * sm.removed_share, surge[0], surge[1], surge[2],
        surge[0] * (g / a).sqrt(), surge[1] * (g / a).sqrt(), surge[2] * (g / a).sqrt()
    );
    Ok(())
}
