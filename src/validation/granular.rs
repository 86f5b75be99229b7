//! A frictional granular layer on an inclined plane against the
//! infinite-slope analysis ([`InclinedLayer`]).

use super::{row, BoxErr, Case};
use crate::scenes::InclinedLayer;

pub(super) fn granular_slope(quick: bool) -> Result<Case, BoxErr> {
    let mut rows = Vec::new();
    let g = InclinedLayer::G;
    for n in if quick { vec![10] } else { vec![10, 20] } {
        let rest = InclinedLayer {
            rows: n,
            ..InclinedLayer::dry_sand(25.0)
        };
        let (s, vmax) = rest.run(1.0, 1)?;
        let variant = "dry, φ 30°, θ 25°: at rest (max speed / √(g d))";
        rows.push(row(
            "granular_slope",
            variant,
            format!("d/{n}"),
            &s,
            vmax / (g * rest.depth).sqrt(),
        ));
        let flow = InclinedLayer {
            rows: n,
            ..InclinedLayer::dry_sand(35.0)
        };
        let (s, _) = flow.run(1.0, 1)?;
        let bound = flow.sliding_acceleration();
        let variant = "dry, φ 30°, θ 35°: flows (1 − ū/(a t))";
        rows.push(row(
            "granular_slope",
            variant,
            format!("d/{n}"),
            &s,
            1.0 - InclinedLayer::mean_velocity(&s, 0.0) / bound,
        ));
    }
    for n in if quick { vec![20] } else { vec![10, 20, 40] } {
        let layer = InclinedLayer {
            rows: n,
            ..InclinedLayer::cohesive(45.0, 30.0, 1.0)
        };
        let (s, _) = layer.run(2.0, 1)?;
        let z = layer.yield_surface_depth(&s);
        let zc = layer.critical_depth();
        let res = format!("d/{n}");
        let variant = "c–φ, z_c = 1 m, θ 45°: yield surface |z − z_c|/z_c";
        rows.push(row(
            "granular_slope",
            variant,
            res.clone(),
            &s,
            (z - zc).abs() / zc,
        ));
        let plug = InclinedLayer::mean_velocity(&s, layer.depth - 0.5 * zc);
        let variant = "c–φ, z_c = 1 m, θ 45°: plug speed |u − u_s|/u_s";
        rows.push(row(
            "granular_slope",
            variant,
            res,
            &s,
            (plug / layer.regularised_plug_speed()? - 1.0).abs(),
        ));
        // The same layer with the cap ten times higher (its creep ten times
        // lower), advanced implicitly (the explicit viscous step would be
        // ten times shorter): against the rigid plug of the ideal law.
        let stiff = InclinedLayer {
            viscosity_cap: 1e6,
            implicit: true,
            ..layer
        };
        let (s, _) = stiff.run(2.0, 1)?;
        let plug = InclinedLayer::mean_velocity(&s, stiff.depth - 0.5 * zc);
        rows.push(row(
            "granular_slope",
            "c–φ, z_c = 1 m, θ 45°, μ_max = 10⁶ Pa·s, implicit: plug speed |u − u_p|/u_p (rigid plug)",
            format!("d/{n}"),
            &s,
            (plug / stiff.plug_speed() - 1.0).abs(),
        ));
    }
    Ok(Case {
        name: "granular_slope",
        definition: "a layer on a rough plane inclined at θ, periodic along the slope (`InclinedLayer`, Coulomb yield τ_y = c + p′ tan φ on a Herschel–Bulkley–Papanastasiou law, dry: p′ = p). Dry sand 4 m deep, 1 s: below φ the largest speed over the run / √(g d) (at rest: < 0.01; the viscosity cap sets the creep), above φ the share of the sliding bound a t = g (sin θ − cos θ tan φ) t that the mean velocity does not reach (basal shear). Cohesive layer (c for z_c = 1 m) 2 m deep, 2 s, K = 5000 Pa·s: the plug's base from the vertex of the parabola fitted to the sheared rows, and the plug's speed u (mean of its upper half) against u_s, the steady profile of the same law (Papanastasiou m = 1000 s, cap μ_max = 10⁵ Pa·s: under the cap the plug creeps, and u_s is 12.4 % above the rigid-plug u_p = ρ g (sin θ − cos θ tan φ)(d − z_c)²/(2K)); with μ_max = 10⁶ Pa·s (implicit viscous step) u_s is 1.1 % above u_p, and the plug is compared with u_p",
        rows,
    })
}

