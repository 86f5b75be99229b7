//! The collapse of a dry granular column onto a rough horizontal plane
//! (2-D, the column against the back wall as in the channel experiments of
//! Lube et al. 2005 and Lajeunesse et al. 2005).

use crate::core::{
    BoundaryModel, Material, Scene, SceneBuilder, Slip, Solver, SolverConfig, ViscousForm,
    ViscousStep,
};
use crate::eos::Tait;
use crate::io::image::{line_plot, PlotOptions, Series};
use crate::kernels::WendlandC2;
use crate::rheology::{Viscoplastic, YieldCriterion};
use std::fmt::Write as _;
use std::path::Path;

/// The solver [`GranularColumn::run`] returns.
pub type ColumnSolver = Solver<WendlandC2<2>, Tait, Viscoplastic, 2>;

/// A column of a dry frictional material, `width` L wide and `a L` high
/// (`a` the aspect ratio), against a wall at x = 0 on a rough floor, let go
/// from the hydrostatic state at t = 0. The material is cohesionless
/// Coulomb (`τ_y = p tan φ`, dry: `p′ = p`) with a small consistency K and
/// the viscosity cap μ_max, so that the deposit creeps at most at
/// `ρ g h² sin β/(2 μ_max)` (`h` its height, `β` its slope).
///
/// The viscous term is advanced implicitly ([`ViscousStep::Implicit`]): an
/// explicit step would be limited to `0.125 h² ρ/μ_max`, about 10⁻⁷ s here.
/// Walls are modified dynamic boundaries with no slip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GranularColumn {
    /// Initial width L (m).
    pub width: f64,
    /// Aspect ratio a = H/L.
    pub aspect_ratio: f64,
    /// Particles across the smaller of L and H.
    pub resolution: usize,
    /// Friction angle φ (degrees).
    pub friction_deg: f64,
    /// Bulk density (kg/m³).
    pub density: f64,
    /// Consistency K (Pa·s, flow index 1).
    pub consistency: f64,
    /// Papanastasiou's exponent m (s).
    pub exponent: f64,
    /// Viscosity cap μ_max (Pa·s).
    pub viscosity_cap: f64,
    /// Whether the viscous term is advanced implicitly (else explicitly,
    /// under its time-step limit and in the Morris form, the explicit
    /// step's only one: for checks of the implicit step).
    pub implicit: bool,
    /// The discrete form of the viscous term (the full-stress form, the
    /// preset's, needs the implicit step; the Morris form drops
    /// `∇·(μ∇vᵀ)` and runs out a third short).
    pub viscous_form: ViscousForm,
}

/// What a collapse ends as.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deposit {
    /// Final runout L∞ (m): the front's position (the edge of the last
    /// particle with enough neighbours).
    pub runout: f64,
    /// Final height H∞ (m): the deposit's highest point.
    pub height: f64,
    /// Slope of the deposit's free surface (degrees), fitted between 20 %
    /// and 80 % of its height.
    pub slope_deg: f64,
    /// Largest particle speed at the end (m/s).
    pub max_speed: f64,
    /// Whether the largest speed fell below 1 % of √(g H) (else the run
    /// reached its time limit).
    pub at_rest: bool,
    /// Simulated time (s).
    pub time: f64,
}

impl GranularColumn {
    /// Gravity (m/s²).
    pub const G: f64 = 9.81;

    /// Sand (φ = 30°, ρ = 1600 kg/m³) in a column 0.2 m wide of aspect
    /// ratio `a`, 20 particles across its smaller side; K = 1 Pa·s,
    /// m = 1000 s, μ_max = 10⁵ Pa·s; the full-stress form of the viscous
    /// term.
    pub fn sand(aspect_ratio: f64) -> Self {
        Self {
            width: 0.2,
            aspect_ratio,
            resolution: 20,
            friction_deg: 30.0,
            density: 1600.0,
            consistency: 1.0,
            exponent: 1000.0,
            viscosity_cap: 1e5,
            implicit: true,
            viscous_form: ViscousForm::FullStress,
        }
    }

    /// The aluminium-bar material of Bui et al. (2008): φ = 19.8°, bulk
    /// density 2650 kg/m³, otherwise as [`sand`](Self::sand).
    pub fn aluminium_bars(aspect_ratio: f64) -> Self {
        Self {
            friction_deg: 19.8,
            density: 2650.0,
            ..Self::sand(aspect_ratio)
        }
    }

    /// Initial height H = a L (m).
    pub fn height(&self) -> f64 {
        self.aspect_ratio * self.width
    }

    /// Particle spacing (m).
    pub fn dx(&self) -> f64 {
        self.width.min(self.height()) / self.resolution as f64
    }

