//! A triangle mesh: a two-sided shell of zero thickness, as the plates and the cone are,
//! given as triangles (the core reads no file; `silodem` reads STL). Feature = triangle
//! index, one spring per (sphere, triangle), passed between triangles that share a
//! vertex as a sphere rolls across (`Shape::adjacent`).
//!
//! **One contact per local closest point** (docs/architecture.md, manifold rule 1). A
//! triangle reports its face when the centre projects inside it, and otherwise only the
//! edges and vertices it owns (the lowest triangle index holding them), and each only
//! when the centre lies in that feature's normal cone: for an edge, on the outer side of
//! every triangle sharing it (`dot(x − a, m_T) ≥ 0` with m_T the triangle's in-plane
//! outward normal at the edge) and between its ends; for a vertex, behind the vertex along
//! every edge that meets it. Every such test is one expression on data of the edge or
//! vertex — the edge's canonical first vertex a, the stored normals — so the triangle
//! that says "inside my face" and the owner that says "on our edge" evaluate the same
//! numbers, and a centre belongs to the face of one of them or to the edge, never to two
//! (at a flat edge the two in-plane normals are stored exactly opposite). On a plane
//! tessellated into many triangles a sphere feels one contact, with the plane's normal
//! and overlap; in an inner corner one per face; over a convex edge or vertex one.
//!
//! **Candidates.** A uniform grid over the mesh's bounding box, each cell listing the
//! triangles whose bounding box overlaps it in increasing index; `near` visits the cells
//! of the sphere's reach and names a triangle once (from the first cell it shares with
//! the query) when its distance is within reach. The plan refuses a mesh on which a sphere
//! could have more than [`MAX_NEAR`] candidate triangles (a fan of slivers finer than the
//! spheres).
//!
//! Welding: vertices with bit-identical coordinates are one vertex, so the topology does
//! not depend on the order the triangles are read in. The mesh is shared (`Arc`):
//! cloning a world, a domain or a plan does not copy it.

use super::{Shape, WallContact, WallContext, WallFrame};
use crate::error::ConfigError;
use crate::fixed::sqrt;
use crate::hash::StateHasher;
use alloc::format;
use alloc::sync::Arc;
use alloc::vec::Vec;
use glam::DVec3;

/// How far outside a vertex's normal cone, in radians, a centre still counts as over
/// the vertex (`MeshData::in_vertex_cone`).
pub const VERTEX_SLACK: f64 = 1e-9;

/// The most candidate triangles one sphere may have on one mesh (the plan checks it).
pub const MAX_NEAR: usize = 256;

/// A triangle mesh wall (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    data: Arc<MeshData>,
}

/// One edge: canonical ends (a < b by vertex index) and where its normals are.
#[derive(Clone, Debug, PartialEq)]
struct Edge {
    a: u32,
    b: u32,
    /// Range into `MeshData::edge_normals`: the in-plane outward normal of each triangle
    /// sharing the edge.
    normals: (u32, u32),
    /// Where its direction away from a, and away from b, is in `MeshData::vertex_dirs`.
    dirs: (u32, u32),
}

#[derive(Clone, Debug, PartialEq)]
struct Triangle {
    v: [u32; 3],
    /// Unit face normal (orientation from the vertex order; the shell is two-sided).
    normal: DVec3,
    /// Edge k joins v[k] and v[(k + 1) % 3].
    edges: [u32; 3],
    /// In-plane outward unit normal at edge k.
    m: [DVec3; 3],
    /// The position of edge k's canonical first vertex (`Edge::a`, the point its side
    /// tests are measured from), kept here to spare the contact test two lookups.
    edge_start: [DVec3; 3],
    /// Per corner, where the directions of its two edges away from it are in
    /// `MeshData::vertex_dirs` (the vertex-cone test tries them first).
    corner_dirs: [[u32; 2]; 3],
    owns_edge: [bool; 3],
    owns_vertex: [bool; 3],
    /// Grid cells overlapped by the bounding box, inclusive.
    cells: ([u32; 3], [u32; 3]),
}

