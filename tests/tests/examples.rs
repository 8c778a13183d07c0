//! The committed examples reproduce: `results/default`, `results/default-static`,
//! `results/cg-demo`, `results/obstacle`, `results/obstacle-mesh`, `results/hopper`,
//! `results/default-mesh`, `results/vibrated`, `results/slot-bin`, `results/stirred` and `results/rough` are rerun here with the current build, by the command their
//! `README.md` names, and must give the committed `state_hash` and `run_hash`, every other
//! committed `summary.json` value (the wall-clock ones aside), and byte-identical committed
//! CSV files. A change of bits therefore cannot leave a stale example: regenerate the
//! folder with its README's command and commit it with the change.
//!
//! The reruns take minutes (the cg demonstration about three on one core), so they are
//! `#[ignore]`d in the README's quick `cargo test --workspace`; `.ci/run` runs them with
//! `-- --ignored`. The comparison itself is tested without a run.
//!
//! Every folder of `results/` names the command and the commit that made it: its
//! `README.md` has a `**Made by**` paragraph, a ```` ```sh ```` block and a commit
//! (`every_results_folder_names_its_command_and_commit`, quick), and every commit a
//! `**Made by**` paragraph of a `README.md` under `results/` names is in this checkout's
//! history (`every_commit_made_by_names_is_in_the_history`, quick), so a results folder
//! cannot point at a commit that never landed.

use serde_json::Value;
use silodem::commands::run::{run, RunArgs};
use std::path::{Path, PathBuf};

/// One committed example: its folder, the scene its README's command runs, and the files
/// besides `summary.json` that were committed from that run.
struct Example {
    dir: &'static str,
    scene: &'static str,
    files: &'static [&'static str],
}

const DEFAULT: Example = Example {
    dir: "results/default",
    scene: "default",
    files: &["discharge.csv"],
};
const DEFAULT_STATIC: Example = Example {
    dir: "results/default-static",
    scene: "results/default-static/scene.toml",
    files: &["discharge.csv"],
};
const CG_DEMO: Example = Example {
    dir: "results/cg-demo",
    scene: "results/cg-demo/scene.toml",
    files: &["fields/orifice_profile.csv", "fields/cg_samples.csv"],
};

const OBSTACLE: Example = Example {
    dir: "results/obstacle",
    scene: "examples/obstacle.toml",
    files: &["discharge.csv"],
};

const OBSTACLE_MESH: Example = Example {
    dir: "results/obstacle-mesh",
    scene: "examples/obstacle-mesh.toml",
    files: &["discharge.csv"],
};

const HOPPER: Example = Example {
    dir: "results/hopper",
    scene: "examples/hopper.toml",
    files: &["discharge.csv"],
};

const DEFAULT_MESH: Example = Example {
    dir: "results/default-mesh",
    scene: "examples/default-mesh.toml",
    files: &["discharge.csv"],
};

const VIBRATED: Example = Example {
    dir: "results/vibrated",
    scene: "examples/vibrated.toml",
    files: &["discharge.csv"],
};

const STIRRED: Example = Example {
    dir: "results/stirred",
    scene: "examples/stirred.toml",
    files: &["discharge.csv"],
};

const ROUGH: Example = Example {
    dir: "results/rough",
    scene: "examples/rough.toml",
    files: &["discharge.csv"],
};

const SLOT_BIN: Example = Example {
    dir: "results/slot-bin",
    scene: "examples/slot-bin.toml",
    files: &["discharge.csv"],
};

/// `summary.json` keys that measure the machine, not the run.
const WALL_CLOCK: [&str; 2] = ["wall_time_s", "particle_steps_per_second"];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The committed hashes against a fresh run's: each mismatch, named.
fn hash_mismatches(committed: &Value, produced: &Value) -> Vec<String> {
    ["state_hash", "run_hash"]
        .iter()
        .filter_map(|key| {
            let (c, p) = (&committed[key], &produced[key]);
            (c.is_null() || c != p).then(|| format!("{key}: committed {c}, this build {p}"))
        })
        .collect()
}

