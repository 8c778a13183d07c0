//! Outputs of a coarse-graining: `fields/` (CSV and binary VTK of the time-averaged
//! fields, the orifice profile, the per-sample scalars) and `plots/` (colour maps in
//! the style of the seed paper's Figs. 6–8 and 10, axes in units of R_c, and the
//! orifice profiles of its Fig. 9).

use super::fields::{MeanFields, SYM};
use super::geometry::{Geometry, Grid};
use super::sampler::{Bins, CgResults, Sampler};
use super::CgError;
use crate::io::{create_dir_all, write_atomically};
use crate::plot::{field_map, line_plot, ColourMap, FieldMap, LinePlot, Series};
use crate::vtk::{Array, Compression, XmlFile};
use std::fmt::Write as _;
use std::path::Path;

/// Maps `cg.maps` may name.
pub const MAPS: [&str; 4] = ["phi", "speed", "vtheta", "pk"];

/// Volume fraction below which the velocity and stress maps show no data (the free
/// surface and the empty silo above it).
pub const MAP_MIN_VOLUME_FRACTION: f64 = 0.05;

fn write(path: &Path, text: &str) -> Result<(), CgError> {
    Ok(write_atomically(path, text.as_bytes())?)
}

fn tensor_names(g: Geometry) -> ([String; 6], [String; 9]) {
    let c = match g {
        Geometry::Axisymmetric => ["r", "th", "z"],
        Geometry::Cartesian => ["x", "y", "z"],
    };
    let sym = SYM.map(|(a, b)| format!("{}{}", c[a], c[b]));
    let full = std::array::from_fn(|k| format!("{}{}", c[k / 3], c[k % 3]));
    (sym, full)
}

/// `fields.csv`: one row per node — coordinates (m), ρ (kg/m³), φ, P (kg/(m² s)),
/// V (m/s, empty where ρ = 0), |V|, σ^k (Pa, compressive positive), p^k = Tr σ^k and
/// Tr σ^k / 3 (Pa), and with contacts σ^c (row-major, Pa), Tr σ^c / 3 and the total
/// pressure Tr(σ^k + σ^c)/3 (Pa).
pub fn fields_csv(grid: &Grid, f: &MeanFields, particle_density: f64) -> String {
    let comp = grid.geometry.components();
    let (sym, full) = tensor_names(grid.geometry);
    let mut s = String::new();
    match grid.geometry {
        Geometry::Axisymmetric => s.push_str("r_m,z_m"),
        Geometry::Cartesian => s.push_str("x_m,y_m,z_m"),
    }
    s.push_str(",density_kg_m3,volume_fraction");
    for c in comp {
        let _ = write!(s, ",momentum_{c}_kg_m2s");
    }
    for c in comp {
        let _ = write!(s, ",velocity_{c}_m_s");
    }
    s.push_str(",speed_m_s");
    for c in &sym {
        let _ = write!(s, ",kinetic_{c}_pa");
    }
    s.push_str(",kinetic_pressure_trace_pa,kinetic_pressure_third_pa");
    if f.contact.is_some() {
        for c in &full {
            let _ = write!(s, ",contact_{c}_pa");
        }
        s.push_str(",contact_pressure_pa,total_pressure_pa");
    }
    s.push('\n');
    for k in 0..grid.len() {
        let x = grid.node(k);
        match grid.geometry {
            Geometry::Axisymmetric => {
                let _ = write!(s, "{},{}", x[0], x[2]);
            }
            Geometry::Cartesian => {
                let _ = write!(s, "{},{},{}", x[0], x[1], x[2]);
            }
        }
        let _ = write!(s, ",{},{}", f.rho[k], f.rho[k] / particle_density);
        for a in 0..3 {
            let _ = write!(s, ",{}", f.momentum[k][a]);
        }
        match f.velocity(k) {
            Some(v) => {
                let _ = write!(
                    s,
                    ",{},{},{},{}",
                    v[0],
                    v[1],
                    v[2],
                    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
                );
            }
            None => s.push_str(",,,,"),
        }
        for c in 0..6 {
            let _ = write!(s, ",{}", f.kinetic[k][c]);
        }
        let pk = f.kinetic_pressure(k);
        let _ = write!(s, ",{},{}", pk, pk / 3.0);
        if let Some(ct) = &f.contact {
            for x in ct[k] {
                let _ = write!(s, ",{x}");
            }
            let pc = f.contact_pressure(k).unwrap_or(0.0);
            let _ = write!(s, ",{},{}", pc, pc + pk / 3.0);
        }
        s.push('\n');
    }
    s
}

