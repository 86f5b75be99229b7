//! Frictional (Coulomb) yield on an infinite slope: a dry granular layer on
//! an inclined plane stays at rest below its friction angle and flows above
//! it; a cohesive layer yields only below its critical depth
//! `z_c = c/(ρ g (sin θ − cos θ tan φ))`.

use sph::scenes::InclinedLayer;

/// What a run of the layer shows: the largest fluid speed over the run and
/// the depth-averaged velocity along the slope at its end (m/s).
struct Motion {
    max_speed: f64,
    mean_u: f64,
    steps: u64,
}

fn run(layer: &InclinedLayer, t_end: f64) -> Motion {
    // About a hundred particles: one thread spends less on hand-overs.
    let (s, max_speed) = layer.run(t_end, 1).unwrap();
    Motion {
        max_speed,
        mean_u: InclinedLayer::mean_velocity(&s, 0.0),
        steps: s.steps(),
    }
}

#[test]
fn a_dry_layer_rests_below_its_friction_angle_and_flows_above_it() {
    let t_end = 1.0;
    let below = InclinedLayer::dry_sand(25.0);
    let above = InclinedLayer::dry_sand(35.0);
    let scale = (InclinedLayer::G * below.depth).sqrt();
    assert!(!below.yields() && above.yields());
    let rest = run(&below, t_end);
    let flow = run(&above, t_end);
    let a = above.sliding_acceleration();
    println!(
        "inclined plane, phi = 30 deg: 25 deg max speed {:.3} % of sqrt(g d) ({} steps); \
         35 deg mean velocity {:.3} m/s at 1 s against the sliding bound a t = {:.3} m/s \
         ({} steps)",
        100.0 * rest.max_speed / scale,
        rest.steps,
        flow.mean_u,
        a * t_end,
        flow.steps
    );
    assert!(
        rest.max_speed < 0.01 * scale,
        "below phi the layer moved at {} m/s",
        rest.max_speed
    );
    // Above φ it flows, and no faster than its weight less the basal
    // friction allows.
    assert!(
        flow.mean_u > 0.3 * a * t_end && flow.mean_u < 1.05 * a * t_end,
        "above phi the mean velocity {} m/s, sliding bound {} m/s",
        flow.mean_u,
        a * t_end
    );
}

#[test]
fn a_cohesive_layer_yields_below_its_critical_depth_and_carries_a_plug_above_it() {
    // φ = 30° on a 45° slope, c set for z_c = 1 m, the layer 2 m deep:
    // after 2 s (five times ρ (d − z_c)²/K) the lower half shears in the
    // steady parabolic profile and the upper half rides on it as a plug.
    let layer = InclinedLayer::cohesive(45.0, 30.0, 1.0);
    assert!((layer.critical_depth() - 1.0).abs() < 1e-12);
    let (s, _) = layer.run(2.0, 1).unwrap();
    let z = layer.yield_surface_depth(&s);
    let p = s.particles();
    let top: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] > layer.depth - 0.5)
        .map(|i| p.velocity[i][0])
        .collect();
    let plug = top.iter().sum::<f64>() / top.len() as f64;
    // The plug is rigid but for its creep under the viscosity cap: its
    // speed varies by less than 2 %.
    let spread = top.iter().fold(0.0f64, |m, u| m.max((u - plug).abs())) / plug;
    let steady = layer.regularised_plug_speed().unwrap();
    println!(
        "cohesive layer, z_c = 1 m: yield surface at {z:.4} m ({:+.1} %), plug speed {plug:.4} m/s \
         against the law's steady {steady:.4} m/s ({:+.1} %) and the rigid plug's {:.4} m/s ({:+.1} %), \
         spread {:.2} % ({} steps)",
        100.0 * (z - 1.0),
        100.0 * (plug / steady - 1.0),
        layer.plug_speed(),
        100.0 * (plug / layer.plug_speed() - 1.0),
        100.0 * spread,
        s.steps()
    );
    assert!(
        (z - 1.0).abs() < 0.1,
        "yield surface at {z} m, critical depth 1 m"
    );
    assert!(
        (plug / steady - 1.0).abs() < 0.03,
        "plug speed {plug} m/s, the law's steady {steady} m/s"
    );
    assert!(spread < 0.02, "the plug is sheared: spread {spread}");
}

