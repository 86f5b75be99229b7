//! Observables: per-phase front, height, energy and mass; level and
//! pressure probes; CSV gauge files; the one-line run summary.

use crate::config::{BoundaryModel, Integrator, Precision};
use crate::solver::Solver;
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::Rheology;
use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Gauges of one phase at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseGauges {
    /// Leading edge of the front along x (m): the largest x of a fluid
    /// particle of the phase that has at least `gauge_min_neighbours`
    /// neighbours, plus Δx/2 (the edge of its lattice cell, so a column of
    /// width a starts at exactly a). NaN when no particle qualifies.
    pub front_x: f64,
    /// Highest point (m): largest vertical coordinate of such a particle plus Δx/2.
    pub max_height: f64,
    /// Kinetic energy `Σ ½ m v²` (J; J/m per unit depth in 2-D).
    pub kinetic_energy: f64,
    /// Total mass (kg; kg/m per unit depth in 2-D).
    pub mass: f64,
    /// Number of fluid particles of the phase.
    pub particles: usize,
}

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    /// Mass of each phase (kg, or kg/m in 2-D), in material order: the
    /// masses of [`phase_gauges`](Self::phase_gauges), which a run
    /// conserves exactly (particle masses are constant).
    pub fn phase_masses(&self) -> Vec<f64> {
        self.phase_gauges().iter().map(|g| g.mass).collect()
    }

    /// Gauges of every phase (index = phase).
    pub fn phase_gauges(&self) -> Vec<PhaseGauges> {
        let p = self.particles();
        let rates = self.rates();
        let min_nb = self.config().gauge_min_neighbours as u32;
        let half = 0.5 * self.particle_spacing();
        let z = D - 1;
        let mut out = vec![
            PhaseGauges {
                front_x: f64::NEG_INFINITY,
                max_height: f64::NEG_INFINITY,
                kinetic_energy: 0.0,
                mass: 0.0,
                particles: 0,
            };
            self.materials().len()
        ];
        // Masses in fixed point (see `MassSum`): the same bits in any order.
        let mut mass = vec![MassSum::new(&p.mass); out.len()];
        // Sequential in storage order: deterministic sums.
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            let g = &mut out[p.phase[i] as usize];
            g.particles += 1;
            mass[p.phase[i] as usize].add(p.mass[i]);
            g.kinetic_energy += 0.5 * p.mass[i] * p.velocity[i].norm_squared();
            if rates[i].neighbours >= min_nb {
                g.front_x = g.front_x.max(p.position[i][0] + half);
                g.max_height = g.max_height.max(p.position[i][z] + half);
            }
        }
        for (g, m) in out.iter_mut().zip(&mass) {
            g.mass = m.total();
            if g.front_x == f64::NEG_INFINITY {
                g.front_x = f64::NAN;
                g.max_height = f64::NAN;
            }
        }
        out
    }

    /// Water level at horizontal position `x` (m, first axis; in 3-D on the
    /// line through the middle of the domain's other horizontal axis), as a
    /// wave probe reads it: see [`level_at_point`](Self::level_at_point).
    pub fn level_at(&self, x: f64) -> f64 {
        let (lo, hi) = self.domain();
        let mut p = (lo + hi) * 0.5;
        p[0] = x;
        self.level_at_point(&p)
    }

    /// Water level (m) on the vertical line through `point` (its vertical
    /// coordinate ignored): the height of the wetted column above the floor.
    ///
    /// With the fluid fraction `φ(z) = Σ_b V_b W(|r − r_b|)` over fluid
    /// particles of every phase (1 inside the fluid, ½ at a free surface,
    /// 0 in air), sampled every Δx/4 upwards from the floor, the level is
    /// the first height where `φ` falls below ½ above the water that
    /// touches the floor (linearly interpolated between samples). The water
    /// touches the floor when `φ ≥ ½` somewhere within two kernel supports
    /// above it (the DBC gap is 1.5–2 Δx). So a splash blob flying over the
    /// probe does not count, and a dry probe reads the floor height. The
    /// floor is the top face of the stack of boundary particles under the
    /// line (within Δx of it, contiguous from the lowest one; the lowest
    /// of the columns it reaches, so that a line on or along a side wall's
    /// face does not take the wall for the floor: the floor's last column
    /// is up to 3/4 Δx from the face when the tank's length is not a
    /// multiple of Δx), or the bottom of the domain where there is none.
    pub fn level_at_point(&self, point: &SVector<f64, D>) -> f64 {
        let p = self.particles();
        let k = self.kernel();
        let dx = self.particle_spacing();
        let support = k.support_radius();
        let z = D - 1;
        let (lo, hi) = self.domain();
        let horizontal = |x: &SVector<f64, D>| -> f64 {
            (0..z)
                .map(|d| (x[d] - point[d]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        // The floor: for each column of boundary particles within Δx of
        // the line, the top of its stack contiguous upwards from its lowest
        // particle; the lowest such top (a line along a side wall's face
        // touches the wall's column and the floor's: the floor counts).
        let mut walls: Vec<(i64, f64)> = (0..p.len())
            .filter(|&i| !p.kind[i].is_fluid() && horizontal(&p.position[i]) <= (1.0 + 1e-9) * dx)
            .map(|i| {
                let x = &p.position[i];
                // Column key: the horizontal coordinates in units of Δx/4.
                let key = (0..z).fold(0i64, |acc, d| {
                    acc.wrapping_mul(1_000_003)
                        .wrapping_add((x[d] / (0.25 * dx)).round() as i64)
                });
                (key, x[z])
            })
            .collect();
        walls.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut floor = f64::INFINITY;
        let mut j = 0;
        while j < walls.len() {
            let key = walls[j].0;
            let mut top = walls[j].1;
            let mut stacked = true;
            j += 1;
            while j < walls.len() && walls[j].0 == key {
                if stacked && walls[j].1 - top <= 1.5 * dx {
                    top = walls[j].1;
                } else {
                    stacked = false;
                }
                j += 1;
            }
            floor = floor.min(top + 0.5 * dx);
        }
        if !floor.is_finite() {
            floor = lo[z];
        }
        // Fluid within one support of the line, by height.
        let mut strip: Vec<(f64, f64, SVector<f64, D>)> = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && horizontal(&p.position[i]) < support)
            .map(|i| (p.position[i][z], p.mass[i] / p.density[i], p.position[i]))
            .collect();
        strip.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(&(top, ..)) = strip.last() else {
            return floor;
        };
        let step = 0.25 * dx;
        let mut first = 0;
        let mut phi = |y: f64| -> f64 {
            while first < strip.len() && strip[first].0 <= y - support {
                first += 1;
            }
            let mut q = *point;
            q[z] = y;
            let mut sum = 0.0;
            for (yb, vol, x) in &strip[first..] {
                if *yb >= y + support {
                    break;
                }
                let r = (q - x).norm();
                if r < support {
                    sum += vol * k.w(r);
                }
            }
            sum
        };
        let end = (top + support).min(hi[z]);
        let mut y = floor;
        let mut wet = false;
        let mut prev = (floor, 0.0);
        while y <= end {
            let f = phi(y);
            if !wet {
                if f >= 0.5 {
                    wet = true;
                } else if y > floor + 2.0 * support {
                    return floor;
                }
            } else if f < 0.5 {
                // Linear interpolation of the crossing of ½.
                let (y0, f0) = prev;
                return y0 + (y - y0) * (f0 - 0.5) / (f0 - f);
            }
            prev = (y, f);
            y += step;
        }
        if wet {
            end
        } else {
            floor
        }
    }

    /// Highest fluid particle (any phase, with at least
    /// `gauge_min_neighbours` neighbours) within Δx of `x`, plus Δx/2; NaN
    /// where there is none. (The level gauge of earlier releases: a splash
    /// blob over the probe reads as the level.)
    pub fn highest_particle_at(&self, x: f64) -> f64 {
        let p = self.particles();
        let rates = self.rates();
        let dx = self.particle_spacing();
        let min_nb = self.config().gauge_min_neighbours as u32;
        let z = D - 1;
        let mut top = f64::NEG_INFINITY;
        for i in 0..p.len() {
            if p.kind[i].is_fluid()
                && rates[i].neighbours >= min_nb
                && (p.position[i][0] - x).abs() <= dx
            {
                top = top.max(p.position[i][z]);
            }
        }
        if top == f64::NEG_INFINITY {
            f64::NAN
        } else {
            top + 0.5 * dx
        }
    }

    /// Pressure at `point` (Pa) by Shepard interpolation over fluid
    /// particles, `Σ p_b V_b W / Σ V_b W`; `None` where no fluid is within
    /// the kernel support.
    pub fn pressure_at(&self, point: &SVector<f64, D>) -> Option<f64> {
        let p = self.particles();
        let k = self.kernel();
        let s2 = k.support_radius().powi(2);
        let pr = self.pressure();
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..p.len() {
            if !p.kind[i].is_fluid() {
                continue;
            }
            let r2 = (point - p.position[i]).norm_squared();
            if r2 < s2 {
                let w = k.w(r2.sqrt()) * p.mass[i] / p.density[i];
                num += pr[i] * w;
                den += w;
            }
        }
        (den > 0.0).then(|| num / den)
    }

    /// Pressure (Pa) read by a flush-mounted sensor at `point` on a wall
    /// face: under mDBC the linear fit of the fluid pressures around the
    /// point (the ghost-node fit, [`fitted_pressure_at`](Self::fitted_pressure_at)),
    /// under DBC the Shepard mean of the nearest fluid
    /// ([`pressure_at`](Self::pressure_at); DBC's gap keeps the fluid
    /// 1.5–2 Δx off the face, so a fit would extrapolate across it).
    pub fn wall_pressure_at(&self, point: &SVector<f64, D>) -> Option<f64> {
        match self.config().boundary {
            BoundaryModel::Dbc => self.pressure_at(point),
            BoundaryModel::Mdbc { .. } => self.fitted_pressure_at(point),
        }
    }

    /// The one-line run summary so far.
    pub fn summary(&self) -> RunSummary {
        RunSummary {
            particles: self.particles().len(),
            steps: self.steps(),
            simulated_time: self.time(),
            wall_time: self.wall_time(),
            threads: self.threads(),
            evaluations_per_step: self.evaluations_per_step(),
            integrator: self.config().integrator,
            precision: self.config().precision,
            removed_particles: self.removed().total_count(),
            removed_mass: self.removed().total_mass(),
            removed_share: self.removed().largest_share(),
        }
    }
}

/// Cost of a run: printed as the one-line summary every example ends with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Particles (fluid and boundary).
    pub particles: usize,
    /// Time steps.
    pub steps: u64,
    /// Simulated time (s).
    pub simulated_time: f64,
    /// Wall time in the solver (s).
    pub wall_time: f64,
    /// Worker threads.
    pub threads: usize,
    /// Force evaluations per step (2 Symplectic, 1 Verlet).
    pub evaluations_per_step: usize,
    /// Time integration scheme.
    pub integrator: Integrator,
    /// The pair sweep's arithmetic (named in the line when `f32`).
    pub precision: Precision,
    /// Fluid particles removed out of the domain
    /// ([`Solver::removed`]).
    pub removed_particles: u64,
    /// Their mass (kg; kg/m in 2-D).
    pub removed_mass: f64,
    /// The largest share of a phase's initial fluid mass removed (0 to 1).
    pub removed_share: f64,
}

