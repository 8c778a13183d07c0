"""annulus.stl and annulus40.stl, the bottom plates for LIGGGHTS: from the orifice's edge
(r 14 mm for the 28 mm orifice, 20 mm for the 40 mm one) to 45 mm at z = 0, 64 sectors x 2
triangles each, in m (silodem uses its analytic plate with the same orifice). Run from this
folder."""

import math

SECTORS = 64


def ring(r):
    return [(r * math.cos(2 * math.pi * k / SECTORS), r * math.sin(2 * math.pi * k / SECTORS))
            for k in range(SECTORS)]


for name, edge in [("annulus", 0.014), ("annulus40", 0.02)]:
    inner, outer = ring(edge), ring(0.045)
    with open(f"{name}.stl", "w") as f:
        f.write(f"solid {name}\n")
        for k in range(SECTORS):
            m = (k + 1) % SECTORS
            for tri in ((inner[k], inner[m], outer[m]), (inner[k], outer[m], outer[k])):
                f.write("  facet normal 0 0 1\n    outer loop\n")
                for x, y in tri:
                    f.write(f"      vertex {x:.9e} {y:.9e} 0\n")
                f.write("    endloop\n  endfacet\n")
        f.write(f"endsolid {name}\n")
