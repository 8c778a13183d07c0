//! `[[discharge.outlets]]`: where the discharge takes particles out of the run — below a
//! height (a half-space under the bottom plate) or inside a box (a collecting bin under
//! the orifice, a sink) — each removed particle counted as an exit (M(t), Q, clogs).
//! `discharge.removal_depth` is the shorthand for one outlet below the bottom plate; a
//! scene gives one or the other. An outlet lies below the bottom plate and, for a box,
//! under the orifice, so that the particles that leave through it can reach it.

use super::{SiloShape, SiloSpec};
use crate::ranges::{check, shape_field};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::ConfigError;

/// The shape of an outlet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutletShape {
    /// Every centre below `height`.
    Below,
    /// Every centre strictly inside the box from `min` to `max`.
    Box,
}

/// One entry of `[[discharge.outlets]]`; the fields the other shape uses must be absent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutletSpec {
    /// `"below"` or `"box"`.
    pub shape: OutletShape,
    /// Below: the height under which a centre is out, m above the bottom plate (< 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// Box: its lower corner (x, y, z), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 3]>,
    /// Box: its upper corner (x, y, z), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 3]>,
}

/// A checked outlet, in the silo's frame (the bottom plate at z = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutletRegion {
    /// Centres with z < the height.
    Below(f64),
    /// Centres with min < p < max on every axis.
    Box(DVec3, DVec3),
}

impl OutletRegion {
    /// Whether a centre at `p` is out.
    #[inline]
    pub fn contains(&self, p: DVec3) -> bool {
        match *self {
            OutletRegion::Below(height) => p.z < height,
            OutletRegion::Box(lo, hi) => p.cmpgt(lo).all() && p.cmplt(hi).all(),
        }
    }

    /// When every outlet of `outlets` is a half-space below a height, the highest height:
    /// a centre is then out exactly when its z is below it (the outflow's test of z alone,
    /// as fast as the shorthand's single comparison).
    pub fn below_only(outlets: &[OutletRegion]) -> Option<f64> {
        outlets.iter().try_fold(f64::NEG_INFINITY, |h, o| match *o {
            OutletRegion::Below(z) => Some(crate::maths::max(h, z)),
            OutletRegion::Box(..) => None,
        })
    }

    /// Its highest point, m above the bottom plate.
    pub fn top(&self) -> f64 {
        match *self {
            OutletRegion::Below(height) => height,
            OutletRegion::Box(_, hi) => hi.z,
        }
    }
}

impl OutletSpec {
    /// The `k`-th entry checked for `silo` (its fields, below the bottom plate, a box
    /// under the orifice), as an [`OutletRegion`].
    pub fn outlet(&self, k: usize, silo: &SiloSpec) -> Result<OutletRegion, ConfigError> {
        let field = |name: &str| format!("discharge.outlets[{k}].{name}");
        let unused = |name: &str, given: bool| shape_field(&field(name), given, false, self.word());
        let need = |name: &str, given: bool| shape_field(&field(name), given, true, self.word());
        match self.shape {
            OutletShape::Below => {
                unused("min", self.min.is_some())?;
                unused("max", self.max.is_some())?;
                need("height", self.height.is_some())?;
                let h = self.height.unwrap_or_default();
                check(
                    h.is_finite() && h < 0.0,
                    &field("height"),
                    h,
                    "a finite height < 0 m (below the bottom plate)",
                )?;
                Ok(OutletRegion::Below(h))
            }
            OutletShape::Box => {
                unused("height", self.height.is_some())?;
                need("min", self.min.is_some())?;
                need("max", self.max.is_some())?;
                let (lo, hi) = (self.min.unwrap_or_default(), self.max.unwrap_or_default());
                for (name, c) in [("min", lo), ("max", hi)] {
                    check(
                        c.iter().all(|x| x.is_finite()),
                        &field(name),
                        format!("{c:?}"),
                        "finite coordinates, m",
                    )?;
                }
                check(
                    (0..3).all(|i| hi[i] > lo[i]),
                    &field("max"),
                    format!("{hi:?}"),
                    &format!("above min = {lo:?} on every axis"),
                )?;
                check(
                    hi[2] <= 0.0,
                    &field("max"),
                    format!("{hi:?}"),
                    "z <= 0 m (a box below the bottom plate)",
                )?;
                let (reach, orifice) = under_orifice(silo, [lo[0], lo[1]], [hi[0], hi[1]]);
                check(
                    reach,
                    &field("max"),
                    format!("a box over x, y from {:?} to {:?}", &lo[..2], &hi[..2]),
                    &format!(
                        "a box under the orifice, which no particle reaches otherwise ({orifice})"
                    ),
                )?;
                Ok(OutletRegion::Box(
                    DVec3::from_array(lo),
                    DVec3::from_array(hi),
                ))
            }
        }
    }

    fn word(&self) -> &'static str {
        match self.shape {
            OutletShape::Below => "below",
            OutletShape::Box => "box",
        }
    }
}

/// Whether the (x, y) rectangle from `lo` to `hi` overlaps the silo's orifice seen from
/// below (a cylinder's disc, a bin's slot across its depth), and the orifice in words.
fn under_orifice(silo: &SiloSpec, lo: [f64; 2], hi: [f64; 2]) -> (bool, String) {
    let [ox, oy] = silo.orifice_offset;
    let r = 0.5 * silo.orifice_diameter;
    match silo.shape {
        SiloShape::Cylinder => {
            // The rectangle's point closest to the disc's centre.
            let dx = crate::maths::clamp(ox, lo[0], hi[0]) - ox;
            let dy = crate::maths::clamp(oy, lo[1], hi[1]) - oy;
            (
                libm::hypot(dx, dy) < r,
                format!("a disc of radius {r} m about [{ox}, {oy}]"),
            )
        }
        SiloShape::Bin => {
            let half = 0.5 * silo.depth;
            (
                lo[0] < ox + r && hi[0] > ox - r && lo[1] < half && hi[1] > -half,
                format!(
                    "a slot {} m wide about x = {ox} m, |y| < {half} m",
                    silo.orifice_diameter
                ),
            )
        }
    }
}
