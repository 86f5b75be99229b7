//! Bingham dam break (shared/paper.md §3.1, scene `BinghamColumn`) at the
//! example's `--quick` resolution (Δx = H/12): τ_y = 0 reproduces the
//! Newtonian column, a column below its critical height barely moves, the
//! runout decreases as τ_y increases, and every run stays finite, inside
//! the walls and conserves mass exactly. Measured numbers are printed
//! (`--nocapture`).

use sph::core::{Integrator, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::{Bingham, Newtonian};
use sph::scenes::{BinghamColumn, SceneRheology};
use std::sync::OnceLock;

/// Column height = width of the study-size column (m).
const H: f64 = 0.1;

/// The example's numerics; one thread per run (the test harness runs the
/// tests in parallel).
fn config() -> SolverConfig {
    SolverConfig {
        integrator: Integrator::Symplectic,
        artificial_viscosity: 0.01,
        density_diffusion: Some(0.1),
        threads: Some(1),
        ..SolverConfig::default()
    }
}

/// The study's mixture (ρ 1452, μ 0.07, α 1000) with yield stress `tau_y`
/// in an H × H column, Δx = H/12.
fn quick_case(tau_y: f64, tank_length: f64) -> BinghamColumn {
    let mut c = BinghamColumn::study(H, H);
    c.dx = H / 12.0;
    c.yield_stress = tau_y;
    c.tank_length = tank_length;
    c
}

/// What a run leaves behind.
#[derive(Debug, Clone)]
struct Run {
    case: BinghamColumn,
    /// `(t, front_x)` after every step (t = 0 included).
    front: Vec<(f64, f64)>,
    /// `(t, kinetic energy)` after every step.
    kinetic: Vec<(f64, f64)>,
    /// Smallest distance (m) of a fluid particle, over the whole run, to the
    /// centre line of the first wall layer (Δx/2 behind a wall face);
    /// negative if one crossed it.
    wall_margin: f64,
    mass0: f64,
    mass_end: f64,
    fluid0: usize,
    fluid_end: usize,
    /// Every fluid position, velocity and density finite at the end.
    finite: bool,
    /// Final fluid positions by particle id.
    positions: Vec<(u32, [f64; 2])>,
    summary: String,
}

impl Run {
    fn ke_peak(&self) -> f64 {
        self.kinetic.iter().map(|p| p.1).fold(0.0, f64::max)
    }
    fn ke_end(&self) -> f64 {
        self.kinetic.last().unwrap().1
    }
    fn front_end(&self) -> f64 {
        self.front.last().unwrap().1
    }
    fn time(&self) -> f64 {
        self.front.last().unwrap().0
    }
    /// Asserts no NaN, no wall penetration, exact mass conservation.
    fn assert_sane(&self, label: &str) {
        println!(
            "  {label}: finite {}, closest approach to a wall-layer centre line {:+.5} m (dx/2 = {:.5} m), mass {:.9e} -> {:.9e} kg/m, fluid particles {} -> {}",
            self.finite,
            self.wall_margin,
            0.5 * self.case.dx,
            self.mass0,
            self.mass_end,
            self.fluid0,
            self.fluid_end
        );
        assert!(self.finite, "{label}: non-finite fluid state");
        assert!(
            self.front.iter().all(|p| p.1.is_finite())
                && self.kinetic.iter().all(|p| p.1.is_finite()),
            "{label}: non-finite gauge"
        );
        assert!(
            self.wall_margin > 0.0,
            "{label}: a fluid particle crossed the centre line of the first wall layer (margin {} m)",
            self.wall_margin
        );
        assert_eq!(self.mass_end, self.mass0, "{label}: mass not conserved");
        assert_eq!(self.fluid_end, self.fluid0, "{label}: fluid particles lost");
    }
}

/// Gauges recorded after every step.
struct Record {
    front: Vec<(f64, f64)>,
    kinetic: Vec<(f64, f64)>,
    wall_margin: f64,
    half: f64,
    tank: f64,
}

impl Record {
    fn observe<R: SceneRheology>(&mut self, s: &Solver<WendlandC2<2>, Tait, R, 2>) {
        let g = s.phase_gauges()[0];
        self.front.push((s.time(), g.front_x));
        self.kinetic.push((s.time(), g.kinetic_energy));
        let p = s.particles();
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                let x = p.position[i];
                let m = (x[0] + self.half)
                    .min(self.tank + self.half - x[0])
                    .min(x[1] + self.half);
                self.wall_margin = self.wall_margin.min(m);
            }
        }
    }
}

