//! From a parsed scene file to a scene, a solver and a run: the same calls
//! the Rust API makes, in the file's order, so a file and the program it
//! describes give the same bits.

use super::{GeometrySpec, Num, Params, SceneFile, SceneFileError};
use crate::core::{
    BoundaryModel, Integrator, LinearMotion, Material, MemoryLimit, Mls, Precision, SceneBuilder,
    Shepard, Solver, SolverConfig, ViscousForm, ViscousStep,
};
use crate::eos::Tait;
use crate::kernels::{CubicSpline, Kernel, KernelError, WendlandC2};
use crate::output::ColourBy;
use crate::rheology::{Bingham, Newtonian, Viscoplastic, YieldCriterion};
use crate::runner::{History, Runner};
use crate::scenes::SceneRheology;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How `sph run` (or `resume`) runs a file.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Output folder (overrides the file's `output.folder`).
    pub out: Option<PathBuf>,
    /// Progress on stderr.
    pub progress: bool,
    /// A progress bar instead of progress lines.
    pub progress_bar: bool,
    /// Raised to stop after the current step (Ctrl-C).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Continue from this checkpoint instead of the initial state.
    pub resume_from: Option<PathBuf>,
    /// Stop (as Ctrl-C does, writing a checkpoint) after the first step
    /// that reaches this time (s).
    pub stop_at: Option<f64>,
}

/// A file with its parameters evaluated.
pub struct Case<'a> {
    file: &'a SceneFile,
    path: &'a Path,
    params: Params,
}

/// What `sph check` reports.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Particles per material (name, fluid, wall).
    pub particles: Vec<(String, usize, usize)>,
    /// The first time step (s) and its limiting criterion.
    pub first_dt: (f64, &'static str),
    /// Measured wall seconds per step over a few steps.
    pub seconds_per_step: f64,
    /// The run's estimated steps and wall time (s).
    pub estimate: (f64, f64),
    /// The memory estimate of the scene.
    pub memory: String,
}

impl<'a> Case<'a> {
    /// Evaluates the parameters of `file`.
    pub fn new(file: &'a SceneFile, path: &'a Path) -> Result<Self, SceneFileError> {
        let err = |message| SceneFileError {
            file: path.to_path_buf(),
            message,
        };
        let mut params = Params::evaluate(&file.parameters).map_err(err)?;
        // `t_end` may be used by the other values (snapshot instants).
        let t_end = params
            .eval(&file.run.t_end)
            .map_err(|e| err(format!("run.t_end: {e}")))?;
        params.define("t_end", t_end);
        Ok(Self { file, path, params })
    }

    fn err(&self, message: impl Into<String>) -> SceneFileError {
        SceneFileError {
            file: self.path.to_path_buf(),
            message: message.into(),
        }
    }

    fn num(&self, key: &str, n: &Num) -> Result<f64, SceneFileError> {
        self.params
            .eval(n)
            .map_err(|e| self.err(format!("{key}: {e}")))
    }

    /// A `model = "viscoplastic"` rheology (`mu` its consistency K).
    fn viscoplastic(
        &self,
        key: &str,
        r: &super::RheologySpec,
        mu: f64,
    ) -> Result<Viscoplastic, SceneFileError> {
        let k = |name: &str| format!("{key}.rheology.{name}");
        let cohesion = self.opt(&k("yield_stress"), &r.yield_stress, 0.0)?;
        let n = self.opt(&k("flow_index"), &r.flow_index, 1.0)?;
        let m = self.opt(&k("exponent"), &r.exponent, 0.0)?;
        let cap = match &r.viscosity_cap {
            Some(c) => self.num(&k("viscosity_cap"), c)?,
            None => return Err(self.err(format!("{}: missing (Pa s)", k("viscosity_cap")))),
        };
        let phi = self.opt(&k("friction_angle"), &r.friction_angle, 0.0)?;
        let criterion = match r.criterion.as_deref().unwrap_or("coulomb") {
            "coulomb" => YieldCriterion::Coulomb,
            "drucker-prager-plane-strain" => YieldCriterion::DruckerPragerPlaneStrain,
            o => {
                return Err(self.err(format!(
                    "{} must be \"coulomb\" or \"drucker-prager-plane-strain\", got {o:?}",
                    k("criterion")
                )))
            }
        };
        let law = Viscoplastic::herschel_bulkley(cohesion, mu, n, m, cap)
            .and_then(|law| law.with_friction(phi.to_radians(), criterion))
            .map_err(|e| self.err(format!("{key}.rheology: {e}")))?;
        match (&r.suspension_viscosity, &r.solid_fraction) {
            (None, None) if r.max_concentration.is_none() => Ok(law),
            (Some(mu_f), Some(solid)) => {
                let mu_f = self.num(&k("suspension_viscosity"), mu_f)?;
                let solid = self.num(&k("solid_fraction"), solid)?;
                let c = self.opt(&k("max_concentration"), &r.max_concentration, 0.3)?;
                law.with_suspension(mu_f, solid, c)
                    .map_err(|e| self.err(format!("{key}.rheology: {e}")))
            }
            _ => Err(self.err(format!(
                "{}: a suspension needs both suspension_viscosity (Pa s) and solid_fraction (1 - porosity)",
                k("suspension_viscosity")
            ))),
        }
    }

    fn opt(&self, key: &str, n: &Option<Num>, default: f64) -> Result<f64, SceneFileError> {
        n.as_ref().map_or(Ok(default), |n| self.num(key, n))
    }

