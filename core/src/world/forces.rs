//! The force loop: every candidate pair and every wall contact, through the contact law,
//! into the sums of one [`Accumulate`] mode.

use super::accumulate::{Accumulate, Lever, Sums};
use super::particles::PairTable;
use super::{pair_computed, rel_metres, separation, World};
use crate::contact::{
    contact_force, contact_parts, contact_parts_of, pair_contact_area, rolling_couple,
    rolling_spring, sjkr_attraction, wall_contact_area, ContactPoint, Hertz, HertzLinear, Hooke,
    HookeMindlin, LawLanes, NormalLaw,
};
use crate::error::StepError;
use crate::history::WALL_KEY;
use crate::lanes::{choose, per_lane, Real, V3};
use crate::material::PairLaw;
use crate::periodic::Images;
use crate::plan::Accumulation;
use crate::walls::{Wall, WallContact};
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
    let (n, overlap) = contact_geometry(V3::from(d), d2, rsum);
    Some((n.into(), overlap))
}

/// Normal and overlap of a touching pair from its separation d = x_i − x_j, d² = d·d and
/// r_i + r_j (in lanes: one pair per lane).
#[inline(always)]
fn contact_geometry<T: Real>(d: V3<T>, d2: T, rsum: T) -> (V3<T>, T) {
    let dist = d2.sqrt();
    let n = choose!(
        T,
        dist.gt(T::splat(0.0)),
        d.scale(T::splat(1.0) / dist),
        V3::splat(DVec3::Z),
    );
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

/// What the contact law of a pair reads, every per-particle slice cut to one length.
struct PairPass<'a> {
    ids: &'a [u32],
    radius: &'a [f64],
    pos: &'a [[i64; 3]],
    vel: &'a [DVec3],
    omega: &'a [DVec3],
    material: &'a [u16],
    mass: &'a [f64],
    species: &'a [u32],
    table: &'a PairTable,
    single: Option<[f64; 2]>,
    /// The law of every pair when the scene has one material.
    single_law: Option<&'a PairLaw>,
    /// The radius of every particle when the plan's radius range is one value.
    uniform: Option<f64>,
    pairs: &'a [[u32; 2]],
    laws: &'a [PairLaw],
    nm: usize,
    dt: f64,
    /// The periodic box (read only by the passes compiled with `PERIODIC`).
    images: Images,
}

