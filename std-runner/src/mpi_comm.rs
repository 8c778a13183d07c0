//! [`Comm`] over MPI (feature `mpi`): one process per rank, one domain each
//! (`parallel::Distributed`). Messages are the `u64` words of `parallel::wire`; the
//! ghosts of a step travel to the neighbour slabs only (point to point, with the counts
//! known from the decomposition), migration and removals in all-gathers.
//!
//! MPI is initialised once per process ([`Mpi::init`]) and finalised when the [`Mpi`]
//! is dropped; the communicators it hands out must not outlive it.

use crate::parallel::{wire, Comm, GhostBatch};
use mpi::collective::SystemOperation;
use mpi::datatype::PartitionMut;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;
use silodem_core::world::RawParticle;
use std::cell::{Cell, RefCell};

/// The MPI environment of this process.
pub struct Mpi {
    universe: mpi::environment::Universe,
}

impl Mpi {
    /// Initialise MPI (once per process).
    pub fn init() -> Result<Mpi, String> {
        mpi::initialize()
            .map(|universe| Mpi { universe })
            .ok_or_else(|| "--mpi: MPI is already initialised in this process".to_string())
    }

    /// This process's rank.
    pub fn rank(&self) -> usize {
        self.universe.world().rank() as usize
    }

    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.universe.world().size() as usize
    }

    /// A [`Comm`] over every rank.
    pub fn comm(&self) -> MpiComm {
        MpiComm {
            world: self.universe.world(),
            bytes: Cell::new(0),
            send: RefCell::new(Vec::new()),
            recv: RefCell::new(Vec::new()),
        }
    }

    /// Every rank's `mine`, in rank order.
    pub fn all_gather_words(&self, mine: Vec<u64>) -> Vec<Vec<u64>> {
        self.comm().all_gather_words(self.rank(), mine)
    }

    /// Wait until every rank is here.
    pub fn barrier(&self) {
        self.universe.world().barrier();
    }

    /// Send `words` to rank `to` (blocking until MPI holds them).
    pub fn send_words(&self, to: usize, words: &[u64]) {
        self.universe
            .world()
            .process_at_rank(to as mpi::Rank)
            .send(words);
    }

    /// The next message from rank `from` (any rank: `None`), and who sent it.
    pub fn receive_words(&self, from: Option<usize>) -> (usize, Vec<u64>) {
        let world = self.universe.world();
        let (words, status) = match from {
            Some(r) => world.process_at_rank(r as mpi::Rank).receive_vec::<u64>(),
            None => world.any_process().receive_vec::<u64>(),
        };
        (status.source_rank() as usize, words)
    }

    /// Stop every rank now with exit status `code` (a rank failed alone: the others
    /// would wait for it forever).
    pub fn abort(&self, code: i32) -> ! {
        self.universe.world().abort(code)
    }
}

/// [`Comm`] over the ranks of `MPI_COMM_WORLD`.
pub struct MpiComm {
    world: SimpleCommunicator,
    /// Bytes sent to other ranks so far.
    bytes: Cell<u64>,
    /// Reused buffers of the ghost exchange.
    send: RefCell<Vec<u64>>,
    recv: RefCell<Vec<u64>>,
}

/// States as the words that travel ([`wire::put_particle`] each).
fn encode(states: &[RawParticle]) -> Vec<u64> {
    let mut words = Vec::with_capacity(states.len() * wire::PARTICLE_WORDS);
    for p in states {
        wire::put_particle(&mut words, p);
    }
    words
}

/// Offsets of consecutive parts of the given sizes.
fn displacements(counts: &[Count]) -> Vec<Count> {
    counts
        .iter()
        .scan(0, |at, &c| {
            let d = *at;
            *at += c;
            Some(d)
        })
        .collect()
}

/// A count of words as MPI's `int`.
fn count(words: usize) -> Count {
    Count::try_from(words).expect("an MPI message of fewer than 2^31 words")
}

impl MpiComm {
    fn sent(&self, words: usize) {
        self.bytes.set(self.bytes.get() + 8 * words as u64);
    }
}

impl Comm for MpiComm {
    fn size(&self) -> usize {
        self.world.size() as usize
    }

    fn any(&self, _rank: usize, flags: u8) -> u8 {
        let mut all = 0u8;
        self.world
            .all_reduce_into(&flags, &mut all, SystemOperation::bitwise_or());
        self.sent(1);
        all
    }

