//! What a caller hands the kernel: the physical setup and the particles.

use crate::contact::ContactLaw;
use crate::material::{ContactModel, Material};
use crate::periodic::Periodic;
use crate::walls::Wall;
use alloc::vec::Vec;
use glam::DVec3;

/// The physical setup of a simulation (everything but the particles).
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Time step Δt, s.
    pub dt: f64,
    /// Gravitational acceleration, m/s².
    pub gravity: DVec3,
    /// Materials, indexed by particles and walls.
    pub materials: Vec<Material>,
    /// How pair constants are obtained.
    pub contact: ContactModel,
    /// Which equations use them (the default: the seed paper's Hertz–Mindlin law).
    pub law: ContactLaw,
    /// Walls. Their coordinates are relative to `origin`.
    pub walls: Vec<Wall>,
    /// The silo axis point (walls rotate about z through it), m.
    pub origin: DVec3,
    /// Largest relative impact speed expected, m/s: sets the Hertz contact time and
    /// so the time-step bound (faster impacts are shorter).
    pub impact_velocity: f64,
    /// Verlet skin, m (0: the default, 0.4 × the smallest radius; see [`crate::Plan`]).
    pub skin: f64,
    /// Integrate orientation quaternions (only needed when orientation is observed).
    pub track_orientation: bool,
    /// Periodic boundaries along x and/or y ([`Periodic::NONE`]: none).
    pub periodic: Periodic,
}

/// One particle to create.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit {
    /// Stable identity (unique; orders pairs and keys history).
    pub id: u32,
    /// Index into `Config::materials`.
    pub material: u16,
    /// Radius, m.
    pub radius: f64,
    /// Centre, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: DVec3,
}

impl ParticleInit {
    /// A particle at rest.
    pub fn at_rest(id: u32, radius: f64, position: DVec3) -> Self {
        Self {
            id,
            material: 0,
            radius,
            position,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
        }
    }
}
