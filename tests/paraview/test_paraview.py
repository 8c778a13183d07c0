"""The `.pvd` series of a run opened with the Python `vtk` package: every frame's time,
the particles against the CSV dump (counts, ids, positions, one force value against the
dumped contacts), the contacts as lines, the walls with the plug and the turning
(off-centre) orifice where they are; that the dumps change neither hash; the example
pvpython script's reading part; the coarse-grained fields of `silodem cg` as VTK image
data."""

import csv
import importlib.util
import math
import subprocess

import numpy as np
import pytest
import vtk
from vtk.util.numpy_support import vtk_to_numpy

from conftest import DUMP_INTERVAL, ROOT, silodem_bin

WALL_KEY_NONE = -1


def read_pvd(path):
    """(time, file) of each data set of a `.pvd`, parsed by VTK's own XML parser."""
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(path))
    assert parser.Parse() == 1, path
    root = parser.GetRootElement()
    assert root.GetAttribute("type") == "Collection"
    collection = root.FindNestedElementWithName("Collection")
    out = []
    for k in range(collection.GetNumberOfNestedElements()):
        e = collection.GetNestedElement(k)
        assert e.GetName() == "DataSet"
        out.append((float(e.GetAttribute("timestep")), e.GetAttribute("file")))
    return out


def read(path):
    reader = vtk.vtkXMLUnstructuredGridReader() if str(path).endswith(".vtu") else vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0, path
    return reader.GetOutput()


def point_array(data, name):
    a = data.GetPointData().GetArray(name)
    assert a is not None, name
    return vtk_to_numpy(a)


def cell_array(data, name):
    a = data.GetCellData().GetArray(name)
    assert a is not None, name
    return vtk_to_numpy(a)


def time_value(data):
    return float(vtk_to_numpy(data.GetFieldData().GetArray("TimeValue"))[0])


def label(file):
    """`particles_000003.vtu` -> `000003`."""
    return file.split("_", 1)[1].rsplit(".", 1)[0]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    # An empty cell (a velocity where ρ = 0 in `fields.csv`) reads as NaN.
    values = [[float(c) if c else math.nan for c in r] for r in rows[1:]]
    return rows[0], np.array(values).reshape(-1, len(rows[0]))


def test_every_frame_has_its_time_and_the_series_has_t0_and_the_opening(case):
    run_dir, summary = case.dir, case.summary
    opened = summary["fill"]["opening_time_s"]
    frames = read_pvd(run_dir / "particles.pvd")
    times = [t for t, _ in frames]
    assert times == sorted(times)
    assert frames[0] == (0.0, "particles_000000.vtu")
    assert (opened, "particles_opening.vtu") in frames
    periodic = [(t, f) for t, f in frames if f != "particles_opening.vtu"]
    assert len(periodic) == math.floor(summary["simulated_time_s"] / DUMP_INTERVAL) + 1
    dt = summary["dt"]
    for k, (t, f) in enumerate(periodic):
        assert f == f"particles_{k:06d}.vtu"
        assert k * DUMP_INTERVAL <= t < k * DUMP_INTERVAL + dt + 1e-12
    for series in ["particles", "walls", "contacts"]:
        for t, f in read_pvd(run_dir / f"{series}.pvd"):
            assert time_value(read(run_dir / f)) == t, f
    # The contacts: every frame but t = 0 (before the first force evaluation).
    assert [t for t, _ in read_pvd(run_dir / "contacts.pvd")] == times[1:]
    assert [t for t, _ in read_pvd(run_dir / "walls.pvd")] == times


def test_particles_match_the_csv_dump(case):
    run_dir, summary = case.dir, case.summary
    frames = read_pvd(run_dir / "particles.pvd")
    counts = []
    for t, f in frames:
        grid = read(run_dir / f)
        header, rows = read_csv(run_dir / f"particles_{label(f)}.csv")
        assert header[:5] == ["id", "radius", "x", "y", "z"]
        n = grid.GetNumberOfPoints()
        counts.append(n)
        assert n == len(rows) and grid.GetNumberOfCells() == n
        assert (point_array(grid, "id") == rows[:, 0]).all()
        assert (point_array(grid, "radius") == rows[:, 1]).all()
        assert (vtk_to_numpy(grid.GetPoints().GetData()) == rows[:, 2:5]).all()
        assert (point_array(grid, "velocity") == rows[:, 5:8]).all()
        assert (point_array(grid, "angular_velocity") == rows[:, 8:11]).all()
        assert (point_array(grid, "material") == 0).all()
        for name in ["force", "torque"]:
            assert point_array(grid, name).shape == (n, 3)
    assert counts[0] == summary["particles"]
    # The last dump comes before the end: at least the particles left then.
    assert summary["particles_remaining"] <= counts[-1] < counts[0]


