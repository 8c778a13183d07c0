//! The fields (the third MercuryCG axis): what is accumulated from a snapshot of the
//! particles and contacts, for any kernel on any grid, and their time averages.
//!
//! For one snapshot (Goldhirsch 2010; Weinhart et al. 2012), at a field point r:
//!
//! * density ρ = Σ m_i φ(r − r_i), kg/m³;
//! * momentum density P = Σ m_i v_i φ(r − r_i), kg/(m² s); velocity V = P/ρ, m/s;
//! * kinetic stress σ^k = Σ m_i v'_i ⊗ v'_i φ(r − r_i) = Σ m_i v_i ⊗ v_i φ − P ⊗ P/ρ, Pa,
//!   with v'_i = v_i − V(r) the fluctuation about the velocity *at the field point*;
//! * contact stress σ^c_αβ = Σ_pairs f_ij,α r_ij,β ∫₀¹ φ(r − r_i + s r_ij) ds plus
//!   Σ_wall contacts f_ik,α b_ik,β ∫₀¹ φ(r − r_i + s b_ik) ds, Pa, with f_ij the force
//!   on i from j, r_ij = r_i − r_j, and b_ik = r_i − c_ik from the contact point c_ik to
//!   the particle (the boundary term: the integral runs from the particle to the contact
//!   point). Each pair is counted once (½ Σ_i Σ_j over ordered pairs).
//!
//! **Sign convention: compressive stress is positive.** Momentum balance reads
//! ∂P/∂t + ∇·(ρ V ⊗ V) = −∇·(σ^k + σ^c) + ρ g + t, t = Σ f_ik φ(r − c_ik) the traction
//! of the walls. The seed paper writes σ^k = −Σ m v′v′φ and σ^c = −½ΣΣ f r_ij ∫φ
//! (tension positive); its kinetic pressure p^k = Tr σ^k is positive in its figures,
//! which is Tr σ^k here. So σ_here = −σ_paper, and p^k = Tr σ^k ≥ 0 means the same
//! thing in both.
//!
//! Axisymmetric grids average the 3D fields over the azimuth, in the cylindrical frame
//! of each ring: a particle at angle θ_i contributes through the azimuthal moments
//! W_n = ⟨φ cos nΔ⟩ of the kernel (Δ = θ − θ_i; [`super::kernel::ring_moments`]); a
//! contact through the 3D line integral integrated over θ numerically. ρ, P,
//! Σ m v ⊗ v φ and σ^c are then exactly the azimuthal averages of the 3D fields, and
//! V = P/ρ and σ^k are derived from those averages (fluctuations about the ring's mean
//! velocity, as with any kernel).

use super::geometry::{Geometry, Grid};
use super::kernel::{
    ring_moments, segment_integral, AnyKernel, Kernel, Quadrature, RING_CONTACT_POINTS, RING_POINTS,
};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use silodem_core::world::ContactRecord;
use silodem_core::World;
use std::f64::consts::PI;

/// A dump (`particles_csv` or `contacts_csv`) that is not in its format.
#[derive(Clone, Debug, PartialEq)]
pub enum DumpCsvError {
    /// The first line is not the expected header.
    Header {
        /// The first line.
        found: String,
        /// The format's header.
        expected: &'static str,
    },
    /// A cell that is not a number (1-based line).
    Number {
        /// The line.
        line: usize,
        /// The parser's complaint.
        source: std::num::ParseFloatError,
    },
    /// A row without the format's number of columns.
    Columns {
        /// The line.
        line: usize,
        /// Columns found.
        found: usize,
        /// Columns of the format.
        expected: usize,
    },
}

impl std::fmt::Display for DumpCsvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DumpCsvError::Header { found, expected } => {
                write!(f, "header `{found}` is not `{expected}`")
            }
            DumpCsvError::Number { line, source } => write!(f, "line {line}: {source}"),
            DumpCsvError::Columns {
                line,
                found,
                expected,
            } => {
                write!(f, "line {line}: {found} columns, not {expected}")
            }
        }
    }
}

impl std::error::Error for DumpCsvError {}

