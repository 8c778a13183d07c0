"""Open the ParaView dumps of a `silodem run` folder.

    silodem run default --out out --dump-interval 0.05
    pvpython examples/paraview/open_run.py out                  # a window (pvpython --force-offscreen-rendering for none)
    pvpython examples/paraview/open_run.py out --state out/silodem.pvsm   # save a state file for the GUI (File > Load State)
    pvpython examples/paraview/open_run.py out --frames out/frames        # one PNG per frame

It loads the three time series of the run (`particles.pvd`, `walls.pvd`, `contacts.pvd`;
docs/paraview.md describes them), draws the particles as spheres of their radius
coloured by speed, the walls as a half-transparent surface (the plug closes the orifice
until the opening; the bottom turns with its orifice) and the contacts as lines
coloured by the normal force (the force chains), and puts the time slider on the
frames' physical times.

Without ParaView (`python3 open_run.py DIR --check`, needs the `vtk` package) it reads
every frame of every series with VTK's own readers, the ones ParaView is built on, and
prints each frame's time, particle count, contacts and wall polygons: a check that the
folder opens, usable in CI.
"""

import argparse
import pathlib
import sys
import xml.etree.ElementTree as ElementTree

SERIES = ("particles", "walls", "contacts")


def frames(pvd):
    """(time in s, path) of each data set of a `.pvd` collection, in its order."""
    root = ElementTree.parse(pvd).getroot()
    if root.get("type") != "Collection":
        raise ValueError(f"{pvd}: not a VTK collection")
    base = pathlib.Path(pvd).parent
    return [(float(d.get("timestep")), base / d.get("file")) for d in root.iter("DataSet")]


def series(run_dir):
    """The series a run folder holds: name -> frames (the contacts may be absent)."""
    run_dir = pathlib.Path(run_dir)
    out = {}
    for name in SERIES:
        pvd = run_dir / f"{name}.pvd"
        if pvd.exists():
            out[name] = frames(pvd)
    if "particles" not in out:
        raise FileNotFoundError(
            f"{run_dir / 'particles.pvd'}: none (run with --dump-interval T and the vtu format)"
        )
    return out


def check(run_dir):
    """Read every frame with VTK's XML readers; one line per particle frame."""
    import vtk

    def read(path):
        reader = vtk.vtkXMLUnstructuredGridReader() if path.suffix == ".vtu" else vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(path))
        reader.Update()
        if reader.GetErrorCode() != 0:
            raise RuntimeError(f"{path}: VTK could not read it")
        return reader.GetOutput()

    found = series(run_dir)
    by_time = {name: dict(f) for name, f in found.items()}
    rows = []
    for t, path in found["particles"]:
        grid = read(path)
        row = {"time": t, "particles": grid.GetNumberOfPoints()}
        force = grid.GetPointData().GetArray("force")
        row["max_force_n"] = force.GetMaxNorm() if force else None
        if t in by_time.get("contacts", {}):
            row["contacts"] = read(by_time["contacts"][t]).GetNumberOfLines()
        if t in by_time.get("walls", {}):
            row["wall_polygons"] = read(by_time["walls"][t]).GetNumberOfPolys()
        rows.append(row)
        print(" ".join(f"{k}={v}" for k, v in row.items()))
    return rows


def show(run_dir, state=None, frames_dir=None):
    """The ParaView pipeline (pvpython)."""
    import paraview.simple as pv

    found = series(run_dir)
    view = pv.GetActiveViewOrCreate("RenderView")
    particles = pv.PVDReader(registrationName="particles", FileName=str(pathlib.Path(run_dir) / "particles.pvd"))
    spheres = pv.Glyph(registrationName="spheres", Input=particles, GlyphType="Sphere")
    spheres.OrientationArray = ["POINTS", "No orientation array"]
    spheres.ScaleArray = ["POINTS", "radius"]
    # The sphere source has radius 0.5: scale 2 gives spheres of the particles' radius.
    spheres.ScaleFactor = 2.0
    spheres.GlyphMode = "All Points"
    spheres.GlyphType.ThetaResolution = 16
    spheres.GlyphType.PhiResolution = 12
    shown = pv.Show(spheres, view)
    pv.ColorBy(shown, ("POINTS", "velocity", "Magnitude"))
    shown.RescaleTransferFunctionToDataRange(True, False)
    shown.SetScalarBarVisibility(view, True)

    if "walls" in found:
        walls = pv.PVDReader(registrationName="walls", FileName=str(pathlib.Path(run_dir) / "walls.pvd"))
        w = pv.Show(walls, view)
        pv.ColorBy(w, ("CELLS", "part"))
        w.Opacity = 0.25
    if "contacts" in found:
        contacts = pv.PVDReader(registrationName="contacts", FileName=str(pathlib.Path(run_dir) / "contacts.pvd"))
        c = pv.Show(contacts, view)
        pv.ColorBy(c, ("CELLS", "normal_force_magnitude"))
        c.LineWidth = 2.0
        c.SetScalarBarVisibility(view, True)

    # The time slider steps through the frames' physical times.
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    view.CameraPosition = [0.35, -0.35, 0.2]
    view.CameraFocalPoint = [0.0, 0.0, 0.04]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    pv.ResetCamera(view)
    pv.Render(view)
    if state:
        pv.SaveState(str(state))
        print(f"state: {state} (ParaView: File > Load State)")
    if frames_dir:
        pathlib.Path(frames_dir).mkdir(parents=True, exist_ok=True)
        pv.SaveAnimation(str(pathlib.Path(frames_dir) / "frame.png"), view, ImageResolution=[1024, 768])
        print(f"frames: {frames_dir}/frame.NNNN.png")
    if not (state or frames_dir):
        pv.Interact(view)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", help="a silodem run folder with particles.pvd")
    p.add_argument("--check", action="store_true", help="read every frame with the vtk package, no ParaView")
    p.add_argument("--state", help="save a ParaView state file (.pvsm) instead of opening a window")
    p.add_argument("--frames", help="save one PNG per frame into this folder")
    a = p.parse_args(argv)
    if a.check:
        check(a.run_dir)
        return 0
    try:
        import paraview.simple  # noqa: F401
    except ImportError:
        print("paraview.simple not found: run this script with pvpython (or use --check)", file=sys.stderr)
        return 2
    show(a.run_dir, a.state, a.frames)
    return 0


if __name__ == "__main__":
    sys.exit(main())
