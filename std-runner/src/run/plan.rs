//! The plan of a scene: the kernel's compiled [`Plan`] (with the scene's line numbers in
//! its errors) and what `silodem plan` prints about it.

use crate::scene::{Moving, Scene, SceneError};
use silodem_core::Plan;

/// The Plan for a scene (validated, with line numbers in errors).
pub fn plan_scene(scene: &Scene, source: &str) -> Result<Plan, SceneError> {
    let config = scene.compile_checked(source)?;
    let range = scene.radius_range()?;
    let mats = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
        vec![scene.particles.material]
    } else {
        scene
            .explicit_particles()?
            .iter()
            .map(|p| p.material)
            .collect()
    };
    Plan::new(config, range, &mats).map_err(|e| {
        // Named as the scene names it (`cones[0].top_height`, not the kernel's
        // `walls[2].top_height`).
        let e = silodem_core::ConfigError {
            field: scene.scene_field(&e.field),
            ..e
        };
        SceneError {
            line: crate::scene::locate_field(source, &e.field),
            message: e.to_string(),
        }
    })
}

/// What `silodem plan` prints: what is modelled, the derived constants and the cost.
pub fn describe_plan(scene: &Scene, plan: &Plan) -> String {
    let n = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
        scene.particles.count
    } else {
        scene.explicit_particles().map_or(0, |v| v.len())
    };
    let sim = scene.fill.opening_time.unwrap_or(scene.fill.max_time) + scene.discharge.duration;
    let steps = (sim / plan.config.dt).ceil();
    let mut s = String::new();
    describe_scene(&mut s, scene, n, plan);
    describe_models(&mut s, scene, plan);
    describe_derived(&mut s, plan, n);
    s.push_str(&format!(
        "cost: at most {:.0} steps ({} s fill + {} s discharge) ≈ {:.3e} particle-steps\n",
        steps,
        scene.fill.max_time,
        scene.discharge.duration,
        steps * n as f64
    ));
    s.push_str(&format!(
        "  ≈ {:.0} s at 6e6 particle-steps/s (one core, measured on this kind of machine)\n",
        steps * n as f64 / 6e6
    ));
    let d = &scene.discharge;
    if let (true, Some(t)) = (d.until_end, d.permanent_clog_time) {
        s.push_str(&format!(
            "discharge: to the end — until empty, drained or permanently clogged (no exit for {t} s), at most {} s\n",
            d.duration
        ));
    }
    if let Some(spec) = &scene.cg {
        describe_cg(&mut s, scene, spec);
    }
    s
}

/// `scene:`, `particles:` and `silo:` lines.
fn describe_scene(s: &mut String, scene: &Scene, n: usize, plan: &Plan) {
    let (r_lo, r_hi) = plan.radius_range;
    s.push_str(&format!("scene: {}\n", scene.name));
    s.push_str(&format!(
        "particles: {n}, radius {:.4e}..{:.4e} m, material {}\n",
        r_lo, r_hi, scene.particles.material
    ));
    let size = match scene.silo.shape {
        crate::scene::SiloShape::Cylinder => format!("R_c = {} m", scene.silo.radius),
        crate::scene::SiloShape::Bin => format!(
            "bin W = {} m × depth {} m{}, slot",
            scene.silo.width,
            scene.silo.depth,
            if scene.silo.periodic_depth {
                " (periodic along y)"
            } else {
                ""
            }
        ),
    };
    s.push_str(&format!(
        "silo: {size}, h = {} m, D = {} m ({:.2} d), rotation f = {} Hz{}\n",
        scene.silo.height,
        scene.silo.orifice_diameter,
        scene.silo.orifice_diameter / (2.0 * r_hi),
        scene.rotation.frequency,
        if scene.rotation.during_fill {
            " (also during the fill)"
        } else {
            " (from the opening)"
        }
    ));
}

