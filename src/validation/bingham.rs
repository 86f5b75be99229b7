//! Bingham column collapse: the runout against the arrested slump of the
//! shallow limit.

use super::{config, row, BoxErr, Case};
use crate::kernels::WendlandC2;
use crate::rheology::Bingham;
use crate::scenes::BinghamColumn;

pub(super) fn bingham_runout(quick: bool) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    for n in if quick { vec![10] } else { vec![10, 20, 30] } {
        let mut col = BinghamColumn::study(0.1, 0.1);
        col.dx = 0.1 / n as f64;
        col.tank_length = col.default_tank_length();
        let reference = col.arrested_runout();
        let mut s = super::new_solver(
            col.build::<Bingham>()?,
            WendlandC2::new(1.5 * col.dx)?,
            config(),
        )?;
        s.run_until(if quick { 0.5 } else { 1.0 }, |_| {})?;
        let xf = s.phase_gauges()[0].front_x;
        rows.push(row(
            "bingham_runout",
            "kaolinite τ_y = 25 Pa, α = 1000",
            format!("H/{n}"),
            &s,
            ((xf - reference) / reference).abs(),
        ));
    }
    Ok(Case {
        name: "bingham_runout",
        definition: "|x_f − x_f,arrested| / x_f,arrested after 1 s for the 0.1 m × 0.1 m kaolinite column (ρ 1452, τ_y 25 Pa, μ 0.07 Pa·s), against the shallow-limit arrested slump of the same area — an order-of-magnitude reference for a column this tall",
        rows,
    })
}
