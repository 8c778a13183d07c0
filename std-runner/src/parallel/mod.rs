//! Domain decomposition: the silo is cut into slabs along z, each advanced by its own
//! thread, with results bit-identical to the serial [`World::step`].
//!
//! Why it is exact: every pair is computed from bit-identical copies with the lower id
//! first, forces are integers (order-free sums), and each particle is integrated only
//! by the domain that owns it. A pair across a slab boundary is computed on both sides;
//! each side keeps the force on its own particle. Ghosts (copies of the neighbours'
//! particles near the boundary) start from their owner's springs at each refresh, and
//! both sides then update a boundary pair's spring in their own list with the same bits.
//!
//! The decomposition is refreshed whenever any particle has moved half a Verlet skin
//! since the last refresh (the same criterion as a neighbour rebuild), or particles were
//! removed or inserted: the particles that crossed a slab's cut migrate to their new
//! owner with their contact history, each slab's boundary layer is sent afresh as ghosts,
//! and each rank refreshes its own world in place: what stays keeps its storage and
//! springs ([`World::retain_owned`]), the arrivals and new ghosts are added
//! ([`World::add_states`]) and the lists are built again — no rank gathers every particle
//! and none copies its own, and each sends only to the slabs near its own ([`near_ranks`]).
//! Only when the slabs' costs ([`particle_cost`]: particles and their
//! contacts) have drifted more than [`IMBALANCE`] apart do the cuts move (every rank then
//! gathers every state and cuts equal costs). A cut is a (z, id) pair, not a height alone:
//! a particle is below it when its (z, id) sorts before, so a layer of spheres at one
//! height (a settled bed's bottom layer) can be split, and slabs reach equal costs
//! within one particle's. Between refreshes each step sends
//! only the ghosts' new states. All communication goes through the [`Comm`] trait;
//! [`ThreadComm`] implements it for threads of one process ([`Decomposed`]), and
//! `mpi_comm::MpiComm` (feature `mpi`) for processes, each of which holds one domain as
//! a [`Distributed`] and runs the same per-rank code ([`rank_step`]). What processes
//! send each other is encoded by [`wire`].

use silodem_core::fixed::{metres_to_lattice, POS_SCALE};
use silodem_core::world::{hash_states, particle_cost, GhostUpdate, RawParticle, Removed};
use silodem_core::{ConfigError, ParticleInit, Plan, StepError, Wall, WallChange, World};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

mod distributed;
pub mod wire;

pub use distributed::{Distributed, RankStats};

/// The collective operations a decomposition needs, seen from one rank. Every rank
/// calls each operation in the same order.
pub trait Comm {
    /// Number of ranks.
    fn size(&self) -> usize;
    /// Bitwise OR of `flags` over all ranks.
    fn any(&self, rank: usize, flags: u8) -> u8;
    /// Send `outgoing[to]` to each rank; fill `incoming` with what the other ranks sent
    /// to this one (buffers are reused between steps). `expected[from]`: how many updates
    /// rank `from` sends this one (known from the decomposition, so that ranks without
    /// shared memory exchange with their neighbours only). Each sender's updates arrive
    /// as one batch, in the order sent.
    fn exchange(
        &self,
        rank: usize,
        outgoing: &mut [GhostBatch],
        expected: &[usize],
        incoming: &mut Vec<GhostBatch>,
    );
    /// Every rank's `mine`, in rank order (rebalancing).
    fn all_gather(&self, rank: usize, mine: Vec<RawParticle>) -> Vec<Vec<RawParticle>>;
    /// Send `outgoing[i]` to rank `peers[i]` (an empty batch too) and return what each of
    /// `peers` sent this one, in the order of `peers` (a refresh's migrants and boundary
    /// layers, which only slabs near each other exchange: [`near_ranks`]). `peers` is
    /// ascending, without `rank`, and symmetric: s lists r exactly when r lists s.
    fn neighbour_exchange(
        &self,
        rank: usize,
        peers: &[usize],
        outgoing: Vec<Vec<RawParticle>>,
    ) -> Vec<Vec<RawParticle>>;
    /// Sum of `x` over ranks, added in rank order (diagnostics).
    fn sum(&self, rank: usize, x: f64) -> f64;
    /// Every rank's `mine`, in rank order (removed particles, counts, fingerprints).
    fn all_gather_words(&self, rank: usize, mine: Vec<u64>) -> Vec<Vec<u64>>;
    /// Bytes this rank has sent to other ranks so far (0 where ranks share memory).
    fn bytes_sent(&self) -> u64 {
        0
    }
}

/// Ghost updates for one rank (no springs: each side keeps a boundary pair's spring in
/// its own list and updates it with the same bits).
#[derive(Clone, Debug, Default)]
pub struct GhostBatch {
    /// One entry per ghost.
    pub updates: Vec<GhostUpdate>,
}

/// A barrier that spins briefly before yielding: a step of a small scene lasts a fraction
/// of a millisecond, and a sleeping barrier's wake-up alone would eat much of it.
struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
    /// Spins before yielding: none when there are more threads than cores.
    spin_limit: u32,
}