/// What is modelled (`modelled:`).
fn describe_models(s: &mut String, scene: &Scene, plan: &Plan) {
    let m = plan.models;
    // A slot's value: its one value, or its table per material pair where the scene gives one.
    let (rolling_table, cohesion_table) = match &plan.config.contact {
        silodem_core::ContactModel::Mixed {
            rolling_friction,
            cohesion,
            ..
        } => (rolling_friction.as_slice(), cohesion.as_slice()),
        _ => (&[][..], &[][..]),
    };
    let per_pair = |table: &[f64]| {
        let n = plan.config.materials.len();
        let rows: Vec<String> = table
            .chunks(n.max(1))
            .map(|row| format!("{row:?}"))
            .collect();
        format!("per material pair {}", rows.join(", "))
    };
    let yes = |b: bool| if b { "yes" } else { "no" };
    s.push_str("modelled:\n");
    // The normal spring, with the tangential spring it is compiled with (its own, or the
    // tangential slot's).
    use silodem_core::{NormalModel, TangentialModel};
    let mindlin = "Mindlin's k_t = 8 G √(R_e δ)";
    s.push_str(&format!(
        "  normal spring: {}\n",
        match (plan.config.law.normal, plan.config.law.tangential) {
            (NormalModel::Hertz, TangentialModel::Linear { stiffness }) => format!(
                "Hertz, k_n = 4/3 Y √(R_e δ) (a linear k_t = {stiffness:e} N/m, γ_t = √(4G/Y) γ_n)"
            ),
            (NormalModel::Hertz, _) => format!("Hertz, k_n = 4/3 Y √(R_e δ) ({mindlin})"),
            (NormalModel::Hooke { stiffness, .. }, TangentialModel::Mindlin) => format!(
                "linear (Hooke), k_n = {stiffness:e} N/m for every pair and wall ({mindlin}, γ_t = √(4G/Y) γ_n)"
            ),
            (NormalModel::Hooke { stiffness, .. }, TangentialModel::Linear { stiffness: kt }) => {
                format!(
                    "linear (Hooke), k_n = {stiffness:e} N/m for every pair and wall, k_t = {kt:e} N/m"
                )
            }
            (
                NormalModel::Hooke {
                    stiffness,
                    tangential_ratio,
                },
                TangentialModel::Native,
            ) => format!(
                "linear (Hooke), k_n = {stiffness:e} N/m for every pair and wall, k_t = {tangential_ratio} k_n"
            ),
        }
    ));
    // The rolling model's name and what it computes, then its μ_r: one value or a table.
    let rolling = match plan.config.law.rolling {
        silodem_core::RollingModel::None => None,
        silodem_core::RollingModel::Cdt { friction } => Some((
            "constant directional torque (CDT)",
            "a couple μ_r F_el R_e per contact, no history",
            friction,
        )),
        silodem_core::RollingModel::Epsd2 { friction } => Some((
            "elastic–plastic spring (EPSD2)",
            "a torque per contact, k_r = k_t R_e², held at μ_r |F_n| R_e, kept as history (24 bytes a contact)",
            friction,
        )),
    };
    s.push_str(&format!(
        "  rolling resistance: {}\n",
        match rolling {
            None => "no".to_string(),
            Some((name, what, friction)) => format!(
                "{name}, μ_r = {}: {what}{}",
                if rolling_table.is_empty() {
                    friction.to_string()
                } else {
                    per_pair(rolling_table)
                },
                if m.rolling {
                    ""
                } else {
                    " (μ_r = 0: not computed)"
                }
            ),
        }
    ));
    s.push_str(&format!(
        "  cohesion: {}\n",
        match plan.config.law.cohesion {
            silodem_core::CohesionModel::None => "no".to_string(),
            silodem_core::CohesionModel::Sjkr { energy_density } => format!(
                "simplified JKR (SJKR), k_c = {} J/m³: an attraction k_c A over each contact's area A, no history{}",
                if cohesion_table.is_empty() { format!("{energy_density:e}") } else { per_pair(cohesion_table) },
                if m.cohesion { "" } else { " (k_c = 0: not computed)" }
            ),
        }
    ));
    s.push_str(&format!(
        "  tangential springs and friction: {}\n",
        yes(m.tangential)
    ));
    s.push_str(&format!(
        "  rotation (torques, angular momentum): {}\n",
        yes(m.rotation)
    ));
    let turns = scene.rotation.frequency != 0.0;
    let vibrates = !scene.vibration.is_off();
    let shaken = scene
        .wall_translations()
        .iter()
        .any(|(_, v)| !matches!(v, Moving::Vibration(v) if std::ptr::eq(*v, &scene.vibration)));
    // Walls with a rotation of their own (not the bottom's).
    let own = scene
        .wall_rotations()
        .iter()
        .any(|(_, r)| !std::ptr::eq(*r, &scene.rotation));
    let moving: Vec<&str> = [
        (turns, "the bottom turns"),
        (vibrates, "the bottom vibrates"),
        (own, "walls turn of their own"),
        (shaken, "walls move of their own"),
    ]
    .into_iter()
    .filter_map(|(on, what)| on.then_some(what))
    .collect();
    s.push_str(&format!(
        "  wall velocities: {}{}\n",
        yes(m.wall_velocity || turns || vibrates || own || shaken),
        if moving.is_empty() {
            String::new()
        } else {
            format!(" ({})", moving.join(", "))
        }
    ));
    s.push_str(&format!(
        "  wall translation: {}\n",
        yes(m.wall_translation || vibrates || shaken)
    ));
    s.push_str(&format!(
        "  several contacts per sphere and wall (slots, meshes): {}\n",
        yes(m.wall_features)
    ));
    s.push_str(&format!(
        "  orientation quaternions: {}\n",
        yes(m.orientation)
    ));
    s.push_str(&format!(
        "  walls in frames of their own (turning about lines off the axis): {}\n",
        yes(m.wall_frames)
    ));
    describe_walls(s, scene, plan);
}