#[derive(Debug, PartialEq)]
struct MeshData {
    vertices: Vec<DVec3>,
    triangles: Vec<Triangle>,
    edges: Vec<Edge>,
    edge_normals: Vec<DVec3>,
    /// Per vertex, the range into `vertex_dirs`: the unit direction of each edge from it.
    vertex_dirs_at: Vec<(u32, u32)>,
    vertex_dirs: Vec<DVec3>,
    lo: DVec3,
    hi: DVec3,
    cell: f64,
    dims: [u32; 3],
    cell_start: Vec<u32>,
    cell_triangles: Vec<u32>,
    /// Why the triangles cannot be a wall, found while building (reported by `validate`).
    defect: Option<(usize, &'static str)>,
    /// The largest distance of a vertex from the z axis, m.
    max_radius: f64,
}

/// max(a, b) by an explicit comparison (determinism rule 6: no platform min/max).
fn fmax(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

fn fmin(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

fn vmin(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(fmin(a.x, b.x), fmin(a.y, b.y), fmin(a.z, b.z))
}

fn vmax(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(fmax(a.x, b.x), fmax(a.y, b.y), fmax(a.z, b.z))
}

/// Whether the frame turns the wall at all (not at angle 0).
fn turned(frame: &WallFrame) -> bool {
    frame.sin != 0.0 || frame.cos != 1.0
}

/// A point relative to the axis point in the mesh's own frame: turned back by the wall's
/// angle about the axis (a mesh's translation is taken off by the world already).
fn into_mesh(p: DVec3, frame: &WallFrame) -> DVec3 {
    if turned(frame) {
        DVec3::new(
            frame.cos * p.x + frame.sin * p.y,
            -frame.sin * p.x + frame.cos * p.y,
            p.z,
        )
    } else {
        p
    }
}

/// A contact found in the mesh's own frame, its normal turned forward by the wall's angle
/// into the frame about the world's axis.
fn out_of_mesh(c: WallContact, frame: &WallFrame) -> WallContact {
    if turned(frame) {
        WallContact {
            normal: super::turn_forward(c.normal, frame),
            ..c
        }
    } else {
        c
    }
}

impl Mesh {
    /// A mesh from triangles given by their corners, m. Degenerate or non-finite
    /// triangles are reported by the plan's validation, naming the triangle.
    pub fn new(triangles: &[[[f64; 3]; 3]]) -> Mesh {
        Mesh {
            data: Arc::new(MeshData::build(triangles)),
        }
    }

    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.data.triangles.len()
    }

    /// Whether the mesh has no triangle.
    pub fn is_empty(&self) -> bool {
        self.data.triangles.is_empty()
    }

    /// The welded vertices, m.
    pub fn vertices(&self) -> &[DVec3] {
        &self.data.vertices
    }

    /// Triangle k's vertex indices.
    pub fn triangle(&self, k: usize) -> [u32; 3] {
        self.data.triangles[k].v
    }

    /// The corners of the bounding box, m.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.data.lo, self.data.hi)
    }

    /// The largest distance of a vertex from the z axis, m.
    pub fn max_radius(&self) -> f64 {
        self.data.max_radius
    }

    /// How many triangles' bounding boxes lie within `reach` of triangle k's (k itself
    /// included): an upper bound on a sphere's candidates when `reach` is twice its
    /// radius plus the margin.
    fn crowd(&self, k: usize, reach: f64) -> usize {
        let d = &*self.data;
        let (lo, hi) = d.tri_box(k);
        let (lo, hi) = (lo - DVec3::splat(reach), hi + DVec3::splat(reach));
        let mut n = 0;
        d.query(lo, hi, |t| {
            let (a, b) = d.tri_box(t as usize);
            if a.cmple(hi).all() && b.cmpge(lo).all() {
                n += 1;
            }
        });
        n
    }
}

impl MeshData {
    fn build(input: &[[[f64; 3]; 3]]) -> MeshData {
        let mut defect = None;
        // Weld by bit equality: sort the corners by their bits.
        let corners: Vec<[u64; 3]> = input
            .iter()
            .flat_map(|t| t.iter().map(|c| c.map(f64::to_bits)))
            .collect();
        let mut order: Vec<u32> = (0..corners.len() as u32).collect();
        order.sort_unstable_by_key(|&k| corners[k as usize]);
        let mut vertex_of = alloc::vec![0u32; corners.len()];
        let mut vertices: Vec<DVec3> = Vec::new();
        // Vertices numbered in order of first appearance, so the numbering follows the
        // triangles, not the sort.
        let mut first = alloc::vec![u32::MAX; corners.len()];
        let mut k = 0;
        while k < order.len() {
            let mut j = k;
            let mut min = order[k];
            while j < order.len() && corners[order[j] as usize] == corners[order[k] as usize] {
                min = min.min(order[j]);
                j += 1;
            }
            for &c in &order[k..j] {
                first[c as usize] = min;
            }
            k = j;
        }
        let mut id_of_first = alloc::vec![u32::MAX; corners.len()];
        for c in 0..corners.len() {
            let f = first[c] as usize;
            if id_of_first[f] == u32::MAX {
                id_of_first[f] = vertices.len() as u32;
                let [x, y, z] = input[f / 3][f % 3];
                vertices.push(DVec3::new(x, y, z));
            }
            vertex_of[c] = id_of_first[f];
        }
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut max_radius = 0.0f64;
        for v in &vertices {
            if !v.is_finite() {
                defect.get_or_insert((0, "a corner that is not finite"));
                continue;
            }
            lo = vmin(lo, *v);
            hi = vmax(hi, *v);
            max_radius = fmax(max_radius, sqrt(v.x * v.x + v.y * v.y));
        }
        // Edges: sorted (a, b, triangle) so that each edge's triangles are together and
        // in increasing order.
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(input.len() * 3);
        let mut triangles: Vec<Triangle> = Vec::with_capacity(input.len());
        for (t, _) in input.iter().enumerate() {
            let v = [vertex_of[3 * t], vertex_of[3 * t + 1], vertex_of[3 * t + 2]];
            let p = v.map(|i| vertices[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            let len = n.length();
            if defect.is_none() && !(len > 0.0 && len.is_finite()) {
                defect = Some((t, "a triangle of zero area (collinear or repeated corners)"));
            }
            let normal = if len > 0.0 { n / len } else { DVec3::Z };
            let mut m = [DVec3::ZERO; 3];
            for e in 0..3 {
                let (a, b) = (p[e], p[(e + 1) % 3]);
                let out = (b - a).cross(normal);
                let l = out.length();
                // Away from the opposite corner.
                m[e] = if l > 0.0 { out / l } else { DVec3::ZERO };
                if m[e].dot(p[(e + 2) % 3] - a) > 0.0 {
                    m[e] = -m[e];
                }
                let (i, j) = (v[e].min(v[(e + 1) % 3]), v[e].max(v[(e + 1) % 3]));
                half.push((i, j, t as u32, e as u8));
            }
            triangles.push(Triangle {
                v,
                normal,
                edges: [0; 3],
                m,
                edge_start: [DVec3::ZERO; 3],
                corner_dirs: [[0; 2]; 3],
                owns_edge: [false; 3],
                owns_vertex: [false; 3],
                cells: ([0; 3], [0; 3]),
            });
        }
        // A triangle given twice (the same three corners in any order) would count its
        // face twice.
        let mut sorted: Vec<([u32; 3], usize)> = triangles
            .iter()
            .enumerate()
            .map(|(t, tri)| {
                let mut v = tri.v;
                v.sort_unstable();
                (v, t)
            })
            .collect();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0].0 == w[1].0) {
            defect.get_or_insert((w[1].1, "a triangle given twice (the same three corners)"));
        }
        half.sort_unstable();
        let mut edges: Vec<Edge> = Vec::new();
        let mut edge_normals: Vec<DVec3> = Vec::new();
        let mut k = 0;
        while k < half.len() {
            let (a, b) = (half[k].0, half[k].1);
            let mut j = k;
            while j < half.len() && half[j].0 == a && half[j].1 == b {
                j += 1;
            }
            let id = edges.len() as u32;
            let start = edge_normals.len() as u32;
            let owner = half[k].2;
            let (ot, oe) = (owner as usize, half[k].3 as usize);
            for (n, &(_, _, t, e)) in half[k..j].iter().enumerate() {
                let (t, e) = (t as usize, e as usize);
                triangles[t].edges[e] = id;
                if n == 0 {
                    triangles[t].owns_edge[e] = true;
                } else if j - k == 2 {
                    // A flat pair: the in-plane normals exactly opposite, so that the
                    // two faces and the edge split the plane without a gap or overlap.
                    let (mo, mt) = (triangles[ot].m[oe], triangles[t].m[e]);
                    if (mo + mt).length() < 1e-12 {
                        triangles[t].m[e] = -mo;
                    }
                }
                edge_normals.push(triangles[t].m[e]);
            }
            edges.push(Edge {
                a,
                b,
                normals: (start, edge_normals.len() as u32),
                dirs: (0, 0),
            });
            k = j;
        }
        // Vertex owners and the directions of the edges from each vertex.
        let nv = vertices.len();
        let mut owner = alloc::vec![u32::MAX; nv];
        for (t, tri) in triangles.iter_mut().enumerate() {
            for c in 0..3 {
                let v = tri.v[c] as usize;
                if owner[v] == u32::MAX {
                    owner[v] = t as u32;
                    tri.owns_vertex[c] = true;
                }
            }
        }
        let mut count = alloc::vec![0u32; nv + 1];
        for e in &edges {
            count[e.a as usize + 1] += 1;
            count[e.b as usize + 1] += 1;
        }
        for v in 0..nv {
            count[v + 1] += count[v];
        }
        let mut vertex_dirs = alloc::vec![DVec3::ZERO; count[nv] as usize];
        let mut fill = count.clone();
        for e in &mut edges {
            let (pa, pb) = (vertices[e.a as usize], vertices[e.b as usize]);
            let u = (pb - pa).normalize_or_zero();
            e.dirs = (fill[e.a as usize], fill[e.b as usize]);
            vertex_dirs[fill[e.a as usize] as usize] = u;
            fill[e.a as usize] += 1;
            vertex_dirs[fill[e.b as usize] as usize] = -u;
            fill[e.b as usize] += 1;
        }
        for tri in &mut triangles {
            tri.edge_start = tri.edges.map(|e| vertices[edges[e as usize].a as usize]);
            // Corner c meets edges c and c + 2.
            let away = |e: u32, v: u32| {
                let e = &edges[e as usize];
                if e.a == v {
                    e.dirs.0
                } else {
                    e.dirs.1
                }
            };
            for c in 0..3 {
                let v = tri.v[c];
                tri.corner_dirs[c] = [away(tri.edges[c], v), away(tri.edges[(c + 2) % 3], v)];
            }
        }
        let vertex_dirs_at = (0..nv).map(|v| (count[v], count[v + 1])).collect();
        let mut data = MeshData {
            vertices,
            triangles,
            edges,
            edge_normals,
            vertex_dirs_at,
            vertex_dirs,
            lo,
            hi,
            cell: 1.0,
            dims: [1; 3],
            cell_start: Vec::new(),
            cell_triangles: Vec::new(),
            defect,
            max_radius,
        };
        if data.defect.is_none() && !data.triangles.is_empty() {
            data.build_grid();
        }
        data
    }

