"""cylinder.stl, the cylinder both codes lift: about z, open at both ends, from z = 0 to
0.15 m, 64 flat sides whose mid-lines are 40 mm from the axis (the polygon round the fill's
40 mm circle, so no sphere of the bed overlaps it), each side two triangles, in m. Run from
this folder."""

import math

SIDES, APOTHEM, HEIGHT = 64, 0.04, 0.15
corner = APOTHEM / math.cos(math.pi / SIDES)
ring = [(corner * math.cos(2 * math.pi * (k + 0.5) / SIDES),
         corner * math.sin(2 * math.pi * (k + 0.5) / SIDES)) for k in range(SIDES)]
with open("cylinder.stl", "w") as f:
    f.write("solid cylinder\n")
    for k in range(SIDES):
        (xa, ya), (xb, yb) = ring[k], ring[(k + 1) % SIDES]
        nx, ny = math.cos(2 * math.pi * (k + 1) / SIDES), math.sin(2 * math.pi * (k + 1) / SIDES)
        for tri in (((xa, ya, 0), (xb, yb, 0), (xb, yb, HEIGHT)),
                    ((xa, ya, 0), (xb, yb, HEIGHT), (xa, ya, HEIGHT))):
            f.write(f"  facet normal {nx:.9e} {ny:.9e} 0\n    outer loop\n")
            for x, y, z in tri:
                f.write(f"      vertex {x:.9e} {y:.9e} {z:.9e}\n")
            f.write("    endloop\n  endfacet\n")
    f.write("endsolid cylinder\n")
