//! The hooks a domain decomposition needs: ghosts (copies of particles another domain
//! owns), their per-step updates, retirement in place and the owned states.

use super::particles::RawParticle;
use super::{to_f64_3, World, GHOST, RETIRED};
use crate::plan::Plan;
use crate::walls::Wall;
use alloc::vec::Vec;
use glam::DQuat;

/// What a ghost copy needs from its owner each step (springs travel beside it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhostUpdate {
    /// Identity.
    pub id: u32,
    /// How many springs follow for this particle.
    pub springs: u8,
    /// Position.
    pub pos: [i64; 3],
    /// Momentum after the first half kick.
    pub mom: [i128; 3],
    /// Angular momentum.
    pub ang: [i128; 3],
    /// Orientation.
    pub quat: DQuat,
}

impl World {
    /// The stored states of the owned (neither ghost nor retired) particles, in storage
    /// order.
    pub fn states(&self) -> Vec<RawParticle> {
        (0..self.len())
            .filter(|&k| self.p.flags[k] == 0)
            .map(|k| self.raw(k))
            .collect()
    }

    /// Number of owned (neither ghost nor retired) particles.
    pub fn owned_count(&self) -> usize {
        self.p.flags.iter().filter(|f| **f == 0).count()
    }

    /// A world holding `owned` particles and `ghosts` (copies of particles another
    /// domain owns), at step `steps`, with the walls' runtime state (plug, rotation) of
    /// `walls`. Nothing is computed: the stored forces are those of the last step.
    pub fn from_states(
        plan: Plan,
        steps: u64,
        walls: &[Wall],
        owned: &[RawParticle],
        ghosts: &[RawParticle],
    ) -> World {
        let mut w = World::empty(plan);
        w.walls = walls.to_vec();
        w.plan.models.wall_velocity = w.walls.iter().any(|x| x.rotation.is_some());
        for r in owned {
            w.push_raw(r.clone());
        }
        for r in ghosts {
            w.push_raw(r.clone());
            let last = w.p.flags.len() - 1;
            w.p.flags[last] = GHOST;
        }
        w.set_steps(steps);
        w.rebuild();
        w
    }

    /// Storage slots of the particles with these ids (`None` for ids not present).
    pub fn slots_of(&self, ids: &[u32]) -> Vec<Option<usize>> {
        let mut by_id: Vec<(u32, usize)> = self.p.id.iter().copied().zip(0..).collect();
        by_id.sort_unstable();
        ids.iter()
            .map(|id| {
                by_id
                    .binary_search_by_key(id, |e| e.0)
                    .ok()
                    .map(|k| by_id[k].1)
            })
            .collect()
    }

    /// The moving part of the state of slot k — what a ghost copy needs each step —
    /// with its springs appended to `springs` (returns how many).
    pub fn ghost_update(&self, k: usize, springs: &mut Vec<crate::history::Spring>) -> GhostUpdate {
        let p = &self.p;
        let list = p.springs.get(k);
        if let Some(l) = list {
            springs.extend(l.iter().copied());
        }
        GhostUpdate {
            id: p.id[k],
            springs: list.map_or(0, |l| l.len() as u8),
            pos: p.pos[k],
            mom: p.mom[k],
            ang: p.ang[k],
            quat: p.quat.get(k).copied().unwrap_or(DQuat::IDENTITY),
        }
    }

    /// Apply an owner's [`GhostUpdate`] (with its `springs`) to the ghost at `slot`.
    pub fn apply_ghost_update(
        &mut self,
        slot: usize,
        u: &GhostUpdate,
        springs: &[crate::history::Spring],
    ) {
        debug_assert!(self.p.flags[slot] & GHOST != 0 && self.p.id[slot] == u.id);
        let p = &mut self.p;
        p.pos[slot] = u.pos;
        p.mom[slot] = u.mom;
        p.ang[slot] = u.ang;
        p.vel[slot] = to_f64_3(&u.mom, p.vel_per_mom[slot]);
        p.omega[slot] = to_f64_3(&u.ang, p.omega_per_ang[slot]);
        if let Some(q) = p.quat.get_mut(slot) {
            *q = u.quat;
        }
        if let Some(list) = p.springs.get_mut(slot) {
            list.clear();
            for s in springs {
                // Capacity is the owner's: the copy cannot overflow.
                let _ = list.push(*s);
            }
        }
    }

    /// Whether storage slot k holds a ghost or a retired particle (not owned here).
    pub fn is_ghost(&self, k: usize) -> bool {
        self.p.flags[k] != 0
    }

    /// Retire the particle at `slot`: it stays in storage (slots and the neighbour list
    /// stay valid) but takes no part in anything from now on.
    pub fn retire(&mut self, slot: usize) {
        self.p.flags[slot] |= RETIRED;
    }
}
