//! Solver options.

use crate::error::SolverError;
use crate::memory::MemoryLimit;

/// Time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Symplectic position-Verlet predictor–corrector (two force evaluations
    /// per step), as DualSPHysics' `Symplectic`; the default.
    Symplectic,
    /// Leap-frog Verlet (one force evaluation per step) with an Euler step
    /// every `euler_interval` steps to keep the two interleaved solutions
    /// together (SPHysics, DualSPHysics `Verlet`).
    Verlet {
        /// Steps between Euler steps (40 in DualSPHysics).
        euler_interval: usize,
    },
}

/// How the tangential velocity of the fluid is mirrored into a boundary
/// particle for the viscous terms under modified dynamic boundaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slip {
    /// No tangential stress: the boundary takes the ghost-node velocity
    /// mirrored across the wall, `v_b = v_g + 2((v_w − v_g)·n) n`
    /// (tangential part of `v_g` kept, normal part reflected about the
    /// wall's).
    FreeSlip,
    /// No slip at the wall face: `v_b = 2 v_w − v_g`, so that the velocity
    /// interpolated between the ghost node and the boundary particle is the
    /// wall's at the face (English et al. 2022, §2.4).
    NoSlip,
}

/// Boundary model of the walls (fixed and moving boundary particles).
///
/// * [`Dbc`](BoundaryModel::Dbc): dynamic boundary particles (Crespo et al.
///   2007): a wall particle evolves its density by the continuity equation
///   with its fluid neighbours and pushes back through the pressure term;
///   in the viscous terms it takes the no-slip velocity of Adami et al.
///   (2012). Fluid rests 1.5–2 Δx above the wall face (the DBC gap).
/// * [`Mdbc`](BoundaryModel::Mdbc): modified dynamic boundaries (English et
///   al. 2022, Comput. Part. Mech. 9:1–15): each wall particle `b` has a
///   ghost node `r_g` mirrored across the wall face into the fluid (through
///   the corner point at corners; set by the scene builder). Density and
///   its gradient at the ghost come from a first-order consistent
///   (linear MLS) fit over the fluid particles around it, with the moment
///   matrix of the MLS filter, and the wall takes
///   `ρ_b = ρ_g + (r_b − r_g)·∇ρ_g` (Shepard `ρ_g` where the matrix is
///   singular, the rest density where no fluid is near), never below its
///   rest density (no suction, as for DBC). The fluid then rests at about
///   Δx/2 from the face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundaryModel {
    /// Dynamic boundary particles (the default; results bit-identical to
    /// releases before the boundary model became an option).
    #[default]
    Dbc,
    /// Modified dynamic boundary particles with the given slip condition in
    /// the viscous terms.
    Mdbc {
        /// Tangential condition in the viscous terms.
        slip: Slip,
    },
}

impl BoundaryModel {
    /// Parses `dbc`, `mdbc` (no-slip), `mdbc-noslip` or `mdbc-freeslip`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "dbc" => Some(Self::Dbc),
            "mdbc" | "mdbc-noslip" => Some(Self::Mdbc { slip: Slip::NoSlip }),
            "mdbc-freeslip" => Some(Self::Mdbc {
                slip: Slip::FreeSlip,
            }),
            _ => None,
        }
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Dbc => "dbc",
            Self::Mdbc { slip: Slip::NoSlip } => "mdbc-noslip",
            Self::Mdbc {
                slip: Slip::FreeSlip,
            } => "mdbc-freeslip",
        }
    }
}

/// How the laminar viscous term is advanced in time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ViscousStep {
    /// In the pair sweep with the rest of the forces, under the explicit
    /// limit `Δt ≤ 0.125 h²/ν_max` (the default; results bit-identical to
    /// releases before the option).
    #[default]
    Explicit,
    /// Backward Euler after the integrator's step, with the viscosities of
    /// the last evaluation (`implicit_viscosity.rs`): no viscous time-step
    /// limit, for stiff viscoplastic laws. Symplectic integrator only.
    Implicit {
        /// Relative residual `‖b − A v‖/‖b‖` the conjugate gradients stop at.
        tolerance: f64,
        /// Iterations after which an unconverged solve stops the run.
        max_iterations: usize,
    },
}