def contact_sums(rows, ids):
    """Net contact force on each particle of `ids` from contacts CSV rows, and counts."""
    index = {int(i): k for k, i in enumerate(ids)}
    force = np.zeros((len(ids), 3))
    count = np.zeros(len(ids), dtype=int)
    for r in rows:
        i, j = int(r[0]), int(r[1])
        if i in index:
            force[index[i]] += r[3:6]
            count[index[i]] += 1
        if j != WALL_KEY_NONE and j in index:
            force[index[j]] -= r[3:6]
            count[index[j]] += 1
    return force, count


def test_the_force_on_a_particle_is_the_sum_of_its_dumped_contacts(case):
    run_dir = case.dir
    frames = [(t, f) for t, f in read_pvd(run_dir / "particles.pvd") if t > 0]
    checked = 0
    for t, f in frames:
        grid = read(run_dir / f)
        ids = point_array(grid, "id")
        header, rows = read_csv(run_dir / f"contacts_{label(f)}.csv")
        assert header == ["i", "j", "wall", "fx", "fy", "fz", "xi", "yi", "zi", "xj", "yj", "zj"]
        force, count = contact_sums(rows, ids)
        assert (point_array(grid, "contact_count") == count).all()
        dumped = point_array(grid, "force")
        # The kernel sums in fixed point (well below 1e-9 of a contact force).
        scale = np.abs(rows[:, 3:6]).max()
        assert np.allclose(dumped, force, rtol=0, atol=1e-9 * scale)
        # One value: the particle with the most contacts.
        k = int(np.argmax(count))
        assert count[k] >= 3
        assert np.linalg.norm(dumped[k]) > 0
        assert np.allclose(dumped[k], force[k], rtol=1e-9, atol=1e-12 * scale)
        checked += 1
    assert checked == len(frames) >= 5


def test_contacts_are_lines_between_centres_with_their_forces(case):
    run_dir = case.dir
    for t, f in read_pvd(run_dir / "contacts.pvd"):
        lines = read(run_dir / f)
        header, rows = read_csv(run_dir / f"contacts_{label(f)}.csv")
        present = set(point_array(read(run_dir / f"particles_{label(f)}.vtu"), "id").astype(int))
        kept = rows[[int(r[0]) in present and (int(r[1]) == -1 or int(r[1]) in present) for r in rows]]
        n = lines.GetNumberOfCells()
        assert n == len(kept) > 100
        assert lines.GetNumberOfLines() == n and lines.GetNumberOfPoints() == 2 * n
        assert all(lines.GetCellType(k) == vtk.VTK_LINE for k in range(0, n, 17))
        points = vtk_to_numpy(lines.GetPoints().GetData()).reshape(n, 2, 3)
        assert (points[:, 0] == kept[:, 6:9]).all()
        assert (points[:, 1] == kept[:, 9:12]).all()
        assert (cell_array(lines, "i") == kept[:, 0]).all()
        assert (cell_array(lines, "j") == kept[:, 1]).all()
        assert (cell_array(lines, "wall") == kept[:, 2]).all()
        fn, ft = cell_array(lines, "normal_force"), cell_array(lines, "tangential_force")
        total = kept[:, 3:6]
        assert np.allclose(fn + ft, total, rtol=0, atol=1e-12 * np.abs(total).max())
        # The normal part lies along the line, the tangential part across it.
        axis = points[:, 0] - points[:, 1]
        axis /= np.linalg.norm(axis, axis=1)[:, None]
        assert np.allclose(np.cross(fn, axis), 0, atol=1e-9 * np.abs(total).max())
        assert np.allclose((ft * axis).sum(axis=1), 0, atol=1e-9 * np.abs(total).max())
        assert (cell_array(lines, "overlap") > 0).all()
        assert np.allclose(cell_array(lines, "normal_force_magnitude"), np.linalg.norm(fn, axis=1))


