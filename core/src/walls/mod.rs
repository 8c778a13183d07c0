//! Walls: one file per shape, each implementing [`Shape`], and one line per shape in the
//! [`walls!`] registration below, which writes the [`WallShape`] enum and every dispatch
//! (docs/architecture.md, "The next two seams"). A wall has infinite mass and radius; it
//! may rotate about its own z axis — the silo axis (z through the world's origin), or any
//! line its [`Pose`] puts it on — and translate ([`Translation`]), so its surface
//! velocity at a point p is v + Ω â × (p − T − c) (T and v the translation's offset and
//! velocity, â and c the axis and its point, p relative to the world's axis point).
//!
//! **Features.** A shape's contacts are numbered: feature 0 is the one contact most
//! shapes have (a face together with the rims that continue it, which share one spring
//! so that a sphere rolling over a rim keeps its history). A shape with several
//! simultaneous contacts (a plate whose rectangular slot a sphere straddles) reports its
//! other features as well; [`Shape::multi_feature`] tells the plan whether any wall of a
//! scene can, and only then do candidates and springs carry a feature number
//! ([`crate::Models::wall_features`]).

pub mod bottom;
pub mod cone;
pub mod cylinder;
pub mod hole_plate;
pub mod mesh;
pub mod motion;
pub mod plane;
pub mod pose;

pub use bottom::BottomPlate;
pub use cone::Cone;
pub use cylinder::Cylinder;
pub use hole_plate::{Hole, HolePlate};
pub use mesh::Mesh;
pub use motion::{FrequencySchedule, Kinematics, Translation};
pub use plane::Plane;
pub use pose::Pose;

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

/// What a shape's validation may depend on besides itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContext {
    /// The largest particle radius of the scene, m.
    pub r_max: f64,
    /// The radius of the narrowest confining wall (a cylinder), infinite without one, m:
    /// an opening must fit inside it.
    pub confining_radius: f64,
    /// How far a sphere may move between two neighbour builds, m (the plan's skin): a
    /// wall's candidates for one sphere are those within its radius plus this.
    pub margin: f64,
}

/// Everything about one kind of wall. A new shape is a file implementing this and one
/// line in [`walls!`].
pub trait Shape {
    /// Fingerprint tag of the kind (checkpoints refuse a scene whose walls differ).
    const TAG: u64;
    /// Short name for reports.
    const NAME: &'static str;

