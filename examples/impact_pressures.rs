//! The impact-pressure study of `docs/accuracy.md` ("Impact pressures"):
//! one run of a case with one pressure term, its figures on one line.
//!
//! ```text
//! cargo run --release --example impact_pressures -- lobovsky 60 standard
//! cargo run --release --example impact_pressures -- lobovsky 60 riemann:3
//! cargo run --release --example impact_pressures -- martin 40 riemann:3
//! cargo run --release --example impact_pressures -- hydro 40 riemann:3
//! ```
//!
//! Cases (mDBC no-slip walls, Wendland C2 at h = 1.5 Δx, symplectic,
//! α = 0.02 and δ-SPH δ = 0.1 as the validation report, one thread):
//!
//! * `lobovsky N`: the Lobovsky et al. (2014) H = 0.3 m dam break at
//!   Δx = H/N, sensor 1 (far wall, 3 mm above the floor) read at its point
//!   (`wall_pressure_at`) and averaged over the sensor's face (five points
//!   over a diameter `D_s = 3.8 mm` centred on it, the face of the Kulite
//!   XTL-190 series): arrival, raw peak, 1 ms-average peak, impulse over
//!   `[arrival, arrival + 1 sqrt(H/g)]` (in ρgH and ρgH sqrt(H/g)), and the
//!   ringing, the RMS of `p − p̄₅` over the first 20 ms after arrival,
//!   `p̄₅` the centred 5 ms moving average (ρgH).
//! * `martin N`: Martin & Moyce (1952), a/N, the shifted front error (a).
//! * `hydro N`: the hydrostatic tank of depth 0.2 m at 0.2/N, the bottom
//!   row's pressure over the last fifth of 0.5 s against ρ0 g (H − Δx/2).
//!
//! Variants: `standard` (`PressureTerm::Standard`), `riemann:η`
//! (`PressureTerm::Riemann { eta: η }`), either followed by `,a=α` and/or
//! `,d=δ` (`d=0`: no δ-SPH), `,kgc` (the kernel-gradient-corrected
//! pressure term, `GradientCorrection::DEFAULT`) and `,f32`. Every line also gives the steps and
//! the solver's wall time per particle and step.

use sph::core::{
    BoundaryModel, GradientCorrection, Precision, PressureTerm, Slip, Solver, SolverConfig,
};
use sph::kernels::WendlandC2;
use sph::reference::{lobovsky_pressure, martin_moyce_error, Impact};
use sph::rheology::Newtonian;
use sph::scenes::{HydrostaticTank, Lobovsky, MartinMoyce, G};
use std::error::Error;

type BoxErr = Box<dyn Error>;

/// The sensor face's diameter, m.
const SENSOR_FACE: f64 = 3.8e-3;

fn config(variant: &str) -> Result<SolverConfig, BoxErr> {
    let mut c = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        boundary: BoundaryModel::Mdbc { slip: Slip::NoSlip },
        threads: Some(1),
        ..SolverConfig::default()
    };
    for part in variant.split(',') {
        if part == "standard" {
            c.pressure_term = PressureTerm::Standard;
        } else if let Some(eta) = part.strip_prefix("riemann:") {
            c.pressure_term = PressureTerm::Riemann { eta: eta.parse()? };
        } else if let Some(a) = part.strip_prefix("a=") {
            c.artificial_viscosity = a.parse()?;
        } else if let Some(d) = part.strip_prefix("d=") {
            let d: f64 = d.parse()?;
            c.density_diffusion = (d > 0.0).then_some(d);
        } else if part == "kgc" {
            c.gradient_correction = Some(GradientCorrection::DEFAULT);
        } else if part == "f32" {
            c.precision = Precision::F32;
        } else {
            return Err(format!("unknown variant part {part:?}").into());
        }
    }
    Ok(c)
}

/// Nanoseconds of solver wall time per particle and step.
fn cost<K: sph::kernels::Kernel<2>>(s: &Solver<K, sph::eos::Tait, Newtonian, 2>) -> f64 {
    1e9 * s.wall_time() / (s.particles().len() as f64 * s.steps() as f64)
}

