//! The validation report: every scene with a reference at three
//! resolutions, plus the option variants that cost or buy accuracy.
//! Writes `<out>/validation.md`, `<out>/validation.csv` and one log–log PNG
//! (error against wall time) per case.
//!
//! ```text
//! cargo run --release --example validate              # full report into docs/
//! cargo run --release --example validate -- --quick   # coarse smoke run into out/validate
//! ```

use nalgebra::Vector2;
use sph::cli::{ExampleArgs, OptSpec};
use sph::core::{BoundaryModel, Integrator, Mls, Scene, Slip, Solver, SolverConfig};
use sph::eos::Tait;
use sph::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::reference::{lobovsky_pressure, martin_moyce_error, Impact, Stoker};
use sph::rheology::{Bingham, Newtonian, Rheology};
use sph::scenes::{
    BinghamColumn, Channel, ChannelDrive, DamBreakBed, HydrostaticTank, Lobovsky, MartinMoyce,
    TwoLayerTank, G,
};
use std::f64::consts::PI;
use std::fmt::Write as _;

type BoxErr = Box<dyn std::error::Error>;

/// One run of the report.
#[derive(Debug, Clone)]
struct Row {
    case: &'static str,
    variant: String,
    /// Resolution label and the spacing it means (m).
    resolution: String,
    dx: f64,
    particles: usize,
    steps: u64,
    wall: f64,
    ns: f64,
    error: f64,
    /// The Martin & Moyce front `(t, x)` (empty for other cases).
    front: Vec<(f64, f64)>,
    /// The Martin & Moyce floor gap at the end, in Δx (NaN for others).
    gap: f64,
}

struct Case {
    name: &'static str,
    definition: &'static str,
    rows: Vec<Row>,
}

fn row<K: Kernel<2>, R: Rheology>(
    case: &'static str,
    variant: &str,
    resolution: String,
    s: &Solver<K, Tait, R, 2>,
    error: f64,
) -> Row {
    let m = s.summary();
    println!("  {case} [{variant}] {resolution}: error {error:.4e}; {m}");
    Row {
        case,
        variant: variant.to_string(),
        resolution,
        dx: s.particle_spacing(),
        particles: m.particles,
        steps: m.steps,
        wall: m.wall_time,
        ns: m.ns_per_particle_step(),
        error,
        front: Vec::new(),
        gap: f64::NAN,
    }
}

fn mdbc() -> BoundaryModel {
    BoundaryModel::Mdbc { slip: Slip::NoSlip }
}

fn config() -> SolverConfig {
    SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    }
}

fn hydrostatic(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let t_end = if quick { 0.2 } else { 0.5 };
    for (boundary, variant) in [
        (BoundaryModel::Dbc, "wendland, δ-SPH, symplectic"),
        (mdbc(), "wendland, δ-SPH, symplectic, mDBC"),
    ] {
        for n in if quick {
            vec![10, 20]
        } else {
            vec![20, 40, 80]
        } {
            let tank = HydrostaticTank {
                dx: 0.2 / n as f64,
                depth: 0.2,
                width: 0.1,
            };
            let mut s = Solver::new(
                tank.build::<Newtonian>()?,
                WendlandC2::new(1.5 * tank.dx)?,
                SolverConfig {
                    boundary,
                    ..config()
                },
            )?;
            let probe = Vector2::new(0.05, 0.5 * tank.dx);
            let floor = Vector2::new(0.05, 0.0);
            let (mut sum, mut fsum, mut gap, mut k) = (0.0, 0.0, 0.0, 0);
            let mut vmax = 0.0f64;
            s.run_until(t_end, |s| {
                if s.time() >= 0.8 * t_end {
                    sum += s.pressure_at(&probe).unwrap_or(f64::NAN);
                    fsum += s.wall_pressure_at(&floor).unwrap_or(f64::NAN);
                    let p = s.particles();
                    let (mut low, mut v) = (f64::INFINITY, 0.0f64);
                    for i in 0..p.len() {
                        if p.kind[i].is_fluid() {
                            low = low.min(p.position[i][1]);
                            v = v.max(p.velocity[i].norm());
                        }
                    }
                    gap += low;
                    vmax = vmax.max(v);
                    k += 1;
                }
            })?;
            let exact = 1000.0 * G * (tank.depth - 0.5 * tank.dx);
            let floor_exact = 1000.0 * G * tank.depth;
            let _ = writeln!(
                notes,
                "- Hydrostatic tank, {n} over depth, {variant}: gap (lowest fluid particle above the floor face, mean over the last 20 %) {:.2} Δx; floor sensor {:+.2} % of ρ0 g H; largest speed over the last 20 % {:.2} % of sqrt(gH).",
                gap / k as f64 / tank.dx,
                100.0 * (fsum / k as f64 / floor_exact - 1.0),
                100.0 * vmax / (G * tank.depth).sqrt()
            );
            rows.push(row(
                "hydrostatic",
                variant,
                format!("{n} over depth"),
                &s,
                (sum / k as f64 / exact - 1.0).abs(),
            ));
        }
    }
    Ok(Case {
        name: "hydrostatic",
        definition: "|p − ρ0 g (H − Δx/2)| / ρ0 g (H − Δx/2) at the centre of the bottom row, mean over the last 20 % of the run (tank 0.1 m × 0.2 m of water)",
        rows,
    })
}