    /// Whether a sphere may touch this wall at more than one feature at once.
    fn multi_feature(&self) -> bool {
        false
    }
    /// The radius within which this wall confines the particles (a cylinder's), if it
    /// does: openings of other walls must fit inside the narrowest one.
    fn confining_radius(&self) -> Option<f64> {
        None
    }
    /// Check wall `w` (confining walls are checked first, then the others).
    fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError>;
    /// Check that this shape may rotate about the silo axis.
    fn validate_rotation(&self, _w: usize) -> Result<(), ConfigError> {
        Ok(())
    }
    /// Add the geometry (not runtime state such as a plug) to a checkpoint fingerprint.
    fn fingerprint(&self, h: &mut StateHasher);
    /// The shape as far as its plug lets a sphere see it: `Some` with what the plug
    /// hides set to fixed values (a plugged plate's orifice or holes, which its `near`
    /// and `touch` do not read), `None` where nothing is hidden. Two shapes with the same
    /// form behind the plug settle the same bed ([`crate::World::restore_behind_plugs`]).
    fn behind_plug(&self) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }
    /// Call `feature` for each feature a sphere (centre `rel` relative to the axis point,
    /// radius r) is within `margin` of touching, in increasing order: a feature not named
    /// cannot be touched before the sphere has moved `margin` — in any rotation of the
    /// wall for a shape that is not [`Shape::posed`], at `frame`'s for one that is (the
    /// world then rebuilds the candidates once the wall has turned far enough).
    fn near(&self, rel: DVec3, r: f64, margin: f64, frame: &WallFrame, feature: impl FnMut(u32));
    /// Whether the candidates `near` names depend on the wall's angle (a mesh, which has
    /// no symmetry about the axis), and how far its surface reaches from the axis, m.
    fn posed(&self) -> Option<f64> {
        None
    }
    /// The contact of a sphere (centre `rel`, radius r) with one feature at `frame`.
    fn touch(&self, rel: DVec3, r: f64, feature: u32, frame: &WallFrame) -> Option<WallContact>;
    /// [`Shape::touch`] of each of `features` in turn, each answer given to `each`: the
    /// form the wall loop asks a group of one sphere's candidates in. A shape may write
    /// its own to keep what the features share in registers across the group (a mesh's
    /// centre in its own frame); the answers must be `touch`'s, bit for bit.
    #[inline]
    fn touch_each(
        &self,
        rel: DVec3,
        r: f64,
        features: &[u32],
        frame: &WallFrame,
        mut each: impl FnMut(Option<WallContact>),
    ) {
        for &f in features {
            each(self.touch(rel, r, f, frame));
        }
    }
    /// Whether the wall is the same all along horizontal axis `axis` (0: x, 1: y) for
    /// every sphere whose centre's coordinate on it lies in `span` (m, relative to the
    /// axis point): it names the same features and gives the same contacts at x and at
    /// x ± L. Only such walls may stand in a periodic box ([`crate::periodic`]): a sphere
    /// that re-enters at the other face keeps its wall candidates.
    fn repeats_along(&self, _axis: usize, _span: (f64, f64)) -> bool {
        false
    }
    /// Whether a spring may pass from feature `a` to feature `b` when a sphere moves
    /// from one to the other in a step (they join without a corner between them).
    fn adjacent(&self, _a: u32, _b: u32) -> bool {
        false
    }
}

