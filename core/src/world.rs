//! The World: particle state in structure-of-arrays form, walls, contact history and
//! the neighbour list. [`World::step`] is the serial reference — the one definition of
//! the physics.
//!
//! State representation (all of it integers except the contact springs):
//! * position: i64 on the 2^-52 m lattice;
//! * momentum: i128 in units of (2^-64 N)·(Δt/2), so each half kick adds the integer
//!   force exactly and pairwise forces, being exact negatives, conserve momentum exactly;
//! * angular momentum: i128 in units of (2^-80 N·m)·(Δt/2), at half steps (leap-frog);
//! * orientation: unit quaternion (only when the plan tracks it);
//! * springs: f64 tangential displacement per contact, keyed by identity.
//!
//! Velocities and angular velocities are f64 values derived from the momenta.

use crate::config::ParticleInit;
use crate::contact::{hertz_mindlin_force, ContactForce, ContactPoint};
use crate::error::{ConfigError, StepError};
use crate::fixed::{
    force_to_fixed, i128_to_f64, lattice_to_metres, metres_to_lattice, round_small, sqrt,
    torque_to_fixed, trunc_i128, FORCE_SCALE, FORCE_UNIT, POS_SCALE, POS_UNIT, STEP_LIMIT,
    TORQUE_UNIT,
};
use crate::grid::{apply_swaps, permutation_swaps, NeighbourList};
use crate::hash::StateHasher;
use crate::history::{drop_stale, spring_for, SpringList, WALL_KEY};
use crate::plan::{sphere_mass, Plan};
use crate::walls::{Kinematics, Wall};
use alloc::format;
use alloc::vec::Vec;
use glam::{DQuat, DVec3};

/// [`Particles::flags`] bit: a ghost.
pub const GHOST: u8 = 1;
/// [`Particles::flags`] bit: retired (removed, awaiting the decomposition's refresh).
pub const RETIRED: u8 = 2;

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
    /// Momenta, (2^-64 N)(Δt/2) units.
    pub mom: Vec<[i128; 3]>,
    /// Angular momenta (half steps), (2^-80 N·m)(Δt/2) units.
    pub ang: Vec<[i128; 3]>,
    /// Orientation quaternions (empty unless tracked).
    pub quat: Vec<DQuat>,
    /// Tangential springs owned by each particle (empty unless friction is modelled).
    pub springs: Vec<SpringList>,
    /// Gravity on each particle, force units.
    grav: Vec<[i128; 3]>,
    /// Velocity per momentum unit, (m/s)/unit.
    vel_per_mom: Vec<f64>,
    /// Angular velocity per angular-momentum unit.
    omega_per_ang: Vec<f64>,
    /// Velocity at the last half step (derived), m/s.
    vel: Vec<DVec3>,
    /// Angular velocity at the last half step (derived), rad/s.
    omega: Vec<DVec3>,
    /// Force accumulators, force units.
    force: Vec<[i128; 3]>,
    /// Torque accumulators, torque units.
    torque: Vec<[i128; 3]>,
    /// Positions at the last neighbour build.
    pos_at_build: Vec<[i64; 3]>,
    /// Per-particle role flags ([`GHOST`], [`RETIRED`]); 0 for an ordinary particle.
    /// Ghosts are copies of particles owned by another domain (not integrated, no wall
    /// forces, excluded from the hash; their state is replaced by the owner's). Retired
    /// particles take no part in anything (a decomposition retires removed particles
    /// until its next refresh instead of reshuffling storage).
    pub flags: Vec<u8>,
}

/// A DEM world: the serial reference.
#[derive(Clone, Debug)]
pub struct World {
    plan: Plan,
    p: Particles,
    walls: Vec<Wall>,
    frames: Vec<Kinematics>,
    origin: [i64; 3],
    grid: NeighbourList,
    needs_build: bool,
    steps: u64,
    contacts: usize,
    /// Contact forces of the last evaluation, when recording is on (coarse-graining).
    records: Option<Vec<ContactRecord>>,
    /// f64 sums of the fast accumulation mode (empty in the default fixed mode).
    float_force: Vec<DVec3>,
    float_torque: Vec<DVec3>,
    // Scratch kept between builds so the step does not allocate in steady state.
    visited: Vec<bool>,
    swaps: Vec<(u32, u32)>,
}

#[inline(always)]
fn rel_metres(a: &[i64; 3], b: &[i64; 3]) -> DVec3 {
    DVec3::new(
        a[0].wrapping_sub(b[0]) as f64 * POS_UNIT,
        a[1].wrapping_sub(b[1]) as f64 * POS_UNIT,
        a[2].wrapping_sub(b[2]) as f64 * POS_UNIT,
    )
}

