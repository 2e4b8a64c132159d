//! Distributed runs: one scene over many ranks (processes under MPI, or threads).
//!
//! Give a [`Distributed`] domain to the
//! [`SimulationBuilder`](crate::SimulationBuilder) on every rank, with the same scene:
//! the build cuts the scene into slabs balanced by particle count, keeps this rank's
//! slab and a halo of its neighbours' particles, and the run exchanges the fields each
//! rate evaluation reads of the halo before it, hands moving particles to the rank
//! whose slab holds them, and agrees on every decision (the time step's check,
//! blow-up, the observer's stop). The owned fields are bitwise those of the
//! one-process run; with [`Distributed::overlap`] the pairs that need no halo particle
//! are summed while the halo travels, within round-off of it. The
//! [`Simulation`](crate::Simulation) API is
//! the same; [`Simulation::owns`](crate::Simulation::owns) says which of a rank's
//! particles are its own, and [`RunStats`](crate::RunStats) counts over all ranks.
//!
//! The message layer is a [`Communicator`]: [`ThreadRanks`] (threads of one process,
//! for tests and trials), [`SingleProcess`], and with the `mpi` feature `MpiComm`
//! (one rank per MPI process, through the `mpi` crate). See `docs/distributed.md`.
//!
//! Every error of a distributed build or run is returned on every rank: the failing
//! rank returns its own, the others [`Error::RankFailed`](crate::Error::RankFailed)
//! with its message; none waits for a rank that has stopped.

mod communicator;
mod domain;
#[cfg(feature = "mpi")]
mod mpi_comm;
pub(crate) mod slabs;
mod thread_ranks;

pub use communicator::{Communicator, Reduce, SingleProcess};
pub(crate) use domain::RankShare;
pub use domain::{Distributed, DEFAULT_MEMORY_PER_RANK};
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use thread_ranks::{ThreadRanks, MAX_THREAD_RANKS};

use crate::error::Result;
use crate::particles::Particles;
use crate::scalar::Real;

/// The longest error message a failing rank passes to the others (bytes).
pub const RANK_MESSAGE_BYTES: usize = 256;

/// What a rank has sent in halo exchanges since its build, and the time they took.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Traffic {
    /// Halo exchanges (one before every rate evaluation).
    pub exchanges: u64,
    /// Messages sent.
    pub messages_sent: u64,
    /// Values sent (each 8 bytes, an `f64`).
    pub values_sent: u64,
    /// Wall time in the exchanges (s): packing, the messages (waiting for the peers
    /// included) and unpacking; not the work done while the messages travel
    /// ([`Distributed::overlap`]).
    pub seconds: f64,
}

impl Traffic {
    /// Bytes sent.
    pub fn bytes_sent(&self) -> u64 {
        8 * self.values_sent
    }
}

/// What the simulation asks of a distributed domain ([`Distributed`] implements it);
/// a [`Domain`](crate::Domain) returns one from
/// [`distribution`](crate::Domain::distribution). Every method but
/// [`rank`](Self::rank), [`ranks`](Self::ranks), [`owned`](Self::owned),
/// [`displacement`](Self::displacement) and [`traffic`](Self::traffic) is collective.
pub trait Distribution<T: Real, const D: usize> {
    /// This rank.
    fn rank(&self) -> usize;

    /// The number of ranks.
    fn ranks(&self) -> usize;

    /// Keeps this rank's part of the whole scene `particles` (whose scene indices are
    /// `original`): the particles it owns and those within `depth` times `reach` (m,
    /// the neighbour-search radius) of them, plus the margin when the particles move
    /// (`moving`: `Some(h)`), in the scene's order, the others' fluid particles as
    /// [`Role::Halo`](crate::Role::Halo). Fails before allocating the part when it
    /// would need more than the memory limit at `bytes_per_particle`.
    fn decompose(
        &mut self,
        particles: &Particles<T, D>,
        original: &[usize],
        reach: T,
        depth: usize,
        moving: Option<T>,
        bytes_per_particle: f64,
    ) -> Result<(Particles<T, D>, Vec<usize>)>;

    /// Whether each local particle is owned by this rank.
    fn owned(&self) -> &[bool];

    /// The rank whose part holds point `x` (m): the one that samples a probe there.
    fn owner_of(&self, x: &[T; D]) -> usize;

    /// Copies the owners' `fields` (and `x` with `positions`) into the halo.
    fn refresh(
        &mut self,
        particles: &mut Particles<T, D>,
        fields: crate::equations::HaloFields,
        positions: bool,
    );

    /// For a share of the scene generated for this rank alone
    /// ([`LatticeScene::parts_on_rank`](crate::LatticeScene::parts_on_rank)): the scene
    /// index of each of its particles, and the whole scene's particle count and
    /// checksum; `None` (the default) when every rank was given the whole scene.
    fn share(&self) -> Option<(&[usize], [f64; 2])> {
        None
    }

    /// Whether the rates evaluate the pairs without a halo particle while the halo
    /// travels ([`refresh_while`](Self::refresh_while)); `false` by default.
    fn overlaps(&self) -> bool {
        false
    }

    /// [`refresh`](Self::refresh), running `work` on the particles (their halo not yet
    /// refreshed) while the messages travel; `work` must not use the communicator
    /// ([`Communicator::exchange_while`]). The default refreshes, then runs `work`.
    fn refresh_while(
        &mut self,
        particles: &mut Particles<T, D>,
        fields: crate::equations::HaloFields,
        positions: bool,
        work: &mut dyn FnMut(&Particles<T, D>),
    ) {
        self.refresh(particles, fields, positions);
        work(particles);
    }

    /// Reduces `values` over the ranks, element-wise.
    fn reduce(&self, values: &mut [f64], op: crate::distributed::Reduce);

    /// Every rank's `values` on rank 0, in rank order; `None` on the others.
    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>>;

    /// `Ok` on every rank when `local` is `Ok` on every rank; otherwise each failing
    /// rank gets its own error and the others
    /// [`Error::RankFailed`](crate::Error::RankFailed) with the lowest failing rank's
    /// message.
    fn agree(&self, local: Result<()>) -> Result<()>;

    /// For moving particles: the largest distance (m) an owned particle has moved since
    /// the cut, and the margin (m); `None` for fixed particles.
    fn displacement(&self, particles: &Particles<T, D>) -> Option<(f64, f64)>;

    /// The halo traffic so far.
    fn traffic(&self) -> Traffic;

    /// Moving particles: gives each particle to the rank whose slab now holds it and
    /// rebuilds the halo from the current positions; returns the new part in the
    /// scene's order, its scene indices (`original` of each particle carried along) and
    /// the `carried` values (`per` a particle, carried along too). Collective.
    fn migrate(
        &mut self,
        particles: &Particles<T, D>,
        original: &[usize],
        carried: &[f64],
        per: usize,
    ) -> Result<(Particles<T, D>, Vec<usize>, Vec<f64>)>;
}
