//! The domain decomposition equals the serial reference bit for bit, after every step,
//! for 1, 2, 3, 4 and 7 domains — through a fill and a discharge with a rotating
//! bottom, particles leaving through the orifice, migrating across slab boundaries and
//! the boundaries moving to rebalance. Checkpoints cross between the two freely.

use silodem::parallel::Decomposed;
use silodem::validate::{gas_in_cylinder, glass_config, paper_config, silo_walls, PAPER_RADIUS};
use silodem_core::world::particle_cost;
use silodem_core::{FrequencySchedule, Plan, World};

fn silo() -> World {
    let walls = silo_walls(
        0.025,
        0.03,
        [0.002, 0.0],
        true,
        Some(FrequencySchedule::Constant(2.0)),
    );
    // Softer than the paper so a few thousand steps cover a fill and a discharge.
    let mut c = paper_config(2e-5, 0.9, 0.5, walls, 9.81, 2.0);
    c.contact = silodem_core::ContactModel::Effective {
        youngs_modulus: 3e6,
        shear_modulus: 1e5,
        restitution: 0.9,
        friction: 0.5,
    };
    c.materials[0].youngs_modulus = 3e6;
    c.track_orientation = true;
    let parts = gas_in_cylinder(400, 0.8 * PAPER_RADIUS, PAPER_RADIUS, 0.05, 0.3, 9, 0.025);
    let plan = Plan::for_particles(c, &parts).unwrap();
    World::new(plan, &parts).unwrap()
}

const FILL: u64 = 800;
const TOTAL: u64 = 5000;

fn remove_below(w: &World, k: usize) -> bool {
    w.relative_position(k).z < -0.01
}

/// Step `serial` and each decomposition in `par` (of `counts` domains) once, removing the
/// particles `below` from each: every domain count must remove as many and end the step
/// with the serial state hash. Returns how many the serial run removed.
fn step_alike(
    serial: &mut World,
    par: &mut [Decomposed],
    counts: &[usize],
    below: impl Fn(&World, usize) -> bool + Copy,
    step: u64,
) -> usize {
    let (mut removed_s, mut removed_p) = (Vec::new(), Vec::new());
    serial.step().unwrap();
    serial.remove_where(below, &mut removed_s);
    let h = serial.state_hash();
    for (p, n) in par.iter_mut().zip(counts) {
        p.step().unwrap();
        removed_p.clear();
        p.remove_where(below, &mut removed_p);
        assert_eq!(removed_p.len(), removed_s.len(), "{n} domains, step {step}");
        assert_eq!(
            p.state_hash(),
            h,
            "{n} domains differ from serial at step {step}"
        );
    }
    removed_s.len()
}

#[test]
fn decomposition_equals_serial_after_every_step() {
    let mut serial = silo();
    let start = serial.clone();
    let counts = [1usize, 2, 3, 4, 7];
    let mut par: Vec<Decomposed> = counts.iter().map(|&n| Decomposed::new(&start, n)).collect();
    let mut removed_s = Vec::new();
    let mut removed_p = Vec::new();
    let mut total_removed = 0;
    for step in 0..TOTAL {
        if step == FILL {
            serial.set_plugged(false);
            for p in &mut par {
                p.set_plugged(false);
            }
        }
        serial.step().unwrap();
        removed_s.clear();
        serial.remove_where(remove_below, &mut removed_s);
        total_removed += removed_s.len();
        let h = serial.state_hash();
        for (p, n) in par.iter_mut().zip(counts) {
            p.step().unwrap();
            removed_p.clear();
            p.remove_where(remove_below, &mut removed_p);
            assert_eq!(removed_p.len(), removed_s.len(), "{n} domains, step {step}");
            assert_eq!(
                p.state_hash(),
                h,
                "{n} domains differ from serial at step {step}"
            );
            if step % 250 == 0 {
                // A domain lists no pair of two ghosts: their owners compute it (the list
                // is built without them, so the force loop does not test for them).
                for r in 0..n {
                    let w = p.domain_world(r);
                    let both = w
                        .candidate_pairs()
                        .iter()
                        .filter(|[i, j]| w.is_ghost(*i as usize) && w.is_ghost(*j as usize))
                        .count();
                    assert_eq!(both, 0, "{n} domains, rank {r}, step {step}: ghost pairs");
                }
            }
            if step % 50 == 0 {
                // The fill's settle test reads it: the same bits, not only close.
                assert_eq!(
                    p.mean_kinetic_energy().to_bits(),
                    serial.mean_kinetic_energy().to_bits(),
                    "{n} domains: kinetic energy differs at step {step}"
                );
            }
        }
    }
    assert!(
        total_removed > 20,
        "only {total_removed} particles left through the orifice"
    );
    for (p, n) in par.iter().zip(counts) {
        if n > 1 {
            assert!(
                p.refreshes > 10,
                "{n} domains: only {} refreshes",
                p.refreshes
            );
            // Most refreshes only migrate; the cuts move when the counts drift apart.
            assert!(
                p.rebalances * 2 < p.refreshes,
                "{n} domains: {} of {} refreshes rebalanced",
                p.rebalances,
                p.refreshes
            );
            // The slabs hold near-equal costs (particles and their contacts): a refresh
            // moves the cuts once the costs drift 5 % apart, and contacts come and go
            // between refreshes, so at an arbitrary step allow a quarter.
            let b: Vec<u64> = (0..n)
                .map(|r| p.domain_world(r).states().iter().map(particle_cost).sum())
                .collect();
            let (lo, hi) = (*b.iter().min().unwrap(), *b.iter().max().unwrap());
            let mean = b.iter().sum::<u64>() as f64 / n as f64;
            assert!(
                (hi - lo) as f64 <= 0.25 * mean + 16.0,
                "{n} domains unbalanced in cost: {b:?}"
            );
        }
    }
}

