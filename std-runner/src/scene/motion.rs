//! How a scene's walls move: the bottom's `[rotation]` and `[vibration]`, and a wall's own
//! `rotation` and `vibration`
//! (`[[planes]]`, `[[cones]]`, `[[meshes]]`), each a frequency schedule from the opening or
//! from t = 0, and for a wall of its own the line it turns about (an axis through a point:
//! a paddle on a horizontal shaft, a tilted turning floor, a drum), which the kernel takes
//! as the wall's pose (`silodem_core::Pose`: the wall's shape given in its own frame).

use crate::ranges::check;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::{ConfigError, FrequencySchedule, Pose};

/// A rotation: the bottom's `[rotation]`, or a wall's own `rotation`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotationSpec {
    /// Frequency f, Hz (0: static), positive counter-clockwise about the axis.
    #[serde(default)]
    pub frequency: f64,
    /// Reach f in this time from the opening (0: a step), s.
    #[serde(default)]
    pub ramp_time: f64,
    /// Rotate during the fill too (from t = 0).
    #[serde(default)]
    pub during_fill: bool,
    /// The direction of the axis it turns about (a wall's own rotation only; normalised;
    /// absent: the silo axis, +z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// A point of that axis, m (a wall's own rotation only; absent: the centre of the
    /// bottom plate, the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<[f64; 3]>,
}

impl RotationSpec {
    /// The schedule when the rotation starts at `t0`.
    pub fn schedule_from(&self, t0: f64) -> FrequencySchedule {
        if self.ramp_time > 0.0 {
            FrequencySchedule::Ramp {
                start: t0,
                end: t0 + self.ramp_time,
                frequency: self.frequency,
            }
        } else {
            FrequencySchedule::Step {
                start: t0,
                frequency: self.frequency,
            }
        }
    }

    /// Whether it turns at all.
    pub fn turns(&self) -> bool {
        self.frequency != 0.0
    }

    /// The ranges of the schedule, the axis and the point; `field` names the table
    /// (`rotation`, `meshes[2].rotation`).
    pub fn check(&self, field: &str) -> Result<(), ConfigError> {
        check(
            self.frequency.is_finite() && self.frequency.abs() <= 100.0,
            &format!("{field}.frequency"),
            self.frequency,
            "|f| <= 100 Hz",
        )?;
        check(
            self.ramp_time.is_finite() && self.ramp_time >= 0.0,
            &format!("{field}.ramp_time"),
            self.ramp_time,
            "a finite time >= 0 s",
        )?;
        if let Some(a) = self.axis {
            let v = DVec3::from_array(a);
            check(
                v.is_finite() && v.length() > 0.0,
                &format!("{field}.axis"),
                format!("{a:?}"),
                "a finite vector other than 0 (it is normalised)",
            )?;
        }
        if let Some(p) = self.point {
            check(
                p.iter().all(|x| x.is_finite()),
                &format!("{field}.point"),
                format!("{p:?}"),
                "finite coordinates, m",
            )?;
        }
        Ok(())
    }

    /// The unit axis (+z when absent).
    pub fn unit_axis(&self) -> DVec3 {
        let a = DVec3::from_array(self.axis.unwrap_or([0.0, 0.0, 1.0]));
        a / a.length()
    }

    /// Whether the line differs from the silo axis (then the wall needs a pose).
    pub fn off_axis(&self) -> bool {
        let a = self.unit_axis();
        let p = self.point.unwrap_or([0.0; 3]);
        !(a.x == 0.0 && a.y == 0.0 && a.z > 0.0 && p[0] == 0.0 && p[1] == 0.0)
    }

    /// The wall's pose: its own frame's z the axis, through the point (`None` on the
    /// silo axis, where the wall's own frame is the silo's).
    pub fn pose(&self) -> Option<Pose> {
        self.off_axis()
            .then(|| Pose::new(self.point.unwrap_or([0.0; 3]), self.unit_axis().to_array()))
    }
}

