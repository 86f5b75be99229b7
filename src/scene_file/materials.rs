//! `[[material]]`: the Tait equation of state and the rheology of each
//! material (Newtonian, Bingham, viscoplastic with friction and
//! suspension), added to the scene in phase order. Uses `case`.

use super::case::Case;
use super::{MaterialSpec, RheologySpec, SceneFileError};
use crate::core::{Material, SceneBuilder};
use crate::eos::Tait;
use crate::rheology::{Bingham, Viscoplastic, YieldCriterion};
use crate::scenes::SceneRheology;

impl Case<'_> {
    /// Adds every `[[material]]` to `b`, in phase order (at least one).
    pub(super) fn add_materials<R: SceneRheology, const D: usize>(
        &self,
        b: &mut SceneBuilder<D, Tait, R>,
    ) -> Result<(), SceneFileError> {
        if self.file.material.is_empty() {
            return Err(self.err("no [[material]]: a scene needs at least one"));
        }
        for (k, m) in self.file.material.iter().enumerate() {
            let key = format!("material[{k}] ({:?})", m.name);
            let material = self.material::<R>(&key, m)?;
            b.add_material(material)
                .map_err(|e| self.err(format!("{key}: {e}")))?;
        }
        Ok(())
    }

    /// The material `m` at `key`: its Tait EOS, its rheology and its
    /// overburden unit weight.
    fn material<R: SceneRheology>(
        &self,
        key: &str,
        m: &MaterialSpec,
    ) -> Result<Material<Tait, R>, SceneFileError> {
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
        let rheology = self.rheology::<R>(key, &m.rheology)?;
        let mut material = Material::new(m.name.clone(), eos, rheology);
        if let Some(w) = &m.overburden_unit_weight {
            material =
                material.with_overburden(self.num(&format!("{key}.overburden_unit_weight"), w)?);
        }
        Ok(material)
    }

    /// The rheology `r` of the material at `key`, as the scene's type `R`.
    fn rheology<R: SceneRheology>(&self, key: &str, r: &RheologySpec) -> Result<R, SceneFileError> {
        let mu = self.num(&format!("{key}.rheology.viscosity"), &r.viscosity)?;
        match r.model.as_str() {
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
                let law = self.viscoplastic(key, r, mu)?;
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
        .map_err(|e| self.err(format!("{key}.rheology: {e}")))
    }

    /// A `model = "viscoplastic"` rheology (`mu` its consistency K).
    fn viscoplastic(
        &self,
        key: &str,
        r: &RheologySpec,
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
}
