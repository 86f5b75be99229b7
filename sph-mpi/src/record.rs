//! The wire format of a particle: its whole state, little-endian, fixed
//! size ([`record_bytes`]), so that a message is a plain byte vector that
//! any communicator carries.
//!
//! | bytes | field |
//! |---|---|
//! | 4 | id (`u32`) |
//! | 1 | kind (0 fluid, 1 wall, 2 moving wall) |
//! | 1 | phase |
//! | 2 | motion (`u16`) |
//! | 1 | 1: the receiver owns it; 0: a halo copy |
//! | 4 | neighbour count at the last evaluation (`u32`) |
//! | 8 × 4 | mass, density, previous density, pressure (`f64`; the
//! pressure is an output, carried for the frames) |
//! | 8 × 3D | position, velocity, previous velocity (`f64`) |

use nalgebra::SVector;
use sph_core::{ParticleKind, Particles};

/// Bytes of one record in `D` dimensions.
pub const fn record_bytes(d: usize) -> usize {
    4 + 1 + 1 + 2 + 1 + 4 + 8 * 4 + 8 * 3 * d
}

/// Particles with their neighbour counts: a rank's own set or its halo.
#[derive(Debug, Clone, Default)]
pub struct Set<const D: usize> {
    /// The particles.
    pub particles: Particles<D>,
    /// Neighbour count of each at the last evaluation.
    pub neighbours: Vec<u32>,
}

impl<const D: usize> Set<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// Appends particle `i` of `p` with its count.
    pub fn push_from(&mut self, p: &Particles<D>, i: usize, neighbours: u32) {
        let q = &mut self.particles;
        q.position.push(p.position[i]);
        q.velocity.push(p.velocity[i]);
        q.density.push(p.density[i]);
        q.mass.push(p.mass[i]);
        q.phase.push(p.phase[i]);
        q.kind.push(p.kind[i]);
        q.motion.push(p.motion[i]);
        q.id.push(p.id[i]);
        q.velocity_prev.push(p.velocity_prev[i]);
        q.density_prev.push(p.density_prev[i]);
        self.neighbours.push(neighbours);
    }

    /// An empty set with room for `n` particles.
    pub fn with_capacity(n: usize) -> Self {
        let mut s = Self::default();
        s.reserve(n);
        s
    }

    /// Room for `n` more particles in every array.
    pub fn reserve(&mut self, n: usize) {
        let q = &mut self.particles;
        q.position.reserve(n);
        q.velocity.reserve(n);
        q.density.reserve(n);
        q.mass.reserve(n);
        q.phase.reserve(n);
        q.kind.reserve(n);
        q.motion.reserve(n);
        q.id.reserve(n);
        q.velocity_prev.reserve(n);
        q.density_prev.reserve(n);
        self.neighbours.reserve(n);
    }

    /// Appends every particle of `other`.
    pub fn append(&mut self, other: &Set<D>) {
        self.extend_where(&other.particles, &other.neighbours, |_| true);
    }

    /// Appends the particles `i` of `p` (with counts `neighbours`) for
    /// which `keep(i)`, array by array.
    pub fn extend_where(
        &mut self,
        p: &Particles<D>,
        neighbours: &[u32],
        keep: impl Fn(usize) -> bool,
    ) {
        fn ext<T: Copy>(dst: &mut Vec<T>, src: &[T], keep: &impl Fn(usize) -> bool) {
            dst.extend(
                src.iter()
                    .enumerate()
                    .filter(|(i, _)| keep(*i))
                    .map(|(_, v)| *v),
            );
        }
        let q = &mut self.particles;
        ext(&mut q.position, &p.position, &keep);
        ext(&mut q.velocity, &p.velocity, &keep);
        ext(&mut q.density, &p.density, &keep);
        ext(&mut q.mass, &p.mass, &keep);
        ext(&mut q.phase, &p.phase, &keep);
        ext(&mut q.kind, &p.kind, &keep);
        ext(&mut q.motion, &p.motion, &keep);
        ext(&mut q.id, &p.id, &keep);
        ext(&mut q.velocity_prev, &p.velocity_prev, &keep);
        ext(&mut q.density_prev, &p.density_prev, &keep);
        ext(&mut self.neighbours, neighbours, &keep);
    }
}