    fn vector<const D: usize>(&self, key: &str, v: &[Num]) -> Result<[f64; D], SceneFileError> {
        if v.len() != D {
            return Err(self.err(format!(
                "{key}: {} values for a {D}-D scene, expected {D}",
                v.len()
            )));
        }
        let mut out = [0.0; D];
        for (d, n) in v.iter().enumerate() {
            out[d] = self.num(&format!("{key}[{d}]"), n)?;
        }
        Ok(out)
    }

    fn required(&self, key: &str, n: &Option<Num>) -> Result<f64, SceneFileError> {
        let n = n
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}: missing")))?;
        self.num(key, n)
    }

    /// Refuses an unknown `reference.kind` before the run, not after it.
    fn check_reference_kind(&self) -> Result<(), SceneFileError> {
        match self.file.reference.as_ref().map(|r| r.kind.as_str()) {
            None
            | Some("martin-moyce" | "stoker-bore" | "spheric-test2" | "phase-isolation") => Ok(()),
            Some(o) => Err(self.err(format!(
                "reference.kind must be \"martin-moyce\", \"stoker-bore\", \"spheric-test2\" or \"phase-isolation\", got {o:?}"
            ))),
        }
    }

    /// The Stoker bore tracker of a `stoker-bore` reference.
    fn bore_tracker(
        &self,
        dx: f64,
    ) -> Result<Option<crate::reference::BoreTracker>, SceneFileError> {
        let Some(r) = self
            .file
            .reference
            .as_ref()
            .filter(|r| r.kind == "stoker-bore")
        else {
            return Ok(None);
        };
        let mut instants = Vec::new();
        for (k, t) in r.instants.iter().flatten().enumerate() {
            instants.push(self.num(&format!("reference.instants[{k}]"), t)?);
        }
        crate::reference::BoreTracker::new(
            self.required("reference.upstream_depth", &r.upstream_depth)?,
            self.required("reference.downstream_depth", &r.downstream_depth)?,
            self.required("reference.gate", &r.gate)?,
            self.required("reference.end", &r.end)?,
            dx,
            &instants,
        )
        .map(Some)
        .map_err(|e| self.err(format!("[reference]: {e}")))
    }

    /// The end time (s).
    pub fn t_end(&self) -> Result<f64, SceneFileError> {
        let t = self.num("run.t_end", &self.file.run.t_end)?;
        if t > 0.0 {
            Ok(t)
        } else {
            Err(self.err(format!("run.t_end must be > 0 s, got {t}")))
        }
    }

    /// The memory limit of `solver.memory_limit`.
    fn memory_limit(&self) -> Result<MemoryLimit, SceneFileError> {
        match &self.file.solver.memory_limit {
            None => Ok(MemoryLimit::default()),
            Some(t) => t
                .parse()
                .map_err(|e| self.err(format!("solver.memory_limit: {e}"))),
        }
    }

    fn config(&self) -> Result<SolverConfig, SceneFileError> {
        let s = &self.file.solver;
        let d = SolverConfig::default();
        let integrator = match s.integrator.as_deref().unwrap_or("symplectic") {
            "symplectic" => Integrator::Symplectic,
            "verlet" => Integrator::Verlet {
                euler_interval: s.euler_interval.unwrap_or(40),
            },
            o => {
                return Err(self.err(format!(
                    "solver.integrator must be \"symplectic\" or \"verlet\", got {o:?}"
                )))
            }
        };
        let boundary = match s.boundary.as_deref() {
            None => BoundaryModel::Dbc,
            Some(b) => BoundaryModel::parse(b).ok_or_else(|| {
                self.err(format!(
                    "solver.boundary must be \"dbc\", \"mdbc\" or \"mdbc-freeslip\", got {b:?}"
                ))
            })?,
        };
        let viscous_step = match s.viscous_step.as_deref() {
            None | Some("explicit") => {
                if s.viscous_tolerance.is_some() || s.viscous_max_iterations.is_some() {
                    return Err(self.err(
                        "solver.viscous_tolerance and solver.viscous_max_iterations need viscous_step = \"implicit\"".to_string(),
                    ));
                }
                ViscousStep::Explicit
            }
            Some("implicit") => ViscousStep::Implicit {
                tolerance: self.opt(
                    "solver.viscous_tolerance",
                    &s.viscous_tolerance,
                    ViscousStep::DEFAULT_TOLERANCE,
                )?,
                max_iterations: s
                    .viscous_max_iterations
                    .unwrap_or(ViscousStep::DEFAULT_MAX_ITERATIONS),
            },
            Some(o) => {
                return Err(self.err(format!(
                    "solver.viscous_step must be \"explicit\" or \"implicit\", got {o:?}"
                )))
            }
        };
        let viscous_form = match s.viscous_form.as_deref() {
            None | Some("morris") => ViscousForm::Morris,
            Some("full_stress") => ViscousForm::FullStress,
            Some(o) => {
                return Err(self.err(format!(
                    "solver.viscous_form must be \"morris\" or \"full_stress\", got {o:?}"
                )))
            }
        };
        let precision = match s.precision.as_deref() {
            None => Precision::F64,
            Some(p) => Precision::parse(p).ok_or_else(|| {
                self.err(format!(
                    "solver.precision must be \"f64\" or \"f32\", got {p:?}"
                ))
            })?,
        };
        let optional = |key: &str, n: &Option<Num>| -> Result<Option<f64>, SceneFileError> {
            n.as_ref().map(|n| self.num(key, n)).transpose()
        };
        let density_limits = match &s.density_limits {
            None => d.density_limits,
            Some(v) if v.len() == 2 => (
                self.num("solver.density_limits[0]", &v[0])?,
                self.num("solver.density_limits[1]", &v[1])?,
            ),
            Some(v) => {
                return Err(self.err(format!(
                    "solver.density_limits: {} values, expected 2 ([lo, hi] over rho0)",
                    v.len()
                )))
            }
        };
        let config = SolverConfig {
            integrator,
            cfl: self.opt("solver.cfl", &s.cfl, d.cfl)?,
            artificial_viscosity: self.opt(
                "solver.artificial_viscosity",
                &s.artificial_viscosity,
                d.artificial_viscosity,
            )?,
            density_diffusion: optional("solver.density_diffusion", &s.density_diffusion)?,
            xsph: optional("solver.xsph", &s.xsph)?,
            fixed_dt: optional("solver.fixed_dt", &s.fixed_dt)?,
            max_dt: optional("solver.max_dt", &s.max_dt)?,
            min_dt: self.opt("solver.min_dt", &s.min_dt, d.min_dt)?,
            reorder_interval: s.reorder_interval.unwrap_or(d.reorder_interval),
            threads: None,
            density_limits,
            boundary,
            memory_limit: self.memory_limit()?,
            viscous_step,
            viscous_form,
            precision,
            band_layers: s.band_layers,
            ..d
        };
        config
            .validate()
            .map_err(|e| self.err(format!("[solver]: {e}")))?;
        Ok(config)
    }

    /// The scene alone (for tests and inspection): what [`run`] builds
    /// before its solver.
    pub fn scene_for_tests<R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<crate::core::Scene<D, Tait, R>, SceneFileError> {
        self.scene::<R, D>()
    }

    /// The scene, built through [`SceneBuilder`] item by item.
    fn scene<R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<crate::core::Scene<D, Tait, R>, SceneFileError> {
        let f = &self.file;
        let dx = self.num("scene.spacing", &f.scene.spacing)?;
        let lo = self.vector::<D>("scene.domain.min", &f.scene.domain.min)?;
        let hi = self.vector::<D>("scene.domain.max", &f.scene.domain.max)?;
        let mut b = SceneBuilder::<D, Tait, R>::new(dx, lo, hi)
            .map_err(|e| self.err(format!("[scene]: {e}")))?;
        b.memory_limit(self.memory_limit()?);
        if let Some(g) = &f.scene.gravity {
            let g = self.vector::<D>("scene.gravity", g)?;
            b.gravity(g)
                .map_err(|e| self.err(format!("scene.gravity: {e}")))?;
        }
        b.periodic_x(f.scene.periodic_x);
        if f.material.is_empty() {
            return Err(self.err("no [[material]]: a scene needs at least one"));
        }
        for (k, m) in f.material.iter().enumerate() {
            let key = format!("material[{k}] ({:?})", m.name);
            let eos = Tait::with_parameters(
                self.num(&format!("{key}.rest_density"), &m.rest_density)?,
                self.num(&format!("{key}.sound_speed"), &m.sound_speed)?,
                self.opt(&format!("{key}.gamma"), &m.gamma, 7.0)?,
                self.opt(
                    &format!("{key}.background_pressure"),
                    &m.background_pressure,
                    0.0,
                )?,
                self.opt(&format!("{key}.cohesion"), &m.cohesion, 0.0)?,
            )
            .map_err(|e| self.err(format!("{key}: {e}")))?;
            let r = &m.rheology;
            let mu = self.num(&format!("{key}.rheology.viscosity"), &r.viscosity)?;
            let rheology = match r.model.as_str() {
                "newtonian" => R::newtonian(mu),
                "bingham" => {
                    let tau = self.opt(
                        &format!("{key}.rheology.yield_stress"),
                        &r.yield_stress,
                        0.0,
                    )?;
                    let alpha = self.opt(
                        &format!("{key}.rheology.alpha"),
                        &r.alpha,
                        Bingham::DEFAULT_ALPHA,
                    )?;
                    R::bingham(mu, tau, alpha).ok_or_else(|| {
                        self.err(format!("{key}.rheology: Bingham in a Newtonian scene"))
                    })?
                }
                "viscoplastic" => {
                    let law = self.viscoplastic(&key, r, mu)?;
                    Ok(R::viscoplastic(law).ok_or_else(|| {
                        self.err(format!(
                            "{key}.rheology: a viscoplastic material beside a Bingham one \
                             (write the Bingham material as viscoplastic too)"
                        ))
                    })?)
                }
                o => {
                    return Err(self.err(format!(
                        "{key}.rheology.model must be \"newtonian\", \"bingham\" or \"viscoplastic\", got {o:?}"
                    )))
                }
            }
            .map_err(|e| self.err(format!("{key}.rheology: {e}")))?;
            let mut material = Material::new(m.name.clone(), eos, rheology);
            if let Some(w) = &m.overburden_unit_weight {
                material = material
                    .with_overburden(self.num(&format!("{key}.overburden_unit_weight"), w)?);
            }
            b.add_material(material)
                .map_err(|e| self.err(format!("{key}: {e}")))?;
        }
        for (k, g) in f.geometry.iter().enumerate() {
            self.add_item(&mut b, k, g)?;
        }
        b.build()
            .map_err(|e| self.err(format!("building the scene: {e}")))
    }

    fn add_item<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
        k: usize,
        g: &GeometrySpec,
    ) -> Result<(), SceneFileError> {
        let key = format!("geometry[{k}] ({:?})", g.name);
        let phase = self
            .file
            .material
            .iter()
            .position(|m| m.name == g.material)
            .ok_or_else(|| {
                let known: Vec<&str> = self.file.material.iter().map(|m| m.name.as_str()).collect();
                self.err(format!(
                    "{key}.material: no material named {:?} (materials: {known:?})",
                    g.material
                ))
            })?;
        let only = |field: &str, present: bool| -> Result<(), SceneFileError> {
            if present {
                Err(self.err(format!("{key}.{field}: not a key of kind {:?}", g.kind)))
            } else {
                Ok(())
            }
        };
        if g.kind.ends_with("_polygon") {
            only("min", g.min.is_some())?;
            only("max", g.max.is_some())?;
            only("motion", g.motion.is_some())?;
            let vs = g
                .vertices
                .as_ref()
                .ok_or_else(|| self.err(format!("{key}.vertices: missing")))?;
            let mut vertices = Vec::with_capacity(vs.len());
            for (j, v) in vs.iter().enumerate() {
                let p = self.vector::<2>(&format!("{key}.vertices[{j}]"), v)?;
                vertices.push(p);
            }
            let r = match g.kind.as_str() {
                "fluid_polygon" => {
                    only("layers", g.layers.is_some())?;
                    b.fill_polygon(&g.name, phase, &vertices)
                }
                "wall_polygon" => {
                    let layers = g.layers.ok_or_else(|| {
                        self.err(format!(
                            "{key}.layers: missing (wall layers inside the edges)"
                        ))
                    })?;
                    b.add_wall_polygon(&g.name, phase, &vertices, layers)
                }
                o => {
                    return Err(self.err(format!(
                        "{key}.kind must be \"fluid_polygon\" or \"wall_polygon\", got {o:?}"
                    )))
                }
            };
            return r.map(|_| ()).map_err(|e| self.err(format!("{key}: {e}")));
        }
        only("vertices", g.vertices.is_some())?;
        let corner = |field: &str, v: &Option<Vec<Num>>| -> Result<[f64; D], SceneFileError> {
            let v = v
                .as_ref()
                .ok_or_else(|| self.err(format!("{key}.{field}: missing")))?;
            self.vector::<D>(&format!("{key}.{field}"), v)
        };
        let lo = corner("min", &g.min)?;
        let hi = corner("max", &g.max)?;
        let r = match g.kind.as_str() {
            "fluid_box" | "wall_box" => {
                only("layers", g.layers.is_some())?;
                only("motion", g.motion.is_some())?;
                if g.kind == "fluid_box" {
                    b.fill_box(&g.name, phase, lo, hi)
                } else {
                    b.add_wall_box(&g.name, phase, lo, hi)
                }
            }
            "tank" => {
                only("motion", g.motion.is_some())?;
                let layers = g
                    .layers
                    .ok_or_else(|| self.err(format!("{key}.layers: missing (wall layers of the tank)")))?;
                b.add_tank(&g.name, phase, lo, hi, layers)
            }
            "moving_box" => {
                only("layers", g.layers.is_some())?;
                let m = g
                    .motion
                    .as_ref()
                    .ok_or_else(|| self.err(format!("{key}.motion: missing")))?;
                let v = self.vector::<D>(&format!("{key}.motion.velocity"), &m.velocity)?;
                let start = self.opt(&format!("{key}.motion.start"), &m.start, 0.0)?;
                let mut motion = LinearMotion::new(start, v.into());
                if let Some(end) = &m.end {
                    motion = motion.until(self.num(&format!("{key}.motion.end"), end)?);
                }
                let id = b
                    .add_motion(&g.name, motion)
                    .map_err(|e| self.err(format!("{key}.motion: {e}")))?;
                b.add_moving_box(&g.name, phase, lo, hi, id)
            }
            o => {
                return Err(self.err(format!(
                    "{key}.kind must be \"fluid_box\", \"wall_box\", \"tank\", \"moving_box\", \"fluid_polygon\" or \"wall_polygon\", got {o:?}"
                )))
            }
        };
        r.map(|_| ()).map_err(|e| self.err(format!("{key}: {e}")))
    }

    fn runner<const D: usize>(
        &self,
        opts: &RunOptions,
        t_end: f64,
    ) -> Result<Runner, SceneFileError> {
        let f = &self.file;
        let o = &f.output;
        let out = opts.out.clone().unwrap_or_else(|| {
            PathBuf::from(
                o.folder
                    .clone()
                    .unwrap_or_else(|| format!("out/{}", f.scene.name)),
            )
        });
        let (wlo, whi) = match &o.window {
            Some(w) => (
                self.vector::<D>("output.window.min", &w.min)?,
                self.vector::<D>("output.window.max", &w.max)?,
            ),
            None => (
                self.vector::<D>("scene.domain.min", &f.scene.domain.min)?,
                self.vector::<D>("scene.domain.max", &f.scene.domain.max)?,
            ),
        };
        let mut r = Runner::new(
            out,
            &f.scene.name,
            ((wlo[0], whi[0]), (wlo[D - 1], whi[D - 1])),
        );
        if let Some(n) = o.frames {
            r.frames = n;
        }
        if let Some(n) = &o.gauge_samples {
            let v = self.num("output.gauge_samples", n)?;
            if !(v >= 1.0 && v.fract() == 0.0 && v < 1e9) {
                return Err(self.err(format!(
                    "output.gauge_samples must be a whole number >= 1, got {v}"
                )));
            }
            r.gauge_samples = v as usize;
        }
        let names = o
            .colour_by
            .as_ref()
            .map_or(vec!["horizontal-velocity"], |c| c.items());
        let mut colours = Vec::new();
        for c in names {
            colours.push(match c {
                "phase" => ColourBy::Phase,
                "horizontal-velocity" => ColourBy::HorizontalVelocity,
                "speed" => ColourBy::Speed,
                c => {
                    return Err(self.err(format!(
                        "output.colour_by must be \"phase\", \"horizontal-velocity\" or \"speed\", got {c:?}"
                    )))
                }
            });
        }
        if let Some(ts) = &o.snapshots {
            for (k, t) in ts.iter().enumerate() {
                let t = self.num(&format!("output.snapshots[{k}]"), t)?;
                // Instants past the end are not reached.
                if t <= t_end {
                    for &c in &colours {
                        r.snapshots.push((t, c));
                    }
                }
            }
        }
        if let Some(ps) = &o.level_probes {
            for (k, x) in ps.iter().enumerate() {
                r.level_probes
                    .push(self.num(&format!("output.level_probes[{k}]"), x)?);
            }
        }
        if let Some(ps) = &o.level_points {
            for (k, p) in ps.iter().enumerate() {
                r.level_points.push(
                    self.vector::<2>(&format!("output.level_points[{k}]"), p)?
                        .to_vec(),
                );
            }
        }
        if let Some(vs) = &o.views {
            for (k, v) in vs.iter().enumerate() {
                let key = format!("output.views[{k}]");
                let range =
                    |field: &str, n: &Option<Vec<Num>>| -> Result<(f64, f64), SceneFileError> {
                        let n = n
                            .as_ref()
                            .ok_or_else(|| self.err(format!("{key}.{field}: missing")))?;
                        let [lo, hi] = self.vector::<2>(&format!("{key}.{field}"), n)?;
                        Ok((lo, hi))
                    };
                let x = range("x", &Some(v.x.clone()))?;
                r.views.push(match v.kind.as_str() {
                    "side" => {
                        let (y_lo, y_hi) = range("slab", &v.slab)?;
                        crate::output::View::side(x, range("z", &v.z)?, y_lo, y_hi)
                    }
                    "plan" => crate::output::View::plan(x, range("y", &v.y)?),
                    o => {
                        return Err(self.err(format!(
                            "{key}.kind must be \"side\" or \"plan\", got {o:?}"
                        )))
                    }
                });
            }
        }
        if let Some(ps) = &o.pressure_probes {
            for (k, p) in ps.iter().enumerate() {
                r.pressure_probes.push(
                    self.vector::<D>(&format!("output.pressure_probes[{k}]"), p)?
                        .to_vec(),
                );
            }
        }
        r.title = o.title.clone().unwrap_or_else(|| f.scene.name.clone());
        if let Some(n) = &o.velocity_scale {
            let u = self.num("output.velocity_scale", n)?;
            if u.is_nan() || u <= 0.0 || u.is_infinite() {
                return Err(self.err(format!(
                    "output.velocity_scale must be a finite speed > 0 m/s, got {u}"
                )));
            }
            r.velocity_scale = Some(u);
        }
        if let Some(n) = &o.gif_every {
            let every = self.num("output.gif_every", n)?;
            if every.is_nan() || every <= 0.0 {
                return Err(self.err(format!("output.gif_every must be > 0 s, got {every}")));
            }
            r.gif = Some(crate::runner::GifOptions::every(every));
        }
        r.checkpoint_every = match &o.checkpoint_every {
            Some(n) => {
                let every = self.num("output.checkpoint_every", n)?;
                if every <= 0.0 {
                    return Err(self.err(format!(
                        "output.checkpoint_every must be > 0 s, got {every}"
                    )));
                }
                Some(every)
            }
            None => None,
        };
        // A checkpoint at the end, on failure and on Ctrl-C in any case.
        r.checkpoint_every = r.checkpoint_every.or(Some(t_end));
        r.progress = opts.progress;
        r.progress_bar = opts.progress_bar;
        r.interrupt = opts.interrupt.clone();
        r.stop_at = opts.stop_at;
        // A resumed run goes on with the gauge file and the VTK series.
        r.resume = opts.resume_from.is_some();
        Ok(r)
    }

    fn solver<K: NewKernel<D>, R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<Solver<K, Tait, R, D>, SceneFileError> {
        let scene = self.scene::<R, D>()?;
        let dx = scene.particle_spacing;
        let h = self.opt("solver.h_factor", &self.file.solver.h_factor, 1.5)? * dx;
        let kernel = K::make(h).map_err(|e| self.err(format!("solver.h_factor: {e}")))?;
        let solver = Solver::new(scene, kernel, self.config()?)
            .map_err(|e| self.err(format!("[solver]: {e}")))?;
        let interval = self.file.solver.filter_interval.unwrap_or(30);
        let filter_err =
            |e: crate::core::SolverError| self.err(format!("solver.filter_interval: {e}"));
        Ok(
            match self.file.solver.density_filter.as_deref().unwrap_or("none") {
                "none" => solver,
                "mls" => {
                    solver.with_density_filter(Box::new(Mls::new(interval).map_err(filter_err)?))
                }
                "shepard" => solver
                    .with_density_filter(Box::new(Shepard::new(interval).map_err(filter_err)?)),
                o => {
                    return Err(self.err(format!(
                        "solver.density_filter must be \"none\", \"mls\" or \"shepard\", got {o:?}"
                    )))
                }
            },
        )
    }
}

