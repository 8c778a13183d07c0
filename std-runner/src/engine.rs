//! The run's simulation engine: the serial world or its domain decomposition, behind
//! one interface (both give the same bits; see `parallel`).

use crate::parallel::{Decomposed, Distributed};
use silodem_core::world::{ContactRecord, Removed};
use silodem_core::{ConfigError, ParticleInit, StepError, WallChange, World};
use std::borrow::Cow;

/// Serial or decomposed. (One engine per run, so the size difference between the
/// variants does not matter.)
#[allow(clippy::large_enum_variant)]
pub enum Engine {
    /// One world, one thread.
    Serial(World),
    /// Slabs along z, one thread each.
    Parallel(Decomposed),
    /// This process's slab of a decomposition over processes (MPI ranks): every rank
    /// runs the same runner, and what needs other ranks' particles is a collective.
    Distributed(Distributed),
}

impl Engine {
    /// `world` run with `domains` domains (1: serial).
    pub fn new(world: World, domains: usize) -> Engine {
        if domains > 1 {
            Engine::Parallel(Decomposed::new(&world, domains))
        } else {
            Engine::Serial(world)
        }
    }
    /// One step.
    pub fn step(&mut self) -> Result<(), StepError> {
        match self {
            Engine::Serial(w) => w.step(),
            Engine::Parallel(d) => d.step(),
            Engine::Distributed(d) => d.step(),
        }
    }
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        match self {
            Engine::Serial(w) => w.time(),
            Engine::Parallel(d) => d.time(),
            Engine::Distributed(d) => d.time(),
        }
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        match self {
            Engine::Serial(w) => w.steps(),
            Engine::Parallel(d) => d.steps(),
            Engine::Distributed(d) => d.steps(),
        }
    }
    /// Particles.
    pub fn len(&self) -> usize {
        match self {
            Engine::Serial(w) => w.len(),
            Engine::Parallel(d) => d.len(),
            Engine::Distributed(d) => d.len(),
        }
    }
    /// Whether no particle is left.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Mean kinetic energy per particle, J.
    pub fn mean_kinetic_energy(&self) -> f64 {
        match self {
            Engine::Serial(w) => w.mean_kinetic_energy(),
            Engine::Parallel(d) => d.mean_kinetic_energy(),
            Engine::Distributed(d) => d.mean_kinetic_energy(),
        }
    }
    /// Remove particles (appended to `out` sorted by id, so totals add up in the same
    /// order whatever the storage or decomposition).
    pub fn remove_where(
        &mut self,
        pred: impl FnMut(&World, usize) -> bool,
        out: &mut Vec<Removed>,
    ) {
        let from = out.len();
        match self {
            Engine::Serial(w) => w.remove_where(pred, out),
            Engine::Parallel(d) => d.remove_where(pred, out),
            Engine::Distributed(d) => d.remove_where(pred, out),
        }
        out[from..].sort_unstable_by_key(|r| r.id);
    }
    /// Add a particle.
    pub fn insert(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        match self {
            Engine::Serial(w) => w.insert(init),
            Engine::Parallel(d) => d.insert(init),
            Engine::Distributed(d) => d.insert(init),
        }
    }
    /// Plug or unplug the bottom.
    pub fn set_plugged(&mut self, plugged: bool) {
        match self {
            Engine::Serial(w) => w.set_plugged(plugged),
            Engine::Parallel(d) => d.set_plugged(plugged),
            Engine::Distributed(d) => d.set_plugged(plugged),
        }
    }
    /// Change a wall's motion or removal on every world of the engine.
    pub fn change_wall(&mut self, index: usize, change: WallChange) -> Result<(), ConfigError> {
        match self {
            Engine::Serial(w) => w.change_wall(index, change),
            Engine::Parallel(d) => d.change_wall(index, change),
            Engine::Distributed(d) => d.change_wall(index, change),
        }
    }
    /// The state hash (the same for both).
    pub fn state_hash(&self) -> u64 {
        match self {
            Engine::Serial(w) => w.state_hash(),
            Engine::Parallel(d) => d.state_hash(),
            Engine::Distributed(d) => d.state_hash(),
        }
    }
    /// A checkpoint image (always the serial format: restarts with any domain count).
    /// Over processes it is a collective and only rank 0 gets the image (the others an
    /// empty one: only rank 0 writes).
    pub fn checkpoint(&self, extra: &[u8]) -> Vec<u8> {
        match self {
            Engine::Serial(w) => w.checkpoint(extra),
            Engine::Parallel(d) => d.gather().checkpoint(extra),
            Engine::Distributed(d) => d.checkpoint(extra),
        }
    }
    /// The whole state as one world, for reading (a gather when decomposed; a
    /// collective over processes).
    pub fn snapshot(&self) -> Cow<'_, World> {
        match self {
            Engine::Serial(w) => Cow::Borrowed(w),
            Engine::Parallel(d) => Cow::Owned(d.gather()),
            Engine::Distributed(d) => Cow::Owned(d.gather()),
        }
    }
    /// A world with the same plan, clock and walls but no particles.
    pub fn empty_like(&self) -> World {
        let w = match self {
            Engine::Serial(w) => w,
            Engine::Parallel(d) => d.domain_world(0),
            Engine::Distributed(d) => d.world(),
        };
        World::from_states(w.plan().clone(), w.steps(), w.walls(), &[], &[])
    }

    /// Record every contact's force from the next step on (`true`) or stop (for the
    /// contact stress of the coarse-graining; it never changes the trajectory).
    pub fn set_record_contacts(&mut self, on: bool) {
        match self {
            Engine::Serial(w) => w.record_contacts(on),
            Engine::Parallel(d) => d.set_record_contacts(on),
            Engine::Distributed(d) => d.set_record_contacts(on),
        }
    }

    /// The contacts recorded in the last force evaluation (with recording on, see
    /// [`Engine::set_record_contacts`]), from every domain, in their one order
    /// (`cg::fields::sort_records`: the same serially and on any number of domains or
    /// processes). Over processes a collective.
    pub fn contact_records(&self) -> Vec<ContactRecord> {
        let mut records = match self {
            Engine::Serial(w) => w.contact_records().to_vec(),
            Engine::Parallel(d) => (0..d.domain_count())
                .flat_map(|r| d.domain_world(r).contact_records().iter().copied())
                .collect(),
            Engine::Distributed(d) => d.contact_records(),
        };
        crate::cg::fields::sort_records(&mut records);
        records
    }

    /// The worlds holding the particles: the serial world, or every domain's (whose
    /// owned particles, `!is_ghost`, partition the particles, and whose contact records
    /// together are the serial world's). Over processes: only this rank's, which holds
    /// a share of them (so observers that read them are refused with `--mpi`).
    pub fn worlds(&self) -> Vec<&World> {
        match self {
            Engine::Serial(w) => vec![w],
            Engine::Parallel(d) => (0..d.domain_count()).map(|r| d.domain_world(r)).collect(),
            Engine::Distributed(d) => vec![d.world()],
        }
    }

    /// Owned particles per domain.
    pub fn balance(&self) -> Vec<usize> {
        match self {
            Engine::Serial(w) => vec![w.len()],
            Engine::Parallel(d) => d.balance(),
            Engine::Distributed(d) => d.balance(),
        }
    }
}
