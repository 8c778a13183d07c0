//! Validation of the kernel against analytic results. Each check runs a small scene
//! through the real `World::step` and compares one measured number with theory.
//!
//! The same functions back `silodem validate` (which prints the README's table) and
//! the test suite (which asserts each tolerance), so the table and the tests can never
//! disagree about what was measured.

use crate::rng::Rng;
use glam::DVec3;
use silodem_core::plan::{hertz_contact_time, sphere_mass};
use silodem_core::{
    BottomPlate, Config, ConfigError, ContactModel, Cylinder, FrequencySchedule, Material,
    ParticleInit, Plan, Plane, Wall, WallShape, World,
};
use std::f64::consts::PI;

/// The seed paper's particles: d = 5.8 mm, ρ = 2655 kg/m³, Y = 3 GPa, G = Y/30.
pub const PAPER_RADIUS: f64 = 0.0029;
/// Particle density, kg/m³.
pub const PAPER_DENSITY: f64 = 2655.0;
/// Effective Young's modulus, Pa.
pub const PAPER_YOUNGS: f64 = 3.0e9;
/// Effective shear modulus, Pa.
pub const PAPER_SHEAR: f64 = PAPER_YOUNGS / 30.0;
/// Standard gravity, m/s².
pub const G: f64 = 9.81;

/// One comparison of a measurement with theory.
#[derive(Clone, Debug)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// The analytic expectation.
    pub expected: f64,
    /// What the simulation gave.
    pub measured: f64,
    /// Allowed |measured − expected| / |expected| (or absolute when `expected` is 0).
    pub tolerance: f64,
    /// Unit of the two numbers.
    pub unit: &'static str,
}

impl Check {
    /// Relative error (absolute when the expectation is 0).
    pub fn error(&self) -> f64 {
        if self.expected == 0.0 {
            (self.measured - self.expected).abs()
        } else {
            ((self.measured - self.expected) / self.expected).abs()
        }
    }
    /// Whether the error is within tolerance.
    pub fn passed(&self) -> bool {
        self.error() <= self.tolerance
    }
}

/// The seed paper's material for every pair and wall, with restitution `e` and friction `mu`.
pub fn paper_config(
    dt: f64,
    e: f64,
    mu: f64,
    walls: Vec<Wall>,
    gravity: f64,
    impact: f64,
) -> Config {
    glass_config(PAPER_YOUNGS, dt, e, mu, walls, gravity, impact)
}

/// The seed paper's spheres with Young's modulus `youngs` (shear modulus `youngs`/30, as
/// the paper's G = Y/30) for every pair and wall.
pub fn glass_config(
    youngs: f64,
    dt: f64,
    e: f64,
    mu: f64,
    walls: Vec<Wall>,
    gravity: f64,
    impact: f64,
) -> Config {
    Config {
        dt,
        gravity: DVec3::new(0.0, 0.0, -gravity),
        materials: vec![Material {
            density: PAPER_DENSITY,
            youngs_modulus: youngs,
            poisson_ratio: 0.25,
        }],
        contact: ContactModel::Effective {
            youngs_modulus: youngs,
            shear_modulus: youngs / 30.0,
            restitution: e,
            friction: mu,
        },
        walls,
        origin: DVec3::ZERO,
        impact_velocity: impact,
        skin: 0.0,
        track_orientation: false,
    }
}

/// A closed bottom plate at z = 0, optionally spinning at `f` Hz.
pub fn floor(f: Option<f64>) -> Wall {
    Wall {
        shape: WallShape::Bottom(BottomPlate {
            height: 0.0,
            orifice_diameter: 0.0,
            orifice_offset: [0.0, 0.0],
            plugged: true,
        }),
        rotation: f.map(FrequencySchedule::Constant),
        material: 0,
    }
}

/// A silo's two walls: the cylinder of radius `rc` (at rest) and the bottom at z = 0 with
/// an orifice of diameter `orifice` whose centre is `offset` from the axis, plugged or
/// open, turning with `rotation`.
pub fn silo_walls(
    rc: f64,
    orifice: f64,
    offset: [f64; 2],
    plugged: bool,
    rotation: Option<FrequencySchedule>,
) -> Vec<Wall> {
    vec![
        Wall::fixed(WallShape::Cylinder(Cylinder { radius: rc })),
        Wall {
            shape: WallShape::Bottom(BottomPlate {
                height: 0.0,
                orifice_diameter: orifice,
                orifice_offset: offset,
                plugged,
            }),
            rotation,
            material: 0,
        },
    ]
}

