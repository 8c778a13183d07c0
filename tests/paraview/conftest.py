"""Fixtures of the ParaView tests: short `silodem run`s with binary dumps, read back with
the Python `vtk` package (the reader ParaView is built on).

The binary is `$SILODEM_BIN`, or `target/release/silodem` under the repository root
(`cargo build --release -p silodem`).
"""

import json
import os
import pathlib
import subprocess
import tomllib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

DUMP_INTERVAL = 0.1
DUMPS = ["--dump-interval", str(DUMP_INTERVAL), "--dump-formats", "csv,vtu"]


def silodem_bin():
    path = pathlib.Path(os.environ.get("SILODEM_BIN", ROOT / "target" / "release" / "silodem"))
    if not path.is_absolute():
        path = ROOT / path
    if not path.exists():
        pytest.fail(f"{path}: no silodem binary (cargo build --release -p silodem, or set SILODEM_BIN)")
    return path


def edited(text, replacements):
    for old, new in replacements.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


def preset(binary, name):
    return subprocess.run([binary, "scene", name], check=True, capture_output=True, text=True).stdout


# Each case: a preset, edits of its text and lines added to its `[output]` table (the
# presets end with it).
CASES = {
    # The tiny preset, shortened, with a turning bottom whose orifice is off the axis (so
    # that the walls' frames show it moving); arrays raw or zlib-compressed.
    "tiny-raw": ("tiny", {
        "duration = 2.0": "duration = 0.3",
        "frequency = 0.0": "frequency = 1.0",
        "orifice_diameter = 0.0348      # 6 d": "orifice_diameter = 0.03\norifice_offset = [0.01, 0.0]",
    }, 'plots = false\nvtk_compression = "none"\n'),
    "tiny-zlib": ("tiny", {
        "duration = 2.0": "duration = 0.3",
        "frequency = 0.0": "frequency = 1.0",
        "orifice_diameter = 0.0348      # 6 d": "orifice_diameter = 0.03\norifice_offset = [0.01, 0.0]",
    }, 'plots = false\nvtk_compression = "zlib"\n'),
    # The default preset (turning bottom, 2000 particles), its discharge cut to 0.2 s.
    "default": ("default", {"duration = 3.0": "duration = 0.2"}, "plots = false\n"),
}


class Case:
    """A run folder with dumps, its summary and scene, and the summary of the same scene
    run without dumps."""

    def __init__(self, name, base):
        binary = silodem_bin()
        preset_name, replacements, output = CASES[name]
        scene = base / "scene.toml"
        scene.write_text(edited(preset(binary, preset_name), replacements) + output)
        self.name = name
        self.dir = run(binary, scene, base / "dumps", *DUMPS)
        self.summary = json.loads((self.dir / "summary.json").read_text())
        self.scene = tomllib.loads((self.dir / "scene.toml").read_text())
        plain = run(binary, scene, base / "plain")
        self.plain_summary = json.loads((plain / "summary.json").read_text())


def run(binary, scene, out, *dump_args):
    """`silodem run SCENE --out OUT --quiet` with `dump_args`; the folder."""
    subprocess.run([binary, "run", str(scene), "--out", str(out), "--quiet", *dump_args],
                   check=True, capture_output=True, text=True)
    return out


@pytest.fixture(scope="session", params=list(CASES))
def case(request, tmp_path_factory):
    return Case(request.param, tmp_path_factory.mktemp(request.param))

