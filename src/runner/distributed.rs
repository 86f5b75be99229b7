//! A 2-D or 3-D dam break run over MPI (`--features mpi`, the example
//! `dam_break_mpi`): slabs along x, one per rank, gauges on rank 0, frames,
//! the stop of every rank when one fails, the run's communication figures
//! and the bit-for-bit check against the single-process solver. Touches
//! the solver and `sph_mpi`'s driver only; the options are `clap`'s, to be
//! flattened into an example's.

use crate::core::{CellOrder, Particles, Scene, Solver, SolverConfig};
use crate::eos::Tait;
use crate::kernels::WendlandC2;
use crate::rheology::Newtonian;
use nalgebra::SVector;
use sph_mpi::{Comm, Distributed, DistributedOptions};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

type BoxErr = Box<dyn std::error::Error>;

/// A scene builder of a distributed run (called once per rank, and again
/// for the check).
pub type Built<const D: usize> = Result<Scene<D, Tait, Newtonian>, BoxErr>;

/// The options of a distributed run.
#[derive(Debug, Clone, clap::Args)]
pub struct MpiRun {
    /// Solver threads per rank.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Output directory.
    #[arg(long, default_value = "out/dam_break_mpi")]
    pub out: PathBuf,
    /// VTK frames over the run (0: none).
    #[arg(long, default_value_t = 10)]
    pub frames: usize,
    /// Compare with the single-process solver, bit for bit, on rank 0.
    #[arg(long)]
    pub check: bool,
    /// Check after every step that each particle has one owner.
    #[arg(long)]
    pub check_ownership: bool,
    /// Poison one fluid particle (velocity NaN) before this step.
    #[arg(long)]
    pub fail_at_step: Option<u64>,
    /// A row of gauges every this many steps (each row is a few
    /// collectives).
    #[arg(long, default_value_t = 10)]
    pub gauge_every: u64,
    /// Run the plain threaded solver instead (no driver, default order).
    #[arg(long)]
    pub plain: bool,
    /// With `--plain`: the driver's order settings (by id, a reorder
    /// every step).
    #[arg(long)]
    pub id_order: bool,
}

impl MpiRun {
    /// Runs `scene` (Wendland C2 of smoothing length `h`) to `t_end` over
    /// `comm`: the plain solver on rank 0 with `--plain`, else the
    /// distributed run and, with `--check`, its comparison. A rank whose
    /// step fails says so, waits for the others and exits with status 1.
    pub fn run<C: Comm, const D: usize>(
        &self,
        comm: C,
        scene: impl Fn() -> Built<D>,
        h: f64,
        mut config: SolverConfig,
        t_end: f64,
    ) -> Result<(), BoxErr> {
        config.threads = Some(self.threads);
        let (rank, size) = (comm.rank(), comm.size());
        let kernel = WendlandC2::<D>::new(h)?;
        if self.plain {
            return if rank == 0 {
                self.plain(scene()?, kernel, config, t_end)
            } else {
                Ok(())
            };
        }
        let options = DistributedOptions {
            check_ownership: self.check_ownership,
            failure_dir: Some(self.out.join("last_good")),
            ..DistributedOptions::default()
        };
        let scene0 = scene()?;
        let poison = first_fluid_id(&scene0.particles);
        let mut run = Distributed::new(scene0, kernel, config.clone(), None, comm, options)?;
        if rank == 0 {
            println!(
                "dam_break_mpi: {D}-D, {} particles on {size} ranks ({} threads each), halo {:.4} m, slabs along axis {} cut at {:?}",
                run.total(),
                self.threads,
                run.halo_width(),
                run.slabs().axis,
                run.slabs().cuts
            );
        }
        self.steps(&mut run, poison, t_end)?;
        // Every rank takes part in gathering the state.
        let state = run.global_state();
        if self.check && rank == 0 {
            check(
                &state.particles,
                run.removed(),
                run.steps(),
                size,
                scene()?,
                h,
                config,
                self.targets(t_end),
            )?;
        }
        Ok(())
    }

    /// The plain threaded solver, timed (`--plain`).
    fn plain<const D: usize>(
        &self,
        scene: Scene<D, Tait, Newtonian>,
        kernel: WendlandC2<D>,
        mut config: SolverConfig,
        t_end: f64,
    ) -> Result<(), BoxErr> {
        if self.id_order {
            config.cell_order = CellOrder::Id;
            config.reorder_interval = 1;
        }
        let mut s = Solver::new(scene, kernel, config)?;
        let start = Instant::now();
        s.run_until(t_end, |_| {})?;
        let wall = start.elapsed().as_secs_f64();
        println!(
            "plain solver: {} particles, {} steps, t = {:.3} s, wall {wall:.2} s, {:.0} ns/particle/step, {} threads",
            s.particles().len(),
            s.steps(),
            s.time(),
            wall * 1e9 / (s.particles().len() as f64 * s.steps() as f64),
            self.threads
        );
        Ok(())
    }

