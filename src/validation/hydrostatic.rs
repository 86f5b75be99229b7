//! Hydrostatic tank at rest: the pressure of the bottom row against the
//! weight of the fluid above it, with DBC and mDBC walls, at 0.5 s and 2 s.
//!
//! The reference is the weight per unit width above the centre line of the
//! bottom row, `g (M_above + M_row/2)/W`: the scene's own masses, so the
//! fluid's compressibility is in it (with tiled masses the column holds
//! the compressed fluid; docs/accuracy.md has the error budget). The
//! pressure is the mean of the bottom row's own particles over the middle
//! half of the tank: a Shepard mean at the row's centre line would also
//! average the rows above it (one-sided, −2.0 % at 20 over the depth,
//! falling as Δx), which is reported beside it.

use super::{config, mdbc, row, BoxErr, Case};
use crate::core::{BoundaryModel, GradientCorrection, Shifting, SolverConfig};
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use crate::scenes::{HydrostaticTank, G};
use nalgebra::Vector2;
use std::fmt::Write as _;

/// Averages over a window of the run: the bottom row's mean pressure, the
/// Shepard probe at its centre line, the floor sensor.
#[derive(Default)]
struct Window {
    row: f64,
    probe: f64,
    floor: f64,
    samples: usize,
}

pub(super) fn hydrostatic(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let (t_mid, t_end) = if quick { (0.1, 0.2) } else { (0.5, 2.0) };
    for (boundary, shifting, variant) in [
        (BoundaryModel::Dbc, None, "wendland, δ-SPH, symplectic"),
        (mdbc(), None, "wendland, δ-SPH, symplectic, mDBC"),
        // Particle shifting (docs/accuracy.md).
        (
            mdbc(),
            Some(Shifting::DEFAULT),
            "wendland, δ-SPH, symplectic, mDBC, shifting",
        ),
        // The kernel-gradient-corrected pressure term (docs/accuracy.md).
        (
            mdbc(),
            None,
            "wendland, δ-SPH, symplectic, mDBC, gradient correction",
        ),
    ] {
        let gradient_correction = variant
            .ends_with("gradient correction")
            .then_some(GradientCorrection::DEFAULT);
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
            let dx = tank.dx;
            let mut s = super::new_solver(
                tank.build::<Newtonian>()?,
                WendlandC2::new(1.5 * dx)?,
                SolverConfig {
                    boundary,
                    shifting,
                    gradient_correction,
                    ..config()
                },
            )?;
            let (above, own, total) = {
                let p = s.particles();
                let fluid = || (0..p.len()).filter(|&i| p.kind[i].is_fluid());
                let above: f64 = fluid()
                    .filter(|&i| p.position[i][1] > dx)
                    .map(|i| p.mass[i])
                    .sum();
                let total: f64 = fluid().map(|i| p.mass[i]).sum();
                (above, total - above, total)
            };
            let exact = G * (above + 0.5 * own) / tank.width;
            let floor_exact = G * total / tank.width;
            let probe = Vector2::new(0.5 * tank.width, 0.5 * dx);
            let floor = Vector2::new(0.5 * tank.width, 0.0);
            let mut w = [Window::default(), Window::default()];
            let mut vmax = 0.0f64;
            s.run_until(t_end, |s| {
                let t = s.time();
                let k = if t > 0.8 * t_mid && t <= t_mid {
                    0
                } else if t > 0.8 * t_end {
                    1
                } else {
                    return;
                };
                let p = s.particles();
                let pr = s.pressure();
                let (mut sum, mut m) = (0.0, 0);
                for i in 0..p.len() {
                    if p.kind[i].is_fluid() {
                        let x = p.position[i];
                        if x[1] < dx && (x[0] - 0.5 * tank.width).abs() < 0.25 * tank.width {
                            sum += pr[i];
                            m += 1;
                        }
                        if k == 1 {
                            vmax = vmax.max(p.velocity[i].norm());
                        }
                    }
                }
                w[k].row += sum / m.max(1) as f64;
                w[k].probe += s.pressure_at(&probe).unwrap_or(f64::NAN);
                w[k].floor += s.wall_pressure_at(&floor).unwrap_or(f64::NAN);
                w[k].samples += 1;
            })?;
            let err = |x: f64, n: usize, r: f64| x / n as f64 / r - 1.0;
            let e: Vec<f64> = w.iter().map(|w| err(w.row, w.samples, exact)).collect();
            let _ = writeln!(
                notes,
                "- Hydrostatic tank, {n} over depth, {variant}: bottom row {:+.2} % at {t_mid} s and {:+.2} % at {t_end} s of the weight above it ({exact:.1} Pa; ρ0 g (H − Δx/2) = {:.1} Pa); Shepard probe at the row's centre line {:+.2} % and {:+.2} %; floor sensor {:+.2} % and {:+.2} % of the column's weight; largest speed over the last 20 % {:.2} % of sqrt(gH).",
                100.0 * e[0],
                100.0 * e[1],
                1000.0 * G * (tank.depth - 0.5 * dx),
                100.0 * err(w[0].probe, w[0].samples, exact),
                100.0 * err(w[1].probe, w[1].samples, exact),
                100.0 * err(w[0].floor, w[0].samples, floor_exact),
                100.0 * err(w[1].floor, w[1].samples, floor_exact),
                100.0 * vmax / (G * tank.depth).sqrt()
            );
            rows.push(row(
                "hydrostatic",
                variant,
                format!("{n} over depth"),
                &s,
                e[0].abs().max(e[1].abs()),
            ));
        }
    }
    Ok(Case {
        name: "hydrostatic",
        definition: "the larger of |p_row − p_w| / p_w at 0.5 s and at 2 s (means over the last 20 % of each), p_row the mean pressure of the bottom row's particles over the middle half of the tank, p_w the weight per unit width of the fluid above the row's centre line (tank 0.1 m × 0.2 m of water; the Shepard probe and the floor sensor in the notes)",
        rows,
    })
}
