//! Coarse-graining (`silodem::cg`) checked on real simulations: mass integral, mass
//! balance, the static stress against the weight (and Janssen with wall friction),
//! rigid-body motions, the axisymmetric fields against a 3D computation averaged over
//! the azimuth, and Q_cg against the particle count of a steady discharge.
//!
//! Run with `--nocapture` to see the measured numbers.

use glam::DVec3;
use silodem::cg::fields::{
    kinetic_stress, mean_with_ci95, probe, sample, ParticleSample, Snapshot, SYM,
};
use silodem::cg::CgSpec;
use silodem::cg::{AnyKernel, Grid, Kernel, KernelKind};
use silodem::run::{Run, RunOptions, Summary};
use silodem::scene::{Scene, TINY_SCENE};
use silodem::sweep::CsvTable;
use silodem_core::history::WALL_KEY;
use silodem_core::{
    Config, ContactModel, Material, ParticleInit, Plan, Plane, Wall, WallShape, World,
};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::sync::OnceLock;

/// Particle radius (the seed paper's d/2) and CG width w = r.
const R: f64 = 0.0029;
/// Side of the square box of the static packings.
const SIDE: f64 = 0.03;
const G: f64 = 9.81;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-cg-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A deterministic uniform generator (splitmix64).
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut r = silodem::rng::Rng(seed);
    move || r.uniform(0.0, 1.0)
}

// ---------------------------------------------------------------------------------
// Static packings in a square box: bottom (material 0) and four side walls (material 1)
// ---------------------------------------------------------------------------------

fn box_config(wall_friction: f64) -> Config {
    let soft = Material {
        density: 2655.0,
        youngs_modulus: 6e6,
        poisson_ratio: 0.25,
    };
    let plane = |point: [f64; 3], normal: [f64; 3], material: u16| Wall {
        shape: WallShape::Plane(Plane { point, normal }),
        rotation: None,
        translation: None,
        pose: None,
        removal: None,
        material,
    };
    Config {
        dt: 5e-5,
        gravity: DVec3::new(0.0, 0.0, -G),
        materials: vec![soft, soft],
        contact: ContactModel::Mixed {
            restitution: vec![0.3; 4],
            friction: vec![0.5, wall_friction, wall_friction, wall_friction],
            rolling_friction: vec![],
            cohesion: vec![],
        },
        law: silodem_core::ContactLaw::default(),
        walls: vec![
            plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0),
            plane([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1),
            plane([SIDE, 0.0, 0.0], [-1.0, 0.0, 0.0], 1),
            plane([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1),
            plane([0.0, SIDE, 0.0], [0.0, -1.0, 0.0], 1),
        ],
        origin: DVec3::ZERO,
        impact_velocity: 2.5,
        skin: 0.0,
        track_orientation: false,
        periodic: silodem_core::Periodic::NONE,
    }
}

/// `n` spheres (radii 0.9–1.1 r) poured into the box and settled to rest under
/// `g0` (m/s²), then, when `g0 < G`, settled again under full gravity (the column
/// compresses and slides down along the walls, mobilising their friction upwards, as
/// in Janssen's picture); the last step records its contacts.
fn settled_box(wall_friction: f64, n: usize, g0: f64) -> World {
    let mut u = rng(42);
    let height = n as f64 * 4.5e-4;
    let mut parts: Vec<ParticleInit> = Vec::with_capacity(n);
    while parts.len() < n {
        let r = R * (0.9 + 0.2 * u());
        let x = DVec3::new(
            r + (SIDE - 2.0 * r) * u(),
            r + (SIDE - 2.0 * r) * u(),
            r + height * u(),
        );
        if parts
            .iter()
            .all(|p| (p.position - x).length() >= p.radius + r)
        {
            parts.push(ParticleInit::at_rest(parts.len() as u32, r, x));
        }
    }
    let config = |g: f64| {
        let mut c = box_config(wall_friction);
        c.gravity = DVec3::new(0.0, 0.0, -g);
        c
    };
    let settle = |w: &mut World, min_time: f64| loop {
        w.run(1000).unwrap();
        let t = w.time();
        if (t > min_time && w.mean_kinetic_energy() < 1e-11) || t > min_time + 2.5 {
            break;
        }
    };
    let plan = Plan::for_particles(config(g0), &parts).unwrap();
    let mut w = World::new(plan, &parts).unwrap();
    settle(&mut w, 0.8);
    if g0 < G {
        let plan = Plan::for_particles(config(G), &parts).unwrap();
        w = World::from_states(plan, w.steps(), w.walls(), &w.states(), &[]);
        let t = w.time();
        settle(&mut w, t + 0.3);
    }
    w.record_contacts(true);
    w.step().unwrap();
    println!(
        "box packing, wall friction {wall_friction}, poured under {g0} m/s²: {n} spheres at rest at t = {:.2} s, mean kinetic energy {:.2e} J, {} contacts",
        w.time(),
        w.mean_kinetic_energy(),
        w.contact_records().len()
    );
    w
}

fn frictionless_walls_packing() -> &'static World {
    static W: OnceLock<World> = OnceLock::new();
    W.get_or_init(|| settled_box(0.0, 500, G))
}

fn top_of(snap: &Snapshot) -> f64 {
    snap.particles
        .iter()
        .map(|p| p.position.z)
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------
// Tiny silo snapshots (the `tiny` preset)
// ---------------------------------------------------------------------------------

fn tiny() -> Scene {
    let mut s = Scene::parse(TINY_SCENE).unwrap();
    s.output.plots = false;
    s.output.checkpoint_interval = 0.0;
    s
}

/// Run a scene for `steps` steps in `dir`, returning the run.
fn run_for(scene: &Scene, name: &str, steps: Option<u64>) -> (Run, Summary) {
    let text = scene.to_toml();
    let mut run = Run::start(Scene::parse(&text).unwrap(), &text, &out_dir(name)).unwrap();
    let s = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: steps,
        })
        .unwrap();
    (run, s)
}