/// A vibration: the bottom's `[vibration]`, or a wall's own `vibration`. For the bottom: a sinusoidal displacement A d sin(2π f (t − t₀)) of the
/// plate (with its orifice and plug) from the opening t₀, or from t = 0 with
/// `during_fill` (`silodem_core::Translation::Vibration`); it combines with
/// `[rotation]` (the plate turns about the axis and moves with the vibration).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VibrationSpec {
    /// Amplitude A, m (0: no vibration).
    #[serde(default)]
    pub amplitude: f64,
    /// Frequency f, Hz.
    #[serde(default)]
    pub frequency: f64,
    /// Direction d (normalised; vertical by default).
    #[serde(default = "vertical")]
    pub direction: [f64; 3],
    /// Vibrate during the fill too (from t = 0).
    #[serde(default)]
    pub during_fill: bool,
    /// Stop after this long from its start, s (none: until the end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
}

fn vertical() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

impl Default for VibrationSpec {
    fn default() -> Self {
        Self {
            amplitude: 0.0,
            frequency: 0.0,
            direction: vertical(),
            during_fill: false,
            duration: None,
        }
    }
}

impl VibrationSpec {
    /// Whether it does not vibrate (amplitude 0).
    pub fn is_off(&self) -> bool {
        self.amplitude == 0.0
    }

    /// The wall's translation when the vibration starts at `t0` (`None` when off).
    pub fn translation_from(&self, t0: f64) -> Option<silodem_core::Translation> {
        if self.is_off() {
            return None;
        }
        let d = DVec3::from_array(self.direction);
        Some(silodem_core::Translation::Vibration {
            amplitude: self.amplitude,
            frequency: self.frequency,
            direction: (d / d.length()).to_array(),
            start: t0,
            stop: self.duration.map_or(f64::INFINITY, |d| t0 + d),
        })
    }

    /// The ranges of the vibration itself; `field` names the table (`vibration`,
    /// `cones[0].vibration`).
    pub fn check(&self, field: &str) -> Result<(), ConfigError> {
        check(
            self.amplitude.is_finite() && self.amplitude >= 0.0,
            &format!("{field}.amplitude"),
            self.amplitude,
            "a finite length >= 0 m (0: none)",
        )?;
        if self.is_off() {
            return Ok(());
        }
        check(
            self.frequency.is_finite() && self.frequency > 0.0 && self.frequency <= 1000.0,
            &format!("{field}.frequency"),
            self.frequency,
            "0 < f <= 1000 Hz",
        )?;
        let d = DVec3::from_array(self.direction);
        check(
            d.is_finite() && d.length() > 0.0,
            &format!("{field}.direction"),
            format!("{:?}", self.direction),
            "a finite vector other than 0 (it is normalised)",
        )?;
        let speed = 2.0 * std::f64::consts::PI * self.frequency * self.amplitude;
        let max = silodem_core::walls::motion::MAX_WALL_SPEED;
        check(
            speed <= max,
            &format!("{field}.amplitude"),
            self.amplitude,
            &format!(
                "A <= {:.3e} m at f = {} Hz (a peak speed 2 pi f A of at most {max} m/s)",
                max / (2.0 * std::f64::consts::PI * self.frequency),
                self.frequency,
            ),
        )?;
        check_duration(self.duration, field)
    }
}

/// A wall's own `translation`: a constant velocity from the opening (or from t = 0 with
/// `during_fill`), for `duration` or to the end (`silodem_core::Translation::Linear`): a
/// slide gate drawn aside, a piston, a moving obstacle. The wall stays where it got to.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Move during the fill too (from t = 0).
    #[serde(default)]
    pub during_fill: bool,
    /// Stop after this long from its start, s (none: until the end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
}

impl LinearSpec {
    /// The ranges; `field` names the table (`meshes[0].translation`).
    pub fn check(&self, field: &str) -> Result<(), ConfigError> {
        let v = DVec3::from_array(self.velocity);
        let max = silodem_core::walls::motion::MAX_WALL_SPEED;
        check(
            v.is_finite() && v.length() <= max,
            &format!("{field}.velocity"),
            format!("{:?}", self.velocity),
            &format!("finite, at most {max} m/s"),
        )?;
        check_duration(self.duration, field)
    }
}