#[test]
fn checkpoints_cross_between_parallel_and_serial() {
    let start = silo();
    let mut reference = start.clone();
    reference.run(1200).unwrap();
    // Parallel run → checkpoint → serial restart.
    let mut par = Decomposed::new(&start, 3);
    for _ in 0..500 {
        par.step().unwrap();
    }
    let image = par.gather().checkpoint(b"");
    let (mut serial, _) = World::restore(start.plan().clone(), &image).unwrap();
    serial.run(700).unwrap();
    assert_eq!(serial.state_hash(), reference.state_hash());
    // Serial run → checkpoint → parallel restart.
    let mut s = start.clone();
    s.run(400).unwrap();
    let (restored, _) = World::restore(start.plan().clone(), &s.checkpoint(b"")).unwrap();
    let mut par = Decomposed::new(&restored, 4);
    for _ in 0..800 {
        par.step().unwrap();
    }
    assert_eq!(par.state_hash(), reference.state_hash());
}

/// A sphere whose momentum leaves the plan's range (free fall under 2e4 m/s² past
/// 64 × the impact velocity) stops a decomposed run in the same step, with the same
/// error, as the serial reference: on 2 and 3 domains every domain learns it at once,
/// so no state past it is checkpointed or observed.
#[test]
fn a_runaway_stops_every_domain_count_in_the_serial_step_with_its_error() {
    use glam::DVec3;
    use silodem_core::ParticleInit;
    let c = paper_config(1e-6, 0.9, 0.5, vec![], 2.0e4, 1.0);
    // Spread across x (the slabs), the faster ones starting with a downward speed.
    let parts: Vec<ParticleInit> = (0..12u32)
        .map(|k| ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -(((k * 7) % 12) as f64) * 5.0),
            ..ParticleInit::at_rest(100 - k, PAPER_RADIUS, DVec3::new(0.02 * k as f64, 0.0, 0.1))
        })
        .collect();
    let plan = Plan::for_particles(c, &parts).unwrap();
    let start = World::new(plan, &parts).unwrap();
    let mut serial = start.clone();
    let serial_err = loop {
        if let Err(e) = serial.step() {
            break e;
        }
    };
    assert!(matches!(
        serial_err,
        silodem_core::StepError::RunawayParticle { .. }
    ));
    for n in [2, 3] {
        let mut par = Decomposed::new(&start, n);
        let mut steps = 0u64;
        let err = loop {
            steps += 1;
            if let Err(e) = par.step() {
                break e;
            }
        };
        assert_eq!((steps, err), (serial.steps(), serial_err), "{n} domains");
    }
}

