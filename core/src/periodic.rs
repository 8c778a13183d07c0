//! Periodic boundaries along x and/or y (docs/architecture.md, "Periodic boundaries"):
//! the box [low, low + length) of each periodic axis repeats without end, a slice of a
//! wide bin or of a chute. z, gravity's axis, never repeats.
//!
//! Exact on the lattice: a particle that leaves the box at one face re-enters at the
//! other by adding or subtracting the box length in lattice steps (an integer, so no
//! position is rounded), and a pair's separation is the nearest image of the integer
//! difference of the two positions. The pair, its orientation (lower id first) and its
//! history are the same pair wherever the two particles lie in the box: a pair across a
//! face is not a copy, and nothing is carried for it but what any pair carries.
//!
//! The box is at least three neighbour cells long on each periodic axis (the plan
//! refuses a shorter one), so that the nearest image is the only one within reach of a
//! sphere and the cell grid visits each pair of cells once. Walls do not repeat: each is
//! where the scene puts it, and a periodic scene may hold only walls that are the same
//! along each periodic axis for every sphere in the box (`Shape::repeats_along`): a
//! sphere that re-enters at the other face keeps its wall candidates.

use crate::error::ConfigError;
use crate::fixed::{metres_to_lattice, POS_LIMIT_M, POS_SCALE, POS_UNIT};
use crate::walls::Wall;
use alloc::format;
use glam::DVec3;

/// One periodic axis: the box [`low`, `low` + `length`) along it, relative to the
/// world's origin (`Config::origin`), m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Period {
    /// Lower face of the box, m.
    pub low: f64,
    /// Length of the box, m.
    pub length: f64,
}

/// Which horizontal axes repeat: x, y, both or neither (z never does).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Periodic {
    /// The box along x, if x repeats.
    pub x: Option<Period>,
    /// The box along y, if y repeats.
    pub y: Option<Period>,
}

/// The axis names the errors use.
const AXES: [&str; 2] = ["x", "y"];

impl Periodic {
    /// No axis repeats.
    pub const NONE: Periodic = Periodic { x: None, y: None };

    /// Whether some axis repeats.
    pub fn any(&self) -> bool {
        self.x.is_some() || self.y.is_some()
    }

    /// The periods of x and y.
    pub fn axes(&self) -> [Option<Period>; 2] {
        [self.x, self.y]
    }

