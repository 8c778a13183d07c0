"""Readers of silodem's output files, in pure Python (csv, json and numpy).

Every table comes back as a pandas DataFrame when pandas is importable (``as_frame=None``,
the default), else as a dict of numpy arrays keyed by column name (``as_frame=False``).
CSV files are read with the ``csv`` module, so quoted cells (a sweep's array-valued grid
fields, written in one quoted cell) read as one value.
"""

import csv
import json
import os
import re

import numpy as np

__all__ = [
    "RunData",
    "Fields",
    "read_table",
    "read_run",
    "read_sweep",
    "read_fields",
    "read_dump",
]

# Columns that hold names or hex digests: never numbers, whatever their digits look like.
_TEXT_COLUMNS = {"run", "scene", "end_reason", "state_hash", "run_hash"}
_COORDINATES = ("x_m", "y_m", "r_m", "z_m")
_DUMP = re.compile(r"^particles_(\d+|opening)\.csv$")


def _pandas(as_frame):
    """pandas when a DataFrame is wanted (None: when pandas is importable)."""
    if as_frame is False:
        return None
    try:
        import pandas
    except ImportError:
        if as_frame:
            raise
        return None
    return pandas


def _number(text):
    try:
        return float(text)
    except ValueError:
        return None


def _column(name, cells):
    """A column's cells (strings) as a typed numpy array: bool (true/false), int64,
    float64 (empty cells: NaN), an object array of lists (cells in brackets: a sweep's
    array-valued grid field) or str."""
    filled = [c for c in cells if c != ""]
    if name in _TEXT_COLUMNS or name.endswith("_hash"):
        return np.array(cells, dtype=object)
    if filled and all(c in ("true", "false") for c in filled):
        if len(filled) == len(cells):
            return np.array([c == "true" for c in cells], dtype=bool)
        return np.array([None if c == "" else c == "true" for c in cells], dtype=object)
    if filled and all(re.fullmatch(r"[+-]?\d+", c) for c in filled) and len(filled) == len(cells):
        return np.array([int(c) for c in cells], dtype=np.int64)
    if all(_number(c) is not None for c in filled):
        return np.array([np.nan if c == "" else float(c) for c in cells], dtype=np.float64)
    if filled and all(c.startswith("[") and c.endswith("]") for c in filled):
        out = np.empty(len(cells), dtype=object)
        for k, c in enumerate(cells):
            out[k] = None if c == "" else json.loads(c)
        return out
    return np.array(cells, dtype=object)


