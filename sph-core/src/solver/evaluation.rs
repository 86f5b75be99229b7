//! One force evaluation. `evaluate_current` (and the public `evaluate_rates`)
//! updates the overburden and the moving walls' velocities, then evaluates the
//! current state; `evaluate_state` evaluates the current state (into `rates`)
//! or the Symplectic half step (into `rates_half`); the free function
//! `evaluate` is the pass itself: grid rebuild and packing into cell order,
//! mDBC boundary densities, EOS pressure, wall no-slip velocities, strain rates
//! and viscosities (with the volume fraction of a phase), the pair sweep, then
//! the rates with their reductions (`RateStats`). Reads the state it evaluates;
//! writes the grid, the packed arrays, the sums, pressure, overburden,
//! viscosity, the rates, the rate reductions, the mDBC scratch and the profile,
//! and under mDBC the boundary densities of the evaluated state.

use super::{PhaseTable, RateStats, Solver, StepProfile};
use crate::config::{
    BoundaryModel, DiffusionHydrostatic, Precision, PressureTerm, SolverConfig, ViscousStep,
};
use crate::error::SolverError;
use crate::forces::{
    for_each_neighbour, gather, tag_of, viscous_velocity_pass, FluidParams, Packed,
};
use crate::gradient_correction::CorrectionBands;
use crate::grid::NeighbourGrid;
use crate::material::Material;
use crate::mdbc::{mdbc_pass, FluidArrays, MdbcStats};
use crate::particles::ParticleKind;
use crate::parts::{keep_pool_awake, part_len, run_parts, store_changed};
use crate::rates::Rates;
use crate::strain_rate::{velocity_gradients, GradientSums};
use crate::sweep::{sweep, Sums, SweepInput};
use crate::sweep::{sweep_f32, SinglePrecision};
use nalgebra::SVector;
use sph_eos::Eos;
use sph_kernels::Kernel;
use sph_rheology::{strain_rate_magnitude, Rheology, RheologyState};
use std::time::Instant;

impl<K: Kernel<D>, E: Eos, R: Rheology, const D: usize> Solver<K, E, R, D> {
    pub(super) fn update_overburden(&mut self) {
        if self.phases.unit_weight.iter().any(|w| w.is_some()) {
            let p = &self.particles;
            self.columns.compute(
                &p.position,
                &p.phase,
                &p.kind,
                &self.phases.unit_weight,
                self.spacing,
                &mut self.overburden,
            );
        }
    }

    /// One force evaluation at the current state without advancing it:
    /// grid, pressure, viscosity and the pair sweep, as at the start of a
    /// step; [`rates`](Self::rates), [`pressure`](Self::pressure) and
    /// [`viscosity`](Self::viscosity) then describe the current state. For
    /// benchmarks and diagnostics.
    pub fn evaluate_rates(&mut self) -> Result<(), SolverError> {
        self.in_pool(|s| s.evaluate_current(false))
    }

    /// Overburden, wall velocities at the current time, and the force
    /// evaluation of the current state with its finiteness check. At the
    /// start of a step (`stepping`) under the implicit viscous step, the
    /// viscosities are not computed: only the half step's are read.
    pub(super) fn evaluate_current(&mut self, stepping: bool) -> Result<(), SolverError> {
        // Serial (see `keep_pool_awake`).
        keep_pool_awake(|| {
            self.update_overburden();
            let t = self.time;
            self.set_wall_velocities_current(t);
        });
        let viscous = !stepping || matches!(self.config.viscous_step, ViscousStep::Explicit);
        self.evaluate_state(false, viscous)?;
        self.check_rates(false)
    }