/// Row-averaged u(y) against `exact(y)`, L2 relative to `scale`.
fn channel_error<K: Kernel<2>, R: Rheology>(
    s: &Solver<K, Tait, R, 2>,
    ch: &Channel,
    exact: impl Fn(f64) -> f64,
    scale: f64,
) -> f64 {
    let p = s.particles();
    let dx = ch.dx();
    let mut sum = vec![0.0; ch.rows];
    let mut cnt = vec![0usize; ch.rows];
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            let r =
                ((p.position[i][1] / dx).floor() as isize).clamp(0, ch.rows as isize - 1) as usize;
            sum[r] += p.velocity[i][0];
            cnt[r] += 1;
        }
    }
    let e2: f64 = (0..ch.rows)
        .map(|r| (sum[r] / cnt[r] as f64 - exact((r as f64 + 0.5) * dx)).powi(2))
        .sum();
    (e2 / ch.rows as f64).sqrt() / scale
}

fn channel_config() -> SolverConfig {
    SolverConfig {
        artificial_viscosity: 0.0,
        ..SolverConfig::default()
    }
}

fn poiseuille(quick: bool) -> Result<Case, BoxErr> {
    let (l, nu, f) = (1e-3, 1e-6, 2e-4);
    let exact = |y: f64, t: f64| {
        let mut u = f / (2.0 * nu) * y * (l - y);
        for n in 0..200 {
            let k = (2 * n + 1) as f64;
            u -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
                * (k * PI * y / l).sin()
                * (-k * k * PI * PI * nu * t / (l * l)).exp();
        }
        u
    };
    let mut rows = Vec::new();
    for (boundary, variant) in [
        (BoundaryModel::Dbc, "newtonian"),
        (mdbc(), "newtonian, mDBC no-slip"),
    ] {
        for n in if quick {
            vec![10, 20]
        } else {
            vec![10, 20, 30]
        } {
            let ch = Channel::morris_poiseuille(n);
            let mut s = Solver::new(
                ch.build::<Newtonian>()?,
                WendlandC2::new(1.5 * ch.dx())?,
                SolverConfig {
                    boundary,
                    ..channel_config()
                },
            )?;
            s.run_until(1.0, |_| {})?;
            let e = channel_error(&s, &ch, |y| exact(y, 1.0), exact(0.5 * l, 1.0));
            rows.push(row("poiseuille", variant, format!("{n} across"), &s, e));
        }
    }
    Ok(Case { name: "poiseuille", definition: "L2 of the row-averaged u(y) against the Morris et al. (1997) series at t = 1 s (steady), relative to the centreline velocity", rows })
}

fn couette(quick: bool) -> Result<Case, BoxErr> {
    let (l, nu, v0, t) = (1e-3, 1e-6, 2.5e-5, 0.225);
    let exact = |y: f64| {
        let mut u = v0 * y / l;
        for n in 1..400 {
            let nf = n as f64;
            u += 2.0 * v0 / (nf * PI)
                * (-1f64).powi(n)
                * (nf * PI * y / l).sin()
                * (-nf * nf * PI * PI * nu * t / (l * l)).exp();
        }
        u
    };
    let mut rows = Vec::new();
    for n in if quick {
        vec![10, 20]
    } else {
        vec![10, 20, 30]
    } {
        let ch = Channel::morris_couette(n);
        let mut s = Solver::new(
            ch.build::<Newtonian>()?,
            WendlandC2::new(1.5 * ch.dx())?,
            channel_config(),
        )?;
        s.run_until(t, |_| {})?;
        let e = channel_error(&s, &ch, exact, v0);
        rows.push(row("couette", "newtonian", format!("{n} across"), &s, e));
    }
    Ok(Case { name: "couette", definition: "L2 of the row-averaged u(y) against the start-up series at t = 0.225 s, relative to the lid speed V0", rows })
}