/// Symmetric tensor components in storage order: xx, yy, zz, xy, xz, yz (or rr, θθ,
/// zz, rθ, rz, θz).
pub const SYM: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// One particle of a snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleSample {
    /// Identity.
    pub id: u32,
    /// Centre relative to the silo axis point, m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Mass, kg.
    pub mass: f64,
}

/// One contact of a snapshot: the force on a particle i and the segment its stress
/// lives on, from r_i to r_i − `branch`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample {
    /// Force on i, N.
    pub force: DVec3,
    /// Centre of i relative to the silo axis point, m.
    pub centre: DVec3,
    /// r_i − r_j for a pair, r_i − c (c the contact point) for a wall contact, m.
    pub branch: DVec3,
}

impl ContactSample {
    /// The sample of a recorded contact.
    pub fn of(r: &ContactRecord) -> ContactSample {
        ContactSample {
            force: r.force,
            centre: r.centre_i,
            branch: r.centre_i - r.other,
        }
    }
}

/// Put contact records in their one order, whatever the storage or the decomposition
/// they came from: by (i, j), which names a contact, with the bits breaking ties (so
/// equal keys with different values would still come out in one order).
pub fn sort_records(records: &mut [ContactRecord]) {
    records.sort_unstable_by_key(|r| {
        let bits = |v: DVec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        (r.i, r.j, bits(r.other), bits(r.force))
    });
}

/// Particles (and optionally contacts) at one instant.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time: f64,
    /// The particles.
    pub particles: Vec<ParticleSample>,
    /// The contacts of the last force evaluation (`None`: not known, no contact stress).
    pub contacts: Option<Vec<ContactSample>>,
}

impl Snapshot {
    /// The owned particles of `worlds` (one serial world, or the domains of a
    /// decomposition) and, with `contacts`, their recorded contacts
    /// ([`World::record_contacts`] must have been on during the last step).
    ///
    /// Particles are listed by id and contacts by (i, j), whatever the storage order or
    /// the decomposition, so the float sums of a sample add in one order and the fields
    /// are the same bits serially and on any number of domains.
    pub fn from_worlds(worlds: &[&World], contacts: bool) -> Snapshot {
        let mut records = Vec::new();
        let mut s = Snapshot {
            time: worlds.first().map_or(0.0, |w| w.time()),
            particles: Vec::new(),
            contacts: contacts.then(Vec::new),
        };
        for w in worlds {
            let (ids, masses) = (&w.particles().id, &w.particles().mass);
            for k in 0..w.len() {
                if w.is_ghost(k) {
                    continue;
                }
                s.particles.push(ParticleSample {
                    id: ids[k],
                    position: w.relative_position(k),
                    velocity: w.velocity(k),
                    mass: masses[k],
                });
            }
            if contacts {
                records.extend_from_slice(w.contact_records());
            }
        }
        s.particles.sort_unstable_by_key(|p| p.id);
        if let Some(list) = s.contacts.as_mut() {
            sort_records(&mut records);
            list.extend(records.iter().map(ContactSample::of));
        }
        s
    }

    /// A particle dump (`id,radius,x,y,z,vx,vy,vz,wx,wy,wz`, see `dump::particles_csv`)
    /// at time `time`, masses from the particle density (kg/m³). Dumps hold no forces:
    /// no contacts.
    pub fn from_dump_csv(text: &str, density: f64, time: f64) -> Result<Snapshot, DumpCsvError> {
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("").replace(' ', "");
        const HEADER: &str = "id,radius,x,y,z,vx,vy,vz,wx,wy,wz";
        if header != HEADER {
            return Err(DumpCsvError::Header {
                found: header,
                expected: HEADER,
            });
        }
        let mut particles = Vec::new();
        for (k, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let cols: Vec<f64> = line
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|source| DumpCsvError::Number {
                    line: k + 2,
                    source,
                })?;
            if cols.len() != 11 {
                return Err(DumpCsvError::Columns {
                    line: k + 2,
                    found: cols.len(),
                    expected: 11,
                });
            }
            particles.push(ParticleSample {
                id: cols[0] as u32,
                position: DVec3::new(cols[2], cols[3], cols[4]),
                velocity: DVec3::new(cols[5], cols[6], cols[7]),
                mass: silodem_core::plan::sphere_mass(cols[1], density),
            });
        }
        Ok(Snapshot {
            time,
            particles,
            contacts: None,
        })
    }

    /// Total mass, kg.
    pub fn mass(&self) -> f64 {
        self.particles.iter().map(|p| p.mass).sum()
    }
}

