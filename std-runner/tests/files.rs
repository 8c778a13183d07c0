//! What the `silodem` binary does with its files: the results are on disk before any
//! figure (a figure that cannot be written leaves no partial file, ends the run with its
//! `plot PATH: …` error, and `silodem resume` then recovers the same hashes); a scene's
//! relative paths are relative to the file that names them, from any current directory;
//! and a sweep's `results.csv` holds any grid value in one cell, its run folders named
//! in `[A-Za-z0-9._=-]`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_silodem");

mod common;

/// The output of `c`, which must succeed.
fn ok(c: &mut Command) -> Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// (finished, state hash, run hash) from a run folder's `summary.json`.
fn summary(dir: &Path) -> (bool, String, String) {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("no summary in {}: {e}", dir.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (
        v["finished"].as_bool().unwrap(),
        v["state_hash"].as_str().unwrap().to_string(),
        v["run_hash"].as_str().unwrap().to_string(),
    )
}

/// Every file below `dir`, as paths relative to it, sorted.
fn files_below(dir: &Path) -> Vec<String> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.push(p.strip_prefix(base).unwrap().display().to_string());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

#[test]
fn a_figure_that_cannot_be_written_costs_no_result_and_resume_recovers_the_run() {
    let dir = common::scratch("files", "plot");
    let scene = common::tiny_scene(&dir, &[("duration = 2.0", "duration = 0.3")]);
    // The same scene, once where it can draw its figures.
    let reference = dir.join("reference");
    ok(Command::new(BIN)
        .args(["run", "--quiet", "--out"])
        .arg(&reference)
        .arg(&scene));
    assert!(reference.join("plots").join("discharge.png").is_file());
    let (done, state, run) = summary(&reference);
    assert!(done);

    // A file where the figures' folder must be: no image can be written (for root too).
    let out = dir.join("blocked");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("plots"), "not a folder").unwrap();
    let failed = Command::new(BIN)
        .args(["run", "--quiet", "--out"])
        .arg(&out)
        .arg(&scene)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert!(!failed.status.success(), "{stderr}");
    let named = format!("error: plot {}", out.join("plots").display());
    assert!(
        stderr.contains(&named) && stderr.contains(".png: "),
        "{stderr}"
    );
    // The results are complete: the summary of the run done elsewhere, M(t) to the end.
    assert_eq!(summary(&out), (true, state.clone(), run.clone()));
    let keys = |d: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(d.join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v.as_object().unwrap().keys().cloned().collect()
    };
    assert_eq!(keys(&out), keys(&reference));
    assert_eq!(
        std::fs::read(out.join("discharge.csv")).unwrap(),
        std::fs::read(reference.join("discharge.csv")).unwrap()
    );
    // No partial file and no temporary anywhere.
    let left = files_below(&out);
    assert!(left.iter().all(|f| !f.contains(".tmp")), "{left:?}");
    assert_eq!(
        std::fs::read_to_string(out.join("plots")).unwrap(),
        "not a folder"
    );

    // The way cleared, resume draws the figures and ends with the same hashes.
    std::fs::remove_file(out.join("plots")).unwrap();
    ok(Command::new(BIN).args(["resume", "--quiet"]).arg(&out));
    assert_eq!(summary(&out), (true, state, run));
    let png = std::fs::read(out.join("plots").join("discharge.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A four-sphere scene with its bed in `bed.csv` beside it, written as `DIR/NAME`.
fn bed_scene(dir: &Path, name: &str, bed: &str, csv: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join(bed),
        format!(
            "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n{csv}\
             3,0.0029,0.0,0.0,0.003,0,0,0,0,0,0\n4,0.0029,0.0,0.008,0.03,0,0,-1,0,0,0\n"
        ),
    )
    .unwrap();
    let text = silodem::scene::TINY_SCENE
        .replacen("count = 360", &format!("csv = \"{bed}\""), 1)
        .replacen("max_time = 0.6", "max_time = 0.6\nopening_time = 0.05", 1)
        .replacen("duration = 2.0", "duration = 0.2", 1)
        .replacen("[output]", "[output]\nplots = false", 1);
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn relative_paths_in_a_scene_are_relative_to_the_file_that_names_them() {
    let dir = common::scratch("files", "relative");
    // study/sweep.toml over study/scenes/base.toml, whose bed.csv lies beside it, and a
    // grid value naming study/other.csv relative to the sweep file; the commands run
    // from an unrelated folder, every path given relative to it.
    let study = dir.join("study");
    bed_scene(
        &study.join("scenes"),
        "base.toml",
        "bed.csv",
        "1,0.0029,0.0,0.0,0.05,0,0,0,0,0,0\n",
    );
    std::fs::write(
        study.join("other.csv"),
        "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n7,0.0029,0.0,0.0,0.02,0,0,0,0,0,0\n",
    )
    .unwrap();
    std::fs::write(
        study.join("sweep.toml"),
        "name = \"relative\"\nbase = \"scenes/base.toml\"\nparallel = 1\n[grid]\nseed = [1]\n",
    )
    .unwrap();
    std::fs::write(
        study.join("beds.toml"),
        "name = \"beds\"\nbase = \"scenes/base.toml\"\nparallel = 1\n[grid]\n\"particles.csv\" = [\"other.csv\", \"scenes/bed.csv\"]\n",
    )
    .unwrap();
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let here = |args: &[&str]| {
        let mut c = Command::new(BIN);
        c.current_dir(&elsewhere).args(args);
        ok(&mut c)
    };

    // run, then resume (in a folder that holds its own copy of the bed).
    here(&[
        "run",
        "--quiet",
        "--out",
        "run",
        "../study/scenes/base.toml",
    ]);
    let (done, state, run_hash) = summary(&elsewhere.join("run"));
    assert!(done);
    here(&["resume", "--quiet", "run"]);
    assert_eq!(
        summary(&elsewhere.join("run")),
        (true, state.clone(), run_hash)
    );

    // sweep: the base scene's bed, found beside the base scene; its run is the run's.
    here(&["sweep", "--quiet", "--out", "sweep", "../study/sweep.toml"]);
    let one = elsewhere.join("sweep").join("runs").join("seed=1");
    assert_eq!(summary(&one).1, state);
    here(&["resume", "--quiet", "sweep/runs/seed=1"]);
    assert_eq!(summary(&one).1, state);

    // A grid over the bed: each value relative to the sweep file; the run folders keep
    // copies, so the folder resumes from anywhere.
    here(&["sweep", "--quiet", "--out", "beds", "../study/beds.toml"]);
    let runs = elsewhere.join("beds").join("runs");
    let mut names: Vec<String> = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 2, "{names:?}");
    for n in &names {
        assert!(n.starts_with("csv="), "{n}");
        let copy = std::fs::read_to_string(runs.join(n).join("particles_input.csv")).unwrap();
        // other.csv holds one sphere; the base scene's bed.csv three.
        let count = if copy.contains("\n7,") { 1 } else { 3 };
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(runs.join(n).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(s["particles"].as_u64(), Some(count), "{n}: {s}");
        let scene = std::fs::read_to_string(runs.join(n).join("scene.toml")).unwrap();
        assert!(scene.contains("csv = \"particles_input.csv\""), "{scene}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_over_array_and_string_values_keeps_its_table_and_folder_names() {
    let dir = common::scratch("files", "cells");
    common::tiny_scene(
        &dir,
        &[
            ("duration = 2.0", "duration = 0.3"),
            ("[output]", "[output]\nplots = false"),
        ],
    );
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"cells\"\nbase = \"scene.toml\"\nparallel = 2\n[grid]\n\
         \"silo.orifice_offset\" = [[0.0, 0.0], [0.005, 0.0]]\n\
         name = [\"tiny, \\\"quoted\\\"\", \"plain\"]\n",
    )
    .unwrap();
    let out = dir.join("out");
    ok(Command::new(BIN)
        .args(["sweep", "--quiet", "--out"])
        .arg(&out)
        .arg(dir.join("sweep.toml")));

    // Folder names: the portable alphabet only, all different.
    let mut names: Vec<String> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 4, "{names:?}");
    for n in &names {
        assert!(
            n.chars()
                .all(|c| c.is_ascii_alphanumeric() || "._=-".contains(c)),
            "{n}"
        );
    }
    assert!(
        names.contains(&"name=plain_orifice_offset=0.005x0.0".to_string()),
        "{names:?}"
    );
    assert!(
        names.contains(&"name=plain_orifice_offset=0.0x0.0".to_string()),
        "{names:?}"
    );

    // results.csv: every row as wide as the header, each value in its cell.
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(out.join("results.csv"))
        .unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(head[..3], ["name", "silo.orifice_offset", "run"]);
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4);
    let mut seen = Vec::new();
    for row in &rows {
        assert_eq!(row.len(), head.len(), "{row:?}");
        assert!(names.iter().any(|n| n == &row[2]), "{row:?}");
        assert_eq!(
            row[head.iter().position(|c| c == "state_hash").unwrap()].len(),
            16
        );
        seen.push((row[0].to_string(), row[1].to_string()));
    }
    seen.sort();
    assert_eq!(
        seen,
        [
            ("plain".to_string(), "[0.0, 0.0]".to_string()),
            ("plain".into(), "[0.005, 0.0]".into()),
            ("tiny, \"quoted\"".into(), "[0.0, 0.0]".into()),
            ("tiny, \"quoted\"".into(), "[0.005, 0.0]".into()),
        ]
    );
    let text = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(text.contains("\"[0.005, 0.0]\""), "{text}");
    assert!(text.contains("\"tiny, \"\"quoted\"\"\""), "{text}");

    // The report reads the folder.
    ok(Command::new(BIN).arg("report").arg(&out));
    assert!(out.join("report.md").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
