//! The reorder of the particles into cell order (by id within a cell under
//! `CellOrder::Id`): the particles, the halo flags, the derived arrays and
//! the rates are permuted alike. Writes the grid and the storage order of
//! all of them.

use super::Solver;
use crate::config::CellOrder;
use crate::error::SolverError;
use crate::parts::keep_pool_awake;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn reorder(&mut self) -> Result<(), SolverError> {
        self.grid
            .build(&self.particles.position)
            .map_err(|e| self.left_domain(e.particle, &self.particles.position))?;
        // Serial (see `keep_pool_awake`).
        keep_pool_awake(|| {
            let mut order = self.grid.cell_order().to_vec();
            if self.config.cell_order == CellOrder::Id {
                // Each cell's run by id: runs are short and mostly in id
                // order already (the previous reorder left them so).
                let (cell, id) = (self.grid.cell_of(), &self.particles.id);
                let mut start = 0;
                while start < order.len() {
                    let c = cell[order[start] as usize];
                    let mut end = start + 1;
                    while end < order.len() && cell[order[end] as usize] == c {
                        end += 1;
                    }
                    let run = &mut order[start..end];
                    for k in 1..run.len() {
                        let x = run[k];
                        let mut j = k;
                        while j > 0 && id[run[j - 1] as usize] > id[x as usize] {
                            run[j] = run[j - 1];
                            j -= 1;
                        }
                        run[j] = x;
                    }
                    start = end;
                }
            }
            self.particles.permute(&order);
            if !self.halo.is_empty() {
                self.halo = order.iter().map(|&i| self.halo[i as usize]).collect();
            }
            self.grid.storage_now_in_cell_order();
            // Derived arrays follow the particles (a fixed viscosity is not
            // recomputed; the others are).
            let mut tmp = Vec::with_capacity(order.len());
            for arr in [
                &mut self.pressure,
                &mut self.overburden,
                &mut self.viscosity,
            ] {
                tmp.clear();
                tmp.extend(order.iter().map(|&i| arr[i as usize]));
                std::mem::swap(arr, &mut tmp);
            }
            let mut rt = Vec::with_capacity(order.len());
            rt.extend(order.iter().map(|&i| self.rates[i as usize]));
            self.rates = rt;
        });
        Ok(())
    }
}
