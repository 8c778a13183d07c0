//! Particle dumps (CSV and VTK `.vtu` for ParaView).

use silodem_core::World;
use std::fmt::Write as _;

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

/// VTK XML unstructured grid of points with id, radius, velocity and angular velocity.
pub fn particles_vtu(world: &World) -> String {
    let order = id_order(world);
    let n = order.len();
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(
        s,
        "<UnstructuredGrid><Piece NumberOfPoints=\"{n}\" NumberOfCells=\"0\">"
    );
    let _ = writeln!(
        s,
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for &k in &order {
        let x = world.position(k);
        let _ = writeln!(s, "{} {} {}", x.x, x.y, x.z);
    }
    let _ = writeln!(s, "</DataArray></Points>");
    let _ = writeln!(s, "<PointData Scalars=\"radius\" Vectors=\"velocity\">");
    let _ = writeln!(
        s,
        "<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">"
    );
    for &k in &order {
        let _ = writeln!(s, "{}", world.particles().id[k]);
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">"
    );
    for &k in &order {
        let _ = writeln!(s, "{}", world.particles().radius[k]);
    }
    let _ = writeln!(s, "</DataArray>");
    for (name, get) in [
        (
            "velocity",
            World::velocity as fn(&World, usize) -> glam::DVec3,
        ),
        ("angular_velocity", World::angular_velocity),
    ] {
        let _ = writeln!(s, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">");
        for &k in &order {
            let v = get(world, k);
            let _ = writeln!(s, "{} {} {}", v.x, v.y, v.z);
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let _ = writeln!(s, "</PointData>");
    let _ = writeln!(
        s,
        "<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\"></DataArray>"
    );
    let _ = writeln!(
        s,
        "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\"></DataArray>"
    );
    let _ = writeln!(
        s,
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\"></DataArray></Cells>"
    );
    let _ = writeln!(s, "</Piece></UnstructuredGrid></VTKFile>");
    s
}

fn id_order(world: &World) -> Vec<usize> {
    let mut order: Vec<usize> = (0..world.len()).collect();
    order.sort_unstable_by_key(|&k| world.particles().id[k]);
    order
}