    /// Check the box: finite faces within the lattice's range, each length at least
    /// three neighbour cells (`cell`, in lattice steps: 2 r_max + skin rounded up, the
    /// grid's), and every wall the same along each periodic axis for a sphere of radius
    /// up to `reach` − skin in the box (`reach`: the largest radius plus the skin).
    pub fn validate(&self, cell: i64, reach: f64, walls: &[Wall]) -> Result<(), ConfigError> {
        for (a, period) in self.axes().iter().enumerate() {
            let Some(p) = period else { continue };
            let name = AXES[a];
            if !(p.low.is_finite() && p.low.abs() <= POS_LIMIT_M) {
                return Err(ConfigError::new(
                    format!("periodic.{name}.low"),
                    p.low,
                    format!("a finite |low| <= {POS_LIMIT_M} m"),
                ));
            }
            let min_length = 3.0 * cell as f64 * POS_UNIT;
            let high = p.low + p.length;
            if !(p.length.is_finite() && high.abs() <= POS_LIMIT_M) {
                return Err(ConfigError::new(
                    format!("periodic.{name}.length"),
                    p.length,
                    format!("a finite length with |low + length| <= {POS_LIMIT_M} m"),
                ));
            }
            let len = lattice_length(p);
            if len < 3 * cell {
                return Err(ConfigError::new(
                    format!("periodic.{name}.length"),
                    p.length,
                    format!(
                        ">= {min_length:.6e} m: three neighbour cells (2 r_max + skin each), \
                         so that one image of a sphere is within reach of another"
                    ),
                ));
            }
            for (w, wall) in walls.iter().enumerate() {
                let same = wall.repeats_along(a, (p.low - reach, p.low + p.length + reach));
                if !same {
                    return Err(ConfigError::new(
                        format!("periodic.{name}"),
                        format!(
                            "walls[{w}] ({}{})",
                            match (wall.rotation.is_some(), wall.pose.is_some()) {
                                (true, _) => "turning ",
                                (false, true) => "posed ",
                                (false, false) => "",
                            },
                            wall.kind_name()
                        ),
                        format!(
                            "walls that are the same all along {name}: planes whose normal has no \
                             {name} component, plates whose holes are slots along {name} past both \
                             faces of the box; none turning or posed"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The box length of `p` in lattice steps (the plan checked it is representable).
fn lattice_length(p: &Period) -> i64 {
    match (
        metres_to_lattice(p.low),
        metres_to_lattice(p.low + p.length),
    ) {
        (Some(lo), Some(hi)) => hi - lo,
        _ => 0,
    }
}

/// The periodic box on the lattice, as the world applies it: per axis (x, y, z) the
/// lower face and the length in lattice steps; a length of 0 is an axis that does not
/// repeat. The default repeats nothing, and then [`Images::delta`] is the plain
/// difference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Images {
    low: [i64; 3],
    len: [i64; 3],
    /// Half the length (`i64::MAX` on an axis that does not repeat: never exceeded).
    half: [i64; 3],
}

impl Default for Images {
    fn default() -> Self {
        Images {
            low: [0; 3],
            len: [0; 3],
            half: [i64::MAX; 3],
        }
    }
}

impl Images {
    /// The box of `periodic` for a world whose origin is at `origin` (lattice steps):
    /// the faces move with the origin, so a shift of the whole scene shifts the box.
    pub fn new(periodic: &Periodic, origin: [i64; 3]) -> Images {
        let mut im = Images::default();
        for (a, period) in periodic.axes().iter().enumerate() {
            if let Some(p) = period {
                let lo = metres_to_lattice(p.low).unwrap_or(0);
                im.low[a] = origin[a].wrapping_add(lo);
                im.len[a] = lattice_length(p);
                im.half[a] = im.len[a] / 2;
            }
        }
        im
    }

    /// Whether some axis repeats.
    #[inline(always)]
    pub fn any(&self) -> bool {
        (self.len[0] | self.len[1] | self.len[2]) != 0
    }

    /// The length of axis `a` in lattice steps (0: it does not repeat).
    pub fn length(&self, a: usize) -> i64 {
        self.len[a]
    }

    /// The lower face of axis `a` in lattice steps.
    pub fn low(&self, a: usize) -> i64 {
        self.low[a]
    }

    /// The nearest image of the separation a − b, lattice steps: on a periodic axis the
    /// difference moved by one box length into [−L/2, L/2] (pairs within reach are far
    /// closer than L/2, so the image is never ambiguous for them).
    ///
    /// Branch-free (the pair scan's loop stays free of unpredictable branches), and z, which
    /// never repeats, is the plain difference.
    #[inline(always)]
    pub fn delta(&self, a: &[i64; 3], b: &[i64; 3]) -> [i64; 3] {
        let image = |k: usize| {
            let x = a[k].wrapping_sub(b[k]);
            let (len, half) = (self.len[k], self.half[k]);
            x - len * (x > half) as i64 + len * (x < -half) as i64
        };
        [image(0), image(1), a[2].wrapping_sub(b[2])]
    }

    /// [`Images::delta`] in metres (each component one exact conversion and product, as
    /// the plain separation's).
    #[inline(always)]
    pub fn rel_metres(&self, a: &[i64; 3], b: &[i64; 3]) -> DVec3 {
        let d = self.delta(a, b);
        DVec3::new(
            d[0] as f64 * POS_UNIT,
            d[1] as f64 * POS_UNIT,
            d[2] as f64 * POS_UNIT,
        )
    }

    /// The image of `b` nearest to `a`: a − delta(a, b), exact.
    #[inline(always)]
    pub fn image_near(&self, b: &[i64; 3], a: &[i64; 3]) -> [i64; 3] {
        let d = self.delta(a, b);
        [
            a[0].wrapping_sub(d[0]),
            a[1].wrapping_sub(d[1]),
            a[2].wrapping_sub(d[2]),
        ]
    }

    /// Bring a position that has moved less than a box length out of the box back into
    /// it; returns the shift added (zero when it was inside).
    #[inline(always)]
    pub fn wrap_step(&self, x: &mut [i64; 3]) -> [i64; 3] {
        let mut s = [0i64; 3];
        for k in 0..2 {
            let len = self.len[k];
            if len == 0 {
                continue;
            }
            if x[k] >= self.low[k] + len {
                s[k] = -len;
            } else if x[k] < self.low[k] {
                s[k] = len;
            }
            x[k] += s[k];
        }
        s
    }

    /// Bring any position into the box (an inserted particle may be several lengths out).
    pub fn wrap(&self, x: &mut [i64; 3]) {
        for k in 0..2 {
            let len = self.len[k];
            if len != 0 {
                x[k] = self.low[k] + (x[k] - self.low[k]).rem_euclid(len);
            }
        }
    }
}

/// Lattice steps of a length in metres, rounded up (the grid's cell of 2 r_max + skin).
pub fn cell_steps(length: f64) -> i64 {
    libm::ceil(length * POS_SCALE) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn images(low: f64, length: f64) -> Images {
        Images::new(
            &Periodic {
                x: Some(Period { low, length }),
                y: None,
            },
            [0; 3],
        )
    }

    #[test]
    fn the_nearest_image_is_the_difference_moved_by_one_length() {
        let im = images(-0.05, 0.1);
        let s = |m: f64| (m * POS_SCALE) as i64;
        let (a, b) = ([s(0.049), 5, 7], [s(-0.049), 2, 7]);
        let d = im.delta(&a, &b);
        assert_eq!(d, [s(0.049) - s(-0.049) - im.length(0), 3, 0]);
        let back = im.delta(&b, &a);
        assert_eq!(back, [-d[0], -d[1], -d[2]]);
        // Where nothing repeats, the plain difference.
        let plain = Images::default();
        assert_eq!(plain.delta(&a, &b), [s(0.049) - s(-0.049), 3, 0]);
        assert_eq!(plain.image_near(&b, &a), b);
        assert_eq!(im.image_near(&b, &a)[0], b[0] + im.length(0));
    }

    #[test]
    fn wrapping_keeps_a_position_in_the_box_and_moves_it_by_whole_lengths() {
        let im = images(-0.05, 0.1);
        let s = |m: f64| (m * POS_SCALE) as i64;
        let mut x = [s(0.0501), 1, 2];
        let shift = im.wrap_step(&mut x);
        assert_eq!(shift, [-im.length(0), 0, 0]);
        assert!(x[0] >= im.low(0) && x[0] < im.low(0) + im.length(0));
        let mut far = [s(0.73), 1, 2];
        im.wrap(&mut far);
        assert_eq!((s(0.73) - far[0]) % im.length(0), 0);
        assert!(far[0] >= im.low(0) && far[0] < im.low(0) + im.length(0));
        let mut inside = [s(0.01), 1, 2];
        assert_eq!(im.wrap_step(&mut inside), [0; 3]);
        assert_eq!(inside, [s(0.01), 1, 2]);
    }
}