impl RunSummary {
    /// Wall nanoseconds per particle per step.
    pub fn ns_per_particle_step(&self) -> f64 {
        if self.steps == 0 || self.particles == 0 {
            return f64::NAN;
        }
        self.wall_time * 1e9 / (self.particles as f64 * self.steps as f64)
    }
}

impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "particles {}, steps {}, simulated {:.4} s, wall {:.2} s, {:.0} ns/particle/step ({}, {} force evaluations/step{}), removed {} ({:.3e} kg, {:.4} % of a phase), threads {}",
            self.particles,
            self.steps,
            self.simulated_time,
            self.wall_time,
            self.ns_per_particle_step(),
            match self.integrator {
                Integrator::Symplectic => "Symplectic".to_string(),
                Integrator::Verlet { euler_interval } =>
                    format!("Verlet, Euler every {euler_interval} steps"),
            },
            self.evaluations_per_step,
            match self.precision {
                Precision::F64 => "",
                Precision::F32 => ", pair sweep in f32",
            },
            self.removed_particles,
            self.removed_mass,
            100.0 * self.removed_share,
            self.threads,
        )
    }
}

/// What the probes of a [`GaugeWriter`] read at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbeReadings {
    /// Water level per level probe (m).
    pub levels: Vec<f64>,
    /// Wall pressure per pressure probe (Pa; NaN where no fluid is near).
    pub pressures: Vec<f64>,
}

