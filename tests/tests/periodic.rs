//! Periodic boundaries (`silodem_core::periodic`): a pair across a face of the box is the
//! same pair as inside it, bit for bit; a sphere that leaves the box at one face comes
//! back at the other on the lattice, exactly; the plan refuses a box that is too short
//! and walls that are not the same all along a periodic axis.

use glam::DVec3;
use silodem::validate::{paper_config, PAPER_RADIUS};
use silodem_core::fixed::POS_UNIT;
use silodem_core::{
    Config, Cylinder, Hole, HolePlate, ParticleInit, Period, Periodic, Plan, Plane, Wall,
    WallShape, World,
};

/// Box length along x, m: 2^-4, so that half of it and the positions below are exact on
/// the lattice.
const L: f64 = 0.0625;
const DT: f64 = 1.5e-6;

fn periodic_x() -> Periodic {
    Periodic {
        x: Some(Period {
            low: 0.0,
            length: L,
        }),
        y: None,
    }
}

/// No walls, no gravity, e_n = 0.6, μ = 0.4; periodic along x when `periodic`.
fn config(periodic: bool) -> Config {
    let mut c = paper_config(DT, 0.6, 0.4, Vec::new(), 0.0, 3.0);
    if periodic {
        c.periodic = periodic_x();
    }
    c
}

fn world(c: Config, particles: &[ParticleInit]) -> World {
    let plan = Plan::for_particles(c, particles).unwrap();
    World::new(plan, particles).unwrap()
}

/// Two spheres closing along x at 2 m/s, their centres at x_a and x_b; `oblique`: with a
/// spin and an offset in y, so that the springs work too.
fn pair(xa: f64, xb: f64, oblique: bool) -> [ParticleInit; 2] {
    let q = 1.0 / 4096.0;
    let k = if oblique { 1.0 } else { 0.0 };
    [
        ParticleInit {
            velocity: DVec3::new(-1.0, 0.1 * k, 0.0),
            angular_velocity: DVec3::new(0.0, 0.0, 30.0 * k),
            ..ParticleInit::at_rest(0, PAPER_RADIUS, DVec3::new(xa, 2.0 * q * k, 0.01))
        },
        ParticleInit {
            velocity: DVec3::new(1.0, -0.1 * k, 0.0),
            ..ParticleInit::at_rest(1, PAPER_RADIUS, DVec3::new(xb, 0.0, 0.01))
        },
    ]
}

/// Momentum, angular momentum and springs (key, ξ bits) of one particle.
type Motion = ([i64; 3], [i64; 3], Vec<(u32, [u64; 3])>);

/// The [`Motion`] of particle `id`, as raw bits.
fn motion(w: &World, id: u32) -> Motion {
    let r = w.states().into_iter().find(|r| r.id == id).unwrap();
    let springs = r
        .springs
        .iter()
        .map(|s| (s.key, s.xi.to_array().map(f64::to_bits)))
        .collect();
    (r.mom, r.ang, springs)
}

#[test]
fn a_pair_across_the_faces_is_the_pair_inside_the_box_bit_for_bit() {
    for oblique in [true, false] {
        pair_across_the_faces(oblique);
    }
}

fn pair_across_the_faces(oblique: bool) {
    let q = 1.0 / 4096.0;
    // Across the faces x = 0 and x = L: a just inside 0 moving −x, b just inside L
    // moving +x; 26 q = 6.35 mm between centres through the face.
    let across = pair(13.0 * q, L - 13.0 * q, oblique);
    // The same two, half a box along: a inside at L/2 + 13 q, b at L/2 − 13 q.
    let inside = pair(0.5 * L + 13.0 * q, 0.5 * L - 13.0 * q, oblique);
    let mut a = world(config(true), &across);
    let mut b = world(config(true), &inside);
    // And the same pair in free space, nothing periodic.
    let mut free = world(config(false), &inside);
    let mut touched = 0;
    for _ in 0..1500 {
        a.step().unwrap();
        b.step().unwrap();
        free.step().unwrap();
        touched += a.contact_count();
        assert_eq!(a.contact_count(), b.contact_count());
        let (ka, kb) = (a.index_of(0).unwrap(), a.index_of(1).unwrap());
        let (ja, jb) = (b.index_of(0).unwrap(), b.index_of(1).unwrap());
        assert_eq!(a.separation(ka, kb), b.separation(ja, jb));
    }
    assert!(touched > 20, "the spheres touched for {touched} steps");
    for id in [0, 1] {
        assert_eq!(motion(&a, id), motion(&b, id), "particle {id}");
        assert_eq!(
            motion(&a, id),
            motion(&free, id),
            "particle {id}, free space"
        );
    }
    // Head on, they bounced with the relative speed the restitution e_n = 0.6 gives,
    // within the 2 % of the kernel's own head-on check (`physics.rs`; the bits are those
    // of free space, asserted above); obliquely, a and b turned.
    let v = |w: &World, id: u32| w.velocity(w.index_of(id).unwrap());
    let e = (v(&a, 0).x - v(&a, 1).x) / 2.0;
    if oblique {
        assert!(e > 0.3, "restitution {e}");
        assert!(a.angular_velocity(a.index_of(1).unwrap()).z != 0.0);
    } else {
        assert!((e - 0.6).abs() < 0.012, "restitution {e}");
    }
    // Every centre inside the box, and a's at the far side of where b's pair is.
    let p = a.position(a.index_of(0).unwrap());
    assert!(p.x >= 0.0 && p.x < L);
}

