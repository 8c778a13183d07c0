//! Particle dumps: CSV (the particle-list format scenes read back, and the contacts of
//! the same step for `silodem cg DIR`), and binary VTK for ParaView: particles as an
//! unstructured grid of vertices (`.vtu`), the contacts as lines between centres and
//! the walls as surfaces (`.vtp`, [`walls`]), every array appended raw or zlib-compressed
//! ([`crate::vtk`]). `docs/paraview.md` describes the files and their fields.

pub mod walls;

use crate::cg::fields::DumpCsvError;
use crate::vtk::{Array, Compression, XmlFile};
use glam::DVec3;
use silodem_core::history::WALL_KEY;
use silodem_core::world::ContactRecord;
use silodem_core::World;
use std::collections::HashMap;
use std::fmt::Write as _;

pub use walls::walls_vtp;

/// The header of [`contacts_csv`].
pub const CONTACTS_HEADER: &str = "i,j,wall,fx,fy,fz,xi,yi,zi,xj,yj,zj";

/// CSV: `id,radius,x,y,z,vx,vy,vz,wx,wy,wz` in id order (the particle-list format
/// scenes read back).
pub fn particles_csv(world: &World) -> String {
    let mut s = String::from("id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n");
    for k in id_order(world) {
        let (x, v, w) = (
            world.position(k),
            world.velocity(k),
            world.angular_velocity(k),
        );
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            world.particles().id[k],
            world.particles().radius[k],
            x.x,
            x.y,
            x.z,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z
        );
    }
    s
}

/// The particles of `world` at its time as a VTK unstructured grid of vertices, in id
/// order: points at the centres (m) and the point arrays `id`, `radius` (m), `material`
/// (index into the scene's materials), `velocity` (m/s), `angular_velocity` (rad/s, at
/// the half step), `force` (N: the sum of the contact forces of the last force
/// evaluation, walls included, gravity not) and `torque` (N m, of the same contacts);
/// with the contacts of that evaluation (`records`), `contact_count` (particle and wall
/// contacts). The time is the field `TimeValue`.
pub fn particles_vtu(
    world: &World,
    records: Option<&[ContactRecord]>,
    compression: Compression,
) -> Vec<u8> {
    // The stored states of the owned particles, in storage order (for the force and
    // torque sums), put in id order with their storage slots.
    let all = world.states();
    let slots = (0..world.len()).filter(|&k| world.particles().flags[k] == 0);
    let mut owned: Vec<(usize, &silodem_core::world::RawParticle)> = slots.zip(&all).collect();
    owned.sort_unstable_by_key(|(_, r)| r.id);
    let states: Vec<&silodem_core::world::RawParticle> = owned.iter().map(|(_, r)| *r).collect();
    let n = states.len();
    let units = world.plan().units;
    let of = |v: [i64; 3], unit: f64| [v[0] as f64 * unit, v[1] as f64 * unit, v[2] as f64 * unit];
    let mut positions = Vec::with_capacity(n);
    let (mut velocity, mut omega) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for &(k, _) in &owned {
        positions.push(world.position(k).to_array());
        velocity.push(world.velocity(k).to_array());
        omega.push(world.angular_velocity(k).to_array());
    }
    let mut f = XmlFile::new("UnstructuredGrid", "", compression);
    f.time_value(world.time());
    f.tag(&format!(
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    ));
    f.tag("<PointData Scalars=\"radius\" Vectors=\"velocity\">");
    f.array(&Array::u32(
        "id",
        &states.iter().map(|r| r.id).collect::<Vec<_>>(),
    ));
    f.array(&Array::f64(
        "radius",
        1,
        &states.iter().map(|r| r.radius).collect::<Vec<_>>(),
    ));
    f.array(&Array::u32(
        "material",
        &states.iter().map(|r| r.material as u32).collect::<Vec<_>>(),
    ));
    f.array(&Array::vec3("velocity", &velocity));
    f.array(&Array::vec3("angular_velocity", &omega));
    f.array(&Array::vec3(
        "force",
        &states
            .iter()
            .map(|r| of(r.force, units.force_unit()))
            .collect::<Vec<_>>(),
    ));
    f.array(&Array::vec3(
        "torque",
        &states
            .iter()
            .map(|r| of(r.torque, units.torque_unit()))
            .collect::<Vec<_>>(),
    ));
    if let Some(records) = records {
        let mut count: HashMap<u32, u32> = HashMap::new();
        for c in records {
            *count.entry(c.i).or_default() += 1;
            if c.j < WALL_KEY {
                *count.entry(c.j).or_default() += 1;
            }
        }
        let counts: Vec<u32> = states
            .iter()
            .map(|r| count.get(&r.id).copied().unwrap_or(0))
            .collect();
        f.array(&Array::u32("contact_count", &counts));
    }
    f.tag("</PointData>");
    f.tag("<Points>");
    f.array(&Array::vec3("Points", &positions));
    f.tag("</Points>");
    vertex_cells(&mut f, n);
    f.tag("</Piece>");
    f.finish()
}

