//! Ranks as threads of one process: a [`Communicator`] over channels, for tests and for
//! trying a decomposition without MPI.

use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Mutex;

use super::{Communicator, Reduce};
use crate::error::{Error, Result};

/// The most ranks [`ThreadRanks::run`] starts.
pub const MAX_THREAD_RANKS: usize = 64;

/// One rank of a group of threads that stand for the ranks of a distributed run
/// ([`run`](Self::run)). Messages between two ranks keep their order (one channel per
/// ordered pair); reductions are done by rank 0 in rank order, so that every rank gets
/// the same bits whatever the threads' timing.
///
/// A rank that panics drops its channels, and a rank waiting on it then panics too
/// ("a peer rank stopped"): [`run`](Self::run) reports the panic, never hangs.
#[derive(Debug)]
pub struct ThreadRanks {
    rank: usize,
    to: Vec<Sender<Vec<f64>>>,
    from: Vec<Mutex<Receiver<Vec<f64>>>>,
}

impl ThreadRanks {
    /// Runs `work` on `ranks` threads, each with its own rank, and returns their results
    /// in rank order. Fails with [`Error::InvalidParameter`] (`ranks`) for 0 or more than
    /// [`MAX_THREAD_RANKS`].
    ///
    /// # Panics
    /// If a rank's `work` panics (after every thread has stopped).
    pub fn run<R: Send>(ranks: usize, work: impl Fn(&ThreadRanks) -> R + Sync) -> Result<Vec<R>> {
        if ranks == 0 || ranks > MAX_THREAD_RANKS {
            return Err(Error::InvalidParameter {
                name: "ranks",
                value: ranks as f64,
                reason: "must be between 1 and MAX_THREAD_RANKS (64)",
            });
        }
        // senders[from][to], receivers[to][from].
        let mut senders: Vec<Vec<Sender<Vec<f64>>>> = (0..ranks).map(|_| Vec::new()).collect();
        let mut receivers: Vec<Vec<Mutex<Receiver<Vec<f64>>>>> =
            (0..ranks).map(|_| Vec::new()).collect();
        for from in senders.iter_mut() {
            for to in receivers.iter_mut() {
                let (sender, receiver) = channel();
                from.push(sender);
                to.push(Mutex::new(receiver));
            }
        }
        let comms: Vec<ThreadRanks> = senders
            .into_iter()
            .zip(receivers)
            .enumerate()
            .map(|(rank, (to, from))| ThreadRanks { rank, to, from })
            .collect();
        let work = &work;
        Ok(std::thread::scope(|scope| {
            let handles: Vec<_> = comms
                .into_iter()
                .map(|comm| scope.spawn(move || work(&comm)))
                .collect();
            let results: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
            results
                .into_iter()
                .map(|r| r.unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
                .collect()
        }))
    }

    fn send(&self, to: usize, values: Vec<f64>) {
        // A stopped peer is found by its receiver side; a send to it is simply lost.
        let _ = self.to[to].send(values);
    }

    fn receive(&self, from: usize) -> Vec<f64> {
        self.from[from]
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .recv()
            .unwrap_or_else(|_| panic!("rank {}: a peer rank ({from}) stopped", self.rank))
    }
}

impl Communicator for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.to.len()
    }

    fn all_reduce(&self, values: &mut [f64], op: Reduce) {
        if self.rank == 0 {
            for from in 1..self.size() {
                let other = self.receive(from);
                assert_eq!(other.len(), values.len(), "reductions of different lengths");
                for (v, o) in values.iter_mut().zip(other) {
                    *v = op.apply(*v, o);
                }
            }
            for to in 1..self.size() {
                self.send(to, values.to_vec());
            }
        } else {
            self.send(0, values.to_vec());
            let result = self.receive(0);
            values.copy_from_slice(&result);
        }
    }

    fn exchange(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
    ) {
        self.exchange_while(send, sends, receive, receives, &mut || {});
    }

    /// Sends, runs `work`, then receives.
    fn exchange_while(
        &self,
        send: &[f64],
        sends: &[(usize, core::ops::Range<usize>)],
        receive: &mut [f64],
        receives: &[(usize, core::ops::Range<usize>)],
        work: &mut dyn FnMut(),
    ) {
        for (to, range) in sends {
            self.send(*to, send[range.clone()].to_vec());
        }
        work();
        for (from, range) in receives {
            let values = self.receive(*from);
            assert_eq!(
                values.len(),
                range.len(),
                "rank {}: a message from rank {from} of another length",
                self.rank
            );
            receive[range.clone()].copy_from_slice(&values);
        }
    }

    fn gather(&self, values: &[f64]) -> Option<Vec<Vec<f64>>> {
        if self.rank == 0 {
            let mut all = vec![values.to_vec()];
            all.extend((1..self.size()).map(|from| self.receive(from)));
            Some(all)
        } else {
            self.send(0, values.to_vec());
            None
        }
    }
}
