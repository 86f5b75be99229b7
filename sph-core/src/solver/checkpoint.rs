//! Checkpoints: the complete state of a running solver in one file, from
//! which a solver built from the same scene resumes bit for bit.
//!
//! What a step reads from the past is all in the particles: positions,
//! velocities and densities, the previous velocities and densities of the
//! Verlet scheme, masses, phases, kinds, motions and ids, in storage order
//! (the order sums are taken in). With the step number (the Verlet Euler
//! steps, the filter's interval and the reordering interval count it) and
//! the time, that is the state; everything else a solver holds is derived
//! from it at each evaluation. The counters of the filter and of the
//! modified dynamic boundaries and the wall time are kept too, so that
//! summaries go on counting.
//!
//! Since version 2 a checkpoint also holds what the run removed
//! ([`LeavePolicy::Remove`](crate::LeavePolicy::Remove)): the count and mass
//! per phase and the first removal; its particles are those left, `n` at
//! most the scene's count, each the scene's particle of its id. Version 1
//! files (no removals) are still read.
//!
//! # Format (version 2, little-endian)
//!
//! | offset | bytes | content |
//! |---|---|---|
//! | 0 | 8 | magic `SPHCKPT\0` |
//! | 8 | 4 | format version (`u32`, 1) |
//! | 12 | 4 | dimension `D` (`u32`) |
//! | 16 | 8 | particle count `n` (`u64`) |
//! | 24 | 8 | step (`u64`) |
//! | 32 | 8 | simulated time (`f64`, s) |
//! | 40 | 8 | wall time so far (`f64`, s) |
//! | 48 | 8 | set-up fingerprint (`u64`, FNV-1a of the materials, motions, kernel and numerics) |
//! | 56 | 48 | counters: filter applications, filtered, fallbacks; mDBC linear, Shepard, dry (`u64` each) |
//! | 104 | 4 | phases `P` (`u32`; version 2 on) |
//! | 108 | 16 P | per phase: particles removed (`u64`), their mass (`f64`, kg; kg/m in 2-D) |
//! | 108 + 16 P | 24 + 8 D | first removal: id (`u32`, `u32::MAX`: none), phase (`u32`), step (`u64`), time (`f64`, s), position (`f64` × D) |
//! | 132 + 16 P + 8 D | … | `id` (`u32` × n), `phase` (`u8` × n), `kind` (`u8` × n), `motion` (`u16` × n), `mass` (`f64` × n), `position`, `velocity`, `velocity_prev` (`f64` × nD each), `density`, `density_prev` (`f64` × n each) |
//! | end − 4 | 4 | CRC-32 of every byte before it |
//!
//! The layout is written by hand rather than through a serialisation crate
//! so that it is fixed by this table, not by a crate's encoding, and can be
//! read from any language. A file is written to a temporary name and
//! renamed over the target once complete and synced, so an interrupted
//! write never leaves a damaged checkpoint; a truncated, damaged or foreign
//! file, or one of another set-up, is refused with its reason.

use super::Solver;
use crate::error::CheckpointError;
use crate::particles::ParticleKind;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8; 8] = b"SPHCKPT\0";
/// The checkpoint format version this build writes and reads.
pub const CHECKPOINT_VERSION: u32 = 2;
const HEADER: usize = 104;

