//! Reproducibility properties (issue "Prove bitwise reproducibility"), by proptest:
//!
//! * the storage order of the particles does not matter: any permutation of the input
//!   list gives the same state hash after 1000 steps (the hash visits particles by id,
//!   and forces are integer sums, so nothing may depend on where a particle is stored);
//! * a shift of the whole scene — particle positions and `Config::origin`, to which the
//!   walls are relative — by a whole number of lattice steps (up to ±1000 m per axis)
//!   leaves the relative state unchanged bit for bit: positions relative to the origin
//!   on the lattice, momenta, angular momenta, orientations and springs;
//! * the Verlet skin — so how often, and with how many candidates, the neighbour list is
//!   built — does not change the state hash (the list is not part of the state).
//!
//! Case counts are small so the file runs in a few seconds in the test profile.

use glam::DVec3;
use proptest::prelude::*;
use silodem_core::fixed::POS_UNIT;
use silodem_core::{Config, ParticleInit, Translation, World};
use silodem_tests::golden;
use std::sync::OnceLock;

/// The scenes the properties run on: the golden collision box, the small silo (any
/// seed: friction, rotating bottom with a rim, orientations) and the discharge.
fn parts(scene: usize, seed: u64) -> (Config, Vec<ParticleInit>) {
    match scene {
        0 => golden::collision_box_parts(),
        1 => (golden::silo_config(), golden::silo_particles(seed)),
        _ => golden::discharge_parts(),
    }
}

