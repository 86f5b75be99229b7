//! The Taylor–Green vortex at Re = 100 (doubly periodic square, no walls,
//! no gravity; [`TaylorGreen`]): the kinetic energy `E_k(t)/E_k(0)`
//! against the analytic decay `e^{−16π²t/Re}` of
//! `shared/validation/analytic_taylor_green_decay_Re100.csv`, at its
//! instants 0.1 s apart up to `T`. The error is the relative L2 over those
//! instants, `sqrt(Σ (E/E0 − a)²/Σ a²)`; the notes give the largest
//! relative error `|E/E0 − a|/a` and the decay rate over the first 0.1 s
//! against `4νk²`.
//!
//! Each variant is a name, a [`SolverConfig`] and a sound speed
//! ([`variants`]): without and with particle shifting (Fickian,
//! `Shifting::DEFAULT`, and the δ+ coefficient), and the δ+ one at twice
//! the sound speed.

use super::{row, BoxErr, Case};
use crate::core::{Shifting, ShiftingSpeed, Solver, SolverConfig};
use crate::eos::Tait;
use crate::kernels::{Kernel, WendlandC2};
use crate::reference::{validation_dir, Table};
use crate::rheology::{Newtonian, Rheology};
use crate::scenes::TaylorGreen;
use std::fmt::Write as _;

/// The analytic series: `(t, E_k/E_k0)`.
fn decay_series() -> Result<Vec<(f64, f64)>, BoxErr> {
    let table = Table::read(&validation_dir().join("analytic_taylor_green_decay_Re100.csv"))?;
    let t = table.column("t")?;
    let e = table.column("KE_over_KE0")?;
    Ok(t.into_iter().zip(e).collect())
}

/// The solver options of the case: no artificial viscosity (the Morris
/// laminar term carries ν = UL/Re alone) and δ-SPH with δ = 0.1.
pub(super) fn unshifted() -> SolverConfig {
    SolverConfig {
        artificial_viscosity: 0.0,
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    }
}

/// The δ+-SPH shifting coefficient (Sun et al. 2017): A = 4 with the
/// largest speed, so the saddle points, at rest, are shifted too.
fn delta_plus() -> SolverConfig {
    SolverConfig {
        shifting: Some(Shifting {
            coefficient: 4.0,
            speed: ShiftingSpeed::Largest,
            ..Shifting::DEFAULT
        }),
        ..unshifted()
    }
}

/// The variants of the case, each a name, its solver options and its
/// sound speed over U (the full report adds c0 = 20 U to the δ+ variant:
/// the weak compressibility's error goes as Ma², and the variant measures
/// its share of the error floor).
fn variants(quick: bool) -> Vec<(&'static str, SolverConfig, f64)> {
    let mut v = vec![
        ("δ-SPH 0.1, α = 0, unshifted", unshifted(), 10.0),
        (
            "δ-SPH 0.1, α = 0, shifting",
            SolverConfig {
                shifting: Some(Shifting::DEFAULT),
                ..unshifted()
            },
            10.0,
        ),
        ("δ-SPH 0.1, α = 0, shifting δ+", delta_plus(), 10.0),
    ];
    if !quick {
        v.push((
            "δ-SPH 0.1, α = 0, shifting δ+, c0 = 20 U",
            delta_plus(),
            20.0,
        ));
    }
    v
}

/// What one run measured: `E/E0` at the series' instants it reached, and
/// the error that stopped it, if any.
struct Decay {
    ratios: Vec<(f64, f64, f64)>,
    stopped: Option<String>,
}

impl Decay {
    fn l2(&self) -> f64 {
        let (num, den) = self
            .ratios
            .iter()
            .skip(1)
            .fold((0.0, 0.0), |(n, d), &(_, e, a)| {
                (n + (e - a).powi(2), d + a * a)
            });
        (num / den).sqrt()
    }
    fn max_relative(&self) -> f64 {
        self.ratios
            .iter()
            .map(|&(_, e, a)| (e / a - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// Runs `s` through the series' instants up to `t_end`, recording `E/E0`.
fn run_decay<K: Kernel<2>, R: Rheology>(
    s: &mut Solver<K, Tait, R, 2>,
    series: &[(f64, f64)],
    t_end: f64,
) -> Decay {
    let e0 = TaylorGreen::kinetic_energy(s);
    let mut ratios = vec![(0.0, 1.0, 1.0)];
    for &(t, a) in series.iter().filter(|p| p.0 > 0.0 && p.0 <= t_end + 1e-9) {
        if let Err(e) = s.run_until(t, |_| {}) {
            return Decay {
                ratios,
                stopped: Some(e.to_string()),
            };
        }
        ratios.push((t, TaylorGreen::kinetic_energy(s) / e0, a));
    }
    Decay {
        ratios,
        stopped: None,
    }
}

pub(super) fn taylor_green(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let series = decay_series()?;
    let (sides, t_end) = if quick {
        (vec![20, 40], 0.5)
    } else {
        (vec![25, 50, 100], 1.0)
    };
    let mut rows = Vec::new();
    for (variant, config, mach_inverse) in variants(quick) {
        for &n in &sides {
            let mut tg = TaylorGreen::re100(n);
            tg.sound_speed = mach_inverse * tg.speed;
            let mut s = super::new_solver(
                tg.build::<Newtonian>()?,
                WendlandC2::new(1.5 * tg.dx())?,
                config.clone(),
            )?;
            let d = run_decay(&mut s, &series, t_end);
            let err = d.l2();
            let rate = d.ratios.get(1).map_or(f64::NAN, |&(t, e, _)| -e.ln() / t);
            let exact_rate = -tg.energy_ratio(0.1).ln() / 0.1;
            let &(t_last, e_last, a_last) = d.ratios.last().expect("t = 0");
            let _ = writeln!(
                notes,
                "- Taylor–Green {n}², {variant}: E/E0 = {e_last:.4} at t = {t_last:.1} s (analytic {a_last:.4}); largest relative error {:.3}; decay rate over the first 0.1 s {rate:.3} 1/s against 4νk² = {exact_rate:.3} 1/s ({:+.1} %){}.",
                d.max_relative(),
                100.0 * (rate / exact_rate - 1.0),
                d.stopped
                    .as_ref()
                    .map_or(String::new(), |e| format!("; stopped: {e}")),
            );
            rows.push(row("taylor_green", variant, format!("{n}²"), &s, err));
        }
    }
    let definition = if quick {
        "relative L2 of E_k(t)/E_k(0) against the analytic e^{−16π²t/Re} (shared/validation/analytic_taylor_green_decay_Re100.csv) at t = 0.1, 0.2, … 0.5 s; doubly periodic unit square, U = 1 m/s, Re = 100, c0 = 10 U, Wendland h = 1.5 Δx"
    } else {
        "relative L2 of E_k(t)/E_k(0) against the analytic e^{−16π²t/Re} (shared/validation/analytic_taylor_green_decay_Re100.csv) at t = 0.1, 0.2, … 1 s; doubly periodic unit square, U = 1 m/s, Re = 100, c0 = 10 U (unless the variant says 20 U), Wendland h = 1.5 Δx"
    };
    Ok(Case {
        name: "taylor_green",
        definition,
        rows,
    })
}
