//! The scene's walls beyond the silo's own: `[[walls]]` entries, each a `shape` — a plane,
//! a cone or frustum about the silo axis, a triangle mesh from an STL file — with its
//! material, its motion and its removal; and the shorthand tables `[[planes]]`,
//! `[[cones]]` and `[[meshes]]`, whose entries are the same but for `shape`, which their
//! table names. One type for the four tables: the motion fields, their checks, the
//! kernel's wall and the names errors give are written once ([`SceneWall`]).

use super::motion::{self, LinearSpec, Moving, RotationSpec, VibrationSpec};
use super::stl;
use crate::ranges::check;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::{ConfigError, Plane, Pose, Wall, WallShape};

/// A wall's `shape` (`[[walls]]`), or the kind its shorthand table names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// A one-sided plane (`point`, `normal`).
    Plane,
    /// A cone or frustum about the silo axis, a shell with two faces (`bottom_height`,
    /// `bottom_radius`, `top_height`, `top_radius`).
    Cone,
    /// A triangle mesh read from an STL file, a shell with two faces (`stl`, `scale`,
    /// `offset`).
    Mesh,
}

impl WallKind {
    /// The shorthand table whose entries are walls of this kind.
    pub fn table(self) -> &'static str {
        match self {
            WallKind::Plane => "planes",
            WallKind::Cone => "cones",
            WallKind::Mesh => "meshes",
        }
    }

    /// The value of `shape` that names it.
    fn word(self) -> &'static str {
        match self {
            WallKind::Plane => "plane",
            WallKind::Cone => "cone",
            WallKind::Mesh => "mesh",
        }
    }

    /// The fields of its shape, each with what it must be.
    fn fields(self) -> &'static [(&'static str, &'static str)] {
        match self {
            WallKind::Plane => &[
                ("point", "a point [x, y, z] of the plane, m"),
                ("normal", "the unit normal [x, y, z] into the free side"),
            ],
            WallKind::Cone => &[
                (
                    "bottom_height",
                    "the lower circle's height above the bottom plate, m",
                ),
                ("bottom_radius", "the lower circle's radius, m"),
                ("top_height", "the upper circle's height, m"),
                ("top_radius", "the upper circle's radius, m"),
            ],
            WallKind::Mesh => &[("stl", "the STL file, relative to the scene file")],
        }
    }

    /// The optional fields of its shape.
    fn optional(self) -> &'static [&'static str] {
        match self {
            WallKind::Mesh => &["scale", "offset"],
            _ => &[],
        }
    }

    const ALL: [WallKind; 3] = [WallKind::Plane, WallKind::Cone, WallKind::Mesh];
}

/// One wall: an entry of `[[walls]]`, `[[planes]]`, `[[cones]]` or `[[meshes]]`. The
/// fields of the other shapes must be absent ([`SceneWall::check`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// `[[walls]]`: `"plane"`, `"cone"` or `"mesh"`; absent in the shorthand tables, whose
    /// name says it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<WallKind>,
    /// Plane: a point of the plane, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
    /// Plane: unit normal into the free side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    /// Cone: height of the lower circle above the bottom plate, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bottom_height: Option<f64>,
    /// Cone: radius of the lower circle, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bottom_radius: Option<f64>,
    /// Cone: height of the upper circle, m (at least `bottom_height`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_height: Option<f64>,
    /// Cone: radius of the upper circle, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_radius: Option<f64>,
    /// Mesh: the STL file (ASCII or binary), relative to the scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stl: Option<String>,
    /// Mesh: factor from the file's unit to metres (0.001 for a file in mm; default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Mesh: added to every corner after scaling, m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// Material index.
    #[serde(default)]
    pub material: u16,
    /// Cone or mesh: turn with the bottom (`[rotation]`, from the opening or during the
    /// fill) about the silo axis.
    #[serde(default, skip_serializing_if = "super::is_false")]
    pub turning: bool,
    /// Its own rotation (`rotation = { frequency, ramp_time, during_fill, axis, point }`):
    /// from the opening, or from t = 0 with `during_fill`, about the line through `point`
    /// along `axis` — a plane about its normal (default: through its point), a cone
    /// about the silo axis only, a mesh about any line (default: the silo axis); not with
    /// `turning`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<RotationSpec>,
    /// Its own vibration (`vibration = { amplitude, frequency, direction, during_fill,
    /// duration }`, as the bottom's `[vibration]`): from the opening, or from t = 0 with
    /// `during_fill`; with a rotation it turns and moves at once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vibration: Option<VibrationSpec>,
    /// Its own constant velocity (`translation = { velocity, during_fill, duration }`),
    /// instead of a vibration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<LinearSpec>,
    /// Taken out this long after the opening, s (0: at the opening; absent: it stays):
    /// a gate that holds the bed a while, a wall removed during the discharge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remove_after: Option<f64>,
}

