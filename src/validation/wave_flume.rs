//! Driven flows (issue 35): the regular-wave flume's measured wave height
//! against the height linear wave-maker theory was asked for, per paddle
//! and resolution; and the tank under constant horizontal acceleration,
//! whose surface slope is a/g.

use super::{row, BoxErr, Case};
use crate::scenes::{wave_record, AcceleratedTank, Paddle, TurningTank, WaveFlume};
use std::fmt::Write as _;

/// The flume's cases: the wave height at the gauges, and the reflection
/// coefficient at the reflection pair (with the damping zone, and once
/// without it), from the same runs.
pub(super) fn wave_flume(quick: bool, notes: &mut String) -> Result<[Case; 2], BoxErr> {
    let mut rows = Vec::new();
    let mut reflections = Vec::new();
    // (paddle, rows, damping): 20 s lets the train reflected at the end
    // wall return to the reflection gauges with three periods to spare.
    let (t_end, runs): (f64, Vec<(Paddle, usize, bool)>) = if quick {
        (8.0, vec![(Paddle::Piston, 10, true)])
    } else {
        (
            20.0,
            vec![
                (Paddle::Piston, 10, true),
                (Paddle::Piston, 15, true),
                (Paddle::Piston, 20, true),
                (Paddle::Flap, 10, true),
                (Paddle::Flap, 15, true),
                (Paddle::Flap, 20, true),
                (Paddle::Piston, 10, false),
            ],
        )
    };
    for (paddle, n, damping) in runs {
        let mut flume = WaveFlume::new(paddle);
        flume.rows = n;
        if paddle == Paddle::Flap {
            // The flap's ghost nodes turn with it.
            flume.boundary = super::mdbc();
        }
        if !damping {
            flume.damping_waves = 0.0;
        }
        let variant = match (paddle, damping) {
            (Paddle::Flap, true) => "flap, mDBC",
            (Paddle::Flap, false) => "flap, mDBC, no damping zone",
            (_, true) => "piston, DBC",
            (_, false) => "piston, DBC, no damping zone",
        };
        let r = flume.run(t_end, None)?;
        let (t0, t1) = flume.reflection_window(t_end);
        match r.reflection(&flume, t0, t1)? {
            Some(refl) => {
                let _ = writeln!(
                    notes,
                    "- wave flume, {variant}, h/{n}: at 1 and 1.25 L over {t0:.1}–{t1:.1} s, incident height 2a_I = {:.4} m, reflected 2a_R = {:.4} m, K_r = {:.3}",
                    2.0 * refl.incident,
                    2.0 * refl.reflected,
                    refl.coefficient()
                );
                reflections.push(row(
                    "wave_reflection",
                    variant,
                    format!("h/{n}"),
                    &r.solver,
                    refl.coefficient(),
                ));
            }
            None => {
                let _ = writeln!(
                    notes,
                    "- wave flume, {variant}, h/{n}: the run ends before the reflected train is back ({t0:.1} s)"
                );
            }
        }
        if !damping {
            // Without the zone the end wall's reflection makes the heights
            // a standing pattern: only the reflection row counts.
            continue;
        }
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
    Ok([
        Case {
            name: "wave_flume",
            definition: "mean over the gauges at 0.5, 1 and 1.5 wavelengths of |H/H_target − 1|, H the mean zero-up-crossing height from the arrival of the ramped train to 20 s; H_target = 0.05 m, T = 1.2 s, h = 0.3 m (L = 1.770 m, kh = 1.07), damping zone over the last 1.5 L of 4 L",
            rows,
        },
        Case {
            name: "wave_reflection",
            definition: "reflection coefficient K_r = a_R/a_I (Goda & Suzuki 1976) from the gauges at 1 and 1.25 L, the component at the paddle's frequency fitted over the window from the return of the train reflected at the end wall to 20 s; the flume of wave_flume, with its damping zone and once without",
            rows: reflections,
        },
    ])
}

/// The tanks driven by their walls: the accelerated tank's surface slope
/// against a/g (2-D, DBC) and the turning tank's paraboloid against
/// ω²/(2g) (3-D, mDBC), at three resolutions each.
pub(super) fn driven_tanks(quick: bool, notes: &mut String) -> Result<[Case; 2], BoxErr> {
    let (tilt_rows, turn_rows): (&[usize], &[usize]) = if quick {
        (&[15], &[6])
    } else {
        (&[15, 30, 60], &[8, 12, 16])
    };
    let mut tilts = Vec::new();
    for &n in tilt_rows {
        let tank = AcceleratedTank {
            rows: n,
            ..AcceleratedTank::new()
        };
        let r = tank.run(None)?;
        let slope = r.mean_slope();
        let _ = writeln!(
            notes,
            "- accelerated tank, h/{n}: mean slope {slope:.4} against a/g = {:.4} over {} samples",
            tank.expected_slope(),
            r.slopes.len()
        );
        tilts.push(row(
            "accelerated_tank",
            "DBC",
            format!("h/{n}"),
            &r.solver,
            (slope / tank.expected_slope() - 1.0).abs(),
        ));
    }
    let mut turns = Vec::new();
    for &n in turn_rows {
        let tank = TurningTank {
            rows: n,
            ..TurningTank::new()
        };
        let r = tank.run(None)?;
        let profile: Vec<String> = r
            .profile
            .iter()
            .map(|(radius, eta)| format!("{:.3} mm at {radius:.2} m", 1e3 * eta))
            .collect();
        let _ = writeln!(
            notes,
            "- turning tank, h/{n}: mean levels {}; fitted c = {:.4} 1/m against ω²/(2g) = {:.4} 1/m",
            profile.join(", "),
            r.fit.1,
            tank.expected_curvature()
        );
        turns.push(row(
            "turning_tank",
            "mDBC, 3-D",
            format!("h/{n}"),
            &r.solver,
            (r.fit.1 / tank.expected_curvature() - 1.0).abs(),
        ));
    }
    Ok([
        Case {
            name: "accelerated_tank",
            definition: "|s/(a/g) − 1|, s the mean surface slope between level probes at 0.1 and 0.9 of a 0.5 m tank (0.15 m of water) over one sloshing period (0.93 s) from 2 s, the tank pushed at a = 0.2 g reached over a 1-s half-cosine ramp",
            rows: tilts,
        },
        Case {
            name: "turning_tank",
            definition: "|c/(ω²/2g) − 1|, c the least-squares fit η = z0 + c r² of the mean levels over 0.25–1 s at r = 0, 0.02 … 0.08 m (four probes per radius) in a 0.2 m square tank with 0.1 m of water on average turning at ω = 8 rad/s about its vertical axis, the water started in solid-body rotation with the paraboloid's surface (each lattice column filled to it): whether the turning walls hold the equilibrium",
            rows: turns,
        },
    ])
}
