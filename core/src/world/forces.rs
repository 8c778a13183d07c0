//! The force loop: every candidate pair and every wall contact, through the contact law,
//! into the sums of one [`Accumulate`] mode.

use super::accumulate::{Accumulate, FixedSums, Lever, Sums};
use super::{rel_metres, World, GHOST, RETIRED};
use crate::contact::{hertz_mindlin_force, ContactForce, ContactPoint};
use crate::error::StepError;
use crate::fixed::sqrt;
use crate::history::WALL_KEY;
use crate::plan::Accumulation;
use crate::walls::Wall;
use alloc::vec::Vec;
use glam::DVec3;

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
    Some(contact_geometry(d, d2, rsum))
}

/// Normal and overlap of a touching pair from its separation d = x_i − x_j, d² = d·d and
/// r_i + r_j.
#[inline(always)]
fn contact_geometry(d: DVec3, d2: f64, rsum: f64) -> (DVec3, f64) {
    let dist = sqrt(d2);
    let n = if dist > 0.0 {
        d * (1.0 / dist)
    } else {
        DVec3::Z
    };
    (n, rsum - dist)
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

/// Contacts whose law is evaluated before their sums are added (fits in L1).
const CHUNK: usize = 64;

/// One evaluated pair contact, waiting to be summed.
#[derive(Clone, Copy, Default)]
struct PairOut {
    i: u32,
    j: u32,
    force: DVec3,
    lever: Lever,
}

impl World {
    /// Whether forces are summed in the fast (order-dependent) float mode.
    pub fn float_mode(&self) -> bool {
        self.plan.accumulation == crate::plan::Accumulation::Float
    }

    /// Record every contact's force from the next evaluation on (`true`) or stop.
    pub fn record_contacts(&mut self, on: bool) {
        self.records = if on { Some(Vec::new()) } else { None };
    }

    /// Whether contact forces are being recorded.
    pub fn recording_contacts(&self) -> bool {
        self.records.is_some()
    }

    /// The contacts of the last evaluation (empty unless recording).
    pub fn contact_records(&self) -> &[ContactRecord] {
        self.records.as_deref().unwrap_or(&[])
    }

    /// Zero the sums and add every pair and wall contact, in the plan's accumulation mode.
    pub(crate) fn compute_forces(&mut self) -> Result<(), StepError> {
        match self.plan.accumulation {
            Accumulation::Fixed => self.compute_forces_with(&mut FixedSums),
            Accumulation::Float => {
                let mut sums = core::mem::take(&mut self.float);
                let r = self.compute_forces_with(&mut sums);
                self.float = sums;
                r
            }
        }
    }

    fn compute_forces_with<A: Accumulate>(&mut self, acc: &mut A) -> Result<(), StepError> {
        let dt = self.plan.config.dt;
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
        acc.begin(p.id.len());
        let mut sums = Sums {
            force: &mut p.force,
            torque: &mut p.torque,
        };
        let mut contacts = 0usize;
        let mut error: Option<StepError> = None;
        let origin = self.origin;
        let mut records = self.records.take();
        if let Some(r) = records.as_mut() {
            r.clear();
        }
        let h = &mut self.history;
        // Pass 1, over every candidate: which pairs touch. Only positions and radii are
        // read; a pair that does not touch (or is not computed here) ends its history.
        let touching = &mut self.touching;
        touching.clear();
        touching.resize(self.grid.pairs.len(), 0);
        let mut count = 0usize;
        {
            let (pos, radius, flags) = (&p.pos[..], &p.radius[..], &p.flags[..]);
            let (on, xi) = (&mut h.pair_on[..], &mut h.pair_xi[..]);
            let special = self.special;
            for (q, &[a, b]) in self.grid.pairs.iter().enumerate() {
                let (a, b) = (a as usize, b as usize);
                let computed = !special || {
                    let (fa, fb) = (flags[a], flags[b]);
                    (fa & fb & GHOST) == 0 && ((fa | fb) & RETIRED) == 0
                };
                // d(a, b) = −d(b, a) exactly, so d² has the bits of the oriented pair's.
                let rsum = radius[a] + radius[b];
                let d = rel_metres(&pos[a], &pos[b]);
                let touch = computed & (d.dot(d) < rsum * rsum);
                // Branch-free append: about one candidate in five touches, at random.
                touching[count] = q as u32;
                count += touch as usize;
                // Rare (a contact ended), so this branch is well predicted.
                if tangential && on[q] && !touch {
                    on[q] = false;
                    xi[q] = DVec3::ZERO;
                }
            }
        }
        touching.truncate(count);
        contacts += touching.len();
        // Pass 2, over the touching pairs only, in chunks: first the contact law for a
        // chunk (independent contacts, which the processor overlaps), then its sums.
        let mut out = [PairOut::default(); CHUNK];
        let pairs_len = self.grid.pairs.len();
        // Every per-particle slice cut to one length, so that one check of an index
        // covers all of them (the compiler drops the others).
        let np = p.id.len();
        let (ids, radius, pos, vel) = (&p.id[..np], &p.radius[..np], &p.pos[..np], &p.vel[..np]);
        let (omega, material, mass) = (&p.omega[..np], &p.material[..np], &p.mass[..np]);
        let pairs = &self.grid.pairs[..pairs_len];
        let (species, table) = (&p.species[..np], &self.pair_table);
        // Equal spheres of one material (the usual scene): one pair of constants, kept
        // in registers for the whole loop.
        let single = table.single();
        // Without friction the history is empty (and never indexed).
        let hl = if tangential { pairs_len } else { 0 };
        let (on, xis) = (&mut h.pair_on[..hl], &mut h.pair_xi[..hl]);
        for chunk in touching.chunks(CHUNK) {
            for (o, &q) in out.iter_mut().zip(chunk) {
                let q = q as usize;
                let [a, b] = pairs[q];
                let (a, b) = (a as usize, b as usize);
                if a >= np || b >= np {
                    unreachable!("candidate pairs index storage");
                }
                let [r_eff, reduced_mass] = match single {
                    Some(c) => c,
                    None => table.get(a, b, species, radius, mass),
                };
                // Canonical orientation: the lower id is i, so both sides get the same bits.
                let (i, j) = if ids[a] < ids[b] { (a, b) } else { (b, a) };
                let (ri, rj) = (radius[i], radius[j]);
                let d = rel_metres(&pos[i], &pos[j]);
                let (n, overlap) = contact_geometry(d, d.dot(d), ri + rj);
                let ai = ri - 0.5 * overlap;
                let aj = rj - 0.5 * overlap;
                let c = ContactPoint {
                    normal: n,
                    overlap,
                    relative_velocity: vel[i] - vel[j] - (omega[i] * ai + omega[j] * aj).cross(n),
                    r_eff,
                    reduced_mass,
                };
                let law = &laws[material[i] as usize * nm + material[j] as usize];
                let f: ContactForce = if tangential {
                    on[q] = true;
                    hertz_mindlin_force(law, &c, Some(&mut xis[q]), dt)
                } else {
                    hertz_mindlin_force(law, &c, None, dt)
                };
                *o = PairOut {
                    i: i as u32,
                    j: j as u32,
                    force: f.normal + f.tangential,
                    lever: Lever {
                        c: n.cross(f.tangential),
                        ai,
                        aj,
                    },
                };
            }
            for o in &out[..chunk.len()] {
                let (i, j) = (o.i as usize, o.j as usize);
                if let Some(r) = records.as_mut() {
                    // Owned-ghost pairs are recorded by both domains; the owner of i keeps it.
                    if p.flags[i] == 0 {
                        r.push(ContactRecord {
                            i: p.id[i],
                            j: p.id[j],
                            force: o.force,
                            centre_i: rel_metres(&p.pos[i], &origin),
                            other: rel_metres(&p.pos[j], &origin),
                        });
                    }
                }
                if !acc.pair(&mut sums, i, j, o.force, tangential.then_some(o.lever)) {
                    error.get_or_insert(StepError::ForceOutOfRange {
                        id: p.id[i],
                        partner: p.id[j],
                    });
                }
            }
        }
        let wall_velocity = self.plan.models.wall_velocity;
        for (q, &[k, w]) in self.grid.walls.iter().enumerate() {
            let (k, w) = (k as usize, w as usize);
            let wall = &self.walls[w];
            let frame = &self.frames[w];
            let rel = rel_metres(&p.pos[k], &self.origin);
            let r = p.radius[k];
            let touch = if p.flags[k] != 0 {
                None
            } else {
                wall.touch(rel, r, frame)
            };
            let Some(wc) = touch else {
                if tangential && h.wall_on[q] {
                    h.wall_on[q] = false;
                    h.wall_xi[q] = DVec3::ZERO;
                }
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
                h.wall_on[q] = true;
                hertz_mindlin_force(law, &c, Some(&mut h.wall_xi[q]), dt)
            } else {
                hertz_mindlin_force(law, &c, None, dt)
            };
            let total = f.normal + f.tangential;
            if let Some(r) = records.as_mut() {
                r.push(ContactRecord {
                    i: p.id[k],
                    j: key,
                    force: total,
                    centre_i: rel,
                    other: rel - n * a,
                });
            }
            let torque = tangential.then(|| n.cross(f.tangential) * -a);
            if !acc.wall(&mut sums, k, total, torque) {
                error.get_or_insert(StepError::ForceOutOfRange {
                    id: p.id[k],
                    partner: key,
                });
            }
        }
        if let Err(k) = acc.finish(&mut sums) {
            error.get_or_insert(StepError::ForceOutOfRange {
                id: p.id[k],
                partner: p.id[k],
            });
        }
        self.contacts = contacts;
        self.records = records;
        match error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
