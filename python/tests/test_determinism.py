"""A run driven from Python is the CLI's run: the same files, hashes and M(t); the
stepping API reaches the same hashes; the GIL is released while stepping."""

import json
import threading
import time

import numpy as np
import pytest

import silodem


def summary_of(dir):
    return json.loads((dir / "summary.json").read_text())


def test_run_ends_with_the_cli_hashes(tiny_cli, tiny_py):
    out, summary, _ = tiny_py
    cli = summary_of(tiny_cli)
    py = summary_of(out)
    assert py["finished"] and cli["finished"]
    assert py["state_hash"] == cli["state_hash"]
    assert py["run_hash"] == cli["run_hash"]
    # The returned summary is the one written.
    assert summary["state_hash"] == cli["state_hash"]
    assert summary["run_hash"] == cli["run_hash"]


def test_run_writes_what_the_cli_writes(tiny_cli, tiny_py):
    out, _, _ = tiny_py
    files = lambda d: sorted(str(p.relative_to(d)) for p in d.rglob("*") if p.is_file())
    assert files(out) == files(tiny_cli)
    for name in ("discharge.csv", "scene.toml"):
        assert (out / name).read_bytes() == (tiny_cli / name).read_bytes(), name
    # The checkpoint: the kernel's bytes equal, and the runner's state (its JSON extra
    # section) equal but for the wall-clock time (rule 12 of docs/architecture.md).
    py, cli = (checkpoint_parts(d / "checkpoint.bin") for d in (out, tiny_cli))
    assert py[0] == cli[0]
    assert py[1].pop("wall_time_s") > 0 and cli[1].pop("wall_time_s") > 0
    assert py[1] == cli[1]


def checkpoint_parts(path):
    """A checkpoint's kernel bytes and its runner state: `... | extra length u64 | extra
    bytes | checksum u64`, the extra bytes the runner's JSON."""
    data = path.read_bytes()
    start = data.rindex(b'{"')
    while True:
        n = int.from_bytes(data[start - 8:start], "little")
        if start + n + 8 == len(data):
            return data[:start - 8], json.loads(data[start:start + n])
        start = data.rindex(b'{"', 0, start)


def test_on_sample_sees_every_mass_sample(tiny_py):
    out, _, seen = tiny_py
    rows = (out / "discharge.csv").read_text().splitlines()[1:]
    assert len(seen) == len(rows) > 10
    for (t, m, n), row in zip(seen, rows):
        time_s, _, mass, count = row.split(",")
        assert (t, m, n) == (float(time_s), float(mass), int(count))


def test_stepping_reaches_the_cli_hashes(tiny_cli):
    cli = summary_of(tiny_cli)
    sim = silodem.Simulation("tiny")
    assert sim.phase == "fill"
    while sim.phase != "done":
        assert sim.step(7000) > 0
    assert sim.steps == cli["steps"]
    assert sim.state_hash() == cli["state_hash"]
    assert sim.run_hash() == cli["run_hash"]
    assert sim.summary()["discharged_count"] == cli["discharged_count"]
    assert sim.step(10) == 0


def test_two_domains_give_the_same_bits():
    one = silodem.Simulation("tiny", domains=1)
    two = silodem.Simulation("tiny", domains=2)
    one.step(3000)
    two.step(3000)
    assert one.state_hash() == two.state_hash()
    assert np.array_equal(one.positions(), two.positions())


def test_an_exception_in_on_sample_stops_the_run_resumably(tiny_cli, tmp_path):
    calls = []

    def stop_at_third(t, m, n):
        calls.append(t)
        if len(calls) == 3:
            raise KeyError("enough")

    out = tmp_path / "tiny"
    with pytest.raises(KeyError, match="enough"):
        silodem.run("tiny", out=out, on_sample=stop_at_third)
    assert len(calls) == 3
    stopped = summary_of(out)
    assert not stopped["finished"]
    resumed = silodem.resume(out)
    assert resumed["finished"]
    assert resumed["state_hash"] == summary_of(tiny_cli)["state_hash"]
    assert resumed["run_hash"] == summary_of(tiny_cli)["run_hash"]