impl ViscousStep {
    /// The implicit step's default relative tolerance.
    pub const DEFAULT_TOLERANCE: f64 = 1e-8;
    /// The implicit step's default iteration limit.
    pub const DEFAULT_MAX_ITERATIONS: usize = 500;

    /// The implicit step with the default tolerance (10⁻⁸) and iteration
    /// limit (500).
    pub fn implicit() -> Self {
        Self::Implicit {
            tolerance: Self::DEFAULT_TOLERANCE,
            max_iterations: Self::DEFAULT_MAX_ITERATIONS,
        }
    }
}

/// The discrete form of the laminar viscous term `∇·(2μD)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViscousForm {
    /// The pair term of Morris et al. (1997),
    /// `m_a dv_a/dt = Σ_b m_a m_b 2μ̃_ab F r²/((r² + η²) ρ_a ρ_b) (v_a − v_b)`
    /// (`∇_a W_ab = F r_ab`): it approximates `∇·(μ∇v)`, which equals
    /// `∇·(2μD)` for an incompressible flow only where μ is uniform. A
    /// viscoplastic material, whose viscosity varies by orders of magnitude
    /// between yielded and rigid zones, loses the term `∇·(μ∇vᵀ)`: half its
    /// normal (extensional) strength. The default; the only form of the
    /// explicit step.
    #[default]
    Morris,
    /// Central pair forces, the Morris coefficient times `(d + 2) e e·`
    /// (`e = r_ab/r`, `d` the dimension; Español & Revenga 2003 with their
    /// bulk viscosity ζ = (d + 2)μ/d):
    /// `m_a dv_a/dt = Σ_b (d + 2) k_ab e (e·(v_b − v_a))`. Its continuum
    /// limit is `∇·(2μD + μ(∇·v) I)` for any smooth μ: the full stress of a
    /// nearly incompressible material, with a bulk term that vanishes with
    /// `∇·v`. It conserves linear and angular momentum, leaves rigid
    /// rotation undamped, and only dissipates energy. Each pair is weighted
    /// by a function of its direction that makes the kernel's fourth
    /// moment isotropic around each particle (`moment_correction.rs`):
    /// without it a particle lattice's shear viscosity would be 0.81 of the
    /// nominal one at h = 1.3 Δx. Implicit step only (the sweep keeps the
    /// Morris form).
    FullStress,
}

/// The arithmetic of the pair sweep (continuity, pressure, artificial and
/// laminar viscosity, δ-SPH and XSPH: the pass that takes most of a step).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Everything in `f64`, eight lanes at a time where the build targets
    /// AVX-512 and two elsewhere ([`sph_kernels::F64Lanes`]). The default.
    #[default]
    F64,
    /// The pair terms in `f32`, eight lanes at a time, summed per particle in
    /// `f32`; positions, the neighbour search, the strain rates, the
    /// boundaries, the time step and the integration stay in `f64`. The
    /// separation `r_ab` is formed in `f64` and rounded once, so its
    /// relative precision (about 6·10⁻⁸) does not depend on the size of the
    /// domain or where in it the pair lies. Results differ from
    /// [`F64`](Self::F64) in the last digits of every pair term, and are
    /// still the same on any number of threads.
    F32,
}

impl Precision {
    /// `"f64"` or `"f32"`.
    pub fn name(&self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }

    /// Parses [`name`](Self::name)'s spelling.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "f64" => Some(Precision::F64),
            "f32" => Some(Precision::F32),
            _ => None,
        }
    }
}

/// The order of particles inside a cell when storage is reordered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CellOrder {
    /// The previous storage order (a stable sort by cell). The default.
    #[default]
    Storage,
    /// By particle id. The order, and so every sum of a step, then depends
    /// only on which particles are present and where, not on the history
    /// of the storage order: a subdomain that holds every particle within
    /// reach of its own sums them in the same order as the whole domain
    /// does (the distributed driver, `sph-mpi`, relies on it).
    Id,
}