fn world(config: Config, particles: &[ParticleInit]) -> World {
    try_world(config, particles).expect("validation scene is valid")
}

fn try_world(config: Config, particles: &[ParticleInit]) -> Result<World, ConfigError> {
    let plan = Plan::for_particles(config, particles)?;
    World::new(plan, particles)
}

fn paper_mass() -> f64 {
    sphere_mass(PAPER_RADIUS, PAPER_DENSITY)
}

/// Hertz contact time of two paper spheres at relative speed v, s.
pub fn paper_pair_hertz_time(v: f64) -> f64 {
    pair_hertz_time(PAPER_YOUNGS, v)
}

/// Hertz contact time of two of the paper's spheres with Young's modulus `youngs` at
/// relative speed v, s.
pub fn pair_hertz_time(youngs: f64, v: f64) -> f64 {
    hertz_contact_time(0.5 * paper_mass(), 0.5 * PAPER_RADIUS, youngs, v)
}

/// Hertz's largest overlap of two of the paper's spheres (elastic) at relative speed v:
/// (15 m* v² / (16 Y √R*))^{2/5}, m.
pub fn pair_hertz_overlap(youngs: f64, v: f64) -> f64 {
    let (m, r) = (0.5 * paper_mass(), 0.5 * PAPER_RADIUS);
    libm::pow(15.0 * m * v * v / (16.0 * youngs * r.sqrt()), 0.4)
}

/// Result of one head-on collision.
#[derive(Clone, Copy, Debug)]
pub struct Collision {
    /// Measured restitution: separation speed / approach speed.
    pub restitution: f64,
    /// Measured contact duration, s (from the overlap's zero crossings, interpolated).
    pub duration: f64,
    /// Largest overlap during the contact, m.
    pub max_overlap: f64,
}

/// Two equal spheres approaching head-on at relative speed `v`, restitution `e`.
pub fn head_on(v: f64, e: f64, steps_per_contact: f64) -> Collision {
    head_on_at(
        PAPER_YOUNGS,
        v,
        e,
        paper_pair_hertz_time(v) / steps_per_contact,
    )
    .expect("validation scene is valid")
}

/// Two of the paper's spheres with Young's modulus `youngs` approaching head-on at
/// relative speed `v`, restitution `e`, time step `dt` (refused like any scene when dt
/// exceeds the planner's bound).
pub fn head_on_at(youngs: f64, v: f64, e: f64, dt: f64) -> Result<Collision, ConfigError> {
    let steps_per_contact = pair_hertz_time(youngs, v) / dt;
    let r = PAPER_RADIUS;
    let gap = 0.05 * r;
    let a = ParticleInit {
        velocity: DVec3::new(0.5 * v, 0.0, 0.0),
        ..ParticleInit::at_rest(0, r, DVec3::new(-r - 0.5 * gap, 0.0, 0.0))
    };
    let b = ParticleInit {
        velocity: DVec3::new(-0.5 * v, 0.0, 0.0),
        ..ParticleInit::at_rest(1, r, DVec3::new(r + 0.5 * gap, 0.0, 0.0))
    };
    let mut w = try_world(glass_config(youngs, dt, e, 0.5, vec![], 0.0, v), &[a, b])?;
    let overlap = |w: &World| {
        let (i, j) = (w.index_of(0).unwrap(), w.index_of(1).unwrap());
        2.0 * r - (w.position(j) - w.position(i)).length()
    };
    let mut prev = overlap(&w);
    let mut max_overlap: f64 = 0.0;
    let (mut t_in, mut t_out) = (None, None);
    let limit = (10.0 * (gap / v) / dt) as u64 + 10 * steps_per_contact as u64;
    for _ in 0..limit {
        w.step().expect("collision is stable");
        let now = overlap(&w);
        max_overlap = crate::maths::max(max_overlap, now);
        let t = w.time();
        if prev <= 0.0 && now > 0.0 && t_in.is_none() {
            t_in = Some(t - dt * now / (now - prev));
        }
        if prev > 0.0 && now <= 0.0 && t_in.is_some() {
            t_out = Some(t - dt * now / (now - prev));
            break;
        }
        prev = now;
    }
    // One more step so both velocities are past the contact.
    w.step().expect("collision is stable");
    let (i, j) = (w.index_of(0).unwrap(), w.index_of(1).unwrap());
    let sep = w.velocity(j).x - w.velocity(i).x;
    Ok(Collision {
        restitution: sep / v,
        duration: t_out.expect("spheres separate") - t_in.expect("spheres touch"),
        max_overlap,
    })
}