impl SpinBarrier {
    fn new(n: usize) -> Self {
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        Self {
            n,
            count: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            spin_limit: if n <= cores { 20_000 } else { 0 },
        }
    }

    fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            if spins < self.spin_limit {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// A batch of states and the rank that sent it.
type StatesFrom = (usize, Vec<RawParticle>);

/// [`Comm`] for threads sharing memory: mailboxes behind mutexes and a barrier.
pub struct ThreadComm {
    n: usize,
    barrier: SpinBarrier,
    flags: Mutex<Vec<u8>>,
    values: Mutex<Vec<f64>>,
    mail: Vec<Mutex<Vec<GhostBatch>>>,
    /// Per rank: the batches its peers sent it in a [`Comm::neighbour_exchange`].
    states_mail: Vec<Mutex<Vec<StatesFrom>>>,
    gathered: Mutex<Vec<Vec<RawParticle>>>,
    words: Mutex<Vec<Vec<u64>>>,
}

impl ThreadComm {
    /// Communication among `n` threads.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            barrier: SpinBarrier::new(n),
            flags: Mutex::new(vec![0; n]),
            values: Mutex::new(vec![0.0; n]),
            mail: (0..n).map(|_| Mutex::new(Vec::new())).collect(),
            states_mail: (0..n).map(|_| Mutex::new(Vec::new())).collect(),
            gathered: Mutex::new(vec![Vec::new(); n]),
            words: Mutex::new(vec![Vec::new(); n]),
        }
    }
}

impl Comm for ThreadComm {
    fn size(&self) -> usize {
        self.n
    }
    fn any(&self, rank: usize, flags: u8) -> u8 {
        self.flags.lock().expect("comm lock")[rank] = flags;
        self.barrier.wait();
        let any = self
            .flags
            .lock()
            .expect("comm lock")
            .iter()
            .fold(0, |a, f| a | f);
        self.barrier.wait();
        any
    }
    fn exchange(
        &self,
        rank: usize,
        outgoing: &mut [GhostBatch],
        _expected: &[usize],
        incoming: &mut Vec<GhostBatch>,
    ) {
        for (to, batch) in outgoing.iter_mut().enumerate() {
            if to != rank && !batch.updates.is_empty() {
                self.mail[to]
                    .lock()
                    .expect("comm lock")
                    .push(std::mem::take(batch));
            }
        }
        self.barrier.wait();
        incoming.clear();
        incoming.append(&mut self.mail[rank].lock().expect("comm lock"));
        self.barrier.wait();
    }
    fn all_gather(&self, rank: usize, mine: Vec<RawParticle>) -> Vec<Vec<RawParticle>> {
        self.gathered.lock().expect("comm lock")[rank] = mine;
        self.barrier.wait();
        // Copies of the others' batches; this rank's own is taken back, not copied, once
        // every rank has copied it (each rank touches only its own slot after the second
        // barrier, so a rank already in the next gather cannot disturb this one).
        let mut all: Vec<Vec<RawParticle>> = {
            let g = self.gathered.lock().expect("comm lock");
            g.iter()
                .enumerate()
                .map(|(r, v)| if r == rank { Vec::new() } else { v.clone() })
                .collect()
        };
        self.barrier.wait();
        all[rank] = std::mem::take(&mut self.gathered.lock().expect("comm lock")[rank]);
        all
    }
    fn neighbour_exchange(
        &self,
        rank: usize,
        peers: &[usize],
        outgoing: Vec<Vec<RawParticle>>,
    ) -> Vec<Vec<RawParticle>> {
        for (&to, batch) in peers.iter().zip(outgoing) {
            self.states_mail[to]
                .lock()
                .expect("comm lock")
                .push((rank, batch));
        }
        self.barrier.wait();
        let mut got = std::mem::take(&mut *self.states_mail[rank].lock().expect("comm lock"));
        // The second barrier keeps a rank already in its next exchange from posting into
        // a mailbox that has not been emptied yet.
        self.barrier.wait();
        got.sort_unstable_by_key(|(from, _)| *from);
        assert!(
            got.iter().map(|(from, _)| *from).eq(peers.iter().copied()),
            "rank {rank}: the peers of a neighbour exchange must be symmetric"
        );
        got.into_iter().map(|(_, batch)| batch).collect()
    }
    fn all_gather_words(&self, rank: usize, mine: Vec<u64>) -> Vec<Vec<u64>> {
        self.words.lock().expect("comm lock")[rank] = mine;
        self.barrier.wait();
        let all = self.words.lock().expect("comm lock").clone();
        self.barrier.wait();
        all
    }
    fn sum(&self, rank: usize, x: f64) -> f64 {
        self.values.lock().expect("comm lock")[rank] = x;
        self.barrier.wait();
        let s = self
            .values
            .lock()
            .expect("comm lock")
            .iter()
            .fold(0.0, |a, b| a + b);
        self.barrier.wait();
        s
    }
}

