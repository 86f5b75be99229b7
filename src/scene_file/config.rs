//! The `[solver]` section: the numerics as a [`SolverConfig`], each choice
//! read by its own function, and the solver of a case (its kernel of
//! `h_factor`, its configuration and its density filter). Uses `case` and
//! `dispatch` (the kernels a file can name).

use super::case::Case;
use super::dispatch::NewKernel;
use super::expr::Num;
use super::SceneFileError;
use crate::core::{
    BoundaryModel, DiffusionHydrostatic, GradientCorrection, Integrator, LeavePolicy, Mls,
    Precision, PressureTerm, Shepard, Shifting, ShiftingSpeed, Solver, SolverConfig, ViscousForm,
    ViscousStep,
};
use crate::eos::Tait;
use crate::scenes::SceneRheology;

impl Case<'_> {
    /// The solver of the case: its scene, the kernel of
    /// `h = h_factor Δx`, the `[solver]` configuration and the density
    /// filter.
    pub(super) fn solver<K: NewKernel<D>, R: SceneRheology, const D: usize>(
        &self,
    ) -> Result<Solver<K, Tait, R, D>, SceneFileError> {
        let scene = self.scene::<R, D>()?;
        let dx = scene.particle_spacing;
        let h = self.opt("solver.h_factor", &self.file.solver.h_factor, 1.5)? * dx;
        let kernel = K::make(h).map_err(|e| self.err(format!("solver.h_factor: {e}")))?;
        let solver = Solver::new(scene, kernel, self.config()?)
            .map_err(|e| self.err(format!("[solver]: {e}")))?;
        self.with_density_filter(solver)
    }

    /// `solver` with the filter of `solver.density_filter` every
    /// `solver.filter_interval` steps (30).
    fn with_density_filter<K: NewKernel<D>, R: SceneRheology, const D: usize>(
        &self,
        solver: Solver<K, Tait, R, D>,
    ) -> Result<Solver<K, Tait, R, D>, SceneFileError> {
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

    /// The [`SolverConfig`] of `[solver]` (the defaults for absent keys),
    /// validated.
    pub(super) fn config(&self) -> Result<SolverConfig, SceneFileError> {
        let s = &self.file.solver;
        let d = SolverConfig::default();
        let integrator = self.integrator()?;
        let boundary = self.boundary()?;
        let viscous_step = self.viscous_step()?;
        let viscous_form = self.viscous_form()?;
        let precision = self.precision()?;
        let pressure_term = self.pressure_term()?;
        let density_limits = self.density_limits(d.density_limits)?;
        let optional = |key: &str, n: &Option<Num>| -> Result<Option<f64>, SceneFileError> {
            n.as_ref().map(|n| self.num(key, n)).transpose()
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
            leave_domain: self.leave_domain()?,
            shifting: self.shifting()?,
            pressure_term,
            diffusion_hydrostatic: self.choice(
                "solver.diffusion_hydrostatic",
                s.diffusion_hydrostatic.as_deref(),
                d.diffusion_hydrostatic,
                DiffusionHydrostatic::parse,
                "\"linear\" or \"local\"",
            )?,
            gradient_correction: self.gradient_correction()?,
            time_step_speed_factor: optional(
                "solver.time_step_speed_factor",
                &s.time_step_speed_factor,
            )?,
            damping: self.damping()?,
            ..d
        };
        config
            .validate()
            .map_err(|e| self.err(format!("[solver]: {e}")))?;
        Ok(config)
    }

    /// `solver.damping`, its axis by name.
    fn damping(&self) -> Result<Option<crate::core::DampingZone>, SceneFileError> {
        let Some(z) = &self.file.solver.damping else {
            return Ok(None);
        };
        let axis = match z.axis.as_deref().unwrap_or("x") {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            a => {
                return Err(self.err(format!(
                    "solver.damping.axis: \"x\", \"y\" or \"z\", got {a:?}"
                )))
            }
        };
        Ok(Some(crate::core::DampingZone {
            axis,
            start: self.num("solver.damping.start", &z.start)?,
            end: self.num("solver.damping.end", &z.end)?,
            rate: self.num("solver.damping.rate", &z.rate)?,
        }))
    }

    /// `solver.leave_domain` with `solver.removed_mass_limit` (refused
    /// under `stop`).
    fn leave_domain(&self) -> Result<LeavePolicy, SceneFileError> {
        let s = &self.file.solver;
        match s.leave_domain.as_deref() {
            None | Some("remove") => Ok(LeavePolicy::Remove {
                max_removed_fraction: self.opt(
                    "solver.removed_mass_limit",
                    &s.removed_mass_limit,
                    LeavePolicy::DEFAULT_LIMIT,
                )?,
            }),
            Some("stop") => {
                if s.removed_mass_limit.is_some() {
                    return Err(self.err(
                        "solver.removed_mass_limit needs leave_domain = \"remove\"".to_string(),
                    ));
                }
                Ok(LeavePolicy::Stop)
            }
            Some(o) => Err(self.err(format!(
                "solver.leave_domain must be \"remove\" or \"stop\", got {o:?}"
            ))),
        }
    }

    /// `solver.integrator` (with Verlet's `euler_interval`, 40).
    fn integrator(&self) -> Result<Integrator, SceneFileError> {
        let s = &self.file.solver;
        Ok(match s.integrator.as_deref().unwrap_or("symplectic") {
            "symplectic" => Integrator::Symplectic,
            "verlet" => Integrator::Verlet {
                euler_interval: s.euler_interval.unwrap_or(40),
            },
            o => {
                return Err(self.err(format!(
                    "solver.integrator must be \"symplectic\" or \"verlet\", got {o:?}"
                )))
            }
        })
    }

    /// `solver.boundary`.
    fn boundary(&self) -> Result<BoundaryModel, SceneFileError> {
        self.choice(
            "solver.boundary",
            self.file.solver.boundary.as_deref(),
            BoundaryModel::Dbc,
            BoundaryModel::parse,
            "\"dbc\", \"mdbc\" or \"mdbc-freeslip\"",
        )
    }

    /// The choice `value` at `key` read by `parse`, `default` when absent;
    /// refused, naming the `expected` words, when `parse` knows it not.
    fn choice<T>(
        &self,
        key: &str,
        value: Option<&str>,
        default: T,
        parse: fn(&str) -> Option<T>,
        expected: &str,
    ) -> Result<T, SceneFileError> {
        match value {
            None => Ok(default),
            Some(v) => {
                parse(v).ok_or_else(|| self.err(format!("{key} must be {expected}, got {v:?}")))
            }
        }
    }

    /// `solver.viscous_step` (with the implicit solve's tolerance and
    /// iterations, refused for the explicit step).
    fn viscous_step(&self) -> Result<ViscousStep, SceneFileError> {
        let s = &self.file.solver;
        Ok(match s.viscous_step.as_deref() {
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
        })
    }

    /// `solver.shifting` with its coefficients (refused without it).
    fn shifting(&self) -> Result<Option<Shifting>, SceneFileError> {
        let s = &self.file.solver;
        let d = Shifting::DEFAULT;
        match s.shifting.as_deref() {
            None | Some("none") => {
                if s.shifting_coefficient.is_some()
                    || s.shifting_max_shift.is_some()
                    || s.shifting_surface_threshold.is_some()
                    || s.shifting_speed.is_some()
                {
                    return Err(self.err(
                        "solver.shifting_coefficient, shifting_max_shift, shifting_surface_threshold and shifting_speed need shifting = \"fickian\"".to_string(),
                    ));
                }
                Ok(None)
            }
            Some("fickian") => Ok(Some(Shifting {
                coefficient: self.opt(
                    "solver.shifting_coefficient",
                    &s.shifting_coefficient,
                    d.coefficient,
                )?,
                max_shift: self.opt(
                    "solver.shifting_max_shift",
                    &s.shifting_max_shift,
                    d.max_shift,
                )?,
                surface_threshold: self.opt(
                    "solver.shifting_surface_threshold",
                    &s.shifting_surface_threshold,
                    d.surface_threshold,
                )?,
                speed: self.choice(
                    "solver.shifting_speed",
                    s.shifting_speed.as_deref(),
                    d.speed,
                    ShiftingSpeed::parse,
                    "\"local\" or \"largest\"",
                )?,
            })),
            Some(o) => Err(self.err(format!(
                "solver.shifting must be \"none\" or \"fickian\", got {o:?}"
            ))),
        }
    }

    /// `solver.gradient_correction` with its thresholds (refused without
    /// it).
    fn gradient_correction(&self) -> Result<Option<GradientCorrection>, SceneFileError> {
        let s = &self.file.solver;
        let d = GradientCorrection::DEFAULT;
        match s.gradient_correction.as_deref() {
            None | Some("none") => {
                if s.gradient_correction_lambda_identity.is_some()
                    || s.gradient_correction_lambda_full.is_some()
                {
                    return Err(self.err(
                        "solver.gradient_correction_lambda_identity and gradient_correction_lambda_full need gradient_correction = \"bonet_lok\"".to_string(),
                    ));
                }
                Ok(None)
            }
            Some("bonet_lok") => Ok(Some(GradientCorrection {
                lambda_identity: self.opt(
                    "solver.gradient_correction_lambda_identity",
                    &s.gradient_correction_lambda_identity,
                    d.lambda_identity,
                )?,
                lambda_full: self.opt(
                    "solver.gradient_correction_lambda_full",
                    &s.gradient_correction_lambda_full,
                    d.lambda_full,
                )?,
            })),
            Some(o) => Err(self.err(format!(
                "solver.gradient_correction must be \"none\" or \"bonet_lok\", got {o:?}"
            ))),
        }
    }

    /// `solver.viscous_form`.
    fn viscous_form(&self) -> Result<ViscousForm, SceneFileError> {
        match self.file.solver.viscous_form.as_deref() {
            None | Some("morris") => Ok(ViscousForm::Morris),
            Some("full_stress") => Ok(ViscousForm::FullStress),
            Some(o) => Err(self.err(format!(
                "solver.viscous_form must be \"morris\" or \"full_stress\", got {o:?}"
            ))),
        }
    }

    /// `solver.pressure_term` (with the Riemann term's `solver.riemann_eta`,
    /// 3, refused for the standard term).
    fn pressure_term(&self) -> Result<PressureTerm, SceneFileError> {
        let s = &self.file.solver;
        match s.pressure_term.as_deref() {
            None | Some("standard") => {
                if s.riemann_eta.is_some() {
                    return Err(self
                        .err("solver.riemann_eta needs pressure_term = \"riemann\"".to_string()));
                }
                Ok(PressureTerm::Standard)
            }
            Some("riemann") => Ok(PressureTerm::Riemann {
                eta: self.opt(
                    "solver.riemann_eta",
                    &s.riemann_eta,
                    PressureTerm::PAPER_ETA,
                )?,
            }),
            Some(o) => Err(self.err(format!(
                "solver.pressure_term must be \"standard\" or \"riemann\", got {o:?}"
            ))),
        }
    }

    /// `solver.precision` of the pair sweep.
    fn precision(&self) -> Result<Precision, SceneFileError> {
        self.choice(
            "solver.precision",
            self.file.solver.precision.as_deref(),
            Precision::F64,
            Precision::parse,
            "\"f64\" or \"f32\"",
        )
    }

    /// `solver.density_limits` `[lo, hi]` over ρ0, `default` when absent.
    fn density_limits(&self, default: (f64, f64)) -> Result<(f64, f64), SceneFileError> {
        match &self.file.solver.density_limits {
            None => Ok(default),
            Some(v) if v.len() == 2 => Ok((
                self.num("solver.density_limits[0]", &v[0])?,
                self.num("solver.density_limits[1]", &v[1])?,
            )),
            Some(v) => Err(self.err(format!(
                "solver.density_limits: {} values, expected 2 ([lo, hi] over rho0)",
                v.len()
            ))),
        }
    }
}