/// Restitution checks for v ∈ {0.1, 1, 5} m/s and e ∈ {0.3, 0.6, 0.9, 0.99}, and the
/// contact duration at e = 0.99 against Hertz's 2.87 (m*²/(R* Y*² v))^{1/5}.
pub fn collisions() -> Vec<Check> {
    let mut out = Vec::new();
    for v in [0.1, 1.0, 5.0] {
        for e in [0.3, 0.6, 0.9, 0.99] {
            let c = head_on(v, e, 400.0);
            out.push(Check {
                name: format!("head-on restitution, v = {v} m/s, e_n = {e}"),
                expected: e,
                measured: c.restitution,
                tolerance: 0.02,
                unit: "",
            });
            if e == 0.99 {
                out.push(Check {
                    name: format!("contact duration, v = {v} m/s, e_n = 0.99"),
                    expected: paper_pair_hertz_time(v),
                    measured: c.duration,
                    tolerance: 0.02,
                    unit: "s",
                });
            }
        }
    }
    out
}

/// Static overlap of a sphere resting on the bottom: (3 m g / (4 Y √R))^{2/3}.
pub fn static_overlap() -> Check {
    let r = PAPER_RADIUS;
    let m = paper_mass();
    let expected = libm::pow(3.0 * m * G / (4.0 * PAPER_YOUNGS * r.sqrt()), 2.0 / 3.0);
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, 0.01);
    let dt = th / 100.0;
    let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r));
    let mut w = world(paper_config(dt, 0.3, 0.5, vec![floor(None)], G, 0.01), &[p]);
    // Settle for many contact periods.
    w.run((200.0 * th / dt) as u64)
        .expect("resting sphere is stable");
    let measured = r - w.position(0).z;
    Check {
        name: "static overlap on the bottom".into(),
        expected,
        measured,
        tolerance: 0.005,
        unit: "m",
    }
}

/// A sphere sliding on a static plane (μ = 0.5) from v₀ = 1 m/s with ω = 0: it rolls
/// from t = 2 v₀/(7 μ g) on, at 5/7 v₀.
pub fn sliding_to_rolling() -> Vec<Check> {
    let (r, m, mu, v0) = (PAPER_RADIUS, paper_mass(), 0.5, 1.0);
    let delta = libm::pow(3.0 * m * G / (4.0 * PAPER_YOUNGS * r.sqrt()), 2.0 / 3.0);
    let dt = 2e-6;
    let p = ParticleInit {
        velocity: DVec3::new(v0, 0.0, 0.0),
        ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - delta))
    };
    let mut w = world(paper_config(dt, 0.5, mu, vec![floor(None)], G, v0), &[p]);
    let t_roll = 2.0 * v0 / (7.0 * mu * G);
    let slip = |w: &World| w.velocity(0).x - r * w.angular_velocity(0).y;
    let mut t_stop = None;
    let mut prev = slip(&w);
    while w.time() < 1.5 * t_roll {
        w.step().expect("sliding sphere is stable");
        let s = slip(&w);
        if t_stop.is_none() && s <= 0.001 * v0 {
            t_stop = Some(w.time() - dt * (s - 0.001 * v0) / (s - prev));
        }
        prev = s;
    }
    vec![
        Check {
            name: "sliding → rolling: time slip ends".into(),
            expected: t_roll,
            measured: t_stop.unwrap_or(f64::NAN),
            tolerance: 0.01,
            unit: "s",
        },
        Check {
            name: "sliding → rolling: final speed".into(),
            expected: 5.0 / 7.0 * v0,
            measured: w.velocity(0).x,
            tolerance: 0.01,
            unit: "m/s",
        },
    ]
}