/// A refresh sends a migrant only to the slabs near its old one (`parallel::near_ranks`).
/// A sphere fast enough to pass a whole slab in one step (12 cm in a step of 5e-5 s:
/// within the step limit of 0.25 m and the momentum range of 64 × the 40 m/s impact
/// velocity) lands in a slab that is not near; its rank keeps it and every rank
/// rebalances from all states, and the run stays the serial one.
#[test]
fn a_sphere_that_jumps_past_the_next_slab_makes_every_rank_rebalance() {
    use glam::DVec3;
    use silodem_core::ParticleInit;
    let c = glass_config(3e5, 5e-5, 0.9, 0.5, vec![], 0.0, 40.0);
    // A column of 40 spheres 1 cm apart, cut into 4 slabs of 10; beside it, at the top
    // of the lowest slab, one flying up at 2400 m/s.
    let mut parts: Vec<ParticleInit> = (0..40u32)
        .map(|k| ParticleInit::at_rest(k, PAPER_RADIUS, DVec3::new(0.0, 0.0, 0.01 * k as f64)))
        .collect();
    parts.push(ParticleInit {
        velocity: DVec3::new(0.0, 0.0, 2400.0),
        ..ParticleInit::at_rest(40, PAPER_RADIUS, DVec3::new(0.03, 0.0, 0.085))
    });
    let plan = Plan::for_particles(c, &parts).unwrap();
    let start = World::new(plan, &parts).unwrap();
    let mut serial = start.clone();
    let mut par = Decomposed::new(&start, 4);
    assert_eq!(par.balance(), vec![10, 10, 10, 11]);
    for step in 0..4 {
        serial.step().unwrap();
        par.step().unwrap();
        assert_eq!(par.state_hash(), serial.state_hash(), "step {step}");
        assert_eq!(par.len(), 41, "step {step}");
    }
    assert!(
        par.rebalances >= 1,
        "{} refreshes, none rebalanced",
        par.refreshes
    );
}

/// Recycling on 4 slabs (each sphere out at the bottom comes back at the top, same id):
/// the serial bits after every step, and an inserted sphere goes to the slab of its
/// position, so the refreshes recycling causes move it nowhere and rebalance no more
/// often than the same run without reinsertion. (Put on the first slab, each one would
/// be bound for a slab that is not near and make every rank rebalance.)
#[test]
fn recycled_spheres_go_to_their_slab_without_rebalancing() {
    use glam::DVec3;
    use silodem_core::ParticleInit;
    let start = silo();
    let run = |recycle: bool| {
        let mut serial = start.clone();
        let mut par = Decomposed::new(&start, 4);
        let (mut out_s, mut out_p) = (Vec::new(), Vec::new());
        let mut recycled = 0usize;
        for step in 0..TOTAL {
            if step == FILL {
                serial.set_plugged(false);
                par.set_plugged(false);
            }
            serial.step().unwrap();
            par.step().unwrap();
            out_s.clear();
            out_p.clear();
            serial.remove_where(remove_below, &mut out_s);
            par.remove_where(remove_below, &mut out_p);
            assert_eq!(out_s.len(), out_p.len(), "step {step}");
            if recycle {
                for r in &out_s {
                    // A row of 6 across the silo, rows 6 mm apart, above the bed.
                    let (i, j) = (recycled % 6, recycled / 6);
                    let at = DVec3::new(-0.015 + 0.006 * i as f64, 0.0, 0.32 + 0.006 * j as f64);
                    let init = ParticleInit::at_rest(r.id, r.radius, at);
                    serial.insert(&init).unwrap();
                    par.insert(&init).unwrap();
                    recycled += 1;
                }
            }
            assert_eq!(par.state_hash(), serial.state_hash(), "step {step}");
        }
        (par.refreshes, par.rebalances, recycled)
    };
    let (_, plain, _) = run(false);
    let (refreshes, rebalances, recycled) = run(true);
    assert!(recycled >= 10, "only {recycled} spheres recycled");
    assert!(
        rebalances <= plain + 2,
        "{rebalances} of {refreshes} refreshes rebalanced with {recycled} spheres recycled, \
         {plain} without"
    );
}

