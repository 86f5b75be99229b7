//! A granular layer on an inclined plane (periodic in x): the infinite
//! slope of soil mechanics, the first check of a frictional yield stress.

use crate::core::{Material, Scene, SceneBuilder, Solver, SolverConfig, ViscousForm, ViscousStep};
use crate::eos::Tait;
use crate::kernels::{Kernel, WendlandC2};
use crate::rheology::{Rheology, RheologyState, Viscoplastic, YieldCriterion};

/// The solver [`InclinedLayer::run`] returns.
pub type LayerSolver = Solver<WendlandC2<2>, Tait, Viscoplastic, 2>;

/// A layer of depth `d` of a frictional material on a rough plane inclined
/// at θ, infinite along the slope (x periodic, the plane's normal along y,
/// gravity `g (sin θ, −cos θ)`), three wall layers under it, released from
/// the hydrostatic state `p = ρ g cos θ (d − y)`.
///
/// Infinite-slope analysis (Coulomb, `τ_y = c + p′ tan φ`, dry: `p′ = p`):
/// at depth `z` below the surface the shear stress on planes parallel to
/// the slope is `ρ g z sin θ` and the normal stress `ρ g z cos θ`, so the
/// layer yields where `ρ g z (sin θ − cos θ tan φ) > c`:
///
/// * without cohesion, everywhere when `θ > φ` and nowhere below;
/// * with cohesion, below the critical depth
///   `z_c = c / (ρ g (sin θ − cos θ tan φ))` ([`Self::critical_depth`]):
///   a layer thinner than `z_c` stays at rest;
/// * a yielded layer on a rough base accelerates along the slope at most
///   at `g (sin θ − cos θ tan φ) − c/(ρ d)` (its weight less the basal
///   friction and cohesion, [`Self::sliding_acceleration`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InclinedLayer {
    /// Layer depth d (m), normal to the plane.
    pub depth: f64,
    /// Particles across the depth.
    pub rows: usize,
    /// Length of the periodic strip in particle spacings.
    pub length_cells: usize,
    /// Slope θ (degrees).
    pub slope_deg: f64,
    /// Friction angle φ (degrees).
    pub friction_deg: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Bulk density ρ (kg/m³).
    pub density: f64,
    /// Consistency K (Pa·s, flow index 1).
    pub consistency: f64,
    /// Papanastasiou's exponent m (s).
    pub exponent: f64,
    /// Viscosity cap μ_max (Pa·s): the unyielded material creeps at most
    /// at `ρ g sin θ d²/(2 μ_max)` at its surface.
    pub viscosity_cap: f64,
    /// How the yield stress follows the pressure.
    pub criterion: YieldCriterion,
    /// Whether the viscous term is advanced implicitly
    /// ([`ViscousStep::Implicit`]); the presets are explicit.
    pub implicit: bool,
    /// The discrete form of the viscous term (the presets: Morris; the
    /// full-stress form needs [`implicit`](Self::implicit)).
    pub viscous_form: ViscousForm,
}

impl InclinedLayer {
    /// Gravity (m/s²).
    pub const G: f64 = 9.81;

    /// Dry sand (ρ = 2000 kg/m³, φ = 30°, no cohesion) 4 m deep on a slope
    /// θ, 10 particles deep; K = 1 Pa·s, m = 1000 s, μ_max = 4·10⁶ Pa·s
    /// (surface creep below yield at most `ρ g sin θ d²/(2 μ_max)`, 0.26 %
    /// of √(g d) at 25°).
    pub fn dry_sand(slope_deg: f64) -> Self {
        Self {
            depth: 4.0,
            rows: 10,
            length_cells: 8,
            slope_deg,
            friction_deg: 30.0,
            cohesion: 0.0,
            density: 2000.0,
            consistency: 1.0,
            exponent: 1000.0,
            viscosity_cap: 4e6,
            criterion: YieldCriterion::Coulomb,
            implicit: false,
            viscous_form: ViscousForm::Morris,
        }
    }

    /// A cohesive-frictional layer twice as deep as its critical depth
    /// `z_c` (m) on a slope θ steeper than φ (the cohesion is set from
    /// `z_c`), 20 particles deep, with K = 5000 Pa·s so that the yielded
    /// lower half reaches its steady profile within about
    /// `ρ (d − z_c)²/K` (0.4 s for z_c = 1 m) and carries the upper half
    /// as a rigid plug; μ_max = 10⁵ Pa·s.
    pub fn cohesive(slope_deg: f64, friction_deg: f64, critical_depth: f64) -> Self {
        let mut layer = Self {
            depth: 2.0 * critical_depth,
            rows: 20,
            consistency: 5000.0,
            viscosity_cap: 1e5,
            friction_deg,
            ..Self::dry_sand(slope_deg)
        };
        layer.cohesion = layer.density * Self::G * layer.excess() * critical_depth / layer.factor();
        layer
    }