/// FNV-1a, 64 bits: a stable hash (unlike `std`'s, whose algorithm may
/// change between releases) for the set-up fingerprint.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> &'a [u8] {
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        s
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take(4).try_into().expect("4 bytes"))
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take(8).try_into().expect("8 bytes"))
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take(8).try_into().expect("8 bytes"))
    }
}

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// The fingerprint of everything a checkpoint does not hold but its
    /// state depends on: dimension, spacing, domain, gravity, materials,
    /// motions, kernel, density filter and numerics (the thread count and
    /// the memory limit excluded: results do not depend on them).
    pub fn setup_fingerprint(&self) -> u64 {
        let mut config = self.config.clone();
        config.threads = None;
        config.memory_limit = crate::memory::MemoryLimit::Unlimited;
        let text = format!(
            "D={D} dx={:e} domain={:?}..{:?} periodic={} g={:?} materials={:?} motions={:?} kernel={:?} filter={} interval={:?} config={:?}",
            self.spacing,
            self.domain_min.as_slice(),
            self.domain_max.as_slice(),
            // A periodic x alone keeps the fingerprint it had before any
            // axis could be periodic (its checkpoints still resume).
            if self.periodic[1..].iter().any(|&p| p) {
                format!("{:?}", self.periodic)
            } else {
                self.periodic[0].to_string()
            },
            self.gravity.as_slice(),
            self.materials,
            self.motions,
            self.kernel,
            self.filter.name(),
            self.filter.interval(),
            config,
        );
        // The policy for particles that leave the domain is not part of
        // the set-up (a run may resume under another), and the text stays
        // that of the releases before it.
        let text = text.replacen(
            &format!(", leave_domain: {:?}", self.config.leave_domain),
            "",
            1,
        );
        // The time step's speed floor, when off, keeps the text of the
        // releases before it.
        let text = text.replacen(", time_step_speed_factor: None", "", 1);
        // Likewise the damping zone when off.
        let text = text.replacen(", damping: None", "", 1);
        fnv1a(text.as_bytes())
    }

    /// The checkpoint of the current state (see the module doc for the
    /// layout).
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let p = &self.particles;
        let n = p.len();
        let mut out = Vec::with_capacity(HEADER + 64 + n * (8 + 8 * (5 + 3 * D)) + 4);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
        out.extend_from_slice(&(D as u32).to_le_bytes());
        out.extend_from_slice(&(n as u64).to_le_bytes());
        out.extend_from_slice(&self.step.to_le_bytes());
        out.extend_from_slice(&self.time.to_le_bytes());
        out.extend_from_slice(&self.wall_time.to_le_bytes());
        out.extend_from_slice(&self.setup_fingerprint().to_le_bytes());
        let f = self.filter_stats;
        let m = self.mdbc.stats;
        for c in [
            f.applications,
            f.filtered,
            f.fallbacks,
            m.linear,
            m.shepard,
            m.dry,
        ] {
            out.extend_from_slice(&c.to_le_bytes());
        }
        debug_assert_eq!(out.len(), HEADER);
        let r = &self.removal.removed;
        out.extend_from_slice(&(r.count.len() as u32).to_le_bytes());
        for (c, m) in r.count.iter().zip(&r.mass) {
            out.extend_from_slice(&c.to_le_bytes());
            out.extend_from_slice(&m.to_le_bytes());
        }
        let (fid, fphase, fstep, ftime, fpos) = match &r.first {
            Some(f) => (f.id, f.phase as u32, f.step, f.time, f.position.clone()),
            None => (u32::MAX, 0, 0, 0.0, vec![0.0; D]),
        };
        out.extend_from_slice(&fid.to_le_bytes());
        out.extend_from_slice(&fphase.to_le_bytes());
        out.extend_from_slice(&fstep.to_le_bytes());
        out.extend_from_slice(&ftime.to_le_bytes());
        fpos.iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
        p.id.iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        out.extend_from_slice(&p.phase);
        out.extend(p.kind.iter().map(|&k| k as u8));
        p.motion
            .iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        let f64s = |v: &mut Vec<u8>, xs: &[f64]| {
            xs.iter()
                .for_each(|x| v.extend_from_slice(&x.to_le_bytes()))
        };
        f64s(&mut out, &p.mass);
        for vs in [&p.position, &p.velocity, &p.velocity_prev] {
            for v in vs.iter() {
                f64s(&mut out, v.as_slice());
            }
        }
        f64s(&mut out, &p.density);
        f64s(&mut out, &p.density_prev);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Writes the checkpoint to `path` atomically: a temporary file in the
    /// same folder, synced, then renamed over `path`.
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        };
        let bytes = self.checkpoint_bytes();
        let mut tmp_name = path.as_os_str().to_owned();
        tmp_name.push(format!(".{}.tmp", std::process::id()));
        let tmp = std::path::PathBuf::from(tmp_name);
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()
        })();
        if let Err(e) = written.and_then(|_| std::fs::rename(&tmp, path)) {
            let _ = std::fs::remove_file(&tmp);
            return Err(io(e));
        }
        Ok(())
    }

    /// Restores the state of the checkpoint at `path` into this solver,
    /// which must have been built from the same scene, kernel, filter and
    /// numerics (thread count aside). Stepping on then gives the same bits
    /// as the run that wrote it.
    pub fn restore_checkpoint(&mut self, path: &Path) -> Result<(), CheckpointError> {
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        self.restore_from_bytes(&bytes)
    }

    /// As [`restore_checkpoint`](Self::restore_checkpoint), from bytes.
    /// Nothing changes unless every check passes.
    pub fn restore_from_bytes(&mut self, bytes: &[u8]) -> Result<(), CheckpointError> {
        if bytes.len() < 8 || &bytes[..8] != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        if bytes.len() < HEADER + 4 {
            return Err(CheckpointError::Truncated {
                expected: (HEADER + 4) as u64,
                found: bytes.len() as u64,
            });
        }
        let mut r = Reader { bytes, at: 8 };
        let version = r.u32();
        if version != CHECKPOINT_VERSION && version != 1 {
            return Err(CheckpointError::Version {
                found: version,
                supported: CHECKPOINT_VERSION,
            });
        }
        let dim = r.u32() as usize;
        let n = r.u64();
        let n_here = self.particles.len();
        let mismatch = |what: &'static str, checkpoint: u64, solver: u64| {
            Err(CheckpointError::Mismatch {
                what,
                checkpoint,
                solver,
            })
        };
        if dim != D {
            return mismatch("dimension", dim as u64, D as u64);
        }
        // Version 1 holds every particle; version 2 those left.
        if (version == 1 && n != n_here as u64) || n > n_here as u64 {
            return mismatch("particle count", n, n_here as u64);
        }
        let n = n as usize;
        let phases = self.materials.len();
        let removals = if version == 1 {
            0
        } else {
            4 + 16 * phases + 24 + 8 * D
        };
        let expected = (HEADER + removals + n * (4 + 1 + 1 + 2 + 8 + 8 * 3 * D + 8 * 2) + 4) as u64;
        if bytes.len() as u64 != expected {
            return Err(CheckpointError::Truncated {
                expected,
                found: bytes.len() as u64,
            });
        }
        let body = &bytes[..bytes.len() - 4];
        let stored = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().expect("4 bytes"));
        if crc32fast::hash(body) != stored {
            return Err(CheckpointError::Damaged);
        }
        let step = r.u64();
        let time = r.f64();
        let wall_time = r.f64();
        let fingerprint = r.u64();
        if fingerprint != self.setup_fingerprint() {
            return mismatch("set-up fingerprint", fingerprint, self.setup_fingerprint());
        }
        let counters: Vec<u64> = (0..6).map(|_| r.u64()).collect();
        let mut removed = super::RemovedParticles {
            count: vec![0; phases],
            mass: vec![0.0; phases],
            initial_mass: self.removal.removed.initial_mass.clone(),
            first: None,
        };
        if version >= 2 {
            let p_file = r.u32() as usize;
            if p_file != phases {
                return mismatch("phases", p_file as u64, phases as u64);
            }
            for k in 0..phases {
                removed.count[k] = r.u64();
                removed.mass[k] = r.f64();
            }
            let (id, phase, step, time) = (r.u32(), r.u32() as usize, r.u64(), r.f64());
            let position: Vec<f64> = (0..D).map(|_| r.f64()).collect();
            if id != u32::MAX {
                removed.first = Some(super::FirstRemoval {
                    id,
                    phase,
                    step,
                    time,
                    position,
                });
            }
        }
        let id: Vec<u32> = (0..n).map(|_| r.u32()).collect();
        let phase = r.take(n).to_vec();
        let kind_raw = r.take(n).to_vec();
        let motion: Vec<u16> = r
            .take(2 * n)
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        let mut f64s = |count: usize| -> Vec<f64> { (0..count).map(|_| r.f64()).collect() };
        let mass = f64s(n);
        let vectors = |flat: Vec<f64>| -> Vec<SVector<f64, D>> {
            flat.chunks_exact(D)
                .map(SVector::<f64, D>::from_column_slice)
                .collect()
        };
        let position = vectors(f64s(n * D));
        let velocity = vectors(f64s(n * D));
        let velocity_prev = vectors(f64s(n * D));
        let density = f64s(n);
        let density_prev = f64s(n);
        // Every particle must be the scene's particle of the same id: same
        // phase, kind, motion and mass.
        let p = &self.particles;
        let ids = p.id.iter().map(|&k| k as usize + 1).max().unwrap_or(0);
        let mut by_id = vec![usize::MAX; ids];
        for (i, &k) in p.id.iter().enumerate() {
            by_id[k as usize] = i;
        }
        let mut seen = vec![false; ids];
        for k in 0..n {
            let kind = match kind_raw[k] {
                0 => ParticleKind::Fluid,
                1 => ParticleKind::Wall,
                2 => ParticleKind::MovingWall,
                other => return mismatch("particle kind", other as u64, 0),
            };
            let j = id[k] as usize;
            if j >= ids || seen[j] || by_id[j] == usize::MAX {
                return mismatch("particle id", id[k] as u64, ids as u64);
            }
            seen[j] = true;
            let i = by_id[j];
            let same = p.phase[i] == phase[k]
                && p.kind[i] == kind
                && p.motion[i] == motion[k]
                && p.mass[i].to_bits() == mass[k].to_bits();
            if !same {
                return mismatch(
                    "particle (phase, kind, motion, mass) of id",
                    j as u64,
                    j as u64,
                );
            }
        }
        let kind: Vec<ParticleKind> = (0..n).map(|k| p.kind[by_id[id[k] as usize]]).collect();
        let p = &mut self.particles;
        p.id = id;
        p.phase = phase;
        p.kind = kind;
        p.motion = motion;
        p.mass = mass;
        p.position = position;
        p.velocity = velocity;
        p.velocity_prev = velocity_prev;
        p.density = density;
        p.density_prev = density_prev;
        self.halo.clear();
        self.pending = None;
        self.advanced = None;
        self.fit_arrays(n);
        self.removal.removed = removed;
        self.step = step;
        self.time = time;
        self.wall_time = wall_time;
        // The restored profile starts empty: its parts are this solver's.
        self.profile = super::StepProfile::default();
        self.wall_before = wall_time;
        self.filter_stats = super::FilterStats {
            applications: counters[0],
            filtered: counters[1],
            fallbacks: counters[2],
        };
        self.mdbc.stats = crate::MdbcStats {
            linear: counters[3],
            shepard: counters[4],
            dry: counters[5],
        };
        self.after_restore()
    }
}