/// Writes gauges to a CSV file, one row per call to [`record`](Self::record).
///
/// Columns: `time_s,front_x_m,max_height_m,kinetic_energy_j,mass_kg` (each
/// suffixed `_p<N>` when there is more than one phase), then
/// `level_<x>_m` for every level probe ([`Solver::level_at`]), then
/// `pressure_<x>_<y>_pa` for every wall pressure sensor
/// ([`Solver::wall_pressure_at`]), then (with
/// [`with_removed_mass`](Self::with_removed_mass)) `removed_mass_kg` per
/// phase; each name is followed by the gauge's definition in parentheses.
pub struct GaugeWriter {
    out: BufWriter<File>,
    phases: usize,
    probes: Vec<Vec<f64>>,
    pressure_probes: Vec<Vec<f64>>,
    /// Whether the removed-mass columns are written.
    removed: bool,
}

impl GaugeWriter {
    /// Creates the file and writes the header.
    pub fn create(path: &Path, phases: usize, level_probes: &[f64]) -> std::io::Result<Self> {
        Self::with_pressure_probes(path, phases, level_probes, &[])
    }

    /// As [`create`](Self::create), adding one `pressure_<x>_<y>[_<z>]_pa`
    /// column per point (the wall sensor of [`Solver::wall_pressure_at`],
    /// Pa; empty where no fluid is within the kernel support).
    pub fn with_pressure_probes(
        path: &Path,
        phases: usize,
        level_probes: &[f64],
        pressure_probes: &[Vec<f64>],
    ) -> std::io::Result<Self> {
        let level: Vec<Vec<f64>> = level_probes.iter().map(|&x| vec![x]).collect();
        Self::with_probes(path, phases, &level, pressure_probes)
    }