/// Dry sand columns of aspect ratio 0.5–4 collapsing onto a rough floor
/// ([`GranularColumn`]) against the runout law of the channel experiments
/// of Lajeunesse et al. (2005); the aluminium bars of Bui et al. (2008) at
/// a = 0.5 beside them. Heights, slopes and the fitted exponent go to the
/// notes.
pub(super) fn granular_collapse(quick: bool, notes: &mut String) -> Result<Case, BoxErr> {
    use crate::core::ViscousForm;
    use crate::scenes::GranularColumn;
    use std::fmt::Write as _;
    let mut rows = Vec::new();
    let ratios: &[f64] = if quick { &[0.5] } else { &[0.5, 1.0, 2.0, 4.0] };
    let resolution = if quick { 10 } else { 20 };
    // Both discrete forms of the viscous term: the Morris form (the
    // preset) and the full stress, each over the aspect ratios and the
    // aluminium bars; the full stress also over a resolution series of the
    // low column.
    let mut runs: Vec<(String, GranularColumn)> = Vec::new();
    for (form, label) in [
        (ViscousForm::Morris, ""),
        (ViscousForm::FullStress, ", full stress"),
    ] {
        if quick && form == ViscousForm::FullStress {
            continue;
        }
        let with = |c: GranularColumn| GranularColumn {
            resolution,
            viscous_form: form,
            ..c
        };
        for &a in ratios {
            runs.push((format!("sand, φ 30°{label}"), with(GranularColumn::sand(a))));
        }
        runs.push((
            format!("aluminium bars, φ 19.8°{label}"),
            with(GranularColumn::aluminium_bars(0.5)),
        ));
        if form == ViscousForm::FullStress {
            for r in [10, 40] {
                runs.push((
                    format!("sand, φ 30°{label}"),
                    GranularColumn {
                        resolution: r,
                        ..with(GranularColumn::sand(0.5))
                    },
                ));
            }
        }
    }
    let mut fits: Vec<(ViscousForm, Vec<(f64, f64)>)> = Vec::new();
    for (name, column) in runs {
        let (s, d) = column.run(12.0, 2, |_| {})?;
        let (a, l) = (column.aspect_ratio, column.width);
        let runout = (d.runout - l) / l;
        let law = GranularColumn::lajeunesse_runout(a);
        if name.starts_with("sand") && column.resolution == resolution {
            match fits.iter_mut().find(|f| f.0 == column.viscous_form) {
                Some(f) => f.1.push((a.ln(), runout.ln())),
                None => fits.push((column.viscous_form, vec![(a.ln(), runout.ln())])),
            }
        }
        let variant = format!("{name}, a = {a}: runout |ΔL/L − law|/law");
        rows.push(row(
            "granular_collapse",
            &variant,
            format!("{} across", column.resolution),
            &s,
            (runout / law - 1.0).abs(),
        ));
        let st = s.implicit_viscosity_stats();
        let _ = writeln!(
            notes,
            "- Granular collapse, {name}, a = {a}, {} across: {} (largest speed {:.1e} m/s) at {:.2} s = {:.1} √(H/g); ΔL/L = {runout:.3} (law {law:.3}); H∞/L = {:.3} (H∞/H = {:.3}); surface slope {:.1}° (φ {}°); {:.0} CG iterations per step (at most {}).",
            column.resolution,
            if d.at_rest { "at rest" } else { "**still moving**" },
            d.max_speed,
            d.time,
            d.time / column.time_scale(),
            d.height / l,
            d.height / column.height(),
            d.slope_deg,
            column.friction_deg,
            st.mean_iterations(),
            st.max_iterations,
        );
    }
    for (form, fit) in fits.iter().filter(|f| f.1.len() > 1) {
        let n = fit.len() as f64;
        let (mx, my) = (
            fit.iter().map(|p| p.0).sum::<f64>() / n,
            fit.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = fit.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = fit.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let _ = writeln!(
            notes,
            "- Granular collapse, sand{}: fitted ΔL/L ∝ a^{:.2} over a = {:?} (Lajeunesse et al. 2005: exponent 1 below a = 3, 2/3 above; Balmforth & Kerswell 2005: 0.9 ± 0.1 wide channel, 0.65 ± 0.05 narrow).",
            if *form == ViscousForm::FullStress { ", full stress" } else { "" },
            sxy / sxx,
            ratios
        );
    }
    Ok(Case {
        name: "granular_collapse",
        definition: "a dry granular column L = 0.2 m wide and aL high against the back wall, released onto a rough floor (`GranularColumn`: cohesionless Coulomb yield on a Herschel–Bulkley–Papanastasiou law, K = 1 Pa·s, m = 1000 s, μ_max = 10⁵ Pa·s, implicit viscous step, mDBC; the Morris form of the viscous term unless the variant says full stress), run until its largest speed is below 1 % of √(gH): the relative error of the normalised runout (L∞ − L)/L against the 2-D channel law of Lajeunesse et al. (2005), 1.2 a for a < 3 and 1.9 a^(2/3) above (a law for glass beads, quoted from the literature, not re-derived here)",
        rows,
    })
}
