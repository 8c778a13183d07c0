//! Walls: one file per kind, all behind [`Wall::touch`]. A wall has infinite mass and
//! radius and may rotate about the silo axis (z through the world's origin), so its
//! surface velocity at a point p (relative to the axis) is Ω ẑ × p.

pub mod bottom;
pub mod cylinder;
pub mod motion;
pub mod plane;

pub use bottom::BottomPlate;
pub use cylinder::Cylinder;
pub use motion::{FrequencySchedule, Kinematics};
pub use plane::Plane;

use crate::error::ConfigError;
use crate::hash::StateHasher;
use glam::DVec3;

/// The kinematic frame of a wall at one instant (rotation angle and rate).
pub type WallFrame = Kinematics;

/// Geometry of one sphere–wall contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Unit normal from the wall to the sphere centre.
    pub normal: DVec3,
    /// Overlap δ > 0, m.
    pub overlap: f64,
}

/// The shape of a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallShape {
    /// The lateral wall of the silo.
    Cylinder(Cylinder),
    /// The bottom with its orifice (and plug).
    Bottom(BottomPlate),
    /// A static one-sided plane.
    Plane(Plane),
}

/// A wall: shape, optional rotation about the silo axis, material index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// Geometry.
    pub shape: WallShape,
    /// Rotation schedule about the silo axis; `None` for a wall at rest.
    pub rotation: Option<FrequencySchedule>,
    /// Index into the scene's materials (used by [`crate::ContactModel::Mixed`]).
    pub material: u16,
}

impl Wall {
    /// A wall at rest.
    pub fn fixed(shape: WallShape) -> Self {
        Self {
            shape,
            rotation: None,
            material: 0,
        }
    }

    /// Check wall `w` of a scene whose narrowest cylinder has radius `cylinder_radius`
    /// (cylinders themselves are checked first, by [`Cylinder::validate`]).
    pub fn validate(&self, w: usize, cylinder_radius: f64) -> Result<(), ConfigError> {
        match &self.shape {
            WallShape::Cylinder(_) => {}
            WallShape::Bottom(b) => b.validate(w, cylinder_radius)?,
            WallShape::Plane(p) => {
                p.validate(w)?;
                if self.rotation.is_some() {
                    p.validate_rotation(w)?;
                }
            }
        }
        if let Some(s) = &self.rotation {
            s.validate(&alloc::format!("walls[{w}].rotation"))?;
        }
        Ok(())
    }

    /// Check a rotation schedule set on wall `w` at run time.
    pub fn validate_rotation(&self, w: usize, s: &FrequencySchedule) -> Result<(), ConfigError> {
        s.validate(&alloc::format!("walls[{w}].rotation"))?;
        if let WallShape::Plane(p) = &self.shape {
            p.validate_rotation(w)?;
        }
        Ok(())
    }

    /// Add the wall's physics (material and geometry, not the runtime plug and
    /// rotation state) to a checkpoint fingerprint.
    pub fn fingerprint(&self, h: &mut StateHasher) {
        h.word(self.material as u64);
        match &self.shape {
            WallShape::Cylinder(c) => c.fingerprint(h),
            WallShape::Bottom(b) => b.fingerprint(h),
            WallShape::Plane(p) => p.fingerprint(h),
        }
    }

    /// Whether a sphere (centre `rel`, radius r) is within `margin` of touching the wall
    /// in any rotation of it: a sphere that is not cannot touch it before it has moved
    /// `margin`.
    #[inline]
    pub fn near(&self, rel: DVec3, r: f64, margin: f64) -> bool {
        match &self.shape {
            WallShape::Cylinder(c) => c.near(rel, r, margin),
            WallShape::Bottom(b) => b.near(rel, r, margin),
            WallShape::Plane(p) => p.near(rel, r, margin),
        }
    }

    /// Contact of a sphere (centre `rel` relative to the silo axis point, radius r).
    #[inline]
    pub fn touch(&self, rel: DVec3, r: f64, frame: &WallFrame) -> Option<WallContact> {
        match &self.shape {
            WallShape::Cylinder(c) => c.touch(rel, r, frame),
            WallShape::Bottom(b) => b.touch(rel, r, frame),
            WallShape::Plane(p) => p.touch(rel, r, frame),
        }
    }

    /// Surface velocity Ω ẑ × p at the point p (relative to the axis), m/s.
    #[inline]
    pub fn surface_velocity(frame: &WallFrame, p: DVec3) -> DVec3 {
        DVec3::new(-frame.omega * p.y, frame.omega * p.x, 0.0)
    }

    /// Short name for reports.
    pub fn kind_name(&self) -> &'static str {
        match self.shape {
            WallShape::Cylinder(_) => "cylinder",
            WallShape::Bottom(_) => "bottom",
            WallShape::Plane(_) => "plane",
        }
    }
}
