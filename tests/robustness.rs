//! Robustness: arbitrary input thrown at every entry point returns `Ok` or
//! a typed error, never a panic (a panic fails the property), and every
//! scene that builds either steps or stops with a `SolverError`, never
//! leaving a NaN in its state.
//!
//! "Arbitrary" mixes the values that break codes (NaN, ±∞, ±0, subnormal,
//! `f64::MAX`, 1e±300, negative), magnitudes 10^−300..10^300, any `f64`
//! bit pattern, and plausible values (so the builders get far enough to
//! reach their later checks). 256 cases per entry point, fixed seeds, so
//! CI is reproducible. Scenes are held to a 4 MB memory limit: a spacing
//! that would need more is refused by the size guard, which is part of what
//! is tested, and what does build stays small enough to step.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sph::core::{
    BoundaryModel, CellOrder, Integrator, LinearMotion, Material, MemoryLimit, Precision,
    PressureTerm, SceneBuilder, Slip, Solver, SolverConfig, ViscousForm, ViscousStep,
};
use sph::eos::{Eos, Tait};
use sph::kernels::{CubicSpline, Kernel, WendlandC2};
use sph::rheology::{Bingham, Newtonian, Rheology};

const CASES: u32 = 256;

fn config(seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases: CASES,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Any `f64`, weighted towards the values that break codes.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            f64::MIN_POSITIVE,
            1e-300,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            -1.0,
            1.0,
        ]),
        2 => (-300i32..300).prop_map(|e| 10f64.powi(e)),
        2 => -10.0f64..10.0,
        1 => any::<f64>(),
    ]
}

/// A value from `plausible` most of the time (nine in ten), else [`wild`]:
/// a case with many parameters then often has all of them plausible but
/// one, and reaches the checks after the first.
fn mostly(plausible: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![9 => plausible, 1 => wild()]
}

/// A box: sorted corners inside the unit domain most of the time, else
/// corners in any order, outside the domain, degenerate or wild.
fn corners<const D: usize>() -> impl Strategy<Value = ([f64; D], [f64; D])> {
    let sorted = (
        prop::array::uniform3(0.0f64..0.9),
        prop::array::uniform3(0.02f64..0.5),
    )
        .prop_map(|(lo, size): ([f64; 3], [f64; 3])| {
            (
                std::array::from_fn(|d| lo[d]),
                std::array::from_fn(|d| (lo[d] + size[d]).min(1.0)),
            )
        });
    let any_order = (
        prop::array::uniform3(prop_oneof![4 => -0.3f64..1.3, 1 => wild()]),
        prop::array::uniform3(prop_oneof![4 => -0.3f64..1.3, 1 => wild()]),
    )
        .prop_map(|(a, b): ([f64; 3], [f64; 3])| {
            (std::array::from_fn(|d| a[d]), std::array::from_fn(|d| b[d]))
        });
    prop_oneof![3 => sorted, 1 => any_order]
}

/// The domain: the unit box most of the time, else arbitrary corners.
fn domain<const D: usize>() -> impl Strategy<Value = ([f64; D], [f64; D])> {
    prop_oneof![3 => Just(([0.0; D], [1.0; D])), 1 => corners::<D>()]
}

/// The spacing: coarse enough to build most of the time, else anything.
fn spacing() -> impl Strategy<Value = f64> {
    prop_oneof![6 => 0.03f64..0.2, 1 => 1e-4f64..0.03, 2 => wild()]
}

#[derive(Debug, Clone)]
enum Item {
    Fluid,
    Wall,
    Moving,
    Tank(usize),
}

fn item<const D: usize>() -> impl Strategy<Value = (Item, ([f64; D], [f64; D]), usize)> {
    let kind = prop_oneof![
        3 => Just(Item::Fluid),
        1 => Just(Item::Wall),
        1 => Just(Item::Moving),
        1 => (0usize..6).prop_map(Item::Tank),
    ];
    // Phase 0 most of the time; 1 and 2 may not exist.
    (
        kind,
        corners::<D>(),
        prop_oneof![4 => Just(0usize), 1 => 0usize..3],
    )
}