/// `fields.vti`: binary VTK image data (XML, the arrays appended raw, [`crate::vtk`]) on
/// the grid's nodes, x fastest. An axisymmetric grid is the (r, z) half-plane: x = r,
/// y = 0, and its vectors and tensors are in (r, θ, z) components (the field data
/// `components` names them). Point arrays: `density` (kg/m³), `volume_fraction`,
/// `kinetic_pressure` (Pa), `contact_pressure` (Pa, with σ^c), `momentum` (kg/(m² s)),
/// `velocity` (m/s; 0 where ρ = 0), `kinetic_stress` and `contact_stress` (Pa, 9
/// components, row-major).
pub fn fields_vti(grid: &Grid, f: &MeanFields, particle_density: f64) -> Vec<u8> {
    let n = grid.len();
    let extent = grid.n.map(|m| m.saturating_sub(1));
    let extent = format!("0 {} 0 {} 0 {}", extent[0], extent[1], extent[2]);
    let sp = grid.spacing.map(|h| if h > 0.0 { h } else { 1.0 });
    let o = grid.origin;
    let mut x = XmlFile::new(
        "ImageData",
        &format!(
            "WholeExtent=\"{extent}\" Origin=\"{:?} {:?} {:?}\" Spacing=\"{:?} {:?} {:?}\"",
            o[0], o[1], o[2], sp[0], sp[1], sp[2]
        ),
        Compression::None,
    );
    x.tag(&format!(
        "<FieldData>\n<Array type=\"String\" Name=\"components\" NumberOfTuples=\"1\" \
         format=\"ascii\">{}</Array>\n</FieldData>",
        ascii_string(&format!(
            "{}: {}",
            grid.geometry.name(),
            grid.geometry.components().join(", ")
        ))
    ));
    x.tag(&format!("<Piece Extent=\"{extent}\">"));
    x.tag("<PointData Scalars=\"volume_fraction\" Vectors=\"velocity\">");
    let scalar = |v: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..n).map(v).collect() };
    x.array(&Array::f64("density", 1, &f.rho));
    x.array(&Array::f64(
        "volume_fraction",
        1,
        &scalar(&|k| f.rho[k] / particle_density),
    ));
    x.array(&Array::f64(
        "kinetic_pressure",
        1,
        &scalar(&|k| f.kinetic_pressure(k)),
    ));
    if f.contact.is_some() {
        x.array(&Array::f64(
            "contact_pressure",
            1,
            &scalar(&|k| f.contact_pressure(k).unwrap_or(0.0)),
        ));
    }
    x.array(&Array::vec3("momentum", &f.momentum));
    let velocity: Vec<[f64; 3]> = (0..n).map(|k| f.velocity(k).unwrap_or([0.0; 3])).collect();
    x.array(&Array::vec3("velocity", &velocity));
    let kinetic: Vec<f64> = f
        .kinetic
        .iter()
        .flat_map(|t| [t[0], t[3], t[4], t[3], t[1], t[5], t[4], t[5], t[2]])
        .collect();
    x.array(&Array::f64("kinetic_stress", 9, &kinetic));
    if let Some(ct) = &f.contact {
        let contact: Vec<f64> = ct.iter().flatten().copied().collect();
        x.array(&Array::f64("contact_stress", 9, &contact));
    }
    x.tag("</PointData>");
    x.tag("</Piece>");
    x.finish()
}

/// The bytes of `s` and a closing 0 as VTK's ASCII string array writes them.
fn ascii_string(s: &str) -> String {
    s.bytes()
        .chain([0])
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// `orifice_profile.csv`: the rings at z = 0 — r (m), r/R_c, ⟨φ⟩, ⟨P_z⟩ (kg/(m² s)),
/// ⟨V_z⟩ (m/s, empty where ρ = 0), ⟨ρ⟩ (kg/m³), p^k = Tr⟨σ^k⟩ (Pa).
pub fn profile_csv(grid: &Grid, f: &MeanFields, particle_density: f64, silo_radius: f64) -> String {
    let mut s = String::from(
        "r_m,r_over_Rc,volume_fraction,momentum_z_kg_m2s,velocity_z_m_s,density_kg_m3,kinetic_pressure_pa\n",
    );
    for k in 0..grid.len() {
        let r = grid.node(k)[0];
        let vz = f.velocity(k).map_or(String::new(), |v| v[2].to_string());
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{}",
            r,
            r / silo_radius,
            f.rho[k] / particle_density,
            f.momentum[k][2],
            vz,
            f.rho[k],
            f.kinetic_pressure(k)
        );
    }
    s
}

