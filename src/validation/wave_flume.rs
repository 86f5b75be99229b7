//! Driven flows (issue 35): the regular-wave flume's measured wave height
//! against the height linear wave-maker theory was asked for, per paddle
//! and resolution; and the tank under constant horizontal acceleration,
//! whose surface slope is a/g.

use super::{row, BoxErr, Case};
use crate::scenes::{wave_record, Paddle, WaveFlume};
use std::fmt::Write as _;

pub(super) fn wave_flume(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let (t_end, runs): (f64, Vec<(Paddle, usize)>) = if quick {
        (8.0, vec![(Paddle::Piston, 10)])
    } else {
        (
            12.0,
            vec![
                (Paddle::Piston, 10),
                (Paddle::Piston, 15),
                (Paddle::Piston, 20),
                (Paddle::Flap, 10),
                (Paddle::Flap, 15),
                (Paddle::Flap, 20),
            ],
        )
    };
    for (paddle, n) in runs {
        let mut flume = WaveFlume::new(paddle);
        flume.rows = n;
        if paddle == Paddle::Flap {
            // The flap's ghost nodes turn with it.
            flume.boundary = super::mdbc();
        }
        let variant = match paddle {
            Paddle::Flap => "flap, mDBC",
            _ => "piston, DBC",
        };
        let r = flume.run(t_end, None)?;
        // The mean over the gauges of |H/H_target − 1|.
        let mut errors = Vec::new();
        let mut heights = Vec::new();
        for (x, series) in r.gauges.iter().zip(&r.levels) {
            let (t0, t1) = flume.steady_window(*x, t_end);
            if let Some(w) = wave_record(series, t0, t1) {
                errors.push((w.height / flume.height - 1.0).abs());
                heights.push(format!("{:.4}", w.height));
            }
        }
        if errors.is_empty() {
            let _ = writeln!(
                notes,
                "- wave flume, {variant}, h/{n}: no whole wave at any gauge"
            );
            continue;
        }
        let _ = writeln!(
            notes,
            "- wave flume, {variant}, h/{n}: H at 0.5, 1, 1.5 L = {} m (target {} m)",
            heights.join(", "),
            flume.height
        );
        rows.push(row(
            "wave_flume",
            variant,
            format!("h/{n}"),
            &r.solver,
            errors.iter().sum::<f64>() / errors.len() as f64,
        ));
    }
    Ok(Case {
        name: "wave_flume",
        definition: "mean over the gauges at 0.5, 1 and 1.5 wavelengths of |H/H_target − 1|, H the mean zero-up-crossing height once the ramped train has arrived; H_target = 0.05 m, T = 1.2 s, h = 0.3 m (L = 1.770 m, kh = 1.07), damping zone over the last 1.5 L of 4 L",
        rows,
    })
}
