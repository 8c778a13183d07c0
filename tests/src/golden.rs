//! Golden-hash reference scenes (issue "Prove bitwise reproducibility").
//!
//! Each scene is built only from the public APIs of `silodem-core` and
//! `silodem::validate`; [`EXPECTED`] holds the [`World::state_hash`] the real kernel gave
//! at fixed step counts when the table was last blessed. `tests/tests/golden.rs` asserts
//! that every build (test profile, `dev-debug` at opt-level 0, `-C target-cpu=native`)
//! reproduces them, and `cargo run -p silodem-tests --example print_golden` prints the
//! current values in the table's own syntax for re-blessing after a deliberate physics
//! change (see `docs/reproducibility.md`).

use glam::DVec3;
use silodem::validate::{box_walls, paper_config, random_gas, silo_walls, PAPER_RADIUS};
use silodem_core::{
    BottomPlate, Config, Cylinder, FrequencySchedule, ParticleInit, Plan, Wall, WallShape, World,
};

/// Time step of every golden scene, s (below the plan's bound for these radii).
pub const DT: f64 = 1.5e-6;

/// A world from a setup and particles (panics on an invalid reference scene: a bug here).
pub fn build(config: Config, particles: &[ParticleInit]) -> World {
    let plan = Plan::for_particles(config, particles).expect("golden scene has a valid plan");
    World::new(plan, particles).expect("golden scene has valid particles")
}

/// (a) 100 spheres (radii 0.8–1 × 2.9 mm) in a closed 3.5 cm box of six planes, under
/// gravity, e_n = 0.6, μ = 0.4, random velocities up to 2 m/s.
pub fn collision_box_parts() -> (Config, Vec<ParticleInit>) {
    let side = 0.035;
    let particles = random_gas(100, 0.8 * PAPER_RADIUS, PAPER_RADIUS, side, 2.0, 21);
    let config = paper_config(DT, 0.6, 0.4, box_walls(side), 9.81, 3.0);
    (config, particles)
}

/// The silo of scene (b): cylinder R = 3 cm, bottom plate at z = 0 with an off-centre
/// orifice (D = 1.5 cm, centre 4 mm off the axis, open) spinning up linearly to 2 Hz
/// over 2 ms, μ = 0.5, e_n = 0.9, orientations tracked.
pub fn silo_config() -> Config {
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
    let mut c = paper_config(DT, 0.4, 0.5, walls, 9.81, 3.0);
    c.track_orientation = true;
    c
}

/// Scene (b)'s particles: a random gas in a 6 cm box around the axis, kept inside the
/// cylinder and below z = 2.5 cm, moving down at about 1.5 m/s (about 150 spheres for
/// the default `seed`).
pub fn silo_particles(seed: u64) -> Vec<ParticleInit> {
    let side = 0.06;
    random_gas(470, 0.8 * PAPER_RADIUS, PAPER_RADIUS, side, 0.5, seed)
        .into_iter()
        .map(|p| ParticleInit {
            position: p.position - DVec3::new(0.5 * side, 0.5 * side, 0.0),
            velocity: p.velocity - DVec3::new(0.0, 0.0, 0.5),
            angular_velocity: p.velocity * 20.0,
            ..p
        })
        .filter(|p| p.position.truncate().length() < 0.03 - p.radius && p.position.z < 0.025)
        .collect()
}

/// (b) the small silo: [`silo_config`] with [`silo_particles`]`(5)`.
pub fn small_silo_parts() -> (Config, Vec<ParticleInit>) {
    (silo_config(), silo_particles(5))
}

/// (c) a short discharge: about 110 spheres in a cylinder (R = 2.5 cm) over a static
/// bottom with a centred, open orifice D = 2.5 cm, falling at about 2 m/s; μ = 0.5,
/// e_n = 0.5. Within the run the lowest ones pass the orifice (some touching its rim)
/// and leave the silo.
pub fn discharge_parts() -> (Config, Vec<ParticleInit>) {
    let walls = vec![
        Wall::fixed(WallShape::Cylinder(Cylinder { radius: 0.025 })),
        Wall::fixed(WallShape::Bottom(BottomPlate {
            height: 0.0,
            orifice_diameter: 0.025,
            orifice_offset: [0.0, 0.0],
            plugged: false,
            plug_only: false,
        })),
    ];
    let config = paper_config(DT, 0.5, 0.5, walls, 9.81, 3.0);
    let side = 0.05;
    let particles: Vec<ParticleInit> =
        random_gas(250, 0.8 * PAPER_RADIUS, PAPER_RADIUS, side, 0.3, 9)
            .into_iter()
            .map(|p| ParticleInit {
                position: p.position - DVec3::new(0.5 * side, 0.5 * side, 0.0),
                velocity: p.velocity - DVec3::new(0.0, 0.0, 2.0),
                ..p
            })
            .filter(|p| p.position.truncate().length() < 0.025 - p.radius && p.position.z < 0.03)
            .collect();
    (config, particles)
}