/// A sphere set down at rest on a plate spinning at f = 1 Hz, 5 cm off the axis:
/// friction brings the contact point to the plate's speed, after which the sphere's
/// velocity turns at 2/7 of the plate's angular velocity.
pub fn spinning_plate() -> Vec<Check> {
    let (r, m, f) = (PAPER_RADIUS, paper_mass(), 1.0);
    let omega = 2.0 * PI * f;
    let delta = libm::pow(3.0 * m * G / (4.0 * PAPER_YOUNGS * r.sqrt()), 2.0 / 3.0);
    let dt = 2e-6;
    let rho0 = 0.05;
    let p = ParticleInit::at_rest(0, r, DVec3::new(rho0, 0.0, r - delta));
    let mut w = world(
        paper_config(dt, 0.5, 0.5, vec![floor(Some(f))], G, 1.0),
        &[p],
    );
    // Slip of the contact point relative to the plate surface under it.
    let slip = |w: &World| {
        let c = w.position(0) - DVec3::new(0.0, 0.0, r);
        let plate = DVec3::new(-omega * c.y, omega * c.x, 0.0);
        let contact = w.velocity(0) + w.angular_velocity(0).cross(DVec3::new(0.0, 0.0, -r));
        (contact - plate).length()
    };
    let speed0 = omega * rho0;
    while slip(&w) > 1e-3 * speed0 && w.time() < 1.0 {
        w.step().expect("sphere on a spinning plate is stable");
    }
    let slip_end = w.time();
    w.run((0.05 / dt) as u64).unwrap();
    let heading = |w: &World| {
        let v = w.velocity(0);
        libm::atan2(v.y, v.x)
    };
    let (t1, h1) = (w.time(), heading(&w));
    let mut turned = 0.0;
    let mut last = h1;
    let mut max_slip: f64 = 0.0;
    while w.time() < t1 + 1.0 {
        w.run(100).unwrap();
        let h = heading(&w);
        let mut d = h - last;
        if d > PI {
            d -= 2.0 * PI;
        }
        if d < -PI {
            d += 2.0 * PI;
        }
        turned += d;
        last = h;
        max_slip = crate::maths::max(max_slip, slip(&w));
    }
    let rate = turned / (w.time() - t1);
    vec![
        Check {
            // Approximate: the plate is treated as translating under the sphere at Ω ρ₀
            // during the short sliding phase (the sphere moves < 1 mm meanwhile).
            name: "spinning plate: time the contact point reaches the plate's speed, ≈ 2Ωρ₀/(7μg)"
                .into(),
            expected: 2.0 * speed0 / (7.0 * 0.5 * G),
            measured: slip_end,
            tolerance: 0.01,
            unit: "s",
        },
        Check {
            name: "spinning plate: rolling sphere's slip after sticking / plate speed".into(),
            expected: 0.0,
            measured: max_slip / speed0,
            tolerance: 0.01,
            unit: "",
        },
        Check {
            name: "spinning plate: turning rate of the rolling sphere / plate Ω".into(),
            expected: 2.0 / 7.0,
            measured: rate / omega,
            tolerance: 0.02,
            unit: "",
        },
    ]
}

/// `n` non-overlapping spheres with radii in [r_lo, r_hi] and random velocities of up
/// to `speed`, in the box [0, side]³ (simple rejection sampling, deterministic in `seed`).
pub fn random_gas(
    n: usize,
    r_lo: f64,
    r_hi: f64,
    side: f64,
    speed: f64,
    seed: u64,
) -> Vec<ParticleInit> {
    let mut rng = Rng(seed);
    let mut out: Vec<ParticleInit> = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n {
        tries += 1;
        assert!(tries < 1_000_000, "box too small for {n} particles");
        let r = rng.uniform(r_lo, r_hi);
        let x = DVec3::new(
            rng.uniform(r, side - r),
            rng.uniform(r, side - r),
            rng.uniform(r, side - r),
        );
        if out.iter().any(|p| (p.position - x).length() < p.radius + r) {
            continue;
        }
        let v = DVec3::new(
            rng.uniform(-speed, speed),
            rng.uniform(-speed, speed),
            rng.uniform(-speed, speed),
        );
        out.push(ParticleInit {
            velocity: v,
            ..ParticleInit::at_rest(out.len() as u32, r, x)
        });
    }
    out
}

