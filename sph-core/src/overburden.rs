//! Overburden pressure `χ = γ' d'` of bed particles (shared/paper.md §2.1).
//!
//! For each phase whose material has a submerged unit weight `γ'`, the top
//! of the layer is found per vertical column (columns two particle spacings
//! wide along the horizontal axes; the vertical axis is the last one): the
//! highest particle of that phase in the column plus half a spacing.
//! `d' = top − z_a` is the depth of particle `a` below it, and
//! `χ_a = γ' d'`. This assumes, as the study does, that the bed stays a
//! continuous layer; an isolated bed particle carried high into the water
//! raises the top of its column.

use crate::particles::ParticleKind;
use nalgebra::SVector;

/// Column binning over the horizontal axes of the domain.
#[derive(Debug, Clone)]
pub(crate) struct Columns<const D: usize> {
    lo: SVector<f64, D>,
    width: f64,
    dims: [usize; D],
    top: Vec<f64>,
}

impl<const D: usize> Columns<D> {
    pub(crate) fn new(lo: SVector<f64, D>, hi: SVector<f64, D>, width: f64) -> Self {
        let mut dims = [1usize; D];
        for d in 0..D.saturating_sub(1) {
            dims[d] = (((hi[d] - lo[d]) / width).ceil() as usize).max(1);
        }
        let n = dims.iter().product();
        Self {
            lo,
            width,
            dims,
            top: vec![f64::NEG_INFINITY; n],
        }
    }

    pub(crate) fn column_index(&self, p: &SVector<f64, D>) -> usize {
        let mut idx = 0;
        for d in (0..D.saturating_sub(1)).rev() {
            let i = ((p[d] - self.lo[d]) / self.width).floor().max(0.0) as usize;
            idx = idx * self.dims[d] + i.min(self.dims[d] - 1);
        }
        idx
    }

    /// Fills `chi` for every particle: `γ'_phase · (top − z)` for fluid
    /// particles of phases with an overburden weight, zero otherwise.
    pub(crate) fn compute(
        &mut self,
        positions: &[SVector<f64, D>],
        phase: &[u8],
        kind: &[ParticleKind],
        unit_weight: &[Option<f64>],
        spacing: f64,
        chi: &mut [f64],
    ) {
        let z = D - 1;
        chi.iter_mut().for_each(|c| *c = 0.0);
        for (p, w) in unit_weight.iter().enumerate() {
            let Some(w) = *w else { continue };
            self.top.iter_mut().for_each(|t| *t = f64::NEG_INFINITY);
            for i in 0..positions.len() {
                if kind[i].is_fluid() && phase[i] as usize == p {
                    let c = self.column_index(&positions[i]);
                    self.top[c] = self.top[c].max(positions[i][z]);
                }
            }
            for i in 0..positions.len() {
                if kind[i].is_fluid() && phase[i] as usize == p {
                    let c = self.column_index(&positions[i]);
                    let depth = self.top[c] + 0.5 * spacing - positions[i][z];
                    chi[i] = w * depth.max(0.0);
                }
            }
        }
    }
}
