//! Scenes shared by the benchmarks: a packed silo of the seed paper's particles, layers of
//! spheres each resting on a wall (analytic or mesh), and the settled random beds of the
//! peer comparison with LIGGGHTS (`peer` module).

pub mod peer;

use glam::DVec3;
use silodem_core::{
    Accumulation, BottomPlate, Cone, Config, ContactLaw, ContactModel, Cylinder, FrequencySchedule,
    Material, Mesh, ParticleInit, Plan, Plane, Wall, WallShape, World,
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

/// The wall of [`wall_layer`]: an analytic shape, the same surface as a triangle mesh, or
/// none (the same spheres in free fall, for the cost of a step without wall contacts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerWall {
    /// The plane z = 0 (normal +z).
    Plane,
    /// The square |x|, |y| ≤ 0.11 m of that plane as 22 × 22 squares of 1 cm, two
    /// triangles each (968 triangles).
    PlaneMesh,
    /// The 45° hopper of `results/hopper/` (radius 20 mm at z = 0 to 100 mm at 80 mm).
    Cone,
    /// That hopper as its STL has it: 64 sectors × 8 rings, 1024 triangles.
    ConeMesh,
    /// No wall under the plane's spheres.
    NoPlane,
    /// No wall under the cone's spheres.
    NoCone,
}

/// Every [`LayerWall`] with its name: the criterion `walls` group's and
/// `examples/wall_steps.rs`'s table.
pub fn wall_layers() -> [(&'static str, LayerWall); 6] {
    [
        ("plane", LayerWall::Plane),
        ("plane_mesh", LayerWall::PlaneMesh),
        ("plane_none", LayerWall::NoPlane),
        ("cone", LayerWall::Cone),
        ("cone_mesh", LayerWall::ConeMesh),
        ("cone_none", LayerWall::NoCone),
    ]
}

/// The paper's spheres (d = 5.8 mm, Y = 3 GPa, dt = 1e-6 s) resting one by one on a wall,
/// 3 r apart so that no two touch: every contact of a step is a wall contact, one per
/// sphere (484 on the plane, 408 in the hopper). Each sphere is placed at 0.05 µm overlap
/// with its own wall (the mesh's spheres moved along the contact normal from the analytic
/// placement, so both walls carry the same number of contacts at the same overlap).
/// The criterion `walls` group times steps of these; what a wall contact costs is the
/// step's time less the same spheres' step without a wall, over the contacts.
pub fn wall_layer(wall: LayerWall) -> World {
    let r = 0.0029;
    let overlap = 5e-8;
    let spacing = 3.0 * r;
    let mut centres = Vec::new();
    let plane = matches!(
        wall,
        LayerWall::Plane | LayerWall::PlaneMesh | LayerWall::NoPlane
    );
    if plane {
        for i in 0..22 {
            for j in 0..22 {
                let at = |k: i32| (k as f64 - 10.5) * spacing;
                centres.push(DVec3::new(at(i), at(j), r - overlap));
            }
        }
    } else {
        // Rows along the generatrix from (ρ, z) = (0.02, 0) to (0.1, 0.08), the centres
        // r − δ inside the face along its normal (towards the axis and up).
        let len = (0.08f64 * 0.08 * 2.0).sqrt();
        let normal = DVec3::new(-1.0, 0.0, 1.0) / 2f64.sqrt();
        let mut s = 1.5 * r;
        while s < len - 1.5 * r {
            let (rho, z) = (0.02 + s / 2f64.sqrt(), s / 2f64.sqrt());
            let (rho_c, z_c) = (rho + normal.x * (r - overlap), z + normal.z * (r - overlap));
            // At the middle of every m-th of the mesh's 64 sectors (each sector is one
            // flat strip of triangles, so a sphere there touches one face), m the
            // smallest power of 2 that keeps the spheres 3 r apart.
            let fits = (2.0 * std::f64::consts::PI * rho_c / spacing) as usize;
            let mut m = 1;
            while 64 / m > fits {
                m *= 2;
            }
            for k in (0..64).step_by(m) {
                let phi = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / 64.0;
                centres.push(DVec3::new(rho_c * phi.cos(), rho_c * phi.sin(), z_c));
            }
            s += spacing;
        }
    }
    let shape = match wall {
        LayerWall::Plane => Some(WallShape::Plane(Plane {
            point: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
        })),
        LayerWall::Cone => Some(WallShape::Cone(Cone {
            bottom_height: 0.0,
            bottom_radius: 0.02,
            top_height: 0.08,
            top_radius: 0.1,
        })),
        LayerWall::PlaneMesh => Some(WallShape::Mesh(Mesh::new(&square_mesh(22, 0.01)))),
        LayerWall::ConeMesh => Some(WallShape::Mesh(Mesh::new(&hopper_mesh(64, 8)))),
        LayerWall::NoPlane | LayerWall::NoCone => None,
    };
    let walls: Vec<Wall> = shape.into_iter().map(Wall::fixed).collect();
    if let Some(w) = walls.first() {
        for c in &mut centres {
            let mut moved = None;
            w.contacts(*c, r, &silodem_core::walls::WallFrame::REST, |_, wc| {
                moved.get_or_insert(*c + wc.normal * (wc.overlap - overlap));
            });
            *c = moved.expect("each sphere of the layer touches its wall");
        }
    }
    let particles: Vec<ParticleInit> = (centres.iter().enumerate())
        .map(|(k, c)| ParticleInit::at_rest(k as u32, r, *c))
        .collect();
    lattice_world(
        &particles,
        walls,
        Accumulation::Fixed,
        ContactLaw::default(),
    )
}

/// The square |x|, |y| ≤ n c / 2 of the plane z = 0 as n × n squares of side c, two
/// triangles each.
fn square_mesh(n: usize, c: f64) -> Vec<[[f64; 3]; 3]> {
    let at = |k: usize| k as f64 * c - 0.5 * n as f64 * c;
    let mut triangles = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            let p = |a: usize, b: usize| [at(i + a), at(j + b), 0.0];
            triangles.push([p(0, 0), p(1, 0), p(1, 1)]);
            triangles.push([p(0, 0), p(1, 1), p(0, 1)]);
        }
    }
    triangles
}

