//! Numerical stability: limits known before a run, resolution checks, growth detection.
//!
//! - [`amplification`]: each integrator's amplification factor `|G(omega dt)|` on an
//!   undamped oscillator ([`leap_frog_amplification`]: neutral to `omega dt = 2`;
//!   [`predictor_corrector_amplification`]: above one for every `omega dt > 0`), and the
//!   [`GrowthBudget`] that turns an amplifying integrator's growth into a time-step limit.
//!   User integrators provide theirs through
//!   [`Integrator::amplification`](crate::Integrator::amplification).
//! - [`lattice`]: von Neumann analysis on a uniform lattice, [`lattice_spectrum`] and
//!   [`max_stable_dt`]`(kernel, integrator, h, dx, c0, budget)`, for planning.
//! - [`operator`]: [`operator_max_frequency`], the fastest mode of an actual particle set
//!   (what [`SimulationBuilder::build`](crate::SimulationBuilder::build) checks `dt`
//!   against, returning [`Error::TimeStepAboveLimit`](crate::Error::TimeStepAboveLimit)).
//! - [`resolution`]: points per wavelength, neighbours per support and amplitude, with
//!   [`Warning`]s as values.
//!
//! The analysis, the measured limits and the stiff-and-extreme table are in
//! `docs/stability.md`.

pub mod amplification;
pub(crate) mod guard;
pub mod lattice;
pub mod operator;
pub mod resolution;

pub use amplification::{
    leap_frog_amplification, predictor_corrector_amplification, stable_omega_dt, GrowthBudget,
};
pub use guard::{DEFAULT_GROWTH_FACTOR, MAX_NEIGHBOR_ENTRIES, OVERLAP_FRACTION};
pub use lattice::{
    lattice_phase_speed, lattice_spectrum, lattice_symbol, max_stable_dt, LatticeSpectrum,
};
pub use operator::{operator_max_frequency, operator_spectrum, OperatorSpectrum, RESIDUAL_FACTOR};
pub use resolution::{Resolution, Warning};

/// Whether and how the builder checks the time step against the stability limit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StabilityCheck {
    /// Check `dt` against the limit for this growth budget (default: a factor 2 over 1000
    /// steps, [`GrowthBudget::default`]). Skipped, with no limit recorded, for an
    /// integrator whose [`amplification`](crate::Integrator::amplification) is `None`.
    Budget(GrowthBudget),
    /// As `Budget(GrowthBudget::default())`.
    #[default]
    Default,
    /// No check and no limit computed (unless [`dt_fraction`](crate::SimulationBuilder::dt_fraction)
    /// asks for one, which then uses the default budget without refusing anything).
    Off,
}

impl StabilityCheck {
    /// The budget to use, if checking.
    pub fn budget(&self) -> Option<GrowthBudget> {
        match self {
            StabilityCheck::Budget(b) => Some(*b),
            StabilityCheck::Default => Some(GrowthBudget::default()),
            StabilityCheck::Off => None,
        }
    }
}

/// The limit a simulation was built with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityLimit {
    /// Angular frequency of the scene's fastest mode (rad/s) that the limit is computed
    /// from: the upper estimate [`OperatorSpectrum::omega_upper`].
    pub omega_max: f64,
    /// The lower bound found with it (rad/s), [`OperatorSpectrum::omega_max`]: the true
    /// fastest mode lies between the two.
    pub omega_lower: f64,
    /// The integrator's largest `omega dt` within the budget.
    pub omega_dt_max: f64,
    /// The largest stable time step `omega_dt_max / omega_max` (s).
    pub dt_max: f64,
    /// The budget used.
    pub budget: GrowthBudget,
    /// Whether the scene's linearised operator is self-adjoint in the energy inner product
    /// (see [`OperatorSpectrum::self_adjoint`]); when false, `omega_max` comes from power
    /// iteration and the scheme may grow at any time step.
    pub self_adjoint: bool,
    /// Applications of the operator of the estimate this limit is from: one of
    /// [`REFINEMENT`].
    pub iterations: usize,
}

/// Applications of the scene's operator the builder's first estimate uses (each one
/// velocity-rate and one density-rate evaluation, as one leap-frog step; the start vector
/// costs one more velocity rate): about 4 steps' worth at any size. See
/// [`operator_spectrum`] and [`RESIDUAL_FACTOR`].
pub const BUILD_ITERATIONS: usize = 4;

/// The builder's estimates, in applications: the first one settles any `dt` below its
/// upper estimate's limit (2-5% below the true limit) or above its lower bound's; a `dt`
/// between the two, within a few per cent of the true limit, is settled by the next,
/// longer estimate. The last one converges from below and takes
/// `dt_max = (1 - LIMIT_MARGIN) omega_dt_max / omega_lower`.
pub const REFINEMENT: [usize; 3] = [BUILD_ITERATIONS, 20, 100];

/// The margin of the last estimate of [`REFINEMENT`]: Lanczos converges from below
/// (4e-5 relative after 100 iterations on the pipe at dx 0.1), and just above the
/// leap-frog's limit the fastest mode grows fast (`|G| = 1 + 2 sqrt(omega dt - 2)`).
pub const LIMIT_MARGIN: f64 = 2e-4;