    /// One force evaluation of the current state (`half = false`, into
    /// `rates`) or of the Symplectic half step (`half = true`, into
    /// `rates_half`); with `viscous` false, without the strain rates, the
    /// viscosities and the wall no-slip velocities (see `evaluate`).
    pub(super) fn evaluate_state(&mut self, half: bool, viscous: bool) -> Result<(), SolverError> {
        let Self {
            kernel,
            materials,
            phases,
            config,
            particles,
            grid,
            half: half_state,
            overburden,
            pressure,
            viscosity,
            visc_scratch,
            packed,
            sums,
            single,
            gradients,
            correction_bands,
            rates,
            rates_half,
            profile,
            gravity,
            any_viscosity,
            mdbc,
            halo,
            ..
        } = self;
        let ctx = Ctx {
            kernel,
            materials,
            phases,
            config,
            mass: &particles.mass,
            phase: &particles.phase,
            kind: &particles.kind,
            id: &particles.id,
            wall_ghost: &mdbc.ghost,
            halo,
            gravity: *gravity,
            any_viscosity: *any_viscosity,
        };
        // The neighbour counts of the last evaluation for mDBC: the rates
        // of the current state for the half step (the half-step rates are
        // not kept in storage order across a reorder), else those this
        // evaluation overwrites.
        let (pos, vel, rho, out, previous) = if half {
            (
                &half_state.position,
                &half_state.velocity,
                &half_state.density,
                rates_half,
                Some(&rates[..]),
            )
        } else {
            (
                &particles.position,
                &particles.velocity,
                &particles.density,
                rates,
                None,
            )
        };
        let result = evaluate(
            &ctx,
            grid,
            pos,
            vel,
            rho,
            overburden,
            pressure,
            viscosity,
            visc_scratch,
            packed,
            (sums, single, gradients, correction_bands),
            out,
            profile,
            (
                &mut mdbc.cell_density,
                &mut mdbc.fluid,
                &mut mdbc.stats,
                &mut mdbc.counts_valid,
            ),
            previous,
            viscous,
        );
        match result {
            Ok(stats) => {
                self.stats = stats;
                if !self.mdbc.ghost.is_empty() {
                    // The boundary densities of this evaluation become the
                    // state's (its density rate is zero, so the step keeps
                    // them).
                    let p = &mut self.particles;
                    let dst = if half {
                        &mut self.half.density
                    } else {
                        &mut p.density
                    };
                    let (rank, cell) = (self.grid.rank(), &self.mdbc.cell_density);
                    for i in 0..dst.len() {
                        if !p.kind[i].is_fluid() {
                            let r = cell[rank[i] as usize];
                            dst[i] = r;
                            if !half {
                                p.density_prev[i] = r;
                            }
                        }
                    }
                }
                Ok(())
            }
            Err(particle) => {
                let pos = if half {
                    &self.half.position
                } else {
                    &self.particles.position
                };
                Err(self.left_domain(particle, pos))
            }
        }
    }
}

/// Read-only inputs of a force evaluation.
struct Ctx<'a, K, E, R, const D: usize> {
    kernel: &'a K,
    materials: &'a [Material<E, R>],
    phases: &'a PhaseTable,
    config: &'a SolverConfig,
    mass: &'a [f64],
    phase: &'a [u8],
    kind: &'a [ParticleKind],
    id: &'a [u32],
    /// Ghost offsets by particle id (empty without mDBC).
    wall_ghost: &'a [SVector<f64, D>],
    /// Halo particles (storage order; empty: none): their rates are
    /// computed, but they do not count for the time step.
    halo: &'a [bool],
    gravity: SVector<f64, D>,
    any_viscosity: bool,
}