/// One rank's part: its world (owned particles and ghosts) and who needs what.
pub struct Domain {
    /// Owned particles and ghosts.
    pub world: World,
    /// `send[to]`: storage slots of owned particles that are ghosts on rank `to`, by
    /// increasing id (the order their updates travel in).
    send: Vec<Vec<usize>>,
    /// (id, slot) of this rank's ghosts, sorted by id.
    ghost_slots: Vec<(u32, usize)>,
    /// `from[r]`: how many of this rank's ghosts rank r owns (the updates it sends).
    from: Vec<usize>,
    /// Reused message buffers.
    outbox: Vec<GhostBatch>,
    inbox: Vec<GhostBatch>,
    /// Particles owned by all domains together when this one was built.
    total: usize,
    /// The slabs' cuts (see [`owner`]).
    cuts: Vec<Cut>,
}

/// Width of the ghost layer, lattice steps: every candidate partner of an owned particle
/// until the next refresh lies within it (2 r_max + skin, plus a little).
pub fn ghost_width(plan: &Plan) -> i64 {
    ((2.0 * plan.radius_range.1 + plan.skin) * 1.001 * POS_SCALE).ceil() as i64
}

/// Where one slab ends and the next begins: a height (lattice steps) and, for particles
/// at exactly that height, an id. Heights alone would leave a layer of a packed lattice,
/// hundreds of particles at one z, on one side: (z, id) splits it.
pub type Cut = (i64, u32);

/// The cuts of `n` slabs of (nearly) equal [`particle_cost`] of `all` (any order): slab r owns
/// the particles with cuts[r − 1] ≤ (z, id) < cuts[r] ([`owner`]). They depend only on
/// the states, so every rank computes the same ones.
pub fn balanced_cuts(all: &[RawParticle], n: usize) -> Vec<Cut> {
    let mut z: Vec<(i64, u32, u64)> = all
        .iter()
        .map(|p| (p.pos[2], p.id, particle_cost(p)))
        .collect();
    z.sort_unstable();
    let total: u64 = z.iter().map(|e| e.2).sum();
    let mut cuts = Vec::with_capacity(n.saturating_sub(1));
    let mut acc = 0u64;
    let mut it = z.iter().peekable();
    for r in 1..n as u64 {
        let target = total * r / n as u64;
        while let Some(e) = it.peek() {
            if acc + e.2 > target {
                break;
            }
            acc += e.2;
            it.next();
        }
        cuts.push(it.peek().map_or((i64::MAX, u32::MAX), |e| (e.0, e.1)));
    }
    cuts
}

/// The slab that owns particle `id` at height z (lattice steps).
pub fn owner(cuts: &[Cut], z: i64, id: u32) -> usize {
    cuts.partition_point(|&c| c <= (z, id))
}

/// The slab that owns a particle inserted as `init` (`None`: a position out of range,
/// which the insertion refuses).
fn slab_of(cuts: &[Cut], init: &ParticleInit) -> Option<usize> {
    metres_to_lattice(init.position.z).map(|z| owner(cuts, z, init.id))
}

/// Whether a particle at height z lies within `width` of slab s's extent (the ghosts slab
/// s needs: every candidate partner of its particles until the next refresh).
fn near_slab(cuts: &[Cut], s: usize, z: i64, width: i64) -> bool {
    let lo = if s == 0 {
        i64::MIN
    } else {
        cuts[s - 1].0.saturating_sub(width)
    };
    let hi = cuts.get(s).map_or(i64::MAX, |c| c.0.saturating_add(width));
    z >= lo && z <= hi
}

/// The ranks other than r whose slabs lie within `width` of slab r (ascending): those
/// that can hold ghosts of r's particles or give r ghosts, and the only ones a refresh
/// exchanges with. Symmetric: s is near r exactly when r is near s. Slab s holds heights
/// cuts[s − 1].0 ..= cuts[s].0 (each end open at the first and last slab).
pub fn near_ranks(cuts: &[Cut], r: usize, width: i64) -> Vec<usize> {
    let lo = |s: usize| if s == 0 { i64::MIN } else { cuts[s - 1].0 };
    let hi = |s: usize| cuts.get(s).map_or(i64::MAX, |c| c.0);
    (0..=cuts.len())
        .filter(|&s| {
            s != r && lo(r) <= hi(s).saturating_add(width) && hi(r) >= lo(s).saturating_sub(width)
        })
        .collect()
}

impl Domain {
    /// Rank `rank`'s domain of the decomposition of `all` into `n` slabs of equal cost.
    pub fn build(
        plan: &Plan,
        steps: u64,
        walls: &[Wall],
        all: &[RawParticle],
        rank: usize,
        n: usize,
    ) -> Domain {
        let cuts = balanced_cuts(all, n);
        let width = ghost_width(plan);
        // This rank's particles, and its ghosts by owner (as a migration receives them).
        let (mut owned, mut by_owner) = (Vec::new(), vec![Vec::new(); n]);
        for p in all {
            let r = owner(&cuts, p.pos[2], p.id);
            if r == rank {
                owned.push(p.clone());
            } else if near_slab(&cuts, rank, p.pos[2], width) {
                by_owner[r].push(p.clone());
            }
        }
        let ghosts: Vec<RawParticle> = by_owner.concat();
        let mut dom = Domain {
            world: World::from_states(plan.clone(), steps, walls, &owned, &ghosts),
            send: Vec::new(),
            ghost_slots: Vec::new(),
            from: Vec::new(),
            outbox: Vec::new(),
            inbox: Vec::new(),
            total: all.len(),
            cuts,
        };
        dom.wire_up(by_owner.iter().map(Vec::len).collect(), rank);
        dom
    }