/// Bilinear interpolation of node `values` of an axisymmetric grid at (R, z); NaN
/// outside the grid or next to a NaN node.
pub fn interpolate(grid: &Grid, values: &[f64], r: f64, z: f64) -> f64 {
    let (nr, nz) = (grid.n[0], grid.n[2]);
    let (hr, hz) = (grid.spacing[0], grid.spacing[2]);
    if nr < 2 || nz < 2 {
        return f64::NAN;
    }
    let u = (r - grid.origin[0]) / hr;
    let v = (z - grid.origin[2]) / hz;
    if !(u >= 0.0 && v >= 0.0 && u <= (nr - 1) as f64 && v <= (nz - 1) as f64) {
        return f64::NAN;
    }
    let (i, j) = ((u as usize).min(nr - 2), (v as usize).min(nz - 2));
    let (fu, fv) = (u - i as f64, v - j as f64);
    let at = |a: usize, b: usize| values[grid.index(a, 0, b)];
    (1.0 - fu) * (1.0 - fv) * at(i, j)
        + fu * (1.0 - fv) * at(i + 1, j)
        + (1.0 - fu) * fv * at(i, j + 1)
        + fu * fv * at(i + 1, j + 1)
}

/// Streamlines of the meridional velocity (V_r, V_z) of an axisymmetric grid, as
/// (R, z) polylines (m) in the direction of the flow: seeded on a lattice of cells of
/// size `separation` (m), traced both ways (midpoint rule, steps of a quarter node
/// spacing) until they leave the grid, reach a node with no velocity, or enter a cell
/// another line went through.
pub fn streamlines(grid: &Grid, vr: &[f64], vz: &[f64], separation: f64) -> Vec<Vec<(f64, f64)>> {
    let (r0, z0) = (grid.origin[0], grid.origin[2]);
    let r1 = grid.coordinate(0, grid.n[0] - 1);
    let z1 = grid.coordinate(2, grid.n[2] - 1);
    let mr = (((r1 - r0) / separation).ceil() as usize).max(1);
    let mz = (((z1 - z0) / separation).ceil() as usize).max(1);
    let cell = |r: f64, z: f64| {
        let i = (((r - r0) / separation) as usize).min(mr - 1);
        let j = (((z - z0) / separation) as usize).min(mz - 1);
        j * mr + i
    };
    let mut owner = vec![0usize; mr * mz];
    let mut tried = vec![false; mr * mz];
    let step = 0.25 * crate::maths::min(grid.spacing[0], grid.spacing[2]);
    let dir = |r: f64, z: f64| -> Option<(f64, f64)> {
        let (a, b) = (interpolate(grid, vr, r, z), interpolate(grid, vz, r, z));
        let n = (a * a + b * b).sqrt();
        (n.is_finite() && n > 1e-9).then(|| (a / n, b / n))
    };
    let inside = |r: f64, z: f64| r >= r0 && r <= r1 && z >= z0 && z <= z1;
    let mut lines = Vec::new();
    let mut id = 0;
    for j in (0..mz).rev() {
        for i in 0..mr {
            let c = j * mr + i;
            if owner[c] != 0 || tried[c] {
                continue;
            }
            tried[c] = true;
            let seed = (
                r0 + (i as f64 + 0.5) * separation,
                z0 + (j as f64 + 0.5) * separation,
            );
            if !inside(seed.0, seed.1) || dir(seed.0, seed.1).is_none() {
                continue;
            }
            id += 1;
            owner[c] = id;
            let mut halves: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
            for (h, sign) in [(0, 1.0), (1, -1.0)] {
                let mut p = seed;
                for _ in 0..20_000 {
                    let Some(d1) = dir(p.0, p.1) else { break };
                    let mid = (
                        p.0 + 0.5 * sign * step * d1.0,
                        p.1 + 0.5 * sign * step * d1.1,
                    );
                    let Some(d2) = dir(mid.0, mid.1) else { break };
                    let next = (p.0 + sign * step * d2.0, p.1 + sign * step * d2.1);
                    if !inside(next.0, next.1) {
                        break;
                    }
                    let c = cell(next.0, next.1);
                    if owner[c] != 0 && owner[c] != id {
                        break;
                    }
                    owner[c] = id;
                    halves[h].push(next);
                    p = next;
                }
            }
            let [fwd, back] = halves;
            let mut line: Vec<(f64, f64)> = back.into_iter().rev().collect();
            line.push(seed);
            line.extend(fwd);
            if line.len() >= 8 {
                lines.push(line);
            }
        }
    }
    lines
}

