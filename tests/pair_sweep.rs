//! The symmetric pair sweep against a brute-force O(N²) evaluation of the
//! same equations (shared/paper.md §1–2, solver docs), on the study's
//! two-phase wet-bed scene with its moving gate: continuity of fluid and
//! walls (dynamic boundary condition), δ-SPH, pressure, Monaghan and
//! laminar terms with the walls' no-slip velocity, XSPH, the neighbour
//! counts and the largest μ_ab that sets the acoustic time step. Every pair
//! counts, including those a sweep evaluates from a wall particle.

use nalgebra::Vector2;
use sph::core::{Material, PhaseId, Scene, SceneBuilder, Solver, SolverConfig};
use sph::eos::{Eos, Tait};
use sph::kernels::{Kernel, WendlandC2};
use sph::rheology::Newtonian;
use sph::scenes::{CostCase, DamBreakBed};

struct Reference {
    drho: Vec<f64>,
    acc: Vec<Vector2<f64>>,
    /// XSPH velocity correction ε Σ_b m_b 2/(ρ_a + ρ_b) (v_b − v_a) W_ab
    /// over fluid neighbours of the same phase.
    xsph: Vec<Vector2<f64>>,
    nb: Vec<u32>,
    mu_max: f64,
}

/// The velocity in the viscous terms: a fluid particle's own, a wall's
/// no-slip velocity 2 v_w − the Shepard average of the fluid around it.
fn no_slip_velocities<K: Kernel<2>>(p: &sph::core::Particles<2>, k: &K) -> Vec<Vector2<f64>> {
    let n = p.len();
    let s2 = k.support_radius().powi(2);
    let fluid = |i: usize| p.kind[i].is_fluid();
    (0..n)
        .map(|a| {
            if fluid(a) {
                return p.velocity[a];
            }
            let (mut vs, mut ws) = (Vector2::zeros(), 0.0);
            for b in (0..n).filter(|&b| fluid(b)) {
                let r2 = (p.position[a] - p.position[b]).norm_squared();
                if r2 < s2 {
                    let w = k.w(r2.sqrt());
                    vs += p.velocity[b] * w;
                    ws += w;
                }
            }
            if ws > 0.0 {
                p.velocity[a] * 2.0 - vs / ws
            } else {
                p.velocity[a]
            }
        })
        .collect()
}

fn brute_force(s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>) -> Reference {
    let p = s.particles();
    let k = s.kernel();
    let cfg = s.config();
    let n = p.len();
    let h = k.smoothing_length();
    let s2 = k.support_radius().powi(2);
    let eta2 = 0.01 * h * h;
    let alpha = cfg.artificial_viscosity;
    let delta = cfg.density_diffusion.unwrap_or(0.0);
    let eps = cfg.xsph.unwrap_or(0.0);
    let g = s.gravity();
    let c: Vec<f64> = s
        .materials()
        .iter()
        .map(|m| m.eos.reference_sound_speed())
        .collect();
    let rho0: Vec<f64> = s.materials().iter().map(|m| m.eos.rest_density()).collect();
    let (pr, mu) = (s.pressure(), s.viscosity());
    let fluid = |i: usize| p.kind[i].is_fluid();
    let vol = |i: usize| p.mass[i] / p.density[i];
    let vv = no_slip_velocities(p, k);
    let mut out = Reference {
        drho: vec![0.0; n],
        acc: vec![Vector2::zeros(); n],
        xsph: vec![Vector2::zeros(); n],
        nb: vec![0; n],
        mu_max: 0.0,
    };
    for a in 0..n {
        let (pa, ca) = (p.phase[a] as usize, c[p.phase[a] as usize]);
        let mut acc = Vector2::zeros();
        let mut visc_term = Vector2::zeros();
        for b in 0..n {
            if a == b || !(fluid(a) || fluid(b)) {
                continue;
            }
            let r = p.position[a] - p.position[b];
            let r2 = r.norm_squared();
            if r2 >= s2 {
                continue;
            }
            let f = k.f(r2.sqrt());
            let gw = r * f;
            let vab = p.velocity[a] - p.velocity[b];
            let mu_ab = h * vab.dot(&r).min(0.0) / (r2 + eta2);
            out.mu_max = out.mu_max.max(-mu_ab);
            if !fluid(a) {
                // Wall: continuity with its fluid neighbours only.
                out.drho[a] += p.density[a] * vol(b) * vab.dot(&gw);
                out.nb[a] += 1;
                continue;
            }
            out.nb[a] += 1;
            out.drho[a] += p.density[a] * vol(b) * vab.dot(&gw);
            if fluid(b) && p.phase[b] == p.phase[a] {
                let hydro = rho0[pa] * g[1].abs() / (ca * ca);
                let d = (p.density[b] - p.density[a]) - hydro * r[1];
                out.drho[a] += delta * h * ca * (-2.0 * d * f * vol(b));
                out.xsph[a] -=
                    vab * (eps * p.mass[b] * 2.0 / (p.density[a] + p.density[b]) * k.w(r2.sqrt()));
            }
            let cb = c[p.phase[b] as usize];
            acc -= gw * ((pr[a] + pr[b]) * vol(b) / p.density[a]);
            acc += gw
                * (p.mass[b] * alpha * 0.5 * (ca + cb) * mu_ab * 2.0
                    / (p.density[a] + p.density[b]));
            let mub = if fluid(b) { mu[b] } else { mu[a] };
            let mu_pair = if mub == mu[a] {
                mu[a]
            } else {
                2.0 * mu[a] * mub / (mu[a] + mub)
            };
            visc_term += (p.velocity[a] - vv[b]) * (2.0 * mu_pair * vol(b) * f * r2 / (r2 + eta2));
        }
        if fluid(a) {
            out.acc[a] = g + acc + visc_term / p.density[a];
        }
    }
    out
}