/// What a fluid particle that leaves the domain (crosses a face of a
/// non-periodic axis) does to the run. Boundary particles never leave: a
/// wall outside the domain always stops the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeavePolicy {
    /// The run stops with [`SolverError::LeftDomain`], the state before
    /// the step kept (the behaviour before the option).
    Stop,
    /// The particle is taken out between two steps: at the end of the
    /// step in which its position (or, under the Symplectic scheme, its
    /// half-step position) left the domain, in storage order, ids of the
    /// others unchanged. Its count and mass are kept per phase
    /// ([`Solver::removed`](crate::Solver::removed)), and the run stops
    /// with [`SolverError::RemovedMassLimit`] before the step whose
    /// removals would take a phase's removed mass above
    /// `max_removed_fraction` of its initial fluid mass. The default,
    /// with 1 %: one droplet above an open tank should not end a run, and
    /// a run that loses more than a percent of a fluid has lost the flow
    /// it models (DualSPHysics excludes such particles and counts them the
    /// same way, with no limit).
    Remove {
        /// The largest removed share of a phase's initial fluid mass, in
        /// `[0, 1]` (0.01).
        max_removed_fraction: f64,
    },
}

impl Default for LeavePolicy {
    fn default() -> Self {
        Self::Remove {
            max_removed_fraction: Self::DEFAULT_LIMIT,
        }
    }
}

/// The pressure term of the momentum equation's pair sum.
///
/// Both forms push particle `a` by
/// `dv_a/dt = −Σ_b m_b (2 P*_ab/(ρ_a ρ_b)) ∇_a W_ab` (plus the artificial
/// viscosity, unchanged). They differ in the pair pressure `P*_ab`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PressureTerm {
    /// `P*_ab = (P_a + P_b)/2`: the symmetric form (Monaghan 1992). The
    /// default; results bit-identical to releases before the option.
    #[default]
    Standard,
    /// The linearised Riemann star pressure along the pair line with the
    /// low-dissipation limiter of Zhang, Hu & Adams (2017, J. Comput.
    /// Phys. 335:605–620; the limiter is their eq. 11):
    /// `P*_ab = P̄ + ½ β ρ̄ ΔU`, with `P̄`, `ρ̄` the pair's arithmetic
    /// means, the jump of the normal velocity along `e = (r_b − r_a)/r`,
    /// `ΔU = U_L − U_R = −v_ab·r_ab/r` (positive when the pair closes),
    /// and `β = min(η max(ΔU, 0), c̄)`. The dissipation acts in
    /// compression only, grows as `½ η ρ̄ ΔU²` (a quadratic,
    /// von Neumann–Richtmyer-like pressure) and is capped at the acoustic
    /// impedance `½ ρ̄ c̄ ΔU`: it damps the acoustic waves a pressure jump
    /// sends (impacts) and leaves slow, smooth flow almost untouched; a
    /// fluid at rest sees no change. `ΔU` is regularised as
    /// `−v_ab·r_ab r/(r² + 0.01 h²)` (as in the artificial viscosity), and
    /// `c̄` is the smallest reference sound speed of the scene's phases
    /// (the same for one fluid; the cap is reached only at approach speeds
    /// above `c̄/η`). The term acts between fluid particles only: a wall
    /// pair's line is slanted to the wall, and the term would drag fluid
    /// that slides along it (the paper's wall pairs take the velocity
    /// normal to the wall instead); wall pairs keep the standard term. The
    /// density equation is unchanged (δ-SPH, when on, plays the part of
    /// the paper's velocity dissipation).
    Riemann {
        /// The limiter's coefficient η (3 in the paper), > 0: larger
        /// values reach the full Riemann dissipation `β = c̄` at smaller
        /// approach speeds.
        eta: f64,
    },
}

impl PressureTerm {
    /// The paper's limiter coefficient η = 3.
    pub const PAPER_ETA: f64 = 3.0;

    /// The Riemann term with the paper's η = 3.
    pub fn riemann() -> Self {
        Self::Riemann {
            eta: Self::PAPER_ETA,
        }
    }
}

impl LeavePolicy {
    /// The default limit of [`Remove`](Self::Remove): 1 % of a phase's mass.
    pub const DEFAULT_LIMIT: f64 = 0.01;

    /// Parses `stop` or `remove` (with the default limit).
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "stop" => Some(Self::Stop),
            "remove" => Some(Self::default()),
            _ => None,
        }
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Stop => "stop",
            Self::Remove { .. } => "remove",
        }
    }
}
// ---- Damping zone (issue 35, item 3) ----

