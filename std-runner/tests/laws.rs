//! `contact.normal`, `contact.tangential`, `contact.rolling` and `contact.cohesion`: scenes
//! that choose the linear spring–dashpot, a tangential spring, rolling resistance or
//! cohesion. The tiny silo under each fills, settles and discharges; `silodem
//! plan` names the law (and the linear law's contact time); 2 domains and a resume give the
//! serial bits; the kernel's bytes a particle are the Hertz scene's; each run differs from
//! the plain Hertz run of the same scene (the model is really used), and a law that cannot
//! be is refused naming the field, the value, the
//! range and the line, exit status 2.

use common::{advance, domains_and_resume_keep_the_bits, refused_at, start};
use silodem::run::Summary;
use silodem::scene::Scene;

mod common;

/// The tiny silo (0.4 s of discharge) under the contact normal table `normal`.
fn tiny_under(dir: &std::path::Path, normal: &str) -> std::path::PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.4"),
            ("friction = 0.5\n", &format!("friction = 0.5\n{normal}\n")),
        ],
    )
}

/// The plan of `scene`, and that its kernel state takes the bytes a particle of the plain
/// Hertz scene takes (neither the linear law, CDT nor SJKR keeps a history of its own).
fn plan_with_hertz_bytes(scene: &std::path::Path, dir: &std::path::Path) -> silodem_core::Plan {
    let load = |s: &std::path::Path| {
        let (parsed, text) = Scene::load(s.to_str().unwrap()).unwrap();
        silodem::run::plan_scene(&parsed, &text).unwrap()
    };
    let plan = load(scene);
    let hertz_dir = dir.join("hertz-plan");
    std::fs::create_dir_all(&hertz_dir).unwrap();
    let hertz = load(&tiny_under(&hertz_dir, ""));
    assert_eq!(plan.bytes_per_particle(), hertz.bytes_per_particle());
    plan
}

