//! Validation of the kernel against analytic results. Each check runs a small scene
//! through the real `World::step` and compares one measured number with theory.
//!
//! The same functions back `silodem validate` (which prints the README's table) and
//! the test suite (which asserts each tolerance), so the table and the tests can never
//! disagree about what was measured.

use crate::rng::Rng;
use glam::DVec3;
use silodem_core::contact::{concave_peak_and_zero, hooke_contact_time};
use silodem_core::plan::{hertz_contact_time, sphere_mass};
use silodem_core::{
    BottomPlate, CohesionModel, Cone, Config, ConfigError, ContactLaw, ContactModel, Cylinder,
    FrequencySchedule, Hole, HolePlate, Material, Mesh, NormalModel, ParticleInit, Plan, Plane,
    RollingModel, TangentialModel, Translation, Wall, WallShape, World,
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
        law: silodem_core::ContactLaw::default(),
        walls,
        origin: DVec3::ZERO,
        impact_velocity: impact,
        skin: 0.0,
        track_orientation: false,
        periodic: silodem_core::Periodic::NONE,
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
            plug_only: false,
        }),
        rotation: f.map(FrequencySchedule::Constant),
        translation: None,
        pose: None,
        removal: None,
        material: 0,
    }
}

/// Step `w` (at most `max_steps`; `what`: the message if a step fails) until its one
/// contact has begun and ended; the number of steps in contact.
fn through_one_contact(w: &mut World, max_steps: u64, what: &str) -> u64 {
    let (mut steps_in_contact, mut touched) = (0u64, false);
    for _ in 0..max_steps {
        w.step().expect(what);
        if w.contact_count() > 0 {
            touched = true;
            steps_in_contact += 1;
        } else if touched {
            break;
        }
    }
    steps_in_contact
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
                plug_only: false,
            }),
            rotation,
            translation: None,
            pose: None,
            removal: None,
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

/// Hertz's overlap of one of the paper's spheres resting on a floor under gravity G:
/// (3 m g / (4 Y √R))^{2/3}, m.
pub fn paper_rest_overlap() -> f64 {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    libm::pow(3.0 * m * G / (4.0 * PAPER_YOUNGS * r.sqrt()), 2.0 / 3.0)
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
    let config = glass_config(youngs, dt, e, 0.5, vec![], 0.0, v);
    head_on_in(config, v, pair_hertz_time(youngs, v) / dt)
}

/// Two of the paper's spheres approaching head-on at relative speed `v` under `config`
/// (no walls, no gravity), whose contact lasts about `steps_per_contact` steps.
fn head_on_in(config: Config, v: f64, steps_per_contact: f64) -> Result<Collision, ConfigError> {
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
    let limit = (10.0 * (gap / v) / config.dt) as u64 + 10 * steps_per_contact as u64;
    let mut w = try_world(config, &[a, b])?;
    let overlap = |w: &World| {
        let (i, j) = (w.index_of(0).unwrap(), w.index_of(1).unwrap());
        2.0 * r - (w.position(j) - w.position(i)).length()
    };
    let (duration, max_overlap) = through_overlap(&mut w, overlap, limit);
    let (i, j) = (w.index_of(0).unwrap(), w.index_of(1).unwrap());
    let sep = w.velocity(j).x - w.velocity(i).x;
    Ok(Collision {
        restitution: sep / v,
        duration,
        max_overlap,
    })
}