/// `n` vertex cells, one per point (so that every point shows without a glyph).
fn vertex_cells(f: &mut XmlFile, n: usize) {
    let k: Vec<i64> = (0..n as i64).collect();
    f.tag("<Cells>");
    f.array(&Array::i64("connectivity", 1, &k));
    f.array(&Array::i64(
        "offsets",
        1,
        &k.iter().map(|k| k + 1).collect::<Vec<_>>(),
    ));
    // VTK_VERTEX.
    f.array(&Array::u8("types", &vec![1u8; n]));
    f.tag("</Cells>");
}

/// One contact as a line: its end points (m, in the scene's coordinates), normal and
/// tangential force on i (N) and overlap (m). `radius` gives the radius of a particle
/// id; `None` when the particle left in the step's outflow.
pub struct ContactLine {
    /// Centre of i.
    pub from: DVec3,
    /// Centre of j, or the wall contact point.
    pub to: DVec3,
    /// Normal part of the force on i, N.
    pub normal: DVec3,
    /// Tangential part, N.
    pub tangential: DVec3,
    /// Overlap δ, m.
    pub overlap: f64,
}

/// The line of contact `c` (positions relative to the silo axis point `origin`), with
/// the radii of its particles; `None` when a radius is unknown.
pub fn contact_line(
    c: &ContactRecord,
    origin: DVec3,
    radius: impl Fn(u32) -> Option<f64>,
) -> Option<ContactLine> {
    let branch = c.centre_i - c.other;
    let dist = branch.length();
    let n = if dist > 0.0 { branch / dist } else { DVec3::Z };
    let normal = n * c.force.dot(n);
    let ri = radius(c.i)?;
    // A wall's contact point lies half the overlap inside the sphere (the kernel's lever
    // arm r − δ/2); a pair's other end is the partner's centre.
    let overlap = if c.j >= WALL_KEY {
        2.0 * (ri - dist)
    } else {
        ri + radius(c.j)? - dist
    };
    Some(ContactLine {
        from: origin + c.centre_i,
        to: origin + c.other,
        normal,
        tangential: c.force - normal,
        overlap,
    })
}