    /// As [`with_pressure_probes`](Self::with_pressure_probes), with level
    /// probes given as points: `[x]` reads [`Solver::level_at`] (column
    /// `level_<x>_m`), `[x, y]` (3-D) [`Solver::level_at_point`] (column
    /// `level_<x>_<y>_m`).
    pub fn with_probes(
        path: &Path,
        phases: usize,
        level_probes: &[Vec<f64>],
        pressure_probes: &[Vec<f64>],
    ) -> std::io::Result<Self> {
        Self::with_removed_mass(path, phases, level_probes, pressure_probes, false)
    }

    /// As [`with_probes`](Self::with_probes), with `removed` one
    /// `removed_mass_kg` column per phase last (suffixed `_p<N>` with more
    /// than one phase): the fluid mass taken out of the domain so far
    /// ([`Solver::removed`]; kg, kg/m in 2-D).
    pub fn with_removed_mass(
        path: &Path,
        phases: usize,
        level_probes: &[Vec<f64>],
        pressure_probes: &[Vec<f64>],
        removed: bool,
    ) -> std::io::Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let mut out = BufWriter::new(File::create(path)?);
        let mut header = vec!["time_s".to_string()];
        for p in 0..phases {
            let sfx = if phases > 1 {
                format!("_p{p}")
            } else {
                String::new()
            };
            for c in ["front_x_m", "max_height_m", "kinetic_energy_j", "mass_kg"] {
                header.push(format!("{c}{sfx}"));
            }
        }
        // Each gauge's definition in its column name.
        for p in level_probes {
            let coords: Vec<String> = p.iter().map(|c| c.to_string()).collect();
            header.push(format!(
                "level_{}_m (wetted height: first phi < 1/2 above the water on the floor)",
                coords.join("_")
            ));
        }
        for p in pressure_probes {
            let coords: Vec<String> = p.iter().map(|c| c.to_string()).collect();
            header.push(format!(
                "pressure_{}_pa (wall sensor: mDBC linear fit at the point or DBC Shepard mean of the fluid)",
                coords.join("_")
            ));
        }
        if removed {
            for p in 0..phases {
                let sfx = if phases > 1 {
                    format!("_p{p}")
                } else {
                    String::new()
                };
                header.push(format!(
                    "removed_mass_kg{sfx} (fluid mass taken out of the domain so far)"
                ));
            }
        }
        writeln!(out, "{}", header.join(","))?;
        Ok(Self {
            out,
            phases,
            probes: level_probes.to_vec(),
            pressure_probes: pressure_probes.to_vec(),
            removed,
        })
    }

    /// Appends one row for the solver's current state and returns the
    /// probes' readings.
    pub fn record<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        solver: &Solver<K, E, R, D>,
    ) -> std::io::Result<ProbeReadings> {
        let g = solver.phase_gauges();
        let mut row = vec![format!("{:.6e}", solver.time())];
        for ph in g.iter().take(self.phases) {
            row.push(format!("{:.6e}", ph.front_x));
            row.push(format!("{:.6e}", ph.max_height));
            row.push(format!("{:.6e}", ph.kinetic_energy));
            row.push(format!("{:.9e}", ph.mass));
        }
        let point_of = |coords: &[f64]| {
            let mut point = SVector::<f64, D>::zeros();
            for (d, c) in coords.iter().take(D).enumerate() {
                point[d] = *c;
            }
            point
        };
        let mut readings = ProbeReadings::default();
        for probe in &self.probes {
            let level = match probe.as_slice() {
                [x] => solver.level_at(*x),
                coords => solver.level_at_point(&point_of(coords)),
            };
            row.push(format!("{level:.6e}"));
            readings.levels.push(level);
        }
        for p in &self.pressure_probes {
            let pressure = solver.wall_pressure_at(&point_of(p));
            row.push(pressure.map_or(String::new(), |v| format!("{v:.6e}")));
            readings.pressures.push(pressure.unwrap_or(f64::NAN));
        }
        if self.removed {
            let r = solver.removed();
            for p in 0..self.phases {
                row.push(format!("{:.9e}", r.mass.get(p).copied().unwrap_or(0.0)));
            }
        }
        writeln!(self.out, "{}", row.join(","))?;
        Ok(readings)
    }

    /// Writes a row as it is (rows of an earlier part of the run, kept
    /// when it is resumed).
    pub fn write_row(&mut self, row: &str) -> std::io::Result<()> {
        writeln!(self.out, "{row}")
    }

    /// Flushes buffered rows to disk.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// A sum of particle masses that does not depend on the order of its
/// terms: each mass is rounded once to a multiple of `2^(e − 62)`, with
/// `2^e` above the largest mass of the scene, and added exactly in an
/// `i128`. Particles are reordered as they move, and with masses that
/// differ from particle to particle (tiled masses) a floating-point sum in
/// storage order would change in its last bits when nothing was gained or
/// lost; this one stays the same bits while the particles keep their
/// masses. Its rounding is below `2^-62` of the largest mass per term.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MassSum {
    scale: f64,
    sum: i128,
}

impl MassSum {
    /// A zero sum scaled for the masses `all`.
    pub(crate) fn new(all: &[f64]) -> Self {
        let largest = all.iter().copied().fold(0.0f64, f64::max);
        let e = if largest > 0.0 && largest.is_finite() {
            largest.log2().ceil() as i32 + 1
        } else {
            0
        };
        Self {
            scale: 2f64.powi(62 - e),
            sum: 0,
        }
    }

    /// Adds one mass.
    pub(crate) fn add(&mut self, m: f64) {
        self.sum += (m * self.scale).round() as i128;
    }

    /// The sum (kg; kg/m in 2-D).
    pub(crate) fn total(&self) -> f64 {
        self.sum as f64 / self.scale
    }
}