/// Step `w` (at most `limit` steps) through one contact whose overlap is `overlap(w)`, and
/// one step more so that the velocities are past it: the contact's duration, from the
/// overlap's zero crossings interpolated within their steps, and its largest overlap.
fn through_overlap(w: &mut World, overlap: impl Fn(&World) -> f64, limit: u64) -> (f64, f64) {
    let dt = w.plan().config.dt;
    let mut prev = overlap(w);
    let mut max_overlap: f64 = 0.0;
    let (mut t_in, mut t_out) = (None, None);
    for _ in 0..limit {
        w.step().expect("collision is stable");
        let now = overlap(w);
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
    w.step().expect("collision is stable");
    (
        t_out.expect("the contact ends") - t_in.expect("the contact begins"),
        max_overlap,
    )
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
    let expected = paper_rest_overlap();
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
    sliding_to_rolling_under(ContactLaw::default(), paper_rest_overlap(), 2e-6, "")
}

/// [`sliding_to_rolling`] under the contact law `law`, the sphere set down at its resting
/// overlap `delta`, with time step `dt`; `label` goes into the checks' names.
fn sliding_to_rolling_under(law: ContactLaw, delta: f64, dt: f64, label: &str) -> Vec<Check> {
    let (r, mu, v0) = (PAPER_RADIUS, 0.5, 1.0);
    let p = ParticleInit {
        velocity: DVec3::new(v0, 0.0, 0.0),
        ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - delta))
    };
    let config = Config {
        law,
        ..paper_config(dt, 0.5, mu, vec![floor(None)], G, v0)
    };
    let mut w = world(config, &[p]);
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
            name: format!("sliding → rolling{label}: time slip ends"),
            expected: t_roll,
            measured: t_stop.unwrap_or(f64::NAN),
            tolerance: 0.01,
            unit: "s",
        },
        Check {
            name: format!("sliding → rolling{label}: final speed"),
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
    let (r, f) = (PAPER_RADIUS, 1.0);
    let omega = 2.0 * PI * f;
    let delta = paper_rest_overlap();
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
    let particles = colliding_gas(0.7 * PAPER_RADIUS);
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

/// 300 spinning spheres of radii from `r_min` to the paper's, in a 5 cm cube, aimed at its
/// middle so that they collide a lot (no walls are needed for the first thousands of
/// steps).
fn colliding_gas(r_min: f64) -> Vec<ParticleInit> {
    let centre = DVec3::splat(0.025);
    random_gas(300, r_min, PAPER_RADIUS, 0.05, 2.0, 11)
        .into_iter()
        .map(|p| ParticleInit {
            velocity: (centre - p.position) * 40.0 + p.velocity,
            angular_velocity: p.velocity * 100.0,
            ..p
        })
        .collect()
}

/// Drop a sphere onto the orifice rim (frictionless, e = 0.9). Returns the measured and
/// predicted outgoing velocities (reflection about the rim normal at first contact:
/// v' = v_t − e v_n) and the vertical velocity after the bounce.
pub fn rim_bounce() -> (DVec3, DVec3) {
    rim_bounce_on(false)
}

/// [`rim_bounce`] on the orifice's rim (`plug_only` false: the centre over the hole,
/// 0.4 r inside the rim) or on the rim of a plug alone (true: a plate that is only its
/// plug, plugged; the centre 0.4 r outside the plug's disc, where no floor is).
pub fn rim_bounce_on(plug_only: bool) -> (DVec3, DVec3) {
    let r = PAPER_RADIUS;
    let e = 0.9;
    let hole = 6.0 * r; // D = 3 d
                        // Centre 0.4 r inside the rim (over the hole) or outside it (beside the plug).
    let s0 = 0.5 * hole + if plug_only { 0.4 * r } else { -0.4 * r };
    let v0 = 1.0;
    let dt = 2e-7;
    let wall = Wall::fixed(WallShape::Bottom(BottomPlate {
        height: 0.0,
        orifice_diameter: hole,
        orifice_offset: [0.0, 0.0],
        plugged: plug_only,
        plug_only,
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

/// A plate that is only its plug (the floor of a mesh silo is the mesh; the plate closes
/// the orifice, D = 3 d, during the fill): a sphere dropped on the plug's disc rebounds as
/// from the whole plugged plate (restitution e = 0.9, frictionless); one dropped beside
/// the disc onto its rim is reflected about the rim normal (v' = v_t − e v_n); once
/// unplugged, a sphere falls through the orifice and beside it untouched.
pub fn plug_checks() -> Vec<Check> {
    let r = PAPER_RADIUS;
    let (e, v0) = (0.9, 1.0);
    let hole = 6.0 * r;
    let th = hertz_contact_time(paper_mass(), r, PAPER_YOUNGS, v0);
    let dt = th / 500.0;
    let plate = |plugged: bool, plug_only: bool| {
        Wall::fixed(WallShape::Bottom(BottomPlate {
            height: 0.0,
            orifice_diameter: hole,
            orifice_offset: [0.0, 0.0],
            plugged,
            plug_only,
        }))
    };
    // Dropped at (x, 0) from 1.01 r: the velocity after the first contact and the
    // contact-steps.
    let drop = |wall: Wall, x: f64| {
        let p = ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -v0),
            ..ParticleInit::at_rest(0, r, DVec3::new(x, 0.0, 1.01 * r))
        };
        let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, v0), &[p]);
        let (mut contact_steps, mut touched) = (0u64, false);
        while w.position(0).z > -3.0 * r && w.position(0).z < 3.0 * r {
            w.step().expect("the plug drop is stable");
            if w.contact_count() > 0 {
                touched = true;
                contact_steps += 1;
            } else if touched {
                break;
            }
        }
        (w.velocity(0), contact_steps)
    };
    let (on_plug, _) = drop(plate(true, true), 0.25 * hole);
    let (on_plate, _) = drop(plate(true, false), 0.25 * hole);
    let (beside, beside_contacts) = drop(plate(false, true), 0.5 * hole + 2.0 * r);
    let (through, through_contacts) = drop(plate(false, true), 0.0);
    let (got, want) = rim_bounce_on(true);
    vec![
        Check {
            name: "plug alone (D = 3 d): face drop, rebound v_z against the whole plate's".into(),
            expected: on_plate.z,
            measured: on_plug.z,
            tolerance: 0.002,
            unit: "m/s",
        },
        Check {
            name: "plug alone: face drop, restitution".into(),
            expected: e,
            measured: on_plug.z / v0,
            tolerance: 0.002,
            unit: "",
        },
        Check {
            name: "plug alone: rim bounce from beside the disc, outgoing v_x".into(),
            expected: want.x,
            measured: got.x,
            tolerance: 0.02,
            unit: "m/s",
        },
        Check {
            name: "plug alone: rim bounce from beside the disc, outgoing v_z".into(),
            expected: want.z,
            measured: got.z,
            tolerance: 0.02,
            unit: "m/s",
        },
        Check {
            name: "plug alone, unplugged: contacts beside the orifice and through it".into(),
            expected: 0.0,
            measured: (beside_contacts + through_contacts) as f64,
            tolerance: 0.0,
            unit: "",
        },
        Check {
            name: "plug alone, unplugged: change of v_z beside the orifice and through it".into(),
            expected: 0.0,
            measured: (beside.z + v0).abs() + (through.z + v0).abs(),
            tolerance: 1e-9,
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
        plug_only: false,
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

/// A hopper of half-angle α = 60° from the axis (its face 30° from the horizontal),
/// outlet radius 1 cm at z = 0, 5 cm tall.
pub fn hopper_wall() -> Wall {
    let alpha = 60f64.to_radians();
    Wall::fixed(WallShape::Cone(Cone {
        bottom_height: 0.0,
        bottom_radius: 0.01,
        top_height: 0.05,
        top_radius: 0.01 + 0.05 * libm::tan(alpha),
    }))
}

/// The hopper's face at height z in the x–z meridian plane: the point (ρ, z) on it, the
/// inward normal and the downhill direction along the generatrix.
fn hopper_face(z: f64) -> (DVec3, DVec3, DVec3) {
    let alpha = 60f64.to_radians();
    let point = DVec3::new(0.01 + z * libm::tan(alpha), 0.0, z);
    let normal = DVec3::new(-libm::cos(alpha), 0.0, libm::sin(alpha));
    let down = DVec3::new(-libm::sin(alpha), 0.0, -libm::cos(alpha));
    (point, normal, down)
}

/// A sphere thrown at the hopper's inclined face along its normal (no gravity, no
/// friction), restitution `e` = 0.9: the rebound along the normal is e times the
/// approach and the contact lasts Hertz's sphere–plane time, as on a flat plate; and a
/// sphere rolling from rest down the face (μ = 0.5, gravity) gains speed at
/// a = (5/7) g sin 30° along the generatrix.
pub fn hopper_checks() -> Vec<Check> {
    let (r, m, e, v0) = (PAPER_RADIUS, paper_mass(), 0.9, 0.5);
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, v0);
    let dt = th / 500.0;
    // The same impact on the hopper's face and on a flat floor: (rebound, contact time).
    let impact = |wall: Wall, face: DVec3, n: DVec3| {
        let p = ParticleInit {
            velocity: -v0 * n,
            ..ParticleInit::at_rest(0, r, face + n * (1.01 * r))
        };
        let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, v0), &[p]);
        let steps_in_contact = through_one_contact(&mut w, 200_000, "impact is stable");
        (w.velocity(0), steps_in_contact as f64 * dt)
    };
    let (face, n, down) = hopper_face(0.02);
    let (rebound, duration) = impact(hopper_wall(), face, n);
    let (flat_rebound, flat_duration) = impact(floor(None), DVec3::ZERO, DVec3::Z);
    // Rolling: resting on the face at its static overlap under the normal component of
    // gravity, then released.
    let beta = 30f64.to_radians();
    let delta = libm::pow(
        3.0 * m * G * libm::cos(beta) / (4.0 * PAPER_YOUNGS * r.sqrt()),
        2.0 / 3.0,
    );
    let th_roll = hertz_contact_time(m, r, PAPER_YOUNGS, 0.01);
    let dt_roll = th_roll / 100.0;
    let (face, n, _) = hopper_face(0.03);
    let p = ParticleInit::at_rest(0, r, face + n * (r - delta));
    let mut roll = world(
        paper_config(dt_roll, 0.3, 0.5, vec![hopper_wall()], G, 0.1),
        &[p],
    );
    let t_end = 0.02;
    roll.run((t_end / dt_roll).round() as u64)
        .expect("rolling in the hopper is stable");
    let a = 5.0 / 7.0 * G * libm::sin(beta);
    vec![
        Check {
            name: "hopper (α = 60°) face impact: restitution along the face normal".into(),
            expected: e,
            measured: rebound.dot(n) / v0,
            tolerance: 0.01,
            unit: "",
        },
        Check {
            name: "hopper face impact: restitution against the same impact on a flat floor".into(),
            expected: flat_rebound.z / v0,
            measured: rebound.dot(n) / v0,
            tolerance: 0.002,
            unit: "",
        },
        Check {
            name: "hopper face impact: rebound off the normal (|v_t| / v₀)".into(),
            expected: 0.0,
            measured: (rebound - n * rebound.dot(n)).length() / v0,
            tolerance: 1e-9,
            unit: "",
        },
        Check {
            name: "hopper face impact: contact time (Hertz's elastic, sphere on a plane)".into(),
            expected: th,
            measured: duration,
            tolerance: 0.02,
            unit: "s",
        },
        Check {
            name: "hopper face impact: contact time against the same impact on a flat floor".into(),
            expected: flat_duration,
            measured: duration,
            tolerance: 1e-9,
            unit: "s",
        },
        Check {
            name: "rolling down the hopper face (30°): speed at t = 0.02 s, (5/7) g sin β t".into(),
            expected: a * roll.time(),
            measured: roll.velocity(0).dot(down),
            tolerance: 0.01,
            unit: "m/s",
        },
    ]
}

/// The square [−L/2, L/2]² at z = 0 cut into 2 n² triangles (diagonals alternating),
/// then turned by `rot`: each corner computed once from its grid index, so that the
/// triangles sharing it weld.
pub fn mesh_square(n: usize, side: f64, rot: glam::DMat3) -> Vec<[[f64; 3]; 3]> {
    let h = side / n as f64;
    let corner = |i: usize, j: usize| {
        let p = DVec3::new(
            (i as f64 - 0.5 * n as f64) * h,
            (j as f64 - 0.5 * n as f64) * h,
            0.0,
        );
        (rot * p).to_array()
    };
    let mut t = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (
                corner(i, j),
                corner(i + 1, j),
                corner(i + 1, j + 1),
                corner(i, j + 1),
            );
            if (i + j) % 2 == 0 {
                t.push([a, b, c]);
                t.push([a, c, d]);
            } else {
                t.push([a, b, d]);
                t.push([b, c, d]);
            }
        }
    }
    t
}

