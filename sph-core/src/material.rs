//! Materials: one per phase, holding the EOS and rheology parameters.

use sph_eos::Eos;
use sph_rheology::Rheology;

/// Index of a phase (into the scene's material table).
pub type PhaseId = usize;

/// The material of one phase.
#[derive(Debug, Clone)]
pub struct Material<E, R> {
    /// Name used in output (e.g. `"water"`).
    pub name: String,
    /// Equation of state (rest density, sound speed, …).
    pub eos: E,
    /// Constitutive law for the viscous stress.
    pub rheology: R,
    /// Submerged unit weight `γ' = (ρ_s − ρ_w) g` in N/m³ for a bed phase
    /// that carries the overburden pressure `χ = γ' d'` (shared/paper.md §2.1);
    /// `None` for an ordinary fluid.
    pub overburden_unit_weight: Option<f64>,
}

impl<E: Eos, R: Rheology> Material<E, R> {
    /// A fluid material without overburden.
    pub fn new(name: impl Into<String>, eos: E, rheology: R) -> Self {
        Self {
            name: name.into(),
            eos,
            rheology,
            overburden_unit_weight: None,
        }
    }

    /// Marks the phase as a bed carrying the overburden pressure `χ = γ' d'`,
    /// with `γ' = (ρ_s − ρ_ambient)·g` (N/m³).
    pub fn with_overburden(mut self, submerged_unit_weight: f64) -> Self {
        self.overburden_unit_weight = Some(submerged_unit_weight);
        self
    }

    /// Rest density `ρ0` (kg/m³).
    pub fn rest_density(&self) -> f64 {
        self.eos.rest_density()
    }
}