/// The colour maps of an axisymmetric average (`plots/cg_<name>.png` for each name
/// of `cg.maps`): φ; the meridional speed √(V_r² + V_z²) with streamlines; V_θ; p^k
/// with the ⟨p^k⟩ region dashed. Drawn mirrored about the axis, r/R_c ∈ [−1, 1].
pub fn draw_maps(
    dir: &Path,
    sampler: &Sampler,
    f: &MeanFields,
    label: &str,
) -> Result<(), CgError> {
    let grid = &sampler.main;
    if grid.geometry != Geometry::Axisymmetric || grid.n[0] < 2 || grid.n[2] < 2 {
        return Ok(());
    }
    let rc = sampler.silo_radius;
    let rho_p = sampler.particle_density;
    let n = grid.len();
    let phi: Vec<f64> = (0..n).map(|k| f.rho[k] / rho_p).collect();
    // Node values where ρ = 0 are set to 0 for interpolation; the maps hide every point
    // where the interpolated φ is below MAP_MIN_VOLUME_FRACTION.
    let vel: Vec<[f64; 3]> = (0..n).map(|k| f.velocity(k).unwrap_or([0.0; 3])).collect();
    let vr: Vec<f64> = (0..n).map(|k| vel[k][0]).collect();
    let vz: Vec<f64> = (0..n).map(|k| vel[k][2]).collect();
    let speed: Vec<f64> = (0..n)
        .map(|k| (vr[k] * vr[k] + vz[k] * vz[k]).sqrt())
        .collect();
    let vtheta: Vec<f64> = (0..n).map(|k| vel[k][1]).collect();
    let pk: Vec<f64> = (0..n).map(|k| f.kinetic_pressure(k)).collect();
    // Streamlines only where there is material.
    let hide = |v: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|k| {
                if phi[k] >= MAP_MIN_VOLUME_FRACTION {
                    v[k]
                } else {
                    f64::NAN
                }
            })
            .collect()
    };
    let (vr_s, vz_s) = (hide(&vr), hide(&vz));
    // The log scale of the speed map spans three decades below the largest speed.
    let top_speed = speed.iter().copied().fold(0.0, crate::maths::max);
    let z_range = (grid.origin[2] / rc, grid.coordinate(2, grid.n[2] - 1) / rc);
    let ro = sampler.orifice_radius / rc;
    let top = z_range.1;
    let outlines = vec![
        vec![(-1.0, top), (-1.0, 0.0), (-ro, 0.0)],
        vec![(1.0, top), (1.0, 0.0), (ro, 0.0)],
    ];
    let region = vec![vec![(-ro, 0.0), (-ro, ro), (ro, ro), (ro, 0.0)]];
    let mirrored = |values: &[f64], masked: bool| {
        let v = values.to_vec();
        let phi = &phi;
        move |x: f64, y: f64| {
            let (r, z) = (x.abs() * rc, y * rc);
            if masked && !(interpolate(grid, phi, r, z) >= MAP_MIN_VOLUME_FRACTION) {
                return f64::NAN;
            }
            interpolate(grid, &v, r, z)
        }
    };
    let lines: Vec<Vec<(f64, f64)>> = streamlines(grid, &vr_s, &vz_s, 0.07 * rc)
        .into_iter()
        .flat_map(|l| {
            let right: Vec<(f64, f64)> = l.iter().map(|p| (p.0 / rc, p.1 / rc)).collect();
            let left: Vec<(f64, f64)> = l.iter().map(|p| (-p.0 / rc, p.1 / rc)).collect();
            [right, left]
        })
        .collect();
    for name in &sampler.spec.maps {
        let (values, title, bar, cmap): (&[f64], &str, &str, _) = match name.as_str() {
            "phi" => (&phi, "φ", "volume fraction φ", ColourMap::Viridis),
            "speed" => (
                &speed,
                "|V|",
                "√(V_r² + V_z²) (m/s), log scale",
                ColourMap::Viridis,
            ),
            "vtheta" => (&vtheta, "V_θ", "V_θ (m/s)", ColourMap::CoolWarm),
            "pk" => (&pk, "pᵏ", "pᵏ = Tr σᵏ (Pa)", ColourMap::Viridis),
            _ => continue,
        };
        let (stream, dashed, log) = (name == "speed", name == "pk", name == "speed");
        let value = mirrored(values, name != "phi");
        let range = match name.as_str() {
            "phi" => Some((
                0.0,
                crate::maths::max(phi.iter().copied().fold(0.0, crate::maths::max), 0.1),
            )),
            "speed" if top_speed > 0.0 => Some((1e-3 * top_speed, top_speed)),
            _ => None,
        };
        let title = format!("{title}: {label}");
        field_map(
            &dir.join(format!("cg_{name}.png")),
            &FieldMap {
                title: &title,
                x_label: "r / R_c",
                y_label: "z / R_c",
                bar_label: bar,
                x_range: (-1.0, 1.0),
                y_range: z_range,
                value: &value,
                value_range: range,
                colour_map: cmap,
                log_scale: log,
                streamlines: if stream { &lines } else { &[] },
                outlines: &outlines,
                dashed: if dashed { &region } else { &[] },
            },
        )?;
    }
    Ok(())
}