/// A plane tessellated into 800 triangles 5 mm wide against the analytic plane: an
/// impact on a face, on an edge and on a vertex gives the flat floor's restitution and
/// contact time; a sphere released on the plane tilted by 30° rolls across the triangles'
/// edges and vertices at the analytic plane's speed, step by step (so its normal force has
/// no step at an edge), and at (5/7) g sin β t.
pub fn mesh_checks() -> Vec<Check> {
    let (r, m, e, v0) = (PAPER_RADIUS, paper_mass(), 0.9, 0.5);
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, v0);
    let dt = th / 500.0;
    let (n, side) = (20, 0.1);
    let h = side / n as f64;
    let flat = || {
        Wall::fixed(WallShape::Mesh(Mesh::new(&mesh_square(
            n,
            side,
            glam::DMat3::IDENTITY,
        ))))
    };
    let impact = |wall: Wall, at: DVec3| {
        let p = ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -v0),
            ..ParticleInit::at_rest(0, r, at + DVec3::new(0.0, 0.0, 1.01 * r))
        };
        let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, v0), &[p]);
        let (mut steps_in_contact, mut touched, mut most) = (0u64, false, 0);
        for _ in 0..200_000 {
            w.step().expect("impact is stable");
            most = most.max(w.contact_count());
            if w.contact_count() > 0 {
                touched = true;
                steps_in_contact += 1;
            } else if touched {
                break;
            }
        }
        (w.velocity(0), steps_in_contact as f64 * dt, most)
    };
    let (floor_v, floor_t, _) = impact(floor(None), DVec3::ZERO);
    let targets = [
        ("a face", DVec3::new(0.3 * h, 0.6 * h, 0.0)),
        ("an edge", DVec3::new(0.5 * h, 0.0, 0.0)),
        ("a vertex", DVec3::ZERO),
    ];
    let mut out = Vec::new();
    for (what, at) in targets {
        let (v, t, most) = impact(flat(), at);
        out.push(Check {
            name: format!(
                "sphere dropped on {what} of a plane of 800 triangles (e_n = 0.9): restitution against the flat floor's"
            ),
            expected: floor_v.z / v0,
            measured: v.z / v0,
            tolerance: 0.002,
            unit: "",
        });
        out.push(Check {
            name: format!("… on {what}: contact time against the flat floor's"),
            expected: floor_t,
            measured: t,
            tolerance: 1e-9,
            unit: "s",
        });
        out.push(Check {
            name: format!("… on {what}: contacts at once (one, as on the plane)"),
            expected: 1.0,
            measured: most as f64,
            tolerance: 0.0,
            unit: "",
        });
    }
    // Rolling on the plane tilted by β about x: the mesh against the analytic plane.
    let beta = 30f64.to_radians();
    let rot = glam::DMat3::from_rotation_x(beta);
    let normal = rot * DVec3::Z;
    let down = (normal * libm::cos(beta) - DVec3::Z).normalize();
    let delta = libm::pow(
        3.0 * m * G * libm::cos(beta) / (4.0 * PAPER_YOUNGS * r.sqrt()),
        2.0 / 3.0,
    );
    let th_roll = hertz_contact_time(m, r, PAPER_YOUNGS, 0.01);
    let dt_roll = th_roll / 100.0;
    // Start over a face near the square's uphill side, roll 0.15 s (about 40 mm).
    let start = rot * DVec3::new(0.3 * h, 0.03, 0.0) + normal * (r - delta);
    let rolling = |wall: Wall| {
        let p = ParticleInit::at_rest(0, r, start);
        world(paper_config(dt_roll, 0.3, 0.5, vec![wall], G, 0.1), &[p])
    };
    let mut on_mesh = rolling(Wall::fixed(WallShape::Mesh(Mesh::new(&mesh_square(
        n, side, rot,
    )))));
    let mut on_plane = rolling(Wall::fixed(WallShape::Plane(Plane {
        point: [0.0; 3],
        normal: normal.to_array(),
    })));
    let steps = (0.15 / dt_roll).round() as u64;
    let mut worst = 0.0f64;
    let mut triangles = std::collections::BTreeSet::new();
    let mesh_triangle = |w: &World| {
        let x = w.position(0);
        let local = rot.transpose() * x;
        let (i, j) = (
            ((local.x + 0.5 * side) / h).floor() as i64,
            ((local.y + 0.5 * side) / h).floor() as i64,
        );
        (i, j)
    };
    for k in 0..steps {
        on_mesh.step().expect("rolling on the mesh is stable");
        on_plane.step().expect("rolling on the plane is stable");
        if k > 1000 {
            let (a, b) = (on_mesh.velocity(0), on_plane.velocity(0));
            worst = crate::maths::max(worst, (a - b).length() / b.length());
        }
        triangles.insert(mesh_triangle(&on_mesh));
    }
    // A sphere at rest on the flat mesh turning at 1 Hz about the axis, against the same
    // on the turning analytic floor: dragged round alike, step by step.
    let at = DVec3::new(0.03, 0.0, r - paper_rest_overlap());
    let turning = |shape: WallShape| {
        let p = ParticleInit::at_rest(0, r, at);
        let wall = Wall::turning(shape, Some(FrequencySchedule::Constant(1.0)));
        world(paper_config(dt_roll, 0.3, 0.5, vec![wall], G, 0.2), &[p])
    };
    let mut on_disc = turning(WallShape::Mesh(Mesh::new(&mesh_square(
        n,
        side,
        glam::DMat3::IDENTITY,
    ))));
    let mut on_floor = turning(floor(None).shape);
    let mut dragged_worst = 0.0f64;
    let builds = on_disc.neighbour_builds();
    for k in 0..(0.1 / dt_roll).round() as u64 {
        on_disc.step().expect("the turning mesh is stable");
        on_floor.step().expect("the turning floor is stable");
        if k > 1000 {
            let (a, b) = (on_disc.velocity(0), on_floor.velocity(0));
            dragged_worst = crate::maths::max(dragged_worst, (a - b).length() / b.length());
        }
    }
    let a = 5.0 / 7.0 * G * libm::sin(beta);
    out.push(Check {
        name: format!(
            "sphere at rest on the 800-triangle mesh turning at 1 Hz, 0.1 s ({} list rebuilds as it turns): largest |v_mesh − v_floor| / |v_floor| against the turning analytic floor after the first 1000 steps",
            on_disc.neighbour_builds() - builds
        ),
        expected: 0.0,
        measured: dragged_worst,
        tolerance: 1e-6,
        unit: "",
    });
    out.push(Check {
        name: format!(
            "sphere rolling down the 800-triangle plane tilted 30° (μ = 0.5), over {} squares of the tessellation: largest |v_mesh − v_plane| / |v_plane| after the first 1000 steps",
            triangles.len()
        ),
        expected: 0.0,
        measured: worst,
        tolerance: 1e-6,
        unit: "",
    });
    out.push(Check {
        name: "… speed at t = 0.15 s, (5/7) g sin β t".into(),
        expected: a * on_mesh.time(),
        measured: on_mesh.velocity(0).dot(down),
        tolerance: 1e-5,
        unit: "m/s",
    });
    out
}