#[test]
fn symmetric_sweep_matches_brute_force_pairs_on_the_wet_bed_with_its_moving_gate() {
    let mut case = DamBreakBed::study(0.018);
    case.dx = 0.009;
    let mut s = solver_of(case.build::<Newtonian>().unwrap(), case.dx);
    // Let the gate rise and the water start moving.
    for _ in 0..60 {
        s.step().unwrap();
    }
    s.evaluate_rates().unwrap();
    let reference = compare(&s);
    let p = s.particles();
    let walls_with_fluid = (0..p.len())
        .filter(|&i| !p.kind[i].is_fluid() && reference.nb[i] > 0)
        .count();
    assert!(walls_with_fluid > 50);
}

/// The same scene with XSPH on (ε = 0.5): the correction of each fluid
/// particle sums its same-phase fluid neighbours, both sides of each pair.
#[test]
fn symmetric_sweep_matches_brute_force_xsph_on_the_wet_bed() {
    let mut case = DamBreakBed::study(0.018);
    case.dx = 0.009;
    let mut s = solver_with(case.build::<Newtonian>().unwrap(), case.dx, Some(0.5));
    for _ in 0..60 {
        s.step().unwrap();
    }
    s.evaluate_rates().unwrap();
    compare(&s);
}

/// The same comparison for the DualSPHysics preset's numerics (artificial
/// viscosity only, no laminar term, no wall velocity pass) during the
/// collapse, when the column's foot runs along the floor.
#[test]
fn symmetric_sweep_matches_brute_force_pairs_without_laminar_viscosity() {
    let mut s = CostCase {
        laminar: false,
        ..CostCase::newtonian(3000)
    }
    .solver::<Newtonian>()
    .unwrap();
    for _ in 0..400 {
        s.step().unwrap();
    }
    s.evaluate_rates().unwrap();
    compare(&s);
}