/// Two snapshots one step apart in the middle of a discharge of the tiny silo with the
/// bottom turning at 1 Hz (contacts recorded in both).
fn flowing_pair() -> &'static (Snapshot, Snapshot) {
    static P: OnceLock<(Snapshot, Snapshot)> = OnceLock::new();
    P.get_or_init(|| {
        let mut scene = tiny();
        scene.rotation.frequency = 1.0;
        let (mut run, s) = run_for(&scene, "flowing", Some(12_000));
        let opened = s.fill.expect("opened").opening_time_s;
        assert!(run.engine.time() > opened + 0.2, "still filling");
        run.engine.set_record_contacts(true);
        let take = |run: &mut Run| {
            run.engine.step().unwrap();
            Snapshot::from_worlds(&run.engine.worlds(), true)
        };
        let a = take(&mut run);
        let b = take(&mut run);
        println!(
            "flowing tiny silo at t = {:.4} s ({:.3} s after opening): {} particles, {} contacts",
            a.time,
            a.time - opened,
            a.particles.len(),
            a.contacts.as_ref().map_or(0, |c| c.len())
        );
        (a, b)
    })
}

/// The tiny silo filled and settled with the plug in (contacts recorded).
fn settled_silo() -> &'static Snapshot {
    static S: OnceLock<Snapshot> = OnceLock::new();
    S.get_or_init(|| {
        let mut scene = tiny();
        scene.fill.opening_time = Some(0.5);
        let (mut run, _) = run_for(&scene, "settled", Some(9_000));
        run.engine.set_record_contacts(true);
        run.engine.step().unwrap();
        Snapshot::from_worlds(&run.engine.worlds(), true)
    })
}

fn kernels(width: f64) -> [AnyKernel; 3] {
    [
        AnyKernel::new(KernelKind::Gaussian, width),
        AnyKernel::new(KernelKind::Lucy, width),
        AnyKernel::new(KernelKind::Heaviside, width),
    ]
}

// ---------------------------------------------------------------------------------
// 1. ∫ρ dV = total mass
// ---------------------------------------------------------------------------------

#[test]
fn density_integrates_to_the_total_mass() {
    let w = frictionless_walls_packing();
    let snap = Snapshot::from_worlds(&[w], false);
    let mass = snap.mass();
    let h = R / 4.0;
    for k in kernels(R) {
        let c = k.cutoff() + h;
        let top = top_of(&snap);
        let n = |span: f64| (span / h).ceil() as usize + 1;
        let grid = Grid::cartesian(
            [-c, -c, -c],
            [SIDE + c, SIDE + c, top + c],
            [n(SIDE + 2.0 * c), n(SIDE + 2.0 * c), n(top + 2.0 * c)],
        );
        let f = sample(&grid, &k, &snap);
        let integral: f64 = grid
            .volume_weights()
            .iter()
            .zip(&f.rho)
            .map(|(w, r)| w * r)
            .sum();
        let err = (integral / mass - 1.0).abs();
        println!(
            "∫ρ dV / M − 1, Cartesian, {:?}: {err:.2e} ({} nodes)",
            k.kind(),
            grid.len()
        );
        // Lucy is smooth at its cut-off (C²): the trapezoidal rule is accurate to 1e-7
        // at h = w/4. The truncated Gaussian and Heaviside jump at the cut-off, which
        // limits any node-based quadrature to ~1e-4 (the kernels themselves integrate to
        // one to 1e-12, unit test `kernels_integrate_to_one_and_share_the_variance`).
        assert_mass_integral(k.kind(), err, integral, mass);
    }
    // Axisymmetric: ∫ ρ 2π R dR dz over the rings, the tiny silo's packing.
    let silo = settled_silo();
    let mass = silo.mass();
    let top = top_of(silo);
    for k in kernels(R) {
        let c = k.cutoff() + h;
        let rmax = 0.03 + c;
        let grid = Grid::axisymmetric(
            (0.0, rmax),
            (-c, top + c),
            (rmax / h).ceil() as usize + 1,
            ((top + 2.0 * c) / h).ceil() as usize + 1,
        );
        let f = sample(&grid, &k, silo);
        let integral: f64 = grid
            .volume_weights()
            .iter()
            .zip(&f.rho)
            .map(|(w, r)| w * r)
            .sum();
        let err = (integral / mass - 1.0).abs();
        println!("∫ρ dV / M − 1, axisymmetric, {:?}: {err:.2e}", k.kind());
        assert_mass_integral(k.kind(), err, integral, mass);
    }
}

// ---------------------------------------------------------------------------------
// 2. Mass balance ∂ρ/∂t + ∇·P = 0 between two snapshots one step apart
// ---------------------------------------------------------------------------------

#[test]
fn mass_balance_holds_between_two_close_snapshots() {
    let (a, b) = flowing_pair();
    let dt = b.time - a.time;
    let h = R / 50.0;
    // Field points around and above the orifice (D/2 = 17.4 mm), where it flows.
    let mut points = Vec::new();
    let mut u = rng(3);
    while points.len() < 400 {
        let (r, th, z) = (0.016 * u().sqrt(), 2.0 * PI * u(), -0.006 + 0.03 * u());
        points.push(DVec3::new(r * th.cos(), r * th.sin(), z));
    }
    let stencil = |x: DVec3| -> Vec<DVec3> {
        let mut s = vec![x];
        for e in [DVec3::X, DVec3::Y, DVec3::Z] {
            s.push(x + e * h);
            s.push(x - e * h);
        }
        s
    };
    let all: Vec<DVec3> = points.iter().flat_map(|&x| stencil(x)).collect();
    for k in [
        AnyKernel::new(KernelKind::Lucy, R),
        AnyKernel::new(KernelKind::Gaussian, R),
    ] {
        let (fa, fb) = (probe(&k, a, &all), probe(&k, b, &all));
        let c = k.cutoff();
        // The truncated Gaussian jumps at its cut-off: the balance holds where φ is
        // differentiable, i.e. at points no particle's cut-off sphere swept over the
        // stencil between the snapshots.
        let mut pa = a.particles.clone();
        let mut pb = b.particles.clone();
        pa.sort_by_key(|p| p.id);
        pb.sort_by_key(|p| p.id);
        assert!(pa.iter().zip(&pb).all(|(p, q)| p.id == q.id) && pa.len() == pb.len());
        let smooth_at = |x: DVec3| {
            pa.iter().zip(&pb).all(|(p, q)| {
                let (da, db) = ((x - p.position).length(), (x - q.position).length());
                ((da - c).abs() > 2.0 * h && (db - c).abs() > 2.0 * h) && ((da < c) == (db < c))
            })
        };
        let (mut worst, mut scale, mut used) = (0.0f64, 0.0f64, 0);
        for (i, &x) in points.iter().enumerate() {
            if k.kind() == KernelKind::Gaussian && !smooth_at(x) {
                continue;
            }
            let base = 7 * i;
            let drho_dt = (fb.rho[base] - fa.rho[base]) / dt;
            let mut div = 0.0;
            for ax in 0..3 {
                let (p, m) = (base + 1 + 2 * ax, base + 2 + 2 * ax);
                let d =
                    |f: &silodem::cg::Fields| (f.momentum[p][ax] - f.momentum[m][ax]) / (2.0 * h);
                div += 0.5 * (d(&fa) + d(&fb));
            }
            worst = worst.max((drho_dt + div).abs());
            scale = scale.max(div.abs());
            used += 1;
        }
        println!(
            "mass balance, {:?}: max |∂ρ/∂t + ∇·P| / max |∇·P| = {:.2e} over {used} points (max |∇·P| = {scale:.3e} kg/(m³ s))",
            k.kind(),
            worst / scale
        );
        assert!(used >= 100, "{:?}: only {used} points", k.kind());
        assert!(scale > 1.0, "no flow at the points");
        assert!(
            worst < 2e-3 * scale,
            "{:?}: residual {worst} vs {scale}",
            k.kind()
        );
    }
}

