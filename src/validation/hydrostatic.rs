//! Hydrostatic tank at rest: the pressure at the bottom row against
//! ρ0 g (H − Δx/2), with DBC and mDBC walls, and mDBC with particle
//! shifting.

use super::{config, mdbc, row, BoxErr, Case};
use crate::core::{BoundaryModel, Shifting, SolverConfig};
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use crate::scenes::{HydrostaticTank, G};
use nalgebra::Vector2;
use std::fmt::Write as _;

pub(super) fn hydrostatic(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let t_end = if quick { 0.2 } else { 0.5 };
    for (boundary, shifting, variant) in [
        (BoundaryModel::Dbc, None, "wendland, δ-SPH, symplectic"),
        (mdbc(), None, "wendland, δ-SPH, symplectic, mDBC"),
        // Particle shifting (docs/accuracy.md).
        (
            mdbc(),
            Some(Shifting::DEFAULT),
            "wendland, δ-SPH, symplectic, mDBC, shifting",
        ),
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
            let mut s = super::new_solver(
                tank.build::<Newtonian>()?,
                WendlandC2::new(1.5 * tank.dx)?,
                SolverConfig {
                    boundary,
                    shifting,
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