    /// With the world built (owned particles and the ghosts, `from[r]` of them owned by
    /// rank r): who needs which of my particles, and where my ghosts are.
    fn wire_up(&mut self, from: Vec<usize>, rank: usize) {
        let n = self.cuts.len() + 1;
        let width = ghost_width(self.world.plan());
        let world = &self.world;
        // Which of my owned particles are ghosts elsewhere.
        let mut send = vec![Vec::new(); n];
        for k in 0..world.len() {
            if world.is_ghost(k) {
                continue;
            }
            let z = world.particles().pos[k][2];
            for (s, list) in send.iter_mut().enumerate() {
                if s != rank && near_slab(&self.cuts, s, z, width) {
                    list.push(k);
                }
            }
        }
        // By increasing id: the receiver finds the slots by a merge walk.
        let ids = &world.particles().id;
        for list in &mut send {
            list.sort_unstable_by_key(|&k| ids[k]);
        }
        let mut ghost_slots: Vec<(u32, usize)> = (0..world.len())
            .filter(|&k| world.is_ghost(k))
            .map(|k| (ids[k], k))
            .collect();
        ghost_slots.sort_unstable();
        self.send = send;
        self.ghost_slots = ghost_slots;
        self.from = from;
    }

    /// Refresh without a global gather, in place: the particles that left this slab go
    /// to their new owner with their springs, every ghost is dropped and the boundary
    /// layers are sent afresh, and each rank rebuilds its lists. What stays keeps its
    /// storage ([`World::retain_owned`]): a refresh copies only what moves and what the
    /// other ranks need, and sends it only to the slabs near this one ([`near_ranks`]),
    /// so what a rank receives does not grow with the rank count. When the slabs' costs
    /// have drifted more than [`IMBALANCE`] apart, or a particle left for a slab that is
    /// not near (it passed more than a ghost layer since the last refresh, or was inserted
    /// on a rank other than its slab's because that rank still held its id retired),
    /// `Err` with this rank's particles after the migration (every particle is then on
    /// exactly one rank): the caller rebalances from them.
    fn migrate(&mut self, rank: usize, comm: &dyn Comm) -> Result<(), Vec<RawParticle>> {
        let n = comm.size();
        let width = ghost_width(self.world.plan());
        let cuts = std::mem::take(&mut self.cuts);
        let peers = near_ranks(&cuts, rank, width);
        let near_others = |z: i64| peers.iter().any(|&s| near_slab(&cuts, s, z, width));
        // What leaves and what the others need of what stays, in one pass over the
        // springs while the lists still hold them; then only what stays is kept.
        let (pos, ids) = (&self.world.particles().pos, &self.world.particles().id);
        let (leaving, mut boundary): (Vec<RawParticle>, Vec<RawParticle>) = self
            .world
            .states_where(|k| owner(&cuts, pos[k][2], ids[k]) != rank || near_others(pos[k][2]))
            .into_iter()
            .partition(|p| owner(&cuts, p.pos[2], p.id) != rank);
        self.world.retain_owned(|w, k| {
            let p = w.particles();
            owner(&cuts, p.pos[k][2], p.id[k]) == rank
        });
        // Each migrant to its new owner; one bound for a slab that is not near stays
        // here and makes every rank rebalance.
        let mut to_peers = vec![Vec::new(); peers.len()];
        let mut strays = Vec::new();
        for p in leaving {
            let to = owner(&cuts, p.pos[2], p.id);
            match peers.binary_search(&to) {
                Ok(i) => to_peers[i].push(p),
                Err(_) => strays.push(p),
            }
        }
        let arriving: Vec<RawParticle> = comm
            .neighbour_exchange(rank, &peers, to_peers)
            .into_iter()
            .flatten()
            .collect();
        boundary.extend(arriving.iter().filter(|p| near_others(p.pos[2])).cloned());
        let stray = !strays.is_empty();
        self.world
            .add_states(arriving.into_iter().chain(strays), []);
        let load = self.world.owned_cost();
        let words = comm.all_gather_words(
            rank,
            vec![self.world.owned_count() as u64, load, stray as u64],
        );
        let total: u64 = words.iter().map(|w| w[0]).sum();
        let loads: Vec<u64> = words.iter().map(|w| w[1]).collect();
        let (lo, hi) = (
            loads.iter().copied().min().unwrap_or(0),
            loads.iter().copied().max().unwrap_or(0),
        );
        let mean = loads.iter().sum::<u64>() as f64 / n as f64;
        if (hi - lo) as f64 > IMBALANCE * mean + 16.0 || words.iter().any(|w| w[2] != 0) {
            self.cuts = cuts;
            return Err(self.world.states());
        }
        // The layer near each peer, in the order kept here (by owner, then storage).
        let layers = peers
            .iter()
            .map(|&s| {
                boundary
                    .iter()
                    .filter(|p| near_slab(&cuts, s, p.pos[2], width))
                    .cloned()
                    .collect()
            })
            .collect();
        let mut by_owner: Vec<Vec<RawParticle>> = vec![Vec::new(); n];
        for (&r, batch) in peers
            .iter()
            .zip(comm.neighbour_exchange(rank, &peers, layers))
        {
            by_owner[r] = batch;
        }
        let from = by_owner.iter().map(Vec::len).collect();
        self.world.add_states([], by_owner.into_iter().flatten());
        self.world.force_rebuild();
        self.cuts = cuts;
        self.total = total as usize;
        self.wire_up(from, rank);
        Ok(())
    }
}