/// A damping zone at the end of a flume (`solver/damping.rs`): the fluid's
/// velocities are relaxed towards zero after each step,
/// `v ← v exp(−σ(s) Δt)`, with `s` the coordinate along `axis` and
///
/// ```text
/// σ(s) = rate · q²,   q = clamp((s − start)/(end − start), 0, 1)
/// ```
///
/// so the relaxation rises smoothly from nothing at `start` to `rate`
/// (1/s) at `end` and stays there beyond it; `end < start` damps towards
/// the lower side. A wave entering the zone loses its energy over the ramp
/// instead of reflecting from the flume's end wall. The exponential keeps
/// the relaxation the same whatever the time step, and never reverses a
/// velocity. Off (`None`) by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingZone {
    /// The axis the zone runs along (0 = x, 1 = y, 2 = z).
    pub axis: usize,
    /// Where the relaxation begins (m).
    pub start: f64,
    /// Where it reaches its full rate (m).
    pub end: f64,
    /// The full relaxation rate `σ_max` (1/s).
    pub rate: f64,
}

impl DampingZone {
    /// The relaxation rate σ (1/s) at the coordinate `s` (m).
    #[inline(always)]
    pub fn rate_at(&self, s: f64) -> f64 {
        let q = ((s - self.start) / (self.end - self.start)).clamp(0.0, 1.0);
        self.rate * q * q
    }

    fn validate(&self) -> Result<(), SolverError> {
        for (name, v) in [("damping.start", self.start), ("damping.end", self.end)] {
            if !v.is_finite() {
                return Err(bad(name, "finite (m)", v));
            }
        }
        if self.end == self.start {
            return Err(bad(
                "damping.end",
                "different from damping.start (m)",
                self.end,
            ));
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return Err(bad("damping.rate", "finite and > 0 (1/s)", self.rate));
        }
        if self.axis > 2 {
            return Err(bad("damping.axis", "0, 1 or 2", self.axis as f64));
        }
        Ok(())
    }
}

// ---- Particle shifting (issue 39, item 2) ----

/// Fickian particle shifting (`solver/shifting_pass.rs`): after each step
/// every fluid particle moves by `δr = −D ∇C` down the gradient of its
/// particle concentration, with the coefficient of Skillen et al. (2013)
/// `D = A h |u| Δt`, and its density and velocity are carried to first
/// order. Only the tangential part is kept near a free surface or an
/// interface between phases, none at an isolated particle, and `|δr|` is
/// capped at `max_shift Δx`. Off (`None`) by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// `A` in `D = A h |u| Δt` (2, as DualSPHysics; Skillen et al. use
    /// 1–6). In (0, 6].
    pub coefficient: f64,
    /// The largest shift of one step, a fraction of Δx (0.1). In (0, 0.25].
    pub max_shift: f64,
    /// The smallest eigenvalue λ of the first-moment matrix below which a
    /// particle is at a free surface or an interface (0.55; about 0.5 at a
    /// flat surface, 1 inside). In [0.4, 0.9].
    pub surface_threshold: f64,
    /// The speed in `D = A h |u| Δt` ([`ShiftingSpeed::Local`]).
    pub speed: ShiftingSpeed,
}

/// The speed in Fickian shifting's coefficient `D = A h U Δt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShiftingSpeed {
    /// `U = |u_i|`, the particle's own speed (Skillen et al. 2013): fluid
    /// at rest is left at rest, and so are stagnation points.
    #[default]
    Local,
    /// `U = max_j |u_j|`, the largest fluid speed of the state (δ+-SPH,
    /// Sun et al. 2017: `D = CFL · Ma · (2h)²` is `4 h U_max Δt` at the
    /// acoustic time step, i.e. `A = 4`): every particle is shifted,
    /// stagnation points included, where a lattice breaks up first (the
    /// saddle points of the Taylor–Green vortex).
    Largest,
}

impl ShiftingSpeed {
    /// Parses `local` or `largest`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "local" => Some(Self::Local),
            "largest" => Some(Self::Largest),
            _ => None,
        }
    }
}

impl Shifting {
    /// `A` = 2, a cap of 0.1 Δx, λ_surface = 0.55.
    pub const DEFAULT: Self = Self {
        coefficient: 2.0,
        max_shift: 0.1,
        surface_threshold: 0.55,
        speed: ShiftingSpeed::Local,
    };