/// The registration: one line per shape (`Variant(Type)`), writing [`WallShape`] and
/// its dispatch over [`Shape`].
macro_rules! walls {
    ($($(#[$doc:meta])* $variant:ident($ty:ty),)*) => {
        /// The shape of a wall.
        #[derive(Clone, Debug, PartialEq)]
        pub enum WallShape {
            $($(#[$doc])* $variant($ty),)*
        }

        $(impl From<$ty> for WallShape {
            fn from(s: $ty) -> Self {
                WallShape::$variant(s)
            }
        })*

        impl WallShape {
            /// [`Shape::TAG`].
            pub fn tag(&self) -> u64 {
                match self { $(WallShape::$variant(_) => <$ty as Shape>::TAG,)* }
            }
            /// [`Shape::NAME`].
            pub fn name(&self) -> &'static str {
                match self { $(WallShape::$variant(_) => <$ty as Shape>::NAME,)* }
            }
            /// [`Shape::multi_feature`].
            pub fn multi_feature(&self) -> bool {
                match self { $(WallShape::$variant(s) => s.multi_feature(),)* }
            }
            /// [`Shape::confining_radius`].
            pub fn confining_radius(&self) -> Option<f64> {
                match self { $(WallShape::$variant(s) => s.confining_radius(),)* }
            }
            /// [`Shape::validate`].
            pub fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
                match self { $(WallShape::$variant(s) => s.validate(w, ctx),)* }
            }
            /// [`Shape::validate_rotation`].
            pub fn validate_rotation(&self, w: usize) -> Result<(), ConfigError> {
                match self { $(WallShape::$variant(s) => s.validate_rotation(w),)* }
            }
            /// [`Shape::fingerprint`].
            pub fn fingerprint(&self, h: &mut StateHasher) {
                match self { $(WallShape::$variant(s) => s.fingerprint(h),)* }
            }
            /// [`Shape::behind_plug`], the shape itself where the plug hides nothing.
            pub fn behind_plug(&self) -> WallShape {
                match self {
                    $(WallShape::$variant(s) => {
                        s.behind_plug().map_or_else(|| self.clone(), WallShape::$variant)
                    })*
                }
            }
            /// [`Shape::near`].
            #[inline]
            pub fn near(
                &self,
                rel: DVec3,
                r: f64,
                margin: f64,
                frame: &WallFrame,
                feature: impl FnMut(u32),
            ) {
                match self { $(WallShape::$variant(s) => s.near(rel, r, margin, frame, feature),)* }
            }
            /// [`Shape::posed`].
            pub fn posed(&self) -> Option<f64> {
                match self { $(WallShape::$variant(s) => s.posed(),)* }
            }
            /// [`Shape::touch`].
            #[inline]
            pub fn touch(
                &self,
                rel: DVec3,
                r: f64,
                feature: u32,
                frame: &WallFrame,
            ) -> Option<WallContact> {
                match self { $(WallShape::$variant(s) => s.touch(rel, r, feature, frame),)* }
            }
            /// [`Shape::touch_each`].
            #[inline]
            pub fn touch_each(
                &self,
                rel: DVec3,
                r: f64,
                features: &[u32],
                frame: &WallFrame,
                each: impl FnMut(Option<WallContact>),
            ) {
                match self {
                    $(WallShape::$variant(s) => s.touch_each(rel, r, features, frame, each),)*
                }
            }
            /// Whether the wall is a plugged bottom or plate with holes (its runtime
            /// plug, which the checkpoint and the run hash carry).
            pub fn plugged(&self) -> bool {
                match self {
                    WallShape::Bottom(b) => b.plugged,
                    WallShape::HolePlate(p) => p.plugged,
                    _ => false,
                }
            }
            /// [`Shape::repeats_along`].
            pub fn repeats_along(&self, axis: usize, span: (f64, f64)) -> bool {
                match self { $(WallShape::$variant(s) => s.repeats_along(axis, span),)* }
            }
            /// [`Shape::adjacent`].
            pub fn adjacent(&self, a: u32, b: u32) -> bool {
                match self { $(WallShape::$variant(s) => s.adjacent(a, b),)* }
            }
        }
    };
}

walls! {
    /// The lateral wall of the silo.
    Cylinder(Cylinder),
    /// The bottom with its orifice (and plug).
    Bottom(BottomPlate),
    /// A static one-sided plane.
    Plane(Plane),
    /// The inner face of a cone or frustum about the silo axis (a hopper).
    Cone(Cone),
    /// A flat plate with several holes: circular orifices and rectangular slots.
    HolePlate(HolePlate),
    /// A triangle mesh (from STL in the runner): a two-sided shell.
    Mesh(Mesh),
}

/// A change of one wall's runtime state ([`crate::World::change_wall`]): its motion or its
/// removal, set from now on. Engines that hold several worlds (a decomposition's domains,
/// MPI ranks) pass one change to each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallChange {
    /// Turn with this schedule (or stop turning).
    Rotation(Option<FrequencySchedule>),
    /// Move with this translation (or stay in place).
    Translation(Option<Translation>),
    /// Be gone from this time on (or stay).
    Removal(Option<f64>),
}

/// A wall: shape, its own frame, optional rotation about the frame's z axis and
/// translation, material index.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// Geometry, in the wall's own frame.
    pub shape: WallShape,
    /// Where the own frame is in the world (its z axis is the line the wall turns
    /// about); `None`: the world's frame, the wall turns about the silo axis.
    pub pose: Option<Pose>,
    /// Rotation schedule about the own z axis; `None` for a wall that does not turn.
    pub rotation: Option<FrequencySchedule>,
    /// Translation (after the rotation); `None` for a wall that stays in place.
    pub translation: Option<Translation>,
    /// The time from which the wall is gone, s (runtime state, as its motion: a gate
    /// taken out at the opening, a wall removed at a time; `World::change_wall`);
    /// `None` for a wall that stays.
    pub removal: Option<f64>,
    /// Index into the scene's materials (used by [`crate::ContactModel::Mixed`]).
    pub material: u16,
}

impl Wall {
    /// A wall at rest.
    pub fn fixed(shape: WallShape) -> Self {
        Self {
            shape,
            pose: None,
            rotation: None,
            translation: None,
            removal: None,
            material: 0,
        }
    }

