//! Two fluids behind a thin middle wall (shared/paper.md §3.2) at a coarse
//! resolution (Δx = 1 cm, 10 particles across each 0.1 m column, 0.6 s:
//! both fluids reach the middle wall at about 0.17 s and stay against it):
//! each fluid's front follows its solo run, no water particle ever has a
//! mud neighbour, each phase's mass is conserved exactly, no fluid particle
//! penetrates a wall.
//!
//! Six runs, computed once and shared by the tests: the shared case and each
//! fluid alone, once with one common fixed time step for the three and once
//! with each run's own adaptive step (then the shared run steps at the
//! smaller of the two fluids' limits, the only coupling left).

use sph::core::{Integrator, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::Bingham;
use sph::scenes::{Contents, GaugeTrace, TwoFluidsWall};
use std::sync::OnceLock;
use std::time::Instant;

const DX: f64 = 0.01;
const T_END: f64 = 0.6;
const CONTENTS: [Contents; 3] = [Contents::Both, Contents::WaterOnly, Contents::MudOnly];

/// What one run leaves for the tests.
struct Run {
    contents: Contents,
    common_dt: bool,
    trace: GaugeTrace,
    /// Smallest water–mud distance over every step (m).
    min_fluid_distance: f64,
    /// Most boundary particles with both fluids within the support at once.
    walls_seeing_both: usize,
    /// Largest distance of a fluid particle beyond its compartment's wall faces (m).
    penetration: f64,
    /// Mass and particle count per phase at the start and at the end.
    mass: [[f64; 2]; 2],
    count: [[usize; 2]; 2],
    steps: u64,
    wall: f64,
}

impl Run {
    fn name(&self) -> String {
        format!(
            "{} ({} dt)",
            self.contents.label(),
            if self.common_dt { "common" } else { "adaptive" }
        )
    }
}

fn case() -> TwoFluidsWall {
    TwoFluidsWall {
        dx: DX,
        ..TwoFluidsWall::study()
    }
}

fn support() -> f64 {
    3.0 * DX
}

fn simulate(contents: Contents, common_dt: bool) -> Run {
    let case = case().with_contents(contents);
    let h = 1.5 * DX;
    let config = SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        fixed_dt: common_dt.then(|| case.common_time_step(h)),
        threads: Some(1),
        ..SolverConfig::default()
    };
    let kernel = WendlandC2::<2>::new(h).unwrap();
    assert_eq!(kernel.support_radius(), support());
    let mut solver = Solver::new(case.build::<Bingham>().unwrap(), kernel, config).unwrap();
    let gauges = |s: &Solver<WendlandC2<2>, Tait, Bingham, 2>| {
        let g = s.phase_gauges();
        ([g[0].mass, g[1].mass], [g[0].particles, g[1].particles])
    };
    let (m0, n0) = gauges(&solver);
    let mut run = Run {
        contents,
        common_dt,
        trace: GaugeTrace::default(),
        min_fluid_distance: f64::INFINITY,
        walls_seeing_both: 0,
        penetration: f64::NEG_INFINITY,
        mass: [m0; 2],
        count: [n0; 2],
        steps: 0,
        wall: 0.0,
    };
    let start = Instant::now();
    solver
        .run_until(T_END, |s| {
            run.trace.record(&case, s);
            let sep = case.separation(s);
            run.min_fluid_distance = run.min_fluid_distance.min(sep.min_fluid_distance);
            run.walls_seeing_both = run.walls_seeing_both.max(sep.walls_seeing_both);
            run.penetration = run.penetration.max(sep.penetration);
        })
        .unwrap();
    (run.mass[1], run.count[1]) = gauges(&solver);
    run.steps = solver.steps();
    run.wall = start.elapsed().as_secs_f64();
    run
}

/// The six runs, computed once, concurrently (one thread each).
fn runs() -> &'static [Run] {
    static RUNS: OnceLock<Vec<Run>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let start = Instant::now();
        let runs: Vec<Run> = std::thread::scope(|scope| {
            let handles: Vec<_> = [true, false]
                .into_iter()
                .flat_map(|common| CONTENTS.map(|c| (c, common)))
                .map(|(c, common)| scope.spawn(move || simulate(c, common)))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for r in &runs {
            println!(
                "two_fluids run {:<22} {} steps, {:.1} s wall",
                r.name(),
                r.steps,
                r.wall
            );
        }
        println!(
            "two_fluids: six runs (dx {DX} m, {T_END} s) in {:.1} s wall",
            start.elapsed().as_secs_f64()
        );
        runs
    })
}

/// (shared, solo) pairs for `phase`: common dt first, then adaptive.
fn pairs(phase: usize) -> [(&'static Run, &'static Run); 2] {
    let r = runs();
    [(&r[0], &r[1 + phase]), (&r[3], &r[4 + phase])]
}

