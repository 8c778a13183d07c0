//! `[vibration]` in a scene, and a wall's own `vibration` or `translation`: the bottom plate (with its orifice and plug) vibrates from
//! the opening, or from t = 0 with `during_fill`, without changing the fill; the
//! vibrated run differs from the static one, ends with the same bits on 1, 2 and 3
//! domains and when stopped and resumed mid-discharge; a bad vibration is refused naming
//! its field, value, range and line with exit status 2; the committed example runs.

use common::{advance, domains_and_resume_keep_the_bits};
use silodem::run::Run;
use silodem::scene::{Scene, TINY_SCENE};
use silodem_core::Translation;
use std::path::Path;

mod common;

/// The tiny preset with a vertical vibration of 1 mm at 20 Hz (Γ = 1.6) from the
/// opening, the bottom turning at 1 Hz, a 0.3 s discharge.
fn vibrated() -> Scene {
    let mut s = Scene::parse(TINY_SCENE).unwrap();
    s.vibration.amplitude = 1e-3;
    s.vibration.frequency = 20.0;
    s.rotation.frequency = 1.0;
    s.discharge.duration = 0.3;
    s.output.plots = false;
    s
}

fn start(scene: &Scene, dir: &Path) -> Run {
    let text = scene.to_toml();
    let _ = std::fs::remove_dir_all(dir);
    Run::start(Scene::parse(&text).unwrap(), &text, dir).unwrap()
}

#[test]
fn the_bottom_vibrates_from_the_opening_or_from_the_start_and_the_fill_does_not_see_it() {
    let mut scene = vibrated();
    let config = scene.config().unwrap();
    assert_eq!(config.walls[1].translation, None, "the opening starts it");
    assert_eq!(scene.fill_scene().vibration, Default::default());
    scene.vibration.during_fill = true;
    scene.vibration.direction = [0.0, 3.0, 4.0];
    scene.vibration.duration = Some(0.5);
    let config = scene.config().unwrap();
    let Some(Translation::Vibration {
        amplitude,
        frequency,
        direction,
        start,
        stop,
    }) = config.walls[1].translation
    else {
        panic!("{:?}", config.walls[1].translation)
    };
    assert_eq!(
        (amplitude, frequency, direction, start, stop),
        (1e-3, 20.0, [0.0, 0.6, 0.8], 0.0, 0.5)
    );
    assert_eq!(scene.fill_scene().vibration, scene.vibration);
    // The cylinder does not move.
    assert_eq!(config.walls[0].translation, None);
}

