//! The World: particle state in structure-of-arrays form, walls, contact history and
//! the neighbour list. [`World::step`] is the serial reference — the one definition of
//! the physics.
//!
//! State representation (all of it integers except the contact springs):
//! * position: i64 on the 2^-52 m lattice;
//! * momentum: i64 in units of (force unit)·(Δt/2), so each half kick adds the integer
//!   force exactly and pairwise forces, being exact negatives, conserve momentum exactly
//!   (the force unit is the scene's, [`crate::fixed::Units`]);
//! * angular momentum: i64 in units of (torque unit)·(Δt/2), at half steps (leap-frog);
//! * orientation: unit quaternion (only when the plan tracks it);
//! * springs: f64 tangential displacement per contact, keyed by identity.
//!
//! Velocities and angular velocities are f64 values derived from the momenta.
//!
//! The module is split by concern: [`particles`] (storage), [`step`] (the phases),
//! [`forces`] (the force loop), [`accumulate`] (how contributions are summed),
//! [`decomposition`] (ghost hooks) and [`hash`] (the state hash).

mod accumulate;
mod decomposition;
mod forces;
mod hash;
mod particles;
mod springs;
mod step;

pub use decomposition::{particle_cost, GhostUpdate, COST_WEIGHTS};
pub use forces::{pair_overlap, ContactRecord};
pub use hash::hash_states;
use particles::PairTable;
pub use particles::{Particles, RawParticle};
pub use step::fincham_orientation;

use crate::config::ParticleInit;
use crate::error::ConfigError;
use crate::fixed::{lattice_to_metres, metres_to_lattice, POS_UNIT};
use crate::grid::NeighbourList;
use crate::history::{History, WALL_KEY};
use crate::periodic::Images;
use crate::plan::Plan;
use crate::walls::{Kinematics, Wall};
use accumulate::{FixedSums, FloatSums};
use alloc::collections::BTreeMap;
use alloc::format;
use alloc::vec::Vec;
use glam::{DQuat, DVec3};
use particles::{each_array, Derived, Species};

/// [`Particles::flags`] bit: a ghost.
pub const GHOST: u8 = 1;
/// [`Particles::flags`] bit: retired (removed, awaiting the decomposition's refresh).
pub const RETIRED: u8 = 2;

/// Whether a domain computes the pair of particles with flags `fa` and `fb`: not when
/// both are ghosts (their owner computes it) nor when either is retired. The pair list's
/// build leaves the others out with it, and the force loop tests it after a retirement.
#[inline(always)]
pub(crate) fn pair_computed(fa: u8, fb: u8) -> bool {
    (fa & fb & GHOST) == 0 && ((fa | fb) & RETIRED) == 0
}

/// A DEM world: the serial reference.
#[derive(Clone, Debug)]
pub struct World {
    plan: Plan,
    p: Particles,
    walls: Vec<Wall>,
    frames: Vec<Kinematics>,
    /// Each wall's frame (offset, angle) when the wall candidates were last found.
    frames_at_build: Vec<Kinematics>,
    origin: [i64; 3],
    /// The periodic box on the lattice (repeating nothing without one).
    images: Images,
    grid: NeighbourList,
    /// Contact history beside the candidate lists.
    history: History,
    /// Per-species constants (`Particles::species` indexes it) and the index by
    /// (radius bits, material).
    species: Vec<Species>,
    species_index: BTreeMap<(u64, u16), u32>,
    /// Contact constants per pair of species (when there are few).
    pair_table: PairTable,
    needs_build: bool,
    steps: u64,
    contacts: usize,
    /// Contact forces of the last evaluation, when recording is on (coarse-graining).
    records: Option<Vec<ContactRecord>>,
    /// f64 sums of the fast accumulation mode (empty in the default fixed mode).
    float: FloatSums,
    /// The wraps noted by the default fixed-point sums (empty but for a sum out of range).
    fixed: FixedSums,
    // Scratch kept between builds so the step does not allocate in steady state.
    visited: Vec<bool>,
    swaps: Vec<(u32, u32)>,
    scratch_slots: Vec<u32>,
    scratch_ids: Vec<(u32, u32)>,
    /// Candidate pairs that touch, from the first pass of the force loop.
    touching: Vec<u32>,
    /// Whether some candidate pair may join two ghosts or a retired particle (the force
    /// loop checks flags only then): false after a build, which leaves such pairs out,
    /// until a particle retires.
    special: bool,
    /// How many contacts the pair law evaluates at once: by default the widest the
    /// processor has (`crate::lanes::widest`); every width gives the same bits.
    lanes: usize,
    /// A particle whose momentum would have left the `i64` range in the last
    /// [`World::step_end`] (reported by the next step).
    runaway: Option<u32>,
}