    /// The cells: about the median triangle's size, at most 2^22 of them.
    fn build_grid(&mut self) {
        let mut sizes: Vec<f64> = (0..self.triangles.len())
            .map(|k| {
                let (a, b) = self.tri_box(k);
                (b - a).max_element()
            })
            .collect();
        sizes.sort_unstable_by(f64::total_cmp);
        let span = (self.hi - self.lo).max_element();
        let mut cell = fmax(fmax(sizes[sizes.len() / 2], span * 1e-6), 1e-9);
        let dims = |cell: f64| {
            let d = (self.hi - self.lo) / cell;
            [d.x, d.y, d.z].map(|x| (libm::floor(x) as u32).saturating_add(1))
        };
        while dims(cell).iter().map(|&d| d as u64).product::<u64>() > 1 << 22 {
            cell *= 2.0;
        }
        self.cell = cell;
        self.dims = dims(cell);
        let ncell = self.dims.iter().product::<u32>() as usize;
        let mut count = alloc::vec![0u32; ncell + 1];
        for k in 0..self.triangles.len() {
            let (a, b) = self.tri_box(k);
            let cells = (self.cell_of(a), self.cell_of(b));
            self.triangles[k].cells = cells;
            self.each_cell(cells, |c| count[c + 1] += 1);
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut list = alloc::vec![0u32; count[ncell] as usize];
        for k in 0..self.triangles.len() {
            let cells = self.triangles[k].cells;
            self.each_cell(cells, |c| {
                list[fill[c] as usize] = k as u32;
                fill[c] += 1;
            });
        }
        self.cell_start = count;
        self.cell_triangles = list;
    }

    fn tri_box(&self, k: usize) -> (DVec3, DVec3) {
        let p = self.triangles[k].v.map(|i| self.vertices[i as usize]);
        (vmin(vmin(p[0], p[1]), p[2]), vmax(vmax(p[0], p[1]), p[2]))
    }

    /// The cell holding p, clamped to the grid.
    fn cell_of(&self, p: DVec3) -> [u32; 3] {
        let d = (p - self.lo) / self.cell;
        let mut c = [0u32; 3];
        for (i, x) in [d.x, d.y, d.z].into_iter().enumerate() {
            let f = libm::floor(x);
            c[i] = if f <= 0.0 || f.is_nan() {
                0
            } else {
                (f as u32).min(self.dims[i] - 1)
            };
        }
        c
    }

    fn each_cell(&self, (lo, hi): ([u32; 3], [u32; 3]), mut f: impl FnMut(usize)) {
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    f(((z * self.dims[1] + y) * self.dims[0] + x) as usize);
                }
            }
        }
    }

    /// Each triangle whose cells meet the box [lo, hi], once, in no particular order.
    fn query(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(u32)) {
        if self.cell_start.is_empty() || lo.cmpgt(self.hi).any() || hi.cmplt(self.lo).any() {
            return;
        }
        let q = (self.cell_of(lo), self.cell_of(hi));
        for z in q.0[2]..=q.1[2] {
            for y in q.0[1]..=q.1[1] {
                for x in q.0[0]..=q.1[0] {
                    let c = ((z * self.dims[1] + y) * self.dims[0] + x) as usize;
                    let at = [x, y, z];
                    for &t in &self.cell_triangles
                        [self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
                    {
                        // Named from the first cell of the query it overlaps.
                        let tc = self.triangles[t as usize].cells.0;
                        if (0..3).all(|i| at[i] == tc[i].max(q.0[i])) {
                            f(t);
                        }
                    }
                }
            }
        }
    }

    /// The squared distance from x to triangle k (for the candidate test).
    fn distance2(&self, k: usize, x: DVec3) -> f64 {
        let t = &self.triangles[k];
        let p = t.v.map(|i| self.vertices[i as usize]);
        let s = [0, 1, 2].map(|e| (x - p[e]).dot(t.m[e]));
        if s.iter().all(|&s| s < 0.0) {
            let h = (x - p[0]).dot(t.normal);
            return h * h;
        }
        let mut best = f64::INFINITY;
        for e in 0..3 {
            let (a, b) = (p[e], p[(e + 1) % 3]);
            let d = b - a;
            let u = fmin(fmax((x - a).dot(d) / d.length_squared(), 0.0), 1.0);
            best = fmin(best, (x - (a + d * u)).length_squared());
        }
        best
    }

    /// Whether the centre x lies in the normal cone of vertex v: behind v along every edge
    /// that meets it, within an angle of [`VERTEX_SLACK`] rad. The slack makes the corner
    /// win where the faces and edges around it would decide by rounding (a centre over a
    /// vertex of a tilted plane projects onto it only to within rounding); faces and edges
    /// give way to it, so it adds no second contact, and it moves the normal by at most
    /// the slack.
    ///
    /// Most centres lie far outside the cone, so a bound without the square root decides
    /// them first: |w| ≤ |w|₁, so fl(2 · slack · |w|₁) exceeds fl(slack · √|w|²) for any
    /// w ≠ 0 (the roundings of either are a few ulps, not a factor of 2), and a direction
    /// beyond it is beyond the exact test's limit too. The directions `first` (indices
    /// into `vertex_dirs`, of the edges the caller stands by) are tried first, as the
    /// likeliest to decide. The answer is the exact test's.
    #[inline(always)]
    fn in_vertex_cone(&self, v: u32, x: DVec3, first: &[u32]) -> bool {
        let w = x - self.vertices[v as usize];
        let bound = 2.0 * VERTEX_SLACK * (w.x.abs() + w.y.abs() + w.z.abs());
        for &d in first {
            if w.dot(self.vertex_dirs[d as usize]) > bound {
                return false;
            }
        }
        self.in_vertex_cone_rest(v, w, bound)
    }

    /// [`MeshData::in_vertex_cone`] once the caller's directions have not decided: every
    /// direction against the bound, then the exact test.
    #[inline(never)]
    fn in_vertex_cone_rest(&self, v: u32, w: DVec3, bound: f64) -> bool {
        let (i, j) = self.vertex_dirs_at[v as usize];
        let dirs = &self.vertex_dirs[i as usize..j as usize];
        if dirs.iter().any(|u| w.dot(*u) > bound) {
            return false;
        }
        let slack = VERTEX_SLACK * sqrt(w.length_squared());
        dirs.iter().all(|u| w.dot(*u) <= slack)
    }

    /// The contact of triangle k's face or of a feature it owns with a sphere.
    #[inline(always)]
    fn touch(&self, k: usize, x: DVec3, r: f64) -> Option<WallContact> {
        let t = &self.triangles[k];
        // Every point of the triangle (face, edges, corners) is at least |h| from the
        // centre, so nothing of it touches at |h| >= r. The reject waits until r (1 + 1e-9),
        // far above the rounding of the edge and corner distances below (ulps of the
        // coordinates, < 1e-12 m within the lattice's ±2048 m), so it returns None only
        // where the full test would: the same bits, without the cone tests.
        let h = (x - self.vertices[t.v[0] as usize]).dot(t.normal);
        if !(h.abs() < r * (1.0 + 1e-9)) {
            return None;
        }
        // Every point of the triangle lies on the inner side of each edge's line, so a
        // centre s[e] > 0 outside edge e is at least s[e] from it in the plane and
        // √(h² + s[e]²) in all: on a surface of many triangles a touching sphere dips into
        // the plane by little, so its neighbours' triangles end at their first such edge.
        // The margin (r² (1 + 1e-8)) is far above the rounding of either side, as the
        // reject above's: None only where the edge and corner tests would say None.
        let (h2, reach2) = (h * h, r * r * (1.0 + 1e-8));
        let side = |e: usize| {
            let s = (x - t.edge_start[e]).dot(t.m[e]);
            if s > 0.0 && h2 + s * s >= reach2 {
                None
            } else {
                Some(s)
            }
        };
        let s = [side(0)?, side(1)?, side(2)?];
        let to = |c: DVec3| {
            let w = x - c;
            let d2 = w.length_squared();
            (d2 < r * r && d2 > 0.0).then_some((d2, w))
        };
        let contact = |(d2, w): (f64, DVec3)| {
            let d = sqrt(d2);
            WallContact {
                normal: w / d,
                overlap: r - d,
            }
        };
        if s.iter().all(|&s| s < 0.0) {
            // Inside the face, unless on the normal line of a corner (then the corner's
            // owner reports it, and no face of its fan does).
            for c in 0..3 {
                if self.in_vertex_cone(t.v[c], x, &t.corner_dirs[c]) {
                    return if t.owns_vertex[c] {
                        to(self.vertices[t.v[c] as usize]).map(contact)
                    } else {
                        None
                    };
                }
            }
            let d = h.abs();
            if !(d < r && d > 0.0) {
                return None;
            }
            let normal = if h > 0.0 { t.normal } else { -t.normal };
            return Some(WallContact {
                normal,
                overlap: r - d,
            });
        }
        // The nearest owned edge or vertex whose normal cone holds the centre.
        let mut best: Option<(f64, DVec3)> = None;
        let mut consider = |c: DVec3| {
            if let Some((d2, w)) = to(c) {
                if best.is_none_or(|(b, _)| d2 < b) {
                    best = Some((d2, w));
                }
            }
        };
        for e in 0..3 {
            if !t.owns_edge[e] || s[e] < 0.0 {
                continue;
            }
            let edge = &self.edges[t.edges[e] as usize];
            let (a, b) = (t.edge_start[e], self.vertices[edge.b as usize]);
            let d = b - a;
            // Between the ends, and over neither end's corner (which wins).
            let along = (x - a).dot(d);
            if !(along > 0.0 && (x - b).dot(d) < 0.0)
                || self.in_vertex_cone(edge.a, x, &[edge.dirs.0])
                || self.in_vertex_cone(edge.b, x, &[edge.dirs.1])
            {
                continue;
            }
            let (i, j) = (edge.normals.0 as usize, edge.normals.1 as usize);
            if self.edge_normals[i..j]
                .iter()
                .all(|m| (x - a).dot(*m) >= 0.0)
            {
                consider(a + d * (along / d.length_squared()));
            }
        }
        for c in 0..3 {
            if t.owns_vertex[c] && self.in_vertex_cone(t.v[c], x, &t.corner_dirs[c]) {
                consider(self.vertices[t.v[c] as usize]);
            }
        }
        best.map(contact)
    }
}

