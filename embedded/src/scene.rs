//! The cross-platform reference scene: one small silo that both the Cortex-M4F program
//! (`embedded/src/main.rs`, run under QEMU) and the host test
//! (`tests/tests/cross_platform.rs`, via `silodem_tests::embedded_scene`) build from this
//! one file, so the two platforms run the same scene by construction.
//!
//! Only `silodem-core`, its public dependency `glam` and `alloc` are used (no `std`).
//! Every number is made with integer arithmetic or IEEE-exact f64 operations, so the
//! particle list itself is bit-identical on both platforms.
//!
//! 100 spheres (radii 0.8–1 × 2.9 mm) on a jittered 5 × 5 × 4 lattice fall onto a bottom
//! plate with an off-centre orifice that spins up (Ramp to 5 Hz over 2 ms), inside a
//! cylinder of radius 2.5 cm; friction on and orientations tracked, so the run exercises pair and wall
//! contacts, the rim, tangential springs, the rotating-wall frame (libm `sincos`) and the
//! quaternion integration.
//!
//! A second scene, [`mesh_world`], is the same with a small pyramid given as a triangle
//! mesh over the orifice (the spheres fall onto its faces, edges and apex), so the mesh
//! path is compared across platforms too; a third, [`posed_mesh_world`], turns that
//! pyramid about a tilted line of its own (the posed-wall path).

use alloc::vec::Vec;
use glam::DVec3;
use silodem_core::walls::Kinematics;
use silodem_core::{
    BottomPlate, Config, ConfigError, ContactModel, Cylinder, FrequencySchedule, Material, Mesh,
    ParticleInit, Plan, Wall, WallShape, World,
};

/// The pyramid of [`mesh_world`]: four faces over a base 6 mm square at the plate,
/// centred at (3.1, 3.1) mm (between four columns of the lattice, over the orifice), the
/// apex 6 mm up. Every corner is a short decimal, so its f64 is the same everywhere.
pub fn pyramid() -> Wall {
    let (cx, cy, h, top) = (0.0031, 0.0031, 0.003, 0.006);
    let base = [
        [cx - h, cy - h, 0.0],
        [cx + h, cy - h, 0.0],
        [cx + h, cy + h, 0.0],
        [cx - h, cy + h, 0.0],
    ];
    let apex = [cx, cy, top];
    let faces: Vec<[[f64; 3]; 3]> = (0..4).map(|k| [base[k], base[(k + 1) % 4], apex]).collect();
    Wall::fixed(WallShape::Mesh(Mesh::new(&faces)))
}

/// Steps at which the state hash is compared (the last one is the end of the run).
pub const CHECKPOINTS: [u64; 3] = [0, 1000, 3000];

/// Largest particle radius, m (the seed paper's d = 5.8 mm).
const RADIUS: f64 = 0.0029;

/// splitmix64: integer-only, so the same on every platform.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi): a 53-bit integer scaled by 2^-53 (exact), then one multiply
    /// and one add (correctly rounded IEEE operations).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0);
        lo + (hi - lo) * unit
    }
}

/// The setup: paper material, cylinder of radius 2 cm, rotating bottom with an orifice.
pub fn config() -> Config {
    let walls = alloc::vec![
        Wall::fixed(WallShape::Cylinder(Cylinder { radius: 0.025 })),
        Wall {
            shape: WallShape::Bottom(BottomPlate {
                height: 0.0,
                orifice_diameter: 0.015,
                orifice_offset: [0.006, 0.0],
                plugged: false,
                plug_only: false,
            }),
            rotation: Some(FrequencySchedule::Ramp {
                start: 0.0,
                end: 0.002,
                frequency: 5.0,
            }),
            translation: None,
            pose: None,
            removal: None,
            material: 0,
        },
    ];
    Config {
        dt: 1.5e-6,
        gravity: DVec3::new(0.0, 0.0, -9.81),
        materials: alloc::vec![Material {
            density: 2655.0,
            youngs_modulus: 3.0e9,
            poisson_ratio: 0.25,
        }],
        contact: ContactModel::Effective {
            youngs_modulus: 3.0e9,
            shear_modulus: 1.0e8,
            restitution: 0.6,
            friction: 0.5,
        },
        law: silodem_core::ContactLaw::default(),
        walls,
        origin: DVec3::ZERO,
        impact_velocity: 3.0,
        skin: 0.0,
        track_orientation: true,
        periodic: silodem_core::Periodic::NONE,
    }
}

