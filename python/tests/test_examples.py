"""The examples run and write their figures; the quickstart prints the CLI's hash."""

import json
import os
import subprocess
import sys

from conftest import REPO

EXAMPLES = REPO / "python" / "examples"


def run_example(name, *args, cwd):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)],
                          cwd=cwd, env=env, capture_output=True, text=True)


def test_quickstart_prints_the_cli_state_hash(tiny_cli, tmp_path):
    p = run_example("quickstart.py", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    cli = json.loads((tiny_cli / "summary.json").read_text())
    assert p.stdout.strip() == f"state hash {cli['state_hash']}"
    png = tmp_path / "m_of_t.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_q_of_d_plots_the_committed_sweep(tmp_path):
    out = tmp_path / "q.png"
    p = run_example("q_of_d.py", REPO / "results" / "scaled", "--out", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"65 of 72 runs with a Q -> {out}"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
