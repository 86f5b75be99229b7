//! Open-topped tanks: a floor and side walls of wall layers around an
//! inner box, their lattices aligned at the corners, and which faces of
//! each slab may hold fluid (for the mDBC ghosts).

use super::SceneBuilder;
use crate::error::SceneError;
use crate::material::PhaseId;
use crate::particles::{ParticleKind, NO_MOTION};
use sph_eos::Eos;
use sph_rheology::Rheology;

impl<const D: usize, E: Eos, R: Rheology> SceneBuilder<D, E, R> {
    /// An open-topped tank around the inner box `[lo, hi]`: a floor and
    /// side walls (and in 3-D front/back walls) of `layers` particle layers
    /// outside it. The scene then gets room above it
    /// ([`room_above`](Self::room_above)).
    pub fn add_tank(
        &mut self,
        name: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        layers: usize,
    ) -> Result<usize, SceneError> {
        Self::check_layers(layers)?;
        self.open_top = true;
        let t = layers as f64 * self.spacing;
        let z = D - 1;
        let mut count = 0;
        // Floor spans the full outer footprint.
        let mut flo = lo;
        let mut fhi = hi;
        for d in 0..z {
            flo[d] -= t;
            fhi[d] += t;
        }
        fhi[z] = lo[z];
        flo[z] = lo[z] - t;
        // The floor's wall layers under the side walls are aligned with
        // them (the inner lattice centred between the faces), so the edges
        // hold no seam where fluid could slip in when the tank's size is
        // not a multiple of Δx.
        let floor = format!("{name} floor");
        count += self.add_tank_slab(&floor, phase, flo, fhi, lo, hi, layers, z)?;
        // Only the inner faces (and the tops of the side walls) may hold
        // fluid: the outside of a tank is dry.
        let mut wet = [[false; 2]; D];
        wet[z][1] = true;
        self.last_solid_wet(wet);
        // Side walls: for each horizontal axis, two slabs; later axes span
        // the earlier axes' walls so corners are filled exactly once.
        for d in 0..z {
            for side in 0..2 {
                let mut wlo = lo;
                let mut whi = hi;
                for e in 0..d {
                    wlo[e] -= t;
                    whi[e] += t;
                }
                if side == 0 {
                    whi[d] = lo[d];
                    wlo[d] = lo[d] - t;
                } else {
                    wlo[d] = hi[d];
                    whi[d] = hi[d] + t;
                }
                let item = format!("{name} wall {d}{side}");
                count += self.add_tank_slab(&item, phase, wlo, whi, lo, hi, layers, d)?;
                let mut wet = [[false; 2]; D];
                wet[z][1] = true;
                wet[d][1 - side] = true;
                self.last_solid_wet(wet);
            }
        }
        Ok(count)
    }

    /// Lattice coordinates along a horizontal axis of a tank's floor (and
    /// of the side walls that span it), `[lo − t, hi + t]` with `t` the wall
    /// thickness: the `layers` wall layers on each side aligned with the
    /// faces `lo` and `hi`, as the side walls are, and the inner points
    /// centred in `[lo, hi]` as [`axis_coords`](Self::axis_coords) puts
    /// them (the far layers shifted by `2c` onto `hi`). When `hi − lo` is a
    /// multiple of Δx this is the plain lattice `lo − t + (k + ½)Δx`.
    fn tank_axis_coords(&self, lo: f64, hi: f64, layers: usize) -> Vec<f64> {
        let dx = self.spacing;
        let base = lo - layers as f64 * dx;
        let n = self.axis_count(lo, hi);
        let c = self.centring(lo, hi, n);
        let at = |k: usize, shift: f64| base + (k as f64 + 0.5) * dx + shift;
        (0..layers)
            .map(|k| at(k, 0.0))
            .chain((layers..layers + n).map(|k| at(k, c)))
            .chain((layers + n..2 * layers + n).map(|k| at(k, 2.0 * c)))
            .collect()
    }

    /// Adds the tank slab `[lo, hi]` as wall particles, its lattice along
    /// the horizontal axes before `spanned` laid as the tank's floor
    /// ([`tank_axis_coords`](Self::tank_axis_coords) of the tank's inner
    /// box `[inner_lo, inner_hi]`).
    #[allow(clippy::too_many_arguments)]
    fn add_tank_slab(
        &mut self,
        item: &str,
        phase: PhaseId,
        lo: [f64; D],
        hi: [f64; D],
        inner_lo: [f64; D],
        inner_hi: [f64; D],
        layers: usize,
        spanned: usize,
    ) -> Result<usize, SceneError> {
        let mut coords = self.check_box(item, lo, hi)?;
        for (d, c) in coords.iter_mut().enumerate().take(spanned) {
            *c = self.tank_axis_coords(inner_lo[d], inner_hi[d], layers);
        }
        self.add_lattice(item, phase, lo, hi, &coords, ParticleKind::Wall, NO_MOTION)
    }

    fn last_solid_wet(&mut self, wet: [[bool; 2]; D]) {
        if let Some((b, _, _)) = self.solids.last_mut() {
            b.wet = wet;
        }
    }
}
