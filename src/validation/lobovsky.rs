//! Lobovsky et al. (2014) dam break: the first impact at sensor 1 against
//! the experiment (DBC, mDBC, and mDBC with the Riemann pressure term of
//! Zhang, Hu & Adams 2017), and a plot of the pressure series.

use super::{config, mdbc, row, BoxErr, Case};
use crate::core::{BoundaryModel, PressureTerm, SolverConfig};
use crate::io::image::{line_plot, PlotOptions, Series, SeriesStyle};
use crate::kernels::WendlandC2;
use crate::reference::{lobovsky_pressure, Impact};
use crate::rheology::Newtonian;
use crate::scenes::{Lobovsky, G};
use nalgebra::Vector2;
use std::fmt::Write as _;

/// The Lobovsky et al. (2014) dam break: sensor 1 (3 mm above the floor on
/// the far wall), first impact against the experiment, both wall models;
/// a plot of the simulated series at the finest resolution against the
/// measured one.
pub(super) fn lobovsky(
    quick: bool,
    notes: &mut String,
    out: &std::path::Path,
) -> Result<Case, BoxErr> {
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
    // The Riemann pressure term (docs/accuracy.md, "Impact pressures") also
    // at H/120.
    let ns_riemann: Vec<usize> = if quick {
        vec![10]
    } else {
        vec![15, 30, 60, 120]
    };
    for (boundary, pressure_term, variant, ns) in [
        (
            BoundaryModel::Dbc,
            PressureTerm::Standard,
            "wendland, δ-SPH, symplectic",
            &ns,
        ),
        (
            mdbc(),
            PressureTerm::Standard,
            "wendland, δ-SPH, symplectic, mDBC",
            &ns,
        ),
        (
            mdbc(),
            PressureTerm::riemann(),
            "wendland, δ-SPH, Riemann η = 3, symplectic, mDBC",
            &ns_riemann,
        ),
    ] {
        for &n in ns {
            let case = Lobovsky { dx: h / n as f64 };
            let mut s = super::new_solver(
                case.build::<Newtonian>()?,
                WendlandC2::new(1.5 * case.dx)?,
                SolverConfig {
                    boundary,
                    pressure_term,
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
