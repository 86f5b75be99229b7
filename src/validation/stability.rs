//! Long mode of the stability suite: two-layer tanks at rest.

use super::{config, BoxErr};
use crate::core::{Mls, Solver};
use crate::eos::Tait;
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use crate::scenes::{TwoLayerTank, G};

/// Long mode of the stability suite: two-layer tanks at rest, with and
/// without MLS, for `steps` steps; a Markdown table.
pub(super) fn stability(steps: usize) -> Result<String, BoxErr> {
    let mut md = String::from("| density ratio | density filter | outcome | max speed / sqrt(gH) | interface displacement / Δx | wall (s) |\n|---|---|---|---|---|---|\n");
    let dx = 0.005;
    for ratio in [1.0, 1.5, 2.5, 10.0] {
        for mls in [true, false] {
            let mut s = super::new_solver(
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