impl WallSpec {
    /// Whether the field `name` of a shape is given.
    fn given(&self, name: &str) -> bool {
        match name {
            "point" => self.point.is_some(),
            "normal" => self.normal.is_some(),
            "bottom_height" => self.bottom_height.is_some(),
            "bottom_radius" => self.bottom_radius.is_some(),
            "top_height" => self.top_height.is_some(),
            "top_radius" => self.top_radius.is_some(),
            "stl" => self.stl.is_some(),
            "scale" => self.scale.is_some(),
            "offset" => self.offset.is_some(),
            _ => unreachable!("{name} is no shape field"),
        }
    }

    /// A mesh's scale (default 1).
    pub fn mesh_scale(&self) -> f64 {
        self.scale.unwrap_or(1.0)
    }

    /// A mesh's offset (default 0).
    pub fn mesh_offset(&self) -> [f64; 3] {
        self.offset.unwrap_or([0.0; 3])
    }

    /// Its own translation: the vibration, else the constant velocity.
    pub fn moving(&self) -> Option<Moving<'_>> {
        match (&self.vibration, &self.translation) {
            (Some(v), _) => Some(Moving::Vibration(v)),
            (None, Some(l)) => Some(Moving::Linear(l)),
            (None, None) => None,
        }
    }

    /// The wall as the fill sees it: no removal (it acts from the opening on), and its
    /// own motions only where they run during the fill (a rotation's line stays: it is the
    /// wall's pose).
    pub fn for_fill(&mut self) {
        self.remove_after = None;
        if let Some(r) = self.rotation.as_mut().filter(|r| !r.during_fill) {
            r.frequency = 0.0;
            r.ramp_time = 0.0;
        }
        if self.vibration.as_ref().is_some_and(|v| !v.during_fill) {
            self.vibration = None;
        }
        if self.translation.as_ref().is_some_and(|l| !l.during_fill) {
            self.translation = None;
        }
    }
}

/// One of the scene's walls with its kind and its name in the scene (`planes[0]`,
/// `walls[2]`): what checks, builds the kernel's wall and names errors.
#[derive(Clone, Copy, Debug)]
pub struct SceneWall<'a> {
    /// The table and index, as errors name the wall's fields.
    pub table: &'static str,
    /// Index in its table.
    pub index: usize,
    /// Its kind: the table's, or `[[walls]]`' `shape` (`None` when not given there).
    pub kind: Option<WallKind>,
    /// The entry.
    pub spec: &'a WallSpec,
}

impl<'a> SceneWall<'a> {
    /// The name of the wall's field `key` (`planes[0].normal`).
    pub fn field(&self, key: &str) -> String {
        format!("{}[{}].{key}", self.table, self.index)
    }

    /// The wall's name (`cones[1]`).
    pub fn name(&self) -> String {
        format!("{}[{}]", self.table, self.index)
    }

    /// Its kind, once [`SceneWall::check`] passed.
    fn kind_checked(&self) -> Result<WallKind, ConfigError> {
        self.kind.ok_or_else(|| {
            ConfigError::new(
                self.field("shape"),
                "absent",
                "\"plane\", \"cone\" or \"mesh\"",
            )
        })
    }

    /// The shape's fields (each of its own given, none of another shape's, `shape` only
    /// in `[[walls]]`), the motion (one rotation, one translation; a plane about its
    /// normal, a cone about the silo axis) and a mesh's scale and offset.
    pub fn check(&self) -> Result<(), ConfigError> {
        let s = self.spec;
        if self.table != "walls" {
            check(
                s.shape.is_none(),
                &self.field("shape"),
                format!("{:?}", s.shape.map(WallKind::word).unwrap_or_default()),
                &format!(
                    "absent in [[{}]] (its table names the shape; [[walls]] takes `shape`)",
                    self.table
                ),
            )?;
        }
        let kind = self.kind_checked()?;
        for &(name, what) in kind.fields() {
            check(s.given(name), &self.field(name), "absent", what)?;
        }
        for other in WallKind::ALL.into_iter().filter(|&k| k != kind) {
            let names = other.fields().iter().map(|f| f.0);
            for name in names.chain(other.optional().iter().copied()) {
                check(
                    !s.given(name),
                    &self.field(name),
                    "given",
                    &format!(
                        "absent for a {} (a field of a {})",
                        kind.word(),
                        other.word()
                    ),
                )?;
            }
        }
        if kind == WallKind::Plane {
            check(
                !s.turning,
                &self.field("turning"),
                "true",
                "false or absent: a plane turns by a rotation of its own, about its normal",
            )?;
        }
        motion::check_own(&s.rotation, s.turning, &self.name())?;
        match (kind, &s.rotation) {
            (WallKind::Plane, Some(r)) => {
                if let (Some(a), Some(n)) = (r.axis, s.normal) {
                    let (a, n) = (DVec3::from_array(a), DVec3::from_array(n));
                    check(
                        a.cross(n).length() <= 1e-9 * a.length() * n.length(),
                        &self.field("rotation.axis"),
                        format!("{:?}", a.to_array()),
                        &format!(
                            "parallel to the plane's normal {:?} (a plane turns about its normal)",
                            n.to_array()
                        ),
                    )?;
                }
            }
            (WallKind::Cone, Some(r)) => {
                // Name what takes the line off the axis: the axis's direction, or the point.
                let a = r.unit_axis();
                let (key, value) = if a.x != 0.0 || a.y != 0.0 || a.z < 0.0 {
                    ("axis", format!("{:?}", r.axis.unwrap_or_default()))
                } else {
                    ("point", format!("{:?}", r.point.unwrap_or_default()))
                };
                check(
                    !r.off_axis(),
                    &self.field(&format!("rotation.{key}")),
                    value,
                    "the silo axis, +z through x = y = 0 (a cone turns about its own axis)",
                )?;
            }
            _ => {}
        }
        motion::check_moving(&s.vibration, &s.translation, &self.name())?;
        if kind == WallKind::Mesh {
            let scale = s.mesh_scale();
            check(
                scale.is_finite() && scale > 0.0,
                &self.field("scale"),
                scale,
                "a finite factor > 0",
            )?;
            let offset = s.mesh_offset();
            check(
                offset.iter().all(|x| x.is_finite()),
                &self.field("offset"),
                format!("{offset:?}"),
                "finite coordinates, m",
            )?;
        }
        if let Some(after) = s.remove_after {
            check(
                after.is_finite() && after >= 0.0,
                &self.field("remove_after"),
                after,
                "a finite time >= 0 s after the opening",
            )?;
        }
        Ok(())
    }