/// A [`random_gas`] in the box [−side/2, side/2]² × [0, side] (centred on the silo axis),
/// keeping only the spheres wholly inside a cylinder of radius `rc` about the axis.
pub fn gas_in_cylinder(
    n: usize,
    r_lo: f64,
    r_hi: f64,
    side: f64,
    speed: f64,
    seed: u64,
    rc: f64,
) -> Vec<ParticleInit> {
    random_gas(n, r_lo, r_hi, side, speed, seed)
        .into_iter()
        .map(|p| ParticleInit {
            position: p.position - DVec3::new(0.5 * side, 0.5 * side, 0.0),
            ..p
        })
        .filter(|p| p.position.truncate().length() < rc - p.radius)
        .collect()
}

/// The six walls of the box [0, side]³.
pub fn box_walls(side: f64) -> Vec<Wall> {
    let mut walls = Vec::new();
    for axis in 0..3 {
        for (at, dir) in [(0.0, 1.0), (side, -1.0)] {
            let mut point = [0.0; 3];
            let mut normal = [0.0; 3];
            point[axis] = at;
            normal[axis] = dir;
            walls.push(Wall::fixed(WallShape::Plane(Plane { point, normal })));
        }
    }
    walls
}

/// e_n = 1, μ = 0: 200 particles in a closed box under gravity, 1e5 steps at
/// dt = t_Hertz/50. Returns the largest relative deviation of the total energy.
pub fn energy_conservation(steps: u64) -> Check {
    let v_impact = 4.0;
    let dt = paper_pair_hertz_time(v_impact) / 50.0;
    let worst = energy_drift(PAPER_YOUNGS, dt, v_impact, steps).expect("validation scene is valid");
    Check {
        name: format!("energy drift, 200 particles, e_n = 1, μ = 0, {steps} steps at t_H/50"),
        expected: 0.0,
        measured: worst,
        tolerance: 1e-4,
        unit: "",
    }
}

/// e_n = 1, μ = 0: 200 of the paper's spheres with Young's modulus `youngs` in a closed
/// 6 cm box under gravity (speeds up to 1 m/s per axis), `steps` steps of `dt`. Returns
/// the largest |E(t) − E(0)| over the translational + gravitational energy scale
/// (checked every 100 steps).
pub fn energy_drift(youngs: f64, dt: f64, impact: f64, steps: u64) -> Result<f64, ConfigError> {
    let (r, speed) = (PAPER_RADIUS, 1.0);
    let side = 0.06;
    let particles = random_gas(200, r, r, side, speed, 7);
    let mut w = try_world(
        glass_config(youngs, dt, 1.0, 0.0, box_walls(side), G, impact),
        &particles,
    )?;
    let e0 = w.energies().total();
    let scale = {
        let e = w.energies();
        e.translational.abs() + e.gravitational.abs()
    };
    let mut worst: f64 = 0.0;
    let chunk = 100;
    let mut done = 0;
    while done < steps {
        w.run(chunk.min(steps - done))
            .expect("elastic gas is stable");
        done += chunk.min(steps - done);
        worst = crate::maths::max(worst, (w.energies().total() - e0).abs());
    }
    Ok(worst / scale)
}

/// No walls, no gravity, friction on: the integer total momentum never changes.
/// Returns (steps, steps at which it differed from the start).
pub fn momentum_conservation(steps: u64) -> (u64, u64) {
    let r = PAPER_RADIUS;
    let particles = random_gas(300, 0.7 * r, r, 0.05, 2.0, 11);
    // Aim them at the middle so they collide a lot.
    let centre = DVec3::splat(0.025);
    let particles: Vec<ParticleInit> = particles
        .into_iter()
        .map(|p| ParticleInit {
            velocity: (centre - p.position) * 40.0 + p.velocity,
            angular_velocity: p.velocity * 100.0,
            ..p
        })
        .collect();
    let dt = paper_pair_hertz_time(5.0) / 50.0;
    let mut w = world(paper_config(dt, 0.6, 0.5, vec![], 0.0, 5.0), &particles);
    let p0 = w.momentum_fixed();
    let mut bad = 0;
    for _ in 0..steps {
        w.step().expect("colliding gas is stable");
        if w.momentum_fixed() != p0 {
            bad += 1;
        }
    }
    (steps, bad)
}

