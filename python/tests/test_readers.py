"""The readers against files the CLI wrote and the committed sweep results."""

import json
import pathlib

import numpy as np
import pytest

import silodem
from conftest import REPO, run_cli

SCALED = REPO / "results" / "scaled"


def test_read_run_gives_summary_mass_curve_and_dumps(tiny_cli):
    run = silodem.read_run(tiny_cli, as_frame=False)
    assert run.summary == json.loads((tiny_cli / "summary.json").read_text())
    assert run.state_hash == run.summary["state_hash"]
    m = run.discharge
    assert list(m) == ["time_s", "time_since_opening_s", "discharged_mass_kg", "discharged_count"]
    assert m["discharged_count"].dtype == np.int64
    assert m["discharged_count"][-1] == run.summary["discharged_count"]
    assert m["discharged_mass_kg"][-1] == run.summary["discharged_mass_kg"]
    assert np.all(np.diff(m["time_s"]) > 0)
    assert run.dumps == {}
    assert run.scene().name == "tiny"


def test_read_run_as_dataframes(tiny_cli):
    pd = pytest.importorskip("pandas")
    run = silodem.read_run(tiny_cli)
    assert isinstance(run.discharge, pd.DataFrame)
    assert run.discharge["discharged_count"].iloc[-1] == run.summary["discharged_count"]


@pytest.fixture(scope="module")
def dumped(cli, tmp_path_factory):
    """The tiny preset with a dump every 0.05 s, run by the CLI, and `silodem cg` on it."""
    folder = tmp_path_factory.mktemp("dumped")
    scene = folder / "scene.toml"
    scene.write_text(
        silodem.preset_source("tiny").replace("[output]", "[output]\ndump_interval = 0.05")
    )
    out = folder / "run"
    p = run_cli(cli, "run", scene, "--out", out, "--quiet")
    assert p.returncode == 0, p.stderr
    p = run_cli(cli, "cg", out, "--grid", "7,12")
    assert p.returncode == 0, p.stderr
    return out


def test_dumps_read_in_order_with_their_rows(dumped):
    run = silodem.read_run(dumped, as_frame=False)
    files = sorted(dumped.glob("particles_[0-9]*.csv"))
    # The numbered dumps, and the one right after the opening.
    assert len(run.dumps) == len(files) + 1 and len(files) > 20
    assert sorted(k for k in run.dumps if k != "opening") == list(range(len(files)))
    assert len(run.dumps["opening"]["id"]) == run.summary["particles"]
    last = run.dumps[len(files) - 1]
    assert len(last["id"]) == run.summary["particles_remaining"]
    assert list(last)[:5] == ["id", "radius", "x", "y", "z"]
    row = files[-1].read_text().splitlines()[1].split(",")
    assert last["id"][0] == int(row[0]) and last["z"][0] == float(row[4])


def test_cg_fields_on_their_grid(dumped):
    f = silodem.read_fields(dumped)
    assert list(f.axes) == ["r_m", "z_m"]
    assert f.shape == (7, 12)
    rho = f["density_kg_m3"]
    assert rho.shape == (7, 12) and np.all(np.isfinite(rho)) and rho.max() > 0
    # One node against its row of the file.
    path = dumped / "cg" / "fields" / "fields.csv"
    header, *rows = path.read_text().splitlines()
    names = header.split(",")
    cells = rows[5].split(",")
    r, z = float(cells[0]), float(cells[1])
    a = int(np.searchsorted(f.axes["r_m"], r))
    b = int(np.searchsorted(f.axes["z_m"], z))
    k = names.index("volume_fraction")
    assert f["volume_fraction"][a, b] == float(cells[k])
    rr, zz = f.mesh()
    assert rr[a, b] == r and zz[a, b] == z


def test_the_committed_sweep_reads_with_typed_columns():
    t = silodem.read_sweep(SCALED, as_frame=False)
    assert len(t["run"]) == 72
    assert t["seed"].dtype == np.int64
    assert t["silo.orifice_diameter"].dtype == np.float64
    assert t["clogged"].dtype == bool
    assert t["flow_rate_kg_per_s"].dtype == np.float64
    assert np.isnan(t["flow_rate_kg_per_s"][0])  # the smallest orifice clogged: no Q
    assert t["state_hash"][0] == "da218e30630ac022"
    assert t["run"][3] == "f=0.0_seed=1_D=0.0203"


def test_a_quoted_array_cell_is_one_value(tmp_path):
    (tmp_path / "results.csv").write_text(
        'duration,silo.orifice_offset,material,run,flow_rate_kg_per_s,state_hash\n'
        '0.3,"[0.0, 0.0]",glass,duration=0.3_orifice_offset=0x0,0.01,0123456789012345\n'
        '0.3,"[0.005, 0.0]","glass, soft",duration=0.3_orifice_offset=0.005x0,,00000000000000ab\n'
    )
    t = silodem.read_sweep(tmp_path, as_frame=False)
    assert list(t["silo.orifice_offset"]) == [[0.0, 0.0], [0.005, 0.0]]
    assert list(t["material"]) == ["glass", "glass, soft"]
    assert t["duration"].dtype == np.float64
    assert np.isnan(t["flow_rate_kg_per_s"][1])
    assert list(t["state_hash"]) == ["0123456789012345", "00000000000000ab"]
    pd = pytest.importorskip("pandas")
    frame = silodem.read_sweep(tmp_path / "results.csv")
    assert isinstance(frame, pd.DataFrame) and frame.shape == (2, 6)


def test_a_row_with_shifted_columns_is_an_error(tmp_path):
    # What an unquoted array cell did to results.csv before it was quoted.
    (tmp_path / "results.csv").write_text("a,b,run\n0.3,[0.0, 0.0],x\n")
    with pytest.raises(ValueError, match=r"line 2: 4 cells, allowed 3"):
        silodem.read_sweep(tmp_path)


def test_a_real_sweep_over_an_array_field_reads_with_pandas(cli, tmp_path):
    # The case: `silo.orifice_offset` as a grid field, written by `silodem sweep`.
    pd = pytest.importorskip("pandas")
    scene = run_cli(cli, "scene", "tiny").stdout
    scene = scene.replace("duration = 2.0", "duration = 0.3").replace("[output]", "[output]\nplots = false")
    (tmp_path / "scene.toml").write_text(scene)
    (tmp_path / "sweep.toml").write_text(
        'name = "offsets"\nbase = "scene.toml"\n[grid]\n'
        '"silo.orifice_offset" = [[0.0, 0.0], [0.005, 0.0]]\n'
    )
    out = tmp_path / "out"
    p = run_cli(cli, "sweep", "--quiet", "--out", out, tmp_path / "sweep.toml", cwd=tmp_path.parent)
    assert p.returncode == 0, p.stderr
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    frame = pd.read_csv(out / "results.csv")
    assert frame.shape == (2, len(header))
    assert list(frame["silo.orifice_offset"]) == ["[0.0, 0.0]", "[0.005, 0.0]"]
    assert list(frame["run"]) == ["orifice_offset=0.0x0.0", "orifice_offset=0.005x0.0"]
    typed = silodem.read_sweep(out)
    assert list(typed["silo.orifice_offset"]) == [[0.0, 0.0], [0.005, 0.0]]
    r = run_cli(cli, "report", out)
    assert r.returncode == 0, r.stderr