/// The 45° hopper (radius 20 mm at z = 0 to 100 mm at z = 80 mm) as `sectors` × `rings`
/// bands of two triangles, vertices on the cone (as `results/hopper/liggghts/make_stl.py`
/// writes it).
fn hopper_mesh(sectors: usize, rings: usize) -> Vec<[[f64; 3]; 3]> {
    let point = |k: usize, i: usize| {
        let phi = 2.0 * std::f64::consts::PI * (k % sectors) as f64 / sectors as f64;
        let rho = 0.02 + 0.08 * i as f64 / rings as f64;
        [
            rho * phi.cos(),
            rho * phi.sin(),
            0.08 * i as f64 / rings as f64,
        ]
    };
    let mut triangles = Vec::with_capacity(2 * sectors * rings);
    for i in 0..rings {
        for k in 0..sectors {
            triangles.push([point(k, i), point(k + 1, i), point(k + 1, i + 1)]);
            triangles.push([point(k, i), point(k + 1, i + 1), point(k, i + 1)]);
        }
    }
    triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layers are what the wall benchmark divides by: one wall contact per sphere on
    /// every wall, none without one, and the same count on the mesh as on its analytic
    /// shape.
    #[test]
    fn each_layer_sphere_touches_its_wall_once_and_nothing_else() {
        for (wall, mesh, none) in [
            (LayerWall::Plane, LayerWall::PlaneMesh, LayerWall::NoPlane),
            (LayerWall::Cone, LayerWall::ConeMesh, LayerWall::NoCone),
        ] {
            let counts = [wall, mesh, none].map(|w| {
                let mut world = wall_layer(w);
                world.step().unwrap();
                (world.len(), world.contact_count())
            });
            let n = counts[0].0;
            assert!(n > 400, "{wall:?}: {n} spheres");
            assert_eq!(counts, [(n, n), (n, n), (n, 0)], "{wall:?}");
        }
    }
}
