//! MPI through the `mpi` crate (rsmpi): one rank per process (feature `mpi`).

use core::ops::Range;

use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::Reduce;

/// The tag of the halo messages.
const HALO_TAG: i32 = 0x5ac;
/// The tag of the gather's messages.
const GATHER_TAG: i32 = 0x5ad;

/// MPI's world communicator as a [`Communicator`]: start MPI once per process with
/// `mpi::initialize()` and keep the `Universe` it returns alive while this is used
/// (MPI is finalised when it is dropped).
///
/// The halo exchange posts every receive and send at once (non-blocking), runs the
/// work given to [`exchange_while`](super::Communicator::exchange_while) meanwhile, and
/// waits for all of them; reductions are `MPI_Allreduce`.
///
/// ```no_run
/// use sph_acoustics::distributed::{Communicator as _, MpiComm};
///
/// let universe = mpi::initialize().expect("MPI starts once per process");
/// let comm = MpiComm::world(&universe);
/// println!("rank {} of {}", comm.rank(), comm.size());
/// ```
#[derive(Debug, Clone, Copy)]
pub struct MpiComm {
    rank: usize,
    size: usize,
}

impl MpiComm {
    /// The world communicator of the running MPI universe.
    pub fn world(universe: &mpi::environment::Universe) -> Self {
        let world = universe.world();
        Self {
            rank: world.rank() as usize,
            size: world.size() as usize,
        }
    }

    fn comm(&self) -> SimpleCommunicator {
        SimpleCommunicator::world()
    }
}

impl super::Communicator for MpiComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn all_reduce(&self, values: &mut [f64], op: Reduce) {
        let send = values.to_vec();
        let op = match op {
            Reduce::Sum => SystemOperation::sum(),
            Reduce::Max => SystemOperation::max(),
            Reduce::Min => SystemOperation::min(),
        };
        self.comm().all_reduce_into(&send[..], values, op);
    }

    fn exchange(
        &self,
        send: &[f64],
        sends: &[(usize, Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, Range<usize>)],
    ) {
        self.exchange_while(send, sends, receive, receives, &mut || {});
    }

    /// Posts every receive and send, runs `work`, then waits for all of them.
    fn exchange_while(
        &self,
        send: &[f64],
        sends: &[(usize, Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, Range<usize>)],
        work: &mut dyn FnMut(),
    ) {
        let world = self.comm();
        mpi::request::multiple_scope(sends.len() + receives.len(), |scope, requests| {
            // Disjoint receive windows, in the order of `receives` (ascending, contiguous).
            let mut rest = receive;
            let mut at = 0;
            for (from, range) in receives {
                let (_, tail) = core::mem::take(&mut rest).split_at_mut(range.start - at);
                let (window, tail) = tail.split_at_mut(range.len());
                rest = tail;
                at = range.end;
                requests.add(
                    world
                        .process_at_rank(*from as i32)
                        .immediate_receive_into_with_tag(scope, window, HALO_TAG),
                );
            }
            for (to, range) in sends {
                requests.add(world.process_at_rank(*to as i32).immediate_send_with_tag(
                    scope,
                    &send[range.clone()],
                    HALO_TAG,
                ));
            }
            // The statuses of the finished requests (the collection's own storage is
            // reserved by `multiple_scope`).
            let mut done = Vec::with_capacity(sends.len() + receives.len());
            work();
            requests.wait_all(&mut done);
        });
    }

    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>> {
        let world = self.comm();
        if self.rank == 0 {
            let mut all = vec![values.to_vec()];
            for from in 1..self.size {
                let (part, _) = world
                    .process_at_rank(from as i32)
                    .receive_vec_with_tag::<f64>(GATHER_TAG);
                all.push(part);
            }
            Some(all)
        } else {
            world.process_at_rank(0).send_with_tag(values, GATHER_TAG);
            None
        }
    }
}
