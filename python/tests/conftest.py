"""Shared fixtures: the silodem CLI binary and the tiny preset run once by the CLI and
once from Python (most tests compare against those two folders)."""

import os
import pathlib
import subprocess

import pytest

import silodem

REPO = pathlib.Path(__file__).resolve().parents[2]


def cli_binary():
    """The `silodem` binary: $SILODEM_BIN, else built with cargo in the repository
    (`cargo build --release --bin silodem`, a no-op when it is fresh)."""
    env = os.environ.get("SILODEM_BIN")
    if env:
        return pathlib.Path(env)
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "-p", "silodem", "--bin", "silodem"],
        cwd=REPO,
        check=True,
    )
    return REPO / "target" / "release" / "silodem"


@pytest.fixture(scope="session")
def cli():
    path = cli_binary()
    assert path.is_file(), f"no silodem binary at {path}"
    return path


def run_cli(cli, *args, cwd=None):
    """Run the CLI; the completed process (stdout and stderr as text)."""
    return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="session")
def tiny_cli(cli, tmp_path_factory):
    """`silodem run tiny --out DIR --quiet`: the run folder."""
    out = tmp_path_factory.mktemp("cli") / "tiny"
    p = run_cli(cli, "run", "tiny", "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="session")
def tiny_py(tmp_path_factory):
    """`silodem.run("tiny", out=DIR)`: the run folder and the samples its callback saw."""
    out = tmp_path_factory.mktemp("py") / "tiny"
    seen = []
    summary = silodem.run("tiny", out=out, on_sample=lambda t, m, n: seen.append((t, m, n)))
    return out, summary, seen