/// Kernels the file can name.
pub trait NewKernel<const D: usize>: Kernel<D> + Sized {
    /// The kernel of smoothing length `h` (m).
    fn make(h: f64) -> Result<Self, KernelError>;
}

impl<const D: usize> NewKernel<D> for WendlandC2<D> {
    fn make(h: f64) -> Result<Self, KernelError> {
        WendlandC2::new(h)
    }
}

impl<const D: usize> NewKernel<D> for CubicSpline<D> {
    fn make(h: f64) -> Result<Self, KernelError> {
        CubicSpline::new(h)
    }
}

/// Calls `$f::<K, R, D>` for the file's kernel, rheology and dimension: a
/// Newtonian type when no material is Bingham or viscoplastic, so a
/// Newtonian scene skips the strain-rate pass, as the API's would; the
/// viscoplastic type when any material is (its water is Newtonian in it,
/// to the bit), Bingham otherwise.
macro_rules! dispatch {
    ($case:expr, $f:ident ( $($arg:expr),* )) => {{
        let file = $case.file;
        let bingham = file.material.iter().any(|m| m.rheology.model == "bingham");
        let viscoplastic = file.material.iter().any(|m| m.rheology.model == "viscoplastic");
        if bingham && viscoplastic {
            return Err($case
                .err("material: bingham and viscoplastic materials in one scene; write the Bingham one as \
                      viscoplastic (flow_index 1, exponent (alpha - 1) mu / yield_stress)")
                .into());
        }
        let cubic = match file.solver.kernel.as_deref().unwrap_or("wendland") {
            "wendland" => false,
            "cubic" => true,
            o => return Err($case.err(format!("solver.kernel must be \"wendland\" or \"cubic\", got {o:?}")).into()),
        };
        match (file.scene.dimension, cubic, bingham) {
            (2, false, _) if viscoplastic => $f::<WendlandC2<2>, Viscoplastic, 2>($($arg),*),
            (2, true, _) if viscoplastic => $f::<CubicSpline<2>, Viscoplastic, 2>($($arg),*),
            (3, false, _) if viscoplastic => $f::<WendlandC2<3>, Viscoplastic, 3>($($arg),*),
            (3, true, _) if viscoplastic => $f::<CubicSpline<3>, Viscoplastic, 3>($($arg),*),
            (2, false, false) => $f::<WendlandC2<2>, Newtonian, 2>($($arg),*),
            (2, false, true) => $f::<WendlandC2<2>, Bingham, 2>($($arg),*),
            (2, true, false) => $f::<CubicSpline<2>, Newtonian, 2>($($arg),*),
            (2, true, true) => $f::<CubicSpline<2>, Bingham, 2>($($arg),*),
            (3, false, false) => $f::<WendlandC2<3>, Newtonian, 3>($($arg),*),
            (3, false, true) => $f::<WendlandC2<3>, Bingham, 3>($($arg),*),
            (3, true, false) => $f::<CubicSpline<3>, Newtonian, 3>($($arg),*),
            (3, true, true) => $f::<CubicSpline<3>, Bingham, 3>($($arg),*),
            (d, _, _) => Err($case.err(format!("scene.dimension must be 2 or 3, got {d}")).into()),
        }
    }};
}

