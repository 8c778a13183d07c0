//! One rank's share of a decomposition whose ranks do not share memory (MPI processes):
//! this rank's [`Domain`] and its [`Comm`]. Every rank runs the whole runner (the same
//! stages, the same runner state) and calls every method below at the same point of the
//! run: the methods that need the other ranks' particles are collectives, so what each
//! returns is the same on every rank and what the serial world returns (the mean kinetic
//! energy, a compensated sum, is summed in id order rather than the serial storage order:
//! equal unless the two compensated sums round apart, never seen in the tests).

use super::wire;
use super::{rank_step, slab_of, Comm, Domain, RankTimes};
use glam::DVec3;
use silodem_core::world::{hash_states, ContactRecord, RawParticle, Removed};
use silodem_core::{ConfigError, ParticleInit, StepError, WallChange, World};

/// One rank's communication and timing ([`Distributed::stats`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct RankStats {
    /// Bytes sent to other ranks.
    pub bytes: u64,
    /// Steps taken.
    pub steps: u64,
    /// Time in kicks, drift and forces.
    pub compute: std::time::Duration,
    /// Time in communication (exchange, collectives, refreshes).
    pub exchange: std::time::Duration,
    /// Of which: waiting for the other ranks at each step's first collective (the load
    /// imbalance, as [`RankTimes::wait`]).
    pub wait: std::time::Duration,
    /// Refreshes.
    pub refreshes: u64,
    /// Ghost updates sent on the steps without a refresh.
    pub ghost_updates: u64,
    /// Communication time of the steps that refreshed (gather, rebuild of the domain).
    pub refresh_time: std::time::Duration,
}

/// This rank's domain and its communication with the other ranks.
pub struct Distributed {
    dom: Domain,
    comm: Box<dyn Comm>,
    rank: usize,
    /// Particles were removed or inserted since the last step (the next one refreshes).
    pending: bool,
    /// Particles owned by all ranks together.
    count: usize,
    /// A stop asked on this rank, not yet told to the others.
    stop_asked: bool,
    /// Some rank asked to stop, agreed by all at the last step.
    stop_agreed: bool,
    /// Refreshes (migration + rebalancing) so far.
    pub refreshes: u64,
    /// Steps taken since this rank's domain was set up.
    pub steps_here: u64,
    /// This rank's timing since it was set up.
    pub times: RankTimes,
    /// Ghost updates sent on the steps without a refresh.
    ghost_updates: u64,
    /// Communication time of the steps that refreshed.
    refresh_time: std::time::Duration,
}

impl Distributed {
    /// Rank `rank`'s domain of `world` (every rank holds the same `world`, e.g. read
    /// from the same checkpoint, and keeps only its slab).
    pub fn new(world: &World, comm: Box<dyn Comm>, rank: usize) -> Distributed {
        let n = comm.size();
        let all = world.states();
        let dom = Domain::build(world.plan(), world.steps(), world.walls(), &all, rank, n);
        Distributed {
            dom,
            comm,
            rank,
            pending: false,
            count: all.len(),
            stop_asked: false,
            stop_agreed: false,
            refreshes: 0,
            steps_here: 0,
            times: RankTimes::default(),
            ghost_updates: 0,
            refresh_time: std::time::Duration::ZERO,
        }
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.comm.size()
    }

    /// Bytes this rank has sent to the others so far.
    pub fn bytes_sent(&self) -> u64 {
        self.comm.bytes_sent()
    }

    /// Ask to stop: told to every rank during the next step (see [`Self::stop_agreed`]).
    pub fn ask_stop(&mut self) {
        self.stop_asked = true;
    }

    /// Whether some rank asked to stop by the last step (the same on every rank).
    pub fn stop_agreed(&self) -> bool {
        self.stop_agreed
    }

    /// One step on every rank (collective).
    pub fn step(&mut self) -> Result<(), StepError> {
        let pending = std::mem::take(&mut self.pending);
        let stop = self.stop_asked;
        let ghosts: usize = self.dom.send.iter().map(Vec::len).sum();
        let exchange = self.times.exchange;
        let outcome = rank_step(
            self.rank,
            &mut self.dom,
            &*self.comm,
            pending,
            stop,
            &mut self.times,
        );
        self.steps_here += 1;
        // A rank can fail after the step's last collective (its forces or its second half
        // kick): every rank learns it here, so none goes on alone (one flag, every step).
        let failed = self.comm.any(self.rank, outcome.is_err() as u8) != 0;
        let outcome = match outcome {
            Ok(_) if failed => Err(StepError::RunawayParticle { id: u32::MAX }),
            other => other,
        };
        match outcome {
            Ok(o) => {
                if o.refreshed {
                    self.refreshes += 1;
                    self.count = self.dom.total;
                    self.refresh_time += self.times.exchange - exchange;
                } else {
                    self.ghost_updates += ghosts as u64;
                }
                self.stop_agreed |= o.stop;
                Ok(())
            }
            Err(e) => Err(self.agreed_error(e)),
        }
    }