/// The fields of one snapshot at the nodes of a grid (or at probe points), in the
/// grid's components.
#[derive(Clone, Debug, PartialEq)]
pub struct Fields {
    /// Coordinate system of the components.
    pub geometry: Geometry,
    /// ρ, kg/m³.
    pub rho: Vec<f64>,
    /// P, kg/(m² s).
    pub momentum: Vec<[f64; 3]>,
    /// Σ m v ⊗ v φ in [`SYM`] order, Pa.
    pub flux: Vec<[f64; 6]>,
    /// σ^c, row-major (σ_ab = Σ f_a d_b ∫φ), Pa; `None` without contacts.
    pub contact: Option<Vec<[f64; 9]>>,
}

/// σ^k = Σ m v ⊗ v φ − P ⊗ P/ρ (compressive positive), in [`SYM`] order, Pa.
pub fn kinetic_stress(rho: f64, momentum: [f64; 3], flux: [f64; 6]) -> [f64; 6] {
    if rho.is_nan() || rho <= 0.0 {
        return [0.0; 6];
    }
    let mut s = [0.0; 6];
    for (c, &(a, b)) in SYM.iter().enumerate() {
        s[c] = flux[c] - momentum[a] * momentum[b] / rho;
    }
    s
}

impl Fields {
    fn zeros(geometry: Geometry, n: usize, contact: bool) -> Fields {
        Fields {
            geometry,
            rho: vec![0.0; n],
            momentum: vec![[0.0; 3]; n],
            flux: vec![[0.0; 6]; n],
            contact: contact.then(|| vec![[0.0; 9]; n]),
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.rho.len()
    }

    /// Whether there is no node.
    pub fn is_empty(&self) -> bool {
        self.rho.is_empty()
    }

    /// σ^k at node k, [`SYM`] order, Pa.
    pub fn kinetic(&self, k: usize) -> [f64; 6] {
        kinetic_stress(self.rho[k], self.momentum[k], self.flux[k])
    }

    /// The snapshot's fields as a one-sample average (σ^k evaluated).
    pub fn instant(&self) -> MeanFields {
        MeanFields {
            geometry: self.geometry,
            samples: 1,
            rho: self.rho.clone(),
            momentum: self.momentum.clone(),
            kinetic: (0..self.len()).map(|k| self.kinetic(k)).collect(),
            contact: self.contact.clone(),
        }
    }

    #[inline]
    fn add_particle(&mut self, idx: usize, mass: f64, phi: f64, v: DVec3) {
        let mp = mass * phi;
        self.rho[idx] += mp;
        let m = &mut self.momentum[idx];
        m[0] += mp * v.x;
        m[1] += mp * v.y;
        m[2] += mp * v.z;
        let f = &mut self.flux[idx];
        f[0] += mp * v.x * v.x;
        f[1] += mp * v.y * v.y;
        f[2] += mp * v.z * v.z;
        f[3] += mp * v.x * v.y;
        f[4] += mp * v.x * v.z;
        f[5] += mp * v.y * v.z;
    }

    #[inline]
    fn add_contact(&mut self, idx: usize, f: [f64; 3], d: [f64; 3], weight: f64) {
        if let Some(c) = self.contact.as_mut() {
            let s = &mut c[idx];
            for a in 0..3 {
                let fa = f[a] * weight;
                for b in 0..3 {
                    s[3 * a + b] += fa * d[b];
                }
            }
        }
    }
}

/// The fields of `snap` at the nodes of `grid` with `kernel` (contact stress when the
/// snapshot has contacts).
pub fn sample(grid: &Grid, kernel: &AnyKernel, snap: &Snapshot) -> Fields {
    sample_any(grid, kernel, snap, true)
}

/// The fields of `snap` without the contact stress (ρ, P, Σ m v ⊗ v φ only).
pub fn sample_kinetic(grid: &Grid, kernel: &AnyKernel, snap: &Snapshot) -> Fields {
    sample_any(grid, kernel, snap, false)
}

fn sample_any(grid: &Grid, kernel: &AnyKernel, snap: &Snapshot, contacts: bool) -> Fields {
    match kernel {
        AnyKernel::Gaussian(k) => sample_with(grid, k, snap, contacts),
        AnyKernel::Lucy(k) => sample_with(grid, k, snap, contacts),
        AnyKernel::Heaviside(k) => sample_with(grid, k, snap, contacts),
    }
}

fn sample_with<K: Kernel>(grid: &Grid, k: &K, snap: &Snapshot, contacts: bool) -> Fields {
    let contacts = snap.contacts.as_ref().filter(|_| contacts);
    let mut f = Fields::zeros(grid.geometry, grid.len(), contacts.is_some());
    match grid.geometry {
        Geometry::Cartesian => {
            cartesian_particles(grid, k, snap, &mut f);
            if let Some(c) = contacts {
                cartesian_contacts(grid, k, c, &mut f);
            }
        }
        Geometry::Axisymmetric => {
            axisymmetric_particles(grid, k, snap, &mut f);
            if let Some(c) = contacts {
                axisymmetric_contacts(grid, k, c, &mut f);
            }
        }
    }
    f
}

fn cartesian_particles<K: Kernel>(grid: &Grid, k: &K, snap: &Snapshot, f: &mut Fields) {
    let c = k.cutoff();
    let c2 = c * c;
    for p in &snap.particles {
        let x = p.position;
        let ri = grid.nodes_within(0, x.x - c, x.x + c);
        let rj = grid.nodes_within(1, x.y - c, x.y + c);
        for kk in grid.nodes_within(2, x.z - c, x.z + c) {
            let dz = grid.coordinate(2, kk) - x.z;
            for jj in rj.clone() {
                let dy = grid.coordinate(1, jj) - x.y;
                let d2 = dy * dy + dz * dz;
                if d2 >= c2 {
                    continue;
                }
                for ii in ri.clone() {
                    let dx = grid.coordinate(0, ii) - x.x;
                    let r2 = dx * dx + d2;
                    if r2 >= c2 {
                        continue;
                    }
                    let phi = k.value(r2);
                    f.add_particle(grid.index(ii, jj, kk), p.mass, phi, p.velocity);
                }
            }
        }
    }
}

fn segment_bounds(c: &ContactSample) -> (DVec3, DVec3) {
    let a = c.centre;
    let b = c.centre - c.branch;
    let (min, max) = (crate::maths::min, crate::maths::max);
    (
        DVec3::new(min(a.x, b.x), min(a.y, b.y), min(a.z, b.z)),
        DVec3::new(max(a.x, b.x), max(a.y, b.y), max(a.z, b.z)),
    )
}

fn cartesian_contacts<K: Kernel>(grid: &Grid, k: &K, contacts: &[ContactSample], f: &mut Fields) {
    let cut = k.cutoff();
    for c in contacts {
        let (lo, hi) = segment_bounds(c);
        let ri = grid.nodes_within(0, lo.x - cut, hi.x + cut);
        let rj = grid.nodes_within(1, lo.y - cut, hi.y + cut);
        let force = c.force.to_array();
        let d = c.branch.to_array();
        for kk in grid.nodes_within(2, lo.z - cut, hi.z + cut) {
            for jj in rj.clone() {
                for ii in ri.clone() {
                    let x = DVec3::new(
                        grid.coordinate(0, ii),
                        grid.coordinate(1, jj),
                        grid.coordinate(2, kk),
                    );
                    let l = segment_integral(k, x - c.centre, c.branch);
                    if l != 0.0 {
                        f.add_contact(grid.index(ii, jj, kk), force, d, l);
                    }
                }
            }
        }
    }
}

fn ring_quadrature() -> &'static Quadrature {
    static Q: std::sync::OnceLock<Quadrature> = std::sync::OnceLock::new();
    Q.get_or_init(|| Quadrature::gauss_legendre(RING_POINTS))
}