/// The implicit viscous step against the explicit one on the collapse of a
/// sand column (a = 0.5, 10 particles across its height, μ_max = 10⁴ Pa·s
/// so that the explicit run stays affordable), both with the Morris form
/// of the viscous term (the explicit step's only form): after 0.1 s (one √(H/g))
/// the front's advance agrees within 5 % (it moves by whole particles) and
/// the kinetic energy within 2 %, with tens of times fewer steps.
#[test]
fn implicit_and_explicit_viscous_steps_give_the_same_collapse() {
    use sph::scenes::GranularColumn;
    let column = GranularColumn {
        resolution: 10,
        viscosity_cap: 1e4,
        viscous_form: sph::core::ViscousForm::Morris,
        ..GranularColumn::sand(0.5)
    };
    let run = |implicit: bool| {
        let c = GranularColumn { implicit, ..column };
        let mut s = c.solver(2).unwrap();
        s.run_until(0.1, |_| {}).unwrap();
        let g = s.phase_gauges()[0];
        (g.front_x, g.kinetic_energy, s.steps())
    };
    let (fi, ki, ni) = run(true);
    let (fe, ke, ne) = run(false);
    println!(
        "collapse at 0.1 s: implicit front {fi:.5} m, KE {ki:.5e} J/m in {ni} steps; \
         explicit {fe:.5} m, {ke:.5e} J/m in {ne} steps"
    );
    let l = column.width;
    assert!(fi > l + 0.01 && fe > l + 0.01, "the column spreads");
    assert!(((fi - l) / (fe - l) - 1.0).abs() < 0.05, "front");
    assert!((ki / ke - 1.0).abs() < 0.02, "kinetic energy");
    assert!(ne > 20 * ni, "the explicit viscous limit binds");
}

/// A sand column of aspect ratio 0.5 (10 particles across its height)
/// collapses and comes to rest within 6 √(H/g): the top of the column at
/// the wall stays intact (H∞ = H, as observed for a ≲ 1), the runout is
/// within half of the channel experiments' `1.2 a` and the deposit's
/// surface is no steeper than φ. A frictionless material would reach the
/// end wall; a material that did not yield would not move.
#[test]
fn a_low_sand_column_collapses_and_comes_to_rest() {
    use sph::scenes::GranularColumn;
    let column = GranularColumn {
        resolution: 10,
        ..GranularColumn::sand(0.5)
    };
    let h = column.height();
    let (s, d) = column.run(6.0, 2, |_| {}).unwrap();
    let runout = (d.runout - column.width) / column.width;
    let law = GranularColumn::lajeunesse_runout(0.5);
    println!(
        "a = 0.5: rest at {:.3} s, max speed {:.2e} m/s, (L∞ − L)/L = {runout:.3} (law {law:.3}), \
         H∞/H = {:.3}, slope {:.1}° ({} steps)",
        d.time,
        d.max_speed,
        d.height / h,
        d.slope_deg,
        s.steps()
    );
    assert!(
        d.at_rest && d.max_speed < 0.01 * (GranularColumn::G * h).sqrt(),
        "at rest"
    );
    assert!((d.height - h).abs() < 0.5 * column.dx(), "top intact");
    assert!(runout > 0.5 * law && runout < 1.5 * law, "runout");
    assert!(
        d.slope_deg > 10.0 && d.slope_deg < column.friction_deg,
        "slope"
    );
}

/// The inclined-plane checks with the implicit viscous step, free of the
/// explicit limit that sets their step counts (59 029 steps a second for
/// the dry layer): the dry layer rests at 25° (max speed below 1 % of
/// √(g d)) and the cohesive layer's plug base is within 10 % of z_c, in
/// tens of times fewer steps; with the cap ten times higher (which the
/// explicit step would pay for with ten times the steps) the plug hardly
/// creeps and rides at the rigid-plug analysis's speed within 3 %.
#[test]
fn the_inclined_plane_checks_hold_with_the_implicit_viscous_step() {
    let rest = InclinedLayer {
        implicit: true,
        ..InclinedLayer::dry_sand(25.0)
    };
    let (s, vmax) = rest.run(1.0, 1).unwrap();
    let d = rest.depth;
    println!(
        "implicit, dry 25°: max speed {:.3} % of √(g d) in {} steps",
        100.0 * vmax / (InclinedLayer::G * d).sqrt(),
        s.steps()
    );
    assert!(vmax < 0.01 * (InclinedLayer::G * d).sqrt(), "at rest");
    assert!(s.steps() < 2_000, "no viscous limit: {} steps", s.steps());
    let layer = InclinedLayer {
        implicit: true,
        viscosity_cap: 1e6,
        ..InclinedLayer::cohesive(45.0, 30.0, 1.0)
    };
    let (s, _) = layer.run(2.0, 1).unwrap();
    let (z, zc) = (layer.yield_surface_depth(&s), layer.critical_depth());
    let plug = InclinedLayer::mean_velocity(&s, layer.depth - 0.5 * zc);
    println!(
        "implicit, c–φ at 45°, μ_max 10⁶ Pa·s: plug base {z:.4} m (z_c {zc:.4} m), plug speed \
         {plug:.4} m/s against the rigid plug's {:.4} m/s, in {} steps",
        layer.plug_speed(),
        s.steps()
    );
    assert!((z - zc).abs() < 0.1 * zc, "plug base {z} against {zc}");
    assert!(
        (plug / layer.plug_speed() - 1.0).abs() < 0.03,
        "plug speed {plug} m/s against the rigid plug's {} m/s",
        layer.plug_speed()
    );
}

