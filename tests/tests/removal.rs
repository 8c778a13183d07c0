//! A wall removed at a time (`Wall::removal`, `World::change_wall`): a sphere resting on
//! a floor that is taken out falls freely from that step on, as velocity Verlet moves a
//! body under gravity alone; the removal is state that a checkpoint carries (a restart
//! across it is the uninterrupted run) and that a scene without one never pays for.

use glam::DVec3;
use silodem::validate::{paper_config, PAPER_RADIUS};
use silodem_core::{ParticleInit, Plan, Plane, Wall, WallChange, WallShape, World};

const DT: f64 = 1e-6;
const G: f64 = 9.81;

/// One of the paper's spheres resting on a floor at z = 0 (started at its static
/// overlap), with a second floor 5 cm below that stays.
fn resting() -> World {
    let floor = |z: f64| {
        Wall::fixed(WallShape::Plane(Plane {
            point: [0.0, 0.0, z],
            normal: [0.0, 0.0, 1.0],
        }))
    };
    let config = paper_config(DT, 0.5, 0.5, vec![floor(0.0), floor(-0.05)], G, 1.0);
    let p = [ParticleInit::at_rest(
        0,
        PAPER_RADIUS,
        DVec3::new(0.0, 0.0, PAPER_RADIUS),
    )];
    let plan = Plan::for_particles(config, &p).unwrap();
    World::new(plan, &p).unwrap()
}

#[test]
fn a_sphere_on_a_removed_floor_falls_freely_from_the_removal_on() {
    let mut w = resting();
    // Settle on the floor for 20 ms; the floor goes at 30 ms: the force evaluations at
    // t >= 30 ms (steps 30 000 on) no longer see it.
    w.run(20_000).unwrap();
    w.change_wall(0, WallChange::Removal(Some(0.03))).unwrap();
    let mut stays = resting();
    stays.run(20_000).unwrap();
    w.run(9_999).unwrap();
    stays.run(9_999).unwrap();
    // Until the removal nothing changed: the same bits as the world without one.
    assert_eq!(w.state_hash(), stays.state_hash());
    assert_eq!(w.contact_count(), 1);
    assert!(w.velocity(0).z.abs() < 1e-4, "at rest on the floor");
    w.run(2).unwrap();
    stays.run(2).unwrap();
    assert_eq!(w.contact_count(), 0);
    // From z_a, v_a on, gravity alone: velocity Verlet is exact for a constant force,
    // z_a + v_a t − g t²/2 and v_a − g t, to the lattice's rounding of each drift
    // (2^-52 m) and the f64 rounding of the velocities.
    let (z_a, v_a) = (w.position(0).z, w.velocity(0).z);
    let m = 20_000u64;
    w.run(m).unwrap();
    stays.run(m).unwrap();
    let t = m as f64 * DT;
    let fall = z_a + v_a * t - 0.5 * G * t * t;
    let got = w.position(0).z;
    assert!((got - fall).abs() < 1e-11, "z = {got}, free fall {fall}");
    assert!((w.velocity(0).z - (v_a - G * t)).abs() < 1e-12);
    assert!(z_a - got > 1.9e-3, "it fell {} m", z_a - got);
    // The floor that stays still holds its sphere.
    assert!((stays.position(0).z - z_a).abs() < 1e-9);
    assert_eq!(stays.contact_count(), 1);
}

#[test]
fn a_restart_across_a_removal_is_the_uninterrupted_run() {
    let mut a = resting();
    a.change_wall(0, WallChange::Removal(Some(0.015))).unwrap();
    a.run(10_000).unwrap();
    let bytes = a.checkpoint(&[]);
    let (mut b, _) = World::restore(a.plan().clone(), &bytes).unwrap();
    assert_eq!(b.walls()[0].removal, Some(0.015));
    a.run(10_000).unwrap();
    b.run(10_000).unwrap();
    assert_eq!(a.state_hash(), b.state_hash());
    assert!(a.velocity(0).z < -0.04, "it fell after 15 ms");
    // A removal in the past means gone now; clearing it brings the floor back.
    let mut c = resting();
    c.change_wall(0, WallChange::Removal(Some(0.0))).unwrap();
    c.run(1000).unwrap();
    assert_eq!(c.contact_count(), 0);
    c.change_wall(0, WallChange::Removal(None)).unwrap();
    assert!(!c.plan().models.wall_removal);
    let bad = c.change_wall(0, WallChange::Removal(Some(f64::NAN)));
    assert!(bad.unwrap_err().to_string().contains("walls[0].removal"));
}