/// Runs `case` with rheology type `R` until `t_end`, or until the kinetic
/// energy has fallen below `stop_ke` of its peak (checked every 0.05 s
/// after the first 0.2 s; `stop_ke = 0` never stops early).
fn simulate<R: SceneRheology>(case: &BinghamColumn, t_end: f64, stop_ke: f64) -> Run {
    let scene = case.build::<R>().unwrap();
    let mut s = Solver::new(
        scene,
        WendlandC2::<2>::new(1.5 * case.dx).unwrap(),
        config(),
    )
    .unwrap();
    let g0 = s.phase_gauges()[0];
    let (mass0, fluid0) = (g0.mass, g0.particles);
    let mut rec = Record {
        front: Vec::new(),
        kinetic: Vec::new(),
        wall_margin: f64::INFINITY,
        half: 0.5 * case.dx,
        tank: case.tank_length,
    };
    let mut t: f64 = 0.0;
    loop {
        let next = if t < 0.2 {
            0.2_f64.min(t_end)
        } else {
            (t + 0.05).min(t_end)
        };
        s.run_until(next, |s| rec.observe(s))
            .unwrap_or_else(|e| panic!("tau_y = {} Pa: run failed: {e}", case.yield_stress));
        t = s.time();
        let peak = rec.kinetic.iter().map(|p| p.1).fold(0.0, f64::max);
        let now = rec.kinetic.last().unwrap().1;
        if t >= t_end * (1.0 - 1e-12) || (stop_ke > 0.0 && now < stop_ke * peak) {
            break;
        }
    }
    let p = s.particles();
    let mut finite = true;
    let mut positions = Vec::new();
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            let (x, v) = (p.position[i], p.velocity[i]);
            finite &= x.iter().chain(v.iter()).all(|c| c.is_finite()) && p.density[i].is_finite();
            positions.push((p.id[i], [x[0], x[1]]));
        }
    }
    positions.sort_by_key(|e| e.0);
    let g = s.phase_gauges()[0];
    Run {
        case: *case,
        front: rec.front,
        kinetic: rec.kinetic,
        wall_margin: rec.wall_margin,
        mass0,
        mass_end: g.mass,
        fluid0,
        fluid_end: g.particles,
        finite,
        positions,
        summary: s.summary().to_string(),
    }
}