def read_table(path, as_frame=None):
    """A CSV file silodem writes, with typed columns. A row whose cell count differs
    from the header's raises ValueError naming the file and the line."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file (expected a header line)")
    header, body = rows[0], [r for r in rows[1:] if r]
    for k, r in enumerate(body):
        if len(r) != len(header):
            raise ValueError(
                f"{path}: line {k + 2}: {len(r)} cells, allowed {len(header)} (the header's)"
            )
    columns = {name: _column(name, [r[k] for r in body]) for k, name in enumerate(header)}
    pd = _pandas(as_frame)
    return pd.DataFrame(columns) if pd is not None else columns


def read_dump(path, as_frame=None):
    """A particle dump ``particles_NNNNNN.csv`` (id, radius, x, y, z, vx, vy, vz, wx, wy,
    wz; id order)."""
    return read_table(path, as_frame)


def read_sweep(path, as_frame=None):
    """A sweep's ``results.csv`` (``path``: the sweep folder or the file): one row per
    finished run, its grid values, Q with its interval, clogs, the cg results and hashes."""
    if os.path.isdir(path):
        path = os.path.join(path, "results.csv")
    return read_table(path, as_frame)


class Fields:
    """Coarse-grained fields on their grid (``fields.csv`` of ``silodem cg`` or of a
    ``[cg]`` table). ``axes`` maps each coordinate column (``r_m`` and ``z_m``, or
    ``x_m``, ``y_m`` and ``z_m``) to its node values (ascending); ``fields[name]`` is
    that quantity as an array of shape ``shape`` (one axis per coordinate, in that
    order; NaN where the file has no value, e.g. the velocity where the density is 0)."""

    def __init__(self, axes, arrays, path):
        self.axes = axes
        self.arrays = arrays
        self.path = path

    @property
    def shape(self):
        return tuple(len(v) for v in self.axes.values())

    @property
    def names(self):
        return list(self.arrays)

    def __getitem__(self, name):
        return self.arrays[name]

    def __contains__(self, name):
        return name in self.arrays

    def mesh(self):
        """The coordinates of every node, one array of ``shape`` per axis."""
        return np.meshgrid(*self.axes.values(), indexing="ij")

    def __repr__(self):
        axes = ", ".join(f"{k}: {len(v)}" for k, v in self.axes.items())
        return f"silodem.Fields({self.path}: {axes}; {len(self.arrays)} quantities)"


def _fields_file(path):
    if os.path.isfile(path):
        return path
    for rel in ("fields.csv", os.path.join("fields", "fields.csv"),
                os.path.join("cg", "fields", "fields.csv")):
        p = os.path.join(path, rel)
        if os.path.isfile(p):
            return p
    raise FileNotFoundError(
        f"{path}: no fields.csv (looked for fields.csv, fields/fields.csv, cg/fields/fields.csv)"
    )


def read_fields(path):
    """The coarse-grained fields of ``path`` (a ``fields.csv``, or a folder holding
    ``fields.csv``, ``fields/fields.csv`` or ``cg/fields/fields.csv``) on their grid."""
    path = _fields_file(path)
    table = read_table(path, as_frame=False)
    coords = [c for c in _COORDINATES if c in table]
    if not coords:
        raise ValueError(f"{path}: no coordinate column (allowed {', '.join(_COORDINATES)})")
    axes = {c: np.unique(table[c].astype(np.float64)) for c in coords}
    index = tuple(np.searchsorted(axes[c], table[c].astype(np.float64)) for c in coords)
    shape = tuple(len(a) for a in axes.values())
    if int(np.prod(shape)) != len(table[coords[0]]):
        raise ValueError(
            f"{path}: {len(table[coords[0]])} rows, allowed {int(np.prod(shape))} "
            f"(one per node of the {' x '.join(map(str, shape))} grid)"
        )
    arrays = {}
    for name, values in table.items():
        if name in coords:
            continue
        a = np.full(shape, np.nan)
        a[index] = values.astype(np.float64)
        arrays[name] = a
    return Fields(axes, arrays, path)


class RunData:
    """A run folder read back: ``summary`` (dict, ``summary.json``), ``discharge`` (M(t),
    ``discharge.csv``), ``dumps`` (dump index -> table of ``particles_NNNNNN.csv``, and
    ``"opening"`` -> the dump right after the opening),
    ``tables`` (name -> table of each ``fields/*.csv`` other than fields.csv) and
    ``fields`` (the coarse-grained fields on their grid, or None)."""

    def __init__(self, dir, summary, discharge, dumps, tables, fields):
        self.dir = dir
        self.summary = summary
        self.discharge = discharge
        self.dumps = dumps
        self.tables = tables
        self.fields = fields

    @property
    def state_hash(self):
        return self.summary.get("state_hash")

    @property
    def run_hash(self):
        return self.summary.get("run_hash")

    def scene(self):
        """The run's ``scene.toml`` as a validated ``silodem.Scene``."""
        from ._native import Scene

        return Scene.from_file(os.path.join(self.dir, "scene.toml"))

    def __repr__(self):
        return (f"silodem.RunData({self.dir}: {self.summary.get('scene')}, "
                f"{len(self.dumps)} dumps, state hash {self.state_hash})")


def read_run(dir, as_frame=None, dumps=True):
    """A run folder of ``silodem run`` (or ``silodem.run``): its summary, M(t), particle
    dumps (``dumps=False``: not read) and coarse-grained outputs."""
    with open(os.path.join(dir, "summary.json")) as f:
        summary = json.load(f)
    discharge_path = os.path.join(dir, "discharge.csv")
    discharge = read_table(discharge_path, as_frame) if os.path.isfile(discharge_path) else None
    found = {}
    if dumps:
        for name in sorted(os.listdir(dir)):
            m = _DUMP.match(name)
            if m:
                label = m.group(1)
                key = int(label) if label.isdigit() else label
                found[key] = read_dump(os.path.join(dir, name), as_frame)
    tables = {}
    fields = None
    fields_dir = os.path.join(dir, "fields")
    if os.path.isdir(fields_dir):
        for name in sorted(os.listdir(fields_dir)):
            p = os.path.join(fields_dir, name)
            if name == "fields.csv":
                fields = read_fields(p)
            elif name.endswith(".csv"):
                tables[name[:-4]] = read_table(p, as_frame)
    return RunData(dir, summary, discharge, found, tables, fields)