    /// Steady speed (m/s) of the rigid plug above the critical depth of a
    /// yielded layer with flow index 1: `K du/dy = ρ g (sin θ − cos θ tan φ)
    /// (d − y) − c` below it gives `u_p = ρ g (sin θ − cos θ tan φ)
    /// (d − z_c)²/(2K)` (Papanastasiou's `τ_y e^(−m γ̇)` neglected).
    pub fn plug_speed(&self) -> f64 {
        let z = (self.depth - self.critical_depth()).max(0.0);
        self.density * Self::G * self.excess().max(0.0) * z * z / (2.0 * self.consistency)
    }

    /// Steady speed (m/s) of the plug's upper half (the particles above
    /// `d − z_c/2`, as [`Self::mean_velocity`] measures it) under the
    /// material's own law, Papanastasiou's regularisation and the
    /// viscosity cap included: the reference the discretisation is judged
    /// against, where [`plug_speed`](Self::plug_speed) is the ideal law's.
    ///
    /// At depth `z` the steady infinite slope carries the shear stress
    /// `τ = ρ g sin θ z` at the effective pressure `p′ = ρ g cos θ z`; the
    /// shear rate solves `μ(γ̇, p′) γ̇ = τ` (`μ γ̇` grows with `γ̇`, so by
    /// bisection), and `u(y) = ∫_0^y γ̇ dy′` from the no-slip base. Under
    /// the cap the "rigid" plug creeps at `γ̇ = τ/μ_max`: its speed then
    /// exceeds the rigid plug's by about
    /// `ρ g sin θ z_c² (1 − 1/12)/(2 μ_max)` (m/s).
    pub fn regularised_plug_speed(&self) -> Result<f64, Box<dyn std::error::Error>> {
        let law = self.rheology()?;
        let t = self.slope_deg.to_radians();
        let (rho_g, d) = (self.density * Self::G, self.depth);
        let shear_rate = |z: f64| {
            let (tau, p) = (rho_g * t.sin() * z, rho_g * t.cos() * z);
            let stress = |g: f64| {
                let state = RheologyState {
                    strain_rate: 0.5 * g,
                    pressure: p,
                    effective_pressure: p,
                    volume_fraction: 1.0,
                };
                law.viscosity_in(&state) * g
            };
            // μ ≥ min(K, μ_max): the root lies below τ over that.
            let floor = self
                .consistency
                .min(self.viscosity_cap)
                .max(f64::MIN_POSITIVE);
            let (mut lo, mut hi) = (0.0, tau / floor);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if stress(mid) < tau {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        // u(y) by the trapezoid rule on a fine grid, then its mean over
        // the plug's upper half.
        let n = 20_000;
        let dy = d / n as f64;
        let y0 = d - 0.5 * self.critical_depth().min(d);
        let (mut u, mut prev) = (0.0, shear_rate(d));
        let (mut sum, mut weight) = (0.0, 0.0);
        for k in 1..=n {
            let y = k as f64 * dy;
            let rate = shear_rate(d - y);
            let u_next = u + 0.5 * (prev + rate) * dy;
            if y > y0 {
                sum += 0.5 * (u + u_next) * dy;
                weight += dy;
            }
            (u, prev) = (u_next, rate);
        }
        Ok(if weight > 0.0 { sum / weight } else { u })
    }

    /// Particle spacing Δx = d/rows (m).
    pub fn dx(&self) -> f64 {
        self.depth / self.rows as f64
    }

    /// The criterion's factor on `c + p′ tan φ` ([`YieldCriterion::factor`]).
    fn factor(&self) -> f64 {
        self.criterion.factor(self.friction_deg.to_radians().tan())
    }

    /// `sin θ − f cos θ tan φ` (the driving share of g on a yielded layer;
    /// `f` the criterion's factor).
    fn excess(&self) -> f64 {
        let t = self.slope_deg.to_radians();
        t.sin() - t.cos() * self.friction_deg.to_radians().tan() * self.factor()
    }

    /// Critical depth z_c (m) below which the layer yields,
    /// `f c/(ρ g (sin θ − f cos θ tan φ))`; infinite when the slope is not
    /// steeper than the (effective) friction angle.
    pub fn critical_depth(&self) -> f64 {
        let e = self.excess();
        if e <= 0.0 {
            f64::INFINITY
        } else {
            self.factor() * self.cohesion / (self.density * Self::G * e)
        }
    }

    /// Whether the analysis says the layer yields (at its base).
    pub fn yields(&self) -> bool {
        self.depth > self.critical_depth()
    }

    /// Upper bound of the depth-averaged acceleration along the slope of a
    /// yielded layer, `g (sin θ − cos θ tan φ) − c/(ρ d)` (m/s²; ≤ 0: at rest).
    pub fn sliding_acceleration(&self) -> f64 {
        let e = self.excess();
        if e <= 0.0 {
            Self::G * e
        } else {
            Self::G * e * (1.0 - self.critical_depth() / self.depth)
        }
    }

    /// Depth (m) below the surface of the base of the rigid plug, from the
    /// steady velocity profile: below the plug `K du/dy = ρ g e (y_p − y)`
    /// (`e = sin θ − cos θ tan φ`), a parabola whose vertex is the plug's
    /// base `y_p = d − z_c`. The row-averaged velocity of the rows below
    /// `0.4 d` is fitted with a parabola by least squares and `d − y_p`
    /// returned. The vertex does not depend on where the walls' no-slip
    /// condition effectively acts (which shifts the parabola, not its
    /// vertex). Meaningful for a layer deeper than `z_c/0.6` once steady.
    pub fn yield_surface_depth<K: Kernel<2>>(&self, s: &Solver<K, Tait, Viscoplastic, 2>) -> f64 {
        let dx = self.dx();
        let p = s.particles();
        let mut rows = vec![(0.0, 0.0, 0usize); self.rows];
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                let r = ((p.position[i][1] / dx).floor().max(0.0) as usize).min(self.rows - 1);
                rows[r].0 += p.position[i][1];
                rows[r].1 += p.velocity[i][0];
                rows[r].2 += 1;
            }
        }
        // Normal equations of u = c0 + c1 y + c2 y².
        let (mut m, mut v) = (
            nalgebra::Matrix3::<f64>::zeros(),
            nalgebra::Vector3::<f64>::zeros(),
        );
        for &(ys, us, n) in rows.iter().filter(|r| r.2 > 0) {
            let (y, u) = (ys / n as f64, us / n as f64);
            if y < 0.4 * self.depth {
                let phi = nalgebra::Vector3::new(1.0, y, y * y);
                m += phi * phi.transpose();
                v += phi * u;
            }
        }
        match m.lu().solve(&v) {
            Some(c) if c[2] < 0.0 => self.depth + c[1] / (2.0 * c[2]),
            _ => f64::NAN,
        }
    }