    /// The time scale √(H/g) (s).
    pub fn time_scale(&self) -> f64 {
        (self.height() / Self::G).sqrt()
    }

    /// The material's law.
    pub fn rheology(&self) -> Result<Viscoplastic, Box<dyn std::error::Error>> {
        Ok(Viscoplastic::herschel_bulkley(
            0.0,
            self.consistency,
            1.0,
            self.exponent,
            self.viscosity_cap,
        )?
        .with_friction(self.friction_deg.to_radians(), YieldCriterion::Coulomb)?)
    }

    /// The normalised runout `(L∞ − L)/L` of the 2-D channel experiments
    /// of Lajeunesse et al. (2005): `1.2 a` for `a < 3`, `1.9 a^(2/3)`
    /// beyond.
    pub fn lajeunesse_runout(a: f64) -> f64 {
        if a < 3.0 {
            1.2 * a
        } else {
            1.9 * a.powf(2.0 / 3.0)
        }
    }

    /// Runout the tank leaves room for: the law doubled, plus the column.
    fn tank_length(&self) -> f64 {
        let law = Self::lajeunesse_runout(self.aspect_ratio);
        self.width * (1.0 + 2.0 * law) + 0.1 * self.width
    }

    /// Builds the scene (phase 0 the column; c0 = 10 √(g H)).
    pub fn build(&self) -> Result<Scene<2, Tait, Viscoplastic>, Box<dyn std::error::Error>> {
        let dx = self.dx();
        let (l, h, len) = (self.width, self.height(), self.tank_length());
        let layers = 3.0 * dx;
        let mut b = SceneBuilder::<2, Tait, Viscoplastic>::new(
            dx,
            [-layers - dx, -layers - dx],
            [len + layers + dx, 1.2 * h + dx],
        )?;
        let sand = b.add_material(Material::new(
            "sand",
            Tait::new(self.density, 10.0 * (Self::G * h).sqrt())?,
            self.rheology()?,
        ))?;
        b.fill_box("column", sand, [0.0, 0.0], [l, h])?;
        b.add_wall_box("floor", sand, [-layers, -layers], [len + layers, 0.0])?;
        b.add_wall_box("back wall", sand, [-layers, 0.0], [0.0, 1.1 * h])?;
        b.add_wall_box("end wall", sand, [len, 0.0], [len + layers, 1.1 * h])?;
        Ok(b.build()?)
    }

    /// The solver configuration: implicit viscous step (unless
    /// [`implicit`](Self::implicit) is off), mDBC with no slip, δ-SPH 0.1,
    /// on `threads` threads.
    pub fn config(&self, threads: usize) -> SolverConfig {
        SolverConfig {
            threads: Some(threads),
            density_diffusion: Some(0.1),
            boundary: BoundaryModel::Mdbc { slip: Slip::NoSlip },
            viscous_step: if self.implicit {
                ViscousStep::implicit()
            } else {
                ViscousStep::Explicit
            },
            // The explicit step has the Morris form only.
            viscous_form: if self.implicit {
                self.viscous_form
            } else {
                ViscousForm::Morris
            },
            ..SolverConfig::default()
        }
    }

    /// A solver at rest in the initial state (Wendland C2, h = 1.3 Δx).
    pub fn solver(&self, threads: usize) -> Result<ColumnSolver, Box<dyn std::error::Error>> {
        let kernel = WendlandC2::<2>::new(1.3 * self.dx())?;
        Ok(Solver::new(self.build()?, kernel, self.config(threads))?)
    }

    /// Runs the collapse until the material has come to rest (largest
    /// speed below 1 % of √(g H), checked every 0.1 √(H/g) after
    /// 2 √(H/g)) or `t_max` √(H/g) have passed, calling `observe` every
    /// step; returns the solver and its deposit.
    pub fn run<F: FnMut(&ColumnSolver)>(
        &self,
        t_max: f64,
        threads: usize,
        mut observe: F,
    ) -> Result<(ColumnSolver, Deposit), Box<dyn std::error::Error>> {
        let mut s = self.solver(threads)?;
        let ts = self.time_scale();
        let mut t = 2.0 * ts;
        loop {
            s.run_until(t.min(t_max * ts), &mut observe)?;
            let d = self.deposit(&s);
            if d.at_rest || s.time() >= t_max * ts * (1.0 - 1e-12) {
                return Ok((s, d));
            }
            t += 0.1 * ts;
        }
    }