/// Largest spread of the slabs' [`particle_cost`], as a fraction of the mean, that a refresh keeps
/// the slabs' cuts for (beyond, it moves them to balance the costs).
const IMBALANCE: f64 = 0.05;

/// Per-rank timing of the last steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct RankTimes {
    /// Time in kicks, drift and forces.
    pub compute: Duration,
    /// Time in communication (exchange, collectives, refreshes).
    pub exchange: Duration,
    /// Of which: waiting for the other ranks at the step's first collective (the
    /// imbalance of the previous step's work shows here).
    pub wait: Duration,
    /// Of which: refreshes (migration, ghosts sent afresh, the domain's world rebuilt).
    pub refresh: Duration,
}

/// What a step of [`rank_step`] agreed on among the ranks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepOutcome {
    /// The decomposition was refreshed (migration, ghosts sent afresh).
    pub refreshed: bool,
    /// The refresh also moved the slabs' cuts to balance their costs (a full gather).
    pub rebalanced: bool,
    /// Some rank asked to stop (its `stop` argument): every rank learns it at the same
    /// step, so separate processes stop together.
    pub stop: bool,
}

/// How errors of several ranks are ranked for the one that is reported: real errors
/// before the placeholder of a rank that only learnt of a failure, then by particle id.
pub(crate) fn error_order(e: &StepError) -> (bool, u32) {
    match *e {
        StepError::RunawayParticle { id: u32::MAX } => (true, u32::MAX),
        StepError::RunawayParticle { id } | StepError::ForceOutOfRange { id, .. } => (false, id),
    }
}

/// One step of one rank. Every rank must call it for the same step; `pending` tells
/// that particles were removed or inserted since the last step, `stop` that this rank
/// wants the run to stop after it (told to every rank in the outcome).
pub fn rank_step(
    rank: usize,
    dom: &mut Domain,
    comm: &dyn Comm,
    pending: bool,
    stop: bool,
    times: &mut RankTimes,
) -> Result<StepOutcome, StepError> {
    let t0 = Instant::now();
    const FAILED: u8 = 1;
    const REFRESH: u8 = 2;
    const STOP: u8 = 4;
    let begin = dom.world.step_begin();
    let t1 = Instant::now();
    let mine = match begin {
        Err(_) => FAILED,
        Ok(moved) if moved || pending => REFRESH,
        Ok(_) => 0,
    } | if stop { STOP } else { 0 };
    let flags = comm.any(rank, mine);
    let t_agreed = Instant::now();
    if flags & FAILED != 0 {
        // Every rank stops here; the failing one reports its own error.
        begin?;
        return Err(StepError::RunawayParticle { id: u32::MAX });
    }
    let refresh = flags & REFRESH != 0;
    let mut rebalanced = false;
    if refresh {
        let recording = dom.world.recording_contacts();
        if let Err(mine) = dom.migrate(rank, comm) {
            // Rebalance: every rank gathers every state and cuts equal costs again.
            rebalanced = true;
            let all: Vec<RawParticle> = comm.all_gather(rank, mine).concat();
            let plan = dom.world.plan().clone();
            let walls = dom.world.walls().to_vec();
            *dom = Domain::build(&plan, dom.world.steps(), &walls, &all, rank, comm.size());
        }
        // The rebuilt world records this step's contacts too (the forces come below), so
        // a sample due in a refreshing step is taken then, as in a serial run.
        dom.world.record_contacts(recording);
        times.refresh += t_agreed.elapsed();
    } else {
        let mut outgoing: Vec<GhostBatch> = std::mem::take(&mut dom.outbox);
        outgoing.resize_with(dom.send.len(), GhostBatch::default);
        for (batch, slots) in outgoing.iter_mut().zip(&dom.send) {
            batch.updates.clear();
            for &s in slots {
                batch.updates.push(dom.world.ghost_update(s));
            }
        }
        let mut incoming = std::mem::take(&mut dom.inbox);
        comm.exchange(rank, &mut outgoing, &dom.from, &mut incoming);
        // Each owner sends its updates by increasing id (`Domain::send`), a subsequence
        // of `ghost_slots`: one merge walk per batch finds their slots.
        for batch in &incoming {
            debug_assert!(batch.updates.windows(2).all(|w| w[0].id < w[1].id));
            let mut j = 0;
            for u in &batch.updates {
                while j < dom.ghost_slots.len() && dom.ghost_slots[j].0 < u.id {
                    j += 1;
                }
                if let Some(&(id, slot)) = dom.ghost_slots.get(j) {
                    if id == u.id {
                        dom.world.apply_ghost_update(slot, u);
                    }
                }
            }
        }
        dom.outbox = outgoing;
        dom.inbox = incoming;
    }
    let t2 = Instant::now();
    // A force out of range, or a momentum out of range in the second half kick, fails
    // this rank in this step, as the serial reference fails in this step. No collective
    // follows in this function, so the other ranks are not left waiting: the threads'
    // `Decomposed::step` sees every rank's result, and `Distributed::step` agrees on it.
    dom.world.step_forces(false)?;
    dom.world.step_end();
    if let Some(id) = dom.world.take_runaway() {
        return Err(StepError::RunawayParticle { id });
    }
    let t3 = Instant::now();
    times.compute += (t1 - t0) + (t3 - t2);
    times.exchange += t2 - t1;
    times.wait += t_agreed - t1;
    Ok(StepOutcome {
        refreshed: refresh,
        rebalanced,
        stop: flags & STOP != 0,
    })
}

