//! The README is a front door, not a lab notebook: it stays short, carries no commit hash,
//! no date and no "this machine", and every relative link in it (pages, images, tests it
//! cites as proof) points at a file of the repository. Dated measurements belong to
//! `results/*/README.md`.

use std::path::{Path, PathBuf};

/// The most lines the README may have.
const MAX_LINES: usize = 250;

/// Phrases that date a text to one sitting on one computer.
const NOTEBOOK_PHRASES: [&str; 4] = ["this machine", "a sitting", "this sitting", "today"];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn readme() -> String {
    std::fs::read_to_string(workspace().join("README.md")).expect("README.md exists")
}

/// Runs of characters that are letters, digits or `_`, with their line numbers.
fn words(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().flat_map(|(n, line)| {
        line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| !w.is_empty())
            .map(move |w| (n + 1, w))
    })
}

/// Words that look like a commit or state hash: 7 or more hex digits, at least one a–f
/// letter and one digit (so neither "10000000" nor "defaced" counts).
fn hashes(text: &str) -> Vec<String> {
    words(text)
        .filter(|(_, w)| {
            w.len() >= 7
                && w.chars().all(|c| c.is_ascii_hexdigit())
                && w.chars().any(|c| c.is_ascii_digit())
                && w.chars().any(|c| c.is_ascii_alphabetic())
        })
        .map(|(n, w)| format!("line {n}: {w}"))
        .collect()
}

/// Dates written 20YY-MM-DD.
fn dates(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let b = line.as_bytes();
        for i in 0..b.len().saturating_sub(9) {
            let s = &b[i..i + 10];
            let digits = |r: std::ops::Range<usize>| r.into_iter().all(|k| s[k].is_ascii_digit());
            if s.starts_with(b"20")
                && digits(0..4)
                && s[4] == b'-'
                && digits(5..7)
                && s[7] == b'-'
                && digits(8..10)
                && (i == 0 || !b[i - 1].is_ascii_digit())
            {
                out.push(format!("line {}: {}", n + 1, String::from_utf8_lossy(s)));
            }
        }
    }
    out
}

fn notebook_phrases(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let lower = line.to_lowercase();
        for p in NOTEBOOK_PHRASES {
            if lower.contains(p) {
                out.push(format!("line {}: \"{p}\"", n + 1));
            }
        }
    }
    out
}

/// The targets of the Markdown links and images of `text` (`[..](target)`) that are not
/// web addresses or anchors, without their `#fragment`.
fn relative_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        rest = &rest[at + 2..];
        let Some(end) = rest.find(')') else { break };
        let target = rest[..end].trim();
        let target = target.split_once(' ').map_or(target, |(t, _)| t);
        let path = target.split_once('#').map_or(target, |(p, _)| p);
        let external = ["http://", "https://", "mailto:"]
            .iter()
            .any(|s| target.starts_with(s));
        if !external && !path.is_empty() {
            out.push(path.to_string());
        }
        rest = &rest[end..];
    }
    out
}

/// The relative links of `text` that name nothing under `root`.
fn broken_links(text: &str, root: &Path) -> Vec<String> {
    relative_links(text)
        .into_iter()
        .filter(|l| !root.join(l).exists())
        .collect()
}

#[test]
fn the_readme_is_short() {
    let n = readme().lines().count();
    assert!(
        n <= MAX_LINES,
        "README.md has {n} lines, more than {MAX_LINES}: move detail to docs/"
    );
}

#[test]
fn the_readme_has_no_commit_hash_date_or_notebook_phrase() {
    let text = readme();
    let mut errors = hashes(&text);
    errors.extend(dates(&text));
    errors.extend(notebook_phrases(&text));
    assert!(
        errors.is_empty(),
        "README.md dates itself (move this to a results/*/README.md):\n{}",
        errors.join("\n")
    );
}

#[test]
fn every_relative_link_of_the_readme_resolves() {
    let text = readme();
    assert!(
        relative_links(&text).len() > 20,
        "the README's links were not found"
    );
    let broken = broken_links(&text, &workspace());
    assert!(
        broken.is_empty(),
        "README.md links to missing files: {broken:?}"
    );
}

#[test]
fn the_checks_catch_what_they_are_for() {
    assert_eq!(
        hashes("built at 9e219dc, state 288a143efd686ebd"),
        ["line 1: 9e219dc", "line 1: 288a143efd686ebd"]
    );
    assert!(hashes("10000000 spheres, defaced, 2e7 nodes, 0x1f").is_empty());
    assert_eq!(dates("rerun on 2026-12-17."), ["line 1: 2026-12-17"]);
    assert!(dates("120261217, 1-2 cores, 2026-1-1").is_empty());
    assert_eq!(notebook_phrases("63 s on This machine").len(), 1);
    let text = "![a](results/x.png) [b](docs/scenes.md#fields) [c](https://example.org) \
                [d](#layout) [e](docs/nowhere.md)";
    assert_eq!(
        relative_links(text),
        ["results/x.png", "docs/scenes.md", "docs/nowhere.md"]
    );
    assert_eq!(
        broken_links(text, &workspace()),
        ["results/x.png", "docs/nowhere.md"]
    );
}
