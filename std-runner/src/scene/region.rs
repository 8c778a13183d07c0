//! `fill.region`: where the fill inserts its particles when not over the silo's whole
//! cross-section — a narrower cylinder (an inlet pouring a heap) or a box, between two
//! heights — drawn from the same counters as the silo's own region, with the same
//! overlap rejection (`run::fill::insert_particles`). The region must lie inside the
//! silo's walls and above its bottom.

use super::{SiloShape, SiloSpec};
use crate::ranges::{check, shape_field};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::ConfigError;

/// The shape of a fill region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RegionShape {
    /// A vertical cylinder of `radius` about `centre`.
    Cylinder,
    /// A box from `min` to `max` (x, y).
    Box,
}

/// `fill.region`; the fields the other shape uses must be absent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FillRegion {
    /// `"cylinder"` or `"box"`.
    pub shape: RegionShape,
    /// Cylinder: its axis's (x, y), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<[f64; 2]>,
    /// Cylinder: its radius, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Box: its lower (x, y) corner, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 2]>,
    /// Box: its upper (x, y) corner, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 2]>,
    /// The lowest height of a sphere's surface, m above the bottom plate.
    pub bottom: f64,
    /// The highest height of a sphere's surface, m.
    pub top: f64,
}

const FIELD: &str = "fill.region";

impl FillRegion {
    /// Check the region for `silo` and spheres of radius up to `r_max`: the shape's own
    /// fields, room for a sphere, and every point inside the silo's walls and above its
    /// bottom.
    pub fn check(&self, silo: &SiloSpec, r_max: f64) -> Result<(), ConfigError> {
        let unused = |name: &str, given: bool, shape: &str| {
            shape_field(&format!("{FIELD}.{name}"), given, false, shape)
        };
        let need = |name: &str, given: bool, shape: &str| {
            shape_field(&format!("{FIELD}.{name}"), given, true, shape)
        };
        check(
            self.bottom.is_finite() && self.bottom >= 0.0,
            &format!("{FIELD}.bottom"),
            self.bottom,
            "a finite height >= 0 m (above the bottom plate)",
        )?;
        check(
            self.top.is_finite() && self.top >= self.bottom + 2.0 * r_max,
            &format!("{FIELD}.top"),
            self.top,
            &format!(
                "a finite height >= bottom + the largest diameter = {} m",
                self.bottom + 2.0 * r_max
            ),
        )?;
        // The corners of its cross-section (a cylinder's: its four extreme points).
        let corners: Vec<[f64; 2]> = match self.shape {
            RegionShape::Cylinder => {
                unused("min", self.min.is_some(), "cylinder")?;
                unused("max", self.max.is_some(), "cylinder")?;
                need("radius", self.radius.is_some(), "cylinder")?;
                let rho = self.radius.unwrap_or_default();
                let [cx, cy] = self.centre.unwrap_or_default();
                check(
                    cx.is_finite() && cy.is_finite(),
                    &format!("{FIELD}.centre"),
                    format!("[{cx}, {cy}]"),
                    "finite coordinates, m",
                )?;
                check(
                    rho.is_finite() && rho > r_max,
                    &format!("{FIELD}.radius"),
                    rho,
                    &format!("a finite radius > the largest sphere's, {r_max} m"),
                )?;
                // The silo's inside is convex: the region lies in it when the circle
                // does (a cylinder: |c| + ρ ≤ R_c; a bin: the circle's box).
                if silo.shape == SiloShape::Cylinder {
                    let reach = libm::hypot(cx, cy) + rho;
                    check(
                        reach <= silo.radius,
                        &format!("{FIELD}.radius"),
                        rho,
                        &format!(
                            "a circle inside the silo: |centre| + radius = {reach} m <= silo.radius = {} m",
                            silo.radius
                        ),
                    )?;
                    return Ok(());
                }
                vec![[cx - rho, cy - rho], [cx + rho, cy + rho]]
            }
            RegionShape::Box => {
                unused("centre", self.centre.is_some(), "box")?;
                unused("radius", self.radius.is_some(), "box")?;
                need("min", self.min.is_some(), "box")?;
                need("max", self.max.is_some(), "box")?;
                let (lo, hi) = (self.min.unwrap_or_default(), self.max.unwrap_or_default());
                for (name, c) in [("min", lo), ("max", hi)] {
                    check(
                        c.iter().all(|x| x.is_finite()),
                        &format!("{FIELD}.{name}"),
                        format!("{c:?}"),
                        "finite coordinates, m",
                    )?;
                }
                check(
                    hi[0] - lo[0] > 2.0 * r_max && hi[1] - lo[1] > 2.0 * r_max,
                    &format!("{FIELD}.max"),
                    format!("{hi:?}"),
                    &format!(
                        "more than the largest diameter, {} m, beyond min = {lo:?} on x and y",
                        2.0 * r_max
                    ),
                )?;
                vec![lo, [hi[0], lo[1]], [lo[0], hi[1]], hi]
            }
        };
        let inside = |[x, y]: [f64; 2]| match silo.shape {
            SiloShape::Cylinder => libm::hypot(x, y) <= silo.radius,
            SiloShape::Bin => {
                x.abs() <= 0.5 * silo.width && (silo.periodic_depth || y.abs() <= 0.5 * silo.depth)
            }
        };
        for c in corners {
            check(
                inside(c),
                &format!(
                    "{FIELD}.{}",
                    if self.shape == RegionShape::Box {
                        "max"
                    } else {
                        "radius"
                    }
                ),
                format!("a corner at {c:?}"),
                &format!(
                    "a region inside the silo ({})",
                    match silo.shape {
                        SiloShape::Cylinder =>
                            format!("within silo.radius = {} m of the axis", silo.radius),
                        SiloShape::Bin => format!(
                            "|x| <= silo.width / 2 = {} m, |y| <= silo.depth / 2 = {} m",
                            0.5 * silo.width,
                            0.5 * silo.depth
                        ),
                    }
                ),
            )?;
        }
        Ok(())
    }

    /// A centre for a sphere of radius `r` drawn uniformly in the region from the
    /// counters k, k + 1, k + 2 of (seed, id), clear of its sides by 0.1 % of r.
    pub fn point(&self, seed: u64, id: u64, k: u64, r: f64) -> DVec3 {
        let z = |w: f64| self.bottom + r * 1.001 + (self.top - self.bottom - 2.0 * r) * w;
        match self.shape {
            RegionShape::Cylinder => {
                let [cx, cy] = self.centre.unwrap_or_default();
                let p =
                    crate::rng::cylinder_point(seed, id, k, self.radius.unwrap_or_default(), r, z);
                DVec3::new(p.x + cx, p.y + cy, p.z)
            }
            RegionShape::Box => {
                let (lo, hi) = (self.min.unwrap_or_default(), self.max.unwrap_or_default());
                let half = [
                    0.5 * (hi[0] - lo[0]) - r * 1.001,
                    0.5 * (hi[1] - lo[1]) - r * 1.001,
                ];
                let p = crate::rng::box_point(seed, id, k, half, z);
                DVec3::new(
                    p.x + 0.5 * (lo[0] + hi[0]),
                    p.y + 0.5 * (lo[1] + hi[1]),
                    p.z,
                )
            }
        }
    }
}
