//! The density filter pass: fluid densities re-initialised from their
//! same-phase neighbours by the configured filter, and its counters. Writes
//! the grid, the densities (current and previous) and the filter counters.

use super::Solver;
use crate::error::SolverError;
use crate::filter::{FilterOutcome, FilterSample};
use rayon::prelude::*;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Re-initialises fluid densities with the density filter (same-phase
    /// neighbours only).
    pub(super) fn apply_filter(&mut self) -> Result<(), SolverError> {
        let p = &self.particles;
        self.grid
            .build(&p.position)
            .map_err(|e| self.left_domain(e.particle, &p.position))?;
        let kernel = &self.kernel;
        let h = kernel.smoothing_length();
        let grid = &self.grid;
        let filter = &*self.filter;
        let outcomes: Vec<FilterOutcome> = (0..p.len())
            .into_par_iter()
            .map_init(Vec::new, |buf: &mut Vec<FilterSample<D>>, a| {
                if !p.kind[a].is_fluid() {
                    return FilterOutcome::Unchanged;
                }
                buf.clear();
                let pa = p.phase[a];
                grid.for_each_neighbour(&p.position, a, |b, r, r2| {
                    if p.kind[b].is_fluid() && p.phase[b] == pa {
                        buf.push(FilterSample {
                            offset: r,
                            w: kernel.w(r2.sqrt()),
                            mass: p.mass[b],
                            density: p.density[b],
                        });
                    }
                });
                filter.filtered_density(buf, h)
            })
            .collect();
        let mut stats = self.filter_stats;
        stats.applications += 1;
        let p = &mut self.particles;
        for (i, o) in outcomes.iter().enumerate() {
            match o {
                FilterOutcome::Filtered(_) => stats.filtered += 1,
                FilterOutcome::Fallback(_) => stats.fallbacks += 1,
                FilterOutcome::Unchanged => {}
            }
            let r = o.density_or(p.density[i]);
            p.density[i] = r;
            p.density_prev[i] = r;
        }
        self.filter_stats = stats;
        Ok(())
    }
}