/// The run of `scene` (in `dir`) discharges, and 2 domains and a resume give its bits;
/// its summary.
fn discharges_and_keeps_the_bits(scene: &std::path::Path, dir: &std::path::Path) -> Summary {
    let whole = advance(start(scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    domains_and_resume_keep_the_bits(scene, dir, &whole, &[2], whole.steps - 2_000);
    whole
}

/// [`discharges_and_keeps_the_bits`], and the plain Hertz run of the tiny silo ends in
/// another state. `dir` is removed.
fn discharges_keeps_the_bits_and_is_not_hertz(scene: &std::path::Path, dir: &std::path::Path) {
    let whole = discharges_and_keeps_the_bits(scene, dir);
    let hertz_dir = dir.join("hertz");
    std::fs::create_dir_all(&hertz_dir).unwrap();
    let hertz = tiny_under(&hertz_dir, "");
    let hertz = advance(start(&hertz, &hertz_dir.join("run")), None);
    assert_ne!(hertz.state_hash, whole.state_hash);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_silo_under_the_linear_law_discharges_and_keeps_the_bits() {
    let dir = common::scratch("laws", "hooke");
    let scene = tiny_under(
        &dir,
        "normal = { model = \"hooke\", stiffness = 2000.0, tangential_ratio = 0.25 }",
    );
    let plan = plan_with_hertz_bytes(&scene, &dir);
    let (parsed, _) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert!(plan.models.linear);
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("linear (Hooke), k_n = 2e3 N/m for every pair and wall, k_t = 0.25 k_n"),
        "{described}"
    );
    // π √(m_r/k)/√(1 − β²) of two 5.8 mm spheres of 2655 kg/m³ at e_n = 0.9.
    let m = 2655.0 * std::f64::consts::PI / 6.0 * 0.0058 * 0.0058 * 0.0058;
    let beta = silodem_core::contact::damping_beta(0.9);
    let t_c = std::f64::consts::PI * (0.5 * m / 2000.0).sqrt() / (1.0 - beta * beta).sqrt();
    assert!(
        (plan.times.contact / t_c - 1.0).abs() < 1e-12,
        "{} {t_c}",
        plan.times.contact
    );
    discharges_keeps_the_bits_and_is_not_hertz(&scene, &dir);
}

#[test]
fn a_silo_with_a_linear_tangential_spring_under_hertz_discharges_and_keeps_the_bits() {
    let dir = common::scratch("laws", "hertz-linear");
    let scene = tiny_under(
        &dir,
        "tangential = { model = \"linear\", stiffness = 500.0 }",
    );
    let plan = plan_with_hertz_bytes(&scene, &dir);
    let (parsed, _) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert!(plan.models.crossed && !plan.models.linear && plan.models.tangential);
    assert!(plan.laws.iter().all(|l| l.tangential_stiffness == 500.0));
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("Hertz, k_n = 4/3 Y √(R_e δ) (a linear k_t = 5e2 N/m"),
        "{described}"
    );
    discharges_keeps_the_bits_and_is_not_hertz(&scene, &dir);
}

#[test]
fn a_silo_under_hooke_with_mindlins_tangential_spring_discharges_and_keeps_the_bits() {
    let dir = common::scratch("laws", "hooke-mindlin");
    let scene = tiny_under(
        &dir,
        "normal = { model = \"hooke\", stiffness = 2000.0 }\ntangential = { model = \"mindlin\" }",
    );
    let plan = plan_with_hertz_bytes(&scene, &dir);
    let (parsed, _) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert!(plan.models.crossed && plan.models.linear);
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("k_n = 2e3 N/m for every pair and wall (Mindlin's k_t = 8 G √(R_e δ)"),
        "{described}"
    );
    // Not the linear law's own tangential spring either.
    let hooke_dir = dir.join("hooke");
    std::fs::create_dir_all(&hooke_dir).unwrap();
    let hooke = tiny_under(
        &hooke_dir,
        "normal = { model = \"hooke\", stiffness = 2000.0 }",
    );
    let hooke = advance(start(&hooke, &hooke_dir.join("run")), None);
    let whole = discharges_and_keeps_the_bits(&scene, &dir);
    assert_ne!(hooke.state_hash, whole.state_hash);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mindlins_spring_named_under_hertz_is_the_seed_law_and_its_bits() {
    // `tangential = { model = "mindlin" }` under Hertz is Hertz's own spring: the same
    // compiled passes, fingerprint and bits as the scene without the line.
    let dir = common::scratch("laws", "hertz-mindlin");
    let named = tiny_under(&dir, "tangential = { model = \"mindlin\" }");
    let plain_dir = dir.join("plain");
    std::fs::create_dir_all(&plain_dir).unwrap();
    let plain = tiny_under(&plain_dir, "");
    let (parsed, text) = Scene::load(named.to_str().unwrap()).unwrap();
    let plan = silodem::run::plan_scene(&parsed, &text).unwrap();
    assert!(!plan.models.crossed);
    let named = advance(start(&named, &dir.join("run")), None);
    let plain = advance(start(&plain, &plain_dir.join("run")), None);
    assert_eq!(named.state_hash, plain.state_hash);
    assert_eq!(named.discharged_count, plain.discharged_count);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_silo_with_rolling_resistance_discharges_and_keeps_the_bits() {
    let dir = common::scratch("laws", "cdt");
    let scene = tiny_under(&dir, "rolling = { model = \"cdt\", friction = 0.3 }");
    let plan = plan_with_hertz_bytes(&scene, &dir);
    let (parsed, _) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert!(plan.models.rolling && !plan.models.linear);
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("rolling resistance: constant directional torque (CDT), μ_r = 0.3"),
        "{described}"
    );
    discharges_keeps_the_bits_and_is_not_hertz(&scene, &dir);
}

#[test]
fn a_silo_with_a_rolling_spring_discharges_keeps_the_bits_and_its_history() {
    let dir = common::scratch("laws", "epsd2");
    let scene = tiny_under(&dir, "rolling = { model = \"epsd2\", friction = 0.3 }");
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    let plan = silodem::run::plan_scene(&parsed, &text).unwrap();
    assert!(plan.models.rolling && plan.models.rolling_history && plan.models.tangential);
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("rolling resistance: elastic–plastic spring (EPSD2), μ_r = 0.3"),
        "{described}"
    );
    // The torque is kept per contact: 24 bytes a candidate pair more than CDT's scene.
    let cdt_dir = dir.join("cdt-plan");
    std::fs::create_dir_all(&cdt_dir).unwrap();
    let cdt = plan_with_hertz_bytes(
        &tiny_under(&cdt_dir, "rolling = { model = \"cdt\", friction = 0.3 }"),
        &cdt_dir,
    );
    assert_eq!(
        plan.bytes_per_particle(),
        cdt.bytes_per_particle() + (24.0 * silodem_core::plan::PAIRS_PER_PARTICLE) as usize
    );
    // 2 domains and a resume keep the bits (the torques travel and are checkpointed), and
    // the run is neither Hertz's nor CDT's.
    let whole = discharges_and_keeps_the_bits(&scene, &dir);
    let cdt_run = advance(
        start(
            &tiny_under(&cdt_dir, "rolling = { model = \"cdt\", friction = 0.3 }"),
            &cdt_dir.join("run"),
        ),
        None,
    );
    let hertz_dir = dir.join("hertz");
    std::fs::create_dir_all(&hertz_dir).unwrap();
    let hertz = advance(
        start(&tiny_under(&hertz_dir, ""), &hertz_dir.join("run")),
        None,
    );
    assert_ne!(cdt_run.state_hash, whole.state_hash);
    assert_ne!(hertz.state_hash, whole.state_hash);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_silo_with_cohesion_discharges_and_keeps_the_bits() {
    let dir = common::scratch("laws", "sjkr");
    // Bond number F_pull-off / m g ≈ 0.1 between two of the tiny scene's soft spheres.
    let scene = tiny_under(
        &dir,
        "cohesion = { model = \"sjkr\", energy_density = 4e4 }",
    );
    let plan = plan_with_hertz_bytes(&scene, &dir);
    let (parsed, _) = Scene::load(scene.to_str().unwrap()).unwrap();
    assert!(plan.models.cohesion && !plan.models.rolling && !plan.models.linear);
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("cohesion: simplified JKR (SJKR), k_c = 4e4 J/m³"),
        "{described}"
    );
    discharges_keeps_the_bits_and_is_not_hertz(&scene, &dir);
}