    /// The distributed run's steps to `t_end`, landing on every frame's
    /// time: frames, a gauge row every `gauge_every` steps, the poisoned
    /// particle of `--fail-at-step`, and the run's figures at the end.
    fn steps<C: Comm, const D: usize>(
        &self,
        run: &mut Distributed<WendlandC2<D>, Tait, Newtonian, C, D>,
        poison: u32,
        t_end: f64,
    ) -> Result<(), BoxErr> {
        let rank = run.comm().rank();
        std::fs::create_dir_all(&self.out)?;
        let mut gauges = Gauges::open(run, &self.out)?;
        let start = Instant::now();
        if self.frames > 0 {
            run.write_frame(&self.out, "dam_break_mpi")?;
        }
        for target in self.targets(t_end) {
            while run.time() < target * (1.0 - 1e-12) {
                if self.fail_at_step == Some(run.steps()) {
                    run.set_velocity(poison, SVector::<f64, D>::from_element(f64::NAN));
                }
                if let Err(e) = run.step_towards(target) {
                    // Every rank stopped at this step: each says so, then all
                    // wait for each other, so that none exits (and has mpirun
                    // abort the rest) before every message is out.
                    // The message also goes to a file per rank: mpirun may drop
                    // the output of the ranks it aborts.
                    eprintln!("dam_break_mpi (rank {rank}): {e}");
                    std::fs::write(
                        self.out.join(format!("stopped_{rank}.txt")),
                        format!("{e}\n"),
                    )?;
                    run.comm().gather_u64(0);
                    std::process::exit(1);
                }
                if run.steps() % self.gauge_every.max(1) == 0 {
                    gauges.row(run)?;
                }
            }
            if self.frames > 0 {
                run.write_frame(&self.out, "dam_break_mpi")?;
            }
        }
        self.figures(run, start.elapsed().as_secs_f64());
        Ok(())
    }

    /// The run's figures on rank 0: steps, cost, bytes sent, waits, re-cuts.
    fn figures<C: Comm, const D: usize>(
        &self,
        run: &Distributed<WendlandC2<D>, Tait, Newtonian, C, D>,
        wall: f64,
    ) {
        let (stats, steps, total) = (run.stats(), run.steps(), run.total());
        let size = run.comm().size();
        let bytes = run.comm().gather_u64(stats.bytes_sent);
        let waits = run.comm().gather_f64(stats.wait);
        if run.comm().rank() == 0 {
            let mean_bytes = bytes.iter().sum::<u64>() as f64 / size as f64 / steps.max(1) as f64;
            let wait = waits.iter().sum::<f64>() / size as f64;
            let removed = run.removed();
            println!(
                "{total} particles, {steps} steps, t = {:.4} s, wall {wall:.2} s, {:.0} ns/particle/step, {size} ranks x {} threads, {mean_bytes:.0} B sent per rank per step, {:.1} % of the wall waiting in collectives, {} re-cuts, {} removed ({:.3} % of the fluid mass)",
                run.time(),
                wall * 1e9 / (total as f64 * steps.max(1) as f64),
                self.threads,
                100.0 * wait / wall,
                stats.rebalances,
                removed.total_count(),
                100.0 * removed.largest_share()
            );
            println!("outputs in {}", self.out.display());
        }
    }

    /// The times the run lands on: every frame's, then the end.
    fn targets(&self, t_end: f64) -> Vec<f64> {
        let mut out = Vec::new();
        if self.frames > 0 {
            let dt = t_end / self.frames as f64;
            let mut t = 0.0;
            for _ in 1..self.frames {
                t += dt;
                out.push(t);
            }
        }
        out.push(t_end);
        out
    }
}

/// `<out>/gauges.csv` on rank 0 (level and bottom pressure at a tenth of
/// the tank, front, mass, kinetic energy, fewest and most particles owned).
struct Gauges<const D: usize> {
    file: Option<std::fs::File>,
    x_gauge: f64,
    probe: SVector<f64, D>,
}