fn ring_contact_quadrature() -> &'static Quadrature {
    static Q: std::sync::OnceLock<Quadrature> = std::sync::OnceLock::new();
    Q.get_or_init(|| Quadrature::gauss_legendre(RING_CONTACT_POINTS))
}

/// Cylindrical components (r, θ, z) of `v` in the frame at angle (cos, sin).
#[inline]
fn cylindrical(v: DVec3, cos: f64, sin: f64) -> [f64; 3] {
    [v.x * cos + v.y * sin, -v.x * sin + v.y * cos, v.z]
}

fn axisymmetric_particles<K: Kernel>(grid: &Grid, k: &K, snap: &Snapshot, f: &mut Fields) {
    let quad = ring_quadrature();
    let c = k.cutoff();
    let c2 = c * c;
    for p in &snap.particles {
        let x = p.position;
        let rho = (x.x * x.x + x.y * x.y).sqrt();
        let (cos, sin) = if rho > 0.0 {
            (x.x / rho, x.y / rho)
        } else {
            (1.0, 0.0)
        };
        let [vr, vt, vz] = cylindrical(p.velocity, cos, sin);
        let m = p.mass;
        let ri = grid.nodes_within(0, rho - c, rho + c);
        for kk in grid.nodes_within(2, x.z - c, x.z + c) {
            let dz = grid.coordinate(2, kk) - x.z;
            for ii in ri.clone() {
                let ring = grid.coordinate(0, ii);
                let dr = ring - rho;
                if dr * dr + dz * dz >= c2 {
                    continue;
                }
                let [w0, w1, w2] = ring_moments(k, quad, ring, rho, dz);
                if w0 == 0.0 {
                    continue;
                }
                let idx = grid.index(ii, 0, kk);
                let (cc, ss) = (0.5 * (w0 + w2), 0.5 * (w0 - w2));
                f.rho[idx] += m * w0;
                let mo = &mut f.momentum[idx];
                mo[0] += m * vr * w1;
                mo[1] += m * vt * w1;
                mo[2] += m * vz * w0;
                let fl = &mut f.flux[idx];
                fl[0] += m * (vr * vr * cc + vt * vt * ss);
                fl[1] += m * (vr * vr * ss + vt * vt * cc);
                fl[2] += m * vz * vz * w0;
                fl[3] += m * vr * vt * w2;
                fl[4] += m * vr * vz * w1;
                fl[5] += m * vt * vz * w1;
            }
        }
    }
}