/// 100 spheres on a 5 × 5 × 4 lattice of pitch 6.2 mm, jittered by up to ±0.1 mm, the
/// lowest layer 0.2 mm above the plate, with random velocities (±1 m/s, plus 1 m/s
/// downwards) and spins (±50 rad/s).
pub fn particles() -> Vec<ParticleInit> {
    let mut rng = SplitMix(0x5110_dee0);
    let pitch = 0.0062;
    let jitter = 0.0001;
    let mut out = Vec::with_capacity(100);
    for k in 0..4u32 {
        for j in 0..5u32 {
            for i in 0..5u32 {
                let id = (k * 5 + j) * 5 + i;
                let radius = rng.uniform(0.8 * RADIUS, RADIUS);
                let position = DVec3::new(
                    (i as f64 - 2.0) * pitch + rng.uniform(-jitter, jitter),
                    (j as f64 - 2.0) * pitch + rng.uniform(-jitter, jitter),
                    RADIUS + 0.0002 + k as f64 * pitch + rng.uniform(0.0, jitter),
                );
                let velocity = DVec3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-2.0, 0.0),
                );
                let angular_velocity = DVec3::new(
                    rng.uniform(-50.0, 50.0),
                    rng.uniform(-50.0, 50.0),
                    rng.uniform(-50.0, 50.0),
                );
                out.push(ParticleInit {
                    id,
                    material: 0,
                    radius,
                    position,
                    velocity,
                    angular_velocity,
                });
            }
        }
    }
    out
}

/// The world at step 0.
pub fn world() -> Result<World, ConfigError> {
    let particles = particles();
    let plan = Plan::for_particles(config(), &particles)?;
    World::new(plan, &particles)
}

/// The parts of the second scene: [`config`] with the [`pyramid`] as a third wall, and
/// [`particles`] less the four that would start on it.
pub fn mesh_parts() -> (Config, Vec<ParticleInit>) {
    with_pyramid(pyramid())
}

/// [`config`] with `pyramid` as a third wall, and [`particles`] less those that would
/// start on it.
fn with_pyramid(pyramid: Wall) -> (Config, Vec<ParticleInit>) {
    let particles: Vec<ParticleInit> = particles()
        .into_iter()
        .filter(|p| {
            let mut free = true;
            pyramid.contacts(p.position, p.radius, &Kinematics::REST, |_, _| free = false);
            free
        })
        .collect();
    let mut config = config();
    config.walls.push(pyramid);
    (config, particles)
}

/// The world of the second scene ([`mesh_parts`]) at step 0.
pub fn mesh_world() -> Result<World, ConfigError> {
    let (config, particles) = mesh_parts();
    let plan = Plan::for_particles(config, &particles)?;
    World::new(plan, &particles)
}

/// The parts of the third scene: the second with the pyramid turning with the bottom
/// about a line of its own (a posed wall, `silodem_core::Pose`) through a point 2 mm off
/// the axis, tilted 11.4° towards x: the unit vector (20, 0, 99) / 101 (a Pythagorean
/// triple, so two IEEE divisions give it, the same bits everywhere), and [`particles`]
/// less those that would start on it.
pub fn posed_mesh_parts() -> (Config, Vec<ParticleInit>) {
    let mut pyramid = pyramid();
    let axis = [20.0 / 101.0, 0.0, 99.0 / 101.0];
    pyramid.pose = Some(silodem_core::Pose::new([0.002, 0.0, 0.0], axis));
    pyramid.rotation = config().walls[1].rotation;
    with_pyramid(pyramid)
}

/// The world of the third scene ([`posed_mesh_parts`]) at step 0.
pub fn posed_mesh_world() -> Result<World, ConfigError> {
    let (config, particles) = posed_mesh_parts();
    let plan = Plan::for_particles(config, &particles)?;
    World::new(plan, &particles)
}
