//! The peer comparison's scenes: a settled random bed of the paper's spheres
//! (d = 5.8 mm, ρ = 2655 kg/m³) in a silo of radius R_c, filled and settled by silodem,
//! stored as a LAMMPS data file (`atom_style granular`: `id type diameter density x y z`)
//! that LIGGGHTS reads with `read_data` and silodem with [`read_bed`].
//!
//! Material of the timed runs, in both codes: E = 3e9 Pa, ν = 0.3 for particles and walls,
//! mixed as LIGGGHTS does (Y* = E/(2(1−ν²)), G* = E/(4(2−ν)(1+ν))), e_n = 0.9, μ = 0.5,
//! dt = 1e-6 s; the bottom has an open orifice D = 20 mm and turns at 1 Hz.

use glam::DVec3;
use silodem_core::world::pair_overlap;
use silodem_core::{
    Accumulation, BottomPlate, Config, ContactModel, Cylinder, FrequencySchedule, Material,
    ParticleInit, Plan, Wall, WallShape, World,
};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Sphere radius, m (d = 5.8 mm).
pub const RADIUS: f64 = 0.0029;
/// Particle density, kg/m³.
pub const DENSITY: f64 = 2655.0;
/// Orifice diameter of the timed runs, m.
pub const ORIFICE: f64 = 0.02;
/// Young's modulus of the timed runs, Pa.
pub const YOUNGS: f64 = 3e9;
/// Poisson's ratio (both codes).
pub const POISSON: f64 = 0.3;
/// Young's modulus used to settle the bed (the default scene's softness), Pa.
pub const SETTLE_YOUNGS: f64 = 3e7;
/// Time step used to settle the bed, s.
pub const SETTLE_DT: f64 = 2e-5;

/// How a world is set up: stiffness, time step, orifice and bottom motion.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    /// Silo radius R_c, m.
    pub rc: f64,
    /// Young's modulus E of particles and walls, Pa.
    pub youngs: f64,
    /// Time step, s.
    pub dt: f64,
    /// Orifice open (D = 20 mm) or plugged.
    pub open: bool,
    /// Bottom frequency, Hz (0: still).
    pub frequency: f64,
    /// Force accumulation.
    pub mode: Accumulation,
    /// The contact law's slots ([`law_named`]).
    pub law: silodem_core::ContactLaw,
}

/// The contact laws the peer script can compare (`compare.sh --law`): `hertz` (the
/// seed's) and `cdt`, `sjkr`, `epsd2`, Hertz with that slot as
/// [`crate::contact_laws`] gives it (`hertz_cdt`: μ_r = 0.1, LIGGGHTS `rolling_friction
/// cdt`; `hertz_sjkr`: k_c = 1e5 J/m³, `cohesion sjkr`; `hertz_epsd2`: μ_r = 0.1,
/// `rolling_friction epsd2`), the values benches/peer/silo.liggghts uses. Not the linear
/// law, which that input does not have.
pub fn law_named(name: &str) -> Option<silodem_core::ContactLaw> {
    let key = match name {
        "hertz" => "hertz",
        "cdt" => "hertz_cdt",
        "sjkr" => "hertz_sjkr",
        "epsd2" => "hertz_epsd2",
        _ => return None,
    };
    crate::contact_laws()
        .into_iter()
        .find(|(n, _)| *n == key)
        .map(|(_, law)| law)
}

impl Setup {
    /// The timed runs: E = 3e9 Pa, dt = 1e-6 s, orifice open, bottom at 1 Hz.
    pub fn timed(rc: f64, mode: Accumulation) -> Setup {
        Setup {
            rc,
            youngs: YOUNGS,
            dt: 1e-6,
            open: true,
            frequency: 1.0,
            mode,
            law: silodem_core::ContactLaw::default(),
        }
    }

    /// The kernel configuration.
    pub fn config(&self, impact_velocity: f64) -> Config {
        Config {
            dt: self.dt,
            gravity: DVec3::new(0.0, 0.0, -9.81),
            materials: vec![Material {
                density: DENSITY,
                youngs_modulus: self.youngs,
                poisson_ratio: POISSON,
            }],
            contact: ContactModel::Mixed {
                restitution: vec![0.9],
                friction: vec![0.5],
                rolling_friction: vec![],
                cohesion: vec![],
            },
            law: self.law,
            walls: vec![
                Wall::fixed(WallShape::Cylinder(Cylinder { radius: self.rc })),
                Wall {
                    shape: WallShape::Bottom(BottomPlate {
                        height: 0.0,
                        orifice_diameter: ORIFICE,
                        orifice_offset: [0.0, 0.0],
                        plugged: !self.open,
                        plug_only: false,
                    }),
                    rotation: (self.frequency != 0.0)
                        .then_some(FrequencySchedule::Constant(self.frequency)),
                    translation: None,
                    pose: None,
                    removal: None,
                    material: 0,
                },
            ],
            origin: DVec3::ZERO,
            impact_velocity,
            skin: 0.0,
            track_orientation: false,
            periodic: silodem_core::Periodic::NONE,
        }
    }