    /// The failing ranks' own error on every rank (the others only know that one
    /// failed): the one with the lowest particle id, sent as words.
    fn agreed_error(&self, e: StepError) -> StepError {
        let placeholder = StepError::RunawayParticle { id: u32::MAX };
        let mine = match e {
            _ if e == placeholder => vec![],
            StepError::ForceOutOfRange { id, partner } => vec![0, id as u64, partner as u64],
            StepError::RunawayParticle { id } => vec![1, id as u64],
        };
        let all = self.comm.all_gather_words(self.rank, mine);
        all.iter()
            .filter_map(|w| match w.as_slice() {
                [0, id, partner] => Some(StepError::ForceOutOfRange {
                    id: *id as u32,
                    partner: *partner as u32,
                }),
                [1, id] => Some(StepError::RunawayParticle { id: *id as u32 }),
                _ => None,
            })
            .min_by_key(super::error_order)
            .unwrap_or(e)
    }

    /// Every owned particle of every rank, in rank order (collective).
    pub fn all_states(&self) -> Vec<RawParticle> {
        self.comm
            .all_gather(self.rank, self.dom.world.states())
            .concat()
    }

    /// A serial world with every particle, the same on every rank (collective). The
    /// states are put in id order first, so the world (and the order its diagnostics sum
    /// in) does not depend on the rank count.
    pub fn gather(&self) -> World {
        let mut all = self.all_states();
        all.sort_unstable_by_key(|p| p.id);
        let w = &self.dom.world;
        World::from_states(w.plan().clone(), w.steps(), w.walls(), &all, &[])
    }

    /// The serial state hash (collective).
    pub fn state_hash(&self) -> u64 {
        let mut all = self.all_states();
        let w = &self.dom.world;
        hash_states(w.steps(), &mut all, &w.plan().models)
    }

    /// A checkpoint image in the serial format on rank 0 (collective; empty elsewhere).
    pub fn checkpoint(&self, extra: &[u8]) -> Vec<u8> {
        let all = self.all_states();
        if self.rank != 0 {
            return Vec::new();
        }
        let w = &self.dom.world;
        World::from_states(w.plan().clone(), w.steps(), w.walls(), &all, &[]).checkpoint(extra)
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.dom.world.steps()
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.dom.world.time()
    }

    /// Particles owned by all ranks.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no particle is left.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Owned particles per rank (collective).
    pub fn balance(&self) -> Vec<usize> {
        let mine = vec![self.dom.world.owned_count() as u64];
        self.comm
            .all_gather_words(self.rank, mine)
            .iter()
            .map(|w| w.first().copied().unwrap_or(0) as usize)
            .collect()
    }

    /// Mean kinetic energy per particle, J (collective: from the gathered world).
    pub fn mean_kinetic_energy(&self) -> f64 {
        self.gather().mean_kinetic_energy()
    }

    /// Remove, on every rank, the particles for which `pred` holds on their owner, and
    /// append all of them (every rank's) to `out` (collective). As in
    /// [`super::Decomposed::remove_where`] they are retired in place, as owned
    /// particles and as ghosts, until the next step's refresh.
    pub fn remove_where(
        &mut self,
        mut pred: impl FnMut(&World, usize) -> bool,
        out: &mut Vec<Removed>,
    ) {
        let w = &mut self.dom.world;
        let mut mine = Vec::new();
        for k in 0..w.len() {
            if !w.is_ghost(k) && pred(w, k) {
                wire::put_removed(&mut mine, &w.removed(k));
                w.retire(k);
            }
        }
        let all = self.comm.all_gather_words(self.rank, mine);
        let mut gone = 0;
        for words in &all {
            // Every rank runs the same build (checked at the start): words that do not
            // decode are a bug, not an input error.
            let removed = wire::removed(words).unwrap_or_else(|e| panic!("{e}"));
            for r in removed {
                if let Ok(k) = self.dom.ghost_slots.binary_search_by_key(&r.id, |e| e.0) {
                    let slot = self.dom.ghost_slots[k].1;
                    self.dom.world.retire(slot);
                }
                out.push(r);
                gone += 1;
            }
        }
        self.count -= gone;
    }