/// Asserts the solver's rates equal the brute-force ones (to 1e-9 of the
/// largest value, which a missing or wrong pair term exceeds by far), and
/// returns the reference.
fn compare(s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>) -> Reference {
    let reference = brute_force(s);
    let rates = s.rates();
    let p = s.particles();
    let scale_rho = reference.drho.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale_acc = reference.acc.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let scale_xsph = reference.xsph.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    // With XSPH on, the flow must give it something to compare.
    assert!(s.config().xsph.is_none() || scale_xsph > 0.0);
    assert!(scale_rho > 0.0 && scale_acc > 9.0 && reference.mu_max > 0.0);
    for i in 0..p.len() {
        assert_eq!(
            rates[i].neighbours, reference.nb[i],
            "neighbours of particle {i}"
        );
        assert!(
            (rates[i].density_rate - reference.drho[i]).abs() <= 1e-9 * scale_rho,
            "density rate of particle {i} ({:?}): {} vs {}",
            p.kind[i],
            rates[i].density_rate,
            reference.drho[i]
        );
        assert!(
            (rates[i].acceleration - reference.acc[i]).norm() <= 1e-9 * scale_acc,
            "acceleration of particle {i}: {:?} vs {:?}",
            rates[i].acceleration,
            reference.acc[i]
        );
        assert!(
            (rates[i].xsph - reference.xsph[i]).norm() <= 1e-9 * scale_xsph,
            "XSPH correction of particle {i}: {:?} vs {:?}",
            rates[i].xsph,
            reference.xsph[i]
        );
    }
    // The acoustic time step sees every pair, those evaluated from walls too.
    let mu = rates.iter().fold(0.0f64, |m, r| m.max(r.max_mu));
    assert!(
        (mu - reference.mu_max).abs() <= 1e-12 * reference.mu_max,
        "max μ_ab {mu} vs {}",
        reference.mu_max
    );
    reference
}

/// A piston pushing into water at rest: at the first evaluation the only
/// approaching pairs are wall–fluid ones, many of them evaluated from the
/// piston's side, and their μ_ab must set the acoustic time step.
#[test]
fn a_piston_into_still_water_sets_the_acoustic_time_step() {
    use sph::core::LinearMotion;
    let dx = 0.01;
    let (mut b, water) = water_scene(dx, [-0.05, -0.05], [0.65, 0.35], 20.0);
    b.fill_box("water", water, [0.1, 0.0], [0.5, 0.2]).unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.6, 0.3], 3)
        .unwrap();
    let motion = b
        .add_motion(
            "piston",
            LinearMotion::new(0.0, nalgebra::Vector2::new(0.5, 0.0)),
        )
        .unwrap();
    b.add_moving_box("piston", water, [0.07, 0.0], [0.1, 0.25], motion)
        .unwrap();
    let mut s = solver_of(b.build().unwrap(), dx);
    s.evaluate_rates().unwrap();
    let reference = compare(&s);
    // The time step the solver takes uses it.
    s.step().unwrap();
    let lim = s.time_step_limits();
    let h = 1.5 * dx;
    let expected = s.config().cfl * h / (20.0 + reference.mu_max);
    assert!((lim.acoustic - expected).abs() <= 1e-12 * expected);
}

/// Two water blocks falling above a water layer, with empty cell layers
/// between them: the sweep's bands after a gap start its sums afresh. The
/// blocks' bottoms are five bands (one support radius each) apart, so one
/// of them starts a band of each colour whatever the grid's origin.
#[test]
fn symmetric_sweep_matches_brute_force_pairs_across_empty_layers() {
    let dx = 0.005;
    let s_r = 3.0 * dx;
    let c0 = 10.0 * (2.0f64 * 9.81 * 0.3).sqrt();
    let (mut b, water) = water_scene(dx, [-0.03, -0.03], [0.33, 0.33], c0);
    b.fill_box("layer", water, [0.0, 0.0], [0.3, 0.03]).unwrap();
    let y1 = 0.12;
    let y2 = y1 + 5.0 * s_r;
    b.fill_box("block 1", water, [0.03, y1], [0.09, y1 + 2.0 * s_r])
        .unwrap();
    b.fill_box("block 2", water, [0.18, y2], [0.24, y2 + 2.0 * s_r])
        .unwrap();
    b.add_tank("tank", water, [0.0, 0.0], [0.3, 0.3], 3)
        .unwrap();
    let mut s = solver_of(b.build().unwrap(), dx);
    // Several evaluations: sums left over from one would show in the next.
    for _ in 0..5 {
        s.step().unwrap();
    }
    s.evaluate_rates().unwrap();
    compare(&s);
}

/// A scene builder over `[lo, hi]` with one water phase (Tait, sound speed
/// `c0` m/s, μ = 1e-3 Pa·s).
fn water_scene(
    dx: f64,
    lo: [f64; 2],
    hi: [f64; 2],
    c0: f64,
) -> (SceneBuilder<2, Tait, Newtonian>, PhaseId) {
    let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, lo, hi).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, c0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    (b, water)
}