/// The orifice profiles ⟨φ(r)⟩, ⟨P_z(r)⟩, ⟨V_z(r)⟩ at z = 0 for r ≤ R_c
/// (`plots/cg_orifice_{phi,pz,vz}.png`), the orifice shaded.
pub fn draw_profiles(
    dir: &Path,
    sampler: &Sampler,
    f: &MeanFields,
    label: &str,
) -> Result<(), CgError> {
    let rc = sampler.silo_radius;
    let grid = &sampler.profile;
    let nodes: Vec<usize> = (0..grid.len())
        .filter(|&k| grid.node(k)[0] <= rc * (1.0 + 1e-12))
        .collect();
    let x = |k: usize| grid.node(k)[0] / rc;
    let shade = [(0.0, sampler.orifice_radius / rc)];
    type Profile<'a> = (&'a str, &'a str, String, Vec<(f64, f64)>);
    let plots: [Profile; 3] = [
        (
            "phi",
            "⟨φ(r)⟩ at z = 0",
            "volume fraction φ".into(),
            nodes
                .iter()
                .map(|&k| (x(k), f.rho[k] / sampler.particle_density))
                .collect(),
        ),
        (
            "pz",
            "⟨P_z(r)⟩ at z = 0",
            "momentum density P_z (kg m⁻² s⁻¹)".into(),
            nodes.iter().map(|&k| (x(k), f.momentum[k][2])).collect(),
        ),
        (
            "vz",
            "⟨V_z(r)⟩ at z = 0",
            "velocity V_z (m/s)".into(),
            nodes
                .iter()
                .filter(|&&k| f.rho[k] / sampler.particle_density >= MAP_MIN_VOLUME_FRACTION)
                .filter_map(|&k| f.velocity(k).map(|v| (x(k), v[2])))
                .collect(),
        ),
    ];
    for (name, what, y_label, points) in plots {
        let title = format!("{what}: {label}");
        line_plot(
            &dir.join(format!("cg_orifice_{name}.png")),
            &LinePlot {
                title: &title,
                x_label: "r / R_c (orifice shaded)",
                y_label: &y_label,
                series: &[Series {
                    label: String::new(),
                    points,
                }],
                markers: &[],
                shaded_x: &shade,
            },
        )?;
    }
    Ok(())
}

/// The orifice-centre columns of `cg_samples.csv` ([`samples_csv`], in this order), each
/// with the column of `orifice_profile.csv` whose axis value it is per sample.
pub const CENTRE_SAMPLE_COLUMNS: [(&str, &str); 3] = [
    ("volume_fraction", "volume_fraction_centre"),
    ("momentum_z_kg_m2s", "momentum_z_centre_kg_m2s"),
    ("velocity_z_m_s", "velocity_z_centre_m_s"),
];