    /// Checks the coefficients; names the first bad one.
    pub fn validate(&self) -> Result<(), SolverError> {
        if !(self.coefficient.is_finite() && self.coefficient > 0.0 && self.coefficient <= 6.0) {
            return Err(bad("shifting.coefficient", "in (0, 6]", self.coefficient));
        }
        if !(self.max_shift.is_finite() && self.max_shift > 0.0 && self.max_shift <= 0.25) {
            return Err(bad(
                "shifting.max_shift",
                "in (0, 0.25] (a fraction of the particle spacing)",
                self.max_shift,
            ));
        }
        if !(self.surface_threshold.is_finite() && (0.4..=0.9).contains(&self.surface_threshold)) {
            return Err(bad(
                "shifting.surface_threshold",
                "in [0.4, 0.9]",
                self.surface_threshold,
            ));
        }
        Ok(())
    }
}

impl Default for Shifting {
    fn default() -> Self {
        Self::DEFAULT
    }
}

// ---- end of particle shifting ----

// ---- δ-SPH's hydrostatic density (issue 39, item 1) ----

/// The hydrostatic density difference that the δ-SPH term of Fourtakas et
/// al. (2019) removes from `ρ_b − ρ_a` before diffusing it: the pair term is
/// `−2 δ h c0 (ρ_b − ρ_a − s_ab g (z_a − z_b)) F_ab` with `s_ab` one of:
///
/// * [`Linear`](Self::Linear): `s = ρ0/c0²`, the gradient linearised at
///   the rest state, as Fourtakas et al. write it (the DualSPHysics
///   presets keep it).
/// * [`Local`](Self::Local) (the default): the fluid's own hydrostatic gradient
///   `dρ/dz = −ρ g/c(ρ)²` at the pair, `s_ab = ½ (s_a + s_b)` with
///   `s = ρ/c(ρ)²` from the equation of state, evaluated as
///   `s_a + ½ s'_a (ρ_b − ρ_a)` (second order in `ρ_b − ρ_a`; `s` and
///   `s'` from [`Eos::compressibility`](sph_eos::Eos::compressibility)).
///
/// The linearised form is `(ρ/ρ0)^(γ−2)` too steep for the Tait fluid
/// (`s/s0 = (ρ0/ρ)^(γ−2)`, 5 % at 1 % compression with γ = 7): in a tank at
/// rest its residual diffuses density downward and lifts the floor
/// pressure (+0.36 % at 0.5 s and +0.68 % at 2 s, 20 over the depth with
/// c0 = 10 sqrt(gH), `docs/accuracy.md`). The pair term costs the same in
/// both; the local form adds one pass over the fluid particles per force
/// evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiffusionHydrostatic {
    /// `s = ρ0/c0²` per phase.
    Linear,
    /// `s = ρ/c(ρ)²` per particle, from the equation of state.
    #[default]
    Local,
}

impl DiffusionHydrostatic {
    /// Parses `linear` or `local`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "linear" => Some(Self::Linear),
            "local" => Some(Self::Local),
            _ => None,
        }
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Local => "local",
        }
    }
}

// ---- end of δ-SPH's hydrostatic density ----
// ---- Kernel-gradient correction (issue 39, item 3) ----

/// The kernel-gradient correction of the pressure term (Bonet & Lok 1999,
/// Comput. Methods Appl. Mech. Engrg. 180:97–115; `gradient_correction.rs`):
/// each fluid particle's first-moment matrix
/// `M_a = Σ_b V_b (x_b − x_a) ⊗ ∇_a W_ab` (fluid of every phase and walls)
/// gives `L_a = M_a⁻¹`, and the pressure term of a pair reads
/// `½ (L_a + L_b) ∇_a W_ab` instead of `∇_a W_ab` (`L_a` alone against a
/// wall). Where `M_a` is ill-conditioned (a free surface, spray) `L_a`
/// blends to the identity over the smallest eigenvalue `λ_a` of `M_a`:
/// `L_a = I + s (M_a⁻¹ − I)`, `s = t² (3 − 2t)`,
/// `t = (λ_a − lambda_identity)/(lambda_full − lambda_identity)` clamped to
/// [0, 1]. Off (`None`) by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientCorrection {
    /// At and below this `λ` the particle keeps the uncorrected gradient
    /// (`L = I`). In [0, 1).
    pub lambda_identity: f64,
    /// At and above this `λ` the particle takes the whole correction
    /// (`L = M⁻¹`). In (`lambda_identity`, 1].
    pub lambda_full: f64,
}

