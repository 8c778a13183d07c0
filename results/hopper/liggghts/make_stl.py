"""Write the hopper's walls as STL for both codes (run from this folder).

hopper.stl: the 45° cone of examples/hopper.toml (r 20 mm at z = 0 to r 100 mm at
z = 80 mm), 64 sectors x 8 rings, 1024 triangles, in m; hopper60.stl: the same at 60° from
the axis (r 100 mm at z = 80 mm / tan 60° = 46.2 mm). annulus.stl: the bottom plate for
LIGGGHTS, r 20 mm (the orifice's edge) to 105 mm at z = 0, 64 sectors x 2 triangles
(silodem uses its analytic plate with the same 40 mm orifice).
"""

import math

SECTORS, RINGS = 64, 8


def facet(f, a, b, c):
    f.write("  facet normal 0 0 0\n    outer loop\n")
    for x, y, z in (a, b, c):
        f.write(f"      vertex {x:.9e} {y:.9e} {z:.9e}\n")
    f.write("    endloop\n  endfacet\n")


def circle(r, z):
    return [(r * math.cos(2 * math.pi * k / SECTORS), r * math.sin(2 * math.pi * k / SECTORS), z)
            for k in range(SECTORS)]


def band(f, lo, hi):
    for k in range(SECTORS):
        m = (k + 1) % SECTORS
        facet(f, lo[k], lo[m], hi[m])
        facet(f, lo[k], hi[m], hi[k])


for name, height in [("hopper", 0.08), ("hopper60", 0.08 / math.tan(math.radians(60)))]:
    with open(f"{name}.stl", "w") as f:
        f.write(f"solid {name}\n")
        rings = [circle(0.02 + 0.08 * i / RINGS, height * i / RINGS) for i in range(RINGS + 1)]
        for i in range(RINGS):
            band(f, rings[i], rings[i + 1])
        f.write(f"endsolid {name}\n")

with open("annulus.stl", "w") as f:
    f.write("solid annulus\n")
    band(f, circle(0.02, 0.0), circle(0.105, 0.0))
    f.write("endsolid annulus\n")