/// A periodic bed: about 100 spheres (radii 0.8–1 × 2.9 mm) falling at up to 2 m/s in a
/// box [0, 3.5 cm)² that repeats along x and y, between a floor at z = 0 and a lid at
/// z = 3.5 cm; e_n = 0.6, μ = 0.4. With `slot`, the box repeats along y only, between
/// two side walls across x, and the floor is a plate with a 1.2 cm slot along y running
/// past both faces of the box, through which the spheres fall. Many
/// pairs and springs cross the faces within a few hundred steps.
pub fn periodic_parts(slot: bool) -> (Config, Vec<ParticleInit>) {
    use silodem_core::{Hole, HolePlate, Period, Periodic, Plane};
    let side = 0.035;
    let particles = random_gas(100, 0.8 * PAPER_RADIUS, PAPER_RADIUS, side, 2.0, 33);
    let floor = if slot {
        WallShape::HolePlate(HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![Hole::Slot {
                centre: [0.5 * side, 0.5 * side],
                length: 3.0 * side,
                width: 0.012,
                angle: 0.5 * std::f64::consts::PI,
            }],
        })
    } else {
        WallShape::Plane(Plane {
            point: [0.0, 0.0, 0.0],
            normal: [0.0, 0.0, 1.0],
        })
    };
    let lid = WallShape::Plane(Plane {
        point: [0.0, 0.0, side],
        normal: [0.0, 0.0, -1.0],
    });
    let mut walls = vec![Wall::fixed(floor), Wall::fixed(lid)];
    if slot {
        // Side walls across x: the slot's long edges make the plate differ along x.
        for (at, dir) in [(0.0, 1.0), (side, -1.0)] {
            walls.push(Wall::fixed(WallShape::Plane(Plane {
                point: [at, 0.0, 0.0],
                normal: [dir, 0.0, 0.0],
            })));
        }
    }
    let mut config = paper_config(DT, 0.6, 0.4, walls, 9.81, 3.0);
    let period = Some(Period {
        low: 0.0,
        length: side,
    });
    config.periodic = Periodic {
        x: if slot { None } else { period },
        y: period,
    };
    (config, particles)
}

/// The reference scenes by name, at step 0.
pub fn scenes() -> Vec<(&'static str, World)> {
    let build_parts = |(c, p): (Config, Vec<ParticleInit>)| build(c, &p);
    vec![
        ("collision-box", build_parts(collision_box_parts())),
        ("small-silo", build_parts(small_silo_parts())),
        ("discharge", build_parts(discharge_parts())),
        (
            "cortex-m4f-reference",
            crate::embedded_scene::world().expect("embedded reference scene is valid"),
        ),
        (
            "cortex-m4f-mesh",
            crate::embedded_scene::mesh_world().expect("embedded mesh scene is valid"),
        ),
    ]
}

/// The scene called `name`, at step 0.
pub fn scene(name: &str) -> World {
    scenes()
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no golden scene {name:?}"))
        .1
}

/// The step counts at which each scene's hash is checked.
pub const CHECKPOINTS: &[(&str, &[u64])] = &[
    ("collision-box", &[0, 500, 2000, 8000]),
    ("small-silo", &[0, 1000, 5000, 20000]),
    ("discharge", &[0, 1000, 5000, 20000]),
    ("cortex-m4f-reference", &crate::embedded_scene::CHECKPOINTS),
    ("cortex-m4f-mesh", &crate::embedded_scene::CHECKPOINTS),
];

/// The checkpoints of scene `name`.
pub fn checkpoints(name: &str) -> &'static [u64] {
    CHECKPOINTS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no checkpoints for golden scene {name:?}"))
        .1
}

/// Expected `(steps, state_hash)` per scene, computed by the kernel and committed.
/// Re-bless with `cargo run -p silodem-tests --example print_golden` (docs/reproducibility.md).
pub const EXPECTED: &[(&str, &[(u64, u64)])] = &[
    (
        "collision-box",
        &[
            (0, 0x0d0020aca80e3cff),
            (500, 0xe2c162a30ef86090),
            (2000, 0x351b8b46be28ac83),
            (8000, 0x74b05c9b255dd2ea),
        ],
    ),
    (
        "small-silo",
        &[
            (0, 0x67c3da0f87d2c4e0),
            (1000, 0x06c8ef19c7443376),
            (5000, 0xc28551224b6db3db),
            (20000, 0xd94a48a32e611d77),
        ],
    ),
    (
        "discharge",
        &[
            (0, 0x1f6e8c0fac7989d1),
            (1000, 0x3cf1bd2e709e48cf),
            (5000, 0x12b0daeee0d5a2b5),
            (20000, 0xd7fcd5a4ce88869e),
        ],
    ),
    (
        "cortex-m4f-reference",
        &[
            (0, 0xb4195f5c3b53e79c),
            (1000, 0x78b8f6d8042db0e1),
            (3000, 0xb964a54df91697ce),
        ],
    ),
    (
        "cortex-m4f-mesh",
        &[
            (0, 0x20e08226dc6e0336),
            (1000, 0xfc1e617668e5e765),
            (3000, 0x107871dce82a5e0b),
        ],
    ),
];

/// Run `world` from its current step through each checkpoint (ascending step counts),
/// returning `(steps, state_hash)` at each; also the sum of contact counts over the steps.
pub fn checkpoint_hashes(world: &mut World, checkpoints: &[u64]) -> (Vec<(u64, u64)>, u64) {
    let mut out = Vec::with_capacity(checkpoints.len());
    let mut contact_steps = 0u64;
    for &target in checkpoints {
        assert!(target >= world.steps(), "checkpoints must ascend");
        while world.steps() < target {
            world
                .step()
                .unwrap_or_else(|e| panic!("golden scene blew up: {e}"));
            contact_steps += world.contact_count() as u64;
        }
        out.push((world.steps(), world.state_hash()));
    }
    (out, contact_steps)
}

/// The expected checkpoints of scene `name`.
pub fn expected(name: &str) -> &'static [(u64, u64)] {
    EXPECTED
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no expected hashes for golden scene {name:?}"))
        .1
}

/// The table row for one scene in [`EXPECTED`]'s syntax.
pub fn format_row(name: &str, hashes: &[(u64, u64)]) -> String {
    let mut s = format!("    (\n        {name:?},\n        &[\n");
    for (steps, h) in hashes {
        s.push_str(&format!("            ({steps}, 0x{h:016x}),\n"));
    }
    s.push_str("        ],\n    ),\n");
    s
}