impl GradientCorrection {
    /// Identity at and below λ = 0.55 (the shifting pass's free-surface
    /// threshold), the whole correction from λ = 0.85.
    pub const DEFAULT: Self = Self {
        lambda_identity: 0.55,
        lambda_full: 0.85,
    };

    /// Checks the thresholds; names the first bad one.
    pub fn validate(&self) -> Result<(), SolverError> {
        let lo = self.lambda_identity;
        if !(lo.is_finite() && (0.0..1.0).contains(&lo)) {
            return Err(bad("gradient_correction.lambda_identity", "in [0, 1)", lo));
        }
        let hi = self.lambda_full;
        if !(hi.is_finite() && hi > lo && hi <= 1.0) {
            return Err(bad(
                "gradient_correction.lambda_full",
                "in (lambda_identity, 1]",
                hi,
            ));
        }
        Ok(())
    }
}

impl Default for GradientCorrection {
    fn default() -> Self {
        Self::DEFAULT
    }
}

// ---- end of kernel-gradient correction ----

/// Numerical options of the solver. Physical parameters live in the
/// materials; this holds what is numerics.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverConfig {
    /// Time integration scheme.
    pub integrator: Integrator,
    /// Courant number for the force and acoustic limits (0.2).
    pub cfl: f64,
    /// Monaghan artificial viscosity coefficient α (0 disables).
    pub artificial_viscosity: f64,
    /// δ-SPH density diffusion coefficient δ (Molteni & Colagrossi 2009, with
    /// the hydrostatic correction of Fourtakas et al. 2019), applied between
    /// fluid particles of the same phase; `None` disables.
    pub density_diffusion: Option<f64>,
    /// XSPH velocity-smoothing coefficient ε for the position update
    /// (within a phase); `None` disables.
    pub xsph: Option<f64>,
    /// Fixed time step (s) instead of the adaptive one.
    pub fixed_dt: Option<f64>,
    /// Upper bound on the adaptive time step (s).
    pub max_dt: Option<f64>,
    /// Smallest admissible adaptive time step (s): below it the run stops.
    pub min_dt: f64,
    /// Reorder particles by cell every this many steps (0 never).
    pub reorder_interval: usize,
    /// Worker threads (`None`: rayon's global pool).
    pub threads: Option<usize>,
    /// A density outside `[lo, hi]·ρ0` stops the run as unstable.
    pub density_limits: (f64, f64),
    /// A particle counts for the front and height gauges only with at least
    /// this many neighbours (itself excluded), so lone spray is ignored.
    pub gauge_min_neighbours: usize,
    /// Boundary model of the walls.
    pub boundary: BoundaryModel,
    /// The memory the solver may hold ([`MemoryLimit::default`], the
    /// memory available unless changed): [`Solver::new`](crate::Solver::new) estimates its storage
    /// before allocating it and refuses a scene above the limit.
    pub memory_limit: MemoryLimit,
    /// How the laminar viscous term is advanced in time.
    pub viscous_step: ViscousStep,
    /// The discrete form of the laminar viscous term.
    pub viscous_form: ViscousForm,
    /// The arithmetic of the pair sweep ([`Precision::F64`] by default).
    pub precision: Precision,
    /// The order inside a cell at a reorder ([`CellOrder::Storage`] by
    /// default).
    pub cell_order: CellOrder,
    /// Cell layers per band of the parallel pair passes: `Some(2)` (two
    /// colours), `Some(1)` (three colours: more, smaller bands, for flows
    /// that span few layers), or `None` for the default of the dimension
    /// ([`SolverConfig::band_layers_for`]). The bands set the order of the
    /// sums, so the choice changes results in their last bits, never with
    /// the thread count.
    pub band_layers: Option<usize>,

    // --- Particles that leave the domain ---
    /// What a fluid particle that leaves the domain does to the run
    /// ([`LeavePolicy::default`]: removed and counted, up to 1 % of a
    /// phase's mass).
    pub leave_domain: LeavePolicy,
    // ---- Particle shifting (issue 39, item 2) ----
    /// Fickian particle shifting after each step ([`Shifting`]); `None`
    /// (the default) skips its pass.
    pub shifting: Option<Shifting>,
    // --- Impact pressures (issue 39, item 3) ---
    /// The pressure term of the momentum equation
    /// ([`PressureTerm::Standard`] by default; the Riemann term costs
    /// nothing when off: the pair loop is specialised once per sweep).
    pub pressure_term: PressureTerm,
    // --- δ-SPH's hydrostatic density (issue 39, item 1) ---
    /// The hydrostatic part the δ-SPH term removes
    /// ([`DiffusionHydrostatic::Local`] by default).
    pub diffusion_hydrostatic: DiffusionHydrostatic,
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// The kernel-gradient correction of the pressure term
    /// ([`GradientCorrection`]); `None` (the default) skips its pass and
    /// runs the uncorrected pair loop.
    pub gradient_correction: Option<GradientCorrection>,
    // --- The time step's flow-speed floor (issue 39, Verlet) ---
    /// With `Some(k)`, the acoustic limit of the time step uses
    /// max(c0, k |v|max) over the fluid instead of c0, as DualSPHysics'
    /// `DtVariable` does with k = 10: Δt = CFL h/(max(c0, k |v|max) + μ_max)
    /// (docs/long_runs.md, "Verlet"). `None` (the default) skips it.
    pub time_step_speed_factor: Option<f64>,
    // --- Damping zone (issue 35) ---
    /// A zone where the fluid's velocities are relaxed towards zero
    /// ([`DampingZone`]), so that waves leave a flume instead of
    /// reflecting; `None` (the default) skips its pass.
    pub damping: Option<DampingZone>,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            integrator: Integrator::Symplectic,
            cfl: 0.2,
            artificial_viscosity: 0.01,
            density_diffusion: None,
            xsph: None,
            fixed_dt: None,
            max_dt: None,
            min_dt: 1e-10,
            reorder_interval: 20,
            threads: None,
            density_limits: (0.5, 2.0),
            gauge_min_neighbours: 4,
            boundary: BoundaryModel::Dbc,
            memory_limit: MemoryLimit::default(),
            viscous_step: ViscousStep::Explicit,
            viscous_form: ViscousForm::Morris,
            precision: Precision::F64,
            cell_order: CellOrder::Storage,
            band_layers: None,
            leave_domain: LeavePolicy::default(),
            shifting: None,
            pressure_term: PressureTerm::Standard,
            diffusion_hydrostatic: DiffusionHydrostatic::Local,
            gradient_correction: None,
            time_step_speed_factor: None,
            damping: None,
        }
    }
}

