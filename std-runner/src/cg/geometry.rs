//! Coordinate systems of the coarse-grained fields (the second MercuryCG axis):
//! structured grids of nodes, Cartesian (x, y, z) or axisymmetric (r, z).
//!
//! Coordinates are relative to the silo axis point (the kernel's `Config::origin`);
//! the silo axis is z. An axisymmetric node (R, z) stands for the ring of radius R at
//! height z: its fields are the azimuthal average of the 3D fields, with vectors and
//! tensors in cylindrical components (r, θ, z) of the ring's local frame.

use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Which coordinate system (the scene's `cg.geometry`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// (r, z) rings averaged over the azimuth; components (r, θ, z).
    #[default]
    Axisymmetric,
    /// (x, y, z) points; components (x, y, z).
    Cartesian,
}

impl Geometry {
    /// The name used in scenes and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Geometry::Axisymmetric => "axisymmetric",
            Geometry::Cartesian => "cartesian",
        }
    }
    /// Names of the three vector components.
    pub fn components(self) -> [&'static str; 3] {
        match self {
            Geometry::Axisymmetric => ["r", "theta", "z"],
            Geometry::Cartesian => ["x", "y", "z"],
        }
    }
}

/// A structured grid of nodes origin + (i, j, k) · spacing, i fastest. An axisymmetric
/// grid has one node along the second axis (θ is averaged out): its nodes are
/// (R, 0, z) with R = `origin[0] + i · spacing[0]` ≥ 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Coordinate system.
    pub geometry: Geometry,
    /// Nodes along each axis (x, y, z) or (r, −, z).
    pub n: [usize; 3],
    /// First node, m.
    pub origin: [f64; 3],
    /// Node spacing, m (0 along an axis with one node).
    pub spacing: [f64; 3],
}

fn axis(lo: f64, hi: f64, n: usize) -> (f64, f64) {
    if n <= 1 {
        (lo, 0.0)
    } else {
        (lo, (hi - lo) / (n - 1) as f64)
    }
}

impl Grid {
    /// Cartesian nodes from `lo` to `hi` (inclusive) with `n` nodes per axis.
    pub fn cartesian(lo: [f64; 3], hi: [f64; 3], n: [usize; 3]) -> Grid {
        let mut origin = [0.0; 3];
        let mut spacing = [0.0; 3];
        for a in 0..3 {
            (origin[a], spacing[a]) = axis(lo[a], hi[a], n[a]);
        }
        Grid {
            geometry: Geometry::Cartesian,
            n,
            origin,
            spacing,
        }
    }

