//! # sph-acoustics
//!
//! Smoothed particle hydrodynamics (SPH) for linear acoustics, after Zhang, Zhang,
//! Ouyang & Li, *SPH Simulation of Acoustic Waves: Effects of Frequency, Sound
//! Pressure, and Particle Spacing* (Math. Probl. Eng. 2015).
//!
//! The solver is assembled from four pluggable parts, each a trait with a default:
//!
//! | trait | default | role |
//! |---|---|---|
//! | [`Kernel`] | [`CubicSpline`] | smoothing kernel `W(r, h)` |
//! | [`NeighborSearch`] | [`AllPairs`] | which particles interact |
//! | [`AcousticEquations`] | [`LinearAcoustics`] | rates of `drho` and `u` (paper's eqs 10-12), as two [`PairEquation`]s |
//! | [`Integrator`] | [`LeapFrog`] | one time step ([`PredictorCorrector`] too) |
//!
//! around [`Particles`] (struct of arrays), a driven [`Source`] ([`PlaneWave`]), the
//! [`Simulation`] driver (observer hook, [`RunStats`]), exact solutions
//! ([`PipeSolution`]) and error norms ([`ErrorNorms`]). Everything is generic over the
//! scalar `T: `[`Real`] (`f32`, `f64`) and the dimension `const D: usize`.
//!
//! Every equation runs on one loop, the [`PairEngine`] ([`engine`]): an equation states
//! its per-particle values, one pair's terms and each row's finish, and gets stored or
//! evaluated gradients, the AVX-512F/AVX2 copies and the `parallel` feature from it,
//! in the crate or outside it ([`PairEquation`] shows a user-defined equation).
//!
//! Boundaries wrap the equations: [`MirrorWalls`] (rigid or soft plane [`Wall`]s by
//! mirror images, no ghost particles; at rest, as pistons or as moving mirrors,
//! [`WallMotion`]) and [`Sponge`] (absorbing [`SpongeLayer`]s). [`MovingMonopole`] is a
//! source moving through the medium; [`fit_tone`] measures a probe signal's frequency.
//! [`Probes`] sample the pressure at arbitrary points; [`GaussianPulse`] and
//! [`SplitSource`] set up pulses and several driven regions; the 1D validation scenes
//! ([`scene::PulseReflection1d`], [`scene::StandingWave1d`], [`scene::Interference1d`])
//! are described in `docs/scenes.md`.
//!
//! [`LatticeScene`] ([`lattice`]) builds scenes in 1D, 2D or 3D on a lattice from
//! [`Region`]s. With the `vtk` feature, `vtk::write_vtk` and `vtk::VtkSeries`
//! write particle snapshots that ParaView opens.
//!
//! [`distributed`] runs one scene over many ranks: give the builder
//! [`SimulationBuilder::distributed`] a communicator (`MpiComm` with the `mpi` feature,
//! [`distributed::ThreadRanks`] for threads) and each rank runs its slab, with the
//! fields of the one-process run.
//!
//! [`stability`] knows each scheme's time-step limit: the builder refuses a `dt` above it
//! ([`Error::TimeStepAboveLimit`]), runs stop on blow-up ([`Error::Unbounded`],
//! [`Error::NonFinite`]); see `docs/stability.md`.
//!
//! ## The paper's base case
//!
//! ```
//! use sph_acoustics::Pipe1d;
//!
//! // Table 1 at a coarser spacing, to keep the doctest fast.
//! let pipe = Pipe1d { dx: 0.1, ..Pipe1d::table1() };
//! let mut sim = pipe.build::<f64>()?;
//! let stats = sim.run(pipe.t_end)?;
//! let errors = pipe.errors(&sim);
//! assert!(errors.eps_wave < 1e-3);
//! println!("eps_wave = {:.3e} in {} steps", errors.eps_wave, stats.steps);
//! # Ok::<(), sph_acoustics::Error>(())
//! ```
//!
//! Units are SI throughout: metres, seconds, pascals, kg/m^D for densities (in 1D, per
//! unit cross-section). See `docs/theory.md` for the equations as implemented.

#![deny(missing_docs)]
#![warn(clippy::all)]

// First: its macro is visible only to the modules declared after it.
#[macro_use]
mod simd;

pub mod analytic;
pub mod boundary;
pub mod distributed;
pub mod engine;
pub mod equations;
pub mod error;
pub mod integrator;
pub mod kernel;
pub mod lattice;
pub mod metrics;
pub mod neighbor;
pub mod particles;
pub mod phase;
pub mod probe;
pub mod scalar;
pub mod scene;
pub mod simulation;
pub mod source;
pub mod stability;
pub mod tone_fit;
pub mod trim;
#[cfg(feature = "vtk")]
pub mod vtk;

pub use analytic::PipeSolution;
pub use boundary::{MirrorWalls, Sponge, SpongeLayer, Wall, WallKind, WallMotion};
pub use engine::{
    evaluate_rates, Continuity, GeometryContext, ImagePartners, Momentum, Pair, PairContext,
    PairEngine, PairEquation, ParticleState, RowContext,
};
pub use equations::{
    AcousticEquations, AdjointCorrectedAcoustics, CorrectedAcoustics, CorrectedSum, HaloFields,
    LinearAcoustics, Linearisation, MediaAcoustics, Medium, Operators,
};
pub use error::{Error, Result};
pub use integrator::{AcousticSystem, Integrator, LeapFrog, PredictorCorrector};
pub use kernel::{
    CubicSpline, FourthOrder, Kernel, LatticeTuned, QuinticSpline, WendlandC2, WendlandC4,
};
pub use lattice::{LatticeScene, Region, SceneParts};
pub use metrics::ErrorNorms;
pub use neighbor::{permuted, spatial_order, GradientStorage, AUTO_STORED_MAX_BYTES};
pub use neighbor::{
    AllPairs, CellList, Domain, NeighborList, NeighborSearch, Open, PairList, PeriodicBox,
};
pub use particles::{FieldsMut, Particles, Role};
pub use phase::UnwrappedPhase;
pub use probe::Probes;
pub use scalar::Real;
pub use scene::{Pipe1d, PipeSimulation};
pub use scene::{PlaneWave2d, WallReflection2d};
pub use simulation::{
    LatticeSimulation, RunStats, Simulation, SimulationBuilder, StepView, DEFAULT_MAX_PAIR_STEPS,
    DEFAULT_MAX_STEPS,
};
pub use source::{
    CylindricalWave, GaussianPulse, MovingMonopole, NoSource, PlaneWave, RampedTone, Source,
    SourcePath, SphericalWave, SplitSource,
};
pub use stability::{GrowthBudget, StabilityCheck, StabilityLimit, Warning};
pub use tone_fit::{fit_tone, ToneFit};
pub use trim::Trim;

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