/// Drop a sphere onto the orifice rim (frictionless, e = 0.9). Returns the measured and
/// predicted outgoing velocities (reflection about the rim normal at first contact:
/// v' = v_t − e v_n) and the vertical velocity after the bounce.
pub fn rim_bounce() -> (DVec3, DVec3) {
    let r = PAPER_RADIUS;
    let e = 0.9;
    let hole = 6.0 * r; // D = 3 d
    let s0 = 0.5 * hole - 0.4 * r; // centre over the hole, 0.4 r inside the rim
    let v0 = 1.0;
    let dt = 2e-7;
    let wall = Wall::fixed(WallShape::Bottom(BottomPlate {
        height: 0.0,
        orifice_diameter: hole,
        orifice_offset: [0.0, 0.0],
        plugged: false,
    }));
    let z_touch = (r * r - (0.5 * hole - s0) * (0.5 * hole - s0)).sqrt();
    let p = ParticleInit {
        velocity: DVec3::new(0.0, 0.0, -v0),
        ..ParticleInit::at_rest(0, r, DVec3::new(s0, 0.0, z_touch + 0.02 * r))
    };
    let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, v0), &[p]);
    let n = DVec3::new(s0 - 0.5 * hole, 0.0, z_touch) / r;
    let v = DVec3::new(0.0, 0.0, -v0);
    let vn = v.dot(n);
    let predicted = v - n * vn - n * (e * vn);
    let mut touched = false;
    for _ in 0..200_000 {
        w.step().expect("rim bounce is stable");
        let c = w.contact_count();
        if c > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    w.step().unwrap();
    (w.velocity(0), predicted)
}

/// Checks from [`rim_bounce`].
pub fn rim_checks() -> Vec<Check> {
    let (got, want) = rim_bounce();
    vec![
        Check {
            name: "rim bounce: outgoing v_x (normal from the rim point)".into(),
            expected: want.x,
            measured: got.x,
            tolerance: 0.02,
            unit: "m/s",
        },
        Check {
            name: "rim bounce: outgoing v_z".into(),
            expected: want.z,
            measured: got.z,
            tolerance: 0.02,
            unit: "m/s",
        },
    ]
}

/// A sphere falling through the middle of an orifice wider than it: never touches.
pub fn falls_through_hole() -> (u64, f64) {
    let r = PAPER_RADIUS;
    let wall = Wall::fixed(WallShape::Bottom(BottomPlate {
        height: 0.0,
        orifice_diameter: 2.2 * 2.0 * r,
        orifice_offset: [0.0, 0.0],
        plugged: false,
    }));
    let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, 2.0 * r));
    let mut w = world(paper_config(2e-6, 0.9, 0.5, vec![wall], G, 1.0), &[p]);
    let mut contacts = 0u64;
    while w.position(0).z > -3.0 * r {
        w.step().unwrap();
        contacts += w.contact_count() as u64;
    }
    (contacts, w.velocity(0).z)
}

/// Every validation, in the README's order.
pub fn all(energy_steps: u64) -> Vec<Check> {
    let mut out = collisions();
    out.push(static_overlap());
    out.extend(sliding_to_rolling());
    out.extend(spinning_plate());
    out.push(energy_conservation(energy_steps));
    let (steps, bad) = momentum_conservation(20_000);
    out.push(Check {
        name: format!("momentum: steps with Σp ≠ Σp₀ (integer), no walls/gravity, {steps} steps"),
        expected: 0.0,
        measured: bad as f64,
        tolerance: 0.0,
        unit: "steps",
    });
    out.extend(rim_checks());
    let (contacts, _) = falls_through_hole();
    out.push(Check {
        name: "sphere through the middle of a D = 2.2 d orifice: contacts".into(),
        expected: 0.0,
        measured: contacts as f64,
        tolerance: 0.0,
        unit: "",
    });
    out
}

/// A Markdown table of checks.
pub fn markdown(checks: &[Check]) -> String {
    let mut s = String::from(
        "| validation | expected | measured | error | tolerance | |\n|---|---|---|---|---|---|\n",
    );
    for c in checks {
        s.push_str(&format!(
            "| {} | {:.6e} {} | {:.6e} {} | {:.2e} | {:.0e} | {} |\n",
            c.name,
            c.expected,
            c.unit,
            c.measured,
            c.unit,
            c.error(),
            c.tolerance,
            if c.passed() { "pass" } else { "**FAIL**" }
        ));
    }
    s
}