#[test]
fn a_bed_that_cohesion_holds_over_the_orifice_is_a_clog() {
    // The tiny silo's 6 d orifice passes everything without cohesion (tests above); at
    // k_c = 2e5 J/m³ two spheres hold with about 15 times a sphere's weight, a sphere and
    // a wall with 60 times: the bed hangs, and the run ends as a clog, not an error.
    let dir = common::scratch("laws", "sjkr-hangs");
    let scene = common::tiny_scene(
        &dir,
        &[(
            "friction = 0.5\n",
            "friction = 0.5\ncohesion = { model = \"sjkr\", energy_density = 2e5 }\n",
        )],
    );
    let summary = advance(start(&scene, &dir.join("run")), None);
    assert!(summary.finished, "{summary:?}");
    assert!(summary.clogged, "{summary:?}");
    assert_eq!(
        summary.end_reason.as_deref(),
        Some("clogged"),
        "{summary:?}"
    );
    assert!(summary.discharged_count < 36, "{summary:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tiny silo with two materials, its spheres glass (0) and its walls steel (1), mixed,
/// with `slots` (the rolling and cohesion tables) in `[contact]`.
fn two_materials(dir: &std::path::Path, slots: &str) -> std::path::PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.4"),
            (
                "[contact]\nmodel = \"effective\"\nyoungs_modulus = 3e6\nshear_modulus = 1e5\nrestitution = 0.9\nfriction = 0.5\n",
                &format!(
                    "[[materials]]\nname = \"steel\"\ndensity = 7800.0\nyoungs_modulus = 3e6\npoisson_ratio = 0.3\n\n\
                     [contact]\nmodel = \"mixed\"\nrestitution = [[0.9, 0.8], [0.8, 0.9]]\n\
                     friction = [[0.5, 0.4], [0.4, 0.5]]\n{slots}\n"
                ),
            ),
            ("orifice_diameter = 0.0348", "orifice_diameter = 0.0348\nwall_material = 1"),
        ],
    )
}