/// A sphere resting across a slot 1.2 r wide (a plate with one rectangular hole, μ = 0,
/// damped): it sits on both long edges, two contacts, each carrying N = m g / (2 cos θ)
/// with sin θ = 0.6 r / (r − δ); its overlap is Hertz's (3 N / (4 Y √r))^{2/3}.
pub fn slot_checks() -> Vec<Check> {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let half = 0.6 * r;
    let plate = Wall::fixed(WallShape::HolePlate(HolePlate {
        plugged: false,
        height: 0.0,
        holes: vec![Hole::Slot {
            centre: [0.0, 0.0],
            length: 10.0 * r,
            width: 2.0 * half,
            angle: 0.0,
        }],
    }));
    let cos = (1.0 - 0.36f64).sqrt();
    // Start just above the edges (no overlap), settle for many contact periods.
    let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, cos * r + 1e-7));
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, 0.01);
    let dt = th / 100.0;
    let mut w = world(paper_config(dt, 0.3, 0.0, vec![plate], G, 0.01), &[p]);
    w.run((400.0 * th / dt) as u64)
        .expect("sphere in the slot is stable");
    let z = w.position(0).z;
    let dist = (z * z + half * half).sqrt();
    let measured = r - dist;
    let n = m * G / (2.0 * z / dist);
    let expected = libm::pow(3.0 * n / (4.0 * PAPER_YOUNGS * r.sqrt()), 2.0 / 3.0);
    vec![
        Check {
            name: "sphere across a slot 1.2 r wide: contacts (both long edges)".into(),
            expected: 2.0,
            measured: w.contact_count() as f64,
            tolerance: 0.0,
            unit: "",
        },
        Check {
            name: "sphere across a slot: overlap on each edge, Hertz under m g / (2 cos θ)".into(),
            expected,
            measured,
            tolerance: 0.005,
            unit: "m",
        },
    ]
}

/// A closed floor at z = 0 that translates with `m` from t = 0.
pub fn moving_floor(m: Translation) -> Wall {
    Wall {
        translation: Some(m),
        pose: None,
        removal: None,
        ..floor(None)
    }
}

/// A translating wall (`Translation`) against what its motion implies:
/// - a sphere at rest on a floor that starts moving along x at V (a belt) slides until
///   it rolls, at t = 2V/(7 μ g), and then moves at 2V/7 (the sliding-to-rolling
///   result seen from the belt: the surface velocity of a translating wall);
/// - a sphere dropped on a floor rising at V rebounds, relative to the floor, with the
///   restitution of the same impact on a floor at rest (the sphere is taken into the
///   wall's place: the contact is Galilean);
/// - a sphere on a floor vibrating vertically, z = A sin ωt with Γ = A ω²/g = 2, leaves
///   it when the floor's acceleration reaches −g: at ωt = arcsin(1/Γ) = π/6 (for a rigid
///   contact; the Hertz contact's own delay is below 1 % at 5 Hz).
pub fn moving_wall_checks() -> Vec<Check> {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let rest = paper_rest_overlap();
    // The belt.
    let (mu, belt) = (0.5, 0.5);
    let dt = 2e-6;
    let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - rest));
    let moving = Translation::Linear {
        velocity: [belt, 0.0, 0.0],
        start: 0.0,
        stop: f64::INFINITY,
    };
    let mut w = world(
        paper_config(dt, 0.5, mu, vec![moving_floor(moving)], G, belt),
        &[p],
    );
    let t_roll = 2.0 * belt / (7.0 * mu * G);
    let slip = |w: &World| w.velocity(0).x - r * w.angular_velocity(0).y - belt;
    let (mut t_stop, mut prev) = (None, slip(&w));
    while w.time() < 1.5 * t_roll {
        w.step().expect("a sphere on a belt is stable");
        let s = slip(&w);
        if t_stop.is_none() && s >= -0.001 * belt {
            t_stop = Some(w.time() - dt * (s + 0.001 * belt) / (s - prev));
        }
        prev = s;
    }
    let belt_speed = w.velocity(0).x;
    // The rising floor, against a floor at rest (no gravity, no friction).
    let (e, v0, rise) = (0.9, 0.5, 0.2);
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, v0 + rise);
    let dt = th / 500.0;
    let impact = |wall: Wall, approach: f64| {
        let p = ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -approach),
            ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, 1.01 * r))
        };
        let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, v0 + rise), &[p]);
        through_one_contact(&mut w, 200_000, "impact is stable");
        w.velocity(0).z
    };
    let rising = Translation::Linear {
        velocity: [0.0, 0.0, rise],
        start: 0.0,
        stop: f64::INFINITY,
    };
    let rebound = (impact(moving_floor(rising), v0) - rise) / (v0 + rise);
    let at_rest = impact(floor(None), v0 + rise) / (v0 + rise);
    // The vibrated floor: Γ = 2 at 5 Hz (A = 19.9 mm); the sphere starts with the
    // floor's velocity. A Hertz contact is soft as its force vanishes (its period grows
    // as F^(-1/6)), so the sphere leaves some 70 µs after a rigid one would: 1.6 % of
    // the phase at 20 Hz, 0.5 % at 5 Hz.
    let (f, gamma) = (5.0, 2.0);
    let omega = 2.0 * PI * f;
    let amplitude = gamma * G / (omega * omega);
    let dt = 1e-6;
    let p = ParticleInit {
        velocity: DVec3::new(0.0, 0.0, amplitude * omega),
        ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - rest))
    };
    let shaking = Translation::Vibration {
        amplitude,
        frequency: f,
        direction: [0.0, 0.0, 1.0],
        start: 0.0,
        stop: f64::INFINITY,
    };
    // Elastic (e = 1): with damping the law's force stays attractive for a while as
    // the floor drops away (the paper's law does not clip it), so the contact would
    // outlast the lift-off of a rigid contact that the analytic phase describes.
    let mut w = world(
        paper_config(dt, 1.0, 0.0, vec![moving_floor(shaking)], G, 1.0),
        &[p],
    );
    let mut lift = f64::NAN;
    while w.time() < 0.5 / f {
        w.step().expect("a sphere on a vibrated floor is stable");
        if w.contact_count() == 0 {
            lift = w.time();
            break;
        }
    }
    vec![
        Check {
            name: "floor moving at V = 0.5 m/s under a sphere at rest: time slip ends, 2V/(7 μ g)"
                .into(),
            expected: t_roll,
            measured: t_stop.unwrap_or(f64::NAN),
            tolerance: 0.01,
            unit: "s",
        },
        Check {
            name: "floor moving at V under a sphere at rest: final speed 2V/7".into(),
            expected: 2.0 / 7.0 * belt,
            measured: belt_speed,
            tolerance: 0.01,
            unit: "m/s",
        },
        Check {
            name: "floor rising at 0.2 m/s: restitution relative to the floor".into(),
            expected: e,
            measured: rebound,
            tolerance: 0.01,
            unit: "",
        },
        Check {
            name: "floor rising: restitution against the same impact on a floor at rest".into(),
            expected: at_rest,
            measured: rebound,
            tolerance: 0.002,
            unit: "",
        },
        Check {
            name: "floor vibrated at Γ = 2 (5 Hz): a resting sphere lifts off at ωt = π/6".into(),
            expected: PI / 6.0 / omega,
            measured: lift,
            tolerance: 0.01,
            unit: "s",
        },
    ]
}