impl PairPass<'_> {
    /// The law (normal spring `N`) for a chunk of touching candidates, T::LANES contacts
    /// at a time (a short last group repeats its last contact in the spare lanes and
    /// keeps one result); with a `ROLLING` model (1 CDT, 2 EPSD2; 0 none), each contact's
    /// rolling couple on i into `couples[k]` for `chunk[k]` (j gets its negative;
    /// `couples` is not touched without). EPSD2 reads and writes its torque in `rolls`
    /// (one slot per candidate, valid where `on` says the contact existed).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn chunk<
        N: NormalLaw,
        T: Real,
        const PERIODIC: bool,
        const TANGENTIAL: bool,
        const ROLLING: u8,
        const COHESIVE: bool,
    >(
        &self,
        chunk: &[u32],
        outs: &mut [PairOut],
        on: &mut [bool],
        xis: &mut [DVec3],
        rolls: &mut [DVec3],
        couples: &mut [DVec3],
    ) {
        let tangential = TANGENTIAL;
        let np = self.ids.len();
        // One material: the law's lanes once for the chunk.
        let single_law = self
            .single_law
            .map(|law| LawLanes::<T>::from_array([law; 4]));
        for (g, (outs, qs)) in outs
            .chunks_mut(T::LANES)
            .zip(chunk.chunks(T::LANES))
            .enumerate()
        {
            // Lane l's candidate; a short last group repeats its last one.
            let q = per_lane!(T, l => qs[l.min(qs.len() - 1)] as usize);
            let ij = per_lane!(T, l => {
                let [a, b] = self.pairs[q[l]];
                let (a, b) = (a as usize, b as usize);
                if a >= np || b >= np {
                    unreachable!("candidate pairs index storage");
                }
                // The list is oriented lower id first (`NeighbourList::build_pairs`), so
                // i is the lower id and both sides of a boundary get the same bits.
                debug_assert!(self.ids[a] < self.ids[b]);
                (a, b)
            });
            let (ri, rj) = match self.uniform {
                Some(r) => (T::splat(r), T::splat(r)),
                None => (
                    T::from_array(per_lane!(T, l => self.radius[ij[l].0])),
                    T::from_array(per_lane!(T, l => self.radius[ij[l].1])),
                ),
            };
            let (r_eff, m_red) = match self.single {
                Some([r, m]) => (T::splat(r), T::splat(m)),
                None => {
                    let c = per_lane!(T, l => {
                        let (a, b) = ij[l];
                        self.table.get(a, b, self.species, self.radius, self.mass)
                    });
                    (
                        T::from_array([c[0][0], c[1][0], c[2][0], c[3][0]]),
                        T::from_array([c[0][1], c[1][1], c[2][1], c[3][1]]),
                    )
                }
            };
            let d = V3::<T>::from_array(per_lane!(T, l => {
                let (i, j) = ij[l];
                separation::<PERIODIC>(&self.images, &self.pos[i], &self.pos[j])
            }));
            let laws = match single_law {
                Some(law) => law,
                None => LawLanes::<T>::from_array(per_lane!(T, l => {
                    let (i, j) = ij[l];
                    &self.laws[self.material[i] as usize * self.nm + self.material[j] as usize]
                })),
            };
            let d2 = d.dot(d);
            let (n, overlap) = contact_geometry(d, d2, ri + rj);
            let half = T::splat(0.5);
            let ai = ri - half * overlap;
            let aj = rj - half * overlap;
            let vi = V3::<T>::from_array(per_lane!(T, l => self.vel[ij[l].0]));
            let vj = V3::<T>::from_array(per_lane!(T, l => self.vel[ij[l].1]));
            let wi = V3::<T>::from_array(per_lane!(T, l => self.omega[ij[l].0]));
            let wj = V3::<T>::from_array(per_lane!(T, l => self.omega[ij[l].1]));
            let relative_velocity = vi - vj - (wi.scale(ai) + wj.scale(aj)).cross(n);
            let mut xi = if tangential {
                V3::<T>::from_array(per_lane!(T, l => xis[q[l]]))
            } else {
                V3::splat(DVec3::ZERO)
            };
            let parts = contact_parts::<N, T>(
                &laws,
                n,
                overlap,
                relative_velocity,
                r_eff,
                m_red,
                tangential.then_some(&mut xi),
                T::splat(self.dt),
            );
            let (f_n, f_t) = (parts.normal, parts.tangential);
            let f_n = if COHESIVE {
                let area = pair_contact_area(ri, rj, overlap, d2);
                f_n - n.scale(sjkr_attraction(laws.cohesion, area))
            } else {
                f_n
            };
            if ROLLING == 1 {
                let m = rolling_couple::<N, T>(&laws, n, overlap, r_eff, wi - wj).to_array();
                let cs = &mut couples[g * T::LANES..g * T::LANES + qs.len()];
                for (c, m) in cs.iter_mut().zip(m) {
                    *c = m;
                }
            } else if ROLLING == 2 {
                // The torque held since the last step (zero for a contact that is new).
                let held = V3::<T>::from_array(per_lane!(T, l => {
                    if on[q[l]] {
                        rolls[q[l]]
                    } else {
                        DVec3::ZERO
                    }
                }));
                let m = rolling_spring::<T>(
                    &laws,
                    n,
                    r_eff,
                    parts.tangential_stiffness,
                    parts.normal_magnitude,
                    wi - wj,
                    held,
                    T::splat(self.dt),
                )
                .to_array();
                let cs = &mut couples[g * T::LANES..g * T::LANES + qs.len()];
                for (l, (c, &q)) in cs.iter_mut().zip(qs).enumerate() {
                    rolls[q as usize] = m[l];
                    *c = -m[l];
                }
            }
            let force = (f_n + f_t).to_array();
            let lever = n.cross(f_t).to_array();
            let (a_i, a_j) = (ai.to_array(), aj.to_array());
            let xi = xi.to_array();
            for (l, (o, &q)) in outs.iter_mut().zip(qs).enumerate() {
                if tangential {
                    on[q as usize] = true;
                    xis[q as usize] = xi[l];
                }
                *o = PairOut {
                    i: ij[l].0 as u32,
                    j: ij[l].1 as u32,
                    force: force[l],
                    lever: Lever {
                        c: lever[l],
                        ai: a_i[l],
                        aj: a_j[l],
                    },
                };
            }
        }
    }
}