/// The solver of the tests' numerics (Wendland h = 1.5 Δx, α = 0.02,
/// δ-SPH 0.1) on two threads.
fn solver_of(
    scene: Scene<2, Tait, Newtonian>,
    dx: f64,
) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    solver_with(scene, dx, None)
}

/// [`solver_of`] with XSPH ε `xsph`.
fn solver_with(
    scene: Scene<2, Tait, Newtonian>,
    dx: f64,
    xsph: Option<f64>,
) -> Solver<WendlandC2<2>, Tait, Newtonian, 2> {
    let config = SolverConfig {
        artificial_viscosity: 0.02,
        density_diffusion: Some(0.1),
        // The brute force below takes δ-SPH's hydrostatic term linearised
        // at rest; the local form is second order in ρ_b − ρ_a about the
        // pair's first particle, which it does not reproduce.
        diffusion_hydrostatic: sph::core::DiffusionHydrostatic::Linear,
        xsph,
        threads: Some(2),
        ..SolverConfig::default()
    };
    Solver::new(scene, WendlandC2::new(1.5 * dx).unwrap(), config).unwrap()
}

/// The pair-once velocity gradient (each pair visited once, both sides
/// added) against a brute-force O(N²) sum `Σ_b V_b (ṽ_b − ṽ_a) ⊗ ∇_a W_ab`
/// with the walls' no-slip velocity, through the viscosity it sets: the
/// study's sediment bed in its Herschel–Bulkley–Papanastasiou form (a
/// smooth law, so rounding cannot flip a yield switch), after the gate has
/// started to rise and the water to move, on both wall models.
#[test]
fn pair_once_strain_rates_match_brute_force_on_the_sediment_bed() {
    use sph::core::{BoundaryModel, Slip};
    use sph::rheology::{strain_rate_magnitude, Rheology, RheologyState, Viscoplastic};
    use sph::scenes::BedKind;
    for boundary in [
        BoundaryModel::Dbc,
        BoundaryModel::Mdbc { slip: Slip::NoSlip },
    ] {
        let mut case = DamBreakBed::study(0.018);
        case.dx = 0.009;
        case.bed = BedKind::Sediment {
            density: 1890.0,
            yield_stress: 5.0,
            viscosity: 0.1,
            alpha: 1000.0,
        };
        let config = SolverConfig {
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            // The brute force below takes δ-SPH's hydrostatic term linearised
            // at rest; the local form is second order in ρ_b − ρ_a about the
            // pair's first particle, which it does not reproduce.
            diffusion_hydrostatic: sph::core::DiffusionHydrostatic::Linear,
            boundary,
            threads: Some(2),
            ..SolverConfig::default()
        };
        let scene = case.build::<Viscoplastic>().unwrap();
        let kernel = WendlandC2::new(1.5 * case.dx).unwrap();
        let mut s = Solver::new(scene, kernel, config).unwrap();
        for _ in 0..60 {
            s.step().unwrap();
        }
        s.evaluate_rates().unwrap();
        let p = s.particles();
        let k = s.kernel();
        let s2 = k.support_radius().powi(2);
        let n = p.len();
        let fluid = |i: usize| p.kind[i].is_fluid();
        // Under mDBC the walls' densities come from their ghost nodes: the
        // solver's state holds them after the evaluation.
        let vol = |i: usize| p.mass[i] / p.density[i];
        // Under mDBC the walls' viscous-term velocity is not exposed: only
        // particles clear of walls are compared there.
        let vv = no_slip_velocities(p, k);
        let (mut worst, mut yielded, mut checked) = (0.0f64, 0, 0);
        for a in (0..n).filter(|&a| fluid(a)) {
            let mut gv = nalgebra::Matrix2::zeros();
            for b in 0..n {
                let r = p.position[a] - p.position[b];
                let r2 = r.norm_squared();
                if a == b || r2 >= s2 {
                    continue;
                }
                // Walls with their viscous-term velocity: under mDBC the
                // solver's own (not exposed) — only fluid pairs there.
                if !fluid(b) && boundary != BoundaryModel::Dbc {
                    continue;
                }
                gv += (vv[b] - vv[a]) * (r * (k.f(r2.sqrt()) * vol(b))).transpose();
            }
            let near_wall =
                (0..n).any(|b| !fluid(b) && (p.position[a] - p.position[b]).norm_squared() < s2);
            if boundary != BoundaryModel::Dbc && near_wall {
                continue;
            }
            let d = (gv + gv.transpose()) * 0.5;
            let law = s.materials()[p.phase[a] as usize].rheology;
            let mu = law.viscosity_in(&RheologyState::from_strain_rate(strain_rate_magnitude(&d)));
            let got = s.viscosity()[a];
            worst = worst.max((got - mu).abs() / mu);
            checked += 1;
            yielded += (p.phase[a] == 1 && got < 0.5 * law.max_viscosity()) as usize;
        }
        println!("{boundary:?}: {checked} fluid particles, worst relative viscosity difference {worst:.2e}, {yielded} yielded bed particles");
        // Under mDBC only particles clear of walls are compared (the bed,
        // two particles deep, lies on the floor).
        let dbc = boundary == BoundaryModel::Dbc;
        assert!(
            checked > 500 && (yielded > 10 || !dbc),
            "{checked} checked, {yielded} yielded"
        );
        assert!(
            worst < 1e-9,
            "{boundary:?}: viscosity differs by {worst} relative"
        );
    }
}

