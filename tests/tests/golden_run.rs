//! Golden run: the tiny preset through the whole runner (fill, opening, discharge,
//! removal, M(t), checkpoint) for a fixed number of steps must end with the committed
//! state hash and the committed bytes of the runner state saved in its checkpoint.
//!
//! The kernel's golden scenes (`golden.rs`) pin the physics; this pins what the runner
//! adds around it, so a reorganisation of `std-runner` that changes no bits passes and
//! one that reorders an after-step stage, or renames a saved field, fails. The run's
//! wall-clock time is the only nondeterministic field of the runner state; it is masked.
//!
//! After a deliberate change, re-bless with the values the failing assertion prints.

use silodem::run::{plan_scene, Run, RunOptions};
use silodem::scene::{Scene, TINY_SCENE};
use silodem_core::World;

/// Steps: past the opening (the tiny bed settles within 0.6 s) and into the discharge.
const STEPS: u64 = 20_000;
/// `Summary::state_hash` after [`STEPS`].
const STATE_HASH: &str = "a8f566aad02c4ee7";
/// FNV-1a of the runner state in `checkpoint.bin` (JSON, wall time masked).
const RUNNER_STATE_FNV1A: u64 = 0x5772_b5c1_c4b0_be0f;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The runner state with the value of `"wall_time_s"` replaced by `0`.
fn mask_wall_time(json: &str) -> String {
    let key = "\"wall_time_s\":";
    let start = json.find(key).expect("runner state has wall_time_s") + key.len();
    let len = json[start..]
        .find([',', '}'])
        .expect("a value follows wall_time_s");
    format!("{}0{}", &json[..start], &json[start + len..])
}

/// Run the tiny preset for [`STEPS`] on `domains` domains: (state hash, masked runner
/// state, discharged count).
fn golden_run(domains: usize) -> (String, String, u64) {
    let dir = std::env::temp_dir().join(format!(
        "silodem-golden-run-{}-{domains}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::parse(TINY_SCENE).unwrap();
    let mut run = Run::start(scene.clone(), TINY_SCENE, &dir).unwrap();
    run.set_domains(domains);
    let summary = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: Some(STEPS),
        })
        .unwrap();
    assert_eq!(summary.steps, STEPS);
    let bytes = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let plan = plan_scene(&scene, TINY_SCENE).unwrap();
    let (world, extra) = World::restore(plan, &bytes).unwrap();
    assert_eq!(format!("{:016x}", world.state_hash()), summary.state_hash);
    let state = mask_wall_time(std::str::from_utf8(&extra).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    (summary.state_hash, state, summary.discharged_count)
}

/// Assert the golden values, printing what differs (and the start of the state).
fn assert_golden(domains: usize) {
    let (hash, state, discharged) = golden_run(domains);
    assert!(discharged > 0, "the golden run must reach the discharge");
    let fnv = fnv1a(state.as_bytes());
    assert!(
        hash == STATE_HASH && fnv == RUNNER_STATE_FNV1A,
        "golden run on {domains} domain(s) differs: state hash {hash} (want {STATE_HASH}), \
         runner state FNV-1a {fnv:#018x} (want {RUNNER_STATE_FNV1A:#018x})\nrunner state \
         begins: {}",
        &state[..state.len().min(400)]
    );
}

#[test]
fn tiny_preset_through_the_runner_reproduces_its_golden_state_and_runner_bytes() {
    assert_golden(1);
}

#[test]
fn the_golden_run_gives_the_same_bytes_on_two_domains() {
    assert_golden(2);
}
