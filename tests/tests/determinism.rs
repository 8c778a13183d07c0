//! First determinism properties of the kernel (the full suite — golden hashes, other
//! platforms, checkpoints — builds on these): the same scene gives the same state hash,
//! the storage order of the particles does not change a bit, and neither does where the
//! contact constants come from, nor whether the pair law runs in SIMD lanes.

use silodem::validate::{gas_in_cylinder, paper_config, silo_walls, PAPER_RADIUS};
use silodem_core::{FrequencySchedule, ParticleInit, Plan, World};

fn small_silo(particles: &[ParticleInit]) -> World {
    let walls = silo_walls(
        0.03,
        0.015,
        [0.004, 0.0],
        false,
        Some(FrequencySchedule::Ramp {
            start: 0.0,
            end: 0.002,
            frequency: 2.0,
        }),
    );
    let mut c = paper_config(1.5e-6, 0.9, 0.5, walls, 9.81, 2.0);
    c.track_orientation = true;
    let plan = Plan::for_particles(c, particles).unwrap();
    World::new(plan, particles).unwrap()
}

fn gas() -> Vec<ParticleInit> {
    gas_in_cylinder(150, 0.8 * PAPER_RADIUS, PAPER_RADIUS, 0.04, 0.5, 3, 0.03)
}

/// The gas with three sizes of sphere (three species).
fn three_sizes() -> Vec<ParticleInit> {
    gas()
        .into_iter()
        .enumerate()
        .map(|(k, p)| ParticleInit {
            radius: [0.8, 0.9, 1.0][k % 3] * PAPER_RADIUS,
            ..p
        })
        .collect()
}

#[test]
fn same_scene_same_hash() {
    let parts = gas();
    let mut a = small_silo(&parts);
    let mut b = small_silo(&parts);
    a.run(1000).unwrap();
    b.run(1000).unwrap();
    assert_eq!(a.state_hash(), b.state_hash());
    a.step().unwrap();
    assert_ne!(a.state_hash(), b.state_hash());
}

#[test]
fn storage_order_does_not_matter() {
    let parts = gas();
    assert!(parts.len() > 60);
    let mut reversed = parts.clone();
    reversed.reverse();
    let mut shuffled = parts.clone();
    let n = shuffled.len();
    for k in 0..n {
        shuffled.swap(k, (k * 7919 + 13) % n);
    }
    let mut worlds: Vec<World> = [parts, reversed, shuffled]
        .iter()
        .map(|p| small_silo(p))
        .collect();
    for _ in 0..10 {
        for w in &mut worlds {
            w.run(100).unwrap();
        }
        let h = worlds[0].state_hash();
        assert!(worlds.iter().all(|w| w.state_hash() == h));
    }
    assert!(worlds[0].contact_count() > 0);
}

#[test]
fn contact_constants_from_the_species_table_or_per_contact_are_the_same_bits() {
    // Three sizes (three species, so the table is used) of the gas's radii.
    let parts = three_sizes();
    let mut table = small_silo(&parts);
    let mut each = small_silo(&parts);
    each.tabulate_pair_constants(false);
    for _ in 0..10 {
        table.run(100).unwrap();
        each.run(100).unwrap();
        assert_eq!(table.state_hash(), each.state_hash());
    }
    assert!(table.contact_count() > 0);
    // The hash does see the difference between the two size sets.
    let mut other = small_silo(&gas());
    other.run(1000).unwrap();
    assert_ne!(other.state_hash(), table.state_hash());
}

#[test]
fn the_pair_law_in_simd_lanes_or_one_contact_at_a_time_is_the_same_bits() {
    // Three sizes (per-pair constants from the table) in the turning silo: contacts that
    // start, stick, slide and end, and chunks of every length (odd ones leave a lane
    // spare). On targets without lanes both worlds take the one-contact path.
    let parts = three_sizes();
    let mut lanes = small_silo(&parts);
    let mut single = small_silo(&parts);
    single.pair_law_in_lanes(false);
    let mut contacts = 0;
    for _ in 0..20 {
        lanes.run(100).unwrap();
        single.run(100).unwrap();
        assert_eq!(lanes.state_hash(), single.state_hash());
        contacts += lanes.contact_count();
    }
    assert!(
        contacts > 20,
        "the scene must have pair contacts ({contacts})"
    );
}
