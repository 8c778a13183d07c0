//! Particle storage: the structure of arrays, the stored state of one particle
//! ([`RawParticle`]) and the constants derived from it.

use super::{to_f64_3, World};
use crate::history::Spring;
use crate::plan::{sphere_mass, Plan};
use alloc::vec::Vec;
use glam::{DQuat, DVec3};

/// Per-particle arrays (structure of arrays). Index = storage slot, which changes when
/// the neighbour list re-sorts storage by cell; `id` is the identity.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Stable identities.
    pub id: Vec<u32>,
    /// Material indices.
    pub material: Vec<u16>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Positions on the lattice.
    pub pos: Vec<[i64; 3]>,
    /// Momenta, (force unit)(Δt/2) units ([`crate::fixed::Units`]).
    pub mom: Vec<[i64; 3]>,
    /// Angular momenta (half steps), (torque unit)(Δt/2) units.
    pub ang: Vec<[i64; 3]>,
    /// Orientation quaternions (empty unless tracked).
    pub quat: Vec<DQuat>,
    /// Index of each particle's [`Species`] (its constants, shared by every particle of
    /// the same radius and material).
    pub(crate) species: Vec<u32>,
    /// Velocity at the last half step (derived), m/s.
    pub(crate) vel: Vec<DVec3>,
    /// Angular velocity at the last half step (derived), rad/s.
    pub(crate) omega: Vec<DVec3>,
    /// Force accumulators, force units.
    pub(crate) force: Vec<[i64; 3]>,
    /// Torque accumulators, torque units.
    pub(crate) torque: Vec<[i64; 3]>,
    /// Positions at the last neighbour build.
    pub(crate) pos_at_build: Vec<[i64; 3]>,
    /// Per-particle role flags ([`GHOST`], [`RETIRED`]); 0 for an ordinary particle.
    /// Ghosts are copies of particles owned by another domain (not integrated, no wall
    /// forces, excluded from the hash; their state is replaced by the owner's). Retired
    /// particles take no part in anything (a decomposition retires removed particles
    /// until its next refresh instead of reshuffling storage).
    pub flags: Vec<u8>,
}

/// Constants derived from a particle's radius and material (never stored in checkpoints).
pub(crate) struct Derived {
    pub(crate) mass: f64,
    pub(crate) mom_unit: f64,
    pub(crate) ang_unit: f64,
    vel_per_mom: f64,
    omega_per_ang: f64,
    grav: [i64; 3],
}

impl Derived {
    pub(crate) fn of(plan: &Plan, radius: f64, material: u16) -> Derived {
        let density = plan.config.materials[material as usize].density;
        let mass = sphere_mass(radius, density);
        let inertia = 0.4 * mass * radius * radius;
        let half_dt = 0.5 * plan.config.dt;
        let units = &plan.units;
        let mom_unit = units.force_unit() * half_dt; // kg·m/s per momentum unit
        let ang_unit = units.torque_unit() * half_dt; // kg·m²/s per angular-momentum unit
        let g = plan.config.gravity * mass;
        Derived {
            mass,
            mom_unit,
            ang_unit,
            vel_per_mom: mom_unit / mass,
            omega_per_ang: ang_unit / inertia,
            grav: [
                // The Plan keeps every weight below half the contribution limit.
                libm::round(g.x * units.force_scale()) as i64,
                libm::round(g.y * units.force_scale()) as i64,
                libm::round(g.z * units.force_scale()) as i64,
            ],
        }
    }
}

/// The constants every particle of one radius and material shares (derived, never
/// stored): one table entry instead of 64 bytes per particle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Species {
    /// Gravity on the particle, force units.
    pub(crate) grav: [i64; 3],
    /// Radius, m.
    pub(crate) radius: f64,
    /// Mass, kg.
    pub(crate) mass: f64,
    /// Velocity per momentum unit, (m/s)/unit.
    pub(crate) vel_per_mom: f64,
    /// Angular velocity per angular-momentum unit.
    pub(crate) omega_per_ang: f64,
}