/// The most worker threads a pool may have. Each thread reserves its own
/// stack (2 MiB by default), and a thread that cannot get one aborts the
/// process instead of returning an error, so an absurd count is refused
/// up front.
pub const MAX_THREADS: usize = 1024;
// The message of `validate` names the bound.
const _: () = assert!(MAX_THREADS == 1024);

fn bad(name: &'static str, requirement: &'static str, value: f64) -> SolverError {
    SolverError::InvalidConfig {
        name,
        requirement,
        value,
    }
}

/// Below this many cell layers of fluid along the bands' axis at the start,
/// the parallel pair passes cut one-layer bands in three colours instead of
/// two-layer bands in two: two-layer bands would give each colour fewer than
/// 16 bands, too few to share evenly between threads once the flow spreads
/// into a shallow layer. Measured side by side (`sph compare … --b
/// solver.band_layers=…`, 2 threads, whole runs): `dam_break_bed` (27
/// layers) 0.98× the wall time with one-layer bands (bands 93–97 % busy in
/// every tenth, against 82–89 % late), the 3-D `CaseDambreak` (19)
/// 0.95–0.98× (parallel efficiency 0.908 against 0.876), and the
/// DualSPHysics 2-D preset (141) 1.00× (its blocks 1.06× in the median),
/// which keeps two. On one thread one-layer bands cost 2 % more.
pub const FEW_LAYERS: usize = 64;