/// The dry layer in the full-stress form of the viscous term, whose pair
/// directions are weighted so that the kernel's fourth moment is isotropic
/// on the layer's lattice: it rests at 25° and flows at 35° no faster than
/// the rigid sliding bound, as in the Morris form. Unweighted, the form's
/// shear along the lattice is 0.81 of the nominal one (h = 1.3 Δx) and the
/// 35° layer ran at 128 % of the bound, as a friction angle near 25° would.
#[test]
fn the_full_stress_form_keeps_the_friction_angle_on_a_lattice() {
    use sph::core::ViscousForm;
    let layer = |slope| InclinedLayer {
        implicit: true,
        viscous_form: ViscousForm::FullStress,
        ..InclinedLayer::dry_sand(slope)
    };
    let (below, above) = (layer(25.0), layer(35.0));
    let scale = (InclinedLayer::G * below.depth).sqrt();
    let (rest, flow) = (run(&below, 1.0), run(&above, 1.0));
    let bound = above.sliding_acceleration() * 1.0;
    println!(
        "full stress: 25° max speed {:.3} % of √(g d); 35° mean velocity {:.1} % of the sliding bound",
        100.0 * rest.max_speed / scale,
        100.0 * flow.mean_u / bound
    );
    assert!(rest.max_speed < 0.01 * scale, "25°: {} m/s", rest.max_speed);
    assert!(
        flow.mean_u > 0.3 * bound && flow.mean_u < 1.05 * bound,
        "35°: {} m/s against {bound} m/s",
        flow.mean_u
    );
}

/// The two discrete forms of the viscous term on a square of viscous
/// fluid (no gravity, no walls) spun as a rigid body, ω = 2 rad/s. Rigid
/// rotation has no strain rate, so the full stress `∇·(2μD)` exerts no
/// torque: under the full-stress form, whose pair forces are central like
/// the pressure's, the angular momentum about the centre of mass is
/// conserved over 40 implicit steps at about 30 times the explicit viscous
/// limit, to within 10⁻⁷ (the solves stop at a relative residual of
/// 10⁻⁸). The Morris form's pair forces lie along `v_a − v_b`,
/// across the pair for a rotation: they brake the spin, here by more than
/// half.
#[test]
fn the_full_stress_form_leaves_rigid_rotation_alone_and_the_morris_form_brakes_it() {
    use sph::core::{Material, SceneBuilder, Solver, SolverConfig, ViscousForm, ViscousStep};
    use sph::eos::Tait;
    use sph::kernels::WendlandC2;
    use sph::rheology::Newtonian;
    let (dx, side, omega, mu) = (0.01, 0.2, 2.0, 5000.0);
    let spin = |form: ViscousForm| -> f64 {
        let mut b = SceneBuilder::<2, Tait, Newtonian>::new(dx, [-0.3, -0.3], [0.3, 0.3]).unwrap();
        b.gravity([0.0, 0.0]).unwrap();
        let fluid = b
            .add_material(Material::new(
                "syrup",
                Tait::new(1000.0, 20.0).unwrap(),
                Newtonian::new(mu).unwrap(),
            ))
            .unwrap();
        b.fill_box("square", fluid, [-0.5 * side; 2], [0.5 * side; 2])
            .unwrap();
        let mut scene = b.build().unwrap();
        let p = &mut scene.particles;
        for i in 0..p.len() {
            let x = p.position[i];
            p.velocity[i][0] = -omega * x[1];
            p.velocity[i][1] = omega * x[0];
        }
        let h = 1.3 * dx;
        let config = SolverConfig {
            viscous_step: ViscousStep::implicit(),
            viscous_form: form,
            threads: Some(2),
            ..SolverConfig::default()
        };
        let mut s = Solver::new(scene, WendlandC2::<2>::new(h).unwrap(), config).unwrap();
        let momentum = |s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>| {
            let p = s.particles();
            let m: f64 = p.mass.iter().sum();
            let c: [f64; 2] = std::array::from_fn(|d| {
                (0..p.len())
                    .map(|i| p.mass[i] * p.position[i][d])
                    .sum::<f64>()
                    / m
            });
            (0..p.len())
                .map(|i| {
                    let (x, v) = (p.position[i], p.velocity[i]);
                    p.mass[i] * ((x[0] - c[0]) * v[1] - (x[1] - c[1]) * v[0])
                })
                .sum::<f64>()
        };
        let l0 = momentum(&s);
        for _ in 0..40 {
            s.step().unwrap();
        }
        // The acoustic limit sets the step: 30 times the viscous one.
        let explicit_limit = 0.125 * h * h * 1000.0 / mu;
        assert!(s.time() > 40.0 * 20.0 * explicit_limit, "t = {}", s.time());
        momentum(&s) / l0 - 1.0
    };
    let (full, morris) = (spin(ViscousForm::FullStress), spin(ViscousForm::Morris));
    println!("rigid rotation, 40 steps: angular momentum changed by {full:.3e} (full stress), {morris:.3e} (Morris)");
    assert!(full.abs() < 1e-7, "full-stress form: {full}");
    assert!(morris < -0.5, "Morris form: {morris}");
}

