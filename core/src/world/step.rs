//! The step: velocity Verlet for translation, Fincham's leap-frog for rotation, in three
//! phases a decomposition can exchange ghosts between; the neighbour rebuild.

use super::particles::each_array;
use super::particles::Species;
use super::{add3, rel_metres, to_f64_3, World};
use crate::error::StepError;
use crate::fixed::{round_small, sqrt, POS_SCALE, STEP_LIMIT};
use crate::grid::{apply_swaps, permutation_swaps};
use crate::periodic::Images;
use crate::walls::Kinematics;
use glam::{DQuat, DVec3};

impl World {
    pub(crate) fn update_frames(&mut self) {
        let t = self.time();
        for (f, w) in self.frames.iter_mut().zip(&self.walls) {
            *f = Kinematics::at(w.rotation.as_ref(), w.translation.as_ref(), t);
        }
    }

    /// Whether a moving wall will, at the end of the step now begun, have moved half a
    /// skin from where the last build found the wall candidates — a translating wall by
    /// its offset, a turning wall whose candidates depend on its angle (a mesh,
    /// `Shape::posed`) by the chord its farthest point has swept: then the lists are
    /// rebuilt as when a particle has (the step's phase 1 reports it, so that a
    /// decomposition refreshes every domain together). A particle farther than a skin
    /// from a wall at the build cannot reach it while both have moved less than half.
    fn walls_moved(&self) -> bool {
        let m = &self.plan.models;
        if !(m.wall_translation || m.wall_pose) {
            return false;
        }
        let t = (self.steps + 1) as f64 * self.plan.config.dt;
        let half_skin = 0.5 * self.plan.skin * (1.0 - 1e-9);
        self.walls
            .iter()
            .zip(&self.frames_at_build)
            .any(|(w, at_build)| {
                let shifted = w
                    .translation
                    .is_some_and(|m| (m.offset(t) - at_build.offset).length() >= half_skin);
                let turned = match (w.rotation.as_ref(), w.shape.posed()) {
                    (Some(s), Some(reach)) => {
                        let now = Kinematics::at(Some(s), None, t);
                        let (dc, ds) = (now.cos - at_build.cos, now.sin - at_build.sin);
                        reach * crate::fixed::sqrt(dc * dc + ds * ds) >= half_skin
                    }
                    _ => false,
                };
                shifted || turned
            })
    }

    /// Re-sort storage by cell and rebuild the candidate list now (never changes the
    /// trajectory; for benchmarks and tools).
    pub fn force_rebuild(&mut self) {
        self.rebuild();
    }

    /// Re-sort storage by cell, rebuild the candidate lists (pairs and walls) and carry
    /// the contact history over to them.
    pub(crate) fn rebuild(&mut self) {
        let (_, r_max) = self.plan.radius_range;
        let skin = self.plan.skin;
        let cell = crate::periodic::cell_steps(2.0 * r_max + skin);
        self.grid.sort(&self.p.pos, cell, &self.images);
        let order = core::mem::take(&mut self.grid.order);
        if self.plan.models.tangential {
            self.gather_springs(&order);
        }
        permutation_swaps(&order, &mut self.visited, &mut self.swaps);
        self.grid.order = order;
        let s = &self.swaps;
        let p = &mut self.p;
        each_array!(p, v => if !v.is_empty() { apply_swaps(v, s) });
        p.pos_at_build.copy_from_slice(&p.pos);
        // A list built without the pairs the force loop skips (two ghosts, a retired
        // particle) needs no flag checks until a particle retires (`World::retire`).
        let flagged = p.flags.iter().any(|f| *f != 0);
        self.grid.build_pairs(
            &p.pos,
            &p.radius,
            &p.id,
            flagged.then_some(&p.flags[..]),
            skin,
            &self.images,
        );
        self.special = false;
        // Wall candidates: a particle farther than a skin from a wall cannot reach it
        // before it has moved half a skin, which triggers the next build.
        // Each wall names the features a particle is near, in increasing order, so the
        // candidates of one (particle, wall) are contiguous and ordered by feature.
        let grid = &mut self.grid;
        grid.walls.clear();
        grid.wall_features.clear();
        let features = self.plan.models.wall_features;
        let translation = self.plan.models.wall_translation;
        let frames = self.plan.models.wall_frames;
        self.frames_at_build.clone_from(&self.frames);
        for k in 0..p.id.len() {
            // No ghost (its owner computes its walls) and no retired particle.
            if p.flags[k] != 0 {
                continue;
            }
            let rel = rel_metres(&p.pos[k], &self.origin);
            for (w, wall) in self.walls.iter().enumerate() {
                // A translated wall is asked about the sphere in the wall's own place,
                // a posed one in its own frame.
                let rel = if frames {
                    wall.own(rel, &self.frames[w])
                } else if translation {
                    rel - self.frames[w].offset
                } else {
                    rel
                };
                wall.near(rel, p.radius[k], skin, &self.frames[w], |f| {
                    grid.walls.push([k as u32, w as u32]);
                    if features {
                        grid.wall_features.push(f);
                    }
                });
            }
        }
        if self.plan.models.tangential {
            self.scatter_springs();
        } else {
            self.history.detached = false;
            self.history.loose.clear();
        }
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
        match self.take_runaway() {
            Some(id) => Err(StepError::RunawayParticle { id }),
            None => Ok(()),
        }
    }

