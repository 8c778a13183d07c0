//! The neighbour search never misses a contact: the grid + Verlet list finds exactly
//! the contacting pairs an O(N²) search finds, for mixed radii, particles on cell
//! boundaries and scenes far from the origin, in a box periodic along x, y or both or
//! in none (the nearest image of every pair) — also after fast motion.

use glam::DVec3;
use proptest::prelude::*;
use silodem::validate::{paper_config, PAPER_RADIUS};
use silodem_core::world::pair_overlap;
use silodem_core::{ParticleInit, Period, Periodic, Plan, World};
use std::collections::BTreeSet;

/// Whether the particles at storage indices a and b overlap: the kernel's own test
/// (`pair_overlap`) on the nearest image of their separation (the plain one where
/// nothing repeats).
fn touch(w: &World, a: usize, b: usize) -> bool {
    let p = w.particles();
    let image = w.images().image_near(&p.pos[b], &p.pos[a]);
    pair_overlap(&p.pos[a], &image, p.radius[a], p.radius[b]).is_some()
}

fn contacts_grid(w: &World) -> BTreeSet<(u32, u32)> {
    let p = w.particles();
    let mut out = BTreeSet::new();
    for &[a, b] in w.candidate_pairs() {
        let (a, b) = (a as usize, b as usize);
        if touch(w, a, b) {
            out.insert((p.id[a].min(p.id[b]), p.id[a].max(p.id[b])));
        }
    }
    out
}

fn contacts_brute(w: &World) -> BTreeSet<(u32, u32)> {
    let p = w.particles();
    let mut out = BTreeSet::new();
    for a in 0..w.len() {
        for b in a + 1..w.len() {
            if touch(w, a, b) {
                out.insert((p.id[a].min(p.id[b]), p.id[a].max(p.id[b])));
            }
        }
    }
    out
}

/// (radius, position, velocity) per particle; a shift of the whole scene; snap to cells;
/// which axes repeat (0: none, 1: x, 2: y, 3: both), the box being [0, 3 cm) there.
type Scene = (Vec<(f64, [f64; 3], [f64; 3])>, f64, bool, u8);

fn scene() -> impl Strategy<Value = Scene> {
    let r = PAPER_RADIUS;
    let particle = (
        0.3 * r..r,
        prop::array::uniform3(0.0..0.03f64),
        prop::array::uniform3(-3.0..3.0f64),
    );
    (
        prop::collection::vec(particle, 2..120),
        prop_oneof![Just(0.0), Just(1000.0), Just(-1500.0)],
        any::<bool>(),
        0u8..4,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn grid_finds_exactly_the_brute_force_contacts((parts, offset, snap, axes) in scene()) {
        let r_max = PAPER_RADIUS;
        let cell = 2.0 * r_max + 0.4 * 0.3 * PAPER_RADIUS;
        let particles: Vec<ParticleInit> = parts
            .iter()
            .enumerate()
            .map(|(k, (r, x, v))| {
                let mut x = DVec3::from_array(*x);
                if snap && k % 2 == 0 {
                    // Put every other particle exactly on a cell boundary.
                    x = (x / cell).round() * cell;
                }
                ParticleInit {
                    velocity: DVec3::from_array(*v),
                    ..ParticleInit::at_rest(k as u32 * 7 + 3, *r, x + DVec3::splat(offset))
                }
            })
            .collect();
        let mut c = paper_config(1e-7, 0.9, 0.5, vec![], 0.0, 6.0);
        c.origin = DVec3::splat(offset);
        let period = Some(Period { low: 0.0, length: 0.03 });
        c.periodic = Periodic {
            x: period.filter(|_| axes & 1 != 0),
            y: period.filter(|_| axes & 2 != 0),
        };
        let plan = Plan::for_particles(c, &particles).unwrap();
        let mut w = match World::new(plan, &particles) {
            Ok(w) => w,
            Err(_) => return Ok(()), // random overlaps so deep the first force blows up
        };
        prop_assert_eq!(contacts_grid(&w), contacts_brute(&w));
        for _ in 0..40 {
            if w.run(10).is_err() {
                break;
            }
            prop_assert_eq!(contacts_grid(&w), contacts_brute(&w));
        }
    }
}
