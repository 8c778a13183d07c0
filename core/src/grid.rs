//! Neighbour search: a cell grid builds a Verlet list of candidate pairs with a skin.
//!
//! The list holds every pair closer than r_a + r_b + skin at build time. It is rebuilt
//! as soon as any particle has moved half a skin since the last build (checked every
//! step, after the drift and before the forces), so a contact can never be missed,
//! whatever the particle speed. The list is not part of the state: rebuilding early or
//! late never changes a bit of the trajectory.

use crate::periodic::Images;
use crate::world::{pair_computed, separation};
use alloc::vec::Vec;

/// Half-shell of neighbour cells (each unordered cell pair visited once).
const HALF_SHELL: [[i64; 3]; 13] = [
    [1, 0, 0],
    [-1, 1, 0],
    [0, 1, 0],
    [1, 1, 0],
    [-1, -1, 1],
    [0, -1, 1],
    [1, -1, 1],
    [-1, 0, 1],
    [0, 0, 1],
    [1, 0, 1],
    [-1, 1, 1],
    [0, 1, 1],
    [1, 1, 1],
];

/// The Verlet list and the scratch the grid needs (kept to avoid allocating per step).
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Candidate pairs as storage indices.
    pub pairs: Vec<[u32; 2]>,
    /// Wall candidates as (storage index, wall index): the particles within a skin of
    /// a wall surface at build time, in storage then wall order.
    pub walls: Vec<[u32; 2]>,
    /// The feature of each wall candidate (`walls[q]` touches feature `wall_features[q]`
    /// of its wall), kept only when some wall has several ([`crate::Models::wall_features`];
    /// empty otherwise: every candidate is feature 0).
    pub wall_features: Vec<u32>,
    /// Number of builds so far.
    pub builds: u64,
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    pub(crate) order: Vec<u32>,
    dims: [i64; 3],
}