fn bingham_poiseuille(quick: bool) -> Result<Case, BoxErr> {
    // The formulas of shared/validation/analytic_bingham_poiseuille.csv with
    // τ_y = 25 Pa, μ = 0.07 Pa·s and half the table's half-width (h = 5 mm,
    // G = 10 000 Pa/m, plug half-width 2.5 mm), so that the flow is steady
    // (diffusion time 4h²/(π²ν) = 0.2 s) well before t = 1 s.
    let (h, ty, mu, gdrive, rho) = (0.005, 25.0, 0.07, 10_000.0, 1452.0);
    let y0 = ty / gdrive;
    let exact = |y: f64| {
        let yc = (y - h).abs();
        if yc <= y0 {
            gdrive / (2.0 * mu) * (h - y0).powi(2)
        } else {
            gdrive / (2.0 * mu) * (h * h - yc * yc) - ty / mu * (h - yc)
        }
    };
    let alpha = 100.0;
    let mut rows = Vec::new();
    for n in if quick { vec![10] } else { vec![10, 14, 20] } {
        let ch = Channel {
            gap: 2.0 * h,
            rows: n,
            length_cells: 12,
            density: rho,
            viscosity: mu,
            bingham: Some((ty, alpha)),
            drive: ChannelDrive::BodyForce(gdrive / rho),
            sound_speed: 10.0,
        };
        let mut s = Solver::new(
            ch.build::<Bingham>()?,
            WendlandC2::new(1.5 * ch.dx())?,
            channel_config(),
        )?;
        s.run_until(1.0, |_| {})?;
        let e = channel_error(&s, &ch, exact, exact(h));
        rows.push(row(
            "bingham_poiseuille",
            "bingham α = 100",
            format!("{n} across"),
            &s,
            e,
        ));
    }
    Ok(Case {
        name: "bingham_poiseuille",
        definition: "L2 of the row-averaged u(y) against the ideal Bingham profile (h = 5 mm, G = 10 000 Pa/m, plug half-width 2.5 mm) at t = 1 s, relative to the plug velocity; α = 100 (the viscous step of α = 1000 makes the fine runs 10× longer), so a plug-edge error of order 1/α is expected",
        rows,
    })
}

fn martin_moyce_run<K: Kernel<2>>(
    variant: &str,
    res: String,
    scene: Scene<2, Tait, Newtonian>,
    kernel: K,
    cfg: SolverConfig,
    mls: bool,
) -> Result<(Row, f64), BoxErr> {
    let mut s = Solver::new(scene, kernel, cfg)?;
    if mls {
        s = s.with_density_filter(Box::new(Mls::new(30)?));
    }
    let mut front = Vec::new();
    s.run_until(0.19, |s| {
        front.push((s.time(), s.phase_gauges()[0].front_x))
    })?;
    let (shifted, _) = martin_moyce_error(&front, MartinMoyce::A, G, 0.175)?;
    let (unshifted, _) = martin_moyce_error(&front, MartinMoyce::A, G, 0.0)?;
    let mut r = row("martin_moyce", variant, res, &s, shifted);
    r.front = front;
    r.gap = floor_gap(&s, 0.0, 3.0 * MartinMoyce::A);
    Ok((r, unshifted))
}

/// The gap of a flow over the floor (face at y = 0): the height of the
/// lowest fluid particle in each Δx-wide column over `[x0, x1]`, averaged
/// over the columns that hold fluid, in Δx.
fn floor_gap<K: Kernel<2>, R: Rheology>(s: &Solver<K, Tait, R, 2>, x0: f64, x1: f64) -> f64 {
    let dx = s.particle_spacing();
    let n = ((x1 - x0) / dx).ceil() as usize;
    let mut low = vec![f64::INFINITY; n];
    let p = s.particles();
    for i in 0..p.len() {
        let x = p.position[i];
        if p.kind[i].is_fluid() && x[0] >= x0 && x[0] < x1 {
            let c = (((x[0] - x0) / dx) as usize).min(n - 1);
            low[c] = low[c].min(x[1]);
        }
    }
    let wet: Vec<f64> = low.into_iter().filter(|v| v.is_finite()).collect();
    wet.iter().sum::<f64>() / wet.len().max(1) as f64 / dx
}