/// A hopper (cone, α = 30°) above a plate with a slot and a circular hole: particles
/// slide down the cone's face, cross its outlet rim, rest across the slot on both its
/// long edges (two contacts, two springs keyed by feature) or fall through. 1, 2 and 3
/// domains equal the serial run after every step, and a decomposed run's checkpoint
/// (springs with their features) restarts serially with the same bits.
#[test]
fn a_hopper_over_a_slotted_plate_decomposes_with_the_serial_bits() {
    use glam::DVec3;
    use silodem_core::{Cone, Cylinder, Hole, HolePlate, ParticleInit, Wall, WallShape};
    let r = PAPER_RADIUS;
    let tan = 1.0 / 3f64.sqrt(); // tan 30°
    let top = 0.01 + 0.05 * tan;
    let walls = vec![
        Wall::fixed(WallShape::Cylinder(Cylinder { radius: top })),
        Wall::fixed(WallShape::Cone(Cone {
            bottom_height: 0.0,
            bottom_radius: 0.01,
            top_height: 0.05,
            top_radius: top,
        })),
        Wall::fixed(WallShape::HolePlate(HolePlate {
            plugged: false,
            height: -0.01,
            holes: vec![
                Hole::Slot {
                    centre: [-0.004, 0.0],
                    length: 0.012,
                    width: 1.4 * r,
                    angle: 0.5 * std::f64::consts::PI,
                },
                Hole::Circle {
                    centre: [0.0045, 0.0],
                    diameter: 0.0085,
                },
            ],
        })),
    ];
    let mut c = paper_config(2e-5, 0.5, 0.5, walls, 9.81, 2.0);
    c.contact = silodem_core::ContactModel::Effective {
        youngs_modulus: 3e6,
        shear_modulus: 1e5,
        restitution: 0.5,
        friction: 0.5,
    };
    c.materials[0].youngs_modulus = 3e6;
    let parts: Vec<ParticleInit> = gas_in_cylinder(240, 0.8 * r, r, 0.08, 0.2, 21, top)
        .into_iter()
        .map(|p| ParticleInit {
            position: p.position + DVec3::new(0.0, 0.0, 0.005),
            ..p
        })
        .filter(|p| {
            let rho = p.position.truncate().length();
            let z = p.position.z;
            z > 0.0 && rho < 0.01 + z.min(0.05) * tan - 1.5 * p.radius
        })
        .collect();
    assert!(parts.len() > 100, "{} particles", parts.len());
    let plan = Plan::for_particles(c, &parts).unwrap();
    let start = World::new(plan, &parts).unwrap();
    let mut serial = start.clone();
    let counts = [1usize, 2, 3];
    let mut par: Vec<Decomposed> = counts.iter().map(|&n| Decomposed::new(&start, n)).collect();
    let below = |w: &World, k: usize| w.relative_position(k).z < -0.03;
    let mut total_removed = 0;
    const STEPS: u64 = 8000;
    for step in 0..STEPS {
        total_removed += step_alike(&mut serial, &mut par, &counts, below, step);
    }
    assert!(total_removed > 0, "none fell through the circular hole");
    // Some rest across the slot, on its two long edges.
    let in_slot = (0..serial.len())
        .filter(|&k| {
            let x = serial.position(k);
            x.y.abs() < 0.006 && (x.x + 0.004).abs() < 0.7 * r && (x.z + 0.01).abs() < r
        })
        .count();
    assert!(in_slot > 0, "no particle rests in the slot");
    // A decomposed run's checkpoint restarts serially with the same bits.
    let image = par[2].gather().checkpoint(b"");
    let (mut restored, _) = World::restore(start.plan().clone(), &image).unwrap();
    assert_eq!(restored.state_hash(), serial.state_hash());
    restored.run(300).unwrap();
    serial.run(300).unwrap();
    assert_eq!(restored.state_hash(), serial.state_hash());
}

/// The silo's turning bottom also vibrates from the opening (0.6 mm at 40 Hz, obliquely,
/// set on every domain as the runner sets it): 1, 2 and 4 domains equal the serial run
/// after every step, through the wall-driven list rebuilds, and a decomposed run's
/// checkpoint (the translation with it) restarts serially with the same bits.
#[test]
fn a_vibrating_bottom_decomposes_with_the_serial_bits() {
    use silodem_core::Translation;
    let start = silo();
    let mut serial = start.clone();
    let counts = [1usize, 2, 4];
    let mut par: Vec<Decomposed> = counts.iter().map(|&n| Decomposed::new(&start, n)).collect();
    let mut total_removed = 0;
    const STEPS: u64 = 3500;
    for step in 0..STEPS {
        if step == FILL {
            let t = serial.time();
            let m = Some(Translation::Vibration {
                amplitude: 6e-4,
                frequency: 40.0,
                direction: [0.0, 0.6, 0.8],
                start: t,
                stop: f64::INFINITY,
            });
            serial.set_plugged(false);
            serial
                .change_wall(1, silodem_core::WallChange::Translation(m))
                .unwrap();
            for p in &mut par {
                p.set_plugged(false);
                p.change_wall(1, silodem_core::WallChange::Translation(m))
                    .unwrap();
            }
        }
        total_removed += step_alike(&mut serial, &mut par, &counts, remove_below, step);
    }
    assert!(total_removed > 5, "only {total_removed} left");
    let image = par[2].gather().checkpoint(b"");
    let (mut restored, _) = World::restore(start.plan().clone(), &image).unwrap();
    assert_eq!(restored.state_hash(), serial.state_hash());
    restored.run(400).unwrap();
    serial.run(400).unwrap();
    assert_eq!(restored.state_hash(), serial.state_hash());
}