    /// The ghost updates of a step, with the neighbours only: a message to each rank that
    /// has ghosts of this one's particles and from each that owns ghosts here (`expected`
    /// says how many), no collective.
    fn exchange(
        &self,
        rank: usize,
        outgoing: &mut [GhostBatch],
        expected: &[usize],
        incoming: &mut Vec<GhostBatch>,
    ) {
        let n = self.size();
        let mut send = self.send.borrow_mut();
        let mut recv = self.recv.borrow_mut();
        send.clear();
        let mut parts = Vec::with_capacity(n);
        for (to, batch) in outgoing.iter().enumerate() {
            let before = send.len();
            if to != rank {
                for u in &batch.updates {
                    wire::put_ghost(&mut send, u);
                }
            }
            parts.push(before..send.len());
        }
        let sizes: Vec<usize> = (0..n)
            .map(|r| {
                if r == rank {
                    0
                } else {
                    expected.get(r).copied().unwrap_or(0) * wire::GHOST_WORDS
                }
            })
            .collect();
        recv.clear();
        recv.resize(sizes.iter().sum(), 0);
        mpi::request::scope(|scope| {
            let mut receives = Vec::new();
            let mut rest: &mut [u64] = &mut recv[..];
            for (r, &size) in sizes.iter().enumerate() {
                let (mine, tail) = std::mem::take(&mut rest).split_at_mut(size);
                rest = tail;
                if size > 0 {
                    let from = self.world.process_at_rank(r as mpi::Rank);
                    receives.push(from.immediate_receive_into(scope, mine));
                }
            }
            let mut sends = Vec::new();
            for (to, part) in parts.iter().enumerate() {
                if !part.is_empty() {
                    let dest = self.world.process_at_rank(to as mpi::Rank);
                    sends.push(dest.immediate_send(scope, &send[part.clone()]));
                }
            }
            for r in receives {
                r.wait();
            }
            for s in sends {
                s.wait();
            }
        });
        self.sent(send.len());
        incoming.clear();
        let mut at = 0;
        for size in sizes {
            if size > 0 {
                let mut batch = GhostBatch::default();
                wire::ghosts(&recv[at..at + size], &mut batch.updates)
                    .unwrap_or_else(|e| panic!("{e}"));
                incoming.push(batch);
            }
            at += size;
        }
    }

    fn all_gather(&self, rank: usize, mine: Vec<RawParticle>) -> Vec<Vec<RawParticle>> {
        self.all_gather_words(rank, encode(&mine))
            .iter()
            .map(|w| wire::particles(w).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    }

    /// Point to point with the peers only: every batch is sent at once (non-blocking),
    /// then each peer's is received whole in the order of `peers` (its size learnt by
    /// probing), so no rank waits on one that is not its peer.
    fn neighbour_exchange(
        &self,
        _rank: usize,
        peers: &[usize],
        outgoing: Vec<Vec<RawParticle>>,
    ) -> Vec<Vec<RawParticle>> {
        let batches: Vec<Vec<u64>> = outgoing.iter().map(|b| encode(b)).collect();
        let received = mpi::request::scope(|scope| {
            let sends: Vec<_> = peers
                .iter()
                .zip(&batches)
                .map(|(&to, words)| {
                    self.world
                        .process_at_rank(to as mpi::Rank)
                        .immediate_send(scope, &words[..])
                })
                .collect();
            let received: Vec<Vec<u64>> = peers
                .iter()
                .map(|&from| {
                    self.world
                        .process_at_rank(from as mpi::Rank)
                        .receive_vec::<u64>()
                        .0
                })
                .collect();
            for s in sends {
                s.wait();
            }
            received
        });
        self.sent(batches.iter().map(Vec::len).sum());
        received
            .iter()
            .map(|w| wire::particles(w).unwrap_or_else(|e| panic!("{e}")))
            .collect()
    }

    fn sum(&self, _rank: usize, x: f64) -> f64 {
        let mut all = vec![0.0f64; self.size()];
        self.world.all_gather_into(&x, &mut all[..]);
        self.sent(self.size() - 1);
        all.iter().fold(0.0, |a, b| a + b)
    }

    fn all_gather_words(&self, _rank: usize, mine: Vec<u64>) -> Vec<Vec<u64>> {
        let n = self.size();
        let mut counts = vec![0 as Count; n];
        self.world
            .all_gather_into(&count(mine.len()), &mut counts[..]);
        let displs = displacements(&counts);
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut all = vec![0u64; total];
        {
            let mut into = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            self.world.all_gather_varcount_into(&mine[..], &mut into);
        }
        self.sent((mine.len() + 1) * (n - 1));
        counts
            .iter()
            .zip(&displs)
            .map(|(&c, &d)| all[d as usize..(d + c) as usize].to_vec())
            .collect()
    }

    fn bytes_sent(&self) -> u64 {
        self.bytes.get()
    }
}