/// Appends the record of particle `i` of `set`, at pressure `pressure`
/// (Pa), to `out`.
pub fn encode<const D: usize>(
    set: &Set<D>,
    i: usize,
    owned: bool,
    pressure: f64,
    out: &mut Vec<u8>,
) {
    let p = &set.particles;
    out.extend_from_slice(&p.id[i].to_le_bytes());
    out.push(p.kind[i] as u8);
    out.push(p.phase[i]);
    out.extend_from_slice(&p.motion[i].to_le_bytes());
    out.push(owned as u8);
    out.extend_from_slice(&set.neighbours[i].to_le_bytes());
    for v in [p.mass[i], p.density[i], p.density_prev[i], pressure] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [&p.position[i], &p.velocity[i], &p.velocity_prev[i]] {
        for c in v.iter() {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
}

/// Decodes the records of `bytes` into `own` (owned flag set; their
/// pressures into `own_pressure`) and `halo`.
///
/// # Panics
/// When `bytes` is not a whole number of records or holds an unknown kind:
/// a message this module did not write, a bug, not an input.
pub fn decode<const D: usize>(
    bytes: &[u8],
    own: &mut Set<D>,
    own_pressure: &mut Vec<f64>,
    halo: &mut Set<D>,
) {
    let size = record_bytes(D);
    assert_eq!(bytes.len() % size, 0, "a whole number of records");
    for r in bytes.chunks_exact(size) {
        let u32_at = |at: usize| u32::from_le_bytes(r[at..at + 4].try_into().expect("4 bytes"));
        let f64_at = |at: usize| f64::from_le_bytes(r[at..at + 8].try_into().expect("8 bytes"));
        let kind = match r[4] {
            0 => ParticleKind::Fluid,
            1 => ParticleKind::Wall,
            2 => ParticleKind::MovingWall,
            k => panic!("particle record with kind {k}"),
        };
        let dst = if r[8] == 1 {
            own_pressure.push(f64_at(37));
            &mut *own
        } else {
            &mut *halo
        };
        let vec_at = |at: usize| SVector::<f64, D>::from_fn(|d, _| f64_at(at + 8 * d));
        let base = 13 + 32;
        let q = &mut dst.particles;
        q.id.push(u32_at(0));
        q.kind.push(kind);
        q.phase.push(r[5]);
        q.motion.push(u16::from_le_bytes([r[6], r[7]]));
        dst.neighbours.push(u32_at(9));
        q.mass.push(f64_at(13));
        q.density.push(f64_at(21));
        q.density_prev.push(f64_at(29));
        q.position.push(vec_at(base));
        q.velocity.push(vec_at(base + 8 * D));
        q.velocity_prev.push(vec_at(base + 16 * D));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn a_record_round_trips_every_field_bit_for_bit() {
        let mut set = Set::<3>::default();
        set.particles.push(
            Vector3::new(0.1, -2.5e-7, 1.0 / 3.0),
            1000.0 + 1e-12,
            0.25,
            3,
            ParticleKind::MovingWall,
            7,
        );
        set.particles.id[0] = 123_456;
        set.particles.velocity[0] = Vector3::new(1.0, f64::MIN_POSITIVE, -0.0);
        set.particles.velocity_prev[0] = Vector3::new(-3.0, 4.0, 5.5);
        set.particles.density_prev[0] = 999.5;
        set.neighbours.push(42);
        let mut bytes = Vec::new();
        encode(&set, 0, true, 2.5e4, &mut bytes);
        encode(&set, 0, false, -1.0, &mut bytes);
        assert_eq!(bytes.len(), 2 * record_bytes(3));
        let (mut own, mut halo) = (Set::<3>::default(), Set::<3>::default());
        let mut pressure = Vec::new();
        decode(&bytes, &mut own, &mut pressure, &mut halo);
        assert_eq!(pressure, [2.5e4]);
        for got in [&own, &halo] {
            assert_eq!(got.len(), 1);
            let (p, q) = (&got.particles, &set.particles);
            assert_eq!(p.id, q.id);
            assert_eq!(p.kind, q.kind);
            assert_eq!(p.phase, q.phase);
            assert_eq!(p.motion, q.motion);
            assert_eq!(got.neighbours, set.neighbours);
            assert_eq!(p.mass[0].to_bits(), q.mass[0].to_bits());
            assert_eq!(p.density[0].to_bits(), q.density[0].to_bits());
            assert_eq!(p.density_prev[0].to_bits(), q.density_prev[0].to_bits());
            for d in 0..3 {
                assert_eq!(p.position[0][d].to_bits(), q.position[0][d].to_bits());
                assert_eq!(p.velocity[0][d].to_bits(), q.velocity[0][d].to_bits());
                assert_eq!(
                    p.velocity_prev[0][d].to_bits(),
                    q.velocity_prev[0][d].to_bits()
                );
            }
        }
    }
}