#[inline(always)]
fn fixed3(v: DVec3, to_fixed: fn(f64) -> Option<i128>) -> Option<[i128; 3]> {
    Some([to_fixed(v.x)?, to_fixed(v.y)?, to_fixed(v.z)?])
}

#[inline(always)]
fn add3(acc: &mut [i128; 3], v: &[i128; 3]) {
    acc[0] = acc[0].wrapping_add(v[0]);
    acc[1] = acc[1].wrapping_add(v[1]);
    acc[2] = acc[2].wrapping_add(v[2]);
}

#[inline(always)]
fn sub3(acc: &mut [i128; 3], v: &[i128; 3]) {
    acc[0] = acc[0].wrapping_sub(v[0]);
    acc[1] = acc[1].wrapping_sub(v[1]);
    acc[2] = acc[2].wrapping_sub(v[2]);
}

#[inline(always)]
fn to_f64_3(v: &[i128; 3], scale: f64) -> DVec3 {
    DVec3::new(
        i128_to_f64(v[0]) * scale,
        i128_to_f64(v[1]) * scale,
        i128_to_f64(v[2]) * scale,
    )
}

/// Geometry of a particle pair: normal from j to i, overlap and centre distance.
#[inline(always)]
pub fn pair_overlap(pi: &[i64; 3], pj: &[i64; 3], ri: f64, rj: f64) -> Option<(DVec3, f64)> {
    let rsum = ri + rj;
    let d = rel_metres(pi, pj);
    if d.x.abs() >= rsum || d.y.abs() >= rsum || d.z.abs() >= rsum {
        return None;
    }
    let d2 = d.dot(d);
    if !(d2 < rsum * rsum) {
        return None;
    }
    let dist = sqrt(d2);
    let n = if dist > 0.0 {
        d * (1.0 / dist)
    } else {
        DVec3::Z
    };
    Some((n, rsum - dist))
}

/// Constants derived from a particle's radius and material (never stored in checkpoints).
struct Derived {
    mass: f64,
    mom_unit: f64,
    ang_unit: f64,
    vel_per_mom: f64,
    omega_per_ang: f64,
    grav: [i128; 3],
}

impl Derived {
    fn of(plan: &Plan, radius: f64, material: u16) -> Derived {
        let density = plan.config.materials[material as usize].density;
        let mass = sphere_mass(radius, density);
        let inertia = 0.4 * mass * radius * radius;
        let half_dt = 0.5 * plan.config.dt;
        let mom_unit = FORCE_UNIT * half_dt; // kg·m/s per momentum unit
        let ang_unit = TORQUE_UNIT * half_dt; // kg·m²/s per angular-momentum unit
        let g = plan.config.gravity * mass;
        Derived {
            mass,
            mom_unit,
            ang_unit,
            vel_per_mom: mom_unit / mass,
            omega_per_ang: ang_unit / inertia,
            grav: [
                trunc_i128(libm::round(g.x * FORCE_SCALE)),
                trunc_i128(libm::round(g.y * FORCE_SCALE)),
                trunc_i128(libm::round(g.z * FORCE_SCALE)),
            ],
        }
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
    /// Momentum, (2^-64 N)(Δt/2) units.
    pub mom: [i128; 3],
    /// Angular momentum (half step), (2^-80 N·m)(Δt/2) units.
    pub ang: [i128; 3],
    /// Force of the last evaluation, force units (the next half kick uses it).
    pub force: [i128; 3],
    /// Torque of the last evaluation, torque units.
    pub torque: [i128; 3],
    /// Orientation (identity when not tracked).
    pub quat: DQuat,
    /// Tangential springs this particle owns.
    pub springs: SpringList,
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
            let $v = &mut $p.springs;
            $body;
        }
        {
            let $v = &mut $p.grav;
            $body;
        }
        {
            let $v = &mut $p.vel_per_mom;
            $body;
        }
        {
            let $v = &mut $p.omega_per_ang;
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

/// One contact of the last force evaluation (recorded only when asked for, see
/// [`World::record_contacts`]): what the contact stress of a coarse-graining needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// The particle the force acts on (the lower id of a pair).
    pub i: u32,
    /// The partner: a particle id, or `history::WALL_KEY + wall index`.
    pub j: u32,
    /// Force on i, N (j gets its negative).
    pub force: DVec3,
    /// Centre of i relative to the silo axis point, m.
    pub centre_i: DVec3,
    /// Centre of j (particle) or the contact point (wall), relative to the axis point, m.
    pub other: DVec3,
}

/// A particle taken out of the world by [`World::remove_where`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Removed {
    /// Its id.
    pub id: u32,
    /// Its mass, kg.
    pub mass: f64,
    /// Its radius, m.
    pub radius: f64,
    /// Its centre, m.
    pub position: DVec3,
    /// Its velocity, m/s.
    pub velocity: DVec3,
}