    /// Phase 1: half kick with the last forces and drift, for owned particles. Returns
    /// whether a particle has moved half a skin since the last neighbour build.
    pub fn step_begin(&mut self) -> Result<bool, StepError> {
        if let Some(id) = self.runaway.take() {
            return Err(StepError::RunawayParticle { id });
        }
        let dt = self.plan.config.dt;
        let drift_scale = dt * POS_SCALE; // lattice steps per (m/s)
        let half_skin = 0.5 * self.plan.skin * (1.0 - 1e-9) * POS_SCALE;
        let half_skin2 = half_skin * half_skin;
        let walls_moved = self.walls_moved();
        let species = &self.species[..];
        let p = &mut self.p;
        // Every slice cut to one length, so that one check of k covers all of them.
        let n = p.id.len();
        let drift = Drift {
            ids: &p.id[..n],
            flags: &p.flags[..n],
            sps: &p.species[..n],
            species,
            moms: &mut p.mom[..n],
            forces: &p.force[..n],
            vels: &mut p.vel[..n],
            pos: &mut p.pos[..n],
            at_build: &mut p.pos_at_build[..n],
            drift_scale,
            half_skin2,
        };
        // A scene without a periodic box compiles no wrap into the loop.
        let images = self.images;
        let (moved, runaway) = if images.any() {
            drift.run::<true>(&images)
        } else {
            drift.run::<false>(&images)
        };
        let moved = moved | walls_moved;
        if let Some(id) = runaway {
            return Err(StepError::RunawayParticle { id });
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

    /// Phase 3: second half kick and angular leap-frog, for owned particles (ended
    /// contacts already reset their springs in the force loop). A momentum that would
    /// leave its range is reported by [`World::take_runaway`] (which [`World::step`] and
    /// the decomposition call at once), or else by the next [`World::step_begin`].
    pub fn step_end(&mut self) {
        let rotation = self.plan.models.rotation;
        let species = &self.species[..];
        let p = &mut self.p;
        // Every slice cut to one length, so that one check of k covers all of them.
        let n = p.id.len();
        let (ids, flags, sps) = (&p.id[..n], &p.flags[..n], &p.species[..n]);
        let (moms, forces) = (&mut p.mom[..n], &p.force[..n]);
        // Without rotation these are not read (and may be empty).
        let nr = if rotation { n } else { 0 };
        let (angs, torques, omegas) = (&mut p.ang[..nr], &p.torque[..nr], &mut p.omega[..nr]);
        let mut runaway = self.runaway;
        for k in 0..n {
            if flags[k] != 0 {
                continue;
            }
            let sp = &species[sps[k] as usize];
            let mut ok = half_kick(&mut moms[k], &forces[k], sp);
            if rotation {
                // Δt of torque: twice the half-step unit.
                let t = torques[k];
                let ang = &mut angs[k];
                ok &= add3(ang, &t) & add3(ang, &t);
                omegas[k] = to_f64_3(ang, sp.omega_per_ang);
            }
            if !ok {
                runaway = Some(lowest(runaway, ids[k]));
            }
        }
        self.runaway = runaway;
    }

    /// The lowest id whose momentum would have left its range in the last
    /// [`World::step_end`], if any (taken: a decomposition agrees on it among its
    /// domains at once; otherwise the next [`World::step_begin`] reports it).
    pub fn take_runaway(&mut self) -> Option<u32> {
        self.runaway.take()
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), StepError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }
}

/// What phase 1's loop over the particles reads and writes, every slice cut to one
/// length.
struct Drift<'a> {
    ids: &'a [u32],
    flags: &'a [u8],
    sps: &'a [u32],
    species: &'a [Species],
    moms: &'a mut [[i64; 3]],
    forces: &'a [[i64; 3]],
    vels: &'a mut [DVec3],
    pos: &'a mut [[i64; 3]],
    at_build: &'a mut [[i64; 3]],
    /// Lattice steps per (m/s) of one step.
    drift_scale: f64,
    /// (Half the skin)², lattice steps².
    half_skin2: f64,
}