impl World {
    /// Compute each contact's r_eff and m_red from its particles (`false`) instead of
    /// looking them up per pair of species (`true`, the default when there are at most 32
    /// species). For tests: both give the same bits.
    #[doc(hidden)]
    pub fn tabulate_pair_constants(&mut self, on: bool) {
        self.pair_table.off = !on;
        self.pair_table.rebuild(&self.species);
    }

    /// The species index of a particle of this radius and material (created if new).
    fn species_for(&mut self, radius: f64, material: u16, d: &Derived) -> u32 {
        let key = (radius.to_bits(), material);
        if let Some(&s) = self.species_index.get(&key) {
            return s;
        }
        let s = self.species.len() as u32;
        self.species.push(Species {
            grav: d.grav,
            radius,
            mass: d.mass,
            vel_per_mom: d.vel_per_mom,
            omega_per_ang: d.omega_per_ang,
        });
        self.species_index.insert(key, s);
        self.pair_table.rebuild(&self.species);
        s
    }
}

/// Most species for which [`PairTable`] keeps a table (32² entries, 16 KiB); above, the
/// constants are computed per contact.
const PAIR_TABLE_SPECIES: usize = 32;

/// The equivalent radius r_a r_b/(r_a+r_b) and reduced mass m_a m_b/(m_a+m_b) of a
/// contact (symmetric in a and b, bit for bit: both are products and sums of the two).
#[inline(always)]
pub(crate) fn pair_constants(ra: f64, rb: f64, ma: f64, mb: f64) -> [f64; 2] {
    [ra * rb / (ra + rb), ma * mb / (ma + mb)]
}

/// [`pair_constants`] of every pair of species, when there are few species (every
/// scene of equal spheres, or a few sizes): a lookup instead of two divisions per
/// contact, and no per-candidate storage. With many species (a continuous size
/// distribution) the table is empty and each contact computes them from the particles'
/// radii and masses — the same expression on the same values, so the same bits.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairTable {
    /// Species count when tabulated, 0 otherwise.
    n: usize,
    /// `[r_eff, m_red]` of species (a, b) at a·n + b.
    constants: Vec<[f64; 2]>,
    /// Never tabulate (tests: both ways give the same bits).
    pub(crate) off: bool,
}

impl PairTable {
    pub(crate) fn rebuild(&mut self, species: &[Species]) {
        self.constants.clear();
        let n = species.len();
        if n > PAIR_TABLE_SPECIES || self.off {
            self.n = 0;
            return;
        }
        self.n = n;
        for a in species {
            for b in species {
                self.constants
                    .push(pair_constants(a.radius, b.radius, a.mass, b.mass));
            }
        }
    }

    /// The constants of the pair at storage slots a and b.
    #[inline(always)]
    pub(crate) fn get(
        &self,
        a: usize,
        b: usize,
        species: &[u32],
        radius: &[f64],
        mass: &[f64],
    ) -> [f64; 2] {
        match self.n {
            0 => pair_constants(radius[a], radius[b], mass[a], mass[b]),
            n => self.constants[species[a] as usize * n + species[b] as usize],
        }
    }

    /// The constants when every particle is of one species.
    #[inline(always)]
    pub(crate) fn single(&self) -> Option<[f64; 2]> {
        (self.n == 1).then(|| self.constants[0])
    }

    /// Bytes of the table.
    pub(crate) fn bytes(&self) -> usize {
        self.constants.len() * core::mem::size_of::<[f64; 2]>()
    }
}

