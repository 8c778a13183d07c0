//! The Plan refuses invalid setups with an error naming the field, the value and the
//! allowed range, and states what it models.

use glam::DVec3;
use silodem::validate::{floor, paper_config, paper_pair_hertz_time, PAPER_RADIUS};
use silodem_core::{
    BottomPlate, ContactModel, Cylinder, FrequencySchedule, Material, ParticleInit, Plan, Wall,
    WallShape, World,
};

fn one() -> Vec<ParticleInit> {
    vec![ParticleInit::at_rest(
        0,
        PAPER_RADIUS,
        DVec3::new(0.0, 0.0, 0.01),
    )]
}

fn silo(d: f64) -> Vec<Wall> {
    vec![
        Wall::fixed(WallShape::Cylinder(Cylinder { radius: 0.095 })),
        Wall::fixed(WallShape::Bottom(BottomPlate {
            height: 0.0,
            orifice_diameter: d,
            orifice_offset: [0.0, 0.0],
            plugged: false,
            plug_only: false,
        })),
    ]
}

fn err(config: silodem_core::Config, particles: &[ParticleInit]) -> String {
    match Plan::for_particles(config, particles) {
        Ok(_) => panic!("accepted an invalid setup"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn dt_above_the_bound_is_refused_with_a_safe_dt() {
    let c = paper_config(1e-4, 0.9, 0.5, vec![floor(None)], 9.81, 2.0);
    let msg = err(c, &one());
    assert!(msg.contains("invalid dt = 1e-4 s"), "{msg}");
    assert!(msg.contains("a safe choice is dt ="), "{msg}");
    // The safe dt it names is accepted.
    let safe: f64 = msg
        .split("a safe choice is dt = ")
        .nth(1)
        .unwrap()
        .trim_end_matches(" s")
        .parse()
        .unwrap();
    let c = paper_config(safe, 0.9, 0.5, vec![floor(None)], 9.81, 2.0);
    assert!(Plan::for_particles(c, &one()).is_ok());
}

#[test]
fn the_papers_dt_is_accepted() {
    let c = paper_config(
        1e-6,
        0.9,
        0.5,
        silo(0.02),
        9.81,
        (2.0f64 * 9.81 * 0.4).sqrt(),
    );
    let plan = Plan::for_particles(c, &one()).unwrap();
    assert!(plan.times.dt_max > 1e-6);
    assert!(plan.times.contact > 1e-5 && plan.times.contact < 1e-4);
    assert!(plan.models.tangential && plan.models.rotation && !plan.models.wall_velocity);
}

#[test]
fn restitution_outside_range() {
    for e in [0.0, -0.1, 1.01, f64::NAN] {
        let msg = err(paper_config(1e-6, e, 0.5, vec![], 0.0, 1.0), &one());
        assert!(msg.contains("contact.restitution"), "{msg}");
        assert!(msg.contains("0 < e_n <= 1"), "{msg}");
    }
}

#[test]
fn negative_or_nonfinite_friction() {
    for mu in [-0.1, f64::INFINITY] {
        let msg = err(paper_config(1e-6, 0.9, mu, vec![], 0.0, 1.0), &one());
        assert!(msg.contains("contact.friction"), "{msg}");
    }
}

#[test]
fn bad_radius() {
    for r in [0.0, -1e-3, f64::NAN] {
        let p = [ParticleInit::at_rest(3, r, DVec3::ZERO)];
        let msg = err(paper_config(1e-6, 0.9, 0.5, vec![], 0.0, 1.0), &p);
        assert!(msg.contains("particles[id=3].radius"), "{msg}");
    }
}

#[test]
fn orifice_wider_than_the_silo() {
    let msg = err(paper_config(1e-6, 0.9, 0.5, silo(0.19), 0.0, 1.0), &one());
    assert!(msg.contains("walls[1].orifice_diameter = 0.19"), "{msg}");
    assert!(msg.contains("D < 2 R_c"), "{msg}");
}

#[test]
fn nonfinite_inputs() {
    let mut c = paper_config(1e-6, 0.9, 0.5, vec![], 0.0, 1.0);
    c.gravity.z = f64::NAN;
    assert!(err(c, &one()).contains("gravity[2]"));
    let c = paper_config(f64::INFINITY, 0.9, 0.5, vec![], 0.0, 1.0);
    assert!(err(c, &one()).contains("invalid dt"));
    let mut c = paper_config(1e-6, 0.9, 0.5, vec![], 0.0, 1.0);
    c.materials[0].density = -1.0;
    assert!(err(c, &one()).contains("materials[0].density"));
    let mut c = paper_config(1e-6, 0.9, 0.5, silo(0.02), 0.0, 1.0);
    c.walls[1].rotation = Some(FrequencySchedule::Ramp {
        start: 1.0,
        end: 0.5,
        frequency: 1.0,
    });
    assert!(err(c, &one()).contains("walls[1].rotation.end"));
}

#[test]
fn particle_far_outside_the_lattice() {
    let c = paper_config(1e-6, 0.9, 0.5, vec![], 0.0, 1.0);
    let p = [ParticleInit::at_rest(
        0,
        PAPER_RADIUS,
        DVec3::new(5000.0, 0.0, 0.0),
    )];
    let plan = Plan::for_particles(c, &p).unwrap();
    let e = World::new(plan, &p).unwrap_err().to_string();
    assert!(e.contains("particles[id=0].position[0] = 5000"), "{e}");
}

#[test]
fn duplicate_ids_are_refused() {
    let c = paper_config(1e-6, 0.9, 0.5, vec![], 0.0, 1.0);
    let p = [
        ParticleInit::at_rest(4, PAPER_RADIUS, DVec3::ZERO),
        ParticleInit::at_rest(4, PAPER_RADIUS, DVec3::new(0.1, 0.0, 0.0)),
    ];
    let plan = Plan::for_particles(c, &p).unwrap();
    let e = World::new(plan, &p).unwrap_err().to_string();
    assert!(e.contains("particles.id = 4"), "{e}");
}

/// The paper's setup at step `dt` with two materials, glass (0) and steel (1), mixed as
/// LIGGGHTS mixes them.
fn glass_and_steel(dt: f64) -> silodem_core::Config {
    let mut c = paper_config(dt, 0.9, 0.5, vec![], 0.0, 1.0);
    c.materials = vec![
        Material {
            density: 2500.0,
            youngs_modulus: 1e9,
            poisson_ratio: 0.3,
        },
        Material {
            density: 7800.0,
            youngs_modulus: 2e11,
            poisson_ratio: 0.3,
        },
    ];
    c.contact = ContactModel::Mixed {
        restitution: vec![0.9, 0.8, 0.8, 0.7],
        friction: vec![0.5, 0.4, 0.4, 0.3],
        rolling_friction: vec![],
        cohesion: vec![],
    };
    c
}

#[test]
fn mixed_materials_follow_liggghts_mixing() {
    let mut c = glass_and_steel(1e-6);
    let plan = Plan::for_particles(c.clone(), &one()).unwrap();
    let y01 = 1.0 / (0.91 / 1e9 + 0.91 / 2e11);
    assert!((plan.laws[1].youngs - y01).abs() / y01 < 1e-12);
    assert_eq!(plan.laws[1].restitution, 0.8);
    assert_eq!(plan.laws[3].friction, 0.3);
    c.contact = ContactModel::Mixed {
        restitution: vec![0.9, 0.8, 0.7, 0.7],
        friction: vec![0.5, 0.4, 0.4, 0.3],
        rolling_friction: vec![],
        cohesion: vec![],
    };
    let msg = err(c, &one());
    assert!(msg.contains("contact.restitution[0][1]"), "{msg}");
}

#[test]
fn frictionless_plan_models_no_tangential_history() {
    let dt = paper_pair_hertz_time(1.0) / 50.0;
    let plan = Plan::for_particles(paper_config(dt, 0.9, 0.0, vec![], 0.0, 1.0), &one()).unwrap();
    assert!(!plan.models.tangential && !plan.models.rotation && !plan.models.orientation);
}

#[test]
fn a_particle_of_a_material_the_plan_was_not_made_for_is_refused() {
    // The plan sizes its step and momentum units for the materials present: steel in a
    // plan made for glass alone could need a finer step and a wider range.
    let c = glass_and_steel(2e-7);
    let plan = Plan::for_particles(c.clone(), &one()).unwrap();
    assert_eq!(plan.materials_present, vec![0]);
    let mut steel = ParticleInit::at_rest(1, PAPER_RADIUS, DVec3::new(0.0, 0.0, 0.05));
    steel.material = 1;
    let e = match World::new(plan, &[one()[0], steel]) {
        Ok(_) => panic!("a steel sphere was accepted by a plan made for glass"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("particles[id=1].material"), "{e}");
    assert!(e.contains("[0]"), "{e}");
    // Made for both, the plan accepts both (at this dt: 1e-6 s is too coarse for steel,
    // which the plan for glass alone could not have known).
    let both = [one()[0], steel];
    let plan = Plan::for_particles(c, &both).unwrap();
    assert_eq!(plan.materials_present, vec![0, 1]);
    World::new(plan, &both).unwrap();
}