/// Self-convergence of the Martin & Moyce front: the mean |Z_coarse −
/// Z_fine| between two successive resolutions of one variant at the times
/// of the table's points, in a.
fn front_difference(coarse: &Row, fine: &Row) -> Option<f64> {
    let a = MartinMoyce::A;
    let scale = (2.0 * G / a).sqrt();
    let table = sph::reference::martin_moyce_surge().ok()?;
    let at = |r: &Row, t: f64| {
        let ts: Vec<f64> = r.front.iter().map(|p| p.0 * scale + 0.175).collect();
        let zs: Vec<f64> = r.front.iter().map(|p| p.1 / a).collect();
        sph::reference::interpolate(&ts, &zs, t)
    };
    let d: Vec<f64> = table
        .iter()
        .filter_map(|&(t, _)| Some((at(coarse, t)? - at(fine, t)?).abs()))
        .collect();
    (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
}

fn martin_moyce(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let a = MartinMoyce::A;
    let mut rows = Vec::new();
    let base = config();
    for n in if quick {
        vec![10, 20]
    } else {
        vec![10, 20, 40]
    } {
        let mm = MartinMoyce {
            dx: a / n as f64,
            a,
        };
        let (r, un) = martin_moyce_run(
            "wendland, δ-SPH, symplectic",
            format!("a/{n}"),
            mm.build()?,
            WendlandC2::new(1.5 * mm.dx)?,
            base.clone(),
            false,
        )?;
        let _ = writeln!(
            notes,
            "- Martin & Moyce a/{n}: {:.3} a shifted, {un:.3} a unshifted; floor gap at 0.19 s {:.2} Δx.",
            r.error, r.gap
        );
        rows.push(r);
    }
    if !quick {
        let mm = MartinMoyce { dx: a / 80.0, a };
        let (r, un) = martin_moyce_run(
            "wendland, δ-SPH, symplectic",
            "a/80".into(),
            mm.build()?,
            WendlandC2::new(1.5 * mm.dx)?,
            base.clone(),
            false,
        )?;
        let _ = writeln!(
            notes,
            "- Martin & Moyce a/80: {:.3} a shifted, {un:.3} a unshifted; floor gap at 0.19 s {:.2} Δx.",
            r.error, r.gap
        );
        rows.push(r);
    }
    for n in if quick {
        vec![10, 20]
    } else {
        vec![10, 20, 40, 80]
    } {
        let mm = MartinMoyce {
            dx: a / n as f64,
            a,
        };
        let variant = "wendland, δ-SPH, symplectic, mDBC";
        let (r, un) = martin_moyce_run(
            variant,
            format!("a/{n}"),
            mm.build()?,
            WendlandC2::new(1.5 * mm.dx)?,
            SolverConfig {
                boundary: mdbc(),
                ..base.clone()
            },
            false,
        )?;
        let _ = writeln!(
            notes,
            "- Martin & Moyce a/{n}, {variant}: {:.3} a shifted, {un:.3} a unshifted; floor gap at 0.19 s {:.2} Δx.",
            r.error, r.gap
        );
        rows.push(r);
    }
    // Self-convergence: successive resolutions of each series.
    for variant in [
        "wendland, δ-SPH, symplectic",
        "wendland, δ-SPH, symplectic, mDBC",
    ] {
        let series: Vec<&Row> = rows.iter().filter(|r| r.variant == variant).collect();
        let diffs: Vec<String> = series
            .windows(2)
            .filter_map(|w| {
                front_difference(w[0], w[1])
                    .map(|d| format!("{}–{}: {d:.3} a", w[0].resolution, w[1].resolution))
            })
            .collect();
        let _ = writeln!(
            notes,
            "- Martin & Moyce self-convergence, {variant} (mean |Z_coarse − Z_fine| at the table's times): {}.",
            diffs.join(", ")
        );
    }
    let n = 20;
    let mm = MartinMoyce {
        dx: a / n as f64,
        a,
    };
    let res = format!("a/{n}");
    let variants: Vec<(&str, SolverConfig, bool, bool)> = vec![
        ("cubic, δ-SPH, symplectic", base.clone(), false, true),
        (
            "wendland, MLS/30, symplectic",
            SolverConfig {
                density_diffusion: None,
                ..base.clone()
            },
            true,
            false,
        ),
        (
            "wendland, no density treatment, symplectic",
            SolverConfig {
                density_diffusion: None,
                ..base.clone()
            },
            false,
            false,
        ),
        (
            "wendland, δ-SPH, verlet",
            SolverConfig {
                integrator: Integrator::Verlet { euler_interval: 40 },
                ..base.clone()
            },
            false,
            false,
        ),
    ];
    if !quick {
        for (v, cfg, mls, cubic) in variants {
            let (r, un) = if cubic {
                martin_moyce_run(
                    v,
                    res.clone(),
                    mm.build()?,
                    CubicSpline::new(1.5 * mm.dx)?,
                    cfg,
                    mls,
                )?
            } else {
                martin_moyce_run(
                    v,
                    res.clone(),
                    mm.build()?,
                    WendlandC2::new(1.5 * mm.dx)?,
                    cfg,
                    mls,
                )?
            };
            let _ = writeln!(
                notes,
                "- Martin & Moyce a/{n}, {v}: {:.3} a shifted, {un:.3} a unshifted.",
                r.error
            );
            rows.push(r);
        }
    }
    Ok(Case {
        name: "martin_moyce",
        definition: "mean |Z_sim − Z| (Z = x_front/a) over the 15 points of Martin & Moyce (1952) Table 2, simulated T = t sqrt(2g/a) shifted by +0.175 for the gate release (unshifted figures in the notes)",
        rows,
    })
}

fn stoker(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let instants = [0.3, 0.4, 0.5, 0.6];
    let runs: Vec<(usize, bool, bool)> = if quick {
        vec![(2, false, false), (2, false, true)]
    } else {
        vec![
            (2, false, false),
            (3, false, false),
            (5, false, false),
            (5, true, false),
            (2, false, true),
            (3, false, true),
            (5, false, true),
            (5, true, true),
        ]
    };
    for (layers, verlet, with_mdbc) in runs {
        let mut case = DamBreakBed::study(0.018);
        case.dx = 0.018 / layers as f64;
        let st = Stoker::new(case.water_depth, case.bed_depth, G)?;
        let thr = 0.5 * (case.bed_depth + st.hm);
        let mut cfg = if verlet {
            SolverConfig {
                integrator: Integrator::Verlet { euler_interval: 40 },
                ..config()
            }
        } else {
            config()
        };
        if with_mdbc {
            cfg.boundary = mdbc();
        }
        let variant = match (verlet, with_mdbc) {
            (true, false) => "PEO layer 0.018 m, verlet",
            (false, false) => "PEO layer 0.018 m, symplectic",
            (true, true) => "PEO layer 0.018 m, verlet, mDBC",
            (false, true) => "PEO layer 0.018 m, symplectic, mDBC",
        };
        let mut s = Solver::new(
            case.build::<Newtonian>()?,
            WendlandC2::new(1.5 * case.dx)?,
            cfg,
        )?;
        let (mut k, mut err) = (0, 0.0);
        let gate = case.gate_face();
        let l = case.tank_length();
        let result = s.run_until(*instants.last().unwrap_or(&0.6), |s| {
            while k < instants.len() && s.time() + 1e-12 >= instants[k] {
                let mut x = l;
                while x > gate
                    && s.level_at(x).partial_cmp(&thr) != Some(std::cmp::Ordering::Greater)
                {
                    x -= 0.5 * case.dx;
                }
                err += ((x - gate) - st.front(instants[k])).abs() / st.front(instants[k]);
                k += 1;
            }
        });
        if let Err(e) = result {
            let _ = writeln!(
                notes,
                "- Stoker wet bed, {layers} layers, {variant}: the run stopped: {e}"
            );
            continue;
        }
        rows.push(row(
            "stoker_wet_bed",
            variant,
            format!("{layers} layers in the bed"),
            &s,
            err / instants.len() as f64,
        ));
    }
    Ok(Case {
        name: "stoker_wet_bed",
        definition: "mean |x_bore − S t| / (S t) at t = 0.3, 0.4, 0.5, 0.6 s (after the gate has cleared), x_bore where the surface first exceeds (h1 + h_m)/2, against Stoker for h0 = 0.15 m, h1 = 0.018 m",
        rows,
    })
}

/// The Lobovsky et al. (2014) dam break: sensor 1 (3 mm above the floor on
/// the far wall), first impact against the experiment, both wall models;
/// a plot of the simulated series at the finest resolution against the
/// measured one.
fn lobovsky(quick: bool, notes: &mut String, out: &std::path::Path) -> Result<Case, BoxErr> {
    let h = Lobovsky::H;
    let ts = (G / h).sqrt();
    let pscale = 1000.0 * G * h;
    let exp = lobovsky_pressure("1")?;
    // Peaks also of the series averaged over 1 ms.
    let avg = 1e-3 * ts;
    let e = Impact::of(&exp, avg).ok_or("the experimental series has no impact")?;
    let _ = writeln!(
        notes,
        "- Lobovsky sensor 1, experiment: arrival t* = {:.3}, first-impact peak {:.3} ρgH ({:.0} Pa) at t* = {:.3} ({:.4} s), 1 ms average peak {:.3} ρgH at t* = {:.3}, impulse {:.3} ρgH·sqrt(H/g) ({:.1} Pa·s).",
        e.arrival,
        e.peak,
        e.peak * pscale,
        e.peak_time,
        e.peak_time / ts,
        e.averaged_peak,
        e.averaged_peak_time,
        e.impulse,
        e.impulse * pscale / ts
    );
    let t_end = if quick { 0.5 } else { 4.0 / ts };
    let mut rows = Vec::new();
    let mut plotted: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let ns: Vec<usize> = if quick { vec![10] } else { vec![15, 30, 60] };
    for (boundary, variant) in [
        (BoundaryModel::Dbc, "wendland, δ-SPH, symplectic"),
        (mdbc(), "wendland, δ-SPH, symplectic, mDBC"),
    ] {
        for &n in &ns {
            let case = Lobovsky { dx: h / n as f64 };
            let mut s = Solver::new(
                case.build::<Newtonian>()?,
                WendlandC2::new(1.5 * case.dx)?,
                SolverConfig {
                    boundary,
                    ..config()
                },
            )?;
            let sensor = Vector2::from(Lobovsky::sensor(0));
            let mut series = Vec::new();
            s.run_until(t_end, |s| {
                let p = s.wall_pressure_at(&sensor).unwrap_or(0.0);
                series.push((s.time() * ts, p / pscale));
            })?;
            let Some(m) = Impact::of(&series, avg) else {
                let _ = writeln!(
                    notes,
                    "- Lobovsky sensor 1, H/{n}, {variant}: no impact within the run."
                );
                continue;
            };
            let _ = writeln!(
                notes,
                "- Lobovsky sensor 1, H/{n}, {variant}: arrival t* = {:.3} (Δ {:+.3}), raw peak {:.2} ρgH at t* = {:.3}, 1 ms average peak {:.2} ρgH ({:+.0} % of the measured one) at t* = {:.3} (Δ {:+.3}), impulse {:.3} ({:+.1} %).",
                m.arrival,
                m.arrival - e.arrival,
                m.peak,
                m.peak_time,
                m.averaged_peak,
                100.0 * (m.averaged_peak / e.averaged_peak - 1.0),
                m.averaged_peak_time,
                m.averaged_peak_time - e.averaged_peak_time,
                m.impulse,
                100.0 * (m.impulse / e.impulse - 1.0)
            );
            rows.push(row(
                "lobovsky_sensor1",
                variant,
                format!("H/{n}"),
                &s,
                (m.impulse / e.impulse - 1.0).abs(),
            ));
            if n == *ns.last().unwrap_or(&n) {
                plotted.push((format!("{variant}, H/{n}"), series));
            }
        }
    }
    let window = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
        v.iter()
            .copied()
            .filter(|(t, _)| (1.5..=4.0).contains(t))
            .collect()
    };
    let exp_w = window(&exp);
    let mut series = vec![Series {
        name: "Lobovsky et al. (2014), sensor 1",
        points: &exp_w,
        style: SeriesStyle::Line,
        colour: None,
    }];
    let sims: Vec<(String, Vec<(f64, f64)>)> = plotted
        .iter()
        .map(|(n, v)| (n.clone(), window(v)))
        .collect();
    for (n, v) in &sims {
        series.push(Series {
            name: n,
            points: v,
            style: SeriesStyle::Line,
            colour: None,
        });
    }
    let popts = PlotOptions {
        width_px: 900,
        height_px: 600,
        title: "Lobovsky et al. (2014), sensor 1 (3 mm; y clipped to -3..8)".into(),
        x_label: "t sqrt(g/H)".into(),
        y_label: "p/(rho g H)".into(),
        log_x: false,
        log_y: false,
        x_range: Some((1.5, 4.0)),
        y_range: Some((-3.0, 8.0)),
    };
    let png = "validation_lobovsky_sensor1_series.png";
    match line_plot(&out.join(png), &popts, &series) {
        Ok(()) => {
            let _ = writeln!(notes, "- Lobovsky sensor 1 series: ![series]({png})");
        }
        Err(e) => eprintln!("plot {png}: {e}"),
    }
    Ok(Case {
        name: "lobovsky_sensor1",
        definition: "|J_sim − J_exp| / J_exp, J = ∫ p dt over the first impact (from the first p ≥ 0.1 ρgH for 1 sqrt(H/g)) at sensor 1 (far wall, 3 mm above the floor) of the Lobovsky et al. (2014) H = 0.3 m dam break; peaks and their times in the notes",
        rows,
    })
}

