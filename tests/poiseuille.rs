//! Newtonian start-up Poiseuille flow between fixed plates (Morris, Fox &
//! Zhu 1997 parameters) against the analytic series solution.

use sph::core::{Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;
use sph::scenes::Channel;

use crate::common::poiseuille_u as analytic;

/// L2 error of the row-averaged x velocity against the analytic profile,
/// relative to `scale`.
fn profile_error(
    s: &Solver<WendlandC2<2>, Tait, Newtonian, 2>,
    rows: usize,
    dx: f64,
    f: f64,
    nu: f64,
    l: f64,
    scale: f64,
) -> f64 {
    let p = s.particles();
    let mut sum = vec![0.0; rows];
    let mut cnt = vec![0usize; rows];
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            let r = ((p.position[i][1] / dx).floor() as isize).clamp(0, rows as isize - 1) as usize;
            sum[r] += p.velocity[i][0];
            cnt[r] += 1;
        }
    }
    let mut e2 = 0.0;
    for r in 0..rows {
        let y = (r as f64 + 0.5) * dx;
        let u = sum[r] / cnt[r] as f64;
        e2 += (u - analytic(y, s.time(), f, nu, l)).powi(2);
    }
    (e2 / rows as f64).sqrt() / scale
}

#[test]
fn poiseuille_start_up_and_steady_profiles_match_morris_1997() {
    let (l, nu, f) = (1e-3, 1e-6, 2e-4);
    let rows = 30;
    let dx = l / rows as f64;
    let scene = Channel::morris_poiseuille(rows)
        .build::<Newtonian>()
        .unwrap();
    let config = SolverConfig {
        artificial_viscosity: 0.0,
        ..SolverConfig::default()
    };
    let mut s = Solver::new(scene, WendlandC2::<2>::new(1.5 * dx).unwrap(), config).unwrap();
    let mut errors = Vec::new();
    for &(t, tol) in &[(0.0225, 0.05), (0.1125, 0.05), (1.0, 0.02)] {
        s.run_until(t, |_| {}).unwrap();
        let scale = analytic(0.5 * l, t, f, nu, l);
        let e = profile_error(&s, rows, dx, f, nu, l, scale);
        println!(
            "poiseuille: t = {t} s, L2 error {:.3} % of the centreline velocity ({} steps)",
            100.0 * e,
            s.steps()
        );
        errors.push((t, e, tol));
    }
    for (t, e, tol) in errors {
        assert!(e < tol, "t = {t}: L2 error {e} above {tol}");
    }
}

/// The implicit viscous step (backward Euler on the laminar term) at ten
/// times the explicit viscous limit, in both discrete forms of the viscous
/// term: the start-up profile within the same tolerance as the explicit
/// run (its first-order splitting error is small beside the
/// discretisation's), and the steady one within 2 %. The full-stress form
/// weighs each pair along its direction by `d + 2`; unweighted, its shear
/// viscosity on the channel's square lattice would be the nominal one
/// times the lattice's fourth kernel moment (0.886 at h = 1.5 Δx) and the
/// steady profile would miss by 9 % (measured before the direction
/// weights of `moment_correction.rs` were built). The weights make the
/// moment isotropic, so the profile is checked against the nominal
/// viscosity.
#[test]
fn implicit_viscous_step_at_ten_times_the_explicit_limit_matches_poiseuille() {
    use sph::core::{ViscousForm, ViscousStep};
    let (l, nu, f) = (1e-3, 1e-6, 2e-4);
    let rows = 30;
    let dx = l / rows as f64;
    let h = 1.5 * dx;
    let explicit_limit = 0.125 * h * h / nu;
    let mut errors = Vec::new();
    for form in [ViscousForm::Morris, ViscousForm::FullStress] {
        let scene = Channel::morris_poiseuille(rows)
            .build::<Newtonian>()
            .unwrap();
        let config = SolverConfig {
            artificial_viscosity: 0.0,
            viscous_step: ViscousStep::implicit(),
            viscous_form: form,
            fixed_dt: Some(10.0 * explicit_limit),
            ..SolverConfig::default()
        };
        let mut s = Solver::new(scene, WendlandC2::<2>::new(h).unwrap(), config).unwrap();
        for &(t, tol) in &[(0.0225, 0.05), (0.1125, 0.05), (1.0, 0.02)] {
            s.run_until(t, |_| {}).unwrap();
            let scale = analytic(0.5 * l, t, f, nu, l);
            let e = profile_error(&s, rows, dx, f, nu, l, scale);
            let st = s.implicit_viscosity_stats();
            println!(
                "poiseuille, implicit viscous step ({form:?}) at dt = {:.2e} s: t = {t} s, L2 error {:.3} % ({} steps, {:.1} CG iterations per step, at most {})",
                10.0 * explicit_limit,
                100.0 * e,
                s.steps(),
                st.mean_iterations(),
                st.max_iterations
            );
            errors.push((t, e, tol));
        }
    }
    for (t, e, tol) in errors {
        assert!(e < tol, "t = {t}: L2 error {e} above {tol}");
    }
}
