//! Martin & Moyce (1952) dam break: the surge front against Table 2 over
//! resolutions, wall models (mDBC also with particle shifting), kernels,
//! density treatments and integrators;
//! the floor gap and the self-convergence of the front in the notes.

use super::{config, mdbc, row, BoxErr, Case, Row};
use crate::core::{Integrator, Mls, Scene, Shifting, Solver, SolverConfig};
use crate::eos::Tait;
use crate::kernels::{CubicSpline, Kernel, WendlandC2};
use crate::reference::martin_moyce_error;
use crate::rheology::{Newtonian, Rheology};
use crate::scenes::{MartinMoyce, G};
use std::fmt::Write as _;

/// The variant with particle shifting (`Shifting::DEFAULT`) under mDBC.
const SHIFTED: &str = "wendland, δ-SPH, symplectic, mDBC, shifting";

fn martin_moyce_run<K: Kernel<2>>(
    variant: &str,
    res: String,
    scene: Scene<2, Tait, Newtonian>,
    kernel: K,
    cfg: SolverConfig,
    mls: bool,
) -> Result<(Row, f64), BoxErr> {
    let mut s = super::new_solver(scene, kernel, cfg)?;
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
    let table = crate::reference::martin_moyce_surge().ok()?;
    let at = |r: &Row, t: f64| {
        let ts: Vec<f64> = r.front.iter().map(|p| p.0 * scale + 0.175).collect();
        let zs: Vec<f64> = r.front.iter().map(|p| p.1 / a).collect();
        crate::reference::interpolate(&ts, &zs, t)
    };
    let d: Vec<f64> = table
        .iter()
        .filter_map(|&(t, _)| Some((at(coarse, t)? - at(fine, t)?).abs()))
        .collect();
    (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
}

pub(super) fn martin_moyce(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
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
    // Particle shifting under mDBC (docs/accuracy.md).
    for n in if quick {
        vec![10, 20]
    } else {
        vec![20, 40, 80]
    } {
        let mm = MartinMoyce {
            dx: a / n as f64,
            a,
        };
        let variant = SHIFTED;
        let (r, un) = martin_moyce_run(
            variant,
            format!("a/{n}"),
            mm.build()?,
            WendlandC2::new(1.5 * mm.dx)?,
            SolverConfig {
                boundary: mdbc(),
                shifting: Some(Shifting::DEFAULT),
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
        SHIFTED,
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
