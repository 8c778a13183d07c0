"""Write the default scene's silo as two binary STL meshes, in m, for default-mesh.toml.

default-cylinder.stl: the cylinder of R_c = 30 mm as a prism of SEGMENTS flat faces whose
middles touch the circle (corners at R_c / cos(pi / SEGMENTS), so no point of it comes
inside the analytic cylinder), from z = 0 to 0.3 m in BANDS bands of two triangles per
face; default-floor.stl: the flat floor at z = 0 round the orifice of D = 17.4 mm, from a
polygon of SEGMENTS sides round the orifice's circle (corners at D / 2 / cos(pi /
SEGMENTS): the plug's disc fits inside it) out to R_c + 5 mm. Run from this folder:
python3 default_silo.py
"""

import math
import struct

SEGMENTS = 96
BANDS = 10
RADIUS = 0.03
HEIGHT = 0.3
ORIFICE = 0.0174
OUTER = RADIUS + 0.005


def ring(radius, z):
    """SEGMENTS corners of a polygon whose sides touch the circle of `radius`."""
    corner = radius / math.cos(math.pi / SEGMENTS)
    return [
        (corner * math.cos(2 * math.pi * k / SEGMENTS),
         corner * math.sin(2 * math.pi * k / SEGMENTS),
         z)
        for k in range(SEGMENTS)
    ]


def write(path, triangles):
    with open(path, "wb") as f:
        f.write(b"silodem example: the default silo".ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for t in triangles:
            f.write(struct.pack("<3f", 0.0, 0.0, 0.0))
            for corner in t:
                f.write(struct.pack("<3f", *corner))
            f.write(b"\0\0")


def band(lower, upper):
    """Two triangles per side between two rings of corners."""
    tris = []
    for k in range(SEGMENTS):
        m = (k + 1) % SEGMENTS
        tris.append((lower[k], lower[m], upper[m]))
        tris.append((lower[k], upper[m], upper[k]))
    return tris


def main():
    rings = [ring(RADIUS, HEIGHT * b / BANDS) for b in range(BANDS + 1)]
    cylinder = [t for b in range(BANDS) for t in band(rings[b], rings[b + 1])]
    floor = band(ring(0.5 * ORIFICE, 0.0), ring(OUTER, 0.0))
    write("default-cylinder.stl", cylinder)
    write("default-floor.stl", floor)
    print(f"{len(cylinder)} + {len(floor)} triangles")


if __name__ == "__main__":
    main()