/// One force evaluation: grid, pressure, packed neighbour arrays, boundary
/// rates, viscosity, fluid rates. Returns the first particle outside the
/// grid on failure.
#[allow(clippy::too_many_arguments)]
fn evaluate<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    ctx: &Ctx<'_, K, E, R, D>,
    grid: &mut NeighbourGrid<D>,
    pos: &[SVector<f64, D>],
    vel: &[SVector<f64, D>],
    rho: &[f64],
    chi: &[f64],
    pressure: &mut [f64],
    viscosity: &mut [f64],
    visc_scratch: &mut [Vec<f64>; D],
    pk: &mut Packed<D>,
    (sums, single, gradients, kgc_bands): (
        &mut Sums<D>,
        &mut SinglePrecision<D>,
        &mut GradientSums<D>,
        &mut CorrectionBands,
    ),
    rates: &mut [Rates<D>],
    prof: &mut StepProfile,
    (mdbc_cell, mdbc_fluid, mdbc_stats, mdbc_counts_valid): (
        &mut [f64],
        &mut FluidArrays<D>,
        &mut MdbcStats,
        &mut bool,
    ),
    previous: Option<&[Rates<D>]>,
    viscous_pass: bool,
) -> Result<RateStats, usize> {
    let mut clock = Instant::now();
    let mut lap = |slot: &mut f64| {
        let now = Instant::now();
        *slot += (now - clock).as_secs_f64();
        clock = now;
    };
    grid.build(pos).map_err(|e| e.particle)?;
    let grid = &*grid;
    let mats = ctx.materials;
    let phase = ctx.phase;
    let kind = ctx.kind;
    let mass = ctx.mass;
    let kernel = ctx.kernel;
    let n = pos.len();
    let fluid = |i: usize| kind[i].is_fluid();
    // Gather what the pair loops read about a neighbour into arrays in cell
    // order: the loops then stream through memory, several lanes at a time.
    let sorted = grid.sorted();
    let at = |k: usize| sorted[k] as usize;
    {
        let Packed {
            pos: pk_pos,
            vel: pk_vel,
            density,
            inv_density,
            volume: pk_volume,
            mass: pk_mass,
            alpha_c,
            tag,
            fluid_before,
            viscosity: pk_viscosity,
            ..
        } = &mut *pk;
        // A fixed viscosity (see `new`) is packed here.
        let fixed_viscosity = (!R::NEEDS_STRAIN_RATE && ctx.any_viscosity).then_some(&*viscosity);
        // Cut in parts, one per thread (see `parts`): part t reads mostly
        // the particles that thread t integrated, as storage is kept close
        // to cell order. Within a part, one loop per source array.
        let vectors = |k0: usize, src: &[SVector<f64, D>], out: [&mut [f64]; D]| {
            for (x, k) in (0..out[0].len()).zip(k0..) {
                let v = &src[at(k)];
                for d in 0..D {
                    out[d][x] = v[d];
                }
            }
        };
        let alpha = ctx.config.artificial_viscosity;
        let len = part_len(n);
        let mut pos_it = pk_pos.each_mut().map(|v| v[..n].chunks_mut(len));
        let mut vel_it = pk_vel.each_mut().map(|v| v[..n].chunks_mut(len));
        let mut rho_it = density[..n].chunks_mut(len);
        let mut inv_it = inv_density[..n].chunks_mut(len);
        let mut vol_it = pk_volume[..n].chunks_mut(len);
        let mut mass_it = pk_mass[..n].chunks_mut(len);
        let mut ac_it = alpha_c[..n].chunks_mut(len);
        let mut tag_it = tag[..n].chunks_mut(len);
        let mut visc_it = pk_viscosity[..n].chunks_mut(len);
        // One chunk of every array per part.
        fn one<T>(it: &mut impl Iterator<Item = T>) -> T {
            it.next().expect("one chunk per part")
        }
        let parts = (0..n.div_ceil(len)).map(|c| {
            (
                c * len,
                pos_it.each_mut().map(one),
                vel_it.each_mut().map(one),
                one(&mut rho_it),
                one(&mut inv_it),
                one(&mut vol_it),
                one(&mut mass_it),
                one(&mut ac_it),
                one(&mut tag_it),
                one(&mut visc_it),
            )
        });
        run_parts(
            parts,
            |(k0, p, v, density, inv_density, volume, pk_mass, alpha_c, tag, pk_visc)| {
                vectors(k0, pos, p);
                vectors(k0, vel, v);
                let len = density.len();
                let (inv_density, volume, pk_mass) = (
                    &mut inv_density[..len],
                    &mut volume[..len],
                    &mut pk_mass[..len],
                );
                // What follows the order only (not the state) is stored
                // where the order changed (see `store_changed`).
                for j in 0..len {
                    let b = at(k0 + j);
                    let (r, m) = (rho[b], mass[b]);
                    density[j] = r;
                    inv_density[j] = 1.0 / r;
                    volume[j] = m / r;
                    store_changed(&mut pk_mass[j], m);
                }
                if let Some(visc) = fixed_viscosity {
                    for (j, out) in pk_visc[..len].iter_mut().enumerate() {
                        store_changed(out, visc[at(k0 + j)]);
                    }
                }
                let (alpha_c, tag) = (&mut alpha_c[..len], &mut tag[..len]);
                for j in 0..len {
                    let b = at(k0 + j);
                    let ph = phase[b];
                    store_changed(&mut alpha_c[j], alpha * ctx.phases.sound_speed[ph as usize]);
                    store_changed(&mut tag[j], tag_of(fluid(b), ph));
                }
            },
        );
        // A serial prefix count (see `keep_pool_awake`).
        keep_pool_awake(|| {
            let mut count = 0u32;
            for k in 0..n {
                store_changed(&mut fluid_before[k], count);
                count += (tag[k] >= 0.0) as u32;
            }
            store_changed(&mut fluid_before[n], count);
        });
    }
    lap(&mut prof.grid);
    // Whether any pair term is viscous (a viscous phase, or a rheology whose
    // viscosity follows the strain rate), unless the caller needs no
    // viscosities (the first evaluation of an implicit-viscosity step, whose
    // sweep has no laminar term and whose viscous solve reads the half
    // step's).
    let viscous = (ctx.any_viscosity || R::NEEDS_STRAIN_RATE) && viscous_pass;
    let strain_rate = R::NEEDS_STRAIN_RATE && viscous_pass;
    let mdbc_slip = match ctx.config.boundary {
        BoundaryModel::Mdbc { slip } => Some(slip),
        BoundaryModel::Dbc => None,
    };
    if let Some(slip) = mdbc_slip {
        // Boundary densities (and viscous-term velocities) from the fluid
        // around each ghost node (`mdbc.rs`), into the packed arrays; for
        // the boundary particles with a fluid neighbour in the last
        // evaluation (its neighbour counts, `previous` or the rates this
        // evaluation overwrites).
        let (ids, ghost, rest) = (ctx.id, ctx.wall_ghost, &ctx.phases.rest_density);
        let previous: &[Rates<D>] = previous.unwrap_or(&*rates);
        let counts_valid = *mdbc_counts_valid;
        let st = mdbc_pass(
            kernel,
            grid,
            pk,
            |k| ghost[ids[at(k)] as usize],
            |k| !counts_valid || previous[at(k)].neighbours > 0,
            |k| rest[phase[at(k)] as usize],
            rest,
            viscous.then_some(slip),
            mdbc_cell,
            visc_scratch,
            mdbc_fluid,
        );
        *mdbc_stats = mdbc_stats.merge(st);
        *mdbc_counts_valid = true;
        // Into the packed arrays, in parts (the state's boundary densities
        // are set from `mdbc_cell` after the evaluation).
        let len = part_len(n);
        let mdbc_cell = &*mdbc_cell;
        let Packed {
            density,
            inv_density,
            volume,
            mass: pk_mass,
            tag,
            ..
        } = &mut *pk;
        let parts = density[..n]
            .chunks_mut(len)
            .zip(inv_density[..n].chunks_mut(len))
            .zip(volume[..n].chunks_mut(len))
            .enumerate();
        let (pk_mass, tag) = (&*pk_mass, &*tag);
        run_parts(parts, |(c, ((rho, inv), vol))| {
            for (j, ((rho, inv), vol)) in rho.iter_mut().zip(inv).zip(vol).enumerate() {
                let k = c * len + j;
                if tag[k] < 0.0 {
                    let r = mdbc_cell[k];
                    *rho = r;
                    *inv = 1.0 / r;
                    *vol = pk_mass[k] / r;
                }
            }
        });
        lap(&mut prof.boundary);
        let Packed {
            pressure, density, ..
        } = &mut *pk;
        gather(pressure, n, |k| {
            let b = at(k);
            mats[phase[b] as usize].eos.pressure(density[k], chi[b])
        });
    } else {
        // In cell order; the rates pass copies it back to storage order.
        gather(&mut pk.pressure, n, |k| {
            let b = at(k);
            mats[phase[b] as usize].eos.pressure(rho[b], chi[b])
        });
    }
    let local_hydro = ctx.config.density_diffusion.is_some_and(|d| d > 0.0)
        && ctx.config.diffusion_hydrostatic == DiffusionHydrostatic::Local;
    if local_hydro {
        // s = |g| ρ/c² and ½ |g| ds/dρ = ½ |g| (c² − ρ dc²/dρ)/c⁴ of each
        // fluid particle, for δ-SPH (`DiffusionHydrostatic::Local`); where
        // dp/dρ ≤ 0 (cohesion), the rest state's ρ0/c0².
        let g = ctx.gravity[D - 1].abs();
        let Packed {
            density,
            tag,
            hydro,
            ..
        } = &mut *pk;
        let [hs, hds] = hydro;
        hs.resize(n, 0.0);
        hds.resize(n, 0.0);
        let (density, tag) = (&*density, &*tag);
        let len = part_len(n);
        let parts = hs[..n].chunks_mut(len).zip(hds[..n].chunks_mut(len));
        run_parts(parts.enumerate(), |(c, (hs, hds))| {
            for (j, (s, ds)) in hs.iter_mut().zip(hds.iter_mut()).enumerate() {
                let k = c * len + j;
                (*s, *ds) = if tag[k] >= 0.0 {
                    let eos = &mats[phase[at(k)] as usize].eos;
                    let r = density[k];
                    let (c2, dc2) = eos.compressibility(r);
                    if c2 > 0.0 {
                        (g * r / c2, 0.5 * g * (c2 - r * dc2) / (c2 * c2))
                    } else {
                        let c0 = eos.reference_sound_speed();
                        (g * eos.rest_density() / (c0 * c0), 0.0)
                    }
                } else {
                    (0.0, 0.0)
                };
            }
        });
    }
    lap(&mut prof.pressure);
    if viscous {
        // Under mDBC the pass above wrote the viscous-term velocities;
        // under DBC the no-slip velocity of Adami et al. (2012).
        if mdbc_slip.is_none() {
            viscous_velocity_pass(kernel, grid, pk, visc_scratch);
        }
        std::mem::swap(&mut pk.visc_vel, visc_scratch);
    }
    lap(&mut prof.boundary);
    if strain_rate {
        let load = velocity_gradients(kernel, grid, pk, gradients);
        prof.band_busy += load.busy;
        prof.band_capacity += load.capacity;
        let (gradients, pk_ro) = (&*gradients, &*pk);
        let (rank, bed) = (grid.rank(), &ctx.phases.unit_weight);
        let uses_fraction = &ctx.phases.volume_fraction;
        let lanes = pk_ro.lanes(n);
        let len = part_len(n);
        run_parts(viscosity.chunks_mut(len).enumerate(), |(c, chunk)| {
            for (j, out) in chunk.iter_mut().enumerate() {
                let a = c * len + j;
                *out = if fluid(a) {
                    let k = rank[a] as usize;
                    let d = gradients.strain_rate(k);
                    let ph = phase[a] as usize;
                    let mut state = RheologyState::from_strain_rate(strain_rate_magnitude(&d));
                    if R::NEEDS_PRESSURE {
                        // A bed phase's skeleton carries its overburden χ;
                        // a dry material's, its whole pressure.
                        state.pressure = pk_ro.pressure[k];
                        state.effective_pressure = if bed[ph].is_some() {
                            chi[a]
                        } else {
                            state.pressure
                        };
                    }
                    if uses_fraction[ph] {
                        state.volume_fraction = volume_fraction(kernel, grid, &lanes, k);
                    }
                    mats[ph].rheology.viscosity_in(&state)
                } else {
                    0.0
                };
            }
        });
    }
    // Otherwise the viscosity is fixed (set in `new`) and was packed with
    // the neighbour arrays, or 0 everywhere (no viscous phase), as both
    // arrays were allocated.
    let viscosity = &*viscosity;
    if strain_rate {
        gather(&mut pk.viscosity, n, |k| viscosity[at(k)]);
    }
    lap(&mut prof.viscosity);
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    // L_a of every particle from the volumes just packed (the mDBC walls'
    // included); timed with the sweep.
    if let Some(gc) = &ctx.config.gradient_correction {
        let load = crate::gradient_correction::correction_pass(kernel, grid, pk, gc, kgc_bands);
        prof.band_busy += load.busy;
        prof.band_capacity += load.capacity;
    }
    let h = kernel.smoothing_length();
    let prm = FluidParams {
        h,
        eta2: 0.01 * h * h,
        delta: ctx.config.density_diffusion.unwrap_or(0.0),
        xsph: ctx.config.xsph.unwrap_or(0.0),
        // The implicit viscous step takes the laminar term out of the sweep.
        any_viscosity: ctx.any_viscosity
            && matches!(ctx.config.viscous_step, ViscousStep::Explicit),
        gravity: ctx.gravity,
        riemann_eta: match ctx.config.pressure_term {
            PressureTerm::Standard => 0.0,
            PressureTerm::Riemann { eta } => eta,
        },
        riemann_cap: ctx
            .phases
            .sound_speed
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
        gradient_correction: ctx.config.gradient_correction.is_some(),
    };
    let pk = &*pk;
    let input = SweepInput {
        kernel,
        grid,
        pk,
        prm: &prm,
        rest_density: &ctx.phases.rest_density,
        sound_speed: &ctx.phases.sound_speed,
        hydro: local_hydro.then_some(&pk.hydro),
    };
    let load = match ctx.config.precision {
        Precision::F64 => sweep(&input, sums),
        Precision::F32 => sweep_f32(&input, single, sums),
    };
    prof.band_busy += load.busy;
    prof.band_capacity += load.capacity;
    let sums = &*sums;
    let rank = grid.rank();
    let gravity = ctx.gravity;
    let len = part_len(n);
    let parts = rates.chunks_mut(len).zip(pressure.chunks_mut(len));
    // Halo particles (a subdomain's copies of its neighbours' particles)
    // do not count for the time step: their owners' do.
    let halo = ctx.halo;
    let counted = |a: usize| halo.is_empty() || !halo[a];
    let stats = run_parts(parts.enumerate(), |(c, (chunk, pressure))| {
        let mut st = RateStats::NONE;
        for (j, (out, p)) in chunk.iter_mut().zip(pressure).enumerate() {
            let a = c * len + j;
            let k = rank[a] as usize;
            *p = pk.pressure[k];
            let finite;
            *out = if fluid(a) {
                let r = Rates::<D> {
                    acceleration: SVector::from_fn(|d, _| gravity[d] + sums.acc[d][k]),
                    density_rate: sums.drho[k],
                    // Without XSPH its sums are never written (zero).
                    xsph: if prm.xsph > 0.0 {
                        SVector::from_fn(|d, _| sums.xs[d][k] * prm.xsph)
                    } else {
                        SVector::zeros()
                    },
                    max_mu: sums.mu[k],
                    neighbours: sums.nb[k] as u32,
                };
                finite = r.density_rate.is_finite() && r.acceleration.iter().all(|v| v.is_finite());
                // |a|² here (no square root per particle); the root of
                // the largest is taken once, after the merge.
                let a2 = r.acceleration.norm_squared();
                if counted(a) {
                    if a2 > st.max_acceleration || st.max_acceleration_particle == usize::MAX {
                        st.max_acceleration = a2;
                        st.max_acceleration_particle = a;
                    }
                    st.max_mu = st.max_mu.max(r.max_mu);
                    st.max_nu = st.max_nu.max(viscosity[a] / rho[a]);
                }
                r
            } else {
                finite = sums.drho[k].is_finite();
                // Wall–fluid pairs evaluated from the wall count for
                // the acoustic time step too.
                if counted(a) {
                    st.max_mu = st.max_mu.max(sums.mu[k]);
                }
                Rates {
                    // Under mDBC the density comes from the ghost node,
                    // not from the continuity equation.
                    density_rate: if mdbc_slip.is_some() {
                        0.0
                    } else {
                        sums.drho[k]
                    },
                    max_mu: sums.mu[k],
                    neighbours: sums.nb[k] as u32,
                    ..Rates::default()
                }
            };
            if !finite && st.first_non_finite.is_none() {
                st.first_non_finite = Some(a);
            }
        }
        st
    })
    .into_iter()
    .flatten()
    .fold(RateStats::NONE, RateStats::merge);
    let stats = RateStats {
        max_acceleration: stats.max_acceleration.sqrt(),
        ..stats
    };
    lap(&mut prof.fluid);
    Ok(stats)
}

