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