#[test]
fn per_material_pair_tables_give_each_pair_and_wall_its_own_values() {
    let dir = common::scratch("laws", "tables");
    let scene = two_materials(
        &dir,
        "rolling = { model = \"cdt\", friction = [[0.3, 0.1], [0.1, 0.0]] }\n\
         cohesion = { model = \"sjkr\", energy_density = [[4e4, 1e4], [1e4, 0.0]] }",
    );
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    let plan = silodem::run::plan_scene(&parsed, &text).unwrap();
    assert!(plan.models.rolling && plan.models.cohesion);
    // Sphere–sphere (glass–glass) takes [0][0]; sphere–wall (glass–steel) [0][1].
    let n = plan.material_count();
    assert_eq!(n, 2);
    let pair = plan.laws[0];
    assert_eq!((pair.rolling_friction, pair.cohesion), (0.3, 4e4));
    for w in 0..plan.config.walls.len() {
        let wall = plan.wall_laws[w * n];
        assert_eq!(
            (wall.rolling_friction, wall.cohesion),
            (0.1, 1e4),
            "wall {w}"
        );
    }
    let described = silodem::run::describe_plan(&parsed, &plan);
    assert!(
        described.contains("μ_r = per material pair [0.3, 0.1], [0.1, 0.0]"),
        "{described}"
    );
    assert!(
        described.contains("k_c = per material pair [40000.0, 10000.0], [10000.0, 0.0] J/m³"),
        "{described}"
    );
    // It discharges, with the serial bits in 2 domains and after a resume.
    discharges_and_keeps_the_bits(&scene, &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pair_tables_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("laws", "tables-refused");
    for (slots, at, wants) in [
        (
            "rolling = { model = \"cdt\", friction = [[0.3, 0.1], [0.2, 0.0]] }",
            "rolling =",
            &[
                "contact.rolling.friction[0][1] = 0.1",
                "equal to contact.rolling.friction[1][0] = 0.2",
            ][..],
        ),
        (
            "cohesion = { model = \"sjkr\", energy_density = [[4e4]] }",
            "cohesion =",
            &[
                "contact.cohesion.energy_density = a 1-row table",
                "a 2×2 table (one row and column per material)",
            ][..],
        ),
        (
            "rolling = { model = \"cdt\", friction = [[0.3, 1.5], [1.5, 0.0]] }",
            "rolling =",
            &["contact.rolling.friction[0][1] = 1.5", "0 <= μ_r <= 1"][..],
        ),
        (
            "cohesion = { model = \"sjkr\", energy_density = [[4e4, -1.0], [-1.0, 0.0]] }",
            "cohesion =",
            &[
                "contact.cohesion.energy_density[0][1] = -1e0 J/m³",
                "a finite k_c >= 0 J/m³",
            ][..],
        ),
    ] {
        let scene = two_materials(&dir, slots);
        refused_at(&scene, &dir, at, wants);
    }
    // Under the effective model there are no materials to index.
    let scene = tiny_under(&dir, "rolling = { model = \"cdt\", friction = [[0.3]] }");
    refused_at(
        &scene,
        &dir,
        "rolling =",
        &[
            "contact.rolling.friction = a table",
            "one value under contact.model = \"effective\"",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn laws_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("laws", "refused");
    for (normal, wants) in [
        (
            "normal = { model = \"hooke\", stiffness = -5.0 }",
            &[
                "contact.normal.stiffness = -5e0 N/m",
                "a finite k_n > 0 N/m",
            ][..],
        ),
        (
            "normal = { model = \"hooke\", stiffness = 2000.0, tangential_ratio = 1.5 }",
            &["contact.normal.tangential_ratio = 1.5", "0 < k_t/k_n <= 1"][..],
        ),
        (
            "normal = { model = \"hooke\" }",
            &[
                "contact.normal.stiffness = absent",
                "required for model = \"hooke\"",
            ][..],
        ),
        (
            "normal = { model = \"hertz\", stiffness = 2000.0 }",
            &[
                "contact.normal.stiffness = set",
                "absent for model = \"hertz\"",
            ][..],
        ),
        (
            "rolling = { model = \"cdt\", friction = -0.1 }",
            &["contact.rolling.friction = -0.1", "0 <= μ_r <= 1"][..],
        ),
        (
            "rolling = { model = \"cdt\" }",
            &[
                "contact.rolling.friction = absent",
                "required for model = \"cdt\"",
            ][..],
        ),
        (
            "rolling = { model = \"epsd2\", friction = 1.5 }",
            &["contact.rolling.friction = 1.5", "0 <= μ_r <= 1"][..],
        ),
        (
            "rolling = { model = \"epsd2\" }",
            &[
                "contact.rolling.friction = absent",
                "required for model = \"epsd2\"",
            ][..],
        ),
        (
            "rolling = { model = \"none\", friction = 0.1 }",
            &[
                "contact.rolling.friction = set",
                "absent for model = \"none\"",
            ][..],
        ),
        (
            "cohesion = { model = \"sjkr\", energy_density = -1.0 }",
            &[
                "contact.cohesion.energy_density = -1e0 J/m³",
                "a finite k_c >= 0 J/m³",
            ][..],
        ),
        (
            "cohesion = { model = \"sjkr\" }",
            &[
                "contact.cohesion.energy_density = absent",
                "required for model = \"sjkr\"",
            ][..],
        ),
        (
            "cohesion = { model = \"none\", energy_density = 1e4 }",
            &[
                "contact.cohesion.energy_density = set",
                "absent for model = \"none\"",
            ][..],
        ),
        (
            // Strong enough that a contact held at its cohesive rest overlap (the whole
            // radius: the attraction wins up to it) oscillates faster than 10 steps a half
            // period at dt = 5e-5 s.
            "cohesion = { model = \"sjkr\", energy_density = 1e6 }",
            &["dt = 5e-5 s", "0.1 t_SJKR"][..],
        ),
        (
            // Stiff enough that 10 steps no longer fit in a contact at dt = 5e-5 s.
            "normal = { model = \"hooke\", stiffness = 2e5 }",
            &["dt = 5e-5 s", "0.1 t_Hooke"][..],
        ),
        (
            "tangential = { model = \"linear\" }",
            &[
                "contact.tangential.stiffness = absent",
                "required for model = \"linear\"",
            ][..],
        ),
        (
            "tangential = { model = \"linear\", stiffness = -1.0 }",
            &["contact.tangential.stiffness = -1e0 N/m", "a finite k_t > 0 N/m"][..],
        ),
        (
            "tangential = { model = \"mindlin\", stiffness = 500.0 }",
            &[
                "contact.tangential.stiffness = set",
                "absent for model = \"mindlin\"",
            ][..],
        ),
        (
            "normal = { model = \"hooke\", stiffness = 2000.0, tangential_ratio = 0.25 }\ntangential = { model = \"mindlin\" }",
            &[
                "contact.normal.tangential_ratio = set",
                "absent when contact.tangential is given",
            ][..],
        ),
        (
            // A linear k_t whose sticking half period π √(m_r/(3.5 k_t)) is shorter than
            // 10 steps of 5e-5 s (while Hertz's contact is not).
            "tangential = { model = \"linear\", stiffness = 4e4 }",
            &["dt = 5e-5 s", "0.1 t_tangential"][..],
        ),
        (
            // The same k_t under Hooke, where it is the native spring (ratio k_t/k_n = 20):
            // bounded as well.
            "normal = { model = \"hooke\", stiffness = 2000.0 }\ntangential = { model = \"linear\", stiffness = 4e4 }",
            &["dt = 5e-5 s", "0.1 t_tangential"][..],
        ),
    ] {
        let scene = tiny_under(&dir, normal);
        let at = if normal.contains("2e5") || normal.contains("1e6") || normal.contains("4e4") {
            "dt ="
        } else {
            normal.split_once(" =").unwrap().0
        };
        refused_at(&scene, &dir, at, wants);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