impl PairPass<'_> {
    /// [`PairPass::chunk`] four contacts at a time, compiled for AVX (the lane
    /// operations inline into this function, so they are AVX instructions).
    ///
    /// # Safety
    /// The processor must have AVX ([`crate::lanes::avx_available`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn chunk_avx<
        N: NormalLaw,
        const PERIODIC: bool,
        const TANGENTIAL: bool,
        const ROLLING: u8,
        const COHESIVE: bool,
    >(
        &self,
        chunk: &[u32],
        outs: &mut [PairOut],
        on: &mut [bool],
        xis: &mut [DVec3],
        rolls: &mut [DVec3],
        couples: &mut [DVec3],
    ) {
        self.chunk::<N, crate::lanes::F64x4, PERIODIC, TANGENTIAL, ROLLING, COHESIVE>(
            chunk, outs, on, xis, rolls, couples,
        )
    }

    /// [`PairPass::chunk`] at the width `lanes` (1, 2 or 4, as [`World::pair_law_lanes`]
    /// chose), for one choice of the slots.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn chunk_at<
        N: NormalLaw,
        const PERIODIC: bool,
        const TANGENTIAL: bool,
        const ROLLING: u8,
        const COHESIVE: bool,
    >(
        &self,
        lanes: usize,
        chunk: &[u32],
        outs: &mut [PairOut],
        on: &mut [bool],
        xis: &mut [DVec3],
        rolls: &mut [DVec3],
        couples: &mut [DVec3],
    ) {
        macro_rules! width {
            ($t:ty) => {
                self.chunk::<N, $t, PERIODIC, TANGENTIAL, ROLLING, COHESIVE>(
                    chunk, outs, on, xis, rolls, couples,
                )
            };
        }
        match lanes {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: width 4 is chosen only where `avx_available` said yes.
            4 => unsafe {
                self.chunk_avx::<N, PERIODIC, TANGENTIAL, ROLLING, COHESIVE>(
                    chunk, outs, on, xis, rolls, couples,
                )
            },
            #[cfg(target_arch = "x86_64")]
            2 => width!(crate::lanes::F64x2),
            _ => width!(f64),
        }
    }

    /// [`PairPass::chunk_at`] out of line: one call a chunk of 64 contacts. Inlined into
    /// the force loop, every instance of the slots made one function of them all (192
    /// copies of the law), which took LLVM minutes to compile.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn chunk_apart<
        N: NormalLaw,
        const PERIODIC: bool,
        const TANGENTIAL: bool,
        const ROLLING: u8,
        const COHESIVE: bool,
    >(
        &self,
        lanes: usize,
        chunk: &[u32],
        outs: &mut [PairOut],
        on: &mut [bool],
        xis: &mut [DVec3],
        rolls: &mut [DVec3],
        couples: &mut [DVec3],
    ) {
        self.chunk_at::<N, PERIODIC, TANGENTIAL, ROLLING, COHESIVE>(
            lanes, chunk, outs, on, xis, rolls, couples,
        )
    }

    /// [`PairPass::chunk_at`] for the scene's slots: its normal law, box, tangential
    /// history, rolling resistance and cohesion, each a constant of its instance (the
    /// seed's has no branch on whether a spring, a couple or an attraction exists). The
    /// seed's instance (Hertz, no box, history, nothing else) is inlined into the force
    /// loop, as it was before the slots existed; every other is [`PairPass::chunk_apart`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn chunk_for(
        &self,
        slots: PairSlots,
        lanes: usize,
        chunk: &[u32],
        outs: &mut [PairOut],
        on: &mut [bool],
        xis: &mut [DVec3],
        rolls: &mut [DVec3],
        couples: &mut [DVec3],
    ) {
        let PairSlots {
            law:
                LawSlots {
                    linear,
                    crossed,
                    rolling,
                    rolling_history,
                    cohesive,
                },
            periodic,
            tangential,
        } = slots;
        if !(linear || crossed || periodic || rolling || cohesive) && tangential {
            return self.chunk_at::<Hertz, false, true, 0, false>(
                lanes, chunk, outs, on, xis, rolls, couples,
            );
        }
        // One branch per slot, the constants chosen so far carried down to the call. The
        // rolling slot's model is 0 (none), 1 (CDT) or 2 (EPSD2, which the plan models
        // only with tangential history, whose slots hold its torque).
        let roll = match (rolling, rolling_history) {
            (false, _) => 0,
            (true, false) => 1,
            (true, true) => 2,
        };
        macro_rules! apart {
            ($n:ty, $p:literal, $t:literal, $r:literal) => {
                if cohesive {
                    self.chunk_apart::<$n, $p, $t, $r, true>(
                        lanes, chunk, outs, on, xis, rolls, couples,
                    )
                } else {
                    self.chunk_apart::<$n, $p, $t, $r, false>(
                        lanes, chunk, outs, on, xis, rolls, couples,
                    )
                }
            };
        }
        macro_rules! by_rolling {
            ($n:ty, $p:literal, true) => {
                match roll {
                    0 => apart!($n, $p, true, 0),
                    1 => apart!($n, $p, true, 1),
                    _ => apart!($n, $p, true, 2),
                }
            };
            ($n:ty, $p:literal, false) => {
                match roll {
                    0 => apart!($n, $p, false, 0),
                    1 => apart!($n, $p, false, 1),
                    _ => unreachable!("a rolling history is planned with tangential history"),
                }
            };
        }
        macro_rules! by_tangential {
            ($n:ty, $p:literal) => {
                if tangential {
                    by_rolling!($n, $p, true)
                } else {
                    by_rolling!($n, $p, false)
                }
            };
        }
        macro_rules! by_periodic {
            ($n:ty) => {
                if periodic {
                    by_tangential!($n, true)
                } else {
                    by_tangential!($n, false)
                }
            };
        }
        // A crossed tangential spring is modelled only with its history (the plan sets
        // `crossed` only with `tangential`): those instances alone exist.
        macro_rules! crossed {
            ($n:ty) => {{
                debug_assert!(tangential, "a crossed tangential spring has history");
                if periodic {
                    by_rolling!($n, true, true)
                } else {
                    by_rolling!($n, false, true)
                }
            }};
        }
        match (linear, crossed) {
            (false, false) => by_periodic!(Hertz),
            (true, false) => by_periodic!(Hooke),
            (false, true) => crossed!(HertzLinear),
            (true, true) => crossed!(HookeMindlin),
        }
    }
}

