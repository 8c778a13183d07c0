//! # silodem-core
//!
//! A deterministic, `no_std` discrete-element kernel for granular silo discharge:
//! Hertz–Mindlin spheres, the silo's cylinder, a bottom plate with a circular orifice
//! (rim, plug) that may rotate about the silo axis, velocity Verlet for translation and
//! Fincham's leap-frog for rotation.
//!
//! **Determinism contract** (see `docs/architecture.md`): positions on an i64 lattice, forces and
//! torques accumulated as i64 fixed point in units the plan sizes per scene, momenta as
//! integers, pairs computed with the
//! lower id first, history keyed by identity, only IEEE-exact operations and the pinned
//! libm. A run gives the same [`World::state_hash`] on every platform and profile and
//! for every storage order.
//!
//! ```
//! use silodem_core::*;
//! use glam::DVec3;
//! let config = Config {
//!     dt: 1e-6,
//!     gravity: DVec3::new(0.0, 0.0, -9.81),
//!     materials: vec![Material { density: 2655.0, youngs_modulus: 3e9, poisson_ratio: 0.25 }],
//!     contact: ContactModel::Effective { youngs_modulus: 3e9, shear_modulus: 1e8, restitution: 0.9, friction: 0.5 },
//!     law: ContactLaw::default(),
//!     walls: vec![Wall::fixed(WallShape::Bottom(BottomPlate {
//!         height: 0.0, orifice_diameter: 0.0, orifice_offset: [0.0, 0.0], plugged: true,
//!         plug_only: false }))],
//!     origin: DVec3::ZERO,
//!     impact_velocity: 1.0,
//!     skin: 0.0,
//!     track_orientation: false,
//!     periodic: Periodic::NONE,
//! };
//! let particles = [ParticleInit::at_rest(0, 0.0029, DVec3::new(0.0, 0.0, 0.0029))];
//! let plan = Plan::for_particles(config, &particles).unwrap();
//! let mut world = World::new(plan, &particles).unwrap();
//! world.run(100).unwrap();
//! assert_eq!(world.steps(), 100);
//! ```

#![no_std]
#![warn(missing_docs)]
// `!(x < limit)` is the idiom that also rejects NaN; rewriting it loses that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Structure-of-arrays code indexes several arrays with one storage index.
#![allow(clippy::needless_range_loop)]

extern crate alloc;

pub mod checkpoint;
pub mod config;
pub mod contact;
pub mod diagnostics;
pub mod error;
pub mod fixed;
pub mod grid;
pub mod hash;
pub mod history;
pub mod lanes;
pub mod material;
pub mod periodic;
pub mod plan;
pub mod sum;
pub mod walls;
pub mod world;

pub use config::{Config, ParticleInit};
pub use contact::{CohesionModel, ContactLaw, NormalModel, RollingModel, TangentialModel};
pub use diagnostics::Energies;
pub use error::{ConfigError, StepError};
pub use material::{ContactModel, Material, PairLaw};
pub use periodic::{Period, Periodic};
pub use plan::{Accumulation, Models, Plan, TimeScales};
pub use walls::{
    BottomPlate, Cone, Cylinder, FrequencySchedule, Hole, HolePlate, Mesh, Plane, Pose,
    Translation, Wall, WallChange, WallShape,
};
pub use world::World;