def test_walls_show_the_plug_and_the_turning_orifice(case):
    run_dir, summary, silo = case.dir, case.summary, case.scene["silo"]
    opened = summary["fill"]["opening_time_s"]
    radius, height = silo["radius"], silo["height"]
    offset = silo.get("orifice_offset", [0.0, 0.0])
    frequency = case.scene["rotation"]["frequency"]
    for t, f in read_pvd(run_dir / "walls.pvd"):
        walls = read(run_dir / f)
        part = cell_array(walls, "part")
        assert (part == 2).sum() == (1 if t < opened else 0), (t, f)
        points = vtk_to_numpy(walls.GetPoints().GetData())
        polys = walls.GetPolys()
        offsets = vtk_to_numpy(polys.GetOffsetsArray())
        connectivity = vtk_to_numpy(polys.GetConnectivityArray())
        cells = [connectivity[a:b] for a, b in zip(offsets[:-1], offsets[1:])]
        cyl = [points[c] for c, p in zip(cells, part) if p == 0]
        assert len(cyl) > 0
        for p in cyl:
            assert np.allclose(np.hypot(p[:, 0], p[:, 1]), radius)
            assert set(np.round(p[:, 2], 12)) == {0.0, height}
        # The hole's rim: the first point of each plate quad, on a circle of D/2 about
        # the orifice centre, which turns with the bottom from the opening on.
        rim = np.array([points[c[0]] for c, p in zip(cells, part) if p == 1])
        assert len(rim) > 0
        assert np.allclose(rim[:, 2], 0.0)
        centre = rim[:, :2].mean(axis=0)
        assert np.allclose(np.hypot(*(rim[:, :2] - centre).T), silo["orifice_diameter"] / 2)
        angle = 2 * math.pi * frequency * max(t - opened, 0.0)
        want = np.array([
            math.cos(angle) * offset[0] - math.sin(angle) * offset[1],
            math.sin(angle) * offset[0] + math.cos(angle) * offset[1],
        ])
        assert np.allclose(centre, want, atol=1e-9), (t, centre, want)
        assert np.allclose(cell_array(walls, "angular_velocity")[part == 1],
                           2 * math.pi * frequency if t >= opened else 0.0)


def test_dumps_change_neither_the_state_hash_nor_the_run_hash(case):
    for key in ["state_hash", "run_hash", "particles_remaining", "steps"]:
        assert case.summary[key] == case.plain_summary[key], key


def load_example():
    path = ROOT / "examples" / "paraview" / "open_run.py"
    spec = importlib.util.spec_from_file_location("open_run", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_example_script_reads_every_frame(case, capsys):
    rows = load_example().check(case.dir)
    frames = read_pvd(case.dir / "particles.pvd")
    assert [r["time"] for r in rows] == [t for t, _ in frames]
    assert rows[0]["particles"] == case.summary["particles"]
    assert "contacts" not in rows[0] and all(r["contacts"] > 0 for r in rows[1:])
    assert all(r["wall_polygons"] > 0 for r in rows)
    assert rows[-1]["max_force_n"] > 0
    assert len(capsys.readouterr().out.splitlines()) == len(frames)


def test_the_coarse_grained_fields_of_the_dumps_read_as_image_data(case, tmp_path):
    out = tmp_path / "cg"
    subprocess.run([silodem_bin(), "cg", str(case.dir), "--start", "0", "--all", "--out", str(out)],
                   check=True, capture_output=True, text=True)
    reader = vtk.vtkXMLImageDataReader()
    reader.SetFileName(str(out / "fields" / "fields.vti"))
    reader.Update()
    assert reader.GetErrorCode() == 0
    image = reader.GetOutput()
    header, rows = read_csv(out / "fields" / "fields.csv")
    assert image.GetNumberOfPoints() == len(rows) > 1
    # The nodes in the CSV's order (x fastest), at the CSV's coordinates (x = r).
    points = np.array([image.GetPoint(k) for k in range(image.GetNumberOfPoints())])
    assert np.allclose(points[:, 0], rows[:, header.index("r_m")], rtol=0, atol=1e-12)
    assert np.allclose(points[:, 2], rows[:, header.index("z_m")], rtol=0, atol=1e-12)
    for name, column in [("density", "density_kg_m3"), ("volume_fraction", "volume_fraction"),
                         ("contact_pressure", "contact_pressure_pa")]:
        assert (point_array(image, name) == rows[:, header.index(column)]).all(), name
    assert point_array(image, "density").max() > 0
    assert point_array(image, "kinetic_stress").shape == (len(rows), 9)
    assert point_array(image, "contact_stress").shape == (len(rows), 9)
    assert point_array(image, "velocity").shape == (len(rows), 3)
    components = image.GetFieldData().GetAbstractArray("components").GetValue(0)
    assert components.startswith("axisymmetric")