/// The slots of the contact law a scene models beyond the seed's Hertz–Mindlin law
/// (from the plan's [`crate::plan::Models`]).
#[derive(Clone, Copy)]
struct LawSlots {
    /// Hooke's spring instead of Hertz's.
    linear: bool,
    /// The tangential spring is not the normal law's own (with tangential history only).
    crossed: bool,
    /// A rolling couple.
    rolling: bool,
    /// The couple is EPSD2's spring, with a torque per contact (with `rolling`).
    rolling_history: bool,
    /// An SJKR attraction.
    cohesive: bool,
}

impl LawSlots {
    /// Whether any slot is not the seed's (the wall path then takes the out-of-line law).
    fn any(self) -> bool {
        self.linear || self.crossed || self.rolling || self.cohesive
    }
}

/// What the pair pass is compiled for ([`PairPass::chunk_for`]).
#[derive(Clone, Copy)]
struct PairSlots {
    /// The law's slots.
    law: LawSlots,
    /// A periodic box.
    periodic: bool,
    /// Tangential history (some μ > 0).
    tangential: bool,
}

/// Add the rolling couples of a chunk of pair contacts (`couples[k]` on `outs[k].i`, its
/// negative on `.j`); the slots of the first that cannot be represented, if one cannot.
fn add_couples<A: Accumulate>(
    acc: &mut A,
    sums: &mut Sums,
    outs: &[PairOut],
    couples: &[DVec3],
) -> Option<(usize, usize)> {
    let mut bad = None;
    for (o, &m) in outs.iter().zip(couples) {
        let (i, j) = (o.i as usize, o.j as usize);
        if !acc.couple(sums, i, j, m) {
            bad.get_or_insert((i, j));
        }
    }
    bad
}

/// Add a chunk of evaluated pair contacts to the sums; the slots of the first contact
/// that cannot be represented, if one cannot (every contact is added all the same). A
/// function of its own, compiled once per accumulation mode, so that the units and
/// limits stay in registers: inside the force loop they were reloaded from the stack
/// for every contribution.
#[inline(never)]
fn add_pairs<A: Accumulate>(
    acc: &mut A,
    sums: &mut Sums,
    outs: &[PairOut],
    tangential: bool,
) -> Option<(usize, usize)> {
    let mut bad = None;
    for o in outs {
        let (i, j) = (o.i as usize, o.j as usize);
        if !acc.pair(sums, i, j, o.force, tangential.then_some(o.lever)) {
            bad.get_or_insert((i, j));
        }
    }
    bad
}

/// What pass 1 reads: the candidate pairs and, per particle, position, radius and flags.
struct Candidates<'a> {
    pairs: &'a [[u32; 2]],
    pos: &'a [[i64; 3]],
    radius: &'a [f64],
    flags: &'a [u8],
    /// Some particle is a ghost or retired (flags are read only then).
    special: bool,
    /// r + r when every sphere has radius r (the plan's radius range is one value, which
    /// every particle is checked against): 2r exactly, without the loads.
    uniform: Option<f64>,
    /// The periodic box (read only by the scans compiled with `PERIODIC`).
    images: Images,
}

/// Pass 1, over every candidate: which pairs touch, their indices appended to `list`
/// (one slot per candidate) and their number returned. Only positions, radii and flags
/// are read; with friction, a pair that does not touch (or is not computed here) ends
/// its history. A function of its own, compiled once per case of the flags and radii,
/// so that its loop keeps its few values in registers: inside the force loop the count
/// of touching pairs lived on the stack and every candidate waited on its reload.
#[inline(never)]
fn touching_pairs<const PERIODIC: bool>(
    c: Candidates,
    history: Option<(&mut [bool], &mut [DVec3])>,
    list: &mut [u32],
) -> usize {
    let none = || (&mut [][..], &mut [][..]);
    match (c.special, c.uniform.is_some(), history) {
        (false, true, Some(h)) => scan::<false, true, true, PERIODIC>(&c, h, list),
        (false, false, Some(h)) => scan::<false, false, true, PERIODIC>(&c, h, list),
        (true, true, Some(h)) => scan::<true, true, true, PERIODIC>(&c, h, list),
        (true, false, Some(h)) => scan::<true, false, true, PERIODIC>(&c, h, list),
        (false, true, None) => scan::<false, true, false, PERIODIC>(&c, none(), list),
        (false, false, None) => scan::<false, false, false, PERIODIC>(&c, none(), list),
        (true, true, None) => scan::<true, true, false, PERIODIC>(&c, none(), list),
        (true, false, None) => scan::<true, false, false, PERIODIC>(&c, none(), list),
    }
}