/// The stored state of one particle: what a checkpoint holds and what domains of a
/// decomposition send each other (everything else is derived from it).
#[derive(Clone, Debug, PartialEq)]
pub struct RawParticle {
    /// Identity.
    pub id: u32,
    /// Material index.
    pub material: u16,
    /// Radius, m.
    pub radius: f64,
    /// Position on the lattice.
    pub pos: [i64; 3],
    /// Momentum, (force unit)(Δt/2) units.
    pub mom: [i64; 3],
    /// Angular momentum (half step), (torque unit)(Δt/2) units.
    pub ang: [i64; 3],
    /// Force of the last evaluation, force units (the next half kick uses it).
    pub force: [i64; 3],
    /// Torque of the last evaluation, torque units.
    pub torque: [i64; 3],
    /// Orientation (identity when not tracked).
    pub quat: DQuat,
    /// Tangential springs this particle owns (its contacts with higher ids and with
    /// walls), sorted by key.
    pub springs: Vec<Spring>,
}

/// Apply `$body` to every per-particle array of `$p` (bound as `$v`), so that operations
/// that must touch all of them (re-sorting, removal) cannot forget one.
macro_rules! each_array {
    ($p:expr, $v:ident => $body:expr) => {{
        {
            let $v = &mut $p.id;
            $body;
        }
        {
            let $v = &mut $p.material;
            $body;
        }
        {
            let $v = &mut $p.radius;
            $body;
        }
        {
            let $v = &mut $p.mass;
            $body;
        }
        {
            let $v = &mut $p.pos;
            $body;
        }
        {
            let $v = &mut $p.mom;
            $body;
        }
        {
            let $v = &mut $p.ang;
            $body;
        }
        {
            let $v = &mut $p.quat;
            $body;
        }
        {
            let $v = &mut $p.species;
            $body;
        }
        {
            let $v = &mut $p.vel;
            $body;
        }
        {
            let $v = &mut $p.omega;
            $body;
        }
        {
            let $v = &mut $p.force;
            $body;
        }
        {
            let $v = &mut $p.torque;
            $body;
        }
        {
            let $v = &mut $p.pos_at_build;
            $body;
        }
        {
            let $v = &mut $p.flags;
            $body;
        }
    }};
}
pub(crate) use each_array;

impl World {
    /// Append one particle's stored state and its derived values.
    pub(crate) fn push_raw(&mut self, r: RawParticle) {
        self.detach_springs();
        if self.plan.models.tangential {
            self.history
                .loose
                .extend(r.springs.iter().map(|s| (r.id, *s)));
        }
        let d = Derived::of(&self.plan, r.radius, r.material);
        let s = self.species_for(r.radius, r.material, &d);
        let p = &mut self.p;
        p.id.push(r.id);
        p.material.push(r.material);
        p.radius.push(r.radius);
        p.mass.push(d.mass);
        p.pos.push(r.pos);
        p.mom.push(r.mom);
        p.ang.push(r.ang);
        if self.plan.models.orientation {
            p.quat.push(r.quat);
        }
        p.species.push(s);
        p.vel.push(to_f64_3(&r.mom, d.vel_per_mom));
        p.omega.push(to_f64_3(&r.ang, d.omega_per_ang));
        p.force.push(r.force);
        p.torque.push(r.torque);
        p.pos_at_build.push(r.pos);
        p.flags.push(0);
        self.needs_build = true;
    }

    /// The stored state of the particle at storage index k (its springs are found by a
    /// scan of the candidate lists: use [`World::states`] for many particles).
    pub fn raw(&self, k: usize) -> RawParticle {
        let mut r = self.raw_without_springs(k);
        if self.plan.models.tangential {
            r.springs = self.springs(k);
        }
        r
    }

    /// [`World::raw`] without the springs.
    pub(crate) fn raw_without_springs(&self, k: usize) -> RawParticle {
        let p = &self.p;
        RawParticle {
            id: p.id[k],
            material: p.material[k],
            radius: p.radius[k],
            pos: p.pos[k],
            mom: p.mom[k],
            ang: p.ang[k],
            force: p.force[k],
            torque: p.torque[k],
            quat: p.quat.get(k).copied().unwrap_or(DQuat::IDENTITY),
            springs: Vec::new(),
        }
    }
}
