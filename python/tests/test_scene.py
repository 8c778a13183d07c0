"""Scenes from a file, a preset, a TOML text or a dict, through the CLI's parser and
validation: the same errors with the same text."""

import os

import pytest

import silodem
from conftest import run_cli

tomllib = pytest.importorskip("tomllib")

TINY = silodem.preset_source("tiny")


def cli_error(cli, tmp_path, text):
    """The CLI's message for a scene file holding `text` (without `error: PATH: `)."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    p = run_cli(cli, "run", path, "--out", tmp_path / "out", "--quiet")
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip().splitlines()[-1]
    prefix = f"error: {path}: "
    assert line.startswith(prefix), line
    return path, line[len(prefix):]


def test_every_form_gives_the_same_scene():
    from_preset = silodem.Scene("tiny")
    from_text = silodem.Scene(TINY)
    from_dict = silodem.Scene(tomllib.loads(TINY))
    assert from_preset.to_toml() == from_text.to_toml() == from_dict.to_toml()
    assert from_dict.name == "tiny" and from_dict.dt == 5e-5


def test_a_dict_scene_runs_to_the_preset_hash():
    a = silodem.Simulation(tomllib.loads(TINY))
    b = silodem.Simulation("tiny")
    a.step(500)
    b.step(500)
    assert a.state_hash() == b.state_hash()


def test_a_value_out_of_range_is_the_cli_error(cli, tmp_path):
    bad = TINY.replace("friction = 0.5", "friction = -0.5")
    path, message = cli_error(cli, tmp_path, bad)
    assert "contact.friction" in message and "-0.5" in message and "allowed" in message
    assert message.startswith("scene: line 21: ")
    with pytest.raises(silodem.SceneError) as e:
        silodem.Scene(bad)
    assert str(e.value) == f"<string>: {message}"
    with pytest.raises(silodem.SceneError) as e:
        silodem.Scene(path)
    assert str(e.value) == f"{path}: {message}"
    with pytest.raises(silodem.SceneError) as e:
        silodem.Scene.from_file(str(path))
    assert str(e.value) == f"{path}: {message}"


def test_an_unknown_field_and_a_wrong_type_name_their_line(cli, tmp_path):
    for bad in (
        TINY.replace("count = 360", "count = 360\ncolour = 3"),
        TINY.replace("dt = 5e-5", 'dt = "fast"'),
    ):
        _, message = cli_error(cli, tmp_path, bad)
        assert message.startswith("line ")
        with pytest.raises(silodem.SceneError) as e:
            silodem.Scene(bad)
        assert str(e.value) == f"<string>: {message}"


def test_a_bad_dict_names_the_field():
    d = tomllib.loads(TINY)
    d["silo"]["orifice_diameter"] = 1.0
    with pytest.raises(silodem.SceneError, match="orifice_diameter"):
        silodem.Scene(d)
    with pytest.raises(silodem.SceneError, match="cannot read scene file"):
        silodem.Scene("no-such-scene.toml")
    with pytest.raises(silodem.SceneError, match="allowed a Scene"):
        silodem.Scene(3)
    with pytest.raises(silodem.SceneError):
        silodem.run({"name": "x"}, out="never-written")
    assert not os.path.exists("never-written")


def test_a_particle_list_is_relative_to_the_scene_file(tmp_path, monkeypatch):
    folder = tmp_path / "scenes"
    folder.mkdir()
    rows = ["id,radius,x,y,z,vx,vy,vz,wx,wy,wz"]
    rows += [f"{k},0.0029,{-0.012 + 0.008 * (k % 4)},0.0,{0.005 + 0.008 * (k // 4)},0,0,0,0,0,0"
             for k in range(8)]
    (folder / "bed.csv").write_text("\n".join(rows) + "\n")
    text = TINY.replace("count = 360", 'csv = "bed.csv"')
    (folder / "scene.toml").write_text(text)
    monkeypatch.chdir(tmp_path)
    other = tmp_path / "elsewhere"
    other.mkdir()
    monkeypatch.chdir(other)
    sim = silodem.Simulation(folder / "scene.toml")
    assert len(sim) == 8
    with pytest.raises(silodem.SceneError, match="particles.csv"):
        silodem.Scene(text)


def test_a_path_with_an_equals_sign_is_a_path(tmp_path):
    # Sweep run folders are named like f=0.3_seed=1_D=0.012.
    folder = tmp_path / "f=0.3_seed=1"
    folder.mkdir()
    (folder / "scene.toml").write_text(TINY)
    s = silodem.Scene(str(folder / "scene.toml"))
    assert s.name == "tiny" and s.source == TINY