#[test]
fn bingham_without_yield_stress_is_the_newtonian_column() {
    // The rheology crate returns μ bitwise for τ_y = 0, so the only
    // difference is the (discarded) strain-rate pass: the runs must agree
    // to rounding. Tolerance 1e-9 H (1e-10 m), far below anything physical;
    // any physics difference would show at the Δx level (8e-3 m).
    let case = quick_case(0.0, 6.0 * H);
    let t_end = 0.5; // the front reaches the far wall at about 0.4 s
    let b = simulate::<Bingham>(&case, t_end, 0.0);
    let n = simulate::<Newtonian>(&case, t_end, 0.0);
    assert_eq!(b.front.len(), n.front.len(), "different step counts");
    let mut front_diff: f64 = 0.0;
    let mut time_diff: f64 = 0.0;
    for (pb, pn) in b.front.iter().zip(&n.front) {
        time_diff = time_diff.max((pb.0 - pn.0).abs());
        front_diff = front_diff.max((pb.1 - pn.1).abs());
    }
    let mut pos_diff: f64 = 0.0;
    for (qb, qn) in b.positions.iter().zip(&n.positions) {
        assert_eq!(qb.0, qn.0);
        pos_diff = pos_diff
            .max((qb.1[0] - qn.1[0]).abs())
            .max((qb.1[1] - qn.1[1]).abs());
    }
    let sc = (9.81 / H).sqrt();
    println!(
        "tau_y = 0 Bingham vs Newtonian (mu = 0.07 Pa s), dx = H/12, {} steps to {t_end} s: max |dx_front| = {front_diff:.3e} m = {:.3e} H, max |dt| = {time_diff:.3e} s, max particle |dx| = {pos_diff:.3e} m",
        b.front.len() - 1,
        front_diff / H
    );
    for tt in [1.0, 2.0, 3.0, 4.0] {
        let k = b
            .front
            .partition_point(|p| p.0 * sc < tt)
            .min(b.front.len() - 1);
        println!(
            "  T = {tt}: x/H Bingham {:.4}, Newtonian {:.4}",
            b.front[k].1 / H,
            n.front[k].1 / H
        );
    }
    println!("  Bingham: {}\n  Newtonian: {}", b.summary, n.summary);
    assert!(front_diff <= 1e-9 * H, "front differs by {front_diff} m");
    assert!(
        pos_diff <= 1e-9 * H,
        "particle positions differ by {pos_diff} m"
    );
    assert!(time_diff <= 1e-12, "times differ by {time_diff} s");
    // The Newtonian column does collapse: it reaches the far wall (6 H).
    assert!(
        n.front.iter().any(|p| p.1 > 5.5 * H),
        "the Newtonian front only reached {} m",
        n.front_end()
    );
    b.assert_sane("Bingham tau_y = 0");
    n.assert_sane("Newtonian");
}

#[test]
fn column_below_its_critical_height_barely_moves() {
    // A square column of height H_c/2: τ_y = ρ g H / 1.9, so that
    // H = 3.8 τ_y/(ρ g) / 2. In the regularised model the "unyielded"
    // material is a Newtonian fluid of viscosity αμ: below yield it creeps
    // at a strain rate σ/(2αμ), σ ~ ρgH/4 the deviatoric stress, and the
    // front moves about 0.13 (ρgH t/(αμ)) H (coefficient measured at
    // H/12 with α = 2e5 and 1e6). With the study's α = 1000 (αμ = 70 Pa s)
    // a 0.1 m column with τ_y = 750 or 1500 Pa spreads by 1.42 H in 1 s,
    // identically for both (it never yields): "barely moves" needs a
    // stiffer regularisation. The steps needed (viscous limit, ∝ αμ/h²) at
    // a fixed creep number ρgH t/(αμ) fall as 1/H, so the check is made on
    // a 2 m column (τ_y = 15 kPa, a stiff mud) with α = 2e6: creep number
    // 0.2 over 1 s, expected displacement ≈ 2.6 % of H. Without the yield
    // stress (or with α = 1000) the front would move by more than H.
    let hh = 2.0;
    let mut case = BinghamColumn::study(hh, hh);
    case.dx = hh / 12.0;
    case.yield_stress = case.density * BinghamColumn::G * hh / 1.9;
    case.alpha = 2.0e6;
    case.tank_length = 1.5 * hh;
    let r = simulate::<Bingham>(&case, 1.0, 0.0);
    let moved = r
        .front
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        - hh;
    let creep = case.density * BinghamColumn::G * hh * 1.0 / (case.alpha * case.viscosity);
    println!(
        "sub-critical column: H = L = {hh} m (critical height {:.3} m), tau_y = {:.0} Pa, alpha = {:.0e}, creep number rho g H t/(alpha mu) = {creep:.3}; front displacement after {:.2} s: {:.4} m = {:.2} % of H; {}",
        case.critical_height(),
        case.yield_stress,
        case.alpha,
        r.time(),
        moved,
        100.0 * moved / hh,
        r.summary
    );
    for k in [0.25, 0.5, 0.75, 1.0] {
        let i = r.front.partition_point(|p| p.0 < k).min(r.front.len() - 1);
        println!(
            "  t = {:.2} s: displacement {:.3} % of H",
            r.front[i].0,
            100.0 * (r.front[i].1 - hh) / hh
        );
    }
    assert!(case.critical_height() > 1.9 * hh);
    assert!(r.time() >= 1.0 - 1e-9);
    assert!(
        moved < 0.05 * hh,
        "a column at half its critical height moved {moved} m = {} % of H",
        100.0 * moved / hh
    );
    r.assert_sane("sub-critical column");
}