/// Every committed summary value (wall-clock ones aside) that the fresh run does not
/// reproduce; keys added to summaries since the commit are not compared.
fn summary_mismatches(committed: &Value, produced: &Value) -> Vec<String> {
    let mut out = hash_mismatches(committed, produced);
    let fields = committed.as_object().expect("summary.json is an object");
    for (key, c) in fields {
        if WALL_CLOCK.contains(&key.as_str()) || key.ends_with("hash") {
            continue;
        }
        let p = &produced[key];
        if c != p {
            out.push(format!("{key}: committed {c}, this build {p}"));
        }
    }
    out
}

/// Rerun `example` by its README's command and compare it with what is committed.
fn reproduce(example: &Example) {
    let root = workspace();
    let committed_dir = root.join(example.dir);
    let out = std::env::temp_dir().join(format!(
        "silodem-example-{}-{}",
        std::process::id(),
        example.dir.replace('/', "-")
    ));
    let _ = std::fs::remove_dir_all(&out);
    let scene = if example.scene.ends_with(".toml") {
        root.join(example.scene).to_string_lossy().into_owned()
    } else {
        example.scene.to_string()
    };
    run(&RunArgs {
        scene,
        out: out.clone(),
        quiet: true,
        max_steps: None,
        domains: Some(1),
        animate: false,
        frame_interval: 0.02,
        mpi: false,
        dump_interval: None,
        dump_formats: None,
    })
    .unwrap_or_else(|e| panic!("rerun of {}: {e}", example.dir));
    let committed = read_json(&committed_dir.join("summary.json"));
    let produced = read_json(&out.join("summary.json"));
    let mut errors = summary_mismatches(&committed, &produced);
    for file in example.files {
        let c = std::fs::read(committed_dir.join(file)).expect("committed file");
        let p = std::fs::read(out.join(file)).unwrap_or_default();
        if c != p {
            errors.push(format!("{file} differs from the committed one"));
        }
    }
    assert!(
        errors.is_empty(),
        "{} does not reproduce with this build (regenerate it with the command in its \
         README.md and commit the result):\n{}",
        example.dir,
        errors.join("\n")
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_altered_committed_hash_is_caught() {
    let committed = read_json(&workspace().join(DEFAULT.dir).join("summary.json"));
    assert!(summary_mismatches(&committed, &committed).is_empty());
    for key in ["state_hash", "run_hash"] {
        let mut altered = committed.clone();
        let hex = altered[key].as_str().expect("a hex hash").to_string();
        let flipped = if hex.starts_with('0') { "1" } else { "0" };
        altered[key] = Value::from(format!("{flipped}{}", &hex[1..]));
        let errors = summary_mismatches(&altered, &committed);
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].starts_with(key), "{errors:?}");
        let mut missing = committed.clone();
        missing[key] = Value::Null;
        assert!(!hash_mismatches(&missing, &committed).is_empty());
    }
    let mut other = committed.clone();
    other["discharged_count"] = Value::from(1);
    assert_eq!(summary_mismatches(&other, &committed).len(), 1);
    let mut timed = committed.clone();
    timed["wall_time_s"] = Value::from(1.0);
    assert!(summary_mismatches(&timed, &committed).is_empty());
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_default_reproduces() {
    reproduce(&DEFAULT);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_default_static_reproduces() {
    reproduce(&DEFAULT_STATIC);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_cg_demo_reproduces() {
    reproduce(&CG_DEMO);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_obstacle_reproduces() {
    reproduce(&OBSTACLE);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_obstacle_mesh_reproduces() {
    reproduce(&OBSTACLE_MESH);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_hopper_reproduces() {
    reproduce(&HOPPER);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_default_mesh_reproduces() {
    reproduce(&DEFAULT_MESH);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_vibrated_reproduces() {
    reproduce(&VIBRATED);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_slot_bin_reproduces() {
    reproduce(&SLOT_BIN);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_rough_reproduces() {
    reproduce(&ROUGH);
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn results_stirred_reproduces() {
    reproduce(&STIRRED);
}

/// Whether `text` names a commit: a word of 7 to 40 hex digits with a digit and a letter.
fn names_a_commit(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_alphanumeric()).any(|w| {
        (7..=40).contains(&w.len())
            && w.chars().all(|c| c.is_ascii_hexdigit())
            && w.chars().any(|c| c.is_ascii_digit())
            && w.chars().any(|c| c.is_ascii_alphabetic())
    })
}

/// The commits a README's `**Made by**` paragraphs name: words of 7 to 12 hex digits with
/// a digit and a letter (a state or run hash has 16).
fn made_by_commits(readme: &str) -> Vec<&str> {
    readme
        .split("\n\n")
        .filter(|p| p.trim_start().starts_with("**Made by**"))
        .flat_map(|p| p.split(|c: char| !c.is_ascii_alphanumeric()))
        .filter(|w| (7..=12).contains(&w.len()) && names_a_commit(w))
        .collect()
}

/// Every `README.md` under `dir`, at any depth.
fn readmes(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a readable folder") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            readmes(&path, out);
        } else if path.file_name().is_some_and(|n| n == "README.md") {
            out.push(path);
        }
    }
}

/// Whether `commit` is in the history of the checkout at `root`: an ancestor of `HEAD`, not
/// only an object git happens to hold (a worktree's or a cherry-pick's original, which a
/// clean clone lacks).
fn git_has_commit(root: &Path, commit: &str) -> bool {
    std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["merge-base", "--is-ancestor", commit, "HEAD"])
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// What a results folder's README lacks of "the command and the commit that made it".
fn provenance_gaps(readme: &str) -> Vec<&'static str> {
    let mut gaps = Vec::new();
    let made_by = readme
        .split("\n\n")
        .find(|p| p.trim_start().starts_with("**Made by**"));
    if made_by.is_none() {
        gaps.push("a paragraph starting **Made by**");
    }
    if !readme.contains("```sh") {
        gaps.push("a ```sh block with the command");
    }
    if !names_a_commit(readme) {
        gaps.push("the commit");
    }
    gaps
}

#[test]
fn every_results_folder_names_its_command_and_commit() {
    let results = workspace().join("results");
    let mut folders = 0;
    let mut errors = Vec::new();
    for entry in std::fs::read_dir(&results).expect("results/") {
        let path = entry.expect("an entry").path();
        if !path.is_dir() {
            continue;
        }
        folders += 1;
        let readme = std::fs::read_to_string(path.join("README.md")).unwrap_or_default();
        let gaps = provenance_gaps(&readme);
        if !gaps.is_empty() {
            errors.push(format!(
                "{}/README.md lacks {}",
                path.display(),
                gaps.join(", ")
            ));
        }
    }
    assert!(folders >= 3, "results/ has {folders} folders");
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

/// Whether the workspace is a git checkout with its whole history (not shallow).
fn full_checkout(root: &Path) -> bool {
    std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["rev-parse", "--is-shallow-repository"])
        .output()
        .is_ok_and(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).trim() == "false")
}

#[test]
fn every_commit_made_by_names_is_in_the_history() {
    let root = workspace();
    if !full_checkout(&root) {
        println!("SKIPPED: not a full git checkout; the commits results/ names are not checked");
        return;
    }
    let mut files = Vec::new();
    readmes(&root.join("results"), &mut files);
    files.sort();
    let mut named = 0;
    let mut missing = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a readable README");
        for commit in made_by_commits(&text) {
            named += 1;
            if !git_has_commit(&root, commit) {
                missing.push(format!("{}: {commit}", file.display()));
            }
        }
    }
    assert!(named >= 10, "only {named} commits named under results/");
    assert!(
        missing.is_empty(),
        "named in **Made by** but not in the history:\n{}",
        missing.join("\n")
    );
}

#[test]
fn a_made_by_commit_outside_the_history_is_caught() {
    let readme = "# x\n\n**Made by** commit 9e219dc and 0123abc, state `cd4c8a6329de443d`.\n";
    assert_eq!(made_by_commits(readme), ["9e219dc", "0123abc"]);
    if !full_checkout(&workspace()) {
        println!("SKIPPED: not a full git checkout");
        return;
    }
    assert!(git_has_commit(&workspace(), "9e219dc"));
    assert!(!git_has_commit(&workspace(), "0123abc"));
}

#[test]
fn a_readme_without_its_command_or_commit_is_caught() {
    let good = "# x\n\n**Made by** the build of commit 80626aa.\n\n```sh\nsilodem run\n```\n";
    assert!(provenance_gaps(good).is_empty());
    assert_eq!(provenance_gaps("# x\n\nsome text\n").len(), 3);
    assert_eq!(
        provenance_gaps(&good.replace("80626aa", "the last one")),
        ["the commit"]
    );
    assert!(!names_a_commit("10000000 spheres, defaced"));
}