fn axisymmetric_contacts<K: Kernel>(
    grid: &Grid,
    k: &K,
    contacts: &[ContactSample],
    f: &mut Fields,
) {
    let quad = ring_contact_quadrature();
    let cut = k.cutoff();
    for c in contacts {
        let p0 = c.centre;
        let p1 = c.centre - c.branch;
        let radial = |p: DVec3| (p.x * p.x + p.y * p.y).sqrt();
        // Distance of the segment from the axis (its xy projection from the origin).
        let dxy = glam::DVec2::new(p1.x - p0.x, p1.y - p0.y);
        let oxy = glam::DVec2::new(p0.x, p0.y);
        let l2 = dxy.length_squared();
        let t = if l2 > 0.0 {
            crate::maths::clamp(-oxy.dot(dxy) / l2, 0.0, 1.0)
        } else {
            0.0
        };
        let r_min = (oxy + dxy * t).length();
        let r_max = crate::maths::max(radial(p0), radial(p1));
        let (z_lo, z_hi) = (crate::maths::min(p0.z, p1.z), crate::maths::max(p0.z, p1.z));
        let mid = 0.5 * (p0 + p1);
        let rho_m = radial(mid);
        let theta_m = libm::atan2(mid.y, mid.x);
        let bound = cut + 0.5 * c.branch.length();
        for kk in grid.nodes_within(2, z_lo - cut, z_hi + cut) {
            let z = grid.coordinate(2, kk);
            let dzm = z - mid.z;
            for ii in grid.nodes_within(0, r_min - cut, r_max + cut) {
                let ring = grid.coordinate(0, ii);
                let base = ring * ring + rho_m * rho_m + dzm * dzm;
                let prod = 2.0 * ring * rho_m;
                // The arc of the ring within `bound` of the segment's midpoint.
                let arc = if prod <= 1e-12 * bound * bound {
                    if base >= bound * bound {
                        continue;
                    }
                    PI
                } else {
                    let kappa = (base - bound * bound) / prod;
                    if kappa >= 1.0 {
                        continue;
                    }
                    if kappa <= -1.0 {
                        PI
                    } else {
                        libm::acos(kappa)
                    }
                };
                let idx = grid.index(ii, 0, kk);
                for (x, w) in quad.nodes.iter().zip(&quad.weights) {
                    let theta = theta_m + arc * x;
                    let (sin, cos) = libm::sincos(theta);
                    let point = DVec3::new(ring * cos, ring * sin, z);
                    let l = segment_integral(k, point - c.centre, c.branch);
                    if l == 0.0 {
                        continue;
                    }
                    let fc = cylindrical(c.force, cos, sin);
                    let dc = cylindrical(c.branch, cos, sin);
                    f.add_contact(idx, fc, dc, l * w * arc / (2.0 * PI));
                }
            }
        }
    }
}