    /// A wall of `shape` turning with `rotation` (material 0, no translation).
    pub fn turning(shape: WallShape, rotation: Option<FrequencySchedule>) -> Self {
        Self {
            rotation,
            ..Self::fixed(shape)
        }
    }

    /// Whether the wall moves at some time (turns or translates): its surface has a
    /// velocity then.
    pub fn moves(&self) -> bool {
        self.rotation.is_some() || self.translation.is_some()
    }

    /// Whether the wall is gone at time t (its removal time has come).
    #[inline]
    pub fn gone(&self, t: f64) -> bool {
        self.removal.is_some_and(|at| t >= at)
    }

    /// Check wall `w` (a confining shape was checked already, by the plan's first pass).
    pub fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
        if let Some(p) = &self.pose {
            Pose::validate(p.point().to_array(), p.axis().to_array(), w)?;
        }
        if self.confining_radius().is_none() {
            self.shape.validate(w, ctx)?;
        }
        if self.rotation.is_some() {
            self.shape.validate_rotation(w)?;
        }
        if let Some(s) = &self.rotation {
            s.validate(&alloc::format!("walls[{w}].rotation"))?;
        }
        if let Some(m) = &self.translation {
            m.validate(&alloc::format!("walls[{w}].translation"))?;
        }
        if let Some(at) = self.removal {
            validate_removal(w, at)?;
        }
        Ok(())
    }

    /// Check a rotation schedule set on wall `w` at run time.
    pub fn validate_rotation(&self, w: usize, s: &FrequencySchedule) -> Result<(), ConfigError> {
        s.validate(&alloc::format!("walls[{w}].rotation"))?;
        self.shape.validate_rotation(w)
    }

    /// Add the wall's physics (material and geometry, not the runtime plug, rotation
    /// and translation state) to a checkpoint fingerprint.
    pub fn fingerprint(&self, h: &mut StateHasher) {
        h.word(self.material as u64);
        self.shape.fingerprint(h);
        // Only a posed wall adds words: the fingerprints of earlier scenes are kept.
        if let Some(p) = &self.pose {
            p.fingerprint(h);
        }
    }

    /// The radius within which the wall confines the particles about the silo axis
    /// ([`Shape::confining_radius`]); a posed wall's axis is its own, so it confines none.
    pub fn confining_radius(&self) -> Option<f64> {
        match self.pose {
            None => self.shape.confining_radius(),
            Some(_) => None,
        }
    }

    /// Whether the wall is the same all along horizontal axis `axis` for the spheres
    /// in `span` ([`Shape::repeats_along`]): a wall that turns or has a pose of its own
    /// is not (its shape's symmetry is about its own axes).
    pub fn repeats_along(&self, axis: usize, span: (f64, f64)) -> bool {
        self.rotation.is_none() && self.pose.is_none() && self.shape.repeats_along(axis, span)
    }

    /// The centre of a sphere (`rel`, relative to the world's axis point) in the wall's
    /// own frame at `frame`: less the translation's offset, then into the pose.
    #[inline]
    pub fn own(&self, rel: DVec3, frame: &WallFrame) -> DVec3 {
        let x = rel - frame.offset;
        match &self.pose {
            None => x,
            Some(p) => p.local(x),
        }
    }

    /// The point q of the wall's own frame at angle 0 where `frame` has put it, relative
    /// to the world's axis point: turned by the wall's angle about its own z axis, placed
    /// by its pose, moved by its translation (the inverse of [`Wall::own`] and of the turn
    /// back a mesh makes; for drawing a wall where it is).
    pub fn placed(&self, q: DVec3, frame: &WallFrame) -> DVec3 {
        let p = turn_forward(q, frame);
        let x = match &self.pose {
            None => p,
            Some(pose) => pose.world(p),
        };
        x + frame.offset
    }

    /// A contact found in the own frame, in the world's.
    #[inline]
    pub fn to_world(&self, c: WallContact) -> WallContact {
        match &self.pose {
            None => c,
            Some(p) => WallContact {
                normal: p.vector(c.normal),
                overlap: c.overlap,
            },
        }
    }

    /// The wall's angular velocity Ω â at `frame` (zero for a wall that does not turn),
    /// rad/s.
    pub fn angular_velocity(&self, frame: &WallFrame) -> DVec3 {
        if self.rotation.is_none() {
            return DVec3::ZERO;
        }
        let about_z = DVec3::new(0.0, 0.0, frame.omega);
        match &self.pose {
            None => about_z,
            Some(p) => p.vector(about_z),
        }
    }

    /// The velocity of the wall's surface at the point p (relative to the world's axis
    /// point) at `frame`: v + Ω â × (p − T − c), m/s.
    pub fn velocity_at(&self, frame: &WallFrame, p: DVec3) -> DVec3 {
        let turning = if self.rotation.is_none() {
            DVec3::ZERO
        } else {
            match &self.pose {
                None => Self::surface_velocity(frame, p - frame.offset),
                Some(pose) => {
                    pose.vector(Self::surface_velocity(frame, pose.local(p - frame.offset)))
                }
            }
        };
        if self.translation.is_some() {
            turning + frame.velocity
        } else {
            turning
        }
    }

    /// Call `feature` for each feature a sphere is within `margin` of touching.
    #[inline]
    pub fn near(
        &self,
        rel: DVec3,
        r: f64,
        margin: f64,
        frame: &WallFrame,
        feature: impl FnMut(u32),
    ) {
        self.shape.near(rel, r, margin, frame, feature)
    }

    /// Contact of a sphere (centre `rel` relative to the silo axis point, radius r) with
    /// one feature of the wall.
    #[inline]
    pub fn touch(
        &self,
        rel: DVec3,
        r: f64,
        feature: u32,
        frame: &WallFrame,
    ) -> Option<WallContact> {
        self.shape.touch(rel, r, feature, frame)
    }

    /// [`Wall::touch`] of each of `features` in turn (a group of one sphere's candidates),
    /// each answer given to `each`.
    #[inline]
    pub fn touch_each(
        &self,
        rel: DVec3,
        r: f64,
        features: &[u32],
        frame: &WallFrame,
        each: impl FnMut(Option<WallContact>),
    ) {
        self.shape.touch_each(rel, r, features, frame, each)
    }

    /// Every contact of a sphere (centre `rel` relative to the world's axis point) with
    /// the wall where `frame` puts it, feature by feature in increasing order, normals
    /// in the world's frame (for tools and tests; the force loop goes through the
    /// candidate lists).
    pub fn contacts(
        &self,
        rel: DVec3,
        r: f64,
        frame: &WallFrame,
        mut each: impl FnMut(u32, WallContact),
    ) {
        let own = self.own(rel, frame);
        self.shape.near(own, r, 0.0, frame, |f| {
            if let Some(c) = self.shape.touch(own, r, f, frame) {
                each(f, self.to_world(c));
            }
        });
    }

    /// Surface velocity Ω ẑ × p of the rotation at the point p (relative to the axis in
    /// the wall's translated place, p − T), m/s; a translating wall adds `frame.velocity`.
    #[inline]
    pub fn surface_velocity(frame: &WallFrame, p: DVec3) -> DVec3 {
        DVec3::new(-frame.omega * p.y, frame.omega * p.x, 0.0)
    }

    /// Short name for reports.
    pub fn kind_name(&self) -> &'static str {
        self.shape.name()
    }
}

/// The vector v turned by `frame`'s angle about z: (cos v.x − sin v.y, sin v.x + cos v.y,
/// v.z).
#[inline]
pub(crate) fn turn_forward(v: DVec3, frame: &WallFrame) -> DVec3 {
    DVec3::new(
        frame.cos * v.x - frame.sin * v.y,
        frame.sin * v.x + frame.cos * v.y,
        v.z,
    )
}

/// Check the removal time `at` of wall `w`: finite and ≥ 0 s.
pub fn validate_removal(w: usize, at: f64) -> Result<(), ConfigError> {
    if at.is_finite() && at >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            alloc::format!("walls[{w}].removal"),
            at,
            "a finite time >= 0 s",
        ))
    }
}