    /// A world of `particles` under this setup.
    pub fn world(&self, particles: &[ParticleInit], impact_velocity: f64) -> World {
        let plan = Plan::for_particles(self.config(impact_velocity), particles)
            .expect("peer scene is valid")
            .with_accumulation(self.mode);
        World::new(plan, particles).expect("peer scene is valid")
    }
}

/// A uniform number in [0, 1) from (seed, counter) (splitmix64).
fn uniform(seed: u64, k: u64) -> f64 {
    let mut z = seed
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(k.wrapping_mul(0xd1b5_4a32_d192_ed03));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// `n` spheres at random, without overlap, in the cylinder of radius `rc` above the
/// bottom, up to the height that gives a loose volume fraction of 0.3 (deterministic).
pub fn random_fill(n: usize, rc: f64, seed: u64) -> Vec<ParticleInit> {
    let r = RADIUS;
    let volume = n as f64 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let area = std::f64::consts::PI * (rc - r) * (rc - r);
    let height = volume / (0.3 * area) + 2.0 * r;
    let cell = 2.0 * r;
    let key = |x: DVec3| {
        [
            (x.x / cell).floor() as i64,
            (x.y / cell).floor() as i64,
            (x.z / cell).floor() as i64,
        ]
    };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut out: Vec<ParticleInit> = Vec::with_capacity(n);
    let mut k = 0u64;
    while out.len() < n {
        k += 3;
        let (u, v, w) = (uniform(seed, k), uniform(seed, k + 1), uniform(seed, k + 2));
        let rho = (rc - r * 1.001) * u.sqrt();
        let phi = 2.0 * std::f64::consts::PI * v;
        let x = DVec3::new(
            rho * phi.cos(),
            rho * phi.sin(),
            r * 1.001 + (height - 2.0 * r) * w,
        );
        let c = key(x);
        let mut free = true;
        'near: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        if list
                            .iter()
                            .any(|&j| (out[j].position - x).length() < 2.0 * r)
                        {
                            free = false;
                            break 'near;
                        }
                    }
                }
            }
        }
        if free {
            grid.entry(c).or_default().push(out.len());
            out.push(ParticleInit::at_rest(out.len() as u32, r, x));
        }
        assert!(k < 3 * 10_000 * n as u64 + 3, "random_fill: silo too full");
    }
    out
}

/// The particles of `w` at rest at their current positions, in storage-independent
/// spatial order (by layer of one diameter, then row, then column) with ids 0..n.
pub fn at_rest_sorted(w: &World) -> Vec<ParticleInit> {
    let d = 2.0 * RADIUS;
    let mut pos: Vec<DVec3> = (0..w.len()).map(|k| w.position(k)).collect();
    let cell = |x: f64| (x / d).floor() as i64;
    pos.sort_by(|a, b| {
        (cell(a.z), cell(a.y), cell(a.x))
            .cmp(&(cell(b.z), cell(b.y), cell(b.x)))
            .then(a.z.total_cmp(&b.z))
            .then(a.x.total_cmp(&b.x))
            .then(a.y.total_cmp(&b.y))
    });
    pos.iter()
        .enumerate()
        .map(|(i, &x)| ParticleInit::at_rest(i as u32, RADIUS, x))
        .collect()
}

/// Pair contacts: the candidates that overlap by the kernel's own test (`pair_overlap`),
/// so `contact_count() - pair_contacts` is exactly the wall contacts.
pub fn pair_contacts(w: &World) -> usize {
    let p = w.particles();
    w.candidate_pairs()
        .iter()
        .filter(|&&[a, b]| {
            let (a, b) = (a as usize, b as usize);
            pair_overlap(&p.pos[a], &p.pos[b], p.radius[a], p.radius[b]).is_some()
        })
        .count()
}

/// What [`settle`] did.
#[derive(Clone, Debug)]
pub struct SettleReport {
    /// Simulated settling time, s.
    pub time: f64,
    /// Mean kinetic energy per particle at the end of the soft settling, J.
    pub mean_ke: f64,
    /// Largest overlap / radius after the soft settling.
    pub soft_overlap: f64,
    /// Largest overlap / radius after the stiff relaxation.
    pub stiff_overlap: f64,
    /// Mean kinetic energy per particle at the end of the stiff relaxation, J.
    pub stiff_ke: f64,
}