/// Each wall the scene compiles to (`walls:`), with what moves it.
fn describe_walls(s: &mut String, scene: &Scene, plan: &Plan) {
    use silodem_core::WallShape;
    let rotations = scene.wall_rotations();
    s.push_str("walls:\n");
    for (w, wall) in plan.config.walls.iter().enumerate() {
        let what = match &wall.shape {
            WallShape::Cylinder(c) => format!("cylinder, R = {} m", c.radius),
            WallShape::Bottom(b) if b.plug_only => format!(
                "plug of the orifice alone, D = {} m (removed at the opening)",
                b.orifice_diameter
            ),
            WallShape::Bottom(b) => format!("bottom plate, orifice D = {} m", b.orifice_diameter),
            WallShape::Plane(p) => format!("plane through {:?}, normal {:?}", p.point, p.normal),
            WallShape::Cone(c) => format!(
                "cone, r {} m at z = {} m to r {} m at z = {} m ({:.1}° from the axis)",
                c.bottom_radius,
                c.bottom_height,
                c.top_radius,
                c.top_height,
                c.half_angle_degrees()
            ),
            WallShape::HolePlate(p) => format!(
                "plate with {} holes{}",
                p.holes.len(),
                if p.plugged {
                    " (plugged until the opening)"
                } else {
                    ""
                }
            ),
            WallShape::Mesh(m) => format!(
                "mesh, {} triangles, {} vertices",
                m.len(),
                m.vertices().len()
            ),
        };
        let bottom = w == scene.bottom_wall();
        let name = match &wall.shape {
            WallShape::Cylinder(_) if w < scene.bottom_wall() => "silo (lateral wall)".to_string(),
            WallShape::Bottom(b) if bottom && b.plug_only => {
                "silo (the orifice's plug: the floor is a mesh)".to_string()
            }
            _ if bottom => "silo (bottom)".to_string(),
            _ => scene
                .scene_field(&format!("walls[{w}].x"))
                .trim_end_matches(".x")
                .to_string(),
        };
        let rotation = rotations.iter().find(|(v, _)| *v == w).map(|(_, r)| *r);
        let turns = rotation.is_some();
        let moving = scene.wall_translations().into_iter().find(|(v, _)| *v == w);
        let vibrates = moving.is_some();
        let motion = match (turns, vibrates, bottom) {
            (true, true, _) => format!(
                "; turns and {}",
                moving.map_or(String::new(), |(_, m)| m.describe())
            ),
            (true, false, true) => "; turns".to_string(),
            (true, false, false) => match rotation {
                Some(r) if std::ptr::eq(r, &scene.rotation) => "; turns with the bottom".into(),
                Some(r) => {
                    let a = r.unit_axis();
                    let at = wall.pose.map_or(glam::DVec3::ZERO, |p| p.point());
                    format!(
                        "; turns at {} Hz{} about the line through {:?} m along {:?}",
                        r.frequency,
                        if r.during_fill {
                            " (also during the fill)"
                        } else {
                            " (from the opening)"
                        },
                        at.to_array(),
                        wall.pose.map_or(a, |p| p.axis()).to_array()
                    )
                }
                None => unreachable!("a turning wall has a rotation"),
            },
            (false, true, _) => {
                format!("; {}", moving.map_or(String::new(), |(_, m)| m.describe()))
            }
            (false, false, _) => String::new(),
        };
        s.push_str(&format!("  {name}: {what}{motion}\n"));
    }
}

