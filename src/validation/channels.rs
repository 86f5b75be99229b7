//! Channel flows against their series solutions: Poiseuille and Couette
//! start-up (Morris et al. 1997), and the Bingham Poiseuille profile.

use super::{mdbc, row, BoxErr, Case};
use crate::core::{BoundaryModel, Solver, SolverConfig};
use crate::eos::Tait;
use crate::kernels::{Kernel, WendlandC2};
use crate::rheology::{Bingham, Newtonian, Rheology};
use crate::scenes::{Channel, ChannelDrive};
use std::f64::consts::PI;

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

pub(super) fn poiseuille(quick: bool) -> Result<Case, BoxErr> {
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
            let mut s = super::new_solver(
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

pub(super) fn couette(quick: bool) -> Result<Case, BoxErr> {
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
        let mut s = super::new_solver(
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

pub(super) fn bingham_poiseuille(quick: bool) -> Result<Case, BoxErr> {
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
        let mut s = super::new_solver(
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