/// What a run ended with: its summary line and its error line.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The summary line (particles, steps, times, ns/particle/step, threads).
    pub summary: String,
    /// The error against the file's reference, if it names one.
    pub reference: Option<String>,
    /// Output folder.
    pub out: PathBuf,
}

/// Runs a scene file (or resumes it from a checkpoint) with its outputs.
pub fn run(
    file: &SceneFile,
    path: &Path,
    opts: &RunOptions,
) -> Result<RunReport, Box<dyn std::error::Error>> {
    let (mut report, history, levels) = run_shared(file, path, opts)?;
    if file
        .reference
        .as_ref()
        .is_some_and(|r| r.kind == "phase-isolation")
    {
        report.reference = Some(super::isolation::phase_isolation(
            file,
            path,
            opts,
            &history,
            levels,
            &report.out,
        )?);
    }
    Ok(report)
}

/// The file's own run: its report, its gauge history and the number of
/// level columns in its gauges file.
pub(super) fn run_shared(
    file: &SceneFile,
    path: &Path,
    opts: &RunOptions,
) -> Result<(RunReport, History, usize), Box<dyn std::error::Error>> {
    let case = Case::new(file, path)?;
    dispatch!(case, run_typed(&case, opts))
}

fn run_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    case: &Case,
    opts: &RunOptions,
) -> Result<(RunReport, History, usize), Box<dyn std::error::Error>> {
    let t_end = case.t_end()?;
    case.check_reference_kind()?;
    let mut solver = case.solver::<K, R, D>()?;
    if let Some(ckpt) = &opts.resume_from {
        solver.restore_checkpoint(ckpt)?;
    }
    let mut runner = case.runner::<D>(opts, t_end)?;
    std::fs::create_dir_all(&runner.out)?;
    let mut tracker = case.bore_tracker(solver.particle_spacing())?;
    if let Some(t) = tracker.as_mut() {
        // The readings go to a CSV that a resumed run reads back.
        let resumed = opts.resume_from.is_some().then(|| solver.time());
        t.write_to(&runner.out.join("bore_front.csv"), resumed)?;
        runner.references = vec![("bore front, Stoker".into(), t.reference_front(t_end))];
    }
    if let Some(r) = case
        .file
        .reference
        .as_ref()
        .filter(|r| r.kind == "martin-moyce")
    {
        let a = case.required("reference.column_width", &r.column_width)?;
        runner.references = vec![(
            "front, Martin & Moyce (1952)".into(),
            crate::reference::martin_moyce_front(a)?,
        )];
    }
    let history = runner.run_with(&mut solver, t_end, &mut |s| {
        if let Some(t) = tracker.as_mut() {
            t.observe(s);
        }
    })?;
    if let Some(e) = tracker.as_ref().and_then(|t| t.write_error()) {
        return Err(format!("bore front CSV: {e}").into());
    }
    let summary = solver.summary();
    let line = format!("{summary}; {}", history.cost_line(&summary));
    let levels = runner.level_probes.len() + runner.level_points.len();
    let report = RunReport {
        summary: line,
        reference: match tracker {
            Some(t) => t.summary().or(Some(
                "bore front error vs Stoker: n/a (no instant reached)".into(),
            )),
            None if case
                .file
                .reference
                .as_ref()
                .is_some_and(|r| r.kind == "spheric-test2") =>
            {
                Some(crate::report::spheric_test2_report(
                    &history,
                    t_end,
                    &runner.out,
                )?)
            }
            None => reference(case, &history)?,
        },
        out: runner.out.clone(),
    };
    Ok((report, history, levels))
}