/// A decomposed world advanced by one thread per domain: rank 0 on the caller's thread,
/// ranks 1.. on persistent workers started once (they wait at a barrier between steps
/// instead of being spawned every step).
pub struct Decomposed {
    domains: Vec<Domain>,
    comm: ThreadComm,
    pending: bool,
    /// Accumulated timing per rank.
    pub times: Vec<RankTimes>,
    /// Refreshes (migration, ghosts sent afresh) so far.
    pub refreshes: u64,
    /// Of which rebalanced the slabs (a gather of every state).
    pub rebalances: u64,
    results: Vec<Result<StepOutcome, StepError>>,
    pool: Pool,
}

/// What the workers of one step work on: raw pointers into the [`Decomposed`] that
/// started the step, valid from its `go` barrier to its `done` barrier, during which the
/// caller holds `&mut Decomposed` and touches only rank 0's entries.
#[derive(Clone, Copy)]
struct Job {
    domains: *mut Domain,
    times: *mut RankTimes,
    results: *mut Result<StepOutcome, StepError>,
    comm: *const ThreadComm,
    pending: bool,
}

/// The persistent workers and their two barriers.
struct Pool {
    shared: std::sync::Arc<PoolShared>,
    handles: Vec<std::thread::JoinHandle<()>>,
}

struct PoolShared {
    go: SpinBarrier,
    done: SpinBarrier,
    stop: std::sync::atomic::AtomicBool,
    /// A worker panicked in the last step (its panic is re-raised on the caller's thread).
    panicked: std::sync::atomic::AtomicBool,
    job: std::cell::UnsafeCell<Job>,
}

// SAFETY: `job` is written only by the caller before the `go` barrier and read by the
// workers only after it (the barrier's release/acquire orders the accesses); each worker
// dereferences only its own rank's entries, which the caller does not touch until the
// `done` barrier; `Domain`, `RankTimes` and the results are `Send`, `ThreadComm` is `Sync`.
unsafe impl Sync for PoolShared {}
unsafe impl Send for PoolShared {}

impl Pool {
    fn new(n: usize) -> Pool {
        let shared = std::sync::Arc::new(PoolShared {
            go: SpinBarrier::new(n),
            done: SpinBarrier::new(n),
            stop: std::sync::atomic::AtomicBool::new(false),
            panicked: std::sync::atomic::AtomicBool::new(false),
            job: std::cell::UnsafeCell::new(Job {
                domains: std::ptr::null_mut(),
                times: std::ptr::null_mut(),
                results: std::ptr::null_mut(),
                comm: std::ptr::null(),
                pending: false,
            }),
        });
        let handles = (1..n)
            .map(|rank| {
                let shared = std::sync::Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("silodem-domain-{rank}"))
                    .spawn(move || worker(rank, &shared))
                    .expect("start a domain thread")
            })
            .collect();
        Pool { shared, handles }
    }
}

fn worker(rank: usize, shared: &PoolShared) {
    loop {
        shared.go.wait();
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        // SAFETY: see `PoolShared`: between the barriers this rank's entries are ours.
        let job = unsafe { *shared.job.get() };
        let step = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe {
            rank_step(
                rank,
                &mut *job.domains.add(rank),
                &*job.comm,
                job.pending,
                false,
                &mut *job.times.add(rank),
            )
        }));
        match step {
            Ok(r) => unsafe { *job.results.add(rank) = r },
            Err(_) => shared.panicked.store(true, Ordering::Release),
        }
        shared.done.wait();
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        if self.handles.is_empty() {
            return;
        }
        self.shared.stop.store(true, Ordering::Release);
        self.shared.go.wait();
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

impl Decomposed {
    /// Split a serial world into `n` domains.
    pub fn new(world: &World, n: usize) -> Decomposed {
        let n = n.max(1);
        let all = world.states();
        let domains = (0..n)
            .map(|r| Domain::build(world.plan(), world.steps(), world.walls(), &all, r, n))
            .collect();
        Decomposed {
            domains,
            comm: ThreadComm::new(n),
            pending: false,
            times: vec![RankTimes::default(); n],
            refreshes: 0,
            rebalances: 0,
            results: (0..n).map(|_| Ok(StepOutcome::default())).collect(),
            pool: Pool::new(n),
        }
    }

    /// Number of domains.
    pub fn domain_count(&self) -> usize {
        self.domains.len()
    }

