//! First determinism properties of the kernel (the full suite — golden hashes, other
//! platforms, checkpoints — builds on these): the same scene gives the same state hash,
//! the storage order of the particles does not change a bit, and neither does where the
//! contact constants come from, nor whether the pair law runs in SIMD lanes.

use silodem::validate::{gas_in_cylinder, paper_config, silo_walls, PAPER_RADIUS};
use silodem_core::{
    CohesionModel, ContactLaw, ContactModel, FrequencySchedule, Material, NormalModel,
    ParticleInit, Plan, RollingModel, TangentialModel, World,
};

fn small_silo(particles: &[ParticleInit]) -> World {
    small_silo_under(particles, ContactLaw::default())
}

/// [`small_silo`] under the contact law `law`.
fn small_silo_under(particles: &[ParticleInit], law: ContactLaw) -> World {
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
    c.law = law;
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

/// The gas with every sphere of the largest size (the plan's radius range is one value).
fn one_size() -> Vec<ParticleInit> {
    gas()
        .into_iter()
        .map(|p| ParticleInit {
            radius: PAPER_RADIUS,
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

/// The small silo with two materials, glass and a denser, stiffer one (every other
/// sphere), mixed as LIGGGHTS mixes them: the law of each contact from the per-pair
/// table. (Not steel's 200 GPa: the silo's 1.5 µs step is for glass.)
fn two_material_silo(particles: &[ParticleInit]) -> World {
    let mut c = small_silo(particles).plan().config.clone();
    let glass = c.materials[0];
    c.materials = vec![
        glass,
        Material {
            density: 7800.0,
            youngs_modulus: 2.0 * glass.youngs_modulus,
            poisson_ratio: 0.3,
        },
    ];
    c.contact = ContactModel::Mixed {
        restitution: vec![0.9, 0.8, 0.8, 0.7],
        friction: vec![0.5, 0.4, 0.4, 0.3],
        rolling_friction: vec![],
        cohesion: vec![],
    };
    let mixed: Vec<ParticleInit> = particles
        .iter()
        .enumerate()
        .map(|(k, p)| ParticleInit {
            material: (k % 2) as u16,
            ..*p
        })
        .collect();
    let plan = Plan::for_particles(c, &mixed).unwrap();
    World::new(plan, &mixed).unwrap()
}

/// The linear law (k_n = 2e4 N/m, k_t = 2/7 k_n) with the rolling slot's `rolling`.
fn hooke_with(rolling: RollingModel) -> ContactLaw {
    ContactLaw {
        normal: NormalModel::Hooke {
            stiffness: 2e4,
            tangential_ratio: 2.0 / 7.0,
        },
        rolling,
        ..ContactLaw::default()
    }
}

#[test]
fn the_pair_law_in_simd_lanes_or_one_contact_at_a_time_is_the_same_bits() {
    // In the turning silo: contacts that start, stick, slide and end, and chunks of every
    // length (a short last group leaves lanes spare). One contact at a time, two (SSE2)
    // and four (AVX) at once; a width the processor lacks falls back to the widest it
    // has, and the test says which ran. Four scenes, for the three ways the lanes are
    // gathered: three sizes (per-pair constants from the species table), one size of one
    // material (radius, constants and law the same in every lane) and two materials of
    // one size (the law per pair); the three sizes under the linear law with CDT rolling
    // resistance, whose couples are computed in the lanes, and with EPSD2's spring, whose
    // torques are read and written there; the three sizes under Hertz with SJKR
    // cohesion, whose contact areas are; and under the two crossed tangential springs,
    // Hertz with a linear k_t and Hooke with Mindlin's.
    type Build = fn() -> World;
    let scenes: [(&str, Build); 8] = [
        ("three sizes", || small_silo(&three_sizes())),
        ("one size", || small_silo(&one_size())),
        ("two materials", || two_material_silo(&one_size())),
        ("three sizes, Hooke + CDT", || {
            small_silo_under(
                &three_sizes(),
                hooke_with(RollingModel::Cdt { friction: 0.2 }),
            )
        }),
        ("three sizes, SJKR", || {
            let law = ContactLaw {
                cohesion: CohesionModel::Sjkr {
                    energy_density: 1e5,
                },
                ..ContactLaw::default()
            };
            small_silo_under(&three_sizes(), law)
        }),
        ("three sizes, Hooke + EPSD2", || {
            small_silo_under(
                &three_sizes(),
                hooke_with(RollingModel::Epsd2 { friction: 0.2 }),
            )
        }),
        ("three sizes, Hertz + linear k_t", || {
            let law = ContactLaw {
                tangential: TangentialModel::Linear { stiffness: 1e4 },
                ..ContactLaw::default()
            };
            small_silo_under(&three_sizes(), law)
        }),
        ("three sizes, Hooke + Mindlin + CDT", || {
            let law = ContactLaw {
                tangential: TangentialModel::Mindlin,
                ..hooke_with(RollingModel::Cdt { friction: 0.2 })
            };
            small_silo_under(&three_sizes(), law)
        }),
    ];
    for (name, build) in scenes {
        let mut worlds: Vec<_> = [1, 2, 4]
            .into_iter()
            .map(|width| {
                let mut w = build();
                let used = w.pair_law_lanes(width);
                assert!(used <= width && used >= 1);
                eprintln!("{name}: pair law width {width}: {used} used");
                w
            })
            .collect();
        let mut contacts = 0;
        for _ in 0..20 {
            for w in worlds.iter_mut() {
                w.run(100).unwrap();
            }
            let h = worlds[0].state_hash();
            for w in &worlds[1..] {
                assert_eq!(w.state_hash(), h, "{name}");
            }
            contacts += worlds[0].contact_count();
        }
        assert!(
            contacts > 20,
            "{name}: the scene must have pair contacts ({contacts})"
        );
    }
}

#[test]
fn a_contact_beyond_the_fixed_point_range_is_an_error_naming_its_pair() {
    // Two of the gas's spheres placed half a diameter into each other: the Hertz force
    // (≈ 1e4 N at 3 GPa) is far beyond what one contact may contribute at this scene's
    // units (≈ 1e3 N), so the first force evaluation, World::new's, fails and names the
    // pair, lower id first, whichever of the two is stored first.
    for (moved, kept) in [(41, 40), (40, 41)] {
        let mut parts = one_size();
        parts[moved].position = parts[kept].position + glam::DVec3::new(PAPER_RADIUS, 0.0, 0.0);
        let c = small_silo(&gas()).plan().config.clone();
        let plan = Plan::for_particles(c, &parts).unwrap();
        let err = World::new(plan, &parts).unwrap_err().to_string();
        let (a, b) = (
            parts[40].id.min(parts[41].id),
            parts[40].id.max(parts[41].id),
        );
        assert!(
            err.contains(&format!(
                "contact force between particle {a} and particle {b} is not finite or beyond"
            )),
            "{err}"
        );
    }
}