fn reference(case: &Case, history: &History) -> Result<Option<String>, SceneFileError> {
    let Some(r) = &case.file.reference else {
        return Ok(None);
    };
    match r.kind.as_str() {
        "martin-moyce" => {
            let a = case.required("reference.column_width", &r.column_width)?;
            Ok(Some(crate::reference::martin_moyce_summary(
                &history.front(0),
                a,
            )))
        }
        "stoker-bore" | "spheric-test2" | "phase-isolation" => Ok(None),
        o => Err(case.err(format!(
            "reference.kind must be \"martin-moyce\", \"stoker-bore\", \"spheric-test2\" or \"phase-isolation\", got {o:?}"
        ))),
    }
}

/// Validates a file, builds its solver and measures a few steps.
pub fn check(file: &SceneFile, path: &Path) -> Result<CheckReport, Box<dyn std::error::Error>> {
    let case = Case::new(file, path)?;
    dispatch!(case, check_typed(&case))
}

fn check_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    case: &Case,
) -> Result<CheckReport, Box<dyn std::error::Error>> {
    let t_end = case.t_end()?;
    case.check_reference_kind()?;
    let _ = case.runner::<D>(&RunOptions::default(), t_end)?;
    let mut solver = case.solver::<K, R, D>()?;
    let p = solver.particles();
    let particles = solver
        .materials()
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let of = |fluid: bool| {
                (0..p.len())
                    .filter(|&i| p.phase[i] as usize == k && p.kind[i].is_fluid() == fluid)
                    .count()
            };
            (m.name.clone(), of(true), of(false))
        })
        .collect();
    let memory = crate::core::memory::bytes((p.len() * solver.bytes_per_particle()) as u64);
    let started = std::time::Instant::now();
    let mut steps = 0u64;
    let mut first = None;
    while steps < 20 && started.elapsed().as_secs_f64() < 5.0 {
        solver.step()?;
        steps += 1;
        if first.is_none() {
            let l = solver.time_step_limits();
            let which = if l.dt < l.force.min(l.acoustic).min(l.viscous) {
                "fixed or maximum time step"
            } else if l.force <= l.acoustic && l.force <= l.viscous {
                "force (CFL sqrt(h/|a|max))"
            } else if l.acoustic <= l.viscous {
                "acoustic (CFL h/(c + max mu_ab))"
            } else {
                "viscous (0.125 h^2/nu)"
            };
            first = Some((l.dt, which));
        }
    }
    let per_step = started.elapsed().as_secs_f64() / steps.max(1) as f64;
    let (dt, which) = first.unwrap_or((f64::NAN, "none"));
    let est_steps = t_end / solver.time() * steps as f64;
    Ok(CheckReport {
        particles,
        first_dt: (dt, which),
        seconds_per_step: per_step,
        estimate: (est_steps, est_steps * per_step),
        memory,
    })
}

