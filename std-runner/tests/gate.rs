//! A wall taken out after the opening (`remove_after`): the tiny preset with a gate, a
//! plane 3 mm under the bottom plate, that holds what falls through the orifice for 0.2 s
//! after the opening and is then removed. Nothing leaves before, the discharge follows;
//! 2 and 3 domains and a run resumed between the opening and the removal give the serial
//! bits; a negative `remove_after` is refused with its field, value, range and line.

mod common;

use common::{advance, domains_and_resume_keep_the_bits, run_refused, start, tiny_scene};
use std::path::Path;

/// The gate after the opening: `remove_after` (a TOML value).
fn gated(dir: &Path, remove_after: &str) -> std::path::PathBuf {
    tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.8"),
            (
                "[particles]",
                &format!(
                    "[[planes]]\npoint = [0.0, 0.0, -0.003]\nnormal = [0.0, 0.0, 1.0]\n\
                     remove_after = {remove_after}\n\n[particles]"
                ),
            ),
        ],
    )
}

#[test]
fn a_gate_holds_the_outflow_until_its_removal_and_runs_alike_everywhere() {
    let dir = common::scratch("gate", "runs");
    let scene = gated(&dir, "0.2");
    let whole = advance(start(&scene, &dir.join("serial")), None);
    assert!(whole.finished);
    assert!(
        whole.discharged_count > 50,
        "{} out",
        whole.discharged_count
    );
    // M(t) is zero until 0.2 s after the opening, and grows after.
    let csv = std::fs::read_to_string(dir.join("serial/discharge.csv")).unwrap();
    let rows: Vec<(f64, u64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[1].parse().unwrap(), c[3].parse().unwrap())
        })
        .collect();
    let before: u64 = rows
        .iter()
        .filter(|r| r.0 < 0.2)
        .map(|r| r.1)
        .max()
        .unwrap();
    assert_eq!(before, 0, "nothing passes the gate");
    let after = rows
        .iter()
        .filter(|r| r.0 > 0.35)
        .map(|r| r.1)
        .min()
        .unwrap();
    assert!(after > 10, "{after} out 0.35 s after the opening");
    // Without the gate's removal nothing ever leaves.
    let shut = dir.join("shut");
    std::fs::create_dir_all(&shut).unwrap();
    let closed = advance(start(&gated(&shut, "10.0"), &dir.join("closed")), None);
    assert_eq!(closed.discharged_count, 0);
    // Domains and a resume between the opening and the removal.
    let opened = whole.fill.unwrap().opening_time_s;
    let stop = ((opened + 0.1) / whole.dt) as u64;
    let p = domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2, 3], stop);
    assert!(p.fill.is_some(), "stopped after the opening");
}

#[test]
fn a_negative_removal_time_is_refused_with_its_field_value_range_and_line() {
    let dir = common::scratch("gate", "refused");
    let scene = gated(&dir, "-0.5");
    let (code, err) = run_refused(&scene, &dir);
    assert_eq!(code, Some(2), "{err}");
    let text = std::fs::read_to_string(&scene).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("remove_after"))
        .unwrap()
        + 1;
    for part in [
        "planes[0].remove_after",
        "-0.5",
        ">= 0 s after the opening",
        &format!("line {line}"),
    ] {
        assert!(err.contains(part), "{part}: {err}");
    }
}