impl Drift<'_> {
    /// Half kick and drift for every owned particle: whether one has moved half a skin
    /// since the last build, and the lowest id that failed (the error then does not
    /// depend on storage order or on the domain a particle is in). With `PERIODIC`, a
    /// particle that leaves the box re-enters at the other face and its place at the last
    /// build moves with it, so that the distance it has moved stays true.
    #[inline(always)]
    fn run<const PERIODIC: bool>(self, images: &Images) -> (bool, Option<u32>) {
        let (ids, flags, sps, species) = (self.ids, self.flags, self.sps, self.species);
        let n = ids.len();
        let (moms, forces, vels) = (self.moms, &self.forces[..n], &mut self.vels[..n]);
        let (pos, at_build) = (&mut self.pos[..n], &mut self.at_build[..n]);
        let (flags, sps, moms) = (&flags[..n], &sps[..n], &mut moms[..n]);
        let mut moved = false;
        let mut runaway: Option<u32> = None;
        for k in 0..n {
            if flags[k] != 0 {
                continue;
            }
            let sp = &species[sps[k] as usize];
            let mom = &mut moms[k];
            let kicked = half_kick(mom, &forces[k], sp);
            let v = to_f64_3(mom, sp.vel_per_mom);
            vels[k] = v;
            let d = v * self.drift_scale;
            let in_step =
                d.x.abs() < STEP_LIMIT && d.y.abs() < STEP_LIMIT && d.z.abs() < STEP_LIMIT;
            if !(kicked && in_step) {
                runaway = Some(lowest(runaway, ids[k]));
                continue;
            }
            let x = &mut pos[k];
            x[0] = x[0].wrapping_add(round_small(d.x));
            x[1] = x[1].wrapping_add(round_small(d.y));
            x[2] = x[2].wrapping_add(round_small(d.z));
            if PERIODIC {
                let s = images.wrap_step(x);
                let b = &mut at_build[k];
                b[0] = b[0].wrapping_add(s[0]);
                b[1] = b[1].wrapping_add(s[1]);
            }
            let b = &at_build[k];
            let m = DVec3::new(
                x[0].wrapping_sub(b[0]) as f64,
                x[1].wrapping_sub(b[1]) as f64,
                x[2].wrapping_sub(b[2]) as f64,
            );
            moved |= m.dot(m) >= self.half_skin2;
        }
        (moved, runaway)
    }
}

fn lowest(a: Option<u32>, b: u32) -> u32 {
    match a {
        Some(a) if a < b => a,
        _ => b,
    }
}

/// Half kick: p += (F + m g)·Δt/2, in momentum units (both already integers: exact);
/// `false` if the momentum left the `i64` range.
#[inline(always)]
fn half_kick(mom: &mut [i64; 3], force: &[i64; 3], sp: &Species) -> bool {
    add3(mom, force) & add3(mom, &sp.grav)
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