impl<const D: usize> Gauges<D> {
    fn open<C: Comm>(
        run: &Distributed<WendlandC2<D>, Tait, Newtonian, C, D>,
        out: &std::path::Path,
    ) -> Result<Self, BoxErr> {
        let file = if run.comm().rank() == 0 {
            let mut f = std::fs::File::create(out.join("gauges.csv"))?;
            writeln!(
                f,
                "time_s,front_m,level_m,pressure_pa,mass,kinetic_energy_j,own_min,own_max,removed_mass_kg"
            )?;
            Some(f)
        } else {
            None
        };
        // The gauges: level and bottom pressure at a tenth of the tank.
        let (lo, hi) = run.solver().domain();
        let dx = run.solver().particle_spacing();
        let x_gauge = lo[0] + 0.1 * (hi[0] - lo[0]);
        let probe = SVector::<f64, D>::from_fn(|d, _| match d {
            0 => x_gauge,
            d if d == D - 1 => 2.0 * dx,
            _ => 0.5 * (lo[d] + hi[d]),
        });
        Ok(Self {
            file,
            x_gauge,
            probe,
        })
    }

    /// A row (collectives on every rank, written on rank 0).
    fn row<C: Comm>(
        &mut self,
        run: &Distributed<WendlandC2<D>, Tait, Newtonian, C, D>,
    ) -> std::io::Result<()> {
        let g = run.phase_gauges()[0];
        let (level, pressure) = (run.level_at(self.x_gauge), run.pressure_at(&self.probe));
        let own = run.comm().gather_u64(run.own_len() as u64);
        if let Some(f) = self.file.as_mut() {
            let (lo, hi) = (
                own.iter().min().unwrap_or(&0),
                own.iter().max().unwrap_or(&0),
            );
            writeln!(
                f,
                "{:.6e},{:.6e},{level:.6e},{pressure:.6e},{:.9e},{:.6e},{lo},{hi},{:.6e}",
                run.time(),
                g.front_x,
                g.mass,
                g.kinetic_energy,
                run.removed().total_mass()
            )?;
        }
        Ok(())
    }
}

/// Runs the single-process solver (id order, a reorder every step) to the
/// same `targets` and compares every particle of `got` (the distributed
/// run's `steps` steps on `size` ranks, by id) bit for bit.
fn check<const D: usize>(
    got: &Particles<D>,
    removed: &crate::core::RemovedParticles,
    steps: u64,
    size: usize,
    scene: Scene<D, Tait, Newtonian>,
    h: f64,
    mut config: SolverConfig,
    targets: Vec<f64>,
) -> Result<(), BoxErr> {
    config.cell_order = CellOrder::Id;
    config.reorder_interval = 1;
    let mut s = Solver::new(scene, WendlandC2::<D>::new(h)?, config)?;
    for target in targets {
        s.run_until(target, |_| {})?;
    }
    let mut want = s.particles().clone();
    let mut order: Vec<u32> = (0..want.len() as u32).collect();
    order.sort_unstable_by_key(|&i| want.id[i as usize]);
    want.permute(&order);
    let total = got.len();
    let (a, b) = (removed, s.removed());
    if a.count != b.count
        || a.mass
            .iter()
            .zip(&b.mass)
            .any(|(x, y)| x.to_bits() != y.to_bits())
    {
        return Err(format!(
            "check: removed {:?} particles ({:?} kg) against one process's {:?} ({:?} kg)",
            a.count, a.mass, b.count, b.mass
        )
        .into());
    }
    match first_difference(got, &want) {
        None if s.steps() == steps => println!(
            "check: {size} ranks = one process, bit for bit ({total} particles, {} removed, {steps} steps)",
            b.total_count()
        ),
        None => return Err(format!("check: {steps} steps against {}", s.steps()).into()),
        Some(id) => return Err(format!("check: particle id {id} differs").into()),
    }
    Ok(())
}

fn first_fluid_id<const D: usize>(p: &Particles<D>) -> u32 {
    (0..p.len())
        .filter(|&i| p.kind[i].is_fluid())
        .map(|i| p.id[i])
        .max()
        .unwrap_or(0)
}

fn first_difference<const D: usize>(a: &Particles<D>, b: &Particles<D>) -> Option<u32> {
    if a.len() != b.len() {
        return Some(u32::MAX);
    }
    (0..a.len())
        .find(|&i| {
            a.id[i] != b.id[i]
                || a.density[i].to_bits() != b.density[i].to_bits()
                || (0..D).any(|d| {
                    a.position[i][d].to_bits() != b.position[i][d].to_bits()
                        || a.velocity[i][d].to_bits() != b.velocity[i][d].to_bits()
                })
        })
        .map(|i| a.id[i])
}