#[inline(always)]
pub(crate) fn rel_metres(a: &[i64; 3], b: &[i64; 3]) -> DVec3 {
    DVec3::new(
        a[0].wrapping_sub(b[0]) as f64 * POS_UNIT,
        a[1].wrapping_sub(b[1]) as f64 * POS_UNIT,
        a[2].wrapping_sub(b[2]) as f64 * POS_UNIT,
    )
}

/// The separation x_a − x_b in metres: the plain difference, or with `PERIODIC` its
/// nearest image in the periodic box (a scene without one compiles no image code). The
/// force loop's passes and the pair-list build take it.
#[inline(always)]
pub(crate) fn separation<const PERIODIC: bool>(
    images: &Images,
    a: &[i64; 3],
    b: &[i64; 3],
) -> DVec3 {
    if PERIODIC {
        images.rel_metres(a, b)
    } else {
        rel_metres(a, b)
    }
}

/// acc += v componentwise; `false` if a component left the `i64` range (it wrapped).
#[inline(always)]
pub(crate) fn add3(acc: &mut [i64; 3], v: &[i64; 3]) -> bool {
    let (x, ox) = acc[0].overflowing_add(v[0]);
    let (y, oy) = acc[1].overflowing_add(v[1]);
    let (z, oz) = acc[2].overflowing_add(v[2]);
    *acc = [x, y, z];
    !(ox | oy | oz)
}

/// An integer vector times a unit (one correctly rounded conversion and product each).
#[inline(always)]
pub(crate) fn to_f64_3(v: &[i64; 3], scale: f64) -> DVec3 {
    DVec3::new(
        v[0] as f64 * scale,
        v[1] as f64 * scale,
        v[2] as f64 * scale,
    )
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
    /// Its material (index into the plan's materials).
    pub material: u16,
    /// Its centre, m.
    pub position: DVec3,
    /// Its velocity, m/s.
    pub velocity: DVec3,
}

