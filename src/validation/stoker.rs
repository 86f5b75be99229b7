//! Dam break over a wet bed: the bore front against Stoker's solution.

use super::{config, mdbc, row, BoxErr, Case};
use crate::core::{Integrator, SolverConfig};
use crate::kernels::WendlandC2;
use crate::reference::Stoker;
use crate::rheology::Newtonian;
use crate::scenes::{DamBreakBed, G};
use std::fmt::Write as _;

pub(super) fn stoker(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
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
        let mut s = super::new_solver(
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