/// What [`compare`] measured: the two runs' summaries, their wall times in
/// [`Solver::step`] (s) and the ratio `B/A` of each block's wall time.
#[derive(Debug, Clone)]
pub struct CompareReport {
    /// The summary lines of run A and run B.
    pub summaries: [String; 2],
    /// Wall seconds of A and B over the whole run.
    pub walls: [f64; 2],
    /// Wall-time ratio B/A of each block, in time order.
    pub block_ratios: Vec<f64>,
    /// Worker threads of A and B (`run.threads` of each file; B's defaults
    /// to A's, A's to the cores available).
    pub threads: [usize; 2],
    /// Steps A and B took in the comparison.
    pub steps: [u64; 2],
    /// Particles of A and B.
    pub particles: [usize; 2],
    /// Simulated time (s) at which each began: 0 for A, and for B the time
    /// of the checkpoint it continued from (0 without one).
    pub starts: [f64; 2],
}

impl CompareReport {
    /// B's whole-run wall time over A's.
    pub fn ratio(&self) -> f64 {
        self.walls[1] / self.walls[0]
    }

    /// B's wall time per particle and step over A's: with B continued from
    /// a checkpoint late in the run and A from the start, the late phase's
    /// cost over the early one's, both measured in the same minutes.
    pub fn cost_ratio(&self) -> f64 {
        let per = |i: usize| self.walls[i] / (self.steps[i] as f64 * self.particles[i] as f64);
        per(1) / per(0)
    }