/// Tait parameters: all plausible four times in five, else each
/// plausible or wild on its own.
fn tait() -> impl Strategy<Value = (f64, f64, f64, f64, f64)> {
    let plausible = (
        500.0f64..3000.0,
        1.0f64..200.0,
        1.0f64..10.0,
        0.0f64..1e4,
        0.0f64..1e-3,
    );
    let any = (
        mostly(500.0..3000.0),
        mostly(1.0..200.0),
        mostly(1.0..10.0),
        mostly(0.0..1e4),
        mostly(0.0..1e-3),
    );
    prop_oneof![4 => plausible, 1 => any]
}

/// Bingham parameters `(μ, τ_y, α)`, as [`tait`].
fn bingham() -> impl Strategy<Value = (f64, f64, f64)> {
    let plausible = (1e-3f64..10.0, 0.0f64..100.0, 1.0f64..2000.0);
    let any = (mostly(0.0..10.0), mostly(0.0..100.0), mostly(1.0..2000.0));
    prop_oneof![4 => plausible, 1 => any]
}

/// A material from arbitrary parameters, or the typed error's text.
fn material(
    (rho0, c0, gamma, p_back, cohesion): (f64, f64, f64, f64, f64),
    (mu, tau, alpha): (f64, f64, f64),
    overburden: Option<f64>,
) -> Option<Material<Tait, Bingham>> {
    let eos = Tait::with_parameters(rho0, c0, gamma, p_back, cohesion).ok()?;
    let rheology = Bingham::new(mu, tau, alpha).ok()?;
    let m = Material::new("m", eos, rheology);
    Some(match overburden {
        Some(w) => m.with_overburden(w),
        None => m,
    })
}

fn finite_state<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
    s: &Solver<K, E, R, D>,
) -> Result<(), String> {
    let p = s.particles();
    for i in 0..p.len() {
        let ok = p.position[i].iter().all(|v| v.is_finite())
            && p.velocity[i].iter().all(|v| v.is_finite())
            && p.density[i].is_finite()
            && p.mass[i].is_finite();
        if !ok {
            return Err(format!(
                "step {}: particle {i} not finite: x {:?} v {:?} rho {}",
                s.steps(),
                p.position[i],
                p.velocity[i],
                p.density[i]
            ));
        }
    }
    if let Some((i, v)) = s
        .pressure()
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(format!("step {}: pressure of {i} is {v}", s.steps()));
    }
    Ok(())
}

/// Steps a scene that built with the default numerics (h = 1.5 Δx): 200
/// steps (20 above a thousand particles, to bound the test's time) or a
/// `SolverError`; the state finite after every step taken.
fn step_or_stop<const D: usize>(
    scene: sph::core::Scene<D, Tait, Bingham>,
) -> Result<(), TestCaseError> {
    let n = scene.particles.len();
    let Ok(kernel) = WendlandC2::<D>::new(1.5 * scene.particle_spacing) else {
        return Ok(());
    };
    let config = SolverConfig {
        threads: Some(1),
        ..SolverConfig::default()
    };
    let Ok(mut s) = Solver::new(scene, kernel, config) else {
        return Ok(());
    };
    for _ in 0..if n <= 1000 { 200 } else { 20 } {
        if s.step().is_err() {
            break;
        }
        finite_state(&s).map_err(TestCaseError::fail)?;
    }
    Ok(())
}

