//! The runner's layers have no upward edge (`docs/architecture.md`, "Layers"): a module
//! may use modules of lower layers, and within a layer only the modules listed before
//! it. This test reads every source file under `src/` and fails on a `crate::` path
//! that points up, naming the file, the line and the two modules.

use std::path::{Path, PathBuf};

/// The layers, lowest first; inside a layer, a module may use those listed before it.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "utilities",
        &[
            "maths", "io", "stats", "rng", "ranges", "fpenv", "plot", "fit", "vtk",
        ],
    ),
    (
        "domain",
        &[
            "flow", "cg", "scene", "dump", "parallel", "mpi_comm", "engine", "validate",
        ],
    ),
    ("run", &["run"]),
    ("studies", &["sweep", "trade"]),
    ("commands", &["commands"]),
];

/// (layer, position in the layer) of a top-level module.
fn rank(module: &str) -> Option<(usize, usize)> {
    LAYERS
        .iter()
        .enumerate()
        .find_map(|(l, (_, mods))| mods.iter().position(|m| *m == module).map(|p| (l, p)))
}

/// The upward `crate::` references in `text`, the source of a file of `module`:
/// (line, the module referred to).
fn upward_uses(module: &str, text: &str) -> Vec<(usize, String)> {
    let own = rank(module).unwrap_or_else(|| panic!("module {module} is in no layer"));
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if name == module {
                continue;
            }
            let target = rank(&name).unwrap_or_else(|| panic!("module {name} is in no layer"));
            if target >= own {
                out.push((k + 1, name));
            }
        }
    }
    out
}

/// Every `.rs` file under `dir` with the top-level module it belongs to.
fn sources(src: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(src, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(src).unwrap();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            let module = first.trim_end_matches(".rs").to_string();
            if module != "lib" && module != "main" {
                out.push((module, path.clone()));
            }
        }
    }
}

#[test]
fn no_module_uses_a_module_of_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &src, &mut files);
    assert!(files.len() > 20, "found only {} source files", files.len());
    let mut violations = Vec::new();
    for (module, path) in &files {
        let text = std::fs::read_to_string(path).unwrap();
        for (line, target) in upward_uses(module, &text) {
            violations.push(format!(
                "{}:{line}: `{module}` uses `{target}`, which is not below it",
                path.strip_prefix(&src).unwrap().display()
            ));
        }
    }
    assert!(
        violations.is_empty(),
        "imports that point up a layer:\n{}",
        violations.join("\n")
    );
}

#[test]
fn every_top_level_module_is_in_a_layer() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(name) = line.trim().strip_prefix("pub mod ") {
            let name = name.trim_end_matches(';');
            assert!(rank(name).is_some(), "module {name} is in no layer");
        }
    }
}

#[test]
fn the_check_catches_an_upward_import_and_a_cycle_inside_a_layer() {
    // A utility using the run layer: up.
    assert_eq!(
        upward_uses("stats", "use crate::run::Summary;\n"),
        vec![(1, "run".to_string())]
    );
    // cg and scene are both domain modules; scene may use cg, not the other way round.
    assert!(upward_uses("scene", "use crate::cg::CgSpec;").is_empty());
    assert_eq!(
        upward_uses("cg", "fn f(s: &crate::scene::Scene) {}"),
        vec![(1, "scene".to_string())]
    );
    // Comments do not count.
    assert!(upward_uses("io", "// see crate::run::Run").is_empty());
}
