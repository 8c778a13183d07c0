//! Building and running the project for another target from a test (the
//! cross-platform checks in `tests/cross_platform*.rs`).

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output};

/// A command with the host's build settings removed: any RUSTFLAGS (a host
/// `-C target-cpu=native` would not even compile for ARM), and the CARGO_* variables
/// that select a target, target dir, profile or flags, or describe the outer package.
pub fn clean_command(program: &str) -> Command {
    let mut cmd = Command::new(program);
    for (key, _) in std::env::vars_os() {
        let Some(key) = key.to_str() else { continue };
        let drop = matches!(
            key,
            "RUSTFLAGS"
                | "RUSTDOCFLAGS"
                | "CARGO_ENCODED_RUSTFLAGS"
                | "CARGO_ENCODED_RUSTDOCFLAGS"
                | "CARGO_TARGET_DIR"
                | "CARGO_INCREMENTAL"
        ) || [
            "CARGO_BUILD_",
            "CARGO_TARGET_",
            "CARGO_PROFILE_",
            "CARGO_PKG_",
            "CARGO_BIN_",
            "CARGO_CRATE_",
            "CARGO_MANIFEST_",
            "CARGO_CFG_",
            "CARGO_PRIMARY_",
        ]
        .iter()
        .any(|p| key.starts_with(p));
        if drop {
            cmd.env_remove(key);
        }
    }
    cmd
}

/// A command's status, stdout and stderr, for a failure message.
pub fn output_text(out: &Output) -> String {
    format!(
        "status {}\n--- stdout\n{}\n--- stderr\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Whether rustup has installed the standard library for `target` (for the toolchain
/// that cargo picks in `dir`).
pub fn std_installed(target: &str, dir: &Path) -> bool {
    let sysroot = clean_command("rustc")
        .args(["--print", "sysroot"])
        .current_dir(dir)
        .output();
    match &sysroot {
        Ok(o) if o.status.success() => {
            let root = String::from_utf8_lossy(&o.stdout).trim().to_string();
            Path::new(&root)
                .join("lib/rustlib")
                .join(target)
                .join("lib")
                .is_dir()
        }
        _ => false,
    }
}

/// Whether `program --version` runs and succeeds.
pub fn runs(program: &str) -> bool {
    matches!(
        Command::new(program).arg("--version").output(),
        Ok(o) if o.status.success()
    )
}

/// A line on the real stderr (not captured by libtest, so it shows in every log).
pub fn loud(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}