/// Builds whatever the arbitrary items make; `Ok(None)` when a builder
/// call refused (with a typed error, which is what is checked).
#[allow(clippy::type_complexity)]
fn arbitrary_scene<const D: usize>(
    dx: f64,
    (lo, hi): ([f64; D], [f64; D]),
    gravity: f64,
    periodic: bool,
    materials: &[Option<Material<Tait, Bingham>>],
    items: &[(Item, ([f64; D], [f64; D]), usize)],
    motion: (f64, f64, f64),
) -> Option<sph::core::Scene<D, Tait, Bingham>> {
    let mut b = SceneBuilder::<D, Tait, Bingham>::new(dx, lo, hi).ok()?;
    b.memory_limit(MemoryLimit::Bytes(4_000_000));
    let mut g = [0.0; D];
    g[D - 1] = gravity;
    let _ = b.gravity(g);
    b.periodic_x(periodic);
    for m in materials.iter().flatten() {
        let _ = b.add_material(m.clone());
    }
    let mut v = nalgebra::SVector::<f64, D>::zeros();
    v[0] = motion.1;
    let mid = b
        .add_motion("gate", LinearMotion::new(motion.0, v).until(motion.2))
        .ok();
    for (k, (kind, (a, c), phase)) in items.iter().enumerate() {
        let name = format!("item {k}");
        let _ = match kind {
            Item::Fluid => b.fill_box(&name, *phase, *a, *c),
            Item::Wall => b.add_wall_box(&name, *phase, *a, *c),
            Item::Moving => b.add_moving_box(&name, *phase, *a, *c, mid.unwrap_or(7)),
            Item::Tank(layers) => b.add_tank(&name, *phase, *a, *c, *layers),
        };
    }
    b.build().ok()
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0002))]

    /// 2-D builders: arbitrary spacing, domain, gravity, materials, motions,
    /// a fluid box and up to four more items of any kind and corners; the
    /// scenes that build hold finite particles.
    #[test]
    fn builders_2d_return_ok_or_a_typed_error(
        dx in spacing(),
        dom in domain::<2>(),
        gravity in mostly(-20.0..0.0),
        periodic in any::<bool>(),
        materials in prop::collection::vec((tait(), bingham(), prop::option::of(mostly(0.0..2e4))), 1..3),
        first in corners::<2>(),
        items in prop::collection::vec(item::<2>(), 0..5),
        motion in (mostly(0.0..1.0), mostly(-1.0..1.0), mostly(0.0..2.0)),
    ) {
        let materials: Vec<_> = materials.into_iter().map(|(t, r, w)| material(t, r, w)).collect();
        // A fluid box first, then anything.
        let items: Vec<_> = std::iter::once((Item::Fluid, first, 0)).chain(items).collect();
        if let Some(scene) = arbitrary_scene(dx, dom, gravity, periodic, &materials, &items, motion) {
            let p = &scene.particles;
            prop_assert!(!p.is_empty());
            prop_assert!(p.position.iter().all(|x| x.iter().all(|v| v.is_finite())));
            prop_assert!(p.density.iter().chain(&p.mass).all(|v| v.is_finite() && *v > 0.0));
            step_or_stop(scene)?;
        }
    }
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0003))]

    /// The same in 3-D.
    #[test]
    fn builders_3d_return_ok_or_a_typed_error(
        dx in spacing(),
        dom in domain::<3>(),
        gravity in mostly(-20.0..0.0),
        materials in prop::collection::vec((tait(), bingham(), prop::option::of(mostly(0.0..2e4))), 1..3),
        first in corners::<3>(),
        items in prop::collection::vec(item::<3>(), 0..4),
        motion in (mostly(0.0..1.0), mostly(-1.0..1.0), mostly(0.0..2.0)),
    ) {
        let materials: Vec<_> = materials.into_iter().map(|(t, r, w)| material(t, r, w)).collect();
        // A fluid box first, then anything.
        let items: Vec<_> = std::iter::once((Item::Fluid, first, 0)).chain(items).collect();
        if let Some(scene) = arbitrary_scene(dx, dom, gravity, false, &materials, &items, motion) {
            let p = &scene.particles;
            prop_assert!(p.position.iter().all(|x| x.iter().all(|v| v.is_finite())));
            prop_assert!(p.density.iter().chain(&p.mass).all(|v| v.is_finite() && *v > 0.0));
            step_or_stop(scene)?;
        }
    }
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0004))]

    /// Materials: the constructors take any parameters, and a material that
    /// constructs evaluates pressure, density and viscosity at any argument
    /// without panicking; at states near rest the results are finite.
    #[test]
    fn materials_construct_or_refuse_and_evaluate_anywhere(
        t in tait(),
        r in bingham(),
        mu in wild(),
        rho in wild(),
        p in wild(),
        chi in wild(),
        rate in wild(),
        near in 0.9f64..1.1,
    ) {
        let _ = Newtonian::new(mu).map(|n| n.effective_viscosity(rate));
        if let Ok(eos) = Tait::with_parameters(t.0, t.1, t.2, t.3, t.4) {
            let _ = eos.pressure(rho, chi);
            let _ = eos.density(p, chi);
            let _ = eos.sound_speed(rho);
            let rho0 = eos.rest_density();
            prop_assert!(eos.sound_speed(near * rho0).is_finite());
        }
        if let Ok(b) = Bingham::new(r.0, r.1, r.2) {
            let _ = b.effective_viscosity(rate);
            let v = b.effective_viscosity(rate.abs().min(1e6));
            prop_assert!(v.is_finite() && v >= 0.0, "{b:?} at {rate}: {v}");
            prop_assert!(b.max_viscosity().is_finite());
        }
    }
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0005))]

    /// Kernels of any smoothing length in 2-D and 3-D construct or refuse;
    /// one that constructs evaluates anywhere, finite at finite distances.
    #[test]
    fn kernels_construct_or_refuse_and_evaluate_anywhere(h in wild(), r in wild(), q in 0.0f64..3.0) {
        fn check<K: Kernel<D>, const D: usize>(k: K, r: f64, q: f64) -> Result<(), TestCaseError> {
            let _ = (k.w(r), k.dw_dr(r), k.f(r));
            let x = q * k.smoothing_length();
            prop_assert!(k.w(x).is_finite() && k.dw_dr(x).is_finite(), "{k:?} at {x}");
            Ok(())
        }
        if let Ok(k) = WendlandC2::<2>::new(h) { check(k, r, q)?; }
        if let Ok(k) = WendlandC2::<3>::new(h) { check(k, r, q)?; }
        if let Ok(k) = CubicSpline::<2>::new(h) { check(k, r, q)?; }
        if let Ok(k) = CubicSpline::<3>::new(h) { check(k, r, q)?; }
    }
}