    /// Advance one step on all domains in parallel.
    pub fn step(&mut self) -> Result<(), StepError> {
        let pending = std::mem::take(&mut self.pending);
        let job = Job {
            domains: self.domains.as_mut_ptr(),
            times: self.times.as_mut_ptr(),
            results: self.results.as_mut_ptr(),
            comm: &self.comm,
            pending,
        };
        let shared = &self.pool.shared;
        // SAFETY: no worker reads `job` before the `go` barrier below.
        unsafe { *shared.job.get() = job };
        shared.go.wait();
        // Rank 0 here, through the same pointers the workers use (no other borrow of
        // `self` is alive until the `done` barrier).
        let first = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe {
            rank_step(
                0,
                &mut *job.domains,
                &*job.comm,
                pending,
                false,
                &mut *job.times,
            )
        }));
        shared.done.wait();
        match first {
            Ok(r) => self.results[0] = r,
            Err(p) => std::panic::resume_unwind(p),
        }
        if shared.panicked.load(Ordering::Acquire) {
            panic!("domain thread panicked");
        }
        // Ranks that did not fail themselves report a placeholder (id u32::MAX): prefer
        // a failing rank's own error, the one with the lowest particle id (the same
        // whatever the domain count).
        if let Some(e) = self
            .results
            .iter()
            .filter_map(|r| r.as_ref().err())
            .min_by_key(|e| error_order(e))
        {
            return Err(*e);
        }
        if self
            .results
            .iter()
            .any(|r| matches!(r, Ok(o) if o.refreshed))
        {
            self.refreshes += 1;
        }
        if self
            .results
            .iter()
            .any(|r| matches!(r, Ok(o) if o.rebalanced))
        {
            self.rebalances += 1;
        }
        Ok(())
    }

    /// The owned states of all domains.
    pub fn states(&self) -> Vec<RawParticle> {
        self.domains.iter().flat_map(|d| d.world.states()).collect()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.domains[0].world.steps()
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.domains[0].world.time()
    }

    /// Particles (owned, over all domains).
    pub fn len(&self) -> usize {
        self.domains.iter().map(|d| d.world.owned_count()).sum()
    }

    /// Whether no particle is left.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Owned particles per domain (the load balance).
    pub fn balance(&self) -> Vec<usize> {
        self.domains.iter().map(|d| d.world.owned_count()).collect()
    }

    /// The same state hash the serial world would give.
    pub fn state_hash(&self) -> u64 {
        let mut all = self.states();
        hash_states(self.steps(), &mut all, &self.domains[0].world.plan().models)
    }

    /// A serial world with every owned particle (for checkpoints, dumps, diagnostics).
    pub fn gather(&self) -> World {
        let w = &self.domains[0].world;
        World::from_states(w.plan().clone(), w.steps(), w.walls(), &self.states(), &[])
    }

    /// Remove owned particles for which `pred` holds (as [`World::remove_where`]). They
    /// are retired in place — on their owner and as ghosts elsewhere — so storage, slots
    /// and neighbour lists stay valid; the next refresh drops them.
    pub fn remove_where(
        &mut self,
        mut pred: impl FnMut(&World, usize) -> bool,
        out: &mut Vec<Removed>,
    ) {
        let mut ids = Vec::new();
        for d in &mut self.domains {
            let w = &mut d.world;
            for k in 0..w.len() {
                if !w.is_ghost(k) && pred(w, k) {
                    let r = w.removed(k);
                    ids.push(r.id);
                    out.push(r);
                    w.retire(k);
                }
            }
        }
        for d in &mut self.domains {
            for id in &ids {
                if let Ok(k) = d.ghost_slots.binary_search_by_key(id, |e| e.0) {
                    let slot = d.ghost_slots[k].1;
                    d.world.retire(slot);
                }
            }
        }
    }

    /// Insert a particle (it joins a domain at the next step's refresh).
    pub fn insert(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        // A particle removed in this step is retired in place until the refresh, still
        // holding its id: recycling reinserts that id at once, as a serial run does.
        if self.domains.iter().any(|d| d.world.id_in_use(init.id)) {
            return Err(ConfigError::new(
                "particles.id",
                init.id,
                "an id not in use",
            ));
        }
        // Into the slab that owns its position, so the next refresh has nothing to move
        // (given to another slab, it would migrate there, and from a slab that is not
        // near as a stray that makes every rank rebalance: recycling inserts at the top
        // what left at the bottom). A retired slot there may still hold the id.
        let to = slab_of(&self.domains[0].cuts, init).unwrap_or(0);
        self.domains[to].world.insert(init)?;
        self.pending = true;
        Ok(())
    }

    /// Plug or unplug the bottom on every domain.
    pub fn set_plugged(&mut self, plugged: bool) {
        for d in &mut self.domains {
            d.world.set_plugged(plugged);
        }
    }

    /// Change a wall's motion or removal on every domain.
    pub fn change_wall(&mut self, index: usize, change: WallChange) -> Result<(), ConfigError> {
        for d in &mut self.domains {
            d.world.change_wall(index, change)?;
        }
        Ok(())
    }

    /// Mean kinetic energy per particle over all domains, J.
    pub fn mean_kinetic_energy(&self) -> f64 {
        let n = self.len();
        if n == 0 {
            return 0.0;
        }
        // Exact integers: the serial world's sum, whatever the boundaries.
        let total = self
            .domains
            .iter()
            .fold(0i128, |a, d| a.wrapping_add(d.world.kinetic_energy_fixed()));
        total as f64 * silodem_core::diagnostics::KINETIC_ENERGY_UNIT / n as f64
    }

    /// Record contact forces on every domain from the next step on (`true`) or stop
    /// (a refresh keeps the setting).
    pub fn set_record_contacts(&mut self, on: bool) {
        for d in &mut self.domains {
            d.world.record_contacts(on);
        }
    }

    /// The world of domain r (read-only).
    pub fn domain_world(&self, r: usize) -> &World {
        &self.domains[r].world
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, DVec3};
    use silodem_core::history::Spring;

    fn at(id: u32, z: i64, springs: usize) -> RawParticle {
        RawParticle {
            id,
            material: 0,
            radius: 1e-3,
            pos: [0, 0, z],
            mom: [0; 3],
            ang: [0; 3],
            force: [0; 3],
            torque: [0; 3],
            quat: DQuat::IDENTITY,
            springs: vec![
                Spring {
                    key: 0,
                    feature: 0,
                    xi: DVec3::ZERO,
                    roll: DVec3::ZERO,
                };
                springs
            ],
        }
    }

    #[test]
    fn cuts_split_the_cost_not_the_count() {
        // Ten particles without contacts below (cost 1 each), five with two springs
        // each above (cost 5 each): the two slabs split the cost, not the count.
        let mut all: Vec<RawParticle> = (0..10).map(|k| at(k, k as i64, 0)).collect();
        all.extend((10..15).map(|k| at(k, k as i64, 2)));
        let total: u64 = all.iter().map(particle_cost).sum();
        assert_eq!(total, 10 + 5 * 5);
        let cuts = balanced_cuts(&all, 2);
        let below: u64 = all
            .iter()
            .filter(|p| owner(&cuts, p.pos[2], p.id) == 0)
            .map(particle_cost)
            .sum();
        // The lower slab takes particles while its cost stays within half (17): the ten
        // light ones and one dense one (15); the cut is at the second dense particle.
        assert_eq!(cuts, vec![(11, 11)]);
        assert_eq!(below, 10 + 5);
        // One slab: no cut; more slabs than particles: the extra slabs are empty.
        assert!(balanced_cuts(&all, 1).is_empty());
        let many = balanced_cuts(&all[..2], 4);
        assert_eq!(many.len(), 3);
        assert!(many.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn a_layer_at_one_height_is_split_by_id() {
        // Ten particles at one height (a lattice layer) and nothing else: two slabs of
        // five each, the cut between ids 4 and 5 at that height, whatever the order.
        let mut all: Vec<RawParticle> = (0..10).rev().map(|k| at(k, 7, 0)).collect();
        let cuts = balanced_cuts(&all, 2);
        assert_eq!(cuts, vec![(7, 5)]);
        let lower: Vec<u32> = all
            .iter()
            .filter(|p| owner(&cuts, p.pos[2], p.id) == 0)
            .map(|p| p.id)
            .collect();
        assert_eq!(lower, vec![4, 3, 2, 1, 0]);
        // Both slabs need the whole layer as ghosts.
        let width = 1;
        assert!(all
            .iter()
            .all(|p| near_slab(&cuts, 0, p.pos[2], width) && near_slab(&cuts, 1, p.pos[2], width)));
        all.reverse();
        assert_eq!(balanced_cuts(&all, 2), cuts);
    }

    #[test]
    fn near_ranks_are_symmetric_and_hold_every_slab_a_particle_is_near() {
        // Random cut sets (equal heights and thin slabs included) and widths: s is near r
        // exactly when r is near s, and a particle anywhere in slab r's heights is near
        // only slabs that near_ranks lists (so a refresh loses no ghost by sending only
        // to them).
        let mut rng = crate::rng::Rng(7);
        for _ in 0..300 {
            let n = 1 + (rng.next_u64() % 7) as usize;
            let mut cuts: Vec<Cut> = (1..n)
                .map(|_| ((rng.next_u64() % 40) as i64, (rng.next_u64() % 4) as u32))
                .collect();
            cuts.sort_unstable();
            let width = (rng.next_u64() % 12) as i64;
            let near: Vec<Vec<usize>> = (0..n).map(|r| near_ranks(&cuts, r, width)).collect();
            for r in 0..n {
                assert!(!near[r].contains(&r));
                assert!(near[r].windows(2).all(|w| w[0] < w[1]));
                for &s in &near[r] {
                    assert!(
                        near[s].contains(&r),
                        "{cuts:?} w {width}: {s} near {r}, not back"
                    );
                }
                for z in -20..60 {
                    for id in 0..4 {
                        if owner(&cuts, z, id) != r {
                            continue;
                        }
                        for s in (0..n).filter(|&s| s != r) {
                            if near_slab(&cuts, s, z, width) {
                                assert!(
                                    near[r].contains(&s),
                                    "{cuts:?} w {width}: ({z}, {id}) of slab {r} is near {s}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}