#[test]
fn each_front_stays_within_two_percent_of_its_solo_run() {
    let c = case();
    for (phase, name) in [(TwoFluidsWall::WATER, "water"), (TwoFluidsWall::MUD, "mud")] {
        for (both, solo) in pairs(phase) {
            let front = both.trace.max_difference(&solo.trace, phase, |g| g.front);
            let height = both
                .trace
                .max_difference(&solo.trace, phase, |g| g.max_height);
            // Relative to the solo run's front displacement (runout gain,
            // L → the middle wall), not to the front position: the position
            // carries the column width L = 0.1 m that never moves, so 2 % of
            // it would hide errors of 40 % of the 0.14 m the front travels.
            let rel = front.relative();
            println!(
                "{name} {}: max |front shared − solo| = {:.3e} m at {:.3} s = {:.4} % of the solo front displacement {:.4} m ({} samples); max |height shared − solo| = {:.3e} m = {:.4} % of the solo height change {:.4} m",
                if both.common_dt { "common dt" } else { "adaptive dt" },
                front.max_abs,
                front.at_time,
                100.0 * rel,
                front.reference_excursion,
                front.samples,
                height.max_abs,
                100.0 * height.relative(),
                height.reference_excursion
            );
            // The comparison means something only if the front travelled:
            // both fluids reach the middle wall (about 0.17 s here).
            let travel = c.compartment_length - c.column_width;
            assert!(
                front.reference_excursion > travel - 1.5 * DX,
                "{name} solo front moved only {:.4} m of the {travel} m to the middle wall",
                front.reference_excursion
            );
            assert!(front.samples > 1000, "{} samples", front.samples);
            assert!(
                rel < 0.02,
                "{name}: shared run front off its solo run by {:.3} % ({:.3e} m)",
                100.0 * rel,
                front.max_abs
            );
        }
    }
}

#[test]
fn with_a_common_time_step_each_fluid_is_bitwise_its_solo_run() {
    // SPH sums run over neighbours only; every middle-wall particle sees
    // one side only (6 layers ≥ 2 support radii); the cell sort is stable,
    // so each fluid's particles meet their neighbours in the same order as
    // alone. With the same time steps the other fluid cannot change a single
    // bit of a fluid's history: any coupling through the wall shows here
    // (a 3-layer wall, whose middle particles see both fluids, moves the
    // fronts by only ~1e-6 m, far below any percentage tolerance).
    let r = runs();
    for (phase, name) in [(TwoFluidsWall::WATER, "water"), (TwoFluidsWall::MUD, "mud")] {
        let (both, solo) = (&r[0], &r[1 + phase]);
        assert_eq!(both.trace.time, solo.trace.time, "{name}: step times");
        let differing = both
            .trace
            .gauges
            .iter()
            .zip(&solo.trace.gauges)
            .filter(|(a, b)| {
                let (a, b) = (a[phase], b[phase]);
                a.front.to_bits() != b.front.to_bits()
                    || a.max_height.to_bits() != b.max_height.to_bits()
            })
            .count();
        println!(
            "{name}: {differing} of {} samples differ between the shared and the solo run (common dt)",
            both.trace.time.len()
        );
        assert_eq!(
            differing, 0,
            "{name}: the shared run departs from the solo run"
        );
    }
}

#[test]
fn no_water_particle_ever_has_a_mud_neighbour() {
    let r = runs();
    let s = support();
    let c = case();
    println!(
        "middle wall {} layers: initial fluid gap T + dx = {:.3} m = {:.2} support; wall particles isolated: {}",
        c.middle_wall_layers,
        c.fluid_gap(),
        c.fluid_gap() / s,
        c.isolates(s)
    );
    for both in [&r[0], &r[3]] {
        println!(
            "{}: closest water–mud distance over every step {:.4} m = {:.2} support radii; boundary particles with both fluids in their support: {}",
            both.name(),
            both.min_fluid_distance,
            both.min_fluid_distance / s,
            both.walls_seeing_both
        );
        assert!(
            both.min_fluid_distance > s,
            "a water particle came within {:.4} m of a mud particle (support {s} m)",
            both.min_fluid_distance
        );
        assert_eq!(
            both.walls_seeing_both, 0,
            "wall particles carried one fluid's pressure to the other"
        );
    }
}

#[test]
fn each_phase_mass_is_conserved_exactly() {
    let c = case();
    let n = ((c.column_width / DX).round() * (c.column_height / DX).round()) as usize;
    for r in runs() {
        for (phase, rho0) in [
            (TwoFluidsWall::WATER, 1000.0),
            (TwoFluidsWall::MUD, c.mud_density),
        ] {
            let expected = if r.contents.has(phase) { n } else { 0 };
            println!(
                "{} phase {phase}: {} particles, mass {:.6} kg/m at t = 0 and {:.6} kg/m at {T_END} s",
                r.name(),
                r.count[1][phase],
                r.mass[0][phase],
                r.mass[1][phase]
            );
            assert_eq!(r.count[0][phase], expected);
            assert_eq!(r.count[1][phase], expected, "{}: particles lost", r.name());
            assert_eq!(
                r.mass[1][phase],
                r.mass[0][phase],
                "{}: mass changed",
                r.name()
            );
            // Tiled masses: ρ_i Δx² with the hydrostatic ρ_i, at or above
            // ρ0 and compressed by a few per mille.
            let m = expected as f64 * rho0 * DX * DX;
            assert!(
                r.mass[0][phase] >= m && r.mass[0][phase] <= 1.02 * m,
                "{}: phase {phase} mass {} against n ρ0 Δx² = {m}",
                r.name(),
                r.mass[0][phase]
            );
        }
    }
}

#[test]
fn no_fluid_particle_penetrates_a_wall() {
    // No fluid particle may pass the centre line of the first layer of
    // boundary particles, Δx/2 behind any face of its compartment (outer
    // walls, floor, and its face of the middle wall).
    for r in runs() {
        println!(
            "{}: deepest position beyond a wall face over every step {:+.3} dx",
            r.name(),
            r.penetration / DX
        );
        assert!(
            r.penetration < 0.5 * DX,
            "{}: a fluid particle reached {:.3} dx past a wall face",
            r.name(),
            r.penetration / DX
        );
    }
}
