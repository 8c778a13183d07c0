//! Scenes shared by the benchmarks: a packed silo of the seed paper's particles, and the
//! settled random beds of the peer comparison with LIGGGHTS (`peer` module).

pub mod peer;

use glam::DVec3;
use silodem_core::{
    Accumulation, BottomPlate, Config, ContactLaw, ContactModel, Cylinder, FrequencySchedule,
    Material, ParticleInit, Plan, Plane, Wall, WallShape, World,
};

/// The seed paper's silo (R_c = 9.5 cm, d = 5.8 mm, Y = 3 GPa, G = Y/30, e_n = 0.9,
/// μ = 0.5, dt = 1e-6 s, bottom rotating at `f` Hz) packed with `n` spheres on a cubic
/// lattice at 0.1 µm overlap (six contacts each, about a random packing's coordination), at rest.
pub fn packed_silo(n: usize, f: f64, orifice: f64) -> World {
    packed_silo_mode(n, f, orifice, Accumulation::Fixed)
}

/// [`packed_silo`] with a chosen force accumulation (to measure what determinism costs).
pub fn packed_silo_mode(n: usize, f: f64, orifice: f64, mode: Accumulation) -> World {
    packed_cylinder(n, 0.095, f, orifice, mode)
}

/// The same packing in a cylinder of radius `rc` (m): the local structure (cubic lattice,
/// 0.1 µm overlap, six contacts each) does not depend on `n` or `rc`.
pub fn packed_cylinder(n: usize, rc: f64, f: f64, orifice: f64, mode: Accumulation) -> World {
    packed_cylinder_under(n, rc, f, orifice, mode, ContactLaw::default())
}

/// The contact laws whose cost the criterion `law` group and `examples/law_steps.rs`
/// measure: the paper's Hertz–Mindlin, the linear spring (k_n = 5e4 N/m: at the lattice's
/// 0.1 µm overlap about the Hertz force), Hertz with CDT rolling resistance (μ_r = 0.1),
/// Hertz with SJKR cohesion (k_c = 1e5 J/m³), Hertz with EPSD2's rolling spring
/// (μ_r = 0.1), and the crossed tangential springs: Hertz with a linear k_t (2e3 N/m) and
/// the linear spring with Mindlin's k_t.
pub fn contact_laws() -> [(&'static str, ContactLaw); 7] {
    let base = ContactLaw::default();
    let hooke = ContactLaw {
        normal: silodem_core::NormalModel::Hooke {
            stiffness: 5e4,
            tangential_ratio: 2.0 / 7.0,
        },
        ..base
    };
    [
        ("hertz", base),
        ("hooke", hooke),
        (
            "hertz_cdt",
            ContactLaw {
                rolling: silodem_core::RollingModel::Cdt { friction: 0.1 },
                ..base
            },
        ),
        (
            "hertz_sjkr",
            ContactLaw {
                cohesion: silodem_core::CohesionModel::Sjkr {
                    energy_density: 1e5,
                },
                ..base
            },
        ),
        (
            "hertz_epsd2",
            ContactLaw {
                rolling: silodem_core::RollingModel::Epsd2 { friction: 0.1 },
                ..base
            },
        ),
        (
            "hertz_linear",
            ContactLaw {
                tangential: silodem_core::TangentialModel::Linear { stiffness: 2e3 },
                ..base
            },
        ),
        (
            "hooke_mindlin",
            ContactLaw {
                tangential: silodem_core::TangentialModel::Mindlin,
                ..hooke
            },
        ),
    ]
}

/// Each rank's share of `wall_s` seconds of decomposed steps computing, exchanging, and of
/// that waiting and refreshing (`par_speed`, `peer_speed domains:D`).
pub fn rank_shares(times: &[silodem::parallel::RankTimes], wall_s: f64) -> Vec<String> {
    times
        .iter()
        .map(|t| {
            let share = |d: std::time::Duration| 100.0 * d.as_secs_f64() / wall_s;
            format!(
                "compute {:.1} %, exchange {:.1} % (wait {:.1} %, refresh {:.1} %)",
                share(t.compute),
                share(t.exchange),
                share(t.wait),
                share(t.refresh)
            )
        })
        .collect()
}

/// The scene those laws are measured on: 3 000 spheres packed in R_c = 95 mm, the bottom
/// at 1 Hz, fixed-point sums, under `law`, after 50 steps.
pub fn law_silo(law: ContactLaw) -> World {
    let mut w = packed_cylinder_under(3_000, 0.095, 1.0, 0.0, Accumulation::Fixed, law);
    w.run(50).expect("the packed silo steps");
    w
}

/// [`packed_cylinder`] under the contact law `law` (to measure what each model costs).
pub fn packed_cylinder_under(
    n: usize,
    rc: f64,
    f: f64,
    orifice: f64,
    mode: Accumulation,
    law: ContactLaw,
) -> World {
    let r = 0.0029;
    let spacing = 2.0 * r - 1e-7;
    let mut particles = Vec::with_capacity(n);
    let cells = (rc / spacing) as i64 + 1;
    let mut layer = 0;
    'fill: loop {
        for i in -cells..=cells {
            for j in -cells..=cells {
                let x = i as f64 * spacing;
                let y = j as f64 * spacing;
                if (x * x + y * y).sqrt() > rc - r * 1.01 {
                    continue;
                }
                let z = r - 5e-8 + layer as f64 * spacing;
                particles.push(ParticleInit::at_rest(
                    particles.len() as u32,
                    r,
                    DVec3::new(x, y, z),
                ));
                if particles.len() == n {
                    break 'fill;
                }
            }
        }
        layer += 1;
    }
    lattice_world(
        &particles,
        vec![
            Wall::fixed(WallShape::Cylinder(Cylinder { radius: rc })),
            Wall {
                shape: WallShape::Bottom(BottomPlate {
                    height: 0.0,
                    orifice_diameter: orifice,
                    orifice_offset: [0.0, 0.0],
                    plugged: orifice == 0.0,
                    plug_only: false,
                }),
                rotation: Some(FrequencySchedule::Constant(f)),
                translation: None,
                pose: None,
                removal: None,
                material: 0,
            },
        ],
        mode,
        law,
    )
}