    /// Axisymmetric rings R ∈ [r.0, r.1] (r.0 ≥ 0) × z ∈ [z.0, z.1], `nr` × `nz` nodes.
    pub fn axisymmetric(r: (f64, f64), z: (f64, f64), nr: usize, nz: usize) -> Grid {
        let (r0, dr) = axis(r.0, r.1, nr);
        let (z0, dz) = axis(z.0, z.1, nz);
        Grid {
            geometry: Geometry::Axisymmetric,
            n: [nr, 1, nz],
            origin: [r0, 0.0, z0],
            spacing: [dr, 0.0, dz],
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Storage index of node (i, j, k).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// Coordinate of node `i` along axis `a`, m.
    #[inline]
    pub fn coordinate(&self, a: usize, i: usize) -> f64 {
        self.origin[a] + i as f64 * self.spacing[a]
    }

    /// Node `index` as (x, y, z), or (R, 0, z) for an axisymmetric grid, m.
    pub fn node(&self, index: usize) -> [f64; 3] {
        let i = index % self.n[0];
        let j = (index / self.n[0]) % self.n[1];
        let k = index / (self.n[0] * self.n[1]);
        [
            self.coordinate(0, i),
            self.coordinate(1, j),
            self.coordinate(2, k),
        ]
    }

    /// The nodes along axis `a` whose coordinate lies in [lo, hi].
    #[inline]
    pub fn nodes_within(&self, a: usize, lo: f64, hi: f64) -> Range<usize> {
        let n = self.n[a];
        let h = self.spacing[a];
        if h <= 0.0 {
            let x = self.origin[a];
            return if x >= lo && x <= hi { 0..n } else { 0..0 };
        }
        let first = ((lo - self.origin[a]) / h).ceil();
        let last = ((hi - self.origin[a]) / h).floor();
        if last < 0.0 || first > (n - 1) as f64 || first > last {
            return 0..0;
        }
        let first = crate::maths::max(first, 0.0) as usize;
        let last = (last as usize).min(n - 1);
        first..last + 1
    }

    /// Trapezoidal quadrature weights of the nodes for an integral over the grid's
    /// region: dx dy dz (Cartesian; an axis with one node counts as width 1) or
    /// 2π R dR dz (axisymmetric), m³ (or m²/m per missing axis). A node on the axis
    /// (R = 0) gets π h_R²/6 · dz instead of 0: the Euler–Maclaurin end correction
    /// h²/12 · d(2πR f)/dR at R = 0, which keeps the rule O(h⁴) for fields smooth
    /// across the axis (the plain trapezoid would be O(h²) there).
    pub fn volume_weights(&self) -> Vec<f64> {
        let w1 = |a: usize, i: usize| -> f64 {
            let n = self.n[a];
            if n <= 1 {
                1.0
            } else if i == 0 || i == n - 1 {
                0.5 * self.spacing[a]
            } else {
                self.spacing[a]
            }
        };
        (0..self.len())
            .map(|idx| {
                let i = idx % self.n[0];
                let j = (idx / self.n[0]) % self.n[1];
                let k = idx / (self.n[0] * self.n[1]);
                match self.geometry {
                    Geometry::Cartesian => w1(0, i) * w1(1, j) * w1(2, k),
                    Geometry::Axisymmetric => {
                        let r = self.coordinate(0, i);
                        let h = self.spacing[0];
                        let radial = if r == 0.0 {
                            std::f64::consts::PI * h * h / 6.0
                        } else {
                            2.0 * std::f64::consts::PI * r * w1(0, i)
                        };
                        radial * w1(2, k)
                    }
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_within_clips_to_the_grid() {
        let g = Grid::cartesian([0.0; 3], [1.0, 1.0, 1.0], [11, 11, 1]);
        assert_eq!(g.nodes_within(0, 0.25, 0.55), 3..6);
        assert_eq!(g.nodes_within(0, -1.0, 0.05), 0..1);
        assert_eq!(g.nodes_within(0, 0.95, 3.0), 10..11);
        assert_eq!(g.nodes_within(0, 1.5, 3.0), 0..0);
        assert_eq!(g.nodes_within(0, -3.0, -0.1), 0..0);
        assert_eq!(g.nodes_within(2, -0.1, 0.1), 0..1);
        assert_eq!(g.nodes_within(2, 0.1, 0.2), 0..0);
        let x = g.node(g.index(3, 4, 0));
        assert!((x[0] - 0.3).abs() < 1e-15 && (x[1] - 0.4).abs() < 1e-15 && x[2] == 0.0);
    }

    #[test]
    fn volume_weights_integrate_the_region() {
        let g = Grid::cartesian([0.0; 3], [1.0, 2.0, 3.0], [5, 7, 9]);
        let v: f64 = g.volume_weights().iter().sum();
        assert!((v - 6.0).abs() < 1e-12);
        // ∫ 2πR f dR dz for f = (1 − R²)⁴ (smooth across the axis, zero at R = 1 with
        // its derivatives): π/5 per unit height, O(h⁴) thanks to the axis correction.
        let pi = std::f64::consts::PI;
        let mut errors = Vec::new();
        for nr in [21, 41] {
            let a = Grid::axisymmetric((0.0, 1.5), (0.0, 1.0), nr, 3);
            let v: f64 = a
                .volume_weights()
                .iter()
                .enumerate()
                .map(|(k, w)| {
                    let r = a.node(k)[0];
                    w * if r < 1.0 {
                        {
                            let s = 1.0 - r * r;
                            (s * s) * (s * s)
                        }
                    } else {
                        0.0
                    }
                })
                .sum();
            errors.push((v - pi / 5.0).abs());
        }
        assert!(
            errors[0] < 1e-4 && errors[1] < errors[0] / 12.0,
            "{errors:?}"
        );
    }
}