/// Walls turning about a line of their own (`silodem_core::Pose`):
/// - the turning floor with a sphere at rest on it (μ = 0.5), and the same floor as a
///   mesh, both stood on an oblique axis through a point off the origin with gravity along
///   the axis: the sphere is dragged round in the floor's frame as on the floor about z,
///   step by step (velocities turned into the floor's frame);
/// - a paddle (a 40 mm square of 50 triangles, from 5 mm to 45 mm off its shaft) turning
///   at 2 Hz about a horizontal shaft strikes a sphere at rest 25 mm along it (μ = 0, no
///   gravity): the sphere leaves at (1 + e) Ω d, d the contact point's distance from the
///   shaft and e the restitution of the same impact on a floor at rest, along the
///   paddle's normal at the strike.
pub fn pose_checks() -> Vec<Check> {
    use silodem_core::Pose;
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let rest = paper_rest_overlap();
    let dt = hertz_contact_time(m, r, PAPER_YOUNGS, 0.01) / 100.0;
    let axis = {
        let a = DVec3::new(0.3, -0.5, 0.8);
        (a / a.length()).to_array()
    };
    let point = [0.1, -0.05, 0.2];
    let pose = Pose::new(point, axis);
    let at = DVec3::new(0.03, 0.0, r - rest);
    let (n, side) = (20, 0.1);
    let disc = || WallShape::Mesh(Mesh::new(&mesh_square(n, side, glam::DMat3::IDENTITY)));
    let turning = |shape: WallShape, posed: bool| {
        let wall = Wall {
            pose: posed.then_some(pose),
            ..Wall::turning(shape, Some(FrequencySchedule::Constant(1.0)))
        };
        let mut c = paper_config(dt, 0.3, 0.5, vec![wall], G, 0.2);
        let x = if posed {
            c.gravity = pose.vector(c.gravity);
            pose.world(at)
        } else {
            at
        };
        world(c, &[ParticleInit::at_rest(0, r, x)])
    };
    let mut out = Vec::new();
    for (what, shape) in [
        ("the turning floor", floor(None).shape),
        ("the turning 800-triangle mesh floor", disc()),
    ] {
        let mut upright = turning(shape.clone(), false);
        let mut oblique = turning(shape, true);
        let builds = oblique.neighbour_builds();
        let mut worst = 0.0f64;
        for k in 0..(0.1 / dt).round() as u64 {
            upright.step().expect("the upright floor is stable");
            oblique.step().expect("the oblique floor is stable");
            if k > 1000 {
                let (a, b) = (pose.local_vector(oblique.velocity(0)), upright.velocity(0));
                worst = crate::maths::max(worst, (a - b).length() / b.length());
            }
        }
        out.push(Check {
            name: format!(
                "sphere at rest on {what} at 1 Hz about the axis (0.3, −0.5, 0.8)/|·| through (0.1, −0.05, 0.2) m, gravity along it, 0.1 s ({} list rebuilds): largest |v − v_upright| / |v_upright| in the floor's frame after the first 1000 steps",
                oblique.neighbour_builds() - builds
            ),
            expected: 0.0,
            measured: worst,
            tolerance: 1e-6,
            unit: "",
        });
    }
    // The paddle: the square turned upright into the plane y = 0 of its own frame and
    // moved out along x; the shaft is the own z axis, the world's x through z = 0.1 m.
    let (e, f, d) = (0.9, 2.0, 0.025);
    let omega = 2.0 * PI * f;
    let v_w = omega * d;
    let th = hertz_contact_time(m, r, PAPER_YOUNGS, v_w);
    let dt = th / 500.0;
    let upright = glam::DMat3::from_rotation_x(0.5 * PI);
    let paddle: Vec<[[f64; 3]; 3]> = mesh_square(5, 0.04, upright)
        .into_iter()
        .map(|t| t.map(|c| [c[0] + d, 0.0, c[2]]))
        .collect();
    let shaft = Pose::new([0.0, 0.0, 0.1], [1.0, 0.0, 0.0]);
    let wall = Wall {
        pose: Some(shaft),
        ..Wall::turning(
            WallShape::Mesh(Mesh::new(&paddle)),
            Some(FrequencySchedule::Constant(f)),
        )
    };
    let p = ParticleInit::at_rest(0, r, shaft.world(DVec3::new(d, 1.2 * r, 0.0)));
    let mut w = world(paper_config(dt, e, 0.0, vec![wall], 0.0, 2.0 * v_w), &[p]);
    through_one_contact(&mut w, 2_000_000, "the paddle's strike is stable");
    let v = w.velocity(0);
    // The paddle meets the sphere (1.2 r off its face, d along it) when it has turned
    // by φ with d sin φ + r = 1.2 r cos φ: the contact point is then √(ρ² − r²) along
    // the paddle (ρ the centre's distance from the shaft), the normal (−sin φ, cos φ).
    let rho = (d * d + 1.44 * r * r).sqrt();
    let phi = libm::atan2(1.2 * r, d) - libm::asin(r / rho);
    let d_c = (rho * rho - r * r).sqrt();
    let normal = shaft.vector(DVec3::new(-libm::sin(phi), libm::cos(phi), 0.0));
    let floor_e = {
        let p = ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -v_w),
            ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, 1.01 * r))
        };
        let mut w = world(
            paper_config(dt, e, 0.0, vec![floor(None)], 0.0, 2.0 * v_w),
            &[p],
        );
        through_one_contact(&mut w, 200_000, "impact is stable");
        w.velocity(0).z / v_w
    };
    out.push(Check {
        name: format!(
            "paddle of 50 triangles turning at {f} Hz about a horizontal shaft strikes a sphere at rest {:.2} mm along it (e_n = 0.9): speed after, (1 + e) Ω d with e = {floor_e:.4} from the floor at rest",
            d_c * 1e3
        ),
        expected: (1.0 + floor_e) * omega * d_c,
        measured: v.length(),
        tolerance: 5e-4,
        unit: "m/s",
    });
    out.push(Check {
        name: "… direction after: along the paddle's normal at the strike, cos(v, n)".into(),
        expected: 1.0,
        measured: v.dot(normal) / v.length(),
        tolerance: 1e-5,
        unit: "",
    });
    out
}

/// k_n of the linear-law checks, N/m: a paper sphere's contact at 1 m/s overlaps by 3 % of
/// its radius.
pub const HOOKE_STIFFNESS: f64 = 2e4;

/// The linear spring–dashpot of the checks: k_n [`HOOKE_STIFFNESS`], k_t = 2/7 k_n.
pub fn hooke_law() -> ContactLaw {
    ContactLaw {
        normal: NormalModel::Hooke {
            stiffness: HOOKE_STIFFNESS,
            tangential_ratio: 2.0 / 7.0,
        },
        ..ContactLaw::default()
    }
}

/// The linear spring–dashpot (Hooke) against its closed forms: two of the paper's spheres
/// head-on and one dropped on the floor rebound at e_n for every impact speed (the
/// oscillator m_r ẍ + γ ẋ + k x = 0 with γ = −2β √(k m_r) returns at e_n v), in contact for
/// π √(m_r/k)/√(1 − β²), within 0.1 % at 4000 steps a contact; a sliding sphere rolls at
/// 5/7 v₀ after 2 v₀/(7 μ g), as under Hertz (the tangential spring k_t = 2/7 k_n).
pub fn hooke_checks() -> Vec<Check> {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let mut out = Vec::new();
    for e in [0.3, 0.6, 0.9, 1.0] {
        let t_pair = hooke_contact_time(0.5 * m, HOOKE_STIFFNESS, e);
        for v in [0.1, 1.0, 5.0] {
            let dt = t_pair / 4000.0;
            let config = Config {
                law: hooke_law(),
                ..paper_config(dt, e, 0.5, vec![], 0.0, v)
            };
            let c = head_on_in(config, v, 4000.0).expect("validation scene is valid");
            out.push(Check {
                name: format!("Hooke head-on, v = {v} m/s, e_n = {e}: restitution"),
                expected: e,
                measured: c.restitution,
                tolerance: 1e-3,
                unit: "",
            });
            out.push(Check {
                name: "… contact time π √(m_r/k)/√(1 − β²)".into(),
                expected: t_pair,
                measured: c.duration,
                tolerance: 1e-3,
                unit: "s",
            });
        }
        // On the floor: m_r = m.
        let (v, t_wall) = (0.5, hooke_contact_time(m, HOOKE_STIFFNESS, e));
        let dt = t_wall / 4000.0;
        let p = ParticleInit {
            velocity: DVec3::new(0.0, 0.0, -v),
            ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, 1.01 * r))
        };
        let config = Config {
            law: hooke_law(),
            ..paper_config(dt, e, 0.5, vec![floor(None)], 0.0, v)
        };
        let mut w = world(config, &[p]);
        let (duration, _) = through_overlap(&mut w, |w| r - w.position(0).z, 100_000);
        out.push(Check {
            name: format!("Hooke drop on the floor, v = {v} m/s, e_n = {e}: restitution"),
            expected: e,
            measured: w.velocity(0).z / v,
            tolerance: 1e-3,
            unit: "",
        });
        out.push(Check {
            name: "… contact time π √(m/k)/√(1 − β²)".into(),
            expected: t_wall,
            measured: duration,
            tolerance: 1e-3,
            unit: "s",
        });
    }
    // Sliding to rolling: set down at the linear law's resting overlap m g / k.
    let dt = hooke_contact_time(m, HOOKE_STIFFNESS, 0.5) / 200.0;
    out.extend(sliding_to_rolling_under(
        hooke_law(),
        m * G / HOOKE_STIFFNESS,
        dt,
        " (Hooke)",
    ));
    out
}