def test_the_gil_is_released_while_stepping():
    sim = silodem.Simulation("tiny")
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    time.sleep(0.05)
    start = time.perf_counter()
    sim.step(15000)
    end = time.perf_counter()
    done.set()
    thread.join()
    assert end - start > 0.2, "the step should take long enough to see the thread"
    during = [t for t in ticks if start < t < end]
    # With the GIL held through `step` the thread could not run at all in between.
    assert len(during) > 20, (len(during), end - start)


def test_accessors_are_in_id_order_and_agree_with_dump_zero(tmp_path):
    scene = silodem.Scene("tiny").source.replace(
        "[output]", "[output]\ndump_interval = 0.1"
    )
    sim = silodem.Simulation(scene, out=tmp_path / "run")
    ids = sim.ids()
    assert ids.dtype == np.uint32 and len(ids) == len(sim) == 360
    assert np.all(np.diff(ids.astype(np.int64)) > 0)
    sim.step(1)
    dump = silodem.read_dump(tmp_path / "run" / "particles_000000.csv", as_frame=False)
    assert np.array_equal(dump["id"], ids.astype(np.int64))
    # Dump 0 is the state before the first step; one step later positions moved a bit.
    fresh = silodem.Simulation(scene)
    x = fresh.positions()
    assert x.shape == (360, 3)
    assert np.array_equal(x, np.column_stack([dump["x"], dump["y"], dump["z"]]))
    assert np.array_equal(fresh.radii(), dump["radius"])
    assert np.array_equal(fresh.velocities(), np.column_stack([dump["vx"], dump["vy"], dump["vz"]]))
    assert np.array_equal(
        fresh.angular_velocities(), np.column_stack([dump["wx"], dump["wy"], dump["wz"]])
    )
    assert not np.array_equal(sim.positions(), x)


def test_contacts_are_the_kernels_and_change_no_bits():
    plain = silodem.Simulation("tiny")
    recorded = silodem.Simulation("tiny")
    recorded.record_contacts(True)
    plain.step(6000)
    recorded.step(6000)
    assert plain.state_hash() == recorded.state_hash()
    i, j, fn, ft, overlap = recorded.contacts()
    assert len(i) > 300, "a settling bed of 360 spheres has many contacts"
    assert fn.shape == ft.shape == (len(i), 3) and overlap.shape == (len(i),)
    assert np.all(overlap > 0)
    ids = recorded.ids()
    x = recorded.positions()
    r = recorded.radii()
    at = {int(k): n for n, k in enumerate(ids)}
    pairs = j < silodem.WALL_KEY
    assert pairs.any() and (~pairs).any(), "pair and wall contacts"
    repulsive = 0
    for a, b, f_n, f_t, d in zip(i[pairs], j[pairs], fn[pairs], ft[pairs], overlap[pairs]):
        sep = x[at[int(a)]] - x[at[int(b)]]
        dist = np.linalg.norm(sep)
        assert d == pytest.approx(r[at[int(a)]] + r[at[int(b)]] - dist, abs=1e-12)
        # Along the line of centres, the tangential force across it.
        scale = (np.linalg.norm(f_n) + np.linalg.norm(f_t)) * dist
        assert np.linalg.norm(np.cross(f_n, sep)) <= 1e-9 * scale
        assert abs(np.dot(f_t, sep)) <= 1e-9 * scale
        repulsive += np.dot(f_n, sep) > 0
    # Damping may pull a separating pair together a little; most contacts push.
    assert repulsive > 0.9 * pairs.sum()
    # The cylinder (wall 0, radius 0.03 m in the tiny preset): the overlap is
    # r - (R - distance from the axis).
    side = j == silodem.WALL_KEY
    assert side.sum() > 10
    for a, d in zip(i[side], overlap[side]):
        k = at[int(a)]
        assert d == pytest.approx(r[k] - (0.03 - np.hypot(x[k, 0], x[k, 1])), abs=1e-12)
    # Without recording: no records.
    assert len(plain.contacts()[0]) == 0
