//! What a distributed run needs from its message layer, and the one-process layer.

/// An element-wise reduction across ranks ([`Communicator::all_reduce`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduce {
    /// The sum (rounded in the layer's order: exact for counts below 2^53).
    Sum,
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
}

impl Reduce {
    /// Combines two values.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Reduce::Sum => a + b,
            Reduce::Max => a.max(b),
            Reduce::Min => a.min(b),
        }
    }
}

/// The messages of a distributed run: ranks `0..size`, element-wise reductions, a
/// point-to-point exchange between neighbours and a gather on rank 0. Every value
/// travels as `f64`, which holds an `f32` or `f64` field and an index below 2^53 exactly.
///
/// Every method is collective: each rank calls it, in the same order (the exchange:
/// each rank with the peers it names, which name it back). Implementations:
/// [`SingleProcess`], [`ThreadRanks`](crate::distributed::ThreadRanks) (ranks as
/// threads of one process) and, with the `mpi` feature, `MpiComm` (MPI, one rank per
/// process).
///
/// ```
/// use sph_acoustics::distributed::{Communicator, Reduce, ThreadRanks};
///
/// // Three ranks in one process: each adds its rank, and sends it to the next one.
/// let results = ThreadRanks::run(3, |comm| {
///     let mut total = [comm.rank() as f64];
///     comm.all_reduce(&mut total, Reduce::Sum);
///     let (next, previous) = ((comm.rank() + 1) % 3, (comm.rank() + 2) % 3);
///     let mine = [comm.rank() as f64];
///     let mut received = [0.0];
///     comm.exchange(&mine, &[(next, 0..1)], &mut received, &[(previous, 0..1)]);
///     (total[0], received[0])
/// })
/// .unwrap();
/// assert_eq!(results, vec![(3.0, 2.0), (3.0, 0.0), (3.0, 1.0)]);
/// ```
pub trait Communicator: Sync {
    /// This rank, `0..size()`.
    fn rank(&self) -> usize;

    /// The number of ranks.
    fn size(&self) -> usize;

    /// Replaces every entry of `values` by its reduction over all ranks (every rank
    /// passes the same length and gets the same result).
    fn all_reduce(&self, values: &mut [f64], op: Reduce);

    /// Sends `send[range]` to each `(rank, range)` of `sends` and receives into
    /// `receive[range]` from each `(rank, range)` of `receives`, at most one message each
    /// way per peer; a peer's message must have exactly the length of its range here.
    /// The sends do not wait for the receives to be posted (non-blocking under MPI).
    fn exchange(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
    );

    /// [`exchange`](Self::exchange), running `work` while the messages travel: the
    /// sends and receives are posted, `work` runs, and then the exchange waits for its
    /// messages. `work` must not need what is received, and must not use this
    /// communicator (on [`ThreadRanks`](crate::distributed::ThreadRanks) its messages
    /// would be taken for the exchange's); under MPI a panic in `work` aborts the
    /// process, since requests are still open. The default runs `work` after a plain
    /// exchange (no overlap); `ThreadRanks` and `MpiComm` overlap.
    fn exchange_while(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
        work: &mut dyn FnMut(),
    ) {
        self.exchange(send, sends, receive, receives);
        work();
    }

    /// Every rank's `values` (of any length) on rank 0, in rank order; `None` on the
    /// other ranks.
    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>>;
}

/// One process, one rank: reductions return their input, and there is no peer to
/// exchange with.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SingleProcess;

impl Communicator for SingleProcess {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn all_reduce(&self, _values: &mut [f64], _op: Reduce) {}

    /// # Panics
    /// If a peer is named: there is none.
    fn exchange(
        &self,
        _send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        _receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
    ) {
        assert!(
            sends.is_empty() && receives.is_empty(),
            "a single process has no peer"
        );
    }

    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>> {
        Some(vec![values.to_vec()])
    }
}

/// A borrowed communicator is one too (the ranks of [`ThreadRanks`](super::ThreadRanks)
/// lend theirs).
impl<C: Communicator + ?Sized> Communicator for &C {
    fn rank(&self) -> usize {
        (**self).rank()
    }

    fn size(&self) -> usize {
        (**self).size()
    }

    fn all_reduce(&self, values: &mut [f64], op: Reduce) {
        (**self).all_reduce(values, op)
    }

    fn exchange(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
    ) {
        (**self).exchange(send, sends, receive, receives)
    }

    fn exchange_while(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
        work: &mut dyn FnMut(),
    ) {
        (**self).exchange_while(send, sends, receive, receives, work)
    }

    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>> {
        (**self).gather(values)
    }
}