/// The derived constants (`derived:`).
fn describe_derived(s: &mut String, plan: &Plan, n: usize) {
    let t = plan.times;
    let c = &plan.config;
    s.push_str("derived:\n");
    s.push_str(&format!(
        "  impact velocity assumed: {:.3} m/s\n",
        c.impact_velocity
    ));
    let linear = plan.models.linear;
    s.push_str(&format!(
        "  {} contact time t_{}: {:.4e} s\n",
        if linear { "linear" } else { "Hertz" },
        if linear { "c" } else { "H" },
        t.contact
    ));
    s.push_str(&format!("  Rayleigh time t_R: {:.4e} s\n", t.rayleigh));
    s.push_str(&format!(
        "  dt = {:e} s; bound min(0.1 t_{}, 0.2 t_R) = {:.4e} s; steps per contact ≈ {:.1}\n",
        c.dt,
        if linear { "c" } else { "H" },
        t.dt_max,
        t.contact / c.dt
    ));
    let u = plan.units;
    s.push_str(&format!(
        "  fixed point (i64): positions 2^-{} m (±2048 m), forces 2^-{} N = {:.3e} N (at most \
         {:.3e} N a contact), torques 2^-{} N·m = {:.3e} N·m (at most {:.3e} N·m a contact); \
         momenta sized for {} × the impact velocity\n",
        silodem_core::fixed::POS_BITS,
        u.force_bits,
        u.force_unit(),
        u.force_limit(),
        u.torque_bits,
        u.torque_unit(),
        u.torque_limit(),
        silodem_core::fixed::VELOCITY_HEADROOM,
    ));
    s.push_str(&format!("  Verlet skin: {:.4e} m\n", plan.skin));
    let per_particle = plan.bytes_per_particle();
    s.push_str(&format!(
        "  memory for kernel state: ≈ {:.1} MiB ({per_particle} B a particle: the real sizes of \
         its arrays and of {} candidate-pair slots)\n",
        (n * per_particle) as f64 / 1048576.0,
        silodem_core::plan::PAIRS_PER_PARTICLE
    ));
}

/// The `coarse-graining:` line of a `[cg]` table.
fn describe_cg(s: &mut String, scene: &Scene, spec: &crate::cg::CgSpec) {
    match scene.cg_sampler(spec) {
        Ok(cg) => {
            let g = &cg.main;
            s.push_str(&format!(
                    "coarse-graining: {} kernel, w = {:.4e} m (cut-off {:.4e} m), {} grid {:?} nodes, \
                     a sample every {} s from {} s after the opening{}; contact forces recorded: {}\n",
                    spec.kernel.name(),
                    cg.width,
                    crate::cg::Kernel::cutoff(&cg.kernel),
                    g.geometry.name(),
                    [g.n[0], g.n[1], g.n[2]],
                    spec.interval,
                    cg.start,
                    if spec.flowing_only {
                        ", flowing intervals only"
                    } else {
                        ""
                    },
                    if spec.contact_stress {
                        "at sample steps only (contact stress)"
                    } else {
                        "no"
                    }
                ));
        }
        Err(e) => s.push_str(&format!("coarse-graining: {e}\n")),
    }
}