/// A small column in a tank (150 fluid, 216 wall particles).
fn small_scene(dx: f64) -> sph::core::Scene<2, Tait, Bingham> {
    let mut b = SceneBuilder::<2, Tait, Bingham>::new(dx, [-0.1, -0.1], [0.4, 0.4]).unwrap();
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 15.0).unwrap(),
            Bingham::new(1e-3, 0.0, 1000.0).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", w, [0.0, 0.0], [0.1, 0.15]).unwrap();
    b.add_tank("tank", w, [0.0, 0.0], [0.3, 0.3], 3).unwrap();
    b.build().unwrap()
}

fn integrator() -> impl Strategy<Value = Integrator> {
    prop_oneof![
        Just(Integrator::Symplectic),
        (0usize..60).prop_map(|euler_interval| Integrator::Verlet { euler_interval }),
    ]
}

fn boundary() -> impl Strategy<Value = BoundaryModel> {
    prop_oneof![
        Just(BoundaryModel::Dbc),
        Just(BoundaryModel::Mdbc { slip: Slip::NoSlip }),
        Just(BoundaryModel::Mdbc {
            slip: Slip::FreeSlip
        }),
    ]
}

fn viscous_step() -> impl Strategy<Value = ViscousStep> {
    prop_oneof![
        3 => Just(ViscousStep::Explicit),
        1 => (mostly(1e-12..0.1), 0usize..200).prop_map(|(tolerance, max_iterations)| {
            ViscousStep::Implicit { tolerance, max_iterations }
        }),
    ]
}