impl NeighbourList {
    /// Sort particles into cells of at least `cell` lattice steps. Returns the storage
    /// order (`order[k]` = current index of the particle that should be k-th), which the
    /// caller applies to its arrays before calling [`NeighbourList::build_pairs`].
    ///
    /// On an axis that `images` repeats the cells tile the box exactly (at least three,
    /// each at least `cell` long: the plan checked the box holds three) and the
    /// neighbours of the last cell are the first ([`NeighbourList::build_pairs`]).
    pub fn sort(&mut self, pos: &[[i64; 3]], cell: i64, images: &Images) -> &[u32] {
        let n = pos.len();
        let (mut lo, hi) = bounds(pos);
        let mut cell = cell.max(1);
        let budget = 4 * n as i128 + 64;
        // Per axis: the cell's length; on a periodic axis the box's length split evenly.
        let mut width = [cell; 3];
        let dims = loop {
            let mut d = [0i64; 3];
            for a in 0..3 {
                let len = images.length(a);
                if len == 0 {
                    width[a] = cell;
                    d[a] = (hi[a] - lo[a]) / cell + 1;
                } else {
                    d[a] = (len / cell).max(3);
                    width[a] = len / d[a];
                    lo[a] = images.low(a);
                }
            }
            if (d[0] as i128) * (d[1] as i128) * (d[2] as i128) <= budget {
                break d;
            }
            cell = cell.saturating_mul(2);
        };
        self.dims = dims;
        let ncells = (dims[0] * dims[1] * dims[2]) as usize;
        self.cell_of.clear();
        self.cell_of.extend(pos.iter().map(|p| {
            let mut c = [0i64; 3];
            for a in 0..3 {
                c[a] = if images.length(a) == 0 {
                    (p[a] - lo[a]) / width[a]
                } else {
                    // The last cell takes the remainder of the box's length.
                    ((p[a] - lo[a]).rem_euclid(images.length(a)) / width[a]).min(dims[a] - 1)
                };
            }
            ((c[2] * dims[1] + c[1]) * dims[0] + c[0]) as u32
        }));
        self.cell_start.clear();
        self.cell_start.resize(ncells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for k in 0..ncells {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        self.order.clear();
        self.order.resize(n, 0);
        // Stable counting sort; `cell_of` is then rewritten in the new order.
        let mut fill = core::mem::take(&mut self.cell_start);
        for (k, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            self.order[*slot as usize] = k as u32;
            *slot += 1;
        }
        // `fill[c]` is now the end of cell c = start of c+1; shift back.
        for k in (1..=ncells).rev() {
            fill[k] = fill[k - 1];
        }
        fill[0] = 0;
        self.cell_start = fill;
        &self.order
    }

    /// Build the pair list; `pos`, `radius`, `ids` and `flags` must be in the order
    /// returned by `sort`. Each pair is oriented lower id first (the orientation the
    /// contact law computes in, so that both domains of a boundary pair get the same
    /// bits), decided here once per build instead of in every step.
    ///
    /// `flags` (a domain's ghost and retired bits, `None` when every particle is owned)
    /// leaves out the pairs the force loop would skip: two ghosts (another domain owns
    /// both) or a retired particle. A domain's ghost layer is one cutoff deep, so most
    /// pairs within it join two ghosts; without them the list holds only pairs to
    /// compute and the force loop need not read the flags.
    pub fn build_pairs(
        &mut self,
        pos: &[[i64; 3]],
        radius: &[f64],
        ids: &[u32],
        flags: Option<&[u8]>,
        skin: f64,
        images: &Images,
    ) {
        // A scene without a periodic box compiles no image into the loops.
        match (flags, images.any()) {
            (None, false) => {
                self.build_pairs_where::<false>(pos, radius, ids, skin, images, |_, _| true)
            }
            (None, true) => {
                self.build_pairs_where::<true>(pos, radius, ids, skin, images, |_, _| true)
            }
            (Some(f), false) => {
                self.build_pairs_where::<false>(pos, radius, ids, skin, images, |a, b| {
                    pair_computed(f[a], f[b])
                })
            }
            (Some(f), true) => {
                self.build_pairs_where::<true>(pos, radius, ids, skin, images, |a, b| {
                    pair_computed(f[a], f[b])
                })
            }
        }
    }

    /// [`NeighbourList::build_pairs`] keeping the pairs within reach that `keep` accepts.
    #[inline(always)]
    fn build_pairs_where<const PERIODIC: bool>(
        &mut self,
        pos: &[[i64; 3]],
        radius: &[f64],
        ids: &[u32],
        skin: f64,
        images: &Images,
        keep: impl Fn(usize, usize) -> bool,
    ) {
        self.pairs.clear();
        let oriented = |a: usize, b: usize| {
            if ids[a] < ids[b] {
                [a as u32, b as u32]
            } else {
                [b as u32, a as u32]
            }
        };
        let dims = self.dims;
        let start = &self.cell_start;
        let reach = |a: usize, b: usize| {
            let r = radius[a] + radius[b] + skin;
            let d = separation::<PERIODIC>(images, &pos[a], &pos[b]);
            d.dot(d) < r * r && keep(a, b)
        };
        // A neighbour cell's index along an axis, wrapped round where the box repeats;
        // None outside the grid.
        let along = |a: usize, c: i64| {
            if PERIODIC && images.length(a) != 0 {
                Some(c.rem_euclid(dims[a]))
            } else if c < 0 || c >= dims[a] {
                None
            } else {
                Some(c)
            }
        };
        for cz in 0..dims[2] {
            for cy in 0..dims[1] {
                for cx in 0..dims[0] {
                    let c = ((cz * dims[1] + cy) * dims[0] + cx) as usize;
                    let (s, e) = (start[c] as usize, start[c + 1] as usize);
                    if s == e {
                        continue;
                    }
                    for a in s..e {
                        for b in a + 1..e {
                            if reach(a, b) {
                                self.pairs.push(oriented(a, b));
                            }
                        }
                    }
                    for off in HALF_SHELL {
                        let (Some(nx), Some(ny), Some(nz)) = (
                            along(0, cx + off[0]),
                            along(1, cy + off[1]),
                            along(2, cz + off[2]),
                        ) else {
                            continue;
                        };
                        let d = ((nz * dims[1] + ny) * dims[0] + nx) as usize;
                        let (ds, de) = (start[d] as usize, start[d + 1] as usize);
                        for a in s..e {
                            for b in ds..de {
                                if reach(a, b) {
                                    self.pairs.push(oriented(a, b));
                                }
                            }
                        }
                    }
                }
            }
        }
        self.builds += 1;
    }
}

fn bounds(pos: &[[i64; 3]]) -> ([i64; 3], [i64; 3]) {
    let mut lo = [i64::MAX; 3];
    let mut hi = [i64::MIN; 3];
    for p in pos {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if pos.is_empty() {
        return ([0; 3], [0; 3]);
    }
    (lo, hi)
}

/// The swaps that rearrange storage into `order` (`new[k] = old[order[k]]`), in place,
/// by following the permutation's cycles. Apply them with `slice.swap` to every array.
pub fn permutation_swaps(order: &[u32], visited: &mut Vec<bool>, swaps: &mut Vec<(u32, u32)>) {
    visited.clear();
    visited.resize(order.len(), false);
    swaps.clear();
    for s in 0..order.len() {
        if visited[s] {
            continue;
        }
        let mut k = s;
        loop {
            visited[k] = true;
            let j = order[k] as usize;
            if j == s {
                break;
            }
            swaps.push((k as u32, j as u32));
            k = j;
        }
    }
}

/// Apply swaps from [`permutation_swaps`] to one array.
#[inline]
pub fn apply_swaps<T>(v: &mut [T], swaps: &[(u32, u32)]) {
    for &(a, b) in swaps {
        v.swap(a as usize, b as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn swaps_realise_the_order() {
        let order = [3u32, 0, 4, 1, 2, 5];
        let old = [10, 11, 12, 13, 14, 15];
        let mut v = old;
        let (mut vis, mut sw) = (Vec::new(), Vec::new());
        permutation_swaps(&order, &mut vis, &mut sw);
        apply_swaps(&mut v, &sw);
        for k in 0..6 {
            assert_eq!(v[k], old[order[k] as usize]);
        }
    }
}