/// The volume fraction of the phase of the fluid particle at sorted index
/// `k` within its kernel support, `Σ_same V_b W_ab / Σ_fluid V_b W_ab`
/// (itself included, walls left out; Fourtakas & Rogers 2016): about 1
/// inside a bed, small for a grain lifted into water. Summed per particle
/// in the grid's fixed order (deterministic), for the phases whose law
/// reads it only.
fn volume_fraction<K: Kernel<D>, const D: usize>(
    kernel: &K,
    grid: &NeighbourGrid<D>,
    pk: &crate::forces::PackedRun<'_, D>,
    k: usize,
) -> f64 {
    let tag = pk.tag[k];
    let cell = grid.cell_coords(grid.cell_of()[grid.sorted()[k] as usize] as usize);
    // Without a fluid particle of another phase among the candidates, the
    // two sums are the same sum: the share is 1 exactly (most of a bed).
    let mut mixed = false;
    grid.for_each_segment_of_cell(&cell, |k0, k1, _| {
        mixed |= pk.tag[k0..k1].iter().any(|&t| t >= 0.0 && t != tag);
    });
    if !mixed {
        return 1.0;
    }
    let (mut own, mut all) = (0.0, 0.0);
    for_each_neighbour(grid, pk, k, true, |kb, _, r2| {
        let tb = pk.tag[kb];
        if tb >= 0.0 {
            let w = pk.volume[kb] * kernel.w(r2.sqrt());
            all += w;
            if tb == tag {
                own += w;
            }
        }
    });
    if all > 0.0 {
        own / all
    } else {
        1.0
    }
}