/// The tangential slot against its closed form: one of the paper's spheres resting on the
/// floor (μ = 0.5, e_n = 0.5, at its rest overlap δ₀) pushed along x at v₀ = 2e-4 m/s sticks,
/// and its contact point's slip u (the velocity v_c = v_x − r ω_y) oscillates as
/// (m/3.5) ü + γ_t u̇ + k_t u = 0 (a tangential force F moves the contact point at
/// F (1/m + r²/I) = 3.5 F/m): v_c changes sign every π/ω_d, ω_d = ω₀ √(1 − ζ²),
/// ω₀ = √(3.5 k_t/m), ζ = 3.5 γ_t/(2 m ω₀), and after one period v_c(T_d) = v₀ e^{−ζ ω₀ T_d}.
/// For each spring: Mindlin's under Hertz (the seed's, k_t = 8 G √(r δ₀)) and under Hooke
/// (δ₀ = m g/k_n), the linear one under Hooke (2/7 k_n) and under Hertz (k_t = 5e3 and
/// 2e4 N/m); γ_t = √(4G/Y) γ_n, except Hooke's own √(k_t/k_n) γ_n. The step is 2e-7 s,
/// about 2000 a period: the damping reads a velocity half a step old, which shortens the
/// period and speeds the decay in proportion to dt (at 1e-6 s, by 0.15 % and 2 %).
pub fn tangential_checks() -> Vec<Check> {
    let (r, m, e, mu) = (PAPER_RADIUS, paper_mass(), 0.5, 0.5);
    let beta = silodem_core::contact::damping_beta(e);
    let mindlin_damping = (4.0 * PAPER_SHEAR / PAPER_YOUNGS).sqrt();
    let hertz_rest = paper_rest_overlap();
    let hertz_gn = silodem_core::contact::hertz_damping_factor(e)
        * (2.0 * PAPER_YOUNGS * (r * hertz_rest).sqrt() * m).sqrt();
    let hooke_rest = m * G / HOOKE_STIFFNESS;
    let hooke_gn = -2.0 * beta * (HOOKE_STIFFNESS * m).sqrt();
    let mindlin = |rest: f64| 8.0 * PAPER_SHEAR * (r * rest).sqrt();
    let ratio = 2.0 / 7.0;
    let hertz_linear = |stiffness: f64| {
        (
            format!("Hertz + linear k_t = {stiffness:e} N/m"),
            ContactLaw {
                tangential: TangentialModel::Linear { stiffness },
                ..ContactLaw::default()
            },
            hertz_rest,
            stiffness,
            mindlin_damping * hertz_gn,
        )
    };
    // (name, law, δ₀, k_t, γ_t)
    let cases = [
        (
            "Hertz + Mindlin".to_string(),
            ContactLaw::default(),
            hertz_rest,
            mindlin(hertz_rest),
            mindlin_damping * hertz_gn,
        ),
        hertz_linear(5e3),
        hertz_linear(2e4),
        (
            "Hooke + linear (2/7 k_n)".to_string(),
            hooke_law(),
            hooke_rest,
            ratio * HOOKE_STIFFNESS,
            ratio.sqrt() * hooke_gn,
        ),
        (
            "Hooke + Mindlin".to_string(),
            ContactLaw {
                tangential: TangentialModel::Mindlin,
                ..hooke_law()
            },
            hooke_rest,
            mindlin(hooke_rest),
            mindlin_damping * hooke_gn,
        ),
    ];
    let v0 = 2e-4;
    let mut out = Vec::new();
    for (name, law, rest, kt, gt) in cases {
        let w0 = (3.5 * kt / m).sqrt();
        let zeta = 3.5 * gt / (2.0 * m * w0);
        let wd = w0 * (1.0 - zeta * zeta).sqrt();
        let period = 2.0 * PI / wd;
        let p = ParticleInit {
            velocity: DVec3::new(v0, 0.0, 0.0),
            ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - rest))
        };
        let config = Config {
            law,
            ..paper_config(2e-7, e, mu, vec![floor(None)], G, 0.5)
        };
        let mut w = world(config, &[p]);
        let slip = |w: &World| w.velocity(0).x - r * w.angular_velocity(0).y;
        // The times v_c changes sign, and v_c at t = T_d (between the steps around it).
        let (mut crossings, mut at_period) = (Vec::new(), f64::NAN);
        let mut prev = (w.time(), slip(&w));
        while w.time() < 1.5 * period {
            w.step().expect("the sticking sphere is stable");
            let now = (w.time(), slip(&w));
            if (now.1 < 0.0) != (prev.1 < 0.0) {
                crossings.push(prev.0 + prev.1 / (prev.1 - now.1) * (now.0 - prev.0));
            }
            if prev.0 < period && now.0 >= period {
                at_period = prev.1 + (now.1 - prev.1) * (period - prev.0) / (now.0 - prev.0);
            }
            prev = now;
        }
        let measured = if crossings.len() >= 3 {
            crossings[2] - crossings[0]
        } else {
            f64::NAN
        };
        out.push(Check {
            name: format!(
                "tangential spring, {name} (k_t = {kt:.4e} N/m): a sphere on the floor pushed at 2e-4 m/s sticks, its slip reverses every π/ω_d (one period 2π/ω_d)"
            ),
            expected: period,
            measured,
            tolerance: 0.001,
            unit: "s",
        });
        out.push(Check {
            name: "… and decays to e^{−ζ ω₀ T_d} of v₀ in it".into(),
            expected: libm::exp(-zeta * w0 * period),
            measured: at_period / v0,
            tolerance: 0.01,
            unit: "",
        });
    }
    out
}

/// The rolling couple of the checks: constant directional torque with μ_r `friction`.
pub fn cdt_law(friction: f64) -> ContactLaw {
    ContactLaw {
        rolling: RollingModel::Cdt { friction },
        ..ContactLaw::default()
    }
}

/// Rolling resistance (CDT) against its closed forms: a sphere launched rolling (v₀ =
/// 0.5 m/s, ω₀ = v₀/r, μ = 0.5) on the floor under the couple μ_r m g r decelerates at
/// (5/7) μ_r g and stops after 7 v₀²/(10 μ_r g), at t = 7 v₀/(5 μ_r g), for μ_r = 0.1 and
/// 0.3; between particles the couple is a pure one: 300 spinning spheres colliding without
/// friction keep their summed integer angular momentum exactly, step after step, while
/// the couples take their spin.
pub fn rolling_checks() -> Vec<Check> {
    let mut out = Vec::new();
    for mu_r in [0.1, 0.3] {
        out.extend(rolls_to_a_stop(cdt_law(mu_r), mu_r, "CDT"));
    }
    out.extend(pure_couples(cdt_law(0.3), "CDT"));
    out
}

/// Pure couples between particles under the rolling model of `law` (`name` in the
/// checks): 300 spinning spheres colliding without friction keep their summed integer
/// angular momentum exactly, step after step, while the couples take their spin.
fn pure_couples(law: ContactLaw, name: &str) -> Vec<Check> {
    let r = PAPER_RADIUS;
    let mut out = Vec::new();
    // Pure couples between particles: no friction, so no other torque; one size, one
    // species, so that the integer angular momenta share one unit.
    let particles = colliding_gas(r);
    let dt = paper_pair_hertz_time(5.0) / 50.0;
    let config = Config {
        law,
        ..paper_config(dt, 0.6, 0.0, vec![], 0.0, 5.0)
    };
    let mut w = world(config, &particles);
    let (s0, spin0) = (w.spin_fixed(), spin_speed(&w));
    let (steps, mut bad) = (20_000, 0);
    for _ in 0..steps {
        w.step().expect("colliding gas is stable");
        bad += (w.spin_fixed() != s0) as u64;
    }
    out.push(Check {
        name: format!(
            "{name} between 300 spinning spheres (μ = 0, μ_r = 0.3), {steps} steps: steps with Σ I ω ≠ Σ I ω₀ (integer)"
        ),
        expected: 0.0,
        measured: bad as f64,
        tolerance: 0.0,
        unit: "steps",
    });
    out.push(Check {
        name: "… while the couples take the spins: Σ |ω| after / before, below 0.9".into(),
        expected: 0.0,
        measured: spin_speed(&w) / spin0,
        tolerance: 0.9,
        unit: "",
    });
    out
}