/// A scene and a permutation of its particle list.
fn scene_and_permutation() -> impl Strategy<Value = (usize, u64, Vec<usize>)> {
    (0usize..3, 0u64..1000).prop_flat_map(|(scene, seed)| {
        let n = parts(scene, seed).1.len();
        (
            Just(scene),
            Just(seed),
            Just((0..n).collect::<Vec<usize>>()).prop_shuffle(),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn storage_order_does_not_change_the_state_hash(
        (scene, seed, perm) in scene_and_permutation()
    ) {
        let (config, particles) = parts(scene, seed);
        let permuted: Vec<ParticleInit> = perm.iter().map(|&k| particles[k]).collect();
        let mut a = golden::build(config.clone(), &particles);
        let mut b = golden::build(config, &permuted);
        prop_assert_eq!(a.state_hash(), b.state_hash());
        let mut contact_steps = 0;
        for _ in 0..1000 {
            a.step().unwrap();
            b.step().unwrap();
            contact_steps += a.contact_count();
        }
        prop_assert!(contact_steps > 0, "no contacts: the property would be vacuous");
        prop_assert_eq!(a.state_hash(), b.state_hash());
        prop_assert_eq!(a.contact_count(), b.contact_count());
    }
}

/// 2^-40 m: base positions are rounded to multiples of it, so that adding a shift that is
/// a multiple of 2^-20 m gives an exact f64 for |x| < 2048 m (53-bit significand), and
/// both land exactly on the 2^-52 m lattice.
const SNAP: f64 = 1.0 / (1u64 << 40) as f64;
/// Shift unit, 2^-20 m = 2^32 lattice steps.
const SHIFT_UNIT: f64 = 1.0 / (1u64 << 20) as f64;
/// Largest shift per axis, in shift units: 1000 m.
const MAX_SHIFT: i64 = 1000 << 20;
/// Steps run before comparing.
const SHIFT_STEPS: u64 = 3000;

/// The silo of the golden table (friction, rotating bottom with an off-centre orifice,
/// orientations), positions snapped to the 2^-40 m grid, shifted by `shift` units of
/// 2^-20 m together with its origin.
fn shifted_silo(shift: [i64; 3]) -> World {
    shifted_silo_with(shift, |c| c)
}

/// [`shifted_silo`] with its config changed by `edit` (before the shift).
fn shifted_silo_with(shift: [i64; 3], edit: impl Fn(Config) -> Config) -> World {
    shifted(
        edit(golden::silo_config()),
        golden::silo_particles(5),
        shift,
    )
}

/// The scene of `config` and `particles`, positions snapped to the 2^-40 m grid, shifted
/// by `shift` units of 2^-20 m together with its origin.
fn shifted(mut config: Config, particles: Vec<ParticleInit>, shift: [i64; 3]) -> World {
    let s = DVec3::new(
        shift[0] as f64 * SHIFT_UNIT,
        shift[1] as f64 * SHIFT_UNIT,
        shift[2] as f64 * SHIFT_UNIT,
    );
    let snap = |x: f64| (x / SNAP).round() * SNAP;
    let particles: Vec<ParticleInit> = particles
        .into_iter()
        .map(|p| {
            let base = DVec3::new(snap(p.position.x), snap(p.position.y), snap(p.position.z));
            let shifted = base + s;
            // The harness's own promise: the shifted coordinate is exact.
            assert_eq!(shifted - s, base, "shift is not exact in f64");
            ParticleInit {
                position: shifted,
                ..p
            }
        })
        .collect();
    config.origin += s;
    let world = golden::build(config, &particles);
    let lattice_per_unit = (SHIFT_UNIT / POS_UNIT) as i64;
    let origin = world.origin_lattice();
    for c in 0..3 {
        assert_eq!(
            origin[c],
            shift[c] * lattice_per_unit,
            "origin not shifted exactly"
        );
    }
    world
}

/// Per-particle state relative to the origin, in id order, as raw bits.
type Relative = (
    u32,
    [i64; 3],
    [i64; 3],
    [i64; 3],
    [u64; 4],
    Vec<(u32, [u64; 3])>,
);

fn relative_state(w: &World) -> Vec<Relative> {
    let o = w.origin_lattice();
    let mut out: Vec<Relative> = w
        .states()
        .into_iter()
        .map(|r| {
            let pos = [r.pos[0] - o[0], r.pos[1] - o[1], r.pos[2] - o[2]];
            let q = r.quat.to_array().map(f64::to_bits);
            let mut springs: Vec<(u32, [u64; 3])> = r
                .springs
                .iter()
                .map(|s| (s.key, s.xi.to_array().map(f64::to_bits)))
                .collect();
            springs.sort_unstable();
            (r.id, pos, r.mom, r.ang, q, springs)
        })
        .collect();
    out.sort_unstable_by_key(|r| r.0);
    out
}

/// The unshifted reference, run once for all cases.
fn reference() -> &'static (Vec<Relative>, u64, usize, u64) {
    static REF: OnceLock<(Vec<Relative>, u64, usize, u64)> = OnceLock::new();
    REF.get_or_init(|| {
        let mut w = shifted_silo([0, 0, 0]);
        let mut contact_steps = 0u64;
        for _ in 0..SHIFT_STEPS {
            w.step().unwrap();
            contact_steps += w.contact_count() as u64;
        }
        assert!(
            contact_steps > 2000,
            "reference scene too quiet: {contact_steps} contact-steps"
        );
        (
            relative_state(&w),
            w.neighbour_builds(),
            w.contact_count(),
            contact_steps,
        )
    })
}

fn shift_component() -> impl Strategy<Value = i64> {
    prop_oneof![
        1 => Just(MAX_SHIFT),
        1 => Just(-MAX_SHIFT),
        4 => -MAX_SHIFT..=MAX_SHIFT,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn lattice_shift_leaves_the_relative_state_unchanged(
        shift in [shift_component(), shift_component(), shift_component()]
    ) {
        let (want, builds, contacts, contact_steps) = reference();
        let mut w = shifted_silo(shift);
        let mut steps_with_contacts = 0u64;
        for _ in 0..SHIFT_STEPS {
            w.step().unwrap();
            steps_with_contacts += w.contact_count() as u64;
        }
        prop_assert_eq!(steps_with_contacts, *contact_steps);
        prop_assert_eq!(w.contact_count(), *contacts);
        prop_assert_eq!(w.neighbour_builds(), *builds);
        let got = relative_state(&w);
        prop_assert_eq!(got.len(), want.len());
        for (g, r) in got.iter().zip(want) {
            prop_assert_eq!(g, r, "particle {} differs after a shift of {:?} × 2^-20 m", r.0, shift);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn verlet_skin_does_not_change_the_state_hash(
        scene in 0usize..3,
        seed in 0u64..1000,
        skin in 1.0e-5f64..0.02,
    ) {
        let (config, particles) = parts(scene, seed);
        let mut a = golden::build(config.clone(), &particles);
        let mut b = golden::build(Config { skin, ..config }, &particles);
        a.run(1000).unwrap();
        b.run(1000).unwrap();
        prop_assert_eq!(a.state_hash(), b.state_hash());
    }
}

/// `particles` in another storage order: reversed, then each swapped with a scattered
/// partner (a fixed permutation, so that a failure is reproducible).
fn scrambled(particles: &[ParticleInit]) -> Vec<ParticleInit> {
    let mut order = particles.to_vec();
    order.reverse();
    let n = order.len();
    for k in 0..n {
        order.swap(k, (k * 7919 + 13) % n);
    }
    order
}

/// The golden silo's turning bottom also vibrating, obliquely (0.2 mm at 200 Hz along
/// (0.6, 0, 0.8), from 0.5 ms): the plate's offset enters the wall candidates, the
/// contact points and the surface velocity.
fn vibrating(mut c: Config) -> Config {
    c.walls[1].translation = Some(Translation::Vibration {
        amplitude: 2e-4,
        frequency: 200.0,
        direction: [0.6, 0.0, 0.8],
        start: 5e-4,
        stop: f64::INFINITY,
    });
    c
}

/// Under a vibrating, turning bottom the storage order and a shift of the whole scene
/// (with its origin, to which the plate's offset is relative) change no bit.
#[test]
fn a_vibrating_turning_bottom_keeps_storage_order_and_lattice_shift_invariance() {
    let run = |w: &mut World| {
        for _ in 0..SHIFT_STEPS {
            w.step().unwrap();
        }
    };
    let mut plain = shifted_silo_with([0, 0, 0], vibrating);
    run(&mut plain);
    let want = relative_state(&plain);
    assert_ne!(
        want,
        reference().0,
        "the vibration must change the run, or the test is vacuous"
    );
    for shift in [[MAX_SHIFT, -MAX_SHIFT, 12_345], [-777, 0, MAX_SHIFT]] {
        let mut w = shifted_silo_with(shift, vibrating);
        run(&mut w);
        assert_eq!(w.neighbour_builds(), plain.neighbour_builds(), "{shift:?}");
        assert!(
            relative_state(&w) == want,
            "shift {shift:?} changed the state"
        );
    }
    let particles = golden::silo_particles(5);
    let order = scrambled(&particles);
    let mut a = golden::build(vibrating(golden::silo_config()), &particles);
    let mut b = golden::build(vibrating(golden::silo_config()), &order);
    run(&mut a);
    run(&mut b);
    assert_eq!(a.state_hash(), b.state_hash());
    assert!(a.contact_count() > 0);
}

/// The Cortex-M4F mesh scene (`embedded/src/scene.rs`: a pyramid of four triangles over
/// the orifice, so face, edge and apex contacts), its pyramid at rest or turning with the
/// bottom (about the axis, 4.4 mm off the pyramid's apex: the posed mesh and the rebuild
/// on its swept chord), or turning about a line of its own (the third Cortex-M4F scene,
/// `posed_mesh_parts`: a posed wall, the sphere taken into its frame and the contact
/// turned back).
fn mesh_parts(turning: bool, posed: bool) -> (Config, Vec<ParticleInit>) {
    let (mut config, particles) = silodem_tests::embedded_scene::mesh_parts();
    if turning {
        config.walls[2].rotation = config.walls[1].rotation;
    }
    if posed {
        return silodem_tests::embedded_scene::posed_mesh_parts();
    }
    (config, particles)
}

/// On a mesh, at rest, turning and turning about a line of its own, the storage order and a shift of the whole scene (with
/// its origin, to which the mesh's vertices are relative) change no bit.
#[test]
fn a_mesh_at_rest_turning_and_posed_keeps_storage_order_and_lattice_shift_invariance() {
    // Steps with their contact counts summed.
    let run = |w: &mut World| {
        let mut contact_steps = 0;
        for _ in 0..SHIFT_STEPS {
            w.step().unwrap();
            contact_steps += w.contact_count();
        }
        contact_steps
    };
    let mut ends = Vec::new();
    for (turning, posed) in [(false, false), (true, false), (true, true)] {
        let (config, particles) = mesh_parts(turning, posed);
        let mut plain = shifted(config.clone(), particles.clone(), [0, 0, 0]);
        run(&mut plain);
        let want = relative_state(&plain);
        // Not vacuous: the mesh's contacts change the run.
        let mut no_mesh = config.clone();
        no_mesh.walls.pop();
        let mut without = shifted(no_mesh, particles.clone(), [0, 0, 0]);
        run(&mut without);
        assert_ne!(relative_state(&without), want, "the mesh changes nothing");
        for shift in [[MAX_SHIFT, -MAX_SHIFT, 12_345], [-777, 0, MAX_SHIFT]] {
            let mut w = shifted(config.clone(), particles.clone(), shift);
            run(&mut w);
            assert_eq!(w.neighbour_builds(), plain.neighbour_builds(), "{shift:?}");
            assert!(
                relative_state(&w) == want,
                "turning {turning}, posed {posed}: shift {shift:?} changed the state"
            );
        }
        let order = scrambled(&particles);
        let mut a = golden::build(config.clone(), &particles);
        let mut b = golden::build(config, &order);
        let contact_steps = run(&mut a);
        assert_eq!(run(&mut b), contact_steps);
        assert_eq!(
            a.state_hash(),
            b.state_hash(),
            "turning {turning}, posed {posed}: storage order"
        );
        assert!(contact_steps > 1000, "{contact_steps} contact-steps");
        ends.push(want);
    }
    assert_ne!(ends[0], ends[1], "turning the mesh changes nothing");
    assert_ne!(ends[1], ends[2], "the mesh's own line changes nothing");
}

/// In a box that repeats along x and y (`golden::periodic_parts`: a floor, or a plate
/// with a slot along y past both faces), the storage order, a shift of the whole scene
/// (with its origin, to which the box is relative), the Verlet skin and a restart from a
/// checkpoint change no bit; pairs and springs across the faces are part of the run.
#[test]
fn a_periodic_box_keeps_storage_order_lattice_shift_skin_and_restart_invariance() {
    use silodem_core::Plan;
    // Steps with the pair contacts across a face counted at each.
    let run = |w: &mut World, steps: u64| {
        let mut across = 0usize;
        for _ in 0..steps {
            w.step().unwrap();
            let p = w.particles();
            let im = *w.images();
            across += w
                .candidate_pairs()
                .iter()
                .filter(|&&[a, b]| {
                    let (a, b) = (a as usize, b as usize);
                    let plain = DVec3::new(
                        (p.pos[a][0].wrapping_sub(p.pos[b][0])) as f64 * POS_UNIT,
                        (p.pos[a][1].wrapping_sub(p.pos[b][1])) as f64 * POS_UNIT,
                        0.0,
                    );
                    let d = w.separation(a, b);
                    plain.truncate() != d.truncate()
                        && d.length() < p.radius[a] + p.radius[b]
                        && im.any()
                })
                .count();
        }
        across
    };
    for slot in [false, true] {
        let (config, particles) = golden::periodic_parts(slot);
        let mut plain = shifted(config.clone(), particles.clone(), [0, 0, 0]);
        let across = run(&mut plain, SHIFT_STEPS);
        assert!(
            across > 100,
            "slot {slot}: {across} contact-steps across a face"
        );
        let want = relative_state(&plain);
        assert!(
            want.iter().any(|r| !r.5.is_empty()),
            "slot {slot}: no springs"
        );
        // Every particle inside the box.
        let o = plain.origin_lattice();
        let im = *plain.images();
        for r in plain.states() {
            for a in (0..2).filter(|&a| im.length(a) > 0) {
                assert!(r.pos[a] >= im.low(a) && r.pos[a] < im.low(a) + im.length(a));
                assert_eq!(im.low(a), o[a]);
            }
        }
        for shift in [[MAX_SHIFT, -MAX_SHIFT, 12_345], [-777, 3, MAX_SHIFT]] {
            let mut w = shifted(config.clone(), particles.clone(), shift);
            run(&mut w, SHIFT_STEPS);
            assert_eq!(w.neighbour_builds(), plain.neighbour_builds(), "{shift:?}");
            assert!(
                relative_state(&w) == want,
                "slot {slot}: shift {shift:?} changed the state"
            );
        }
        let order = scrambled(&particles);
        let mut a = golden::build(config.clone(), &particles);
        let mut b = golden::build(config.clone(), &order);
        let mut c = golden::build(
            Config {
                skin: 0.004,
                ..config.clone()
            },
            &particles,
        );
        run(&mut a, SHIFT_STEPS);
        run(&mut b, SHIFT_STEPS);
        run(&mut c, SHIFT_STEPS);
        assert_eq!(a.state_hash(), b.state_hash(), "slot {slot}: storage order");
        assert_eq!(a.state_hash(), c.state_hash(), "slot {slot}: skin");
        assert_ne!(a.neighbour_builds(), c.neighbour_builds());
        // A restart from a checkpoint half way is the uninterrupted run.
        let mut half = golden::build(config.clone(), &particles);
        run(&mut half, SHIFT_STEPS / 2);
        let bytes = half.checkpoint(&[]);
        let plan = Plan::for_particles(config.clone(), &particles).unwrap();
        let (mut resumed, _) = World::restore(plan, &bytes).unwrap();
        run(&mut resumed, SHIFT_STEPS - SHIFT_STEPS / 2);
        assert_eq!(resumed.state_hash(), a.state_hash(), "slot {slot}: restart");
        // The checkpoint is refused by a scene whose box differs.
        let mut other = config.clone();
        other.periodic.y.as_mut().unwrap().length = 0.034;
        let plan = Plan::for_particles(other, &particles).unwrap();
        assert!(World::restore(plan, &bytes).is_err());
    }
}
