//! The crate's error type.
//!
//! Every fallible operation returns [`Result<T>`](crate::Result). Variants carry structured
//! fields (names, values, limits, where a run failed) so that callers can react to them
//! without parsing messages. Values are reported as `f64` whatever the scalar type.

use thiserror::Error as ThisError;

/// A number in a message: as written (`0.35`, `1200`) between 1e-4 and 1e6 and zero,
/// in scientific notation (`1e308`, `3.2e-9`) beyond, so that no message prints a
/// 300-digit decimal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number(pub f64);

impl core::fmt::Display for Number {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// Everything that can go wrong when building or running a simulation.
#[derive(Debug, Clone, PartialEq, ThisError)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is out of its valid range (non-positive, non-finite, inconsistent).
    #[error("invalid parameter `{name}` = {}: {reason}", Number(*value))]
    InvalidParameter {
        /// Name of the parameter, as in the API (`dx`, `h`, `c0`, ...).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },

    /// Two arrays that must have one entry per particle have different lengths.
    #[error("length mismatch: `{name}` has {found} entries, expected {expected}")]
    LengthMismatch {
        /// Name of the array that does not match.
        name: &'static str,
        /// The expected number of entries.
        expected: usize,
        /// The number found.
        found: usize,
    },

    /// A domain or region that must hold particles holds none.
    #[error("empty domain: {what}")]
    EmptyDomain {
        /// Which region is empty.
        what: &'static str,
    },

    /// The requested time step is above the stability limit of the scheme.
    #[error("time step {} s exceeds the stability limit {} s of the scheme (a smaller dt, or Courant number c0 dt / h, is stable)", Number(*dt), Number(*limit))]
    TimeStepAboveLimit {
        /// The requested time step in seconds.
        dt: f64,
        /// The largest stable time step in seconds.
        limit: f64,
    },

    /// A field became non-finite (NaN or infinite) during a run.
    #[error("non-finite {field} at particle {particle}, step {step}, t = {} s", Number(*time))]
    NonFinite {
        /// Name of the field (`drho`, `u`, `x`).
        field: &'static str,
        /// Index of the first particle found with a non-finite value.
        particle: usize,
        /// Step at which it was detected.
        step: u64,
        /// Simulated time in seconds at which it was detected.
        time: f64,
    },

    /// A field grew beyond the bound the run was given (the scheme is blowing up).
    #[error(
        "unbounded growth of {field} at particle {particle}, step {step}, t = {} s: \
         |value| = {} exceeds the bound {}",
        Number(*time),
        Number(*value),
        Number(*bound)
    )]
    Unbounded {
        /// Name of the field.
        field: &'static str,
        /// Index of the particle with the largest value.
        particle: usize,
        /// Step at which it was detected.
        step: u64,
        /// Simulated time in seconds at which it was detected.
        time: f64,
        /// The magnitude found.
        value: f64,
        /// The bound that was exceeded.
        bound: f64,
    },

    /// Two particles (nearly) coincide: closer than
    /// [`OVERLAP_FRACTION`](crate::stability::OVERLAP_FRACTION) times `h`.
    #[error("particles {i} and {j} overlap: {} m apart", Number(*distance))]
    OverlappingParticles {
        /// The first particle.
        i: usize,
        /// The second particle.
        j: usize,
        /// Their distance (m).
        distance: f64,
    },

    /// A scene would hold more lattice points than its limit; refused before allocating.
    #[error("too many particles: the lattice holds {} points, the limit is {limit} (a coarser dx or a smaller domain holds fewer)", Number(*count))]
    TooManyParticles {
        /// Lattice points asked for (a lower bound when the count overflowed).
        count: f64,
        /// The limit in force.
        limit: usize,
    },

    /// A wall passes (nearly) through a lattice particle, which would (nearly) coincide
    /// with its own mirror image.
    #[error(
        "wall {wall} passes {} m from a lattice particle (closer than {} m)",
        Number(*distance),
        Number(*clearance)
    )]
    WallThroughParticle {
        /// Index of the wall, in the order the scene was given them.
        wall: usize,
        /// Signed distance of the particle from the wall (m).
        distance: f64,
        /// The smallest distance allowed (m).
        clearance: f64,
    },

    /// A particle lies in regions of two different media
    /// ([`MediaAcoustics`](crate::MediaAcoustics)).
    #[error("particle {particle} lies in regions of two media ({first} and {second}): media regions must not overlap")]
    OverlappingMedia {
        /// The particle.
        particle: usize,
        /// The medium of the first region holding it.
        first: usize,
        /// The medium of another region holding it.
        second: usize,
    },

    /// A run would take more steps than its limit; refused before the first step.
    #[error("the run needs {} steps (its duration t_end over dt), more than the limit of {limit} (SimulationBuilder::max_steps): a shorter run, or a larger dt or Courant number, needs fewer", Number(*steps))]
    TooManySteps {
        /// Steps the run would need.
        steps: f64,
        /// The limit in force.
        limit: u64,
    },

    /// The neighbour list would be larger than its limit (estimated from a sample of
    /// particles before it is built): `h` too large for the spacing.
    #[error("the kernel support would hold about {} neighbour-list entries, more than the limit of {} (stability::MAX_NEIGHBOR_ENTRIES): h (h/dx) too large for the spacing, or too many particles", Number(*entries), Number(*limit))]
    TooManyNeighbors {
        /// Estimated entries (each pair counted twice, self included).
        entries: f64,
        /// The limit in force.
        limit: f64,
    },

    /// A run would do more work (neighbour-list entries times steps) than its limit;
    /// refused before the first step.
    #[error("the run needs {} neighbour-pair steps (neighbour-list entries times steps), more than the limit of {} (SimulationBuilder::max_pair_steps, Simulation::set_max_pair_steps)", Number(*pair_steps), Number(*limit))]
    TooMuchWork {
        /// Neighbour-list entries times the steps the run would need.
        pair_steps: f64,
        /// The limit in force.
        limit: f64,
    },

    /// The equations move particles with their velocity
    /// ([`advects`](crate::AcousticEquations::advects)), but a step of the integrator
    /// neither drifted them ([`drift`](crate::AcousticSystem::drift)) nor reported new
    /// positions ([`positions_changed`](crate::AcousticSystem::positions_changed)).
    #[error(
        "step {step}: the integrator did not move the particles, but the equations advect \
         them (call AcousticSystem::drift, or positions_changed after moving them)"
    )]
    IntegratorIgnoresAdvection {
        /// The step that did not move the particles.
        step: u64,
    },

    /// A distributed run cannot be cut into one part a rank
    /// ([`distributed`](crate::distributed)).
    #[error("cannot cut the scene into {ranks} slabs: {reason} (extent {} m along the slab axis, halo width {} m)", Number(*extent), Number(*width))]
    Decomposition {
        /// Ranks asked for.
        ranks: usize,
        /// What is wrong.
        reason: &'static str,
        /// The scene's extent along the slab axis (m).
        extent: f64,
        /// The halo width (m): the kernel support and skin, times the operators' depth.
        width: f64,
    },

    /// Another rank of a distributed run failed; its own error is reported there, and
    /// its message here.
    #[error("rank {rank} failed: {message}")]
    RankFailed {
        /// The lowest rank that failed.
        rank: usize,
        /// Its error's message (at most [`RANK_MESSAGE_BYTES`](crate::distributed::RANK_MESSAGE_BYTES) bytes).
        message: String,
    },

    /// The ranks of a distributed run were given different scenes or settings.
    #[error("the ranks were given different {what}: every rank must build the same scene")]
    MismatchedRanks {
        /// What differs (`particles`, `h`, `dt`, ...).
        what: &'static str,
    },

    /// A rank's part of a distributed scene would need more memory than its limit;
    /// refused before the part is allocated.
    #[error("rank {rank} would need about {} bytes, more than its limit of {} (Distributed::memory_per_rank): more ranks hold smaller parts", Number(*bytes), Number(*limit))]
    RankMemory {
        /// The rank.
        rank: usize,
        /// Its estimated need (bytes).
        bytes: f64,
        /// The limit in force (bytes).
        limit: f64,
    },

    /// A particle of a distributed run moved past the slab next to its own between two
    /// steps, farther than migration to an adjacent rank can follow.
    #[error("a particle moved {} m in one step, beyond the slab next to its own (the halo margin is {} m, Distributed::margin): a smaller dt or fewer ranks", Number(*distance), Number(*margin))]
    LeftHalo {
        /// The largest displacement (m).
        distance: f64,
        /// The margin in force (m).
        margin: f64,
    },

    /// Output (a snapshot file, a folder) could not be written.
    #[error("cannot write {path}: {reason}")]
    Output {
        /// The file or folder.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

impl Error {
    /// Whether this error reports a run that went wrong numerically
    /// ([`NonFinite`](Error::NonFinite) or [`Unbounded`](Error::Unbounded)) rather than
    /// invalid input.
    pub fn is_blow_up(&self) -> bool {
        matches!(self, Error::NonFinite { .. } | Error::Unbounded { .. })
    }
}

/// `Result` with the crate's [`Error`] as the default error type, so that a glob import
/// (`use sph_acoustics::*`) leaves `Result<T, E>` with any other error type usable.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` lies in `range` (NaN does not), refusing it with `reason`.
pub(crate) fn within(
    name: &'static str,
    value: f64,
    range: core::ops::RangeInclusive<f64>,
    reason: &'static str,
) -> Result<()> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            reason: "must be finite",
        })
    }
}