/// A sphere launched rolling (v₀ = 0.5 m/s, ω₀ = v₀/r, μ = 0.5) on the floor under the
/// rolling model of `law` with μ_r = `mu_r` (`name` in the checks): at the couple
/// μ_r m g r it decelerates at (5/7) μ_r g and stops after 7 v₀²/(10 μ_r g), at
/// t = 7 v₀/(5 μ_r g).
fn rolls_to_a_stop(law: ContactLaw, mu_r: f64, name: &str) -> Vec<Check> {
    let (r, v0) = (PAPER_RADIUS, 0.5);
    let delta = paper_rest_overlap();
    let dt = 2e-6;
    let p = ParticleInit {
        velocity: DVec3::new(v0, 0.0, 0.0),
        angular_velocity: DVec3::new(0.0, v0 / r, 0.0),
        ..ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - delta))
    };
    let config = Config {
        law,
        ..paper_config(dt, 0.5, 0.5, vec![floor(None)], G, v0)
    };
    let mut w = world(config, &[p]);
    let t_stop = 7.0 * v0 / (5.0 * mu_r * G);
    let mut prev = (w.time(), w.velocity(0).x, w.position(0).x);
    let mut stop = None;
    while w.time() < 1.5 * t_stop {
        w.step().expect("rolling sphere is stable");
        let (t, v, x) = (w.time(), w.velocity(0).x, w.position(0).x);
        if v <= 0.0 {
            // Where v crossed zero within the step.
            let f = prev.1 / (prev.1 - v);
            stop = Some((prev.0 + f * (t - prev.0), prev.2 + f * (x - prev.2)));
            break;
        }
        prev = (t, v, x);
    }
    let (t, x) = stop.unwrap_or((f64::NAN, f64::NAN));
    vec![
        Check {
            name: format!(
                "{name} rolling resistance μ_r = {mu_r}: a sphere rolling at 0.5 m/s stops after 7 v₀²/(10 μ_r g)"
            ),
            expected: 7.0 * v0 * v0 / (10.0 * mu_r * G),
            measured: x,
            tolerance: 0.005,
            unit: "m",
        },
        Check {
            name: "… at t = 7 v₀/(5 μ_r g)".into(),
            expected: t_stop,
            measured: t,
            tolerance: 0.005,
            unit: "s",
        },
    ]
}

/// The contact law of the checks with EPSD2 rolling resistance μ_r = `friction`.
pub fn epsd2_law(friction: f64) -> ContactLaw {
    ContactLaw {
        rolling: RollingModel::Epsd2 { friction },
        ..ContactLaw::default()
    }
}

/// Rolling resistance (EPSD2) against its closed forms, with the paper's spheres on the
/// floor (μ = 0.5, e = 0.5):
/// - a sphere launched rolling stops where CDT's does (the spring is at its limit
///   μ_r F_n r while it rolls), for μ_r = 0.3;
/// - on an incline (gravity tilted by θ), a sphere set down at rest stays at rest below
///   the rolling-friction angle, tan θ = 0.8 μ_r (its centre moves less than 1 µm in
///   0.3 s, and the held torque averages the weight's moment m g sin θ r), and rolls
///   above it, tan θ = 1.25 μ_r, at a = (5/7) g (sin θ − μ_r cos θ);
/// - the torque–rotation loop: a sphere at rest on a floor vibrating along x at Γ = 0.3
///   (10 Hz) turns against the spring back and forth; the held torque M against the
///   sphere's rotation θ = ∫ω dt rises at k_r = k_t r² (k_t = 8 G √(r δ₀) at the rest
///   overlap δ₀) between the reversals and is held at ±μ_r m g r.
pub fn epsd2_checks() -> Vec<Check> {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let mu_r = 0.3;
    let mut out = rolls_to_a_stop(epsd2_law(mu_r), mu_r, "EPSD2");
    let dt = 2e-6;
    let on_incline = |tan: f64, seconds: f64| {
        let theta = libm::atan(tan);
        let (sin, cos) = libm::sincos(theta);
        // At rest at the overlap of the normal weight m g cos θ.
        let delta = paper_rest_overlap() * libm::pow(cos, 2.0 / 3.0);
        let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - delta));
        let config = Config {
            law: epsd2_law(mu_r),
            gravity: DVec3::new(G * sin, 0.0, -G * cos),
            ..paper_config(dt, 0.5, 0.5, vec![floor(None)], G, 1.0)
        };
        let mut w = world(config, &[p]);
        let x0 = w.position(0).x;
        let (mut moved, mut held, mut held_steps) = (0.0f64, 0.0, 0u64);
        let mut speeds = Vec::new();
        while w.time() < seconds {
            w.step().expect("sphere on an incline is stable");
            moved = crate::maths::max(moved, (w.position(0).x - x0).abs());
            if w.time() > seconds - 0.1 {
                if let Some(s) = w.springs(0).first() {
                    held += s.roll.y;
                    held_steps += 1;
                }
            }
            speeds.push((w.time(), w.velocity(0).x));
        }
        (sin, cos, moved, held / held_steps.max(1) as f64, speeds)
    };
    let (sin, _, moved, held, _) = on_incline(0.8 * mu_r, 0.3);
    out.push(Check {
        name: format!(
            "EPSD2 μ_r = {mu_r} on an incline at tan θ = 0.8 μ_r: the sphere's largest displacement in 0.3 s"
        ),
        expected: 0.0,
        measured: moved,
        tolerance: 1e-6,
        unit: "m",
    });
    out.push(Check {
        name: "… the torque held over the last 0.1 s: the weight's moment m g sin θ r".into(),
        expected: m * G * sin * r,
        measured: held,
        tolerance: 0.01,
        unit: "N·m",
    });
    let (sin, cos, _, _, speeds) = on_incline(1.25 * mu_r, 0.25);
    // The acceleration between 0.05 s and 0.25 s (after the spring has reached its limit).
    let at = |t: f64| {
        speeds
            .iter()
            .find(|(time, _)| *time >= t)
            .copied()
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let ((t1, v1), (t2, v2)) = (at(0.05), at(0.25 - dt));
    out.push(Check {
        name: format!(
            "EPSD2 μ_r = {mu_r} on an incline at tan θ = 1.25 μ_r: the sphere rolls down at (5/7) g (sin θ − μ_r cos θ)"
        ),
        expected: 5.0 / 7.0 * G * (sin - mu_r * cos),
        measured: (v2 - v1) / (t2 - t1),
        tolerance: 0.005,
        unit: "m/s²",
    });
    out.extend(epsd2_loop());
    out.extend(pure_couples(epsd2_law(mu_r), "EPSD2"));
    out
}

