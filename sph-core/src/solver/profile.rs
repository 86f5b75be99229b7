//! What the solver reports of its steps: the limits of the last time step
//! (`TimeStepLimits`), the wall time per part of the step (`StepProfile`, with
//! its one-line display) and the density filter's counters (`FilterStats`).
//! Plain data: touches no solver state.

/// The ingredients of the last time step (s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimeStepLimits {
    /// `CFL·sqrt(h/|a|_max)`.
    pub force: f64,
    /// `CFL·h/(c_max + max μ_ab)`.
    pub acoustic: f64,
    /// `0.125 h²/ν_max`.
    pub viscous: f64,
    /// The step taken.
    pub dt: f64,
    /// Largest acceleration (m/s²).
    pub max_acceleration: f64,
    /// Particle with the largest acceleration.
    pub max_acceleration_particle: usize,
    /// Largest kinematic viscosity ν = μ/ρ (m²/s).
    pub max_kinematic_viscosity: f64,
}

/// Wall time (s) spent in each part of the step so far: what a profile of
/// the solver shows without a profiler.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepProfile {
    /// Neighbour-grid rebuilds and the gather of the
    /// neighbour arrays into cell order.
    pub grid: f64,
    /// EOS pressure.
    pub pressure: f64,
    /// No-slip wall velocity pass (scenes with a physical viscosity).
    pub boundary: f64,
    /// Strain-rate / effective-viscosity pass.
    pub viscosity: f64,
    /// Symmetric pair sweep (continuity of fluid and walls, momentum,
    /// δ-SPH, XSPH) and the rates with their time-step reductions.
    pub fluid: f64,
    /// Time-step limits, integration, validation, filters, overburden.
    pub integration: f64,
    /// Seconds the threads spent inside the bands of the banded passes
    /// (the pair sweep and the strain-rate pass), summed over the threads.
    pub band_busy: f64,
    /// The pool's threads times the wall seconds of the banded passes: with
    /// [`band_busy`](Self::band_busy), their parallel balance.
    pub band_capacity: f64,
}

impl StepProfile {
    /// Sum of all parts (s).
    pub fn total(&self) -> f64 {
        self.grid + self.pressure + self.boundary + self.viscosity + self.fluid + self.integration
    }

    /// Share of the banded passes' thread time spent in bands (1 when no
    /// thread waits for another; NaN before the first pass).
    pub fn band_balance(&self) -> f64 {
        self.band_busy / self.band_capacity
    }
}

/// The parts as percentages of the total, in one line.
impl std::fmt::Display for StepProfile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pc = |x: f64| 100.0 * x / self.total().max(1e-300);
        write!(
            f,
            "grid and packing {:.1} %, pressure {:.1} %, wall velocity {:.1} %, viscosity {:.1} %, pair sweep and rates {:.1} %, integration {:.1} %; banded passes' thread balance {:.1} %",
            pc(self.grid),
            pc(self.pressure),
            pc(self.boundary),
            pc(self.viscosity),
            pc(self.fluid),
            pc(self.integration),
            100.0 * self.band_balance()
        )
    }
}

/// Counters of the density filter.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FilterStats {
    /// Times the filter ran.
    pub applications: u64,
    /// Particle updates by the filter's own formula.
    pub filtered: u64,
    /// Particle updates that fell back to a lower order.
    pub fallbacks: u64,
}