/// `nx × ny × nz` spheres of the paper (d = 5.8 mm, Y = 3 GPa, dt = 1e-6 s) on a cubic
/// lattice at 0.1 µm overlap in a box that fits it: four planes and the closed, still
/// bottom at 0.05 µm overlap, so no sphere can drift off its six neighbours and the local
/// structure is the same at any size (interior spheres: six contacts).
pub fn packed_box(nx: usize, ny: usize, nz: usize, mode: Accumulation) -> World {
    let r = 0.0029;
    let spacing = 2.0 * r - 1e-7;
    let hx = 0.5 * (nx - 1) as f64 * spacing;
    let hy = 0.5 * (ny - 1) as f64 * spacing;
    let mut particles = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                particles.push(ParticleInit::at_rest(
                    particles.len() as u32,
                    r,
                    DVec3::new(
                        i as f64 * spacing - hx,
                        j as f64 * spacing - hy,
                        r - 5e-8 + k as f64 * spacing,
                    ),
                ));
            }
        }
    }
    let side = |axis: usize, h: f64, sign: f64| {
        let mut point = [0.0; 3];
        let mut normal = [0.0; 3];
        point[axis] = -sign * (h + r - 5e-8);
        normal[axis] = sign;
        Wall::fixed(WallShape::Plane(Plane { point, normal }))
    };
    lattice_world(
        &particles,
        vec![
            Wall::fixed(WallShape::Bottom(BottomPlate {
                height: 0.0,
                orifice_diameter: 0.0,
                orifice_offset: [0.0, 0.0],
                plugged: true,
                plug_only: false,
            })),
            side(0, hx, 1.0),
            side(0, hx, -1.0),
            side(1, hy, 1.0),
            side(1, hy, -1.0),
        ],
        mode,
        ContactLaw::default(),
    )
}

/// The world of a benchmark lattice: the paper's material and constants (Y = 3 GPa,
/// G = 1e8 Pa, e_n = 0.9, μ = 0.5, ρ = 2655 kg/m³) under `law` (the paper's Hertz–Mindlin
/// by default), dt = 1e-6 s, gravity, these walls.
fn lattice_world(
    particles: &[ParticleInit],
    walls: Vec<Wall>,
    mode: Accumulation,
    law: ContactLaw,
) -> World {
    let config = Config {
        dt: 1e-6,
        gravity: DVec3::new(0.0, 0.0, -9.81),
        materials: vec![Material {
            density: 2655.0,
            youngs_modulus: 3e9,
            poisson_ratio: 0.25,
        }],
        contact: ContactModel::Effective {
            youngs_modulus: 3e9,
            shear_modulus: 1e8,
            restitution: 0.9,
            friction: 0.5,
        },
        law,
        walls,
        origin: DVec3::ZERO,
        impact_velocity: 2.8,
        skin: 0.0,
        track_orientation: false,
        periodic: silodem_core::Periodic::NONE,
    };
    let plan = Plan::for_particles(config, particles)
        .expect("benchmark scene is valid")
        .with_accumulation(mode);
    World::new(plan, particles).expect("benchmark scene is valid")
}