#[test]
fn a_sphere_that_leaves_the_box_comes_back_at_the_other_face_exactly() {
    let start = [ParticleInit {
        velocity: DVec3::new(3.0, -2.0, 0.5),
        ..ParticleInit::at_rest(7, PAPER_RADIUS, DVec3::new(0.01, 0.01, 0.01))
    }];
    let mut both = config(true);
    both.periodic.y = Some(Period {
        low: -0.02,
        length: 0.04,
    });
    let mut boxed = world(both, &start);
    let mut free = world(config(false), &start);
    let im = *boxed.images();
    let mut wraps = 0;
    let mut last = boxed.particles().pos[0];
    for _ in 0..20_000 {
        boxed.step().unwrap();
        free.step().unwrap();
        let x = boxed.particles().pos[0];
        let y = free.particles().pos[0];
        for a in 0..2 {
            assert!(x[a] >= im.low(a) && x[a] < im.low(a) + im.length(a));
            // The free sphere is where the boxed one is, whole box lengths away.
            assert_eq!((y[a] - x[a]).rem_euclid(im.length(a)), 0, "axis {a}");
            wraps += ((x[a] - last[a]).abs() > im.length(a) / 2) as usize;
        }
        assert_eq!(x[2], y[2]);
        last = x;
    }
    // 3 m/s × 30 ms = 9 cm: one wrap along x; 2 m/s × 30 ms = 6 cm: one along y.
    assert_eq!(wraps, 2);
    assert_ne!(
        boxed.state_hash(),
        free.state_hash(),
        "positions differ by whole lengths, so the hashes do"
    );
    let v = boxed.velocity(0);
    assert_eq!(v, free.velocity(0));
    assert!((boxed.position(0).z - free.position(0).z).abs() < POS_UNIT);
}

fn refusal(c: Config) -> String {
    let p = [ParticleInit::at_rest(
        0,
        PAPER_RADIUS,
        DVec3::new(0.01, 0.0, 0.01),
    )];
    Plan::for_particles(c, &p).unwrap_err().to_string()
}

#[test]
fn the_plan_refuses_a_short_box_and_walls_that_do_not_repeat() {
    let mut short = config(true);
    short.periodic.x = Some(Period {
        low: 0.0,
        length: 0.02,
    });
    let e = refusal(short);
    assert!(
        e.contains("periodic.x.length") && e.contains("three neighbour cells"),
        "{e}"
    );
    let mut nan = config(true);
    nan.periodic.x = Some(Period {
        low: f64::NAN,
        length: L,
    });
    assert!(refusal(nan).contains("periodic.x.low"));

    let with = |wall: Wall| {
        let mut c = config(true);
        c.walls.push(wall);
        refusal(c)
    };
    let e = with(Wall::fixed(WallShape::Cylinder(Cylinder { radius: 0.05 })));
    assert!(
        e.contains("periodic.x") && e.contains("walls[0] (cylinder)"),
        "{e}"
    );
    let tilted = Plane {
        point: [0.0; 3],
        normal: [0.6, 0.0, 0.8],
    };
    assert!(with(Wall::fixed(WallShape::Plane(tilted))).contains("walls[0] (plane)"));
    let floor = Plane {
        point: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    };
    let turning = Wall::turning(
        WallShape::Plane(floor),
        Some(silodem_core::FrequencySchedule::Constant(1.0)),
    );
    assert!(with(turning).contains("turning plane"));
    // A slot along x that ends inside the box (plus reach) does not repeat; one past
    // both faces does.
    let slot = |length: f64| {
        Wall::fixed(WallShape::HolePlate(HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![Hole::Slot {
                centre: [0.5 * L, 0.0],
                length,
                width: 0.012,
                angle: 0.0,
            }],
        }))
    };
    assert!(with(slot(L)).contains("walls[0] (hole plate)"));
    let mut c = config(true);
    c.walls.push(slot(L + 0.02));
    c.walls.push(Wall::fixed(WallShape::Plane(floor)));
    let p = [ParticleInit::at_rest(
        0,
        PAPER_RADIUS,
        DVec3::new(0.01, 0.0, 0.01),
    )];
    Plan::for_particles(c, &p).unwrap();
}