/// Yield stresses of the runout series (Pa).
const SERIES: [f64; 4] = [0.0, 10.0, 25.0, 60.0];
/// Simulated time of the series (s): T = t sqrt(g/H) ≈ 7.9.
const SERIES_T: f64 = 0.8;
/// A deposit has stopped when its kinetic energy is below this fraction of its peak.
const STOPPED: f64 = 1e-3;

/// The runout series, run once and shared by the tests that read it.
fn series() -> &'static [Run] {
    static RUNS: OnceLock<Vec<Run>> = OnceLock::new();
    RUNS.get_or_init(|| {
        SERIES
            .iter()
            .map(|&ty| {
                // Tank: long enough that no front reaches the far wall by 0.8 s.
                let tank = if ty >= 25.0 { 8.0 * H } else { 12.0 * H };
                simulate::<Bingham>(&quick_case(ty, tank), SERIES_T, STOPPED)
            })
            .collect()
    })
}

#[test]
fn runout_decreases_as_the_yield_stress_increases() {
    let runs = series();
    println!("runout series, dx = H/12, H = L = {H} m, mu = 0.07 Pa s, alpha = 1000:");
    for r in runs {
        let c = &r.case;
        println!(
            "  tau_y = {:>4} Pa: front {:.4} m = {:.3} H at t = {:.3} s, KE {:.2e} of peak ({}), shallow arrested x_f = {:.4} m; {}",
            c.yield_stress,
            r.front_end(),
            r.front_end() / H,
            r.time(),
            r.ke_end() / r.ke_peak(),
            if r.ke_end() < STOPPED * r.ke_peak() { "stopped" } else { "still flowing" },
            c.arrested_runout(),
            r.summary
        );
    }
    // Newtonian: still flowing at the end; the two largest yield stresses
    // have arrested (their fronts are final runouts).
    assert!(
        runs[0].ke_end() > 0.3 * runs[0].ke_peak(),
        "tau_y = 0 column slowed down"
    );
    for r in &runs[2..] {
        assert!(
            r.ke_end() < STOPPED * r.ke_peak(),
            "tau_y = {} Pa: deposit still moving at {} s",
            r.case.yield_stress,
            r.time()
        );
        // In the shallow limit no deposit at rest can be steeper than the
        // yield-stress profile, so its runout is at least x_f.
        assert!(
            r.front_end() >= r.case.arrested_runout(),
            "tau_y = {} Pa: runout {} m below the arrested bound {} m",
            r.case.yield_stress,
            r.front_end(),
            r.case.arrested_runout()
        );
    }
    // Strictly decreasing, each step by more than 2 Δx. For the flowing
    // runs the front is a lower bound on their runout, and an arrested run
    // stops before the flowing run with less yield stress.
    for w in runs.windows(2) {
        let gap = w[0].front_end() - w[1].front_end();
        assert!(
            gap > 2.0 * w[1].case.dx,
            "runout tau_y = {} Pa: {} m, tau_y = {} Pa: {} m",
            w[0].case.yield_stress,
            w[0].front_end(),
            w[1].case.yield_stress,
            w[1].front_end()
        );
    }
}

#[test]
fn bingham_runs_stay_finite_inside_the_walls_and_conserve_mass() {
    for r in series() {
        r.assert_sane(&format!("tau_y = {} Pa", r.case.yield_stress));
    }
}