/// The pair-once strain-rate pass adds its terms in the sweep's band order,
/// so a strain-rate scene gives the same bits on one and two threads: the
/// Bingham and the frictional sediment beds, 80 steps with the gate
/// rising, every position, velocity, density and viscosity compared.
#[test]
fn strain_rate_scenes_give_the_same_bits_on_one_and_two_threads() {
    use sph::rheology::{Bingham, Viscoplastic};
    use sph::scenes::{BedKind, SceneRheology};
    fn run<R: SceneRheology>(bed: BedKind, threads: usize) -> (Vec<u64>, u64) {
        let mut case = DamBreakBed::study(0.018);
        case.dx = 0.009;
        case.bed = bed;
        let config = SolverConfig {
            artificial_viscosity: 0.02,
            density_diffusion: Some(0.1),
            // The brute force below takes δ-SPH's hydrostatic term linearised
            // at rest; the local form is second order in ρ_b − ρ_a about the
            // pair's first particle, which it does not reproduce.
            diffusion_hydrostatic: sph::core::DiffusionHydrostatic::Linear,
            threads: Some(threads),
            ..SolverConfig::default()
        };
        let kernel = WendlandC2::new(1.5 * case.dx).unwrap();
        let mut s = Solver::new(case.build::<R>().unwrap(), kernel, config).unwrap();
        for _ in 0..80 {
            s.step().unwrap();
        }
        let p = s.particles();
        let mut bits = Vec::new();
        for i in 0..p.len() {
            bits.extend(
                p.position[i]
                    .iter()
                    .chain(p.velocity[i].iter())
                    .map(|v| v.to_bits()),
            );
            bits.push(p.density[i].to_bits());
            bits.push(s.viscosity()[i].to_bits());
        }
        (bits, s.time().to_bits())
    }
    let bingham = BedKind::Sediment {
        density: 1890.0,
        yield_stress: 5.0,
        viscosity: 0.1,
        alpha: 1000.0,
    };
    assert!(
        run::<Bingham>(bingham, 1) == run::<Bingham>(bingham, 2),
        "Bingham bed"
    );
    let sand = BedKind::sand();
    assert!(
        run::<Viscoplastic>(sand, 1) == run::<Viscoplastic>(sand, 2),
        "frictional bed"
    );
}

/// The implicit viscous step assembles its rows and sums its dot products
/// in fixed blocks, so a collapse with it gives the same bits on one and
/// two threads (200 steps of a sand column, every position, velocity and
/// density compared), in both forms of the viscous term.
#[test]
fn implicit_viscous_step_gives_the_same_bits_on_one_and_two_threads() {
    use sph::core::ViscousForm;
    use sph::scenes::GranularColumn;
    fn run(threads: usize, viscous_form: ViscousForm) -> (Vec<u64>, u64, u64) {
        let column = GranularColumn {
            resolution: 8,
            viscous_form,
            ..GranularColumn::sand(1.0)
        };
        let mut s = column.solver(threads).unwrap();
        for _ in 0..200 {
            s.step().unwrap();
        }
        let p = s.particles();
        let mut bits = Vec::new();
        for i in 0..p.len() {
            bits.extend(
                p.position[i]
                    .iter()
                    .chain(p.velocity[i].iter())
                    .map(|v| v.to_bits()),
            );
            bits.push(p.density[i].to_bits());
        }
        let st = s.implicit_viscosity_stats();
        assert!(st.solves == 200 && st.iterations > 200, "{st:?}");
        (bits, s.time().to_bits(), st.iterations)
    }
    for form in [ViscousForm::Morris, ViscousForm::FullStress] {
        assert!(run(1, form) == run(2, form), "{form:?}");
    }
}