impl Shape for Mesh {
    const TAG: u64 = 6;
    const NAME: &'static str = "mesh";

    fn multi_feature(&self) -> bool {
        true
    }

    /// Check wall `w`: at least one triangle, finite corners, no triangle of zero area,
    /// and no more than [`MAX_NEAR`] triangles within reach of one sphere.
    fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
        let d = &*self.data;
        if d.triangles.is_empty() {
            return Err(ConfigError::new(
                format!("walls[{w}].triangles"),
                0,
                "at least one triangle",
            ));
        }
        if let Some((t, why)) = d.defect {
            return Err(ConfigError::new(
                format!("walls[{w}].triangles[{t}]"),
                why,
                "a triangle with finite corners and an area > 0",
            ));
        }
        let reach = 2.0 * (ctx.r_max + ctx.margin);
        for k in 0..d.triangles.len() {
            let n = self.crowd(k, reach);
            if n > MAX_NEAR {
                return Err(ConfigError::new(
                    format!("walls[{w}].triangles[{k}]"),
                    format!("{n} triangles within {reach:.3e} m"),
                    format!(
                        "at most {MAX_NEAR} triangles within 2 (r_max + skin) of one \
                         another (a mesh no finer than the spheres: coarsen it)"
                    ),
                ));
            }
        }
        Ok(())
    }

    fn fingerprint(&self, h: &mut StateHasher) {
        let d = &*self.data;
        h.word(Self::TAG);
        h.word(d.triangles.len() as u64);
        for t in &d.triangles {
            for &v in &t.v {
                let p = d.vertices[v as usize];
                h.f64(p.x);
                h.f64(p.y);
                h.f64(p.z);
            }
        }
    }

    /// The triangles within `r + margin` of the centre, in increasing order, at the
    /// mesh's angle now (the world rebuilds before it has turned half a skin).
    fn near(
        &self,
        rel: DVec3,
        r: f64,
        margin: f64,
        frame: &WallFrame,
        mut feature: impl FnMut(u32),
    ) {
        let d = &*self.data;
        let rel = into_mesh(rel, frame);
        let reach = r + margin;
        let mut found: heapless::Vec<u32, MAX_NEAR> = heapless::Vec::new();
        let reach2 = reach * reach * (1.0 + 1e-9);
        d.query(rel - DVec3::splat(reach), rel + DVec3::splat(reach), |t| {
            if d.distance2(t as usize, rel) < reach2 && found.push(t).is_err() {
                unreachable!("the plan allows at most {MAX_NEAR} triangles near one sphere");
            }
        });
        found.sort_unstable();
        for t in found {
            feature(t);
        }
    }

    /// The contact in the mesh's own frame (turned back by the wall's angle), its normal
    /// turned forward again.
    fn touch(&self, rel: DVec3, r: f64, feature: u32, frame: &WallFrame) -> Option<WallContact> {
        let c = self
            .data
            .touch(feature as usize, into_mesh(rel, frame), r)?;
        Some(out_of_mesh(c, frame))
    }

    /// The group's centre turned into the mesh's frame once, and the triangle tests
    /// inlined into the loop (a contact returned through memory from a call per
    /// triangle stalled the wall loop on reading it back).
    #[inline(never)]
    fn touch_each(
        &self,
        rel: DVec3,
        r: f64,
        features: &[u32],
        frame: &WallFrame,
        mut each: impl FnMut(Option<WallContact>),
    ) {
        let x = into_mesh(rel, frame);
        for &f in features {
            each(
                self.data
                    .touch(f as usize, x, r)
                    .map(|c| out_of_mesh(c, frame)),
            );
        }
    }

    fn posed(&self) -> Option<f64> {
        Some(self.data.max_radius)
    }

    /// Triangles that share a vertex.
    fn adjacent(&self, a: u32, b: u32) -> bool {
        let d = &*self.data;
        let (va, vb) = (d.triangles[a as usize].v, d.triangles[b as usize].v);
        va.iter().any(|v| vb.contains(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The square [0, n h]² at height z0 cut into 2 n² triangles, diagonals alternating.
    pub(crate) fn plane(n: usize, h: f64, z0: f64) -> Vec<[[f64; 3]; 3]> {
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..n {
                // Each coordinate from its grid index, so shared corners have equal bits.
                let (x0, y0) = (i as f64 * h, j as f64 * h);
                let (x1, y1) = ((i + 1) as f64 * h, (j + 1) as f64 * h);
                let c = |x: f64, y: f64| [x, y, z0];
                if (i + j) % 2 == 0 {
                    t.push([c(x0, y0), c(x1, y0), c(x1, y1)]);
                    t.push([c(x0, y0), c(x1, y1), c(x0, y1)]);
                } else {
                    t.push([c(x0, y0), c(x1, y0), c(x0, y1)]);
                    t.push([c(x1, y0), c(x1, y1), c(x0, y1)]);
                }
            }
        }
        t
    }

    fn contacts(m: &Mesh, x: DVec3, r: f64) -> Vec<(u32, WallContact)> {
        let mut out = Vec::new();
        m.near(x, r, 0.0, &WallFrame::REST, |f| {
            if let Some(c) = m.touch(x, r, f, &WallFrame::REST) {
                out.push((f, c));
            }
        });
        out
    }

    #[test]
    fn a_tessellated_plane_gives_one_contact_everywhere_including_edges_and_vertices() {
        let m = Mesh::new(&plane(8, 0.01, 0.0));
        assert_eq!(m.vertices().len(), 81, "welded");
        let r = 0.003;
        // On a grid of points that includes vertices, edges and diagonals exactly.
        for i in 4..=60 {
            for j in 4..=60 {
                let x = DVec3::new(i as f64 * 0.00125, j as f64 * 0.00125, 0.0029);
                let c = contacts(&m, x, r);
                assert_eq!(c.len(), 1, "at {x}: {c:?}");
                let wc = c[0].1;
                // On an edge or vertex the closest point carries rounding: 1e-15.
                assert!((wc.normal - DVec3::Z).length() < 1e-12, "{wc:?}");
                assert!((wc.overlap - 1e-4).abs() < 1e-15, "{wc:?}");
            }
        }
        // Below the shell: pushed down.
        let c = contacts(&m, DVec3::new(0.04, 0.04, -0.001), r);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].1.normal, -DVec3::Z);
    }

    #[test]
    fn a_convex_ridge_gives_one_contact_and_an_inner_corner_two() {
        // Two faces meeting at x = 0 along y: a roof (ridge up) at 30° each way.
        let s = 0.5f64; // tan of the slope's angle-ish
        let roof = [
            [[-0.01, 0.0, -0.01 * s], [0.0, 0.0, 0.0], [0.0, 0.02, 0.0]],
            [
                [-0.01, 0.0, -0.01 * s],
                [0.0, 0.02, 0.0],
                [-0.01, 0.02, -0.01 * s],
            ],
            [
                [0.0, 0.0, 0.0],
                [0.01, 0.0, -0.01 * s],
                [0.01, 0.02, -0.01 * s],
            ],
            [[0.0, 0.0, 0.0], [0.01, 0.02, -0.01 * s], [0.0, 0.02, 0.0]],
        ];
        let m = Mesh::new(&roof);
        let r = 0.002;
        // Above the ridge: the edge alone, with the normal straight up.
        let c = contacts(&m, DVec3::new(0.0, 0.01, 0.0015), r);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!((c[0].1.normal - DVec3::Z).length() < 1e-15);
        assert!((c[0].1.overlap - 0.0005).abs() < 1e-15);
        // Under the ridge (the shell's other side, a valley): both faces.
        let c = contacts(&m, DVec3::new(0.0, 0.01, -0.0015), r);
        assert_eq!(c.len(), 2, "{c:?}");
        assert!((c[0].1.overlap - c[1].1.overlap).abs() < 1e-15);
        // Beyond the free end of the ridge (y < 0): its vertex.
        let c = contacts(&m, DVec3::new(0.0, -0.001, 0.001), r);
        assert_eq!(c.len(), 1, "{c:?}");
        let want = DVec3::new(0.0, -0.001, 0.001).normalize();
        assert!((c[0].1.normal - want).length() < 1e-12, "{c:?}");
    }

    #[test]
    fn a_turned_mesh_touches_where_the_turned_triangles_are() {
        // One triangle off the axis, turned a quarter turn: a sphere over where it now
        // lies touches it, one over where it lay does not.
        let m = Mesh::new(&[[
            [0.02, -0.005, 0.0],
            [0.03, -0.005, 0.0],
            [0.025, 0.005, 0.0],
        ]]);
        let (sin, cos) = libm::sincos(0.5 * core::f64::consts::PI);
        let quarter = WallFrame {
            omega: 1.0,
            cos,
            sin,
            ..WallFrame::REST
        };
        let r = 0.003;
        let x_old = DVec3::new(0.025, 0.0, 0.002);
        let x_new = DVec3::new(0.0, 0.025, 0.002);
        let at = |x: DVec3, f: &WallFrame| {
            let mut c = Vec::new();
            m.near(x, r, 0.0, f, |t| {
                if let Some(wc) = m.touch(x, r, t, f) {
                    c.push(wc);
                }
            });
            c
        };
        assert_eq!(at(x_old, &WallFrame::REST).len(), 1);
        assert!(at(x_old, &quarter).is_empty());
        let c = at(x_new, &quarter);
        assert_eq!(c.len(), 1);
        assert!((c[0].normal - DVec3::Z).length() < 1e-15 && (c[0].overlap - 0.001).abs() < 1e-15);
        // A tilted triangle: the normal turns with it.
        let tilted = Mesh::new(&[[
            [0.02, -0.005, 0.0],
            [0.03, -0.005, 0.01],
            [0.025, 0.005, 0.005],
        ]]);
        let n0 = {
            let mut n = DVec3::ZERO;
            let x = DVec3::new(0.025, 0.0, 0.008);
            tilted.near(x, r, 0.0, &WallFrame::REST, |t| {
                n = tilted.touch(x, r, t, &WallFrame::REST).unwrap().normal;
            });
            n
        };
        let x = DVec3::new(0.0, 0.025, 0.008);
        let mut n1 = DVec3::ZERO;
        tilted.near(x, r, 0.0, &quarter, |t| {
            n1 = tilted.touch(x, r, t, &quarter).unwrap().normal;
        });
        assert!(
            (n1 - DVec3::new(-n0.y, n0.x, n0.z)).length() < 1e-12,
            "{n0} {n1}"
        );
        assert!(m.posed().is_some());
    }

    #[test]
    fn the_order_of_the_triangles_does_not_change_the_topology() {
        let t = plane(4, 0.01, 0.0);
        let mut rev = t.clone();
        rev.reverse();
        let (a, b) = (Mesh::new(&t), Mesh::new(&rev));
        assert_eq!(a.vertices().len(), b.vertices().len());
        assert_eq!(a.data.edges.len(), b.data.edges.len());
        let ctx = WallContext {
            r_max: 0.003,
            confining_radius: f64::INFINITY,
            margin: 0.001,
        };
        assert!(a.validate(0, &ctx).is_ok());
        let bad = Mesh::new(&[[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]]);
        let e = bad.validate(3, &ctx).unwrap_err();
        assert_eq!(e.field, "walls[3].triangles[0]");
        let once = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]];
        let twice = [once, [once[1], once[2], once[0]]];
        let e = Mesh::new(&twice).validate(0, &ctx).unwrap_err();
        assert_eq!(e.field, "walls[0].triangles[1]", "{e}");
        // A fan of 300 slivers around one vertex is finer than the spheres.
        let fan: Vec<[[f64; 3]; 3]> = (0..300)
            .map(|k| {
                let a = |k: usize| {
                    let t = k as f64 * core::f64::consts::TAU / 300.0;
                    [0.05 * libm::cos(t), 0.05 * libm::sin(t), 0.0]
                };
                [[0.0; 3], a(k), a(k + 1)]
            })
            .collect();
        let e = Mesh::new(&fan).validate(0, &ctx).unwrap_err();
        assert!(e.field.starts_with("walls[0].triangles["), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// A tilted tessellated square: a sphere anywhere over it (on faces, edges,
        /// vertices) has one contact, the plane's normal and overlap.
        #[test]
        fn a_tilted_tessellation_feels_like_its_plane(
            ax in -1.2f64..1.2,
            az in 0.0f64..6.3,
            u in 0.05f64..0.95,
            v in 0.05f64..0.95,
            snap in 0u8..3,
            overlap in 1e-7f64..1e-3,
            below in proptest::bool::ANY,
        ) {
            let rot = glam::DMat3::from_rotation_z(az) * glam::DMat3::from_rotation_x(ax);
            let tris: Vec<[[f64; 3]; 3]> = plane(6, 0.01, 0.0)
                .into_iter()
                .map(|t| t.map(|c| (rot * DVec3::from_array(c)).to_array()))
                .collect();
            let m = Mesh::new(&tris);
            // Snap the footprint onto a vertex (1) or an edge (2) of the grid.
            let (u, v) = match snap {
                1 => ((u * 6.0).round() / 6.0, (v * 6.0).round() / 6.0),
                2 => ((u * 6.0).round() / 6.0, v),
                _ => (u, v),
            };
            let foot = rot * DVec3::new(u * 0.06, v * 0.06, 0.0);
            let n = rot * DVec3::Z;
            let r = 0.003;
            let side = if below { -1.0 } else { 1.0 };
            let x = foot + n * (side * (r - overlap));
            let c = contacts(&m, x, r);
            proptest::prop_assert_eq!(c.len(), 1, "{:?}", c);
            let wc = c[0].1;
            proptest::prop_assert!((wc.normal - n * side).length() < 1e-9, "{:?}", wc);
            proptest::prop_assert!((wc.overlap - overlap).abs() < 1e-12, "{:?}", wc);
        }

        /// Small meshes with shared corners, flat and folded neighbours, crossing
        /// triangles (corners on a 3 × 3 × 2 grid in a 2 cm box): the deepest contact is
        /// the nearest point of a brute-force search over the triangles, within 1e-12 m,
        /// and a sphere out of reach of every triangle has none, so no reject of the
        /// triangle test drops a contact the full test would find. (A centre on a
        /// triangle itself has no normal there and is left out.)
        #[test]
        fn the_deepest_contact_is_the_nearest_point_of_the_mesh(
            corners in proptest::collection::vec(0u8..18, 3..25),
            x in -0.015f64..0.015,
            y in -0.015f64..0.015,
            z in -0.01f64..0.015,
            r in 1e-3f64..1e-2,
        ) {
            let corner = |k: u8| {
                DVec3::new(
                    0.01 * (k % 3) as f64 - 0.01,
                    0.01 * ((k / 3) % 3) as f64 - 0.01,
                    0.005 * (k / 9) as f64,
                )
            };
            let tris: Vec<[DVec3; 3]> = corners
                .chunks_exact(3)
                .map(|c| [corner(c[0]), corner(c[1]), corner(c[2])])
                .collect();
            let m = Mesh::new(&tris.iter().map(|t| t.map(|c| c.to_array())).collect::<Vec<_>>());
            proptest::prop_assume!(m.data.defect.is_none());
            let centre = DVec3::new(x, y, z);
            let nearest = tris
                .iter()
                .map(|t| brute_distance(centre, *t))
                .fold(f64::INFINITY, fmin);
            proptest::prop_assume!(nearest > 1e-12);
            let deepest = contacts(&m, centre, r)
                .iter()
                .map(|(_, c)| c.overlap)
                .fold(None, |d: Option<f64>, o| Some(d.map_or(o, |d| fmax(d, o))));
            match deepest {
                Some(o) => proptest::prop_assert!(
                    ((r - o) - nearest).abs() < 1e-12,
                    "deepest overlap {}, brute force {}", o, r - nearest
                ),
                None => proptest::prop_assert!(
                    nearest > r - 1e-12,
                    "no contact at {} < r = {}", nearest, r
                ),
            }
        }
    }

    /// The distance from p to triangle (a, b, c) the plain way: to the plane where p
    /// projects inside, else to the nearest edge.
    fn brute_distance(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
        let n = (b - a).cross(c - a).normalize();
        let inside = |u: DVec3, v: DVec3| (v - u).cross(p - u).dot(n) >= 0.0;
        if inside(a, b) && inside(b, c) && inside(c, a) {
            return (p - a).dot(n).abs();
        }
        let segment = |u: DVec3, v: DVec3| {
            let d = v - u;
            let t = fmin(fmax((p - u).dot(d) / d.length_squared(), 0.0), 1.0);
            (p - (u + d * t)).length()
        };
        fmin(fmin(segment(a, b), segment(b, c)), segment(c, a))
    }
}