    /// The material's law.
    pub fn rheology(&self) -> Result<Viscoplastic, Box<dyn std::error::Error>> {
        Ok(Viscoplastic::herschel_bulkley(
            self.cohesion,
            self.consistency,
            1.0,
            self.exponent,
            self.viscosity_cap,
        )?
        .with_friction(self.friction_deg.to_radians(), self.criterion)?)
    }

    /// Runs the layer from rest to `t_end` (s) on `threads` threads
    /// (Wendland C2 with h = 1.3 Δx, the default solver configuration);
    /// returns the solver and the largest fluid speed over the run (m/s).
    pub fn run(
        &self,
        t_end: f64,
        threads: usize,
    ) -> Result<(LayerSolver, f64), Box<dyn std::error::Error>> {
        let config = SolverConfig {
            threads: Some(threads),
            viscous_step: if self.implicit {
                ViscousStep::implicit()
            } else {
                ViscousStep::Explicit
            },
            viscous_form: self.viscous_form,
            ..SolverConfig::default()
        };
        let kernel = WendlandC2::<2>::new(1.3 * self.dx())?;
        let mut s = Solver::new(self.build()?, kernel, config)?;
        let mut max_speed = 0.0f64;
        s.run_until(t_end, |s| {
            let p = s.particles();
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    max_speed = max_speed.max(p.velocity[i].norm());
                }
            }
        })?;
        Ok((s, max_speed))
    }

    /// Mean velocity along the slope (m/s) of the layer's particles above
    /// height `y0` over the plane (m): 0 for all of them.
    pub fn mean_velocity<K: Kernel<2>>(s: &Solver<K, Tait, Viscoplastic, 2>, y0: f64) -> f64 {
        let p = s.particles();
        let (sum, n) = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && p.position[i][1] > y0)
            .fold((0.0, 0usize), |(s, n), i| (s + p.velocity[i][0], n + 1));
        sum / n as f64
    }

    /// Builds the scene (phase 0 the layer; c0 = 10 √(g d)).
    pub fn build(&self) -> Result<Scene<2, Tait, Viscoplastic>, Box<dyn std::error::Error>> {
        let dx = self.dx();
        let (d, length) = (self.depth, self.length_cells as f64 * dx);
        let layers = 3.0 * dx;
        let mut b = SceneBuilder::<2, Tait, Viscoplastic>::new(
            dx,
            [0.0, -layers - dx],
            [length, 2.0 * d + dx],
        )?;
        b.periodic_x(true);
        let t = self.slope_deg.to_radians();
        b.gravity([Self::G * t.sin(), -Self::G * t.cos()])?;
        let sand = b.add_material(Material::new(
            "sand",
            Tait::new(self.density, 10.0 * (Self::G * d).sqrt())?,
            self.rheology()?,
        ))?;
        b.fill_box("layer", sand, [0.0, 0.0], [length, d])?;
        b.add_wall_box("plane", sand, [0.0, -layers], [length, 0.0])?;
        Ok(b.build()?)
    }
}