// ---------------------------------------------------------------------------------
// 3. Static packing: σ_zz over a horizontal section = weight above (Janssen with
//    wall friction)
// ---------------------------------------------------------------------------------

/// Fraction of the mass of a truncated Gaussian kernel (width r) centred at height 0
/// that lies above height `s`: ∫_s^c φ_z(u) du with the marginal
/// φ_z(u) = 2π A w² e^{−u²/2w²} (1 − e^{−(c² − u²)/2w²}), by Simpson's rule.
fn kernel_fraction_above(s: f64) -> f64 {
    let k = silodem::cg::kernel::Gaussian::new(R);
    let (w, c) = (k.width, k.cutoff);
    let marginal = |u: f64| {
        2.0 * PI
            * k.norm
            * w
            * w
            * (-u * u / (2.0 * w * w)).exp()
            * (1.0 - (-(c * c - u * u) / (2.0 * w * w)).exp())
    };
    let lo = s.clamp(-c, c);
    let n = 2000;
    let h = (c - lo) / n as f64;
    (0..=n)
        .map(|i| {
            let wt = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            wt * marginal(lo + i as f64 * h)
        })
        .sum::<f64>()
        * h
        / 3.0
}

/// One horizontal section z = z0 of a settled box.
#[derive(Debug)]
struct Section {
    z0: f64,
    /// ∫ (σ^c + σ^k)_zz dA over the whole plane, N.
    load: f64,
    /// Weight of the particles whose centres are above z0, N.
    weight: f64,
    /// Upward force of the side walls on the particles above z0 (contact points), N.
    walls: f64,
    /// Σ m a_z of the particles above z0, N: the bed "at rest" (mean kinetic energy
    /// below 1e-11 J) still rings with an amplitude of nanometres, and at the sampled
    /// instant its net force can be a few per cent of its weight.
    inertia: f64,
    /// The same three smeared by the kernel, as they enter the exact momentum balance
    /// ∫σ_zz dA = g ∫_{z>z0} ρ dV − ∫_{z>z0} t_z dV + ∫_{z>z0} ρ a_z dV (t the walls'
    /// traction, a the particles' acceleration from the forces of the step), N.
    weight_cg: f64,
    walls_cg: f64,
    inertia_cg: f64,
}

impl Section {
    /// ∫σ_zz dA over the exact balance's right-hand side (1 for any ringing bed).
    fn exact_balance(&self) -> f64 {
        self.load / (self.weight_cg - self.walls_cg + self.inertia_cg)
    }
}

/// Horizontal sections of a settled box, at least three cut-offs (4.5 d) below the
/// highest particle centre (nearer the surface, where only a few layers lie above, the
/// hard count of the particles above and the kernel's smeared weight part by more
/// than 2 %).
fn sections(w: &World) -> Vec<Section> {
    let snap = Snapshot::from_worlds(&[w], true);
    let k = AnyKernel::new(KernelKind::Gaussian, R);
    let c = k.cutoff();
    let top = top_of(&snap);
    let h = R / 3.0;
    let n = ((SIDE + 2.0 * c) / h).ceil() as usize + 1;
    let mut out = Vec::new();
    let mut z0 = 0.015;
    while z0 < top - 3.0 * c {
        let grid = Grid::cartesian([-c, -c, z0], [SIDE + c, SIDE + c, z0], [n, n, 1]);
        let f = sample(&grid, &k, &snap);
        let contact = f.contact.as_ref().unwrap();
        let load: f64 = grid
            .volume_weights()
            .iter()
            .enumerate()
            .map(|(i, wt)| wt * (contact[i][8] + f.kinetic(i)[2]))
            .sum();
        let above = |p: &ParticleSample| p.position.z > z0;
        let side_walls = || w.contact_records().iter().filter(|r| r.j > WALL_KEY);
        // m a_z of each particle from the forces its next half kick uses, with its height.
        let ma = || {
            (0..w.len()).map(|k| {
                let m = w.particles().mass[k];
                (w.position(k).z, w.contact_force(k).z - m * G)
            })
        };
        out.push(Section {
            z0,
            load,
            weight: snap
                .particles
                .iter()
                .filter(|p| above(p))
                .map(|p| p.mass * G)
                .sum(),
            walls: side_walls()
                .filter(|r| r.other.z > z0)
                .map(|r| r.force.z)
                .sum(),
            weight_cg: snap
                .particles
                .iter()
                .map(|p| p.mass * G * kernel_fraction_above(z0 - p.position.z))
                .sum(),
            walls_cg: side_walls()
                .map(|r| r.force.z * kernel_fraction_above(z0 - r.other.z))
                .sum(),
            inertia: ma().filter(|(z, _)| *z > z0).map(|(_, f)| f).sum(),
            inertia_cg: ma().map(|(z, f)| f * kernel_fraction_above(z0 - z)).sum(),
        });
        z0 += 0.01;
    }
    out
}