#[test]
fn a_vibrated_run_is_the_same_on_domains_and_when_resumed_and_differs_from_a_static_one() {
    let scene = vibrated();
    let dir = common::scratch("vibration", "runs");
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    let saved = std::fs::read_to_string(dir.join("whole/scene.toml")).unwrap();
    assert!(saved.contains("[vibration]"), "{saved}");
    // Without the vibration the same fill discharges differently.
    let mut still = scene.clone();
    still.vibration = Default::default();
    let s = advance(start(&still, &dir.join("still")), None);
    assert_ne!(s.state_hash, whole.state_hash);
    for domains in [2, 3] {
        let mut run = start(&scene, &dir.join(format!("d{domains}")));
        run.set_domains(domains);
        let d = advance(run, None);
        assert_eq!(
            (&d.state_hash, &d.run_hash, d.discharged_count),
            (&whole.state_hash, &whole.run_hash, whole.discharged_count),
            "{domains} domains"
        );
    }
    // Stopped mid-discharge (the plate is somewhere in its stroke), then resumed.
    let part_dir = dir.join("part");
    let part = advance(start(&scene, &part_dir), Some(whole.steps - 2_500));
    assert!(!part.finished);
    let done = advance(Run::resume(&part_dir).unwrap(), None);
    assert_eq!(
        (&done.state_hash, &done.run_hash, done.discharged_count),
        (&whole.state_hash, &whole.run_hash, whole.discharged_count),
        "resumed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Run the tiny scene with `[vibration]` given by `table`; the status and stderr, and the
/// line of the field `key` in the file.
fn refused(name: &str, table: &str, key: &str) -> (Option<i32>, String, usize) {
    let dir = common::scratch("vibration", name);
    let scene = common::tiny_scene(
        &dir,
        &[("[particles]", &format!("[vibration]\n{table}\n[particles]"))],
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    let table = text.lines().position(|l| l == "[vibration]").unwrap();
    let line = text
        .lines()
        .enumerate()
        .skip(table)
        .find(|(_, l)| l.starts_with(&format!("{key} =")))
        .unwrap()
        .0
        + 1;
    let (code, err) = common::run_refused(&scene, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    (code, err, line)
}

#[test]
fn a_bad_vibration_is_refused_with_its_field_value_range_and_line() {
    // A stroke that reaches the removal depth (the tiny scene's is 1 cm).
    let (code, err, line) = refused("deep", "amplitude = 0.012\nfrequency = 5.0\n", "amplitude");
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("vibration.amplitude = 0.012")
            && err.contains("below discharge.removal_depth = 0.01 m"),
        "{err}"
    );
    let (code, err, line) = refused("slow", "amplitude = 0.001\nfrequency = 0.0\n", "frequency");
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("vibration.frequency = 0")
            && err.contains("0 < f <= 1000 Hz"),
        "{err}"
    );
    let (code, err, line) = refused(
        "flat",
        "amplitude = 0.001\nfrequency = 10.0\ndirection = [0.0, 0.0, 0.0]\n",
        "direction",
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: ")) && err.contains("vibration.direction"),
        "{err}"
    );
}

#[test]
fn the_vibrated_example_runs_and_its_saved_scene_keeps_the_vibration() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/vibrated.toml");
    let dir = common::scratch("vibration", "example");
    let out = dir.join("out");
    common::run_steps(&path, &out, 4000);
    let saved = Scene::parse(&std::fs::read_to_string(out.join("scene.toml")).unwrap()).unwrap();
    assert_eq!(
        (saved.vibration.amplitude, saved.vibration.frequency),
        (5e-4, 30.0)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tiny preset with one `[[cones]]` table, `cone` (its geometry) and `motion` (its
/// motion fields), the bottom at rest, a 0.3 s discharge.
fn tiny_with_cone(cone: &str, motion: &str) -> Scene {
    let mut s = Scene::parse(&TINY_SCENE.replace(
        "[particles]",
        &format!("[[cones]]\n{cone}\n{motion}\n\n[particles]"),
    ))
    .unwrap();
    s.discharge.duration = 0.3;
    s.output.plots = false;
    s
}

/// The tiny preset with a 45° hopper cone (from the orifice's rim at the plate to the
/// cylinder) vibrating horizontally by 0.5 mm at 30 Hz from the opening (`vibration` in
/// its `[[cones]]` table), the bottom at rest, a 0.3 s discharge.
fn shaken_hopper(vibration: &str) -> Scene {
    tiny_with_cone(
        "bottom_height = 0.0\nbottom_radius = 0.0174\ntop_height = 0.0126\ntop_radius = 0.03",
        vibration,
    )
}

const SHAKE: &str =
    "vibration = { amplitude = 0.0005, frequency = 30.0, direction = [1.0, 0.0, 0.0] }";

#[test]
fn a_walls_own_vibration_moves_it_from_the_opening_alike_on_domains_and_resumed() {
    let scene = shaken_hopper(SHAKE);
    let text = scene.to_toml();
    let config = scene.compile_checked(&text).unwrap();
    // During the fill the hopper stays; the plan says it vibrates, and the fill scene
    // (whose bed the vibrated and the still hopper share) has no vibration.
    assert!(config.walls[2].translation.is_none());
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    let described = silodem::run::describe_plan(&scene, &plan);
    assert!(
        described.contains("(walls move of their own)")
            && described.contains("wall translation: yes")
            && described.contains("° from the axis); vibrates\n"),
        "{described}"
    );
    let still = shaken_hopper("");
    assert_eq!(scene.fill_scene(), still.fill_scene());
    let dir = common::scratch("vibration", "hopper");
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    let s = advance(start(&still, &dir.join("still")), None);
    assert_ne!(
        s.state_hash, whole.state_hash,
        "the hopper's shake reaches the bed"
    );
    let file = dir.join("scene.toml");
    std::fs::write(&file, scene.to_toml()).unwrap();
    domains_and_resume_keep_the_bits(&file, &dir, &whole, &[2], whole.steps - 2_500);
    // A vibration during the fill is the wall's translation from t = 0.
    let early = shaken_hopper(&SHAKE.replace(" }", ", during_fill = true }"));
    let config = early.compile_checked(&early.to_toml()).unwrap();
    assert!(matches!(
        config.walls[2].translation,
        Some(Translation::Vibration { start, .. }) if start == 0.0
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_walls_bad_vibration_is_refused_with_its_field_value_range_and_line() {
    let dir = common::scratch("vibration", "hopper-bad");
    let scene = common::tiny_scene(
        &dir,
        &[(
            "[particles]",
            "[[cones]]\nbottom_height = 0.0\nbottom_radius = 0.0174\ntop_height = 0.0126\ntop_radius = 0.03\nvibration = { amplitude = 0.001, frequency = 0.0 }\n\n[particles]",
        )],
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("vibration ="))
        .unwrap()
        + 1;
    let (code, err) = common::run_refused(&scene, &dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("cones[0].vibration.frequency = 0")
            && err.contains("0 < f <= 1000 Hz"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tiny preset with a conical roof over its orifice (12 mm radius at 15 mm, apex at
/// 25 mm) and `motion` in its `[[cones]]` table, a 0.3 s discharge.
fn tiny_with_roof(motion: &str) -> Scene {
    tiny_with_cone(
        "bottom_height = 0.015\nbottom_radius = 0.012\ntop_height = 0.025\ntop_radius = 0.0",
        motion,
    )
}

#[test]
fn a_wall_drawn_at_a_constant_velocity_moves_from_the_opening_alike_on_domains_and_resumed() {
    // The roof lifted by 8 mm in 0.1 s from the opening, then left there.
    let lift = "translation = { velocity = [0.0, 0.0, 0.08], duration = 0.1 }";
    let scene = tiny_with_roof(lift);
    let text = scene.to_toml();
    let config = scene.compile_checked(&text).unwrap();
    assert!(
        config.walls[2].translation.is_none(),
        "still during the fill"
    );
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    let described = silodem::run::describe_plan(&scene, &plan);
    assert!(
        described.contains("; moves at [0.0, 0.0, 0.08] m/s\n")
            && described.contains("(walls move of their own)"),
        "{described}"
    );
    let still = tiny_with_roof("");
    assert_eq!(scene.fill_scene(), still.fill_scene());
    let dir = common::scratch("vibration", "lift");
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    let s = advance(start(&still, &dir.join("still")), None);
    assert_ne!(s.state_hash, whole.state_hash, "the lift reaches the bed");
    // 2 domains, and stopped 5 000 steps (0.25 s) before the end, then resumed.
    let file = dir.join("scene.toml");
    std::fs::write(&file, scene.to_toml()).unwrap();
    domains_and_resume_keep_the_bits(&file, &dir, &whole, &[2], whole.steps - 5_000);
    // One translation a wall: not a vibration and a velocity at once.
    let both = tiny_with_roof(&format!("{lift}\n{SHAKE}"));
    let e = both.compile_checked(&both.to_toml()).unwrap_err();
    assert!(
        e.message.contains("cones[0].translation") && e.message.contains("one translation"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