/// Fill the silo of radius `rc` with `n` spheres and settle them (orifice plugged, bottom
/// still): soft (E = [`SETTLE_YOUNGS`], dt = [`SETTLE_DT`]) until the mean kinetic energy
/// per particle is below 1e-11 J (after the fall) or `max_time` s, then `stiff_steps` steps
/// at the timed runs' stiffness (E = 3e9 Pa, dt = 1e-6 s) with all velocities set to zero
/// at each maximum of the kinetic energy (the bed returned is the last quench's), so that
/// the soft overlaps relax before the bed is written.
pub fn settle(
    n: usize,
    rc: f64,
    max_time: f64,
    stiff_steps: u64,
    log: &mut dyn FnMut(&str),
) -> (Vec<ParticleInit>, SettleReport) {
    let fill = random_fill(n, rc, 1);
    let top = fill.iter().map(|p| p.position.z).fold(0.0, f64::max);
    let fall = (2.0 * top / 9.81).sqrt();
    let soft = Setup {
        rc,
        youngs: SETTLE_YOUNGS,
        dt: SETTLE_DT,
        open: false,
        frequency: 0.0,
        mode: Accumulation::Fixed,
        law: silodem_core::ContactLaw::default(),
    };
    let mut w = soft.world(&fill, (2.0 * 9.81 * top).sqrt() + 1.0);
    let chunk = (0.01 / SETTLE_DT).round() as u64;
    let mut ke;
    loop {
        w.run(chunk).expect("soft settling");
        ke = w.mean_kinetic_energy();
        let t = w.time();
        if (w.steps() / chunk).is_multiple_of(10) {
            log(&format!(
                "  t = {t:.2} s  mean KE = {ke:.3e} J  contacts = {}",
                w.contact_count()
            ));
        }
        if (t > fall && ke < 1e-11) || t >= max_time {
            break;
        }
    }
    let time = w.time();
    let soft_overlap = w.max_relative_overlap();
    log(&format!(
        "  soft settling done: t = {time:.2} s, mean KE = {ke:.3e} J, max overlap/r = {soft_overlap:.2e}"
    ));
    let stiff = Setup {
        youngs: YOUNGS,
        dt: 1e-6,
        ..soft
    };
    // Quench at each maximum of the kinetic energy (checked every 20 steps), when the bed
    // is nearest its potential energy minimum, so each quench removes most of the excess;
    // the bed is the one of the last quench.
    let mut bed = at_rest_sorted(&w);
    let mut s = stiff.world(&bed, 2.8);
    let (mut prev, mut peak, mut count) = (0.0, 0.0, 0);
    let mut stiff_ke = 0.0;
    for _ in 0..stiff_steps / 20 {
        s.run(20).expect("stiff relaxation");
        let e = s.mean_kinetic_energy();
        if e < prev {
            peak = prev;
            count += 1;
            bed = at_rest_sorted(&s);
            s = stiff.world(&bed, 2.8);
            prev = 0.0;
        } else {
            prev = e;
        }
        stiff_ke = e;
    }
    if count == 0 {
        bed = at_rest_sorted(&s);
    }
    log(&format!(
        "  stiff relaxation: {stiff_steps} steps, {count} quenches, last peak mean KE = {peak:.3e} J, final {stiff_ke:.3e} J"
    ));
    let stiff_overlap = stiff.world(&bed, 2.8).max_relative_overlap();
    log(&format!(
        "  max overlap/r after relaxation = {stiff_overlap:.2e}"
    ));
    (
        bed,
        SettleReport {
            time,
            mean_ke: ke,
            soft_overlap,
            stiff_overlap,
            stiff_ke,
        },
    )
}

/// The bed as a LAMMPS data file (`atom_style granular`/`sphere`: `id type diameter
/// density x y z`, ids from 1, one atom type), with a box around the silo of radius `rc`.
pub fn lammps_data(bed: &[ParticleInit], rc: f64, comment: &str) -> String {
    let top = bed.iter().map(|p| p.position.z).fold(0.0, f64::max);
    let half = rc + 0.005;
    let mut s = String::new();
    let _ = writeln!(s, "LAMMPS data file: {comment}\n");
    let _ = writeln!(s, "{} atoms\n1 atom types\n", bed.len());
    let _ = writeln!(s, "{:e} {:e} xlo xhi", -half, half);
    let _ = writeln!(s, "{:e} {:e} ylo yhi", -half, half);
    let _ = writeln!(s, "{:e} {:e} zlo zhi\n", -0.05, top + 0.05);
    let _ = writeln!(s, "Atoms\n");
    for (i, p) in bed.iter().enumerate() {
        let x = p.position;
        let _ = writeln!(
            s,
            "{} 1 {:e} {} {:e} {:e} {:e}",
            i + 1,
            2.0 * p.radius,
            DENSITY,
            x.x,
            x.y,
            x.z
        );
    }
    s
}

/// Read the `Atoms` section of a LAMMPS data file written by [`lammps_data`] (columns
/// `id type diameter density x y z`); ids become id − 1, particles at rest.
pub fn read_bed(text: &str) -> Result<Vec<ParticleInit>, String> {
    let mut lines = text.lines();
    lines
        .by_ref()
        .find(|l| l.trim() == "Atoms" || l.trim().starts_with("Atoms "))
        .ok_or("no Atoms section")?;
    let mut out = Vec::new();
    for line in lines {
        let line = line.trim();
        if line.is_empty() {
            if out.is_empty() {
                continue;
            }
            break;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 7 {
            return Err(format!("short Atoms line: {line}"));
        }
        let num = |i: usize| f[i].parse::<f64>().map_err(|e| format!("{line}: {e}"));
        let id: u32 = f[0].parse().map_err(|e| format!("{line}: {e}"))?;
        out.push(ParticleInit::at_rest(
            id - 1,
            0.5 * num(2)?,
            DVec3::new(num(4)?, num(5)?, num(6)?),
        ));
    }
    Ok(out)
}
