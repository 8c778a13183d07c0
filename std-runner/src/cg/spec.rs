//! The `[cg]` table of a scene: what to coarse-grain, on which grid, over which window.
//! Its defaults that depend on the scene (width, grid, window) are resolved by
//! [`Sampler::new`](super::Sampler::new) from a [`Site`](super::sampler::Site).

use super::geometry::Geometry;
use super::kernel::KernelKind;
use super::output::MAPS;
use crate::ranges::check;
use serde::{Deserialize, Serialize};
use silodem_core::ConfigError;

fn yes() -> bool {
    true
}

/// `[cg]`: coarse-grained (Goldhirsch) fields sampled on the fly during the discharge,
/// time-averaged, written to `fields/` and `plots/` (see `cg`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CgSpec {
    /// Kernel: "gaussian" (truncated at 3w), "lucy" or "heaviside".
    #[serde(default)]
    pub kernel: KernelKind,
    /// Kernel width w (standard deviation), m (default: the mean particle radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// "axisymmetric" (r, z) or "cartesian" (x, y, z) maps.
    #[serde(default)]
    pub geometry: Geometry,
    /// Nodes: [nr, nz] (axisymmetric) or [nx, ny, nz] (Cartesian); default: spacing
    /// w/2 (axisymmetric) or w (Cartesian).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grid: Vec<usize>,
    /// Lowest node height, m (default −D/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_min: Option<f64>,
    /// Highest node height, m (default `silo.height`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_max: Option<f64>,
    /// Time between samples, s.
    #[serde(default = "default_cg_interval")]
    pub interval: f64,
    /// First sample, s after the opening (default `discharge.skip_initial`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Last sample, s after the opening (default: the end of the discharge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Average over the flowing intervals only (those Q is measured over).
    #[serde(default = "yes")]
    pub flowing_only: bool,
    /// Sample the contact stress too (records contact forces at sample steps).
    #[serde(default = "yes")]
    pub contact_stress: bool,
    /// Maps to draw: any of "phi", "speed", "vtheta", "pk" (axisymmetric only).
    #[serde(default = "default_cg_maps")]
    pub maps: Vec<String>,
    /// Rings of the orifice profiles at z = 0, from the axis to R_c + cut-off.
    #[serde(default = "default_profile_points")]
    pub profile_points: usize,
}

fn default_cg_interval() -> f64 {
    0.01
}
fn default_cg_maps() -> Vec<String> {
    MAPS.iter().map(|s| s.to_string()).collect()
}
fn default_profile_points() -> usize {
    121
}

impl Default for CgSpec {
    fn default() -> Self {
        Self {
            kernel: KernelKind::Gaussian,
            width: None,
            geometry: Geometry::Axisymmetric,
            grid: Vec::new(),
            z_min: None,
            z_max: None,
            interval: default_cg_interval(),
            start: None,
            end: None,
            flowing_only: true,
            contact_stress: true,
            maps: default_cg_maps(),
            profile_points: default_profile_points(),
        }
    }
}

impl CgSpec {
    /// Check ranges (field, value and allowed range in the error).
    pub fn check_ranges(&self, silo_radius: f64) -> Result<(), ConfigError> {
        if let Some(w) = self.width {
            check(
                w.is_finite() && w > 0.0 && w <= silo_radius,
                "cg.width",
                w,
                &format!("a finite width with 0 < w <= R_c = {} m", silo_radius),
            )?;
        }
        let dims = match self.geometry {
            Geometry::Axisymmetric => 2,
            Geometry::Cartesian => 3,
        };
        check(
            self.grid.is_empty() || self.grid.len() == dims,
            "cg.grid",
            format!("{:?}", self.grid),
            &format!(
                "[nr, nz] for geometry = \"axisymmetric\", [nx, ny, nz] for \"cartesian\" ({dims} numbers), or absent"
            ),
        )?;
        for (k, n) in self.grid.iter().enumerate() {
            check(
                (2..=4000).contains(n),
                &format!("cg.grid[{k}]"),
                n,
                "2 to 4000 nodes",
            )?;
        }
        let total: usize = self.grid.iter().product();
        check(
            total <= 20_000_000,
            "cg.grid",
            format!("{:?} ({total} nodes)", self.grid),
            "at most 2e7 nodes",
        )?;
        for (name, v) in [("cg.z_min", self.z_min), ("cg.z_max", self.z_max)] {
            if let Some(v) = v {
                check(v.is_finite(), name, v, "a finite height, m")?;
            }
        }
        if let (Some(lo), Some(hi)) = (self.z_min, self.z_max) {
            check(hi > lo, "cg.z_max", hi, &format!("above cg.z_min = {lo} m"))?;
        }
        check(
            self.interval.is_finite() && self.interval > 0.0,
            "cg.interval",
            self.interval,
            "a finite interval > 0 s",
        )?;
        if let Some(s) = self.start {
            check(
                s.is_finite() && s >= 0.0,
                "cg.start",
                s,
                "a finite time >= 0 s after the opening",
            )?;
        }
        if let Some(e) = self.end {
            let lo = self.start.unwrap_or(0.0);
            check(
                e.is_finite() && e > lo,
                "cg.end",
                e,
                &format!("a finite time > cg.start = {lo} s"),
            )?;
        }
        for (k, m) in self.maps.iter().enumerate() {
            check(
                MAPS.contains(&m.as_str()),
                &format!("cg.maps[{k}]"),
                format!("\"{m}\""),
                "\"phi\", \"speed\", \"vtheta\" or \"pk\"",
            )?;
        }
        check(
            (3..=100_000).contains(&self.profile_points),
            "cg.profile_points",
            self.profile_points,
            "3 to 100000 rings",
        )?;
        Ok(())
    }
}