/// The suspension's volume fraction against a brute-force sum: a sand bed
/// (solid fraction 0.53) under water, every fifth particle of a row in
/// the water above made a grain. A lifted grain (phase share s about 0.4,
/// grain concentration c = 0.53 s below 0.3) takes Vand's viscosity
/// `μ_w exp(2.5 c/(1 − 39 c/64))` of the share summed over all pairs; a
/// grain inside the bed (share about 1, c = 0.53) keeps the frictional
/// law.
#[test]
fn lifted_grains_take_vands_viscosity_of_their_volume_fraction() {
    use sph::rheology::{Viscoplastic, YieldCriterion};
    let dx = 0.01;
    let mut b =
        SceneBuilder::<2, Tait, Viscoplastic>::new(dx, [-0.05, -0.05], [0.45, 0.45]).unwrap();
    let water = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 20.0).unwrap(),
            Viscoplastic::newtonian(1e-3).unwrap(),
        ))
        .unwrap();
    let law = Viscoplastic::herschel_bulkley(0.0, 0.1, 1.0, 100.0, 100.0)
        .unwrap()
        .with_friction(30f64.to_radians(), YieldCriterion::Coulomb)
        .unwrap()
        .with_suspension(1e-3, 0.53, 0.3)
        .unwrap();
    let sand = b
        .add_material(
            Material::new("sand", Tait::new(1892.0, 20.0).unwrap(), law).with_overburden(8750.0),
        )
        .unwrap();
    b.fill_box("bed", sand, [0.0, 0.0], [0.4, 0.1]).unwrap();
    b.fill_box("water", water, [0.0, 0.1], [0.4, 0.3]).unwrap();
    // Every fifth particle of a row 0.1 m above the bed becomes a grain.
    let mut scene = b.build().unwrap();
    let p = &mut scene.particles;
    let lifted: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i].is_fluid() && (p.position[i][1] - 0.205).abs() < 1e-9)
        .step_by(5)
        .collect();
    assert!(lifted.len() >= 6);
    for &i in &lifted {
        p.phase[i] = sand as u8;
        p.mass[i] = 1892.0 * dx * dx;
        p.density[i] = 1892.0;
        p.density_prev[i] = 1892.0;
    }
    let kernel = WendlandC2::<2>::new(1.3 * dx).unwrap();
    let s = Solver::new(
        scene,
        kernel,
        SolverConfig {
            threads: Some(2),
            ..SolverConfig::default()
        },
    )
    .unwrap();
    let p = s.particles();
    let fraction = |a: usize| {
        let (mut own, mut all) = (0.0, 0.0);
        for b in 0..p.len() {
            if p.kind[b].is_fluid() {
                let w = p.mass[b] / p.density[b] * kernel.w((p.position[a] - p.position[b]).norm());
                all += w;
                if p.phase[b] == p.phase[a] {
                    own += w;
                }
            }
        }
        own / all
    };
    for &i in &lifted {
        let c = 0.53 * fraction(i);
        assert!(c > 0.05 && c < 0.3, "a lifted grain: c = {c}");
        let vand = 1e-3 * (2.5 * c / (1.0 - 39.0 / 64.0 * c)).exp();
        let mu = s.viscosity()[i];
        assert!(
            (mu / vand - 1.0).abs() < 1e-12,
            "grain {i}: μ {mu}, Vand {vand} at c = {c}"
        );
    }
    // Inside the bed the frictional law: far above a suspension's.
    let deep = (0..p.len())
        .find(|&i| {
            p.kind[i].is_fluid() && (p.position[i] - Vector2::new(0.205, 0.045)).norm() < 1e-9
        })
        .unwrap();
    assert!(fraction(deep) > 0.999);
    assert!(
        s.viscosity()[deep] > 1.0,
        "bed grain: {}",
        s.viscosity()[deep]
    );
}