fn optional(s: impl Strategy<Value = f64>) -> impl Strategy<Value = Option<f64>> {
    prop::option::of(s)
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0006))]

    /// `Solver::new` with any configuration and any smoothing length on a
    /// small valid scene returns `Ok` or a typed error; a solver that
    /// starts takes 20 steps or stops with a `SolverError`, its state finite.
    #[test]
    fn solver_new_takes_any_configuration(
        h_over_dx in mostly(0.6..3.0),
        cfl in mostly(0.05..1.0),
        alpha in mostly(0.0..1.0),
        delta in optional(mostly(0.0..1.0)),
        xsph in optional(mostly(0.0..1.0)),
        fixed_dt in prop_oneof![3 => Just(None), 1 => optional(mostly(1e-6..1e-3))],
        max_dt in optional(mostly(1e-5..1e-2)),
        min_dt in mostly(0.0..1e-8),
        reorder in 0usize..50,
        threads in prop::option::of(0usize..3),
        limits in (mostly(0.1..0.99), mostly(1.01..10.0)),
        gauge in 0usize..10,
        integrator in integrator(),
        boundary in boundary(),
        cubic in any::<bool>(),
        viscous in viscous_step(),
        full_stress in any::<bool>(),
        single in any::<bool>(),
        by_id in any::<bool>(),
        bands in proptest::option::of(0usize..4),
        riemann in optional(mostly(0.0..10.0)),
        kgc in prop::option::of((mostly(0.0..1.0), mostly(0.0..1.2))),
        local_hydro in any::<bool>(),
    ) {
        let dx = 0.01;
        let config = SolverConfig {
            integrator,
            cfl,
            artificial_viscosity: alpha,
            density_diffusion: delta,
            xsph,
            fixed_dt,
            max_dt,
            min_dt,
            reorder_interval: reorder,
            threads,
            density_limits: limits,
            gauge_min_neighbours: gauge,
            boundary,
            memory_limit: MemoryLimit::Bytes(4_000_000),
            viscous_step: viscous,
            viscous_form: if full_stress { ViscousForm::FullStress } else { ViscousForm::Morris },
            precision: if single { Precision::F32 } else { Precision::F64 },
            cell_order: if by_id { CellOrder::Id } else { CellOrder::Storage },
            band_layers: bands,
            // Either policy, with limits in and out of [0, 1].
            leave_domain: if by_id {
                sph::core::LeavePolicy::Stop
            } else {
                sph::core::LeavePolicy::Remove { max_removed_fraction: cfl - 0.2 }
            },
            shifting: None,
            pressure_term: riemann.map_or(PressureTerm::Standard, |eta| PressureTerm::Riemann { eta }),
            gradient_correction: kgc.map(|(lambda_identity, lambda_full)| {
                sph::core::GradientCorrection { lambda_identity, lambda_full }
            }),
            diffusion_hydrostatic: if local_hydro {
                sph::core::DiffusionHydrostatic::Local
            } else {
                sph::core::DiffusionHydrostatic::Linear
            },
            time_step_speed_factor: None,
            damping: None,
        };
        let h = h_over_dx * dx;
        let scene = small_scene(dx);
        macro_rules! run {
            ($k:expr) => {
                if let Ok(k) = $k {
                    if let Ok(mut s) = Solver::new(scene.clone(), k, config.clone()) {
                        for _ in 0..20 {
                            if s.step().is_err() { break; }
                            finite_state(&s).map_err(TestCaseError::fail)?;
                        }
                    }
                }
            };
        }
        if cubic { run!(CubicSpline::<2>::new(h)); } else { run!(WendlandC2::<2>::new(h)); }
    }
}

proptest! {
    #![proptest_config(config(0x0b57_ac1e_0007))]

    /// Scenes that build step: a column of arbitrary (valid) material in a
    /// tank, under arbitrary valid numerics, takes 200 steps or stops with
    /// a `SolverError`; after every step taken its state is finite.
    #[test]
    fn scenes_that_build_step_or_stop_with_an_error(
        dx in 0.012f64..0.04,
        width in 0.03f64..0.2,
        height in 0.03f64..0.25,
        t in (100.0f64..3000.0, 1.0f64..100.0, 1.0f64..8.0, 0.0f64..1e4, 0.0f64..1e-4),
        r in (0.0f64..5.0, 0.0f64..200.0, 1.0f64..1000.0),
        overburden in prop::option::of(0.0f64..2e4),
        h_over_dx in 0.6f64..2.5,
        cfl in 0.05f64..1.0,
        alpha in 0.0f64..1.0,
        delta in optional(0.0f64..1.0),
        xsph in optional(0.0f64..1.0),
        integrator in integrator(),
        boundary in boundary(),
        threads in 1usize..3,
    ) {
        let Some(m) = material(t, r, overburden) else { return Ok(()) };
        let mut b = SceneBuilder::<2, Tait, Bingham>::new(dx, [-0.15, -0.15], [0.45, 0.45]).unwrap();
        b.memory_limit(MemoryLimit::Bytes(4_000_000));
        let w = b.add_material(m).unwrap();
        b.fill_box("column", w, [0.0, 0.0], [width, height]).unwrap();
        b.add_tank("tank", w, [0.0, 0.0], [0.3, 0.3], 3).unwrap();
        let Ok(scene) = b.build() else { return Ok(()) };
        let config = SolverConfig {
            integrator,
            cfl,
            artificial_viscosity: alpha,
            density_diffusion: delta,
            xsph,
            threads: Some(threads),
            boundary,
            ..SolverConfig::default()
        };
        let Ok(kernel) = WendlandC2::<2>::new(h_over_dx * dx) else { return Ok(()) };
        let Ok(mut s) = Solver::new(scene, kernel, config) else { return Ok(()) };
        for _ in 0..200 {
            if s.step().is_err() { break; }
            finite_state(&s).map_err(TestCaseError::fail)?;
        }
    }
}