impl World {
    /// Append one particle's stored state and its derived values.
    pub(crate) fn push_raw(&mut self, r: RawParticle) {
        let d = Derived::of(&self.plan, r.radius, r.material);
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
        if self.plan.models.tangential {
            p.springs.push(r.springs);
        }
        p.grav.push(d.grav);
        p.vel_per_mom.push(d.vel_per_mom);
        p.omega_per_ang.push(d.omega_per_ang);
        p.vel.push(to_f64_3(&r.mom, d.vel_per_mom));
        p.omega.push(to_f64_3(&r.ang, d.omega_per_ang));
        p.force.push(r.force);
        p.torque.push(r.torque);
        p.pos_at_build.push(r.pos);
        p.flags.push(0);
        self.needs_build = true;
    }

    /// The stored state of the particle at storage index k.
    pub fn raw(&self, k: usize) -> RawParticle {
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
            springs: p.springs.get(k).cloned().unwrap_or_default(),
        }
    }

    /// An empty world for `plan` (particles added by the caller).
    pub(crate) fn empty(plan: Plan) -> World {
        let origin_m = plan.config.origin;
        let origin = [
            metres_to_lattice(origin_m.x).expect("validated by the plan"),
            metres_to_lattice(origin_m.y).expect("validated by the plan"),
            metres_to_lattice(origin_m.z).expect("validated by the plan"),
        ];
        let walls = plan.config.walls.clone();
        World {
            frames: alloc::vec![Kinematics::REST; walls.len()],
            walls,
            plan,
            p: Particles::default(),
            origin,
            grid: NeighbourList::default(),
            needs_build: true,
            steps: 0,
            contacts: 0,
            records: None,
            float_force: Vec::new(),
            float_torque: Vec::new(),
            visited: Vec::new(),
            swaps: Vec::new(),
        }
    }

    /// Set the step counter (checkpoint restore) and refresh what depends on time.
    pub(crate) fn set_steps(&mut self, steps: u64) {
        self.steps = steps;
        self.update_frames();
    }

    /// Mutable walls (checkpoint restore).
    pub(crate) fn walls_mut(&mut self) -> &mut Vec<Wall> {
        &mut self.walls
    }

    /// Remove every particle for which `pred(world, storage index)` holds; each removed
    /// particle is appended to `out`. Springs other particles hold with it are dropped at
    /// the next step (they are no longer touched). Forces a neighbour rebuild.
    pub fn remove_where(
        &mut self,
        mut pred: impl FnMut(&World, usize) -> bool,
        out: &mut Vec<Removed>,
    ) {
        let mut k = 0;
        while k < self.len() {
            if pred(self, k) {
                out.push(Removed {
                    id: self.p.id[k],
                    mass: self.p.mass[k],
                    radius: self.p.radius[k],
                    position: self.position(k),
                    velocity: self.velocity(k),
                });
                each_array!(self.p, v => if !v.is_empty() { v.swap_remove(k); });
                self.needs_build = true;
            } else {
                k += 1;
            }
        }
    }

    /// Add a particle (validated like the initial ones; its id must be new). Its force
    /// at the current time is taken as zero until the next step computes it.
    pub fn insert(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        if self.p.id.contains(&init.id) {
            return Err(ConfigError::new(
                "particles.id",
                init.id,
                "an id not in use",
            ));
        }
        self.push_particle(init)
    }

    /// Set (or clear) the rotation schedule of wall `index` from now on.
    pub fn set_wall_rotation(
        &mut self,
        index: usize,
        rotation: Option<crate::walls::FrequencySchedule>,
    ) -> Result<(), ConfigError> {
        if index >= self.walls.len() {
            return Err(ConfigError::new(
                "wall index",
                index,
                format!("below {}", self.walls.len()),
            ));
        }
        if let Some(s) = &rotation {
            crate::plan::schedule_ok(&format!("walls[{index}].rotation"), s)?;
            if let crate::walls::WallShape::Plane(pl) = &self.walls[index].shape {
                if !(pl.normal[0] == 0.0 && pl.normal[1] == 0.0) {
                    return Err(ConfigError::new(
                        format!("walls[{index}].rotation"),
                        "set on a non-horizontal plane",
                        "rotation only for cylinders, bottoms and planes with normal ±z",
                    ));
                }
            }
        }
        self.walls[index].rotation = rotation;
        self.plan.models.wall_velocity = self.walls.iter().any(|w| w.rotation.is_some());
        self.update_frames();
        Ok(())
    }

    /// Create a world from a plan and particles (validated here).
    pub fn new(plan: Plan, particles: &[ParticleInit]) -> Result<World, ConfigError> {
        let mut w = World::empty(plan);
        let mut ids: Vec<u32> = particles.iter().map(|p| p.id).collect();
        ids.sort_unstable();
        if let Some(d) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(ConfigError::new("particles.id", d[0], "unique ids"));
        }
        for init in particles {
            w.push_particle(init)?;
        }
        w.update_frames();
        w.rebuild();
        w.compute_forces().map_err(|e| {
            ConfigError::new(
                "particles",
                format!("initial forces: {e}"),
                "a start without blow-up",
            )
        })?;
        // Leap-frog start: ω at t = Δt/2 from the initial torque.
        if w.plan.models.rotation {
            for k in 0..w.p.id.len() {
                let t = w.p.torque[k];
                add3(&mut w.p.ang[k], &t);
                w.p.omega[k] = to_f64_3(&w.p.ang[k], w.p.omega_per_ang[k]);
            }
        }
        Ok(w)
    }

    fn push_particle(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        let field = |name: &str| format!("particles[id={}].{name}", init.id);
        let n_mat = self.plan.material_count();
        if init.material as usize >= n_mat {
            return Err(ConfigError::new(
                field("material"),
                init.material,
                format!("an index below {n_mat}"),
            ));
        }
        let (r_min, r_max) = self.plan.radius_range;
        if !(init.radius >= r_min && init.radius <= r_max) {
            return Err(ConfigError::new(
                field("radius"),
                init.radius,
                format!("within the plan's radius range [{r_min}, {r_max}] m"),
            ));
        }
        if init.id >= WALL_KEY {
            return Err(ConfigError::new(
                field("id"),
                init.id,
                format!("an id below {WALL_KEY}"),
            ));
        }
        let mut pos = [0i64; 3];
        for k in 0..3 {
            let x = init.position[k];
            pos[k] = metres_to_lattice(x).ok_or_else(|| {
                ConfigError::new(
                    field(&format!("position[{k}]")),
                    x,
                    "a finite |x| <= 2000 m",
                )
            })?;
            if !init.velocity[k].is_finite() || init.velocity[k].abs() > 1e4 {
                return Err(ConfigError::new(
                    field(&format!("velocity[{k}]")),
                    init.velocity[k],
                    "a finite |v| <= 1e4 m/s",
                ));
            }
            if !init.angular_velocity[k].is_finite() || init.angular_velocity[k].abs() > 1e7 {
                return Err(ConfigError::new(
                    field(&format!("angular_velocity[{k}]")),
                    init.angular_velocity[k],
                    "a finite |ω| <= 1e7 rad/s",
                ));
            }
        }
        let d = Derived::of(&self.plan, init.radius, init.material);
        let inertia = 0.4 * d.mass * init.radius * init.radius;
        let mom = init.velocity * d.mass / d.mom_unit;
        let ang = init.angular_velocity * inertia / d.ang_unit;
        let round3 = |v: DVec3| {
            [
                trunc_i128(libm::round(v.x)),
                trunc_i128(libm::round(v.y)),
                trunc_i128(libm::round(v.z)),
            ]
        };
        self.push_raw(RawParticle {
            id: init.id,
            material: init.material,
            radius: init.radius,
            pos,
            mom: round3(mom),
            ang: round3(ang),
            force: [0; 3],
            torque: [0; 3],
            quat: DQuat::IDENTITY,
            springs: SpringList::new(),
        });
        self.needs_build = true;
        Ok(())
    }

    /// The plan this world runs.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.p.id.len()
    }
    /// Whether the world has no particles.
    pub fn is_empty(&self) -> bool {
        self.p.id.is_empty()
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Simulated time t = steps·Δt, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.plan.config.dt
    }
    /// The particle arrays (read-only).
    pub fn particles(&self) -> &Particles {
        &self.p
    }
    /// Contacts (pair and wall) found in the last force evaluation.
    pub fn contact_count(&self) -> usize {
        self.contacts
    }
    /// Neighbour-list builds so far.
    pub fn neighbour_builds(&self) -> u64 {
        self.grid.builds
    }
    /// Candidate pairs in the current neighbour list.
    pub fn candidate_pairs(&self) -> &[[u32; 2]] {
        &self.grid.pairs
    }
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// Close or open the plug of every bottom wall.
    pub fn set_plugged(&mut self, plugged: bool) {
        for w in &mut self.walls {
            if let crate::walls::WallShape::Bottom(b) = &mut w.shape {
                b.plugged = plugged;
            }
        }
    }
    /// Storage index of the particle with `id` (linear search).
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.p.id.iter().position(|&x| x == id)
    }
    /// Centre of the particle at storage index k, m.
    pub fn position(&self, k: usize) -> DVec3 {
        let x = self.p.pos[k];
        DVec3::new(
            lattice_to_metres(x[0]),
            lattice_to_metres(x[1]),
            lattice_to_metres(x[2]),
        )
    }
    /// Velocity at the current (integer) time, m/s.
    pub fn velocity(&self, k: usize) -> DVec3 {
        to_f64_3(&self.p.mom[k], self.p.vel_per_mom[k])
    }
    /// Angular velocity at the current half step t + Δt/2 (leap-frog), rad/s.
    pub fn angular_velocity(&self, k: usize) -> DVec3 {
        to_f64_3(&self.p.ang[k], self.p.omega_per_ang[k])
    }
    /// Orientation (identity when not tracked).
    pub fn orientation(&self, k: usize) -> DQuat {
        self.p.quat.get(k).copied().unwrap_or(DQuat::IDENTITY)
    }
    /// Total momentum in exact integer units of (2^-64 N)(Δt/2).
    pub fn momentum_fixed(&self) -> [i128; 3] {
        let mut s = [0i128; 3];
        for (m, f) in self.p.mom.iter().zip(&self.p.flags) {
            if *f == 0 {
                add3(&mut s, m);
            }
        }
        s
    }
    /// Force on particle k in the last evaluation (without gravity), N.
    pub fn contact_force(&self, k: usize) -> DVec3 {
        to_f64_3(&self.p.force[k], FORCE_UNIT)
    }
    /// Silo axis point on the lattice.
    pub fn origin_lattice(&self) -> [i64; 3] {
        self.origin
    }

    fn update_frames(&mut self) {
        let t = self.time();
        for (f, w) in self.frames.iter_mut().zip(&self.walls) {
            *f = Kinematics::at(w.rotation.as_ref(), t);
        }
    }

    /// Whether forces are summed in the fast (order-dependent) float mode.
    pub fn float_mode(&self) -> bool {
        self.plan.accumulation == crate::plan::Accumulation::Float
    }

    /// Record every contact's force from the next evaluation on (`true`) or stop.
    pub fn record_contacts(&mut self, on: bool) {
        self.records = if on { Some(Vec::new()) } else { None };
    }

    /// The contacts of the last evaluation (empty unless recording).
    pub fn contact_records(&self) -> &[ContactRecord] {
        self.records.as_deref().unwrap_or(&[])
    }

    /// Re-sort storage by cell and rebuild the candidate list now (never changes the
    /// trajectory; for benchmarks and tools).
    pub fn force_rebuild(&mut self) {
        self.rebuild();
    }

    /// Re-sort storage by cell and rebuild the candidate list.
    fn rebuild(&mut self) {
        let (_, r_max) = self.plan.radius_range;
        let skin = self.plan.skin;
        let cell = libm::ceil((2.0 * r_max + skin) * POS_SCALE) as i64;
        let order = self.grid.sort(&self.p.pos, cell);
        permutation_swaps(order, &mut self.visited, &mut self.swaps);
        let s = &self.swaps;
        let p = &mut self.p;
        each_array!(p, v => if !v.is_empty() { apply_swaps(v, s) });
        p.pos_at_build.copy_from_slice(&p.pos);
        self.grid.build_pairs(&p.pos, &p.radius, &p.mass, skin);
        self.needs_build = false;
    }

    /// Advance one step Δt: velocity Verlet for translation, Fincham's leap-frog for
    /// rotation. On error the world is left mid-step and must not be stepped again.
    ///
    /// The step is three phases, public so that a domain decomposition can exchange
    /// ghosts between them: [`World::step_begin`], [`World::step_forces`],
    /// [`World::step_end`].
    pub fn step(&mut self) -> Result<(), StepError> {
        let moved = self.step_begin()?;
        self.step_forces(moved)?;
        self.step_end();
        Ok(())
    }

    /// Phase 1: half kick with the last forces and drift, for owned particles. Returns
    /// whether a particle has moved half a skin since the last neighbour build.
    pub fn step_begin(&mut self) -> Result<bool, StepError> {
        let dt = self.plan.config.dt;
        let drift_scale = dt * POS_SCALE; // lattice steps per (m/s)
        let half_skin = 0.5 * self.plan.skin * (1.0 - 1e-9) * POS_SCALE;
        let half_skin2 = half_skin * half_skin;
        let mut moved = false;
        let p = &mut self.p;
        for k in 0..p.id.len() {
            if p.flags[k] != 0 {
                continue;
            }
            let mom = &mut p.mom[k];
            add3(mom, &p.force[k]);
            add3(mom, &p.grav[k]);
            let v = to_f64_3(mom, p.vel_per_mom[k]);
            p.vel[k] = v;
            let d = v * drift_scale;
            if !(d.x.abs() < STEP_LIMIT && d.y.abs() < STEP_LIMIT && d.z.abs() < STEP_LIMIT) {
                return Err(StepError::RunawayParticle { id: p.id[k] });
            }
            let x = &mut p.pos[k];
            x[0] = x[0].wrapping_add(round_small(d.x));
            x[1] = x[1].wrapping_add(round_small(d.y));
            x[2] = x[2].wrapping_add(round_small(d.z));
            let b = &p.pos_at_build[k];
            let m = DVec3::new(
                x[0].wrapping_sub(b[0]) as f64,
                x[1].wrapping_sub(b[1]) as f64,
                x[2].wrapping_sub(b[2]) as f64,
            );
            if m.dot(m) >= half_skin2 {
                moved = true;
            }
        }
        if self.plan.models.orientation {
            for k in 0..p.id.len() {
                if p.flags[k] == 0 {
                    p.quat[k] = fincham_orientation(p.quat[k], p.omega[k], dt);
                }
            }
        }
        Ok(moved)
    }

    /// Phase 2: advance the clock, rebuild the neighbour list if `moved` (or the
    /// particle set changed), and evaluate every contact.
    pub fn step_forces(&mut self, moved: bool) -> Result<(), StepError> {
        self.steps += 1;
        self.update_frames();
        if moved || self.needs_build {
            self.rebuild();
        }
        self.compute_forces()
    }

    /// Phase 3: second half kick, angular leap-frog and stale-spring removal, for owned
    /// particles.
    pub fn step_end(&mut self) {
        let stamp = self.steps as u32;
        let rotation = self.plan.models.rotation;
        let tangential = self.plan.models.tangential;
        let p = &mut self.p;
        for k in 0..p.id.len() {
            if p.flags[k] != 0 {
                continue;
            }
            let mom = &mut p.mom[k];
            add3(mom, &p.force[k]);
            add3(mom, &p.grav[k]);
            if rotation {
                let t = p.torque[k];
                let two_t = [
                    t[0].wrapping_shl(1),
                    t[1].wrapping_shl(1),
                    t[2].wrapping_shl(1),
                ];
                add3(&mut p.ang[k], &two_t);
                p.omega[k] = to_f64_3(&p.ang[k], p.omega_per_ang[k]);
            }
            if tangential {
                drop_stale(&mut p.springs[k], stamp);
            }
        }
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), StepError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Zero the accumulators and add every pair and wall contact.
    fn compute_forces(&mut self) -> Result<(), StepError> {
        let dt = self.plan.config.dt;
        let stamp = self.steps as u32;
        let tangential = self.plan.models.tangential;
        let nm = self.plan.material_count();
        let laws = &self.plan.laws;
        let wall_laws = &self.plan.wall_laws;
        let p = &mut self.p;
        for f in p.force.iter_mut() {
            *f = [0; 3];
        }
        for t in p.torque.iter_mut() {
            *t = [0; 3];
        }
        let mut contacts = 0usize;
        let mut error: Option<StepError> = None;
        let origin = self.origin;
        let mut records = self.records.take();
        if let Some(r) = records.as_mut() {
            r.clear();
        }
        let float = self.plan.accumulation == crate::plan::Accumulation::Float;
        if float {
            self.float_force.clear();
            self.float_force.resize(p.id.len(), DVec3::ZERO);
            self.float_torque.clear();
            self.float_torque.resize(p.id.len(), DVec3::ZERO);
        }
        for (&[a, b], &[r_eff, reduced_mass]) in self.grid.pairs.iter().zip(&self.grid.constants) {
            let (a, b) = (a as usize, b as usize);
            let (fa, fb) = (p.flags[a], p.flags[b]);
            if (fa & fb & GHOST) != 0 || ((fa | fb) & RETIRED) != 0 {
                continue;
            }
            // Canonical orientation: the lower id is i, so both sides get the same bits.
            let (i, j) = if p.id[a] < p.id[b] { (a, b) } else { (b, a) };
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let Some((n, overlap)) = pair_overlap(&p.pos[i], &p.pos[j], ri, rj) else {
                continue;
            };
            contacts += 1;
            let ai = ri - 0.5 * overlap;
            let aj = rj - 0.5 * overlap;
            let c = ContactPoint {
                normal: n,
                overlap,
                relative_velocity: p.vel[i]
                    - p.vel[j]
                    - (p.omega[i] * ai + p.omega[j] * aj).cross(n),
                r_eff,
                reduced_mass,
            };
            let law = &laws[p.material[i] as usize * nm + p.material[j] as usize];
            let f: ContactForce = if tangential {
                let Some(s) = spring_for(&mut p.springs[i], p.id[j], stamp) else {
                    error.get_or_insert(StepError::TooManyContacts { id: p.id[i] });
                    continue;
                };
                hertz_mindlin_force(law, &c, Some(&mut s.xi), dt)
            } else {
                hertz_mindlin_force(law, &c, None, dt)
            };
            if let Some(r) = records.as_mut() {
                // Owned-ghost pairs are recorded by both domains; the owner of i keeps it.
                if p.flags[i] == 0 {
                    r.push(ContactRecord {
                        i: p.id[i],
                        j: p.id[j],
                        force: f.normal + f.tangential,
                        centre_i: rel_metres(&p.pos[i], &origin),
                        other: rel_metres(&p.pos[j], &origin),
                    });
                }
            }
            if float {
                let ft = f.normal + f.tangential;
                self.float_force[i] += ft;
                self.float_force[j] -= ft;
                if tangential {
                    let c = n.cross(f.tangential);
                    self.float_torque[i] += c * -ai;
                    self.float_torque[j] += c * -aj;
                }
                continue;
            }
            let Some(fi) = fixed3(f.normal + f.tangential, force_to_fixed) else {
                error.get_or_insert(StepError::ForceOutOfRange {
                    id: p.id[i],
                    partner: p.id[j],
                });
                continue;
            };
            add3(&mut p.force[i], &fi);
            sub3(&mut p.force[j], &fi);
            if tangential {
                // τ_i = b_i × F with b_i = −a_i n̂; τ_j = b_j × (−F) with b_j = +a_j n̂.
                let c = n.cross(f.tangential);
                let Some(ti) = fixed3(c * -ai, torque_to_fixed) else {
                    error.get_or_insert(StepError::ForceOutOfRange {
                        id: p.id[i],
                        partner: p.id[j],
                    });
                    continue;
                };
                // Equal lever arms (equal radii) give the same torque: convert once.
                let tj = if aj == ai {
                    ti
                } else if let Some(tj) = fixed3(c * -aj, torque_to_fixed) {
                    tj
                } else {
                    error.get_or_insert(StepError::ForceOutOfRange {
                        id: p.id[i],
                        partner: p.id[j],
                    });
                    continue;
                };
                add3(&mut p.torque[i], &ti);
                add3(&mut p.torque[j], &tj);
            }
        }
        let wall_velocity = self.plan.models.wall_velocity;
        for k in 0..p.id.len() {
            if p.flags[k] != 0 {
                continue;
            }
            let rel = rel_metres(&p.pos[k], &self.origin);
            let r = p.radius[k];
            for (w, wall) in self.walls.iter().enumerate() {
                let frame = &self.frames[w];
                let Some(wc) = wall.touch(rel, r, frame) else {
                    continue;
                };
                contacts += 1;
                let n = wc.normal;
                let a = r - 0.5 * wc.overlap;
                let v_wall = if wall_velocity && wall.rotation.is_some() {
                    Wall::surface_velocity(frame, rel - n * a)
                } else {
                    DVec3::ZERO
                };
                let c = ContactPoint {
                    normal: n,
                    overlap: wc.overlap,
                    relative_velocity: p.vel[k] - v_wall - (p.omega[k] * a).cross(n),
                    r_eff: r,
                    reduced_mass: p.mass[k],
                };
                let law = &wall_laws[w * nm + p.material[k] as usize];
                let key = WALL_KEY + w as u32;
                let f = if tangential {
                    let Some(s) = spring_for(&mut p.springs[k], key, stamp) else {
                        error.get_or_insert(StepError::TooManyContacts { id: p.id[k] });
                        continue;
                    };
                    hertz_mindlin_force(law, &c, Some(&mut s.xi), dt)
                } else {
                    hertz_mindlin_force(law, &c, None, dt)
                };
                if let Some(r) = records.as_mut() {
                    r.push(ContactRecord {
                        i: p.id[k],
                        j: key,
                        force: f.normal + f.tangential,
                        centre_i: rel,
                        other: rel - n * a,
                    });
                }
                if float {
                    self.float_force[k] += f.normal + f.tangential;
                    if tangential {
                        self.float_torque[k] += n.cross(f.tangential) * -a;
                    }
                    continue;
                }
                let Some(fk) = fixed3(f.normal + f.tangential, force_to_fixed) else {
                    error.get_or_insert(StepError::ForceOutOfRange {
                        id: p.id[k],
                        partner: key,
                    });
                    continue;
                };
                add3(&mut p.force[k], &fk);
                if tangential {
                    let Some(tk) = fixed3(n.cross(f.tangential) * -a, torque_to_fixed) else {
                        error.get_or_insert(StepError::ForceOutOfRange {
                            id: p.id[k],
                            partner: key,
                        });
                        continue;
                    };
                    add3(&mut p.torque[k], &tk);
                }
            }
        }
        if float {
            for k in 0..p.id.len() {
                match (
                    fixed3(self.float_force[k], force_to_fixed),
                    fixed3(self.float_torque[k], torque_to_fixed),
                ) {
                    (Some(f), Some(t)) => {
                        p.force[k] = f;
                        p.torque[k] = t;
                    }
                    _ => {
                        error.get_or_insert(StepError::ForceOutOfRange {
                            id: p.id[k],
                            partner: p.id[k],
                        });
                    }
                }
            }
        }
        self.contacts = contacts;
        self.records = records;
        match error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Fingerprint of the state: raw bits of positions, momenta, angular momenta,
    /// orientations and springs, visited in id order (springs sorted by key), so it
    /// does not depend on storage order. Derived values (velocities) are not hashed.
    pub fn state_hash(&self) -> u64 {
        let mut owned = self.states();
        hash_states(self.steps, &mut owned, &self.plan.models)
    }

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

    /// Silo-axis-relative position of particle k, m.
    pub fn relative_position(&self, k: usize) -> DVec3 {
        rel_metres(&self.p.pos[k], &self.origin)
    }
    /// Current wall frames (rotation angle and rate), one per wall.
    pub fn wall_frames(&self) -> &[Kinematics] {
        &self.frames
    }
}