impl World {
    /// The species constants of the particle at storage index k.
    #[inline(always)]
    fn species_of(&self, k: usize) -> &Species {
        &self.species[self.p.species[k] as usize]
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
        let images = Images::new(&plan.config.periodic, origin);
        World {
            images,
            frames: alloc::vec![Kinematics::REST; walls.len()],
            frames_at_build: alloc::vec![Kinematics::REST; walls.len()],
            walls,
            plan,
            p: Particles::default(),
            origin,
            grid: NeighbourList::default(),
            history: History::default(),
            species: Vec::new(),
            species_index: BTreeMap::new(),
            pair_table: PairTable::default(),
            needs_build: true,
            steps: 0,
            contacts: 0,
            records: None,
            float: FloatSums::default(),
            fixed: FixedSums::default(),
            visited: Vec::new(),
            swaps: Vec::new(),
            scratch_slots: Vec::new(),
            scratch_ids: Vec::new(),
            touching: Vec::new(),
            special: false,
            lanes: crate::lanes::widest(),
            runaway: None,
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

    /// What a removal of the particle at storage index `k` reports about it.
    pub fn removed(&self, k: usize) -> Removed {
        Removed {
            id: self.p.id[k],
            mass: self.p.mass[k],
            radius: self.p.radius[k],
            material: self.p.material[k],
            position: self.position(k),
            velocity: self.velocity(k),
        }
    }

    /// Remove every particle for which `pred(world, storage index)` holds; each removed
    /// particle is appended to `out`, its springs and those other particles hold with it
    /// are dropped (its id may come back as a new particle: recycling). Forces a
    /// neighbour rebuild.
    pub fn remove_where(
        &mut self,
        mut pred: impl FnMut(&World, usize) -> bool,
        out: &mut Vec<Removed>,
    ) {
        let mut k = 0;
        while k < self.len() {
            if pred(self, k) {
                let gone = self.removed(k);
                out.push(gone);
                self.detach_springs();
                self.forget_springs_of(gone.id);
                each_array!(self.p, v => if !v.is_empty() { v.swap_remove(k); });
                self.needs_build = true;
            } else {
                k += 1;
            }
        }
    }

    /// Add a particle (validated like the initial ones; its id must not be in use by a
    /// particle of this world: a retired slot, see [`World::retire`], may still hold it,
    /// as after a decomposed removal that recycles the id at once). Its force at the
    /// current time is taken as zero until the next step computes it.
    pub fn insert(&mut self, init: &ParticleInit) -> Result<(), ConfigError> {
        if self.id_in_use(init.id) {
            return Err(ConfigError::new(
                "particles.id",
                init.id,
                "an id not in use",
            ));
        }
        self.push_particle(init)
    }

    /// Whether a particle of this world (owned or ghost, not retired) has id `id`.
    pub fn id_in_use(&self, id: u32) -> bool {
        let p = &self.p;
        (0..p.id.len()).any(|k| p.id[k] == id && p.flags[k] & RETIRED == 0)
    }

    /// A wall index that this world has, or the error naming the range.
    fn check_wall_index(&self, index: usize) -> Result<(), ConfigError> {
        if index >= self.walls.len() {
            return Err(ConfigError::new(
                "wall index",
                index,
                format!("below {}", self.walls.len()),
            ));
        }
        Ok(())
    }

    /// Apply `change` to wall `index` from now on: set (or clear) its rotation schedule,
    /// its translation (the offset T(t) is taken from t = 0 in closed form: a motion that
    /// starts now has its `start` now) or the time from which it is gone (a removal at an
    /// event is one at the time now). The candidates stay valid: a moved wall triggers a
    /// rebuild once it has moved half a skin from where the last build found it
    /// (`World::walls_moved`), as a particle does, and a gone wall touches nothing, its
    /// springs ending as any that stop touching (no rebuild here: a decomposition's domains
    /// rebuild only together).
    pub fn change_wall(
        &mut self,
        index: usize,
        change: crate::walls::WallChange,
    ) -> Result<(), ConfigError> {
        use crate::walls::WallChange;
        self.check_wall_index(index)?;
        let wall = &mut self.walls[index];
        match change {
            WallChange::Rotation(r) => {
                if let Some(s) = &r {
                    wall.validate_rotation(index, s)?;
                }
                wall.rotation = r;
            }
            WallChange::Translation(m) => {
                if let Some(m) = &m {
                    m.validate(&format!("walls[{index}].translation"))?;
                }
                wall.translation = m;
            }
            WallChange::Removal(at) => {
                if let Some(t) = at {
                    crate::walls::validate_removal(index, t)?;
                }
                wall.removal = at;
            }
        }
        self.walls_changed();
        Ok(())
    }

    /// What follows from the walls' motions: which surface velocities and translations
    /// the force loop computes, and the frames now.
    pub(crate) fn walls_changed(&mut self) {
        let m = &mut self.plan.models;
        m.wall_removal = self.walls.iter().any(|w| w.removal.is_some());
        m.wall_velocity = self.walls.iter().any(Wall::moves);
        m.wall_translation = self.walls.iter().any(|w| w.translation.is_some());
        m.wall_pose = self
            .walls
            .iter()
            .any(|w| w.rotation.is_some() && w.shape.posed().is_some());
        self.update_frames();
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
                if !add3(&mut w.p.ang[k], &t) {
                    return Err(ConfigError::new(
                        format!("particles[id={}].angular_velocity", w.p.id[k]),
                        "initial torque",
                        "an angular momentum within the plan's range",
                    ));
                }
                w.p.omega[k] = to_f64_3(&w.p.ang[k], w.species_of(k).omega_per_ang);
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
        if self
            .plan
            .materials_present
            .binary_search(&init.material)
            .is_err()
        {
            // The plan's step and units were sized for its materials only: a denser or
            // stiffer one could need a finer step or a wider momentum range.
            return Err(ConfigError::new(
                field("material"),
                init.material,
                format!(
                    "one of the materials the plan was made for, {:?}",
                    self.plan.materials_present
                ),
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
        // In a periodic box, the image inside it.
        self.images.wrap(&mut pos);
        let d = Derived::of(&self.plan, init.radius, init.material);
        let inertia = 0.4 * d.mass * init.radius * init.radius;
        let mom = init.velocity * d.mass / d.mom_unit;
        let ang = init.angular_velocity * inertia / d.ang_unit;
        // Within the momentum range the Plan sized: 2^61 units at 64 × impact_velocity.
        let max = libm::ldexp(1.0, crate::fixed::MOMENTUM_BITS);
        for k in 0..3 {
            if !(mom[k].abs() <= max) {
                return Err(ConfigError::new(
                    field(&format!("velocity[{k}]")),
                    init.velocity[k],
                    format!(
                        "|v| <= {:.3e} m/s ({} x impact_velocity for the heaviest particle)",
                        max * d.mom_unit / d.mass,
                        crate::fixed::VELOCITY_HEADROOM
                    ),
                ));
            }
            if !(ang[k].abs() <= max) {
                return Err(ConfigError::new(
                    field(&format!("angular_velocity[{k}]")),
                    init.angular_velocity[k],
                    format!("|ω| <= {:.3e} rad/s", max * d.ang_unit / inertia),
                ));
            }
        }
        let round3 = |v: DVec3| {
            [
                libm::round(v.x) as i64,
                libm::round(v.y) as i64,
                libm::round(v.z) as i64,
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
            springs: Vec::new(),
        });
        self.needs_build = true;
        Ok(())
    }

    /// The periodic box on the lattice (repeating nothing in a scene without one):
    /// [`Images::delta`] is the separation of two particles the contact law uses.
    pub fn images(&self) -> &Images {
        &self.images
    }

    /// The separation x_a − x_b of the particles at storage indices a and b, m: the
    /// nearest image in a periodic box.
    pub fn separation(&self, a: usize, b: usize) -> DVec3 {
        self.images.rel_metres(&self.p.pos[a], &self.p.pos[b])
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
    /// Close or open the plug of every bottom wall and plate with holes.
    pub fn set_plugged(&mut self, plugged: bool) {
        for w in &mut self.walls {
            match &mut w.shape {
                crate::walls::WallShape::Bottom(b) => b.plugged = plugged,
                // Its candidates do not depend on the plug (`HolePlate::near`), so the
                // lists stay valid: a domain rebuilds only when all do.
                crate::walls::WallShape::HolePlate(p) => p.plugged = plugged,
                _ => {}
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
        to_f64_3(&self.p.mom[k], self.species_of(k).vel_per_mom)
    }
    /// Angular velocity at the current half step t + Δt/2 (leap-frog), rad/s.
    pub fn angular_velocity(&self, k: usize) -> DVec3 {
        to_f64_3(&self.p.ang[k], self.species_of(k).omega_per_ang)
    }
    /// Orientation (identity when not tracked).
    pub fn orientation(&self, k: usize) -> DQuat {
        self.p.quat.get(k).copied().unwrap_or(DQuat::IDENTITY)
    }
    /// Total momentum in exact integer units of (force unit)(Δt/2) (as i128: no sum of
    /// i64 momenta can wrap it).
    pub fn momentum_fixed(&self) -> [i128; 3] {
        self.sum_fixed(&self.p.mom)
    }
    /// Total angular momentum about the particles' own centres in exact integer units (as
    /// i128), for scenes of one species (whose units are one): pure couples between
    /// particles leave it unchanged.
    pub fn spin_fixed(&self) -> [i128; 3] {
        self.sum_fixed(&self.p.ang)
    }
    /// Σ of one integer vector per particle over the owned ones, as i128.
    fn sum_fixed(&self, v: &[[i64; 3]]) -> [i128; 3] {
        let mut s = [0i128; 3];
        for (a, f) in v.iter().zip(&self.p.flags) {
            if *f == 0 {
                for c in 0..3 {
                    s[c] += a[c] as i128;
                }
            }
        }
        s
    }
    /// Force on particle k in the last evaluation (without gravity), N.
    pub fn contact_force(&self, k: usize) -> DVec3 {
        to_f64_3(&self.p.force[k], self.plan.units.force_unit())
    }
    /// Silo axis point on the lattice.
    pub fn origin_lattice(&self) -> [i64; 3] {
        self.origin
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