/// The low sand column (a = 0.5, 10 particles across its height) in both
/// forms of the viscous term. The Morris form drops `∇·(μ∇vᵀ)`, a term
/// that matters where the viscosity jumps by orders of magnitude between
/// the yielded flank and the rigid core: its runout falls a third short of
/// the channel law `1.2 a`. With the full stress the runout comes within
/// 15 % of the law and at least a fifth beyond the Morris form's; both
/// deposits come to rest with the top intact.
#[test]
fn the_full_stress_form_carries_the_low_column_to_the_law() {
    use sph::core::ViscousForm;
    use sph::scenes::GranularColumn;
    let law = GranularColumn::lajeunesse_runout(0.5);
    let run = |viscous_form| {
        let column = GranularColumn {
            resolution: 10,
            viscous_form,
            ..GranularColumn::sand(0.5)
        };
        let (_, d) = column.run(8.0, 2, |_| {}).unwrap();
        assert!(
            d.at_rest,
            "{viscous_form:?}: still moving at {:.2e} m/s",
            d.max_speed
        );
        assert!(
            (d.height - column.height()).abs() < 0.5 * column.dx(),
            "top intact"
        );
        (d.runout - column.width) / column.width
    };
    let (full, morris) = (run(ViscousForm::FullStress), run(ViscousForm::Morris));
    println!(
        "a = 0.5, 10 across: ΔL/L = {full:.3} (full stress), {morris:.3} (Morris); law {law:.3}"
    );
    assert!((full / law - 1.0).abs() < 0.15, "full stress: {full}");
    assert!(
        full > 1.2 * morris,
        "full stress {full} against Morris {morris}"
    );
}

#[test]
fn the_steady_plug_of_the_regularised_law_tends_to_the_rigid_plug_and_creeps_under_its_cap() {
    // No simulation: the quadrature of the steady profile of the law as
    // set. With the cap and the exponent far out of the way it gives the
    // rigid-plug analysis; with the preset's cap (10⁵ Pa·s) the plug
    // creeps at τ/μ_max, which adds ρ g sin θ z_c² (1 − 1/12)/(2 μ_max) to
    // its upper half's mean speed, and the band above the yield surface
    // where τ/μ_max exceeds (τ − τ_y)/K adds a little more.
    let ideal = InclinedLayer {
        viscosity_cap: 1e13,
        exponent: 1e7,
        ..InclinedLayer::cohesive(45.0, 30.0, 1.0)
    };
    let u = ideal.regularised_plug_speed().unwrap();
    assert!(
        (u / ideal.plug_speed() - 1.0).abs() < 1e-4,
        "{u} against the rigid plug's {}",
        ideal.plug_speed()
    );
    let layer = InclinedLayer::cohesive(45.0, 30.0, 1.0);
    let (u, rigid) = (layer.regularised_plug_speed().unwrap(), layer.plug_speed());
    let tau_c = layer.density * InclinedLayer::G * 45f64.to_radians().sin();
    let creep = tau_c * (1.0 - 1.0 / 12.0) / (2.0 * layer.viscosity_cap);
    let excess = u - rigid;
    println!(
        "steady plug {u:.5} m/s, rigid {rigid:.5} m/s, creep of the plug alone {creep:.5} m/s"
    );
    assert!(
        excess > creep && excess < 1.25 * creep,
        "excess {excess} m/s against the plug's creep {creep} m/s"
    );
}