/// [`touching_pairs`] for one case: `SPECIAL` reads the flags, `UNIFORM` takes the one
/// radius, `TANGENTIAL` ends the history of pairs that do not touch, `PERIODIC` takes
/// the nearest image of each separation.
#[inline(always)]
fn scan<const SPECIAL: bool, const UNIFORM: bool, const TANGENTIAL: bool, const PERIODIC: bool>(
    c: &Candidates,
    (on, xi): (&mut [bool], &mut [DVec3]),
    list: &mut [u32],
) -> usize {
    let n = c.pos.len();
    // Every slice cut to its loop's length, so that one check covers each index.
    let (pos, radius, flags) = (c.pos, &c.radius[..n], &c.flags[..n]);
    let m = c.pairs.len();
    let list = &mut list[..m];
    let (on, xi) = if TANGENTIAL {
        (&mut on[..m], &mut xi[..m])
    } else {
        (on, xi)
    };
    let two_r = c.uniform.unwrap_or(0.0);
    let mut count = 0usize;
    for (q, &[a, b]) in c.pairs.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        if a >= n || b >= n {
            unreachable!("candidate pairs index storage");
        }
        let computed = !SPECIAL || pair_computed(flags[a], flags[b]);
        // d(a, b) = −d(b, a) exactly, so d² has the bits of the oriented pair's.
        let rsum = if UNIFORM {
            two_r
        } else {
            radius[a] + radius[b]
        };
        let d = separation::<PERIODIC>(&c.images, &pos[a], &pos[b]);
        let touch = computed & (d.dot(d) < rsum * rsum);
        // Branch-free append: about one candidate in five touches, at random.
        list[count] = q as u32;
        count += touch as usize;
        // Rare (a contact ended), so this branch is well predicted.
        if TANGENTIAL && on[q] && !touch {
            on[q] = false;
            xi[q] = DVec3::ZERO;
        }
    }
    count
}

/// The most candidate features of one wall for one sphere: a mesh's triangles within
/// reach, which the plan bounds (`walls::mesh::MAX_NEAR`; a plate's face and slot edges
/// are far fewer).
const MANIFOLD: usize = crate::walls::mesh::MAX_NEAR;

/// What the law of a wall contact reads besides the particle.
struct WallPass<'a> {
    walls: &'a [Wall],
    frames: &'a [crate::walls::WallFrame],
    laws: &'a [PairLaw],
    nm: usize,
    dt: f64,
    tangential: bool,
    /// The law's slots.
    law: LawSlots,
    wall_velocity: bool,
    translation: bool,
    posed: bool,
    ids: &'a [u32],
    radius: &'a [f64],
    vel: &'a [DVec3],
    omega: &'a [DVec3],
    mass: &'a [f64],
    material: &'a [u16],
}

impl WallPass<'_> {
    /// One wall candidate of particle k and wall w, with its spring slot (`on`, ξ) when
    /// the scene has tangential history: with no `touch`, the spring is cleared and the
    /// answer is None; else the contact is applied ([`WallPass::contact`]) and its result
    /// returned. The grouped (multi-feature) and the single-feature wall loops share it.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn candidate<A: Accumulate>(
        &self,
        acc: &mut A,
        sums: &mut Sums,
        records: Option<&mut Vec<ContactRecord>>,
        k: usize,
        w: usize,
        rel: DVec3,
        touch: Option<WallContact>,
        slot: Option<WallSlot>,
    ) -> Option<Result<(), u32>> {
        let Some(wc) = touch else {
            if let Some(WallSlot { on, xi, .. }) = slot {
                if *on {
                    *on = false;
                    *xi = DVec3::ZERO;
                }
            }
            return None;
        };
        let (spring, roll) = match slot {
            Some(WallSlot { on, xi, roll }) => {
                // A rolling torque counts only for a contact that existed (`on`).
                let roll = roll.map(|m| {
                    if !*on {
                        *m = DVec3::ZERO;
                    }
                    m
                });
                *on = true;
                (Some(xi), roll)
            }
            None => (None, None),
        };
        Some(self.contact(acc, sums, records, k, w, rel, wc, spring, roll))
    }

    /// The force of one wall contact (particle slot k, wall w, centre `rel` relative to
    /// the world's axis point, not moved into a translated wall's place) through the law
    /// into the sums, recorded when asked. `Err` names
    /// the partner key of a contribution that cannot be represented.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn contact<A: Accumulate>(
        &self,
        acc: &mut A,
        sums: &mut Sums,
        records: Option<&mut Vec<ContactRecord>>,
        k: usize,
        w: usize,
        rel: DVec3,
        wc: WallContact,
        spring: Option<&mut DVec3>,
        roll: Option<&mut DVec3>,
    ) -> Result<(), u32> {
        let p = self;
        let wall = &self.walls[w];
        let frame = &self.frames[w];
        let r = p.radius[k];
        let n = wc.normal;
        let a = r - 0.5 * wc.overlap;
        let v_wall = if !self.wall_velocity {
            DVec3::ZERO
        } else if self.posed && wall.pose.is_some() {
            // A wall turning about its own axis: v + Ω â × (p − T − c).
            wall.velocity_at(frame, rel - n * a)
        } else if !self.translation {
            // No wall of the scene translates (the seed's silo): the rotation alone.
            if wall.rotation.is_some() {
                Wall::surface_velocity(frame, rel - n * a)
            } else {
                DVec3::ZERO
            }
        } else {
            // v + Ω ẑ × (p − T) at the contact point p.
            match (wall.rotation.is_some(), wall.translation.is_some()) {
                (true, true) => {
                    Wall::surface_velocity(frame, rel - n * a - frame.offset) + frame.velocity
                }
                (true, false) => Wall::surface_velocity(frame, rel - n * a),
                (false, true) => frame.velocity,
                (false, false) => DVec3::ZERO,
            }
        };
        let c = ContactPoint {
            normal: n,
            overlap: wc.overlap,
            relative_velocity: p.vel[k] - v_wall - (p.omega[k] * a).cross(n),
            r_eff: r,
            reduced_mass: p.mass[k],
        };
        let law = &self.laws[w * self.nm + p.material[k] as usize];
        let key = WALL_KEY + w as u32;
        let (f, couple) = if self.law.any() {
            let w_rel = p.omega[k] - wall.angular_velocity(frame);
            other_wall_force(law, &c, spring, roll, self.dt, self.law, w_rel)
        } else {
            (contact_force::<Hertz>(law, &c, spring, self.dt), None)
        };
        let total = f.normal + f.tangential;
        if let Some(r) = records {
            r.push(ContactRecord {
                i: p.ids[k],
                j: key,
                force: total,
                centre_i: rel,
                other: rel - n * a,
            });
        }
        let mut torque = self.tangential.then(|| n.cross(f.tangential) * -a);
        if let Some(m) = couple {
            torque = Some(torque.unwrap_or(DVec3::ZERO) + m);
        }
        if acc.wall(sums, k, total, torque) {
            Ok(())
        } else {
            Err(key)
        }
    }
}