impl SolverConfig {
    /// The band layers of a solver whose fluid spans `fluid_layers` cell
    /// layers along the bands' axis at the start: the set
    /// [`band_layers`](Self::band_layers), else one layer (three colours)
    /// below [`FEW_LAYERS`] and two above.
    pub fn band_layers_for(&self, fluid_layers: usize) -> usize {
        self.band_layers
            .unwrap_or(if fluid_layers < FEW_LAYERS { 1 } else { 2 })
    }

    /// Checks every option; names the first bad one.
    pub fn validate(&self) -> Result<(), SolverError> {
        if let LeavePolicy::Remove {
            max_removed_fraction: f,
        } = self.leave_domain
        {
            if !(f.is_finite() && (0.0..=1.0).contains(&f)) {
                return Err(bad(
                    "removed_mass_limit",
                    "in [0, 1] (a fraction of a phase's initial fluid mass)",
                    f,
                ));
            }
        }
        if let Some(n) = self.band_layers {
            if !(1..=2).contains(&n) {
                return Err(bad("band_layers", "1 or 2", n as f64));
            }
        }
        if !(self.cfl.is_finite() && self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(bad("cfl", "in (0, 1]", self.cfl));
        }
        if !(self.artificial_viscosity.is_finite() && self.artificial_viscosity >= 0.0) {
            return Err(bad(
                "artificial_viscosity",
                "finite and >= 0",
                self.artificial_viscosity,
            ));
        }
        if let Some(d) = self.density_diffusion {
            if !(d.is_finite() && d >= 0.0) {
                return Err(bad("density_diffusion", "finite and >= 0", d));
            }
        }
        if let Some(e) = self.xsph {
            if !(e.is_finite() && (0.0..=1.0).contains(&e)) {
                return Err(bad("xsph", "in [0, 1]", e));
            }
        }
        if let Some(dt) = self.fixed_dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(bad("fixed_dt", "finite and > 0 s", dt));
            }
        }
        if let Some(dt) = self.max_dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(bad("max_dt", "finite and > 0 s", dt));
            }
        }
        if !(self.min_dt.is_finite() && self.min_dt >= 0.0) {
            return Err(bad("min_dt", "finite and >= 0 s", self.min_dt));
        }
        if let Integrator::Verlet { euler_interval } = self.integrator {
            if euler_interval == 0 {
                return Err(bad("euler_interval", ">= 1 step", 0.0));
            }
        }
        if let ViscousStep::Implicit {
            tolerance,
            max_iterations,
        } = self.viscous_step
        {
            if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
                return Err(bad("viscous_step.tolerance", "in (0, 1)", tolerance));
            }
            if max_iterations == 0 {
                return Err(bad("viscous_step.max_iterations", ">= 1", 0.0));
            }
            if self.integrator != Integrator::Symplectic {
                return Err(bad(
                    "viscous_step",
                    "explicit under the Verlet integrator (the implicit step needs Symplectic)",
                    f64::NAN,
                ));
            }
        }
        if self.viscous_form == ViscousForm::FullStress
            && self.viscous_step == ViscousStep::Explicit
        {
            return Err(bad(
                "viscous_form",
                "Morris under the explicit viscous step (the full-stress form needs viscous_step = implicit)",
                f64::NAN,
            ));
        }
        if let Some(t) = self.threads {
            if t == 0 || t > MAX_THREADS {
                return Err(bad("threads", "in 1..=1024 (MAX_THREADS)", t as f64));
            }
        }
        if let Some(sh) = &self.shifting {
            sh.validate()?;
        }
        if let Some(z) = &self.damping {
            z.validate()?;
        }
        if let Some(k) = self.time_step_speed_factor {
            if !(k.is_finite() && k > 0.0) {
                return Err(bad("time_step_speed_factor", "finite and > 0", k));
            }
        }
        if let PressureTerm::Riemann { eta } = self.pressure_term {
            if !(eta.is_finite() && eta > 0.0) {
                return Err(bad("pressure_term.eta", "finite and > 0", eta));
            }
        }
        if let Some(gc) = &self.gradient_correction {
            gc.validate()?;
        }
        let (lo, hi) = self.density_limits;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < 1.0 && hi > 1.0) {
            return Err(bad(
                "density_limits",
                "0 < lo < 1 < hi",
                if lo > 0.0 && lo < 1.0 { hi } else { lo },
            ));
        }
        Ok(())
    }
}