    /// The lower quartile, median and upper quartile of the block ratios.
    pub fn quartiles(&self) -> [f64; 3] {
        let mut r = self.block_ratios.clone();
        r.sort_by(f64::total_cmp);
        let at = |q: f64| r[((r.len() - 1) as f64 * q).round() as usize];
        if r.is_empty() {
            [f64::NAN; 3]
        } else {
            [at(0.25), at(0.5), at(0.75)]
        }
    }

    /// The parallel efficiency of the run with more threads, when A and B
    /// differ only in their thread counts `n_A > n_B` (or the reverse):
    /// `E = (n_small wall_small)/(n_big wall_big)`, 1 for a perfect
    /// speed-up. `None` when both use the same number.
    pub fn efficiency(&self) -> Option<f64> {
        self.efficiency_of(self.ratio())
    }

    /// [`efficiency`](Self::efficiency) block by block, in time order
    /// (with `blocks = 10`, the efficiency of each tenth of the run).
    pub fn block_efficiencies(&self) -> Vec<f64> {
        self.block_ratios
            .iter()
            .filter_map(|&r| self.efficiency_of(r))
            .collect()
    }

    /// The efficiency that a wall ratio B/A stands for.
    fn efficiency_of(&self, ratio_b_over_a: f64) -> Option<f64> {
        let [na, nb] = self.threads.map(|n| n as f64);
        if na > nb {
            Some(ratio_b_over_a * nb / na)
        } else if nb > na {
            Some(na / (ratio_b_over_a * nb))
        } else {
            None
        }
    }
}