    /// The rotation it turns with: the bottom's (`turning`) or its own.
    pub fn rotation(&self, bottom: &'a RotationSpec) -> Option<&'a RotationSpec> {
        if self.spec.turning {
            Some(bottom)
        } else {
            self.spec.rotation.as_ref()
        }
    }

    /// A plane's kernel plane, and its pose when it turns about a line off the silo axis:
    /// then the plane is given in the frame of that line (its normal ±z there, through
    /// the point's height along it).
    fn placed_plane(&self, point: [f64; 3], normal: [f64; 3]) -> (Plane, Option<Pose>) {
        let plane = Plane { point, normal };
        let Some(r) = &self.spec.rotation else {
            return (plane, None);
        };
        let n = DVec3::from_array(normal);
        let n = n / n.length();
        let line = RotationSpec {
            axis: Some(r.axis.unwrap_or(n.to_array())),
            point: Some(r.point.unwrap_or(point)),
            ..r.clone()
        };
        let Some(pose) = line.pose() else {
            return (plane, None);
        };
        let up = if pose.local_vector(n).z > 0.0 {
            1.0
        } else {
            -1.0
        };
        let height = pose.local(DVec3::from_array(point)).z;
        let plane = Plane {
            point: [0.0, 0.0, height],
            normal: [0.0, 0.0, up],
        };
        (plane, Some(pose))
    }

    /// A cone's kernel shape.
    pub fn cone(&self) -> Option<silodem_core::Cone> {
        let s = self.spec;
        Some(silodem_core::Cone {
            bottom_height: s.bottom_height?,
            bottom_radius: s.bottom_radius?,
            top_height: s.top_height?,
            top_radius: s.top_radius?,
        })
    }

    /// A mesh's triangles in the silo's frame, m (read from its STL file).
    pub fn triangles(&self) -> Result<Vec<stl::Triangle>, ConfigError> {
        let path = self.spec.stl.as_deref().ok_or_else(|| {
            ConfigError::new(self.field("stl"), "absent", "the STL file of a mesh")
        })?;
        stl::read(
            path,
            self.spec.mesh_scale(),
            self.spec.mesh_offset(),
            &self.field("stl"),
        )
    }

    /// The kernel's wall: its shape (in the frame of its own line when it turns about one
    /// off the silo axis), its pose and its material; at rest, present (the motions and
    /// the removal are set by their schedules, `Scene::config` and `run::fill`).
    pub fn wall(&self) -> Result<Wall, ConfigError> {
        let s = self.spec;
        let absent = |key: &str| ConfigError::new(self.field(key), "absent", "given");
        let (shape, pose) = match self.kind_checked()? {
            WallKind::Plane => {
                let point = s.point.ok_or_else(|| absent("point"))?;
                let normal = s.normal.ok_or_else(|| absent("normal"))?;
                let (plane, pose) = self.placed_plane(point, normal);
                (WallShape::Plane(plane), pose)
            }
            WallKind::Cone => (
                WallShape::Cone(self.cone().ok_or_else(|| absent("bottom_height"))?),
                None,
            ),
            WallKind::Mesh => {
                let triangles = self.triangles()?;
                // A mesh turning about a line of its own is given in that line's frame.
                let pose = s.rotation.as_ref().and_then(RotationSpec::pose);
                let triangles = match &pose {
                    Some(pose) => motion::triangles_in(pose, &triangles),
                    None => triangles,
                };
                (WallShape::Mesh(silodem_core::Mesh::new(&triangles)), pose)
            }
        };
        Ok(Wall {
            shape,
            rotation: None,
            translation: None,
            pose,
            removal: None,
            material: s.material,
        })
    }
}