fn bingham_runout(quick: bool) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    for n in if quick { vec![10] } else { vec![10, 20, 30] } {
        let mut col = BinghamColumn::study(0.1, 0.1);
        col.dx = 0.1 / n as f64;
        col.tank_length = col.default_tank_length();
        let reference = col.arrested_runout();
        let mut s = Solver::new(
            col.build::<Bingham>()?,
            WendlandC2::new(1.5 * col.dx)?,
            config(),
        )?;
        s.run_until(if quick { 0.5 } else { 1.0 }, |_| {})?;
        let xf = s.phase_gauges()[0].front_x;
        rows.push(row(
            "bingham_runout",
            "kaolinite τ_y = 25 Pa, α = 1000",
            format!("H/{n}"),
            &s,
            ((xf - reference) / reference).abs(),
        ));
    }
    Ok(Case {
        name: "bingham_runout",
        definition: "|x_f − x_f,arrested| / x_f,arrested after 1 s for the 0.1 m × 0.1 m kaolinite column (ρ 1452, τ_y 25 Pa, μ 0.07 Pa·s), against the shallow-limit arrested slump of the same area — an order-of-magnitude reference for a column this tall",
        rows,
    })
}

/// Long mode of the stability suite: two-layer tanks at rest, with and
/// without MLS, for `steps` steps; a Markdown table.
fn stability(steps: usize) -> Result<String, BoxErr> {
    let mut md = String::from("| density ratio | density filter | outcome | max speed / sqrt(gH) | interface displacement / Δx | wall (s) |\n|---|---|---|---|---|---|\n");
    let dx = 0.005;
    for ratio in [1.0, 1.5, 2.5, 10.0] {
        for mls in [true, false] {
            let mut s = Solver::new(
                TwoLayerTank { dx, ratio }.build::<Newtonian>()?,
                WendlandC2::new(1.5 * dx)?,
                config(),
            )?;
            if mls {
                s = s.with_density_filter(Box::new(Mls::new(30)?));
            }
            let top = |s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>| {
                let p = s.particles();
                (0..p.len())
                    .filter(|&i| p.kind[i].is_fluid() && p.phase[i] == 1)
                    .map(|i| p.position[i][1])
                    .fold(f64::MIN, f64::max)
            };
            let top0 = top(&s);
            let (mut vmax, mut rise) = (0.0f64, 0.0f64);
            let mut outcome = format!("{steps} steps");
            for _ in 0..steps {
                if let Err(e) = s.step() {
                    outcome = format!("stopped: {e}");
                    break;
                }
                let p = s.particles();
                for i in 0..p.len() {
                    if p.kind[i].is_fluid() {
                        vmax = vmax.max(p.velocity[i].norm());
                    }
                }
                rise = rise.max((top(&s) - top0).abs());
            }
            let v = vmax / (G * 2.0 * TwoLayerTank::LAYER).sqrt();
            println!("  stability ratio {ratio} mls {mls}: {outcome}, max speed {v:.4}, interface {:.2} dx", rise / dx);
            md.push_str(&format!(
                "| {ratio} | {} | {outcome} | {:.2} % {} | {:.2} | {:.1} |\n",
                if mls {
                    "MLS / 30 steps"
                } else {
                    "none (δ-SPH only)"
                },
                100.0 * v,
                if v < 0.01 {
                    "(at rest)"
                } else {
                    "(**above 1 %**)"
                },
                rise / dx,
                s.wall_time()
            ));
        }
    }
    Ok(md)
}