/// The 3D (Cartesian-component) fields of `snap` at arbitrary `points` (a direct sum
/// over all particles and contacts: for checks and small probes, not for maps).
pub fn probe(kernel: &AnyKernel, snap: &Snapshot, points: &[DVec3]) -> Fields {
    match kernel {
        AnyKernel::Gaussian(k) => probe_with(k, snap, points),
        AnyKernel::Lucy(k) => probe_with(k, snap, points),
        AnyKernel::Heaviside(k) => probe_with(k, snap, points),
    }
}

fn probe_with<K: Kernel>(k: &K, snap: &Snapshot, points: &[DVec3]) -> Fields {
    let mut f = Fields::zeros(Geometry::Cartesian, points.len(), snap.contacts.is_some());
    let c = k.cutoff();
    let c2 = c * c;
    for (idx, &x) in points.iter().enumerate() {
        for p in &snap.particles {
            let d = x - p.position;
            if d.x.abs() >= c || d.y.abs() >= c || d.z.abs() >= c {
                continue;
            }
            let r2 = d.length_squared();
            if r2 < c2 {
                f.add_particle(idx, p.mass, k.value(r2), p.velocity);
            }
        }
        if let Some(contacts) = &snap.contacts {
            for ct in contacts {
                let (lo, hi) = segment_bounds(ct);
                if (x - lo).min_element() <= -c || (x - hi).max_element() >= c {
                    continue;
                }
                let l = segment_integral(k, x - ct.centre, ct.branch);
                if l != 0.0 {
                    f.add_contact(idx, ct.force.to_array(), ct.branch.to_array(), l);
                }
            }
        }
    }
    f
}

/// Time-averaged fields (or one snapshot's, with `samples` = 1).
#[derive(Clone, Debug, PartialEq)]
pub struct MeanFields {
    /// Coordinate system of the components.
    pub geometry: Geometry,
    /// Snapshots averaged.
    pub samples: u64,
    /// ⟨ρ⟩, kg/m³.
    pub rho: Vec<f64>,
    /// ⟨P⟩, kg/(m² s).
    pub momentum: Vec<[f64; 3]>,
    /// ⟨σ^k⟩ (the mean of each snapshot's σ^k), [`SYM`] order, Pa.
    pub kinetic: Vec<[f64; 6]>,
    /// ⟨σ^c⟩, row-major, Pa (`None` without contacts).
    pub contact: Option<Vec<[f64; 9]>>,
}

impl MeanFields {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.rho.len()
    }

    /// Whether there is no node.
    pub fn is_empty(&self) -> bool {
        self.rho.is_empty()
    }

    /// V = ⟨P⟩/⟨ρ⟩ (the mass-weighted mean velocity), m/s; `None` where ⟨ρ⟩ = 0.
    pub fn velocity(&self, k: usize) -> Option<[f64; 3]> {
        let r = self.rho[k];
        (r > 0.0).then(|| {
            let p = self.momentum[k];
            [p[0] / r, p[1] / r, p[2] / r]
        })
    }

    /// Kinetic pressure p^k = Tr ⟨σ^k⟩ (the seed paper's definition), Pa.
    pub fn kinetic_pressure(&self, k: usize) -> f64 {
        let s = self.kinetic[k];
        s[0] + s[1] + s[2]
    }

    /// Contact pressure Tr ⟨σ^c⟩ / 3, Pa.
    pub fn contact_pressure(&self, k: usize) -> Option<f64> {
        self.contact
            .as_ref()
            .map(|c| (c[k][0] + c[k][4] + c[k][8]) / 3.0)
    }
}