/// The torque–rotation loop of [`epsd2_checks`]: a sphere at rest on a floor vibrating
/// along x, its held torque against its rotation.
fn epsd2_loop() -> Vec<Check> {
    let (r, m) = (PAPER_RADIUS, paper_mass());
    let (mu_r, f, gamma) = (0.1, 10.0, 0.3);
    let omega = 2.0 * PI * f;
    let delta = paper_rest_overlap();
    let dt = 2e-6;
    let shaking = Translation::Vibration {
        amplitude: gamma * G / (omega * omega),
        frequency: f,
        direction: [1.0, 0.0, 0.0],
        start: 0.0,
        stop: f64::INFINITY,
    };
    let p = ParticleInit::at_rest(0, r, DVec3::new(0.0, 0.0, r - delta));
    let config = Config {
        law: epsd2_law(mu_r),
        ..paper_config(dt, 0.5, 0.5, vec![moving_floor(shaking)], G, 1.0)
    };
    let mut w = world(config, &[p]);
    let limit = mu_r * m * G * r;
    let mut prev_m = 0.0f64;
    let (mut top, mut bottom) = (0.0f64, 0.0f64);
    // Least squares through the origin of the torque's increments on its rotation's, in
    // the steps where the spring is off its limit.
    let (mut sxy, mut sxx) = (0.0f64, 0.0f64);
    let mut omega_prev = w.angular_velocity(0).y;
    while w.time() < 0.3 {
        w.step().expect("sphere on a vibrating floor is stable");
        let omega_now = w.angular_velocity(0).y;
        let d_theta = 0.5 * (omega_prev + omega_now) * dt;
        omega_prev = omega_now;
        let m_now = w.springs(0).first().map_or(0.0, |s| s.roll.y);
        if m_now.abs() < 0.95 * limit && prev_m.abs() < 0.95 * limit {
            let d_m = m_now - prev_m;
            sxy += d_m * d_theta;
            sxx += d_theta * d_theta;
        }
        top = crate::maths::max(top, m_now);
        bottom = crate::maths::min(bottom, m_now);
        prev_m = m_now;
    }
    let k_r = 8.0 * (PAPER_YOUNGS / 30.0) * (r * delta).sqrt() * r * r;
    vec![
        Check {
            name: format!(
                "EPSD2 μ_r = {mu_r} torque–rotation loop (a sphere on a floor vibrating along x, Γ = {gamma}, {f} Hz): dM/dθ off the limit, k_t r²"
            ),
            expected: k_r,
            measured: sxy / sxx,
            tolerance: 0.01,
            unit: "N·m/rad",
        },
        Check {
            name: "… the largest torque: μ_r m g r".into(),
            expected: limit,
            measured: top,
            tolerance: 0.005,
            unit: "N·m",
        },
        Check {
            name: "… the most negative: −μ_r m g r".into(),
            expected: -limit,
            measured: bottom,
            tolerance: 0.005,
            unit: "N·m",
        },
    ]
}

/// The SJKR cohesion energy density of the checks, J/m³: the paper's spheres (Y = 3 GPa)
/// then hold to a wall with 19 mN and to each other with 4.8 mN, about 7 and 2 times
/// their weight.
pub const SJKR_ENERGY_DENSITY: f64 = 1e7;

/// The contact law of the checks with SJKR cohesion of energy density `energy_density`.
pub fn sjkr_law(energy_density: f64) -> ContactLaw {
    ContactLaw {
        cohesion: CohesionModel::Sjkr { energy_density },
        ..ContactLaw::default()
    }
}

/// The tension k_c A(δ) − 4/3 Y √R_e δ^{3/2} of a Hertz + SJKR contact at overlap δ
/// (positive: it pulls the surfaces together), N: `wall` for a sphere of the paper's
/// radius on a wall, else for two of them.
pub fn sjkr_tension(energy_density: f64, wall: bool, delta: f64) -> f64 {
    // The intersection circle's area written out for this geometry (not the kernel's
    // general functions): a² = 2rδ − δ² on a wall, rδ − δ²/4 between equal spheres.
    let r = PAPER_RADIUS;
    let (a2, r_eff) = if wall {
        (2.0 * r * delta - delta * delta, r)
    } else {
        (r * delta - 0.25 * delta * delta, 0.5 * r)
    };
    energy_density * PI * a2 - 4.0 / 3.0 * PAPER_YOUNGS * (r_eff * delta).sqrt() * delta
}

/// The pull-off force of a Hertz + SJKR contact, the largest [`sjkr_tension`] over δ, and
/// the overlap at which the tension is zero again past it (where a contact left alone
/// rests), (N, m). The tension is concave in δ on (0, R) (A is, and −δ^{3/2}): the
/// kernel's search [`concave_peak_and_zero`] over this tension, written out here.
pub fn sjkr_pull_off(energy_density: f64, wall: bool) -> (f64, f64) {
    let t = |d: f64| sjkr_tension(energy_density, wall, d);
    let (peak, rest) = concave_peak_and_zero(t, PAPER_RADIUS);
    (t(peak), rest)
}

/// SJKR cohesion against its closed form, pulled apart: the paper's spheres (μ = 0.5,
/// e_n = 0.9, no gravity) stacked between a floor and a ceiling, each contact at rest at
/// the overlap where its tension is zero, the ceiling then drawn up at 10 µm/s. The
/// chain carries one tension, which grows until its weakest contact gives: for one
/// sphere a wall contact, for two the pair (four times weaker). The largest tension
/// measured on that contact is the analytic pull-off force (golden section of
/// k_c A(δ) − 4/3 Y √R_e δ^{3/2}; A = π δ (2R − δ) on a wall, π/4 δ (2R − δ)²(4R − δ)/d²
/// for the pair), and nothing holds after it.
pub fn cohesion_checks() -> Vec<Check> {
    let k_c = SJKR_ENERGY_DENSITY;
    let (r, dt, pull) = (PAPER_RADIUS, 2e-6, 1e-5);
    let (f_wall, rest_wall) = sjkr_pull_off(k_c, true);
    let (f_pair, rest_pair) = sjkr_pull_off(k_c, false);
    let mut out = Vec::new();
    for spheres in [1usize, 2] {
        let mut z = r - rest_wall;
        let mut particles = Vec::new();
        for k in 0..spheres {
            if k > 0 {
                z += 2.0 * r - rest_pair;
            }
            particles.push(ParticleInit::at_rest(k as u32, r, DVec3::new(0.0, 0.0, z)));
        }
        let ceiling = Wall {
            translation: Some(Translation::Linear {
                velocity: [0.0, 0.0, pull],
                start: 0.0,
                stop: f64::INFINITY,
            }),
            ..Wall::fixed(WallShape::Plane(Plane {
                point: [0.0, 0.0, z + r - rest_wall],
                normal: [0.0, 0.0, -1.0],
            }))
        };
        let floor = Wall::fixed(WallShape::Plane(Plane {
            point: [0.0, 0.0, 0.0],
            normal: [0.0, 0.0, 1.0],
        }));
        let config = Config {
            law: sjkr_law(k_c),
            ..paper_config(dt, 0.9, 0.5, vec![floor, ceiling], 0.0, 0.01)
        };
        let mut w = world(config, &particles);
        w.record_contacts(true);
        // The chain's tension, read on the ceiling's contact (wall 1), until one of its
        // contacts has given.
        let ceiling = silodem_core::history::WALL_KEY + 1;
        let (mut largest, mut held) = (f64::NEG_INFINITY, true);
        // Each contact stretches from its rest to zero overlap, 0.7 µm (wall) or 0.4 µm
        // (pair), before it parts: at most 0.15 s of pulling.
        while w.time() < 0.5 {
            w.step().expect("the pulled chain is stable");
            let top = w.contact_records().iter().find(|c| c.j == ceiling);
            match top {
                // The tension pulls the top sphere up: +z.
                Some(c) if w.contact_count() == spheres + 1 => {
                    if c.force.z > largest {
                        largest = c.force.z;
                    }
                }
                _ => {
                    held = false;
                    break;
                }
            }
        }
        let (what, expected) = if spheres == 1 {
            ("a sphere on a wall", f_wall)
        } else {
            ("two spheres", f_pair)
        };
        out.push(Check {
            name: format!(
                "SJKR cohesion (k_c = {k_c:e} J/m³), {what} pulled apart at 10 µm/s: largest tension / analytic pull-off force"
            ),
            expected,
            measured: if held { f64::NAN } else { largest },
            tolerance: 0.005,
            unit: "N",
        });
    }
    out
}

/// Σ |ω| over the particles, rad/s.
fn spin_speed(w: &World) -> f64 {
    (0..w.len()).map(|k| w.angular_velocity(k).length()).sum()
}

/// Every validation, in the README's order.
pub fn all(energy_steps: u64) -> Vec<Check> {
    let mut out = collisions();
    out.push(static_overlap());
    out.extend(sliding_to_rolling());
    out.extend(hooke_checks());
    out.extend(tangential_checks());
    out.extend(rolling_checks());
    out.extend(epsd2_checks());
    out.extend(cohesion_checks());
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
    out.extend(plug_checks());
    let (contacts, _) = falls_through_hole();
    out.push(Check {
        name: "sphere through the middle of a D = 2.2 d orifice: contacts".into(),
        expected: 0.0,
        measured: contacts as f64,
        tolerance: 0.0,
        unit: "",
    });
    out.extend(hopper_checks());
    out.extend(slot_checks());
    out.extend(moving_wall_checks());
    out.extend(mesh_checks());
    out.extend(pose_checks());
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
