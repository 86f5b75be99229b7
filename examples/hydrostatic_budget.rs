//! Error budget of the hydrostatic tank (docs/accuracy.md): the bottom-row
//! pressure against ρ0 g (H − Δx/2) over time, with each suspect switched
//! off or measured in turn.
//!
//! `cargo run --release --example hydrostatic_budget -- --n 40 --t-end 2 [--mdbc] [--delta 0] [--av 0.02] [--linear-delta] [--kgc [--kgc-lo 0.55 --kgc-hi 0.85]]`
//!
//! `--kgc`: the kernel-gradient-corrected pressure term
//! (`GradientCorrection`, thresholds `--kgc-lo`, `--kgc-hi`).

use clap::Parser;
use nalgebra::Vector2;
use sph::cli::{non_negative, positive, positive_count};
use sph::core::{
    BoundaryModel, DiffusionHydrostatic, GradientCorrection, Material, ParticleMass, SceneBuilder,
    Slip, Solver, SolverConfig,
};
use sph::eos::Tait;
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::Newtonian;
use sph::scenes::{HydrostaticTank, G};

#[derive(Parser)]
struct Args {
    /// Particles over the depth.
    #[arg(long, default_value_t = 40, value_parser = positive_count)]
    n: usize,
    /// End time (s).
    #[arg(long, default_value_t = 2.0, value_parser = positive)]
    t_end: f64,
    /// δ-SPH coefficient (0: off).
    #[arg(long, default_value_t = 0.1, value_parser = non_negative)]
    delta: f64,
    /// Artificial viscosity α.
    #[arg(long, default_value_t = 0.02, value_parser = non_negative)]
    av: f64,
    /// mDBC walls (no-slip) instead of DBC.
    #[arg(long)]
    mdbc: bool,
    /// δ-SPH's linear hydrostatic part instead of the local one.
    #[arg(long)]
    linear_delta: bool,
    /// Worker threads.
    #[arg(long, default_value_t = 1, value_parser = positive_count)]
    threads: usize,
    /// The kernel-gradient-corrected pressure term.
    #[arg(long)]
    kgc: bool,
    /// KGC's lower threshold.
    #[arg(long, default_value_t = GradientCorrection::DEFAULT.lambda_identity, value_parser = positive)]
    kgc_lo: f64,
    /// KGC's upper threshold.
    #[arg(long, default_value_t = GradientCorrection::DEFAULT.lambda_full, value_parser = positive)]
    kgc_hi: f64,
    /// Speed of sound over √(g H).
    #[arg(long, default_value_t = 10.0, value_parser = positive)]
    c: f64,
    /// Rest masses ρ0 Δx² instead of the tiled ones.
    #[arg(long)]
    rest: bool,
    /// Smoothing length over Δx.
    #[arg(long, default_value_t = 1.5, value_parser = positive)]
    h: f64,
    /// Print the bottom pressure's time series.
    #[arg(long)]
    series: bool,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let n = args.n;
    let t_end = args.t_end;
    let delta = args.delta;
    let av = args.av;
    let tank = HydrostaticTank {
        dx: 0.2 / n as f64,
        depth: 0.2,
        width: 0.1,
    };
    let dx = tank.dx;
    let boundary = if args.mdbc {
        BoundaryModel::Mdbc { slip: Slip::NoSlip }
    } else {
        BoundaryModel::Dbc
    };
    let config = SolverConfig {
        artificial_viscosity: av,
        density_diffusion: (delta > 0.0).then_some(delta),
        boundary,
        diffusion_hydrostatic: if args.linear_delta {
            DiffusionHydrostatic::Linear
        } else {
            DiffusionHydrostatic::Local
        },
        threads: Some(args.threads),
        gradient_correction: args.kgc.then_some(GradientCorrection {
            lambda_identity: args.kgc_lo,
            lambda_full: args.kgc_hi,
        }),
        ..SolverConfig::default()
    };
    // Suspects: sound speed factor (Mach), h/Δx, particle mass from the
    // initial density (volumes that tile the lattice).
    let c0 = args.c * (G * tank.depth).sqrt();
    let m = 4.0 * dx;
    let top = 1.4 * tank.depth;
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-m, -m], [tank.width + m, top + m])?;
    let water = b.add_material(Material::new(
        "water",
        Tait::new(1000.0, c0)?,
        Newtonian::new(1e-3)?,
    ))?;
    b.fill_box("water", water, [0.0, 0.0], [tank.width, tank.depth])?;
    b.add_tank("tank", water, [0.0, 0.0], [tank.width, top], 3)?;
    if args.rest {
        b.particle_mass_rule(ParticleMass::Rest);
    }
    let scene = b.build()?;
    let mut s = Solver::new(scene, WendlandC2::new(args.h * dx)?, config)?;
    let probe = Vector2::new(0.05, 0.5 * dx);
    let mass: f64 = {
        let p = s.particles();
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.mass[i])
            .sum()
    };
    println!(
        "n {n} dx {dx} particles {} weight/width {:.2} Pa vs rho0 g H {:.2} Pa",
        s.particles().len(),
        mass * G / tank.width,
        1000.0 * G * tank.depth
    );
    let exact = {
        // Reference: the weight above the bottom row's centre.
        let p = s.particles();
        let above: f64 = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] > dx)
            .map(|i| p.mass[i])
            .sum();
        let row: f64 = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] < dx)
            .map(|i| p.mass[i])
            .sum();
        let exact = G * (above + 0.5 * row) / tank.width;
        println!(
            "weight above the bottom row: reference {exact:.2} Pa against {:.2}",
            1000.0 * G * (tank.depth - 0.5 * dx)
        );
        exact
    };
    // Series: probe error, mean pressure of the bottom row's central
    // particles, max speed, every 0.01 s.
    let mut next = 0.0;
    let mut windows = [(0.4, 0.5, 0.0, 0.0, 0usize), (1.6, 2.0, 0.0, 0.0, 0usize)];
    s.run_until(t_end, |s| {
        let t = s.time();
        let pp = s.pressure_at(&probe).unwrap_or(f64::NAN);
        let p = s.particles();
        let pr = s.pressure();
        let (mut rsum, mut rn, mut vmax, mut at) = (0.0, 0, 0.0f64, [0.0; 2]);
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                let v = p.velocity[i].norm();
                if v > vmax {
                    (vmax, at) = (v, [p.position[i][0], p.position[i][1]]);
                }
                let x = p.position[i];
                if x[1] < dx && (x[0] - 0.05).abs() < 0.25 * tank.width {
                    rsum += pr[i];
                    rn += 1;
                }
            }
        }
        let row = rsum / rn as f64;
        for w in windows.iter_mut() {
            if t >= w.0 && t <= w.1 {
                w.2 += pp;
                w.3 += row;
                w.4 += 1;
            }
        }
        if t >= next {
            next += 0.01;
            if args.series {
                println!(
                    "t {t:.3} probe {:+.3} % row {:+.3} % vmax {:.3} % at ({:.4}, {:.4}) m",
                    100.0 * (pp / exact - 1.0),
                    100.0 * (row / exact - 1.0),
                    100.0 * vmax / (G * tank.depth).sqrt(),
                    at[0],
                    at[1]
                );
            }
        }
    })?;
    for w in windows {
        if w.4 > 0 {
            println!(
                "window {}-{} s: probe {:+.3} %  bottom-row particles {:+.3} %",
                w.0,
                w.1,
                100.0 * (w.2 / w.4 as f64 / exact - 1.0),
                100.0 * (w.3 / w.4 as f64 / exact - 1.0)
            );
        }
    }
    // Rows from the floor up: mean height, pressure against ρ0 g (y_s − y)
    // with y_s the surface (top row + Δx/2), the first moment
    // M = Σ V_j (x_j − x_i) ⊗ ∇W_ij (should be −I) and the kernel sum.
    let p = s.particles();
    let pr = s.pressure();
    let k = s.kernel();
    let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_fluid()).collect();
    let top = fluid
        .iter()
        .filter(|&&i| (p.position[i][0] - 0.05).abs() < 0.25 * tank.width)
        .map(|&i| p.position[i][1])
        .fold(f64::MIN, f64::max);
    let ys = top + 0.5 * dx;
    println!("surface {ys:.5} m (initial {:.5})", tank.depth);
    println!("row  y/dx   p/ρ0g(ys−y)−1   Mxx    Myy    Mxy   ΣVW");
    let rows = (ys / dx).round() as usize;
    for r in 0..rows {
        let (mut y, mut pe, mut mxx, mut myy, mut mxy, mut sw, mut c) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for &i in &fluid {
            let xi = p.position[i];
            if (xi[1] / dx - 0.5 - r as f64).abs() >= 0.5
                || (xi[0] - 0.05).abs() > 0.25 * tank.width
            {
                continue;
            }
            let (mut a, mut b, mut e, mut w) = (0.0, 0.0, 0.0, 0.0);
            for j in 0..p.len() {
                let rij = xi - p.position[j];
                let d = rij.norm();
                if d < k.support_radius() {
                    let v = p.mass[j] / p.density[j];
                    w += v * k.w(d);
                    if d > 0.0 {
                        let gw = k.grad_w(&rij);
                        // (x_j − x_i) ⊗ ∇_i W_ij = −r_ij ⊗ ∇W
                        a -= v * rij[0] * gw[0];
                        b -= v * rij[1] * gw[1];
                        e -= v * rij[0] * gw[1];
                    }
                }
            }
            y += xi[1];
            pe += pr[i] / (1000.0 * G * (ys - xi[1])) - 1.0;
            mxx += a;
            myy += b;
            mxy += e;
            sw += w;
            c += 1.0;
        }
        if c > 0.0 {
            println!(
                "{r:3} {:6.2} {:+9.4} % {:+.4} {:+.4} {:+.4} {:.4}",
                y / c / dx,
                100.0 * pe / c,
                mxx / c,
                myy / c,
                mxy / c,
                sw / c
            );
        }
    }
    println!("{}", s.summary());
    Ok(())
}