/// Least-squares slope of log(error) against log(Δx) over the resolution series.
fn order(rows: &[&Row]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.error > 0.0)
        .map(|r| (r.dx.ln(), r.error.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("validate: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), BoxErr> {
    let opts = [OptSpec {
        name: "only",
        takes_value: true,
        help: "comma-separated case names to run",
    }];
    let args = ExampleArgs::from_env("validate", &opts)?;
    // Rayon's global pool, this thread in it, one core per worker; the
    // solvers below step on it (`threads` left unset in their config).
    sph::threads::init_global_pool(args.threads)?;
    let out = if args.quick || args.out.as_path() != std::path::Path::new("out/validate") {
        args.out.clone()
    } else {
        "docs".into()
    };
    std::fs::create_dir_all(&out)?;
    let only: Vec<String> = args
        .str_or("only", "")
        .split(',')
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    let want = |n: &str| only.is_empty() || only.iter().any(|o| o == n);
    let q = args.quick;
    let mut notes = String::new();
    let mut cases = Vec::new();
    let started = std::time::Instant::now();
    if want("hydrostatic") {
        cases.push(hydrostatic(q, &mut notes)?);
    }
    if want("poiseuille") {
        cases.push(poiseuille(q)?);
    }
    if want("couette") {
        cases.push(couette(q)?);
    }
    if want("bingham_poiseuille") {
        cases.push(bingham_poiseuille(q)?);
    }
    if want("martin_moyce") {
        cases.push(martin_moyce(q, &mut notes)?);
    }
    if want("stoker_wet_bed") {
        cases.push(stoker(q, &mut notes)?);
    }
    if want("lobovsky_sensor1") {
        cases.push(lobovsky(q, &mut notes, &out)?);
    }
    if want("bingham_runout") {
        cases.push(bingham_runout(q)?);
    }

    let mut csv = String::from(
        "case,variant,resolution,dx_m,particles,steps,wall_s,ns_per_particle_step,error\n",
    );
    let mut md = String::new();
    let _ = writeln!(md, "# Validation report\n");
    let _ = writeln!(
        md,
        "Generated by `cargo run --release --example validate{}` on this machine ({} threads; total {:.0} s). \
         Timings are wall-clock and noisy (compare ratios within one report). Every error is defined under its table; \
         the observed order is the least-squares slope of log(error) against log(Δx) over the resolution series \
         (positive = converging).\n",
        if q { " -- --quick" } else { "" },
        rayon::current_num_threads(),
        f64::NAN
    );
    for c in &cases {
        for r in &c.rows {
            let _ = writeln!(
                csv,
                "{},\"{}\",\"{}\",{:.6e},{},{},{:.3},{:.1},{:.6e}",
                r.case, r.variant, r.resolution, r.dx, r.particles, r.steps, r.wall, r.ns, r.error
            );
        }
        let series_rows: Vec<&Row> = c
            .rows
            .iter()
            .filter(|r| r.variant == c.rows[0].variant)
            .collect();
        let ord = order(&series_rows);
        let _ = writeln!(md, "## {}\n", c.name);
        let _ = writeln!(md, "| variant | resolution | particles | steps | wall (s) | ns/particle/step | error |\n|---|---|---|---|---|---|---|");
        for r in &c.rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} | {:.0} | {:.4} |",
                r.variant, r.resolution, r.particles, r.steps, r.wall, r.ns, r.error
            );
        }
        let _ = writeln!(md, "\nError: {}.\n", c.definition);
        let _ = writeln!(
            md,
            "Observed order over the resolution series: {}.\n",
            ord.map_or("n/a".into(), |o| format!("{o:.2}"))
        );
        // Every other variant with a resolution series of its own.
        let mut seen: Vec<&str> = vec![c.rows[0].variant.as_str()];
        for r in &c.rows {
            if seen.contains(&r.variant.as_str()) {
                continue;
            }
            seen.push(&r.variant);
            let same: Vec<&Row> = c.rows.iter().filter(|x| x.variant == r.variant).collect();
            if same.len() >= 2 {
                let _ = writeln!(
                    md,
                    "Observed order, {}: {}.\n",
                    r.variant,
                    order(&same).map_or("n/a".into(), |o| format!("{o:.2}"))
                );
            }
        }
        let pts: Vec<(f64, f64)> = series_rows.iter().map(|r| (r.wall, r.error)).collect();
        let others: Vec<(String, Vec<(f64, f64)>)> = c
            .rows
            .iter()
            .filter(|r| r.variant != c.rows[0].variant)
            .map(|r| (r.variant.clone(), vec![(r.wall, r.error)]))
            .collect();
        let main_name = format!(
            "{} (order {})",
            c.rows[0].variant,
            ord.map_or("n/a".into(), |o| format!("{o:.2}"))
        );
        let mut series = vec![Series {
            name: &main_name,
            points: &pts,
            style: SeriesStyle::LineMarkers,
            colour: None,
        }];
        for (n, p) in &others {
            series.push(Series {
                name: n,
                points: p,
                style: SeriesStyle::Markers,
                colour: None,
            });
        }
        let png = format!("validation_{}.png", c.name);
        let popts = PlotOptions {
            width_px: 900,
            height_px: 600,
            title: format!("{}: error against wall time", c.name),
            x_label: "wall time (s)".into(),
            y_label: "error".into(),
            log_x: true,
            log_y: true,
            x_range: None,
            y_range: None,
        };
        if let Err(e) = line_plot(&out.join(&png), &popts, &series) {
            eprintln!("plot {png}: {e}");
        } else {
            let _ = writeln!(md, "![{}]({png})\n", c.name);
        }
    }
    if want("stability") {
        let steps = if q { 2_000 } else { 30_000 };
        let table = stability(steps)?;
        let _ = writeln!(
            md,
            "## Stability, long mode: two-layer tanks at rest\n\nA heavy layer 0.05 m deep under 0.05 m of water in a tank 0.1 m wide, Δx = 5 mm, {steps} steps (the test suite runs 10 000). At rest means a maximum speed below 1 % of sqrt(gH) with H = 0.1 m.\n\n{table}"
        );
    }
    if !notes.is_empty() {
        let _ = writeln!(md, "## Notes\n\n{notes}");
    }
    std::fs::write(out.join("validation.csv"), csv)?;
    // The total is known only now: fill it into the header.
    let md = md.replacen(
        "total NaN s",
        &format!("total {:.0} s", started.elapsed().as_secs_f64()),
        1,
    );
    std::fs::write(out.join("validation.md"), md)?;
    println!(
        "validation report: {} (total {:.0} s)",
        out.join("validation.md").display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
