//! Structure-of-arrays particle storage with one reorder path.

use nalgebra::SVector;

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ParticleKind {
    /// A fluid particle, integrated in time.
    Fluid = 0,
    /// A fixed dynamic boundary particle (density evolves, position fixed).
    Wall = 1,
    /// A boundary particle with a prescribed motion.
    MovingWall = 2,
}

impl ParticleKind {
    /// True for fluid particles.
    #[inline(always)]
    pub fn is_fluid(self) -> bool {
        self == ParticleKind::Fluid
    }
}

/// Marker for "no prescribed motion" in [`Particles::motion`].
pub const NO_MOTION: u16 = u16::MAX;

/// Per-particle state, one array per quantity (SI units).
///
/// Every array has the same length; [`Particles::permute`] reorders all of
/// them together, so no array can be left behind when particles are sorted
/// by cell.
#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    /// Position (m).
    pub position: Vec<SVector<f64, D>>,
    /// Velocity (m/s).
    pub velocity: Vec<SVector<f64, D>>,
    /// Density (kg/m³).
    pub density: Vec<f64>,
    /// Mass (kg; per unit depth in 2-D: kg/m).
    pub mass: Vec<f64>,
    /// Phase index into the material table.
    pub phase: Vec<u8>,
    /// Fluid, wall or moving wall.
    pub kind: Vec<ParticleKind>,
    /// Index of the prescribed motion for moving walls, [`NO_MOTION`] otherwise.
    pub motion: Vec<u16>,
    /// Stable id: the creation index, unchanged by reordering.
    pub id: Vec<u32>,
    /// Verlet integrator memory: velocity at the previous step (m/s).
    pub velocity_prev: Vec<SVector<f64, D>>,
    /// Verlet integrator memory: density at the previous step (kg/m³).
    pub density_prev: Vec<f64>,
}

fn permute_vec<T: Copy>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&i| v[i as usize]));
    std::mem::swap(v, scratch);
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends one particle at rest.
    pub fn push(
        &mut self,
        position: SVector<f64, D>,
        density: f64,
        mass: f64,
        phase: u8,
        kind: ParticleKind,
        motion: u16,
    ) {
        self.id.push(self.position.len() as u32);
        self.position.push(position);
        self.velocity.push(SVector::zeros());
        self.density.push(density);
        self.mass.push(mass);
        self.phase.push(phase);
        self.kind.push(kind);
        self.motion.push(motion);
        self.velocity_prev.push(SVector::zeros());
        self.density_prev.push(density);
    }

    /// Reorders every array so that new index `i` holds old particle `order[i]`.
    /// `order` must be a permutation of `0..len()`.
    pub fn permute(&mut self, order: &[u32]) {
        assert_eq!(order.len(), self.len(), "permutation length");
        self.select(order);
    }

    /// Keeps the particles `keep` (indices below `len()`, each at most
    /// once), in that order: new index `i` holds old particle `keep[i]`.
    /// Ids stay with their particles. [`permute`](Self::permute) is the
    /// case that keeps them all.
    pub fn select(&mut self, keep: &[u32]) {
        let mut sv = Vec::with_capacity(keep.len());
        permute_vec(&mut self.position, keep, &mut sv);
        permute_vec(&mut self.velocity, keep, &mut sv);
        permute_vec(&mut self.velocity_prev, keep, &mut sv);
        let mut sf = Vec::with_capacity(keep.len());
        permute_vec(&mut self.density, keep, &mut sf);
        permute_vec(&mut self.density_prev, keep, &mut sf);
        permute_vec(&mut self.mass, keep, &mut sf);
        let mut s8 = Vec::with_capacity(keep.len());
        permute_vec(&mut self.phase, keep, &mut s8);
        let mut sk = Vec::with_capacity(keep.len());
        permute_vec(&mut self.kind, keep, &mut sk);
        let mut s16 = Vec::with_capacity(keep.len());
        permute_vec(&mut self.motion, keep, &mut s16);
        let mut s32 = Vec::with_capacity(keep.len());
        permute_vec(&mut self.id, keep, &mut s32);
    }

    /// Bytes of per-particle storage held by these arrays.
    pub fn bytes_per_particle() -> usize {
        3 * std::mem::size_of::<SVector<f64, D>>() + 3 * 8 + 1 + 1 + 2 + 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn permute_keeps_every_array_in_step() {
        let mut p = Particles::<2>::default();
        for i in 0..5 {
            let x = i as f64;
            p.push(
                Vector2::new(x, -x),
                1000.0 + x,
                1.0 + x,
                i as u8,
                ParticleKind::Fluid,
                i as u16,
            );
            p.velocity[i] = Vector2::new(10.0 * x, 0.0);
            p.velocity_prev[i] = Vector2::new(20.0 * x, 0.0);
            p.density_prev[i] = 2000.0 + x;
        }
        p.permute(&[4, 2, 0, 1, 3]);
        for i in 0..5 {
            let x = p.id[i] as f64;
            assert_eq!(p.position[i], Vector2::new(x, -x));
            assert_eq!(p.velocity[i][0], 10.0 * x);
            assert_eq!(p.velocity_prev[i][0], 20.0 * x);
            assert_eq!(p.density[i], 1000.0 + x);
            assert_eq!(p.density_prev[i], 2000.0 + x);
            assert_eq!(p.mass[i], 1.0 + x);
            assert_eq!(p.phase[i] as u32, p.id[i]);
            assert_eq!(p.motion[i] as u32, p.id[i]);
        }
        assert_eq!(p.id, vec![4, 2, 0, 1, 3]);
    }
}