/// How a wall translates: its vibration or its constant velocity (a wall has one
/// translation; the kernel's `Translation`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Moving<'a> {
    /// `vibration` (the bottom's `[vibration]`).
    Vibration(&'a VibrationSpec),
    /// `translation`.
    Linear(&'a LinearSpec),
}

impl Moving<'_> {
    /// Whether it moves during the fill (from t = 0).
    pub fn during_fill(&self) -> bool {
        match self {
            Moving::Vibration(v) => v.during_fill,
            Moving::Linear(l) => l.during_fill,
        }
    }

    /// The kernel's translation when it starts at `t0`.
    pub fn translation_from(&self, t0: f64) -> Option<silodem_core::Translation> {
        match self {
            Moving::Vibration(v) => v.translation_from(t0),
            Moving::Linear(l) => Some(silodem_core::Translation::Linear {
                velocity: l.velocity,
                start: t0,
                stop: l.duration.map_or(f64::INFINITY, |d| t0 + d),
            }),
        }
    }

    /// What the plan says of it.
    pub fn describe(&self) -> String {
        match self {
            Moving::Vibration(_) => "vibrates".into(),
            Moving::Linear(l) => format!("moves at {:?} m/s", l.velocity),
        }
    }
}

/// A wall's own `vibration` and `translation` (one or the other; `field` names the wall).
pub fn check_moving(
    vibration: &Option<VibrationSpec>,
    translation: &Option<LinearSpec>,
    field: &str,
) -> Result<(), ConfigError> {
    if let Some(v) = vibration {
        v.check(&format!("{field}.vibration"))?;
    }
    if let Some(l) = translation {
        check(
            vibration.is_none(),
            &format!("{field}.translation"),
            format!("{:?}", l.velocity),
            "absent where the wall vibrates (a wall has one translation)",
        )?;
        l.check(&format!("{field}.translation"))?;
    }
    Ok(())
}

/// A motion's `duration` (`field` names the motion's table): absent, or a finite time > 0.
fn check_duration(duration: Option<f64>, field: &str) -> Result<(), ConfigError> {
    match duration {
        Some(t) => check(
            t.is_finite() && t > 0.0,
            &format!("{field}.duration"),
            t,
            "a finite time > 0 s",
        ),
        None => Ok(()),
    }
}

/// A wall's own `rotation` and the bottom's `turning` flag, which is the older way of
/// saying "turn with the bottom" (one or the other; `field` names the wall).
pub fn check_own(
    own: &Option<RotationSpec>,
    turning: bool,
    field: &str,
) -> Result<(), ConfigError> {
    if let Some(r) = own {
        check(
            !turning,
            &format!("{field}.turning"),
            "true with a rotation of its own",
            "false (or absent) where the wall has its own rotation table",
        )?;
        r.check(&format!("{field}.rotation"))?;
    }
    Ok(())
}

/// The triangles of a mesh in the own frame of `pose`.
pub fn triangles_in(pose: &Pose, triangles: &[[[f64; 3]; 3]]) -> Vec<[[f64; 3]; 3]> {
    triangles
        .iter()
        .map(|t| t.map(|v| pose.local(DVec3::from_array(v)).to_array()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_on_the_silo_axis_needs_no_pose() {
        let on_axis = RotationSpec {
            frequency: 1.0,
            point: Some([0.0, 0.0, 0.3]),
            ..RotationSpec::default()
        };
        assert!(on_axis.pose().is_none());
        let shaft = RotationSpec {
            axis: Some([2.0, 0.0, 0.0]),
            point: Some([0.0, 0.0, 0.1]),
            ..on_axis.clone()
        };
        let pose = shaft.pose().expect("a horizontal shaft is off the axis");
        assert_eq!(pose.axis(), DVec3::X);
        // A point on the shaft is on the own frame's z axis.
        let p = pose.local(DVec3::new(0.25, 0.0, 0.1));
        assert!(p.x.abs() < 1e-15 && p.y.abs() < 1e-15 && (p.z - 0.25).abs() < 1e-15);
        let down = RotationSpec {
            axis: Some([0.0, 0.0, -1.0]),
            ..RotationSpec::default()
        };
        assert!(down.off_axis(), "turning about −z is not the silo's sense");
    }

    #[test]
    fn bad_rotations_name_their_field() {
        let r = RotationSpec {
            axis: Some([0.0; 3]),
            ..RotationSpec::default()
        };
        assert_eq!(
            r.check("meshes[1].rotation").unwrap_err().field,
            "meshes[1].rotation.axis"
        );
        let e = check_own(&Some(RotationSpec::default()), true, "cones[0]").unwrap_err();
        assert_eq!(e.field, "cones[0].turning");
        let r = RotationSpec {
            frequency: 200.0,
            ..RotationSpec::default()
        };
        assert_eq!(r.check("rotation").unwrap_err().field, "rotation.frequency");
    }
}