    /// Insert a particle (collective: every rank calls it with the same `init`). The rank
    /// whose slab owns its position holds it, unless that rank's storage holds the id (a
    /// particle removed this step stays there, retired, until the next refresh): then the
    /// lowest rank whose storage does not, until a refresh gives it to its slab (as a
    /// stray, with every rank rebalancing, when that slab is not near). Refused, on
    /// every rank alike, when the id is owned anywhere or when its values are out of
    /// range.
    pub fn insert(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        let w = &self.dom.world;
        let slot = w.slots_of(&[init.id])[0];
        let mine = vec![
            slot.is_some_and(|s| !w.is_ghost(s)) as u64,
            slot.is_some() as u64,
        ];
        let all = self.comm.all_gather_words(self.rank, mine);
        let in_use = all.iter().any(|f| f.first() == Some(&1));
        let free = |r: usize| all[r].get(1) == Some(&0);
        let holder = slab_of(&self.dom.cuts, init)
            .filter(|&r| r < all.len() && free(r))
            .or_else(|| (0..all.len()).find(|&r| free(r)));
        let Some(holder) = holder.filter(|_| !in_use) else {
            return Err(ConfigError::new(
                "particles.id",
                init.id,
                "an id not in use",
            ));
        };
        if self.rank == holder {
            self.dom.world.insert(init)?;
        } else {
            // The checks the holder's insert makes, on a world with the same plan, so
            // every rank returns the same result.
            let w = &self.dom.world;
            World::from_states(w.plan().clone(), w.steps(), w.walls(), &[], &[]).insert(init)?;
        }
        self.count += 1;
        self.pending = true;
        Ok(())
    }

    /// Plug or unplug the bottom.
    pub fn set_plugged(&mut self, plugged: bool) {
        self.dom.world.set_plugged(plugged);
    }

    /// Change a wall's motion or removal.
    pub fn change_wall(&mut self, index: usize, change: WallChange) -> Result<(), ConfigError> {
        self.dom.world.change_wall(index, change)
    }

    /// Record contact forces on this rank's domain from the next step on.
    pub fn set_record_contacts(&mut self, on: bool) {
        self.dom.world.record_contacts(on);
    }

    /// Every rank's contact records of the last force evaluation, in rank order (a
    /// collective): together the serial world's records (a pair across a cut is kept by
    /// the owner of its particle i only). Sent as words: (i, j), then the nine f64 bits.
    pub fn contact_records(&self) -> Vec<ContactRecord> {
        let mine: Vec<u64> = self
            .dom
            .world
            .contact_records()
            .iter()
            .flat_map(|r| {
                let mut w = [0u64; 10];
                w[0] = ((r.i as u64) << 32) | r.j as u64;
                for (k, v) in [r.force, r.centre_i, r.other].iter().enumerate() {
                    for (c, x) in v.to_array().into_iter().enumerate() {
                        w[1 + 3 * k + c] = x.to_bits();
                    }
                }
                w
            })
            .collect();
        let all = self.comm.all_gather_words(self.rank, mine);
        let vec = |w: &[u64]| {
            DVec3::new(
                f64::from_bits(w[0]),
                f64::from_bits(w[1]),
                f64::from_bits(w[2]),
            )
        };
        all.iter()
            .flat_map(|words| words.chunks_exact(10))
            .map(|w| ContactRecord {
                i: (w[0] >> 32) as u32,
                j: w[0] as u32,
                force: vec(&w[1..4]),
                centre_i: vec(&w[4..7]),
                other: vec(&w[7..10]),
            })
            .collect()
    }

    /// Every rank's communication and timing since it was set up, in rank order
    /// (collective).
    pub fn stats(&self) -> Vec<RankStats> {
        let mine = vec![
            self.comm.bytes_sent(),
            self.steps_here,
            self.times.compute.as_nanos() as u64,
            self.times.exchange.as_nanos() as u64,
            self.refreshes,
            self.ghost_updates,
            self.refresh_time.as_nanos() as u64,
            self.times.wait.as_nanos() as u64,
        ];
        self.comm
            .all_gather_words(self.rank, mine)
            .iter()
            .map(|w| RankStats {
                bytes: w[0],
                steps: w[1],
                compute: std::time::Duration::from_nanos(w[2]),
                exchange: std::time::Duration::from_nanos(w[3]),
                refreshes: w[4],
                ghost_updates: w[5],
                refresh_time: std::time::Duration::from_nanos(w[6]),
                wait: std::time::Duration::from_nanos(w[7]),
            })
            .collect()
    }

    /// This rank's world (its owned particles and ghosts).
    pub fn world(&self) -> &World {
        &self.dom.world
    }
}