/// The state hash of a set of particle states at step `steps` (see
/// [`World::state_hash`]); sorts `states` by id.
pub fn hash_states(steps: u64, states: &mut [RawParticle], models: &crate::plan::Models) -> u64 {
    states.sort_unstable_by_key(|r| r.id);
    let mut h = StateHasher::new();
    h.word(steps);
    h.word(states.len() as u64);
    let mut springs: Vec<(u32, [u64; 3])> = Vec::new();
    for r in states.iter() {
        h.word(r.id as u64);
        for c in 0..3 {
            h.word(r.pos[c] as u64);
        }
        for c in 0..3 {
            h.i128(r.mom[c]);
        }
        for c in 0..3 {
            h.i128(r.ang[c]);
        }
        if models.orientation {
            for x in r.quat.to_array() {
                h.f64(x);
            }
        }
        if models.tangential {
            springs.clear();
            springs.extend(r.springs.iter().map(|s| {
                (
                    s.key,
                    [s.xi.x.to_bits(), s.xi.y.to_bits(), s.xi.z.to_bits()],
                )
            }));
            springs.sort_unstable_by_key(|s| s.0);
            h.word(springs.len() as u64);
            for (key, xi) in &springs {
                h.word(*key as u64);
                for x in xi {
                    h.word(*x);
                }
            }
        }
    }
    h.finish()
}

/// Fincham's leap-frog for the orientation: q(t+Δt) = q(t) + Δt·q̇(t+Δt/2), with
/// q̇ = ½ (0, ω) ⊗ q, ω = ω(t+Δt/2) and q(t+Δt/2) = q(t) + (Δt/2)·½ (0, ω) ⊗ q(t);
/// renormalised.
pub fn fincham_orientation(q: DQuat, omega: DVec3, dt: f64) -> DQuat {
    let w = DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0);
    let half = q + (w * q) * (0.25 * dt);
    let next = q + (w * half) * (0.5 * dt);
    let len = sqrt(next.dot(next));
    next * (1.0 / len)
}