/// A wall contact under any law but the plain Hertz–Mindlin one (the scene's `slots`:
/// Hooke's spring; the rolling couple on the sphere for the relative angular velocity
/// `w_rel`, CDT's or EPSD2's from its torque `roll`; the SJKR attraction k_c π δ (2r − δ)),
/// out of line: inlined beside the Hertz law in the wall loop, a second copy of the law
/// cost the Hertz scenes 0.25 % of their instructions (callgrind, the seed silo) by how
/// the loop's registers were allocated.
#[inline(never)]
fn other_wall_force(
    law: &PairLaw,
    c: &ContactPoint,
    spring: Option<&mut DVec3>,
    roll: Option<&mut DVec3>,
    dt: f64,
    slots: LawSlots,
    w_rel: DVec3,
) -> (crate::contact::ContactForce, Option<DVec3>) {
    fn with<N: NormalLaw>(
        law: &PairLaw,
        c: &ContactPoint,
        spring: Option<&mut DVec3>,
        roll: Option<&mut DVec3>,
        dt: f64,
        slots: LawSlots,
        w_rel: DVec3,
    ) -> (crate::contact::ContactForce, Option<DVec3>) {
        let parts = contact_parts_of::<N>(law, c, spring, dt);
        let lanes = LawLanes::<f64>::from_array([law; 4]);
        let (n, overlap, r) = (V3::from(c.normal), c.overlap, c.r_eff);
        let mut f = crate::contact::ContactForce {
            normal: parts.normal.into(),
            tangential: parts.tangential.into(),
        };
        if slots.cohesive {
            let area = wall_contact_area(c.r_eff, c.overlap);
            f.normal -= c.normal * sjkr_attraction(law.cohesion, area);
        }
        let couple = match (slots.rolling, roll) {
            (false, _) => None,
            (true, None) => {
                Some(rolling_couple::<N, f64>(&lanes, n, overlap, r, V3::from(w_rel)).into())
            }
            (true, Some(held)) => {
                let m: DVec3 = rolling_spring::<f64>(
                    &lanes,
                    n,
                    r,
                    parts.tangential_stiffness,
                    parts.normal_magnitude,
                    V3::from(w_rel),
                    V3::from(*held),
                    dt,
                )
                .into();
                *held = m;
                Some(-m)
            }
        };
        (f, couple)
    }
    match (slots.linear, slots.crossed) {
        (false, false) => with::<Hertz>(law, c, spring, roll, dt, slots, w_rel),
        (true, false) => with::<Hooke>(law, c, spring, roll, dt, slots, w_rel),
        (false, true) => with::<HertzLinear>(law, c, spring, roll, dt, slots, w_rel),
        (true, true) => with::<HookeMindlin>(law, c, spring, roll, dt, slots, w_rel),
    }
}

/// A wall candidate's history slot: whether the contact existed at the last evaluation,
/// its ξ, and the rolling torque where the rolling model has one.
struct WallSlot<'a> {
    on: &'a mut bool,
    xi: &'a mut DVec3,
    roll: Option<&'a mut DVec3>,
}