/// `fields/cg_samples.csv`: per sample kept, its time, Q through z = 0, ⟨p^k⟩ over the
/// orifice region and φ, P_z, V_z at the orifice centre (the batch-means intervals of
/// the report's orifice-centre values come from these; cells are empty where a state
/// saved before they existed has none, and V_z where no particle reaches the centre).
pub fn samples_csv(bins: &Bins, particle_density: f64) -> String {
    let mut s = String::from("time_s,flow_rate_z0_kg_per_s,kinetic_pressure_orifice_pa");
    for (_, name) in CENTRE_SAMPLE_COLUMNS {
        s.push(',');
        s.push_str(name);
    }
    s.push('\n');
    // A state saved before the centre values existed lacks them for its first samples
    // only (every sample since has one): they align with the last samples.
    let missing = bins.times.len().saturating_sub(bins.centre.len());
    for k in 0..bins.times.len() {
        let centre = match k.checked_sub(missing).and_then(|j| bins.centre.get(j)) {
            Some(&[rho, pz]) => {
                let vz = if rho > 0.0 {
                    (pz / rho).to_string()
                } else {
                    String::new()
                };
                format!("{},{pz},{vz}", rho / particle_density)
            }
            None => ",,".to_string(),
        };
        let _ = writeln!(
            s,
            "{},{},{},{centre}",
            bins.times[k], bins.flow_rate[k], bins.kinetic_pressure[k]
        );
    }
    s
}

/// Write everything of a coarse-graining into `out`: its data ([`write_fields`]) and
/// then, with `plots`, its figures ([`draw_fields`]). Returns Q_cg and ⟨p^k⟩ with their
/// intervals.
pub fn write_all(
    out: &Path,
    sampler: &Sampler,
    bins: &Bins,
    plots: bool,
    label: &str,
) -> Result<CgResults, CgError> {
    let results = write_fields(out, sampler, bins)?;
    if plots {
        draw_fields(out, sampler, bins, label)?;
    }
    Ok(results)
}

/// The data of a coarse-graining in `out`: `fields/fields.csv`, `fields/fields.vti`,
/// `fields/orifice_profile.csv` and `fields/cg_samples.csv` ([`samples_csv`]). Returns
/// Q_cg and ⟨p^k⟩ with their intervals.
pub fn write_fields(out: &Path, sampler: &Sampler, bins: &Bins) -> Result<CgResults, CgError> {
    let fields = out.join("fields");
    create_dir_all(&fields)?;
    let main = bins.main.mean(sampler.main.geometry);
    let profile = bins.profile.mean(Geometry::Axisymmetric);
    let rho_p = sampler.particle_density;
    write(
        &fields.join("fields.csv"),
        &fields_csv(&sampler.main, &main, rho_p),
    )?;
    write_atomically(
        &fields.join("fields.vti"),
        &fields_vti(&sampler.main, &main, rho_p),
    )?;
    write(
        &fields.join("orifice_profile.csv"),
        &profile_csv(&sampler.profile, &profile, rho_p, sampler.silo_radius),
    )?;
    write(&fields.join("cg_samples.csv"), &samples_csv(bins, rho_p))?;
    Ok(bins.results())
}

/// The figures of a coarse-graining with at least one sample: the maps and the orifice
/// profiles under `out/plots/`, titled with `label`.
pub fn draw_fields(out: &Path, sampler: &Sampler, bins: &Bins, label: &str) -> Result<(), CgError> {
    if bins.samples() > 0 {
        let dir = out.join("plots");
        draw_maps(&dir, sampler, &bins.main.mean(sampler.main.geometry), label)?;
        draw_profiles(
            &dir,
            sampler,
            &bins.profile.mean(Geometry::Axisymmetric),
            label,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_of_a_state_saved_before_the_centre_values_have_empty_centre_cells() {
        let bins = Bins {
            times: vec![0.1, 0.2, 0.3],
            flow_rate: vec![0.3; 3],
            kinetic_pressure: vec![20.0; 3],
            // Only the last sample (taken after a resume) has them.
            centre: vec![[1000.0, -500.0]],
            ..Bins::default()
        };
        let csv = samples_csv(&bins, 2500.0);
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows[0], "0.1,0.3,20,,,");
        assert_eq!(rows[1], "0.2,0.3,20,,,");
        assert_eq!(rows[2], "0.3,0.3,20,0.4,-500,-0.5");
        // No particle at the centre: φ and P_z zero, V_z undefined.
        let empty = Bins {
            centre: vec![[0.0, 0.0]; 3],
            ..bins
        };
        assert!(samples_csv(&empty, 2500.0)
            .lines()
            .nth(1)
            .unwrap()
            .ends_with(",0,0,"));
    }
}