/// RMS of `p − p̄` over `[t0, t0 + span]`, `p̄` the centred moving average
/// over `window` (trapezoidal, on the series' own samples).
fn ringing(series: &[(f64, f64)], t0: f64, span: f64, window: f64) -> f64 {
    let mut cum = vec![0.0];
    for w in series.windows(2) {
        cum.push(cum[cum.len() - 1] + 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0));
    }
    let t: Vec<f64> = series.iter().map(|s| s.0).collect();
    let integral = |x: f64| -> f64 {
        let k = t.partition_point(|&ti| ti <= x).clamp(1, t.len() - 1);
        let (t0, t1) = (t[k - 1], t[k]);
        let f = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let p = series[k - 1].1 + f * (series[k].1 - series[k - 1].1);
        cum[k - 1] + 0.5 * (series[k - 1].1 + p) * (x - t0)
    };
    let (mut sum, mut n) = (0.0, 0usize);
    for &(ti, pi) in series {
        if ti >= t0 && ti <= t0 + span {
            let avg = (integral(ti + 0.5 * window) - integral(ti - 0.5 * window)) / window;
            sum += (pi - avg).powi(2);
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

fn lobovsky(n: usize, variant: &str) -> Result<(), BoxErr> {
    let h = Lobovsky::H;
    let ts = (G / h).sqrt();
    let pscale = 1000.0 * G * h;
    let case = Lobovsky { dx: h / n as f64 };
    let mut s = Solver::new(
        case.build::<Newtonian>()?,
        WendlandC2::new(1.5 * case.dx)?,
        config(variant)?,
    )?;
    let [x, y] = Lobovsky::sensor(0);
    let face: Vec<nalgebra::Vector2<f64>> = (0..5)
        .map(|k| nalgebra::Vector2::new(x, y + SENSOR_FACE * (k as f64 - 2.0) / 4.0))
        .collect();
    let (mut point, mut area) = (Vec::new(), Vec::new());
    s.run_until(4.0 / ts, |s| {
        let t = s.time() * ts;
        point.push((t, s.wall_pressure_at(&face[2]).unwrap_or(0.0) / pscale));
        let mean = face
            .iter()
            .map(|q| s.wall_pressure_at(q).unwrap_or(0.0))
            .sum::<f64>()
            / face.len() as f64;
        area.push((t, mean / pscale));
    })?;
    let avg = 1e-3 * ts;
    let exp = Impact::of(&lobovsky_pressure("1")?, avg).ok_or("no measured impact")?;
    for (name, series) in [("point", &point), ("face", &area)] {
        let Some(m) = Impact::of(series, avg) else {
            println!("lobovsky H/{n} {variant} {name}: no impact");
            continue;
        };
        let ring = ringing(series, m.arrival, 20e-3 * ts, 5e-3 * ts);
        println!(
            "lobovsky H/{n} {variant} {name}: arrival {:.3} raw {:.2} avg1ms {:.2} ({:+.0} %) impulse {:.3} ({:+.1} %) ringing {:.2} | steps {} particles {} {:.0} ns/particle/step",
            m.arrival,
            m.peak,
            m.averaged_peak,
            100.0 * (m.averaged_peak / exp.averaged_peak - 1.0),
            m.impulse,
            100.0 * (m.impulse / exp.impulse - 1.0),
            ring,
            s.steps(),
            s.particles().len(),
            cost(&s)
        );
    }
    Ok(())
}

fn martin(n: usize, variant: &str) -> Result<(), BoxErr> {
    let a = MartinMoyce::A;
    let mm = MartinMoyce {
        dx: a / n as f64,
        a,
    };
    let mut s = Solver::new(
        mm.build::<Newtonian>()?,
        WendlandC2::new(1.5 * mm.dx)?,
        config(variant)?,
    )?;
    let mut front = Vec::new();
    s.run_until(0.19, |s| {
        front.push((s.time(), s.phase_gauges()[0].front_x))
    })?;
    let (shifted, _) = martin_moyce_error(&front, a, G, 0.175)?;
    println!(
        "martin a/{n} {variant}: front error {shifted:.4} a | steps {} {:.0} ns/particle/step",
        s.steps(),
        cost(&s)
    );
    Ok(())
}

fn hydro(n: usize, variant: &str) -> Result<(), BoxErr> {
    let tank = HydrostaticTank {
        dx: 0.2 / n as f64,
        depth: 0.2,
        width: 0.1,
    };
    let mut s = Solver::new(
        tank.build::<Newtonian>()?,
        WendlandC2::new(1.5 * tank.dx)?,
        config(variant)?,
    )?;
    let probe = nalgebra::Vector2::new(0.05, 0.5 * tank.dx);
    let (mut sum, mut k, mut vmax) = (0.0, 0, 0.0f64);
    let t_end = 0.5;
    s.run_until(t_end, |s| {
        if s.time() >= 0.8 * t_end {
            sum += s.pressure_at(&probe).unwrap_or(f64::NAN);
            k += 1;
            let p = s.particles();
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    vmax = vmax.max(p.velocity[i].norm());
                }
            }
        }
    })?;
    let exact = 1000.0 * G * (tank.depth - 0.5 * tank.dx);
    println!(
        "hydro 0.2/{n} {variant}: bottom error {:+.2} % largest speed {:.2e} m/s | steps {} {:.0} ns/particle/step",
        100.0 * (sum / k as f64 / exact - 1.0),
        vmax,
        s.steps(),
        cost(&s)
    );
    Ok(())
}

fn main() -> Result<(), BoxErr> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [case, n, variant] = args.as_slice() else {
        return Err("usage: impact_pressures lobovsky|martin|hydro N VARIANT".into());
    };
    let n: usize = n.parse()?;
    match case.as_str() {
        "lobovsky" => lobovsky(n, variant),
        "martin" => martin(n, variant),
        "hydro" => hydro(n, variant),
        o => Err(format!("unknown case {o:?}").into()),
    }
}