#[test]
fn section_stress_carries_the_weight_above_with_frictionless_walls() {
    let w = frictionless_walls_packing();
    let s = sections(w);
    assert!(s.len() >= 4, "{s:?}");
    for x in &s {
        println!(
            "frictionless walls: z0 = {:.3} m: ∫σ_zz dA = {:.5} N, weight above {:.5} N, \
             Σ m a_z above {:.2e} N: ratio {:.4}; exact balance with the smeared weight and \
             inertia: {:.5}; wall friction {:.1e} N",
            x.z0,
            x.load,
            x.weight,
            x.inertia,
            x.load / (x.weight + x.inertia),
            x.exact_balance(),
            x.walls
        );
        assert_eq!(x.walls, 0.0);
        assert!(
            (x.load / (x.weight + x.inertia) - 1.0).abs() < 0.02,
            "{x:?}"
        );
        assert!((x.exact_balance() - 1.0).abs() < 1e-3, "{x:?}");
    }
}

#[test]
fn wall_friction_shows_the_janssen_saturation() {
    let w = settled_box(0.5, 500, 0.2 * G);
    let s = sections(&w);
    assert!(s.len() >= 4, "{s:?}");
    for x in &s {
        println!(
            "wall friction 0.5: z0 = {:.3} m: ∫σ_zz dA = {:.5} N = {:.3} of the weight above ({:.5} N); \
             side walls carry {:.5} N, Σ m a_z above {:.2e} N; (load + walls)/(weight + Σ m a_z) = {:.4}, \
             exact balance {:.5}",
            x.z0,
            x.load,
            x.load / x.weight,
            x.weight,
            x.walls,
            x.inertia,
            (x.load + x.walls) / (x.weight + x.inertia),
            x.exact_balance()
        );
        // The hard count cuts wall contacts at z0 (a contact 0.1 mm above z0 counts whole):
        // near the top, where few contacts carry the walls' share, it parts from the load
        // by a few per cent (3.3 % at 0.065 m in this packing); the exact balance, with the
        // kernel's smearing, is the tight check.
        assert!(
            ((x.load + x.walls) / (x.weight + x.inertia) - 1.0).abs() < 0.05,
            "{x:?}"
        );
        assert!((x.exact_balance() - 1.0).abs() < 1e-3, "{x:?}");
    }
    // Janssen: the walls take a growing share with depth, so the section load saturates.
    let ratio = |k: usize| s[k].load / s[k].weight;
    let (deep, shallow) = (ratio(0), ratio(s.len() - 1));
    assert!(
        deep < 0.85 && deep < shallow - 0.1,
        "deep {deep}, shallow {shallow}"
    );
    // Fit σ_zz = σ_∞ (1 − exp(−depth/λ)) to the mean section stress (least squares over
    // λ; depth below the highest particle centre).
    let snap = Snapshot::from_worlds(&[&w], false);
    let top = top_of(&snap);
    let pts: Vec<(f64, f64)> = s
        .iter()
        .map(|x| (top - x.z0, x.load / (SIDE * SIDE)))
        .collect();
    let (mut best, mut lam, mut sig) = (f64::INFINITY, 0.0, 0.0);
    for i in 1..400 {
        let l = 0.0005 * i as f64;
        let g: Vec<f64> = pts.iter().map(|p| 1.0 - (-p.0 / l).exp()).collect();
        let a = pts.iter().zip(&g).map(|(p, g)| p.1 * g).sum::<f64>()
            / g.iter().map(|g| g * g).sum::<f64>();
        let e: f64 = pts.iter().zip(&g).map(|(p, g)| (p.1 - a * g).powi(2)).sum();
        if e < best {
            (best, lam, sig) = (e, l, a);
        }
    }
    println!(
        "Janssen fit: σ_zz(depth) = {sig:.1} Pa (1 − exp(−depth/{lam:.4} m)); the weight above the deepest section over the box is {:.1} Pa",
        s[0].weight / (SIDE * SIDE)
    );
    assert!(lam > 0.0 && lam < 0.19);
}

// ---------------------------------------------------------------------------------
// 4. Rigid translation and rotation
// ---------------------------------------------------------------------------------

fn with_velocities(snap: &Snapshot, v: impl Fn(DVec3) -> DVec3) -> Snapshot {
    Snapshot {
        time: snap.time,
        particles: snap
            .particles
            .iter()
            .map(|p| ParticleSample {
                velocity: v(p.position),
                ..*p
            })
            .collect(),
        contacts: None,
    }
}