/// Values stored per node by an [`Accumulator`]: ρ, P (3), σ^k (6), σ^c (9).
pub const STRIDE: usize = 19;

/// Sums of snapshot fields over samples (what the runner checkpoints).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Accumulator {
    /// Snapshots added.
    pub samples: u64,
    /// Whether the contact stress is accumulated.
    pub contact: bool,
    /// [`STRIDE`] sums per node.
    pub sums: Vec<f64>,
}

impl Accumulator {
    /// Empty sums for `nodes` nodes.
    pub fn new(nodes: usize, contact: bool) -> Self {
        Self {
            samples: 0,
            contact,
            sums: vec![0.0; nodes * STRIDE],
        }
    }

    /// Add one snapshot's fields (σ^k evaluated per snapshot).
    pub fn add(&mut self, f: &MeanFields) {
        for k in 0..f.len() {
            let s = &mut self.sums[k * STRIDE..(k + 1) * STRIDE];
            s[0] += f.rho[k];
            for a in 0..3 {
                s[1 + a] += f.momentum[k][a];
            }
            for c in 0..6 {
                s[4 + c] += f.kinetic[k][c];
            }
            if let Some(ct) = &f.contact {
                for c in 0..9 {
                    s[10 + c] += ct[k][c];
                }
            }
        }
        self.samples += 1;
    }

    /// Add another accumulator's sums.
    pub fn merge(&mut self, other: &Accumulator) {
        for (a, b) in self.sums.iter_mut().zip(&other.sums) {
            *a += b;
        }
        self.samples += other.samples;
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.sums.iter_mut().for_each(|x| *x = 0.0);
        self.samples = 0;
    }

    /// The averages (zero fields when nothing was added).
    pub fn mean(&self, geometry: Geometry) -> MeanFields {
        let n = self.sums.len() / STRIDE;
        let inv = if self.samples > 0 {
            1.0 / self.samples as f64
        } else {
            0.0
        };
        let at = |k: usize, c: usize| self.sums[k * STRIDE + c] * inv;
        MeanFields {
            geometry,
            samples: self.samples,
            rho: (0..n).map(|k| at(k, 0)).collect(),
            momentum: (0..n).map(|k| [at(k, 1), at(k, 2), at(k, 3)]).collect(),
            kinetic: (0..n)
                .map(|k| std::array::from_fn(|c| at(k, 4 + c)))
                .collect(),
            contact: self.contact.then(|| {
                (0..n)
                    .map(|k| std::array::from_fn(|c| at(k, 10 + c)))
                    .collect()
            }),
        }
    }
}

/// Mass flow rate through a horizontal plane sampled by `grid` (one layer of nodes,
/// axisymmetric or Cartesian): Q = −∫ P_z dA (kg/s, positive downwards), trapezoidal
/// in the plane (2π R dR for rings).
pub fn plane_flow_rate(grid: &Grid, f: &MeanFields) -> f64 {
    -grid
        .volume_weights()
        .iter()
        .zip(&f.momentum)
        .map(|(w, p)| w * p[2])
        .sum::<f64>()
}

/// Volume average of `values` over the grid's region (trapezoidal weights).
pub fn region_mean(grid: &Grid, values: &[f64]) -> f64 {
    let w = grid.volume_weights();
    let total: f64 = w.iter().sum();
    w.iter().zip(values).map(|(a, b)| a * b).sum::<f64>() / total
}

/// The mean of `values` (time order) and the half-width of its 95 % interval from
/// `batches` batch means (Student t; `None` with fewer than 2 values per batch).
pub fn mean_with_ci95(values: &[f64], batches: usize) -> Option<(f64, Option<f64>)> {
    if values.is_empty() {
        return None;
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let b = batches.max(2);
    if values.len() < 2 * b {
        return Some((mean, None));
    }
    let means: Vec<f64> = (0..b)
        .map(|k| {
            let (lo, hi) = (k * values.len() / b, (k + 1) * values.len() / b);
            values[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect();
    Some((mean, Some(crate::stats::mean_ci95(&means).1)))
}