/// Runs two variants of one scene in the same process, A (`a`) and B (`b`,
/// the same file with other values), alternately through `blocks` equal
/// slices of `run.t_end`, the one that goes first swapping each block, and
/// times each in its steps. A host whose speed drifts (other work, clock
/// changes) slows both alike, so their ratio is steadier than that of two
/// runs one after the other. The two must share the dimension, the
/// kernel and the rheology type (the numerics and parameters may differ).
/// No outputs are written.
///
/// Each run steps inside a pool of its own
/// ([`pinned_pool`](crate::threads::pinned_pool)) of `run.threads` workers
/// (B's defaulting to A's, A's to the cores available), so that B may be
/// A on fewer threads: every run gives the same bits on any thread count,
/// so both take the same steps, and the ratio of their walls is the
/// parallel efficiency ([`CompareReport::efficiency`]), measured with the
/// host's drift shared between them.
pub fn compare(
    a: &SceneFile,
    b: &SceneFile,
    path: &Path,
    blocks: usize,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    compare_from(a, b, path, blocks, None)
}

/// As [`compare`], with B continued from the checkpoint `b_from` (written
/// by a run of B's scene, for instance `sph run … --stop-at T`) for the
/// same span of simulated time as A, which starts at 0: with B the same
/// scene as A, [`CompareReport::cost_ratio`] is then the cost per particle
/// and step of the run's late phase over its first, free of the host's
/// drift between two separate runs.
pub fn compare_from(
    a: &SceneFile,
    b: &SceneFile,
    path: &Path,
    blocks: usize,
    b_from: Option<&Path>,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    let (case_a, case_b) = (Case::new(a, path)?, Case::new(b, path)?);
    let models = |f: &SceneFile| {
        let mut m: Vec<String> = f
            .material
            .iter()
            .map(|m| m.rheology.model.clone())
            .collect();
        m.sort();
        m.dedup();
        let kernel = f.solver.kernel.clone().unwrap_or_else(|| "wendland".into());
        (f.scene.dimension, kernel, m)
    };
    if models(a) != models(b) {
        return Err(case_b
            .err("compare: B must keep A's dimension, kernel and rheology models".to_string())
            .into());
    }
    if blocks == 0 {
        return Err(case_a
            .err("compare: blocks must be at least 1, got 0".to_string())
            .into());
    }
    dispatch!(case_a, compare_typed(&case_a, &case_b, blocks, b_from))
}

fn compare_typed<K: NewKernel<D>, R: SceneRheology, const D: usize>(
    a: &Case,
    b: &Case,
    blocks: usize,
    b_from: Option<&Path>,
) -> Result<CompareReport, Box<dyn std::error::Error>> {
    let t_end = a.t_end()?;
    let na = a
        .file
        .run
        .threads
        .unwrap_or_else(crate::threads::default_threads);
    let nb = b.file.run.threads.unwrap_or(na);
    let pools = [
        crate::threads::pinned_pool(na).map_err(|e| a.err(format!("run.threads: {e}")))?,
        crate::threads::pinned_pool(nb).map_err(|e| b.err(format!("run.threads: {e}")))?,
    ];
    // Built inside their pools too, so that their first evaluation runs
    // there.
    let mut runs = [
        pools[0].install(|| a.solver::<K, R, D>())?,
        pools[1].install(|| b.solver::<K, R, D>())?,
    ];
    if let Some(ckpt) = b_from {
        runs[1]
            .restore_checkpoint(ckpt)
            .map_err(|e| b.err(format!("--b-from {}: {e}", ckpt.display())))?;
    }
    let starts = [0.0, runs[1].time()];
    let (steps0, walls0) = (
        runs.each_ref().map(|r| r.steps()),
        runs.each_ref().map(|r| r.wall_time()),
    );
    let mut block_ratios = Vec::with_capacity(blocks);
    for j in 1..=blocks {
        let mut took = [0.0; 2];
        let order = if j % 2 == 1 { [0, 1] } else { [1, 0] };
        for i in order {
            let t = starts[i] + t_end * j as f64 / blocks as f64;
            let run = &mut runs[i];
            let w0 = run.wall_time();
            pools[i].install(|| run.run_until(t, |_| {}))?;
            took[i] = run.wall_time() - w0;
        }
        block_ratios.push(took[1] / took[0]);
    }
    // The summaries name the threads of the pool they are made in.
    let summaries = [0, 1].map(|i| {
        let run = &runs[i];
        pools[i].install(|| run.summary().to_string())
    });
    Ok(CompareReport {
        summaries,
        walls: [0, 1].map(|i| runs[i].wall_time() - walls0[i]),
        block_ratios,
        threads: [na, nb],
        steps: [0, 1].map(|i| runs[i].steps() - steps0[i]),
        particles: runs.each_ref().map(|r| r.particles().len()),
        starts,
    })
}