    /// The free surface of the current state: for each column of width Δx
    /// from the back wall that holds material, its centre x and the top of
    /// its highest particle (m), in order of x.
    pub fn surface_profile(&self, s: &ColumnSolver) -> Vec<[f64; 2]> {
        let dx = self.dx();
        let p = s.particles();
        let bins = (self.tank_length() / dx).ceil() as usize + 1;
        let mut top = vec![f64::NEG_INFINITY; bins];
        for i in 0..p.len() {
            let x = p.position[i][0];
            if p.kind[i].is_fluid() && x >= 0.0 {
                let b = ((x / dx) as usize).min(bins - 1);
                top[b] = top[b].max(p.position[i][1] + 0.5 * dx);
            }
        }
        top.iter()
            .enumerate()
            .filter(|(_, y)| y.is_finite())
            .map(|(b, &y)| [(b as f64 + 0.5) * dx, y])
            .collect()
    }

    /// The deposit of the current state.
    pub fn deposit(&self, s: &ColumnSolver) -> Deposit {
        let g = &s.phase_gauges()[0];
        let p = s.particles();
        let max_speed = (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.velocity[i].norm())
            .fold(0.0f64, f64::max);
        let h_top = g.max_height;
        let (mut sx, mut sy, mut sxx, mut sxy, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for [x, y] in self.surface_profile(s) {
            if y > 0.2 * h_top && y < 0.8 * h_top {
                sx += x;
                sy += y;
                sxx += x * x;
                sxy += x * y;
                n += 1.0;
            }
        }
        let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        Deposit {
            runout: g.front_x,
            height: h_top,
            slope_deg: (-slope).atan().to_degrees(),
            max_speed,
            at_rest: max_speed < 0.01 * (Self::G * self.height()).sqrt(),
            time: s.time(),
        }
    }

    /// A progress line of the collapse in `s`: time (also in units of
    /// √(H/g)), front, height and kinetic energy of the grains.
    pub fn progress_line(&self, s: &ColumnSolver) -> String {
        let g = &s.phase_gauges()[0];
        format!(
            "t = {:.3} s ({:.1} sqrt(H/g)): front {:.4} m, height {:.4} m, KE {:.3e} J/m",
            s.time(),
            s.time() / self.time_scale(),
            g.front_x,
            g.max_height,
            g.kinetic_energy
        )
    }

    /// The deposit `d` against the channel experiments' law and the
    /// friction angle, as a line.
    pub fn deposit_line(&self, d: &Deposit) -> String {
        let (l, ts) = (self.width, self.time_scale());
        format!(
            "deposit at t = {:.3} s ({:.1} sqrt(H/g)), max speed {:.2e} m/s: (L_inf - L)/L = {:.3} \
             (Lajeunesse et al. 2005: {:.3}), H_inf/L = {:.3}, surface slope {:.1} deg (phi {} deg)",
            d.time,
            d.time / ts,
            d.max_speed,
            (d.runout - l) / l,
            Self::lajeunesse_runout(self.aspect_ratio),
            d.height / l,
            d.slope_deg,
            self.friction_deg
        )
    }

    /// Writes the deposit's free surface into `out`: `deposit.csv`
    /// (x, y in m) and `deposit.png`, drawn with the initial column and a
    /// line at the friction angle φ through the deposit's mid-height.
    pub fn write_deposit(
        &self,
        s: &ColumnSolver,
        out: &Path,
    ) -> Result<(), Box<dyn std::error::Error>> {
        std::fs::create_dir_all(out)?;
        let profile = self.surface_profile(s);
        let mut csv = String::from("x_m,surface_m\n");
        for [x, y] in &profile {
            let _ = writeln!(csv, "{x:.5},{y:.5}");
        }
        std::fs::write(out.join("deposit.csv"), csv)?;
        let surface: Vec<(f64, f64)> = profile.iter().map(|&[x, y]| (x, y)).collect();
        let (l, h) = (self.width, self.height());
        let column = [(0.0, h), (l, h), (l, 0.0)];
        // The φ line through the flank's point at half the deposit's height.
        let top = profile.iter().map(|p| p[1]).fold(0.0, f64::max);
        let mid = profile
            .iter()
            .rev()
            .find(|p| p[1] >= 0.5 * top)
            .map_or(l, |p| p[0]);
        let t = self.friction_deg.to_radians().tan();
        let phi = [(mid - 0.5 * top / t, top), (mid + 0.5 * top / t, 0.0)];
        line_plot(
            &out.join("deposit.png"),
            &PlotOptions {
                title: format!("deposit, a = {}", self.aspect_ratio),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                ..PlotOptions::default()
            },
            &[
                Series::line("deposit", &surface),
                Series::line("initial column", &column).with_colour([150, 150, 150]),
                Series::line(&format!("{} deg", self.friction_deg), &phi)
                    .with_colour([200, 60, 40]),
            ],
        )?;
        Ok(())
    }
}