/// The contacts `records` of the last force evaluation of `world` as VTK poly-data
/// lines from the centre of particle i to the centre of its partner (or the wall
/// contact point). Cell arrays: `normal_force` and `tangential_force` on i (N), their
/// magnitudes `normal_force_magnitude` and `tangential_force_magnitude`, `overlap` (m),
/// `i` (id), `j` (partner id, −1 for a wall) and `wall` (wall index, −1 for a particle).
/// A contact of a particle that left the silo in the step's outflow (no longer in
/// `world`) is left out.
pub fn contacts_vtp(world: &World, records: &[ContactRecord], compression: Compression) -> Vec<u8> {
    let p = world.particles();
    let radius: HashMap<u32, f64> = (0..world.len())
        .filter(|&k| !world.is_ghost(k))
        .map(|k| (p.id[k], p.radius[k]))
        .collect();
    let origin = world.plan().config.origin;
    let lines: Vec<(&ContactRecord, ContactLine)> = records
        .iter()
        .filter_map(|c| Some((c, contact_line(c, origin, |id| radius.get(&id).copied())?)))
        .collect();
    let n = lines.len();
    let mut f = XmlFile::new("PolyData", "", compression);
    f.time_value(world.time());
    f.tag(&format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
        2 * n
    ));
    let vecs = |get: fn(&ContactLine) -> DVec3| -> Vec<[f64; 3]> {
        lines.iter().map(|(_, l)| get(l).to_array()).collect()
    };
    f.tag("<CellData Scalars=\"normal_force_magnitude\" Vectors=\"normal_force\">");
    f.array(&Array::vec3("normal_force", &vecs(|l| l.normal)));
    f.array(&Array::vec3("tangential_force", &vecs(|l| l.tangential)));
    let mags = |get: fn(&ContactLine) -> DVec3| -> Vec<f64> {
        lines.iter().map(|(_, l)| get(l).length()).collect()
    };
    f.array(&Array::f64(
        "normal_force_magnitude",
        1,
        &mags(|l| l.normal),
    ));
    f.array(&Array::f64(
        "tangential_force_magnitude",
        1,
        &mags(|l| l.tangential),
    ));
    f.array(&Array::f64(
        "overlap",
        1,
        &lines.iter().map(|(_, l)| l.overlap).collect::<Vec<_>>(),
    ));
    let (ids, walls): (Vec<i64>, Vec<i64>) = lines.iter().map(|(c, _)| partner(c)).unzip();
    f.array(&Array::i64(
        "i",
        1,
        &lines.iter().map(|(c, _)| c.i as i64).collect::<Vec<_>>(),
    ));
    f.array(&Array::i64("j", 1, &ids));
    f.array(&Array::i64("wall", 1, &walls));
    f.tag("</CellData>");
    f.tag("<Points>");
    let points: Vec<[f64; 3]> = lines
        .iter()
        .flat_map(|(_, l)| [l.from.to_array(), l.to.to_array()])
        .collect();
    f.array(&Array::vec3("Points", &points));
    f.tag("</Points>");
    f.tag("<Lines>");
    let k: Vec<i64> = (0..2 * n as i64).collect();
    f.array(&Array::i64("connectivity", 1, &k));
    f.array(&Array::i64(
        "offsets",
        1,
        &(1..=n as i64).map(|k| 2 * k).collect::<Vec<_>>(),
    ));
    f.tag("</Lines>");
    f.tag("</Piece>");
    f.finish()
}

/// (partner particle id or −1, wall index or −1) of a contact.
fn partner(c: &ContactRecord) -> (i64, i64) {
    if c.j >= WALL_KEY {
        (-1, (c.j - WALL_KEY) as i64)
    } else {
        (c.j as i64, -1)
    }
}

/// The contacts `records` as CSV ([`CONTACTS_HEADER`]), one row per record in the
/// order given: i, j (partner id, −1 for a wall), wall (index, −1 for a particle), the
/// force on i (N), the centre of i and the centre of j or the wall contact point (m,
/// relative to the silo axis point), each number in its shortest exact decimal, so
/// that [`read_contacts_csv`] gives back the records bit for bit.
pub fn contacts_csv(records: &[ContactRecord]) -> String {
    let mut s = String::from(CONTACTS_HEADER);
    s.push('\n');
    for c in records {
        let (j, wall) = partner(c);
        let _ = write!(s, "{},{j},{wall}", c.i);
        for v in [c.force, c.centre_i, c.other] {
            let _ = write!(s, ",{:?},{:?},{:?}", v.x, v.y, v.z);
        }
        s.push('\n');
    }
    s
}

/// The records of a [`contacts_csv`] text, in its order.
pub fn read_contacts_csv(text: &str) -> Result<Vec<ContactRecord>, DumpCsvError> {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").replace(' ', "");
    if header != CONTACTS_HEADER {
        return Err(DumpCsvError::Header {
            found: header,
            expected: CONTACTS_HEADER,
        });
    }
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != 12 {
            return Err(DumpCsvError::Columns {
                line: k + 2,
                found: cells.len(),
                expected: 12,
            });
        }
        let number = |c: &str| {
            c.parse::<f64>().map_err(|source| DumpCsvError::Number {
                line: k + 2,
                source,
            })
        };
        let v: Vec<f64> = cells.iter().map(|c| number(c)).collect::<Result<_, _>>()?;
        let id = |x: f64| x as u32;
        let j = if v[1] < 0.0 {
            WALL_KEY + id(v[2])
        } else {
            id(v[1])
        };
        let vec = |a: usize| DVec3::new(v[a], v[a + 1], v[a + 2]);
        out.push(ContactRecord {
            i: id(v[0]),
            j,
            force: vec(3),
            centre_i: vec(6),
            other: vec(9),
        });
    }
    Ok(out)
}

/// The storage slots of `world`'s particles in id order.
pub fn id_order(world: &World) -> Vec<usize> {
    let mut order: Vec<usize> = (0..world.len()).collect();
    order.sort_unstable_by_key(|&k| world.particles().id[k]);
    order
}