#[test]
fn rigid_motions_give_the_rigid_field_and_no_fluctuations() {
    let packed = Snapshot::from_worlds(&[frictionless_walls_packing()], false);
    let top = top_of(&packed);
    let k = AnyKernel::new(KernelKind::Gaussian, R);
    let c = k.cutoff();
    let grid = Grid::cartesian([0.0, 0.0, 0.0], [SIDE, SIDE, top], [13, 13, 40]);
    let rho_p = 2655.0;
    // Translation: V = U and σ^k = 0 to round-off, everywhere there is mass.
    let u = DVec3::new(0.3, -0.2, 0.7);
    let f = sample(&grid, &k, &with_velocities(&packed, |_| u));
    let mut worst: (f64, f64) = (0.0, 0.0);
    for i in 0..grid.len() {
        if f.rho[i] > 1e-3 * rho_p {
            let v = DVec3::from_array(f.momentum[i]) / f.rho[i];
            worst.0 = worst.0.max((v - u).length() / u.length());
            let s = f.kinetic(i);
            let m = s.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            worst.1 = worst.1.max(m / (f.rho[i] * u.length_squared()));
        }
    }
    println!(
        "rigid translation (Cartesian): max |V − U|/|U| = {:.1e}, max |σ^k|/(ρU²) = {:.1e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-12 && worst.1 < 1e-12, "{worst:?}");
    // Rotation about the box axis at Ω = 10 rad/s.
    let omega = 10.0;
    let axis = DVec3::new(0.5 * SIDE, 0.5 * SIDE, 0.0);
    let rigid = |x: DVec3| DVec3::new(-(x.y - axis.y), x.x - axis.x, 0.0) * omega;
    let rot = with_velocities(&packed, rigid);
    let f = sample(&grid, &k, &rot);
    let (mut num, mut den, mut dev, mut exact, mut nodes) = (0.0, 0.0, 0.0f64, 0.0f64, 0);
    for i in 0..grid.len() {
        let x = DVec3::from_array(grid.node(i));
        let inner = |a: f64| a > c && a < SIDE - c;
        if f.rho[i] < 0.3 * rho_p || !inner(x.x) || !inner(x.y) || x.z < c || x.z > top - c {
            continue;
        }
        let v = DVec3::from_array(f.momentum[i]) / f.rho[i];
        // Independently: the kernel's centre of mass x̄ and second moment M₂ there.
        let (mut m0, mut m1) = (0.0, DVec3::ZERO);
        for p in &rot.particles {
            let wgt = p.mass * k.value((x - p.position).length_squared());
            m0 += wgt;
            m1 += p.position * wgt;
        }
        let xbar = m1 / m0;
        let mut m2 = [[0.0; 3]; 3];
        for p in &rot.particles {
            let wgt = p.mass * k.value((x - p.position).length_squared());
            let d = (p.position - xbar).to_array();
            for a in 0..3 {
                for b in 0..3 {
                    m2[a][b] += wgt * d[a] * d[b];
                }
            }
        }
        // V is the rigid field at x̄; σ^k = Ω×M₂×Ωᵀ exactly: the rotation inside the
        // kernel, with no fluctuation about the rigid field.
        exact = exact.max((v - rigid(xbar)).length() / (omega * SIDE));
        let b = [[0.0, -omega, 0.0], [omega, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let s = f.kinetic(i);
        for (cidx, &(p, q)) in SYM.iter().enumerate() {
            let mut e = 0.0;
            for a in 0..3 {
                for bb in 0..3 {
                    e += b[p][a] * m2[a][bb] * b[q][bb];
                }
            }
            exact = exact.max((s[cidx] - e).abs() / (f.rho[i] * (omega * c).powi(2)));
        }
        // And V against the rigid field at the node itself.
        let rel = x - axis;
        num += (rel.x * v.y - rel.y * v.x) * omega;
        den += (rel.x * rel.x + rel.y * rel.y) * omega * omega;
        dev = dev.max((v - rigid(x)).length() / (omega * R));
        nodes += 1;
    }
    let fit = num / den;
    println!(
        "rigid rotation (Cartesian, {nodes} interior nodes): fitted Ω/Ω = {fit:.4}, max |V − Ω×x|/(Ω r) = {dev:.3}, \
         max deviation from V = Ω×x̄, σ^k = Ω×M₂×Ωᵀ: {exact:.1e}"
    );
    assert!(nodes > 50);
    assert!(exact < 1e-9, "{exact}");
    assert!((fit - 1.0).abs() < 0.02, "{fit}");
    assert!(dev < 1.0, "{dev}");

    // Axisymmetric, about the silo axis of the settled tiny silo.
    let silo = settled_silo();
    let top = top_of(silo);
    let grid = Grid::axisymmetric((0.0, 0.03), (0.0, top), 16, 12);
    let uz = -0.4;
    let f = sample(
        &grid,
        &k,
        &with_velocities(silo, |_| DVec3::new(0.0, 0.0, uz)),
    );
    let mut worst: (f64, f64) = (0.0, 0.0);
    for i in 0..grid.len() {
        if f.rho[i] > 1e-3 * rho_p {
            let v = DVec3::from_array(f.momentum[i]) / f.rho[i];
            worst.0 = worst
                .0
                .max((v - DVec3::new(0.0, 0.0, uz)).length() / uz.abs());
            let m = f.kinetic(i).iter().fold(0.0f64, |a, x| a.max(x.abs()));
            worst.1 = worst.1.max(m / (f.rho[i] * uz * uz));
        }
    }
    println!(
        "rigid translation along the axis (axisymmetric): max |V − U|/|U| = {:.1e}, max |σ^k|/(ρU²) = {:.1e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-12 && worst.1 < 1e-12, "{worst:?}");
    let f = sample(
        &grid,
        &k,
        &with_velocities(silo, |x| DVec3::new(-x.y, x.x, 0.0) * omega),
    );
    let (mut vt_err, mut other, mut kin, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
    for i in 0..grid.len() {
        let x = grid.node(i);
        if f.rho[i] < 0.3 * rho_p || x[0] < c || x[0] > 0.03 - c || x[2] < c || x[2] > top - c {
            continue;
        }
        let v: Vec<f64> = f.momentum[i].iter().map(|p| p / f.rho[i]).collect();
        vt_err = vt_err.max((v[1] - omega * x[0]).abs() / (omega * R));
        other = other.max(v[0].abs().max(v[2].abs()) / (omega * x[0]));
        let s = f.kinetic(i);
        other = other.max(
            [s[2], s[4], s[5]]
                .iter()
                .fold(0.0f64, |a, x| a.max(x.abs()))
                / (f.rho[i] * (omega * x[0]).powi(2)),
        );
        kin = kin.max((s[0] + s[1]) / (f.rho[i] * (omega * c).powi(2)));
        n += 1;
    }
    println!(
        "rigid rotation (axisymmetric, {n} interior rings): max |V_θ − ΩR|/(Ω r) = {vt_err:.3}, V_r, V_z, σ^k_zz, σ^k_rz, σ^k_θz: {other:.1e}, \
         in-plane σ^k/(ρ(Ωc)²) ≤ {kin:.3} (the rotation within the kernel)"
    );
    assert!(n > 10);
    assert!(
        vt_err < 1.0 && other < 1e-12 && kin < 1.0,
        "{vt_err} {other} {kin}"
    );
}

// ---------------------------------------------------------------------------------
// 5. Axisymmetric fields = 3D fields averaged over the azimuth
// ---------------------------------------------------------------------------------

#[test]
fn axisymmetric_fields_equal_the_3d_fields_averaged_over_the_azimuth() {
    let (snap, _) = flowing_pair();
    for k in [
        AnyKernel::new(KernelKind::Gaussian, R),
        AnyKernel::new(KernelKind::Lucy, R),
    ] {
        let grid = Grid::axisymmetric((0.0, 0.028), (-0.004, 0.024), 8, 5);
        let axi = sample(&grid, &k, snap);
        let axi_contact = axi.contact.as_ref().unwrap();
        let n_theta = 3600;
        let mut worst = [0.0f64; 5];
        let mut scale = [0.0f64; 5];
        for (i, axi_contact) in axi_contact.iter().enumerate() {
            let [ring, _, z] = grid.node(i);
            let thetas: Vec<f64> = (0..n_theta)
                .map(|j| 2.0 * PI * (j as f64 + 0.5) / n_theta as f64)
                .collect();
            let pts: Vec<DVec3> = thetas
                .iter()
                .map(|t| DVec3::new(ring * t.cos(), ring * t.sin(), z))
                .collect();
            let f = probe(&k, snap, &pts);
            let fc = f.contact.as_ref().unwrap();
            // Average in the local cylindrical frame of each point.
            let (mut rho, mut mom, mut flux, mut con) = (0.0, [0.0; 3], [0.0; 6], [0.0; 9]);
            for (j, t) in thetas.iter().enumerate() {
                let e = [
                    DVec3::new(t.cos(), t.sin(), 0.0),
                    DVec3::new(-t.sin(), t.cos(), 0.0),
                    DVec3::Z,
                ];
                rho += f.rho[j];
                let p = DVec3::from_array(f.momentum[j]);
                for a in 0..3 {
                    mom[a] += p.dot(e[a]);
                }
                let fl = f.flux[j];
                let full = |a: usize, b: usize| {
                    let idx = SYM.iter().position(|&s| s == (a.min(b), a.max(b))).unwrap();
                    fl[idx]
                };
                let s = fc[j];
                for (cidx, &(a, b)) in SYM.iter().enumerate() {
                    let mut acc = 0.0;
                    for p in 0..3 {
                        for q in 0..3 {
                            acc += e[a].to_array()[p] * full(p, q) * e[b].to_array()[q];
                        }
                    }
                    flux[cidx] += acc;
                }
                for a in 0..3 {
                    for b in 0..3 {
                        let mut acc = 0.0;
                        for p in 0..3 {
                            for q in 0..3 {
                                acc += e[a].to_array()[p] * s[3 * p + q] * e[b].to_array()[q];
                            }
                        }
                        con[3 * a + b] += acc;
                    }
                }
            }
            let nt = n_theta as f64;
            rho /= nt;
            mom.iter_mut().for_each(|x| *x /= nt);
            flux.iter_mut().for_each(|x| *x /= nt);
            con.iter_mut().for_each(|x| *x /= nt);
            let kin = kinetic_stress(rho, mom, flux);
            let pairs: [(Vec<f64>, Vec<f64>); 5] = [
                (vec![axi.rho[i]], vec![rho]),
                (axi.momentum[i].to_vec(), mom.to_vec()),
                (axi.flux[i].to_vec(), flux.to_vec()),
                (axi.kinetic(i).to_vec(), kin.to_vec()),
                (axi_contact.to_vec(), con.to_vec()),
            ];
            for (q, (x, y)) in pairs.iter().enumerate() {
                for (a, b) in x.iter().zip(y) {
                    worst[q] = worst[q].max((a - b).abs());
                    scale[q] = scale[q].max(b.abs());
                }
            }
        }
        let names = ["ρ", "P", "Σ m v⊗v φ", "σ^k", "σ^c"];
        for q in 0..5 {
            println!(
                "axisymmetric vs 3D averaged over {n_theta} azimuths, {:?}: max |Δ{}| / max |{}| = {:.1e} (max {:.3e})",
                k.kind(),
                names[q],
                names[q],
                worst[q] / scale[q],
                scale[q]
            );
            assert!(scale[q] > 0.0);
            assert!(worst[q] < 1e-3 * scale[q], "{:?} {}", k.kind(), names[q]);
        }
    }
}

// ---------------------------------------------------------------------------------
// 6. Steady discharge: Q_cg = −∫ P_z dA over z = 0 against the particle count
// ---------------------------------------------------------------------------------

fn steady_scene(duration: f64) -> Scene {
    let mut s = tiny();
    s.discharge.recycle = true;
    s.discharge.duration = duration;
    // Recycled particles rain onto the bed from the top: the bed needs about a second
    // to reach its steady level (before that Q_cg also sees the draining of the bottom
    // layer, whose kernels reach through the plate).
    s.discharge.skip_initial = 1.0;
    s.output.plots = true;
    s.cg = Some(CgSpec {
        interval: 5e-4,
        grid: vec![8, 16],
        contact_stress: false,
        ..CgSpec::default()
    });
    s
}

#[test]
fn steady_discharge_flow_rate_from_the_fields_matches_the_particle_count() {
    let (run, s) = run_for(&steady_scene(3.0), "steady", None);
    let q = s.flow_rate_kg_per_s.unwrap();
    let q_cg = s.flow_rate_cg_kg_per_s.unwrap();
    println!(
        "steady discharge (tiny, recycling): Q = {q:.5} ± {:.5} kg/s (counts), Q_cg = {q_cg:.5} ± {:.5} kg/s over {} samples: ratio {:.4}; ⟨p^k⟩ = {:.2} ± {:.2} Pa",
        s.flow_rate_ci95_kg_per_s.unwrap(),
        s.flow_rate_cg_ci95_kg_per_s.unwrap(),
        s.cg_samples.unwrap(),
        q_cg / q,
        s.kinetic_pressure_orifice_pa.unwrap(),
        s.kinetic_pressure_orifice_ci95_pa.unwrap()
    );
    assert!((q_cg / q - 1.0).abs() < 0.05, "Q_cg {q_cg} vs Q {q}");
    // Only samples inside the flowing interval count.
    let [from, to] = s.flowing_intervals[0];
    let samples = s.cg_samples.unwrap() as f64;
    assert!(
        (samples - (to - from) / 5e-4).abs() <= 2.0,
        "{samples} samples in {from}..{to}"
    );
    assert!(s.kinetic_pressure_orifice_pa.unwrap() > 0.0);
    // The outputs exist and read back.
    for f in [
        "fields/fields.csv",
        "fields/fields.vti",
        "fields/orifice_profile.csv",
        "fields/cg_samples.csv",
        "plots/cg_phi.png",
        "plots/cg_speed.png",
        "plots/cg_vtheta.png",
        "plots/cg_pk.png",
        "plots/cg_orifice_phi.png",
        "plots/cg_orifice_pz.png",
        "plots/cg_orifice_vz.png",
    ] {
        assert!(run.dir.join(f).exists(), "{f}");
    }
    // The per-sample orifice-centre values average to the profile's axis values (the
    // profile is the mean of the same samples) and give a batch-means interval.
    let samples_t = CsvTable::read(&run.dir.join("fields/cg_samples.csv")).unwrap();
    let profile_t = CsvTable::read(&run.dir.join("fields/orifice_profile.csv")).unwrap();
    assert_eq!(samples_t.rows.len() as u64, s.cg_samples.unwrap());
    for (per_sample, axis) in [
        ("volume_fraction_centre", "volume_fraction"),
        ("momentum_z_centre_kg_m2s", "momentum_z_kg_m2s"),
    ] {
        let v = samples_t.column(per_sample).unwrap();
        let (mean, ci) = mean_with_ci95(&v, 10).unwrap();
        let want = profile_t.first(axis).unwrap();
        assert!(
            (mean - want).abs() <= 1e-9 * want.abs(),
            "{per_sample}: mean {mean} against the profile's {want}"
        );
        let ci = ci.unwrap();
        assert!(ci > 0.0 && ci < want.abs(), "{per_sample}: ± {ci}");
    }
    assert!(samples_t
        .column("velocity_z_centre_m_s")
        .unwrap()
        .iter()
        .any(|v| *v < 0.0));
    let csv = std::fs::read_to_string(run.dir.join("fields/fields.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8 * 16);
    assert!(csv.starts_with("r_m,z_m,density_kg_m3,volume_fraction"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.dir.join("summary.json")).unwrap())
            .unwrap();
    for key in [
        "flow_rate_cg_kg_per_s",
        "flow_rate_cg_ci95_kg_per_s",
        "kinetic_pressure_orifice_pa",
        "kinetic_pressure_orifice_ci95_pa",
        "cg_samples",
    ] {
        assert!(json[key].is_number(), "summary.json lacks {key}");
    }
}

#[test]
fn coarse_graining_survives_an_interruption_and_does_not_change_the_trajectory() {
    let mut scene = steady_scene(0.6);
    scene.discharge.skip_initial = 0.1;
    scene.output.plots = false;
    scene.output.checkpoint_interval = 0.2;
    if let Some(cg) = scene.cg.as_mut() {
        cg.contact_stress = true;
        cg.interval = 0.01;
    }
    let (_, whole) = run_for(&scene, "cg-whole", None);
    let (_, part) = run_for(&scene, "cg-part", Some(15_000));
    assert!(!part.finished);
    let mut again = Run::resume(&out_dir_keep("cg-part")).unwrap();
    let done = again
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    assert_eq!(done.state_hash, whole.state_hash);
    assert_eq!(done.cg_samples, whole.cg_samples);
    assert_eq!(done.flow_rate_cg_kg_per_s, whole.flow_rate_cg_kg_per_s);
    assert_eq!(
        done.kinetic_pressure_orifice_pa,
        whole.kinetic_pressure_orifice_pa
    );
    // Sampling (and recording contacts) never touches the state.
    let mut plain = scene.clone();
    plain.cg = None;
    let (_, p) = run_for(&plain, "cg-plain", None);
    assert_eq!(p.state_hash, whole.state_hash);
    assert!(p.flow_rate_cg_kg_per_s.is_none());
}

/// Run `scene` to its end on `domains` domains: the summary and the bytes of the field
/// files.
fn run_on_domains(scene: &Scene, name: &str, domains: usize) -> (Summary, Vec<Vec<u8>>) {
    let text = scene.to_toml();
    let dir = out_dir(name);
    let mut run = Run::start(Scene::parse(&text).unwrap(), &text, &dir).unwrap();
    run.set_domains(domains);
    let s = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    let files = ["fields.csv", "cg_samples.csv", "orifice_profile.csv"]
        .iter()
        .map(|f| std::fs::read(dir.join("fields").join(f)).unwrap())
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (s, files)
}

#[test]
fn coarse_grained_fields_are_the_same_bits_on_any_number_of_domains() {
    // The bottom turns (particles migrate between slabs) and samples with contact stress
    // are due every 40 steps, so many fall on steps that refresh the decomposition.
    let mut scene = tiny();
    scene.rotation.frequency = 1.0;
    scene.discharge.duration = 0.25;
    scene.discharge.skip_initial = 0.0;
    scene.cg = Some(CgSpec {
        interval: 2e-3,
        grid: vec![8, 12],
        contact_stress: true,
        flowing_only: false,
        ..CgSpec::default()
    });
    let (serial, serial_files) = run_on_domains(&scene, "cg-domains-1", 1);
    let samples = serial.cg_samples.unwrap();
    assert!(samples >= 100, "{samples} samples");
    for domains in [2, 3] {
        let (par, files) = run_on_domains(&scene, &format!("cg-domains-{domains}"), domains);
        assert_eq!(par.state_hash, serial.state_hash, "{domains} domains");
        assert_eq!(par.cg_samples, serial.cg_samples, "{domains} domains");
        let bits = |s: &Summary| {
            [
                s.flow_rate_cg_kg_per_s,
                s.flow_rate_cg_ci95_kg_per_s,
                s.kinetic_pressure_orifice_pa,
                s.kinetic_pressure_orifice_ci95_pa,
            ]
            .map(|x| x.map(f64::to_bits))
        };
        assert_eq!(bits(&par), bits(&serial), "{domains} domains");
        for (k, (a, b)) in files.iter().zip(&serial_files).enumerate() {
            assert!(a == b, "field file {k} differs on {domains} domains");
        }
    }
}

fn out_dir_keep(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("silodem-cg-{}-{name}", std::process::id()))
}

// ---------------------------------------------------------------------------------
// `silodem cg DIR`: the same fields from particle dumps
// ---------------------------------------------------------------------------------

#[test]
fn fields_from_dumps() {
    let mut scene = tiny();
    scene.discharge.duration = 0.6;
    scene.output.dump_interval = 0.02;
    scene.output.plots = true;
    let (run, s) = run_for(&scene, "dumps", None);
    let out = run.dir.join("cg");
    let opened = s.fill.unwrap().opening_time_s;
    let report = silodem::run::cg_dumps::from_dumps(
        &run.dir,
        &silodem::run::cg_dumps::DumpOverrides {
            grid: Some(vec![12, 20]),
            start: Some(0.0),
            end: Some(0.3),
            flowing_only: Some(false),
            ..Default::default()
        },
        &out,
    )
    .unwrap();
    let expected = (0..report.dumps)
        .filter(|k| {
            let t = *k as f64 * 0.02 - opened;
            (0.0..=0.3).contains(&t)
        })
        .count() as u64;
    println!(
        "from dumps: {} of {} dumps, Q_cg = {:?} kg/s, ⟨p^k⟩ = {:?} Pa",
        report.samples,
        report.dumps,
        report.flow_rate_cg_kg_per_s,
        report.kinetic_pressure_orifice_pa
    );
    assert_eq!(report.samples, expected);
    assert!(report.samples >= 10);
    // The dead zone on the bottom outside the orifice (R = 17.4 mm), a few diameters up:
    // a dense packing.
    let csv = std::fs::read_to_string(out.join("fields/fields.csv")).unwrap();
    let phi_bed: Vec<f64> = csv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<f64> = l.split(',').take(4).map(|x| x.parse().unwrap()).collect();
            (c[0] > 0.019 && c[0] < 0.023 && c[1] > 0.004 && c[1] < 0.01).then_some(c[3])
        })
        .collect();
    let mean = phi_bed.iter().sum::<f64>() / phi_bed.len() as f64;
    println!(
        "from dumps: mean φ in the dead zone = {mean:.3} over {} nodes",
        phi_bed.len()
    );
    assert!(
        !phi_bed.is_empty() && mean > 0.45 && mean < 0.7,
        "φ = {mean}"
    );
    // The dumps carry their contacts (`output.dump_contacts`): σ^c from them too.
    assert!(csv.lines().next().unwrap().contains("contact_pressure_pa"));
    assert_eq!(
        report.contact_stress,
        "computed from the contacts dumped with the particles"
    );
    assert!(out.join("cg_summary.json").exists());
    assert!(out.join("plots/cg_phi.png").exists());
    assert!(report.flow_rate_cg_kg_per_s.unwrap() > 0.0);
}

// ---------------------------------------------------------------------------------
// The scene's [cg] table
// ---------------------------------------------------------------------------------

#[test]
fn cg_table_errors_name_the_field_the_value_and_the_range() {
    let with = |table: &str| format!("{TINY_SCENE}\n[cg]\n{table}\n");
    let error_of = |text: &str| -> String {
        match Scene::parse(text) {
            Err(e) => e.to_string(),
            Ok(scene) => match silodem::run::plan_scene(&scene, text) {
                Ok(_) => panic!("accepted: {text}"),
                Err(e) => e.to_string(),
            },
        }
    };
    let cases: &[(&str, &[&str])] = &[
        ("width = -0.001", &["cg.width = -0.001", "0 < w <= R_c"]),
        (
            "kernel = \"cubic\"",
            &["unknown variant `cubic`", "gaussian"],
        ),
        ("grid = [10, 20, 30]", &["cg.grid", "[nr, nz]"]),
        ("grid = [1, 20]", &["cg.grid[0] = 1", "2 to 4000"]),
        ("interval = 0", &["cg.interval = 0", "> 0 s"]),
        (
            "start = 0.5\nend = 0.2",
            &["cg.end = 0.2", "> cg.start = 0.5"],
        ),
        ("maps = [\"rho\"]", &["cg.maps[0] = \"rho\"", "\"phi\""]),
        (
            "z_min = 0.1\nz_max = 0.0",
            &["cg.z_max = 0", "above cg.z_min"],
        ),
        ("sigma = 2", &["unknown field `sigma`"]),
    ];
    for (table, needles) in cases {
        let text = with(table);
        let msg = error_of(&text);
        for n in *needles {
            assert!(msg.contains(n), "{table:?}: {msg:?} lacks {n:?}");
        }
        // Range errors name the line of the offending key.
        let key = table
            .lines()
            .last()
            .unwrap()
            .split('=')
            .next()
            .unwrap()
            .trim();
        let line = text.lines().position(|l| l.starts_with(key)).unwrap() + 1;
        assert!(
            msg.starts_with(&format!("line {line}: ")),
            "{table:?}: {msg:?} not at line {line}"
        );
    }
    // A valid table round-trips through TOML and shows in `silodem plan`.
    let text = with("kernel = \"lucy\"\nwidth = 0.002\ngrid = [10, 30]\ninterval = 0.02");
    let scene = Scene::parse(&text).unwrap();
    assert_eq!(Scene::parse(&scene.to_toml()).unwrap(), scene);
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    let described = silodem::run::describe_plan(&scene, &plan);
    assert!(
        described.contains("coarse-graining: lucy kernel, w = 2.0000e-3 m"),
        "{described}"
    );
}

/// ∫ρ dV against the total mass: Lucy (smooth at its cut-off) to 1e-6; the truncated
/// Gaussian and Heaviside, whose cut-off jumps limit node quadrature, to 2e-3.
fn assert_mass_integral(kind: KernelKind, err: f64, integral: f64, mass: f64) {
    let tol = if kind == KernelKind::Lucy { 1e-6 } else { 2e-3 };
    assert!(err < tol, "{kind:?}: ∫ρ dV = {integral} vs M = {mass}");
}