/// Within one (particle, wall) group of candidates: a spring whose feature touched at
/// the last evaluation and touches no more passes to a feature that touches now for the
/// first time and that the shape calls adjacent to it, in feature order (each spring
/// once), with its rolling torque where `roll` holds them. The law then turns it into
/// the new contact's tangent plane, as every spring.
fn pass_springs(
    wall: &Wall,
    features: &[u32],
    touches: &[Option<WallContact>],
    on: &mut [bool],
    xi: &mut [DVec3],
    roll: &mut [DVec3],
) {
    for to in 0..features.len() {
        if on[to] || touches[to].is_none() {
            continue;
        }
        let from = (0..features.len()).find(|&g| {
            on[g] && touches[g].is_none() && wall.shape.adjacent(features[g], features[to])
        });
        if let Some(g) = from {
            xi[to] = xi[g];
            on[to] = true;
            on[g] = false;
            xi[g] = DVec3::ZERO;
            // The rolling torque passes with it (where modelled: else `roll` is empty).
            if !roll.is_empty() {
                roll[to] = roll[g];
            }
        }
    }
}

impl World {
    /// Evaluate at most `width` pair contacts at once (1, 2 or 4; by default the widest
    /// the processor has) and return the width used, which the processor may limit.
    /// For tests and benchmarks: every width gives the same bits.
    #[doc(hidden)]
    pub fn pair_law_lanes(&mut self, width: usize) -> usize {
        self.lanes = crate::lanes::widest().min(match width {
            0..=1 => 1,
            2..=3 => 2,
            _ => 4,
        });
        self.lanes
    }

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
            Accumulation::Fixed => {
                let mut sums = core::mem::take(&mut self.fixed);
                let r = self.compute_forces_with(&mut sums);
                self.fixed = sums;
                r
            }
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
            units: self.plan.units,
            ids: &p.id,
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
        // One slot per candidate, kept between steps (resized only when the list
        // changes), so that the branch-free append below needs no zeroing every step:
        // only the first `count` slots are read.
        let touching = &mut self.touching;
        touching.resize(self.grid.pairs.len(), 0);
        // Every sphere of one radius when the plan's radius range is one value (every
        // particle is checked against it): then neither pass loads radii.
        let (r_min, r_max) = self.plan.radius_range;
        let uniform = (r_min == r_max).then_some(r_max);
        let images = self.images;
        let periodic = images.any();
        let candidates = Candidates {
            pairs: &self.grid.pairs,
            pos: &p.pos,
            radius: &p.radius,
            flags: &p.flags,
            special: self.special,
            uniform: uniform.map(|r| r + r),
            images,
        };
        let history = tangential.then_some((&mut h.pair_on[..], &mut h.pair_xi[..]));
        let count = if periodic {
            touching_pairs::<true>(candidates, history, touching)
        } else {
            touching_pairs::<false>(candidates, history, touching)
        };
        let touching = &touching[..count];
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
        // The rolling torques, where the rolling model has them (else empty).
        let rl = if self.plan.models.rolling_history {
            pairs_len
        } else {
            0
        };
        let rolls = &mut h.pair_roll[..rl];
        let pass = PairPass {
            ids,
            radius,
            pos,
            vel,
            omega,
            material,
            mass,
            species,
            table,
            single,
            single_law: (nm == 1).then(|| &laws[0]),
            uniform,
            pairs,
            laws,
            nm,
            dt,
            images,
        };
        let lanes = self.lanes;
        let rolling = self.plan.models.rolling;
        let law_slots = LawSlots {
            linear: self.plan.models.linear,
            crossed: self.plan.models.crossed,
            rolling,
            rolling_history: self.plan.models.rolling_history,
            cohesive: self.plan.models.cohesion,
        };
        let slots = PairSlots {
            law: law_slots,
            periodic,
            tangential,
        };
        let mut couples = [DVec3::ZERO; CHUNK];
        for chunk in touching.chunks(CHUNK) {
            let outs = &mut out[..chunk.len()];
            pass.chunk_for(slots, lanes, chunk, outs, on, xis, rolls, &mut couples[..]);
            let outs = &out[..chunk.len()];
            if let Some(r) = records.as_mut() {
                for o in outs {
                    let (i, j) = (o.i as usize, o.j as usize);
                    // Owned-ghost pairs are recorded by both domains; the owner of i keeps it.
                    if p.flags[i] == 0 {
                        r.push(ContactRecord {
                            i: p.id[i],
                            j: p.id[j],
                            force: o.force,
                            centre_i: rel_metres(&p.pos[i], &origin),
                            // In a periodic box, the image of j the contact is with.
                            other: rel_metres(&images.image_near(&p.pos[j], &p.pos[i]), &origin),
                        });
                    }
                }
            }
            let mut bad = add_pairs(acc, &mut sums, outs, tangential);
            if rolling {
                let c = add_couples(acc, &mut sums, outs, &couples[..chunk.len()]);
                bad = bad.or(c);
            }
            if let Some((i, j)) = bad {
                error.get_or_insert(StepError::ForceOutOfRange {
                    id: p.id[i],
                    partner: p.id[j],
                });
            }
        }
        let rolling_history = self.plan.models.rolling_history;
        let wall_velocity = self.plan.models.wall_velocity;
        let translation = self.plan.models.wall_translation;
        let frames = self.plan.models.wall_frames;
        // The sphere's centre in the place of a translated wall, and in the own frame of
        // a posed one (where no wall of the scene translates or has a pose, nothing is
        // subtracted or turned: the seed's path is unchanged).
        let placed = |rel: DVec3, f: &crate::walls::WallFrame| {
            if translation {
                rel - f.offset
            } else {
                rel
            }
        };
        let walls = WallPass {
            walls: &self.walls,
            frames: &self.frames,
            laws: wall_laws,
            nm,
            dt,
            tangential,
            law: law_slots,
            wall_velocity,
            translation,
            posed: frames,
            ids,
            radius,
            vel,
            omega,
            mass,
            material,
        };
        let features = &self.grid.wall_features;
        let candidates = &self.grid.walls;
        // A wall whose removal time has come touches nothing (asked only in a scene with
        // a removal: the seed's path is unchanged).
        let now = self.steps as f64 * dt;
        let removal = self.plan.models.wall_removal;
        let gone = |w: usize| removal && self.walls[w].gone(now);
        if self.plan.models.wall_features {
            let mut q = 0;
            while q < candidates.len() {
                // The candidates of one (particle, wall): contiguous, ordered by feature.
                let first = candidates[q];
                let mut end = q + 1;
                while end < candidates.len() && candidates[end] == first {
                    end += 1;
                }
                let [k, w] = first;
                let (k, w) = (k as usize, w as usize);
                let group = q..end;
                q = end;
                if p.flags[k] != 0 {
                    if tangential {
                        for g in group {
                            h.wall_on[g] = false;
                            h.wall_xi[g] = DVec3::ZERO;
                        }
                    }
                    continue;
                }
                let rel = rel_metres(&p.pos[k], &origin);
                let r = p.radius[k];
                let wall = &self.walls[w];
                let frame = &self.frames[w];
                // Geometry first, so that a spring whose feature stopped touching can
                // pass to an adjacent one that started (docs/architecture.md, "The next
                // two seams"): a sphere crossing from a plate's face onto a slot's edge
                // keeps its history.
                let mut touches: heapless::Vec<Option<WallContact>, MANIFOLD> =
                    heapless::Vec::new();
                let at = if frames {
                    wall.own(rel, frame)
                } else {
                    placed(rel, frame)
                };
                let mut push = |c: Option<WallContact>| {
                    if touches.push(c).is_err() {
                        unreachable!("a wall names at most {MANIFOLD} features for one sphere");
                    }
                };
                if gone(w) {
                    group.clone().for_each(|_| push(None));
                } else if frames {
                    // Found in a posed wall's own frame: normal and torque arm back in
                    // the world's.
                    wall.touch_each(at, r, &features[group.clone()], frame, |c| {
                        push(c.map(|c| wall.to_world(c)))
                    });
                } else {
                    wall.touch_each(at, r, &features[group.clone()], frame, push);
                }
                // A spring passes only between two features of a group.
                if tangential && group.len() > 1 {
                    let rolls = if rolling_history {
                        &mut h.wall_roll[group.clone()]
                    } else {
                        &mut []
                    };
                    pass_springs(
                        wall,
                        &features[group.clone()],
                        &touches,
                        &mut h.wall_on[group.clone()],
                        &mut h.wall_xi[group.clone()],
                        rolls,
                    );
                }
                for (g, c) in group.zip(touches.iter().copied()) {
                    let slot = tangential.then(|| WallSlot {
                        on: &mut h.wall_on[g],
                        xi: &mut h.wall_xi[g],
                        roll: rolling_history.then(|| &mut h.wall_roll[g]),
                    });
                    if let Some(done) =
                        walls.candidate(acc, &mut sums, records.as_mut(), k, w, rel, c, slot)
                    {
                        contacts += 1;
                        if let Err(key) = done {
                            error.get_or_insert(StepError::ForceOutOfRange {
                                id: p.id[k],
                                partner: key,
                            });
                        }
                    }
                }
            }
        } else {
            for (q, &[k, w]) in candidates.iter().enumerate() {
                let (k, w) = (k as usize, w as usize);
                let rel = rel_metres(&p.pos[k], &origin);
                let touch = if p.flags[k] != 0 || gone(w) {
                    None
                } else if frames {
                    let (wall, frame) = (&self.walls[w], &self.frames[w]);
                    let c = wall.touch(wall.own(rel, frame), p.radius[k], 0, frame);
                    c.map(|c| wall.to_world(c))
                } else {
                    let frame = &self.frames[w];
                    self.walls[w].touch(placed(rel, frame), p.radius[k], 0, frame)
                };
                let slot = tangential.then(|| WallSlot {
                    on: &mut h.wall_on[q],
                    xi: &mut h.wall_xi[q],
                    roll: rolling_history.then(|| &mut h.wall_roll[q]),
                });
                if let Some(done) =
                    walls.candidate(acc, &mut sums, records.as_mut(), k, w, rel, touch, slot)
                {
                    contacts += 1;
                    if let Err(key) = done {
                        error.get_or_insert(StepError::ForceOutOfRange {
                            id: p.id[k],
                            partner: key,
                        });
                    }
                }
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
