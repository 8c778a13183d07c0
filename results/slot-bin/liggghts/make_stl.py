"""The bin's floor for LIGGGHTS (run.sh): the plate at z = 0 across the periodic depth
(y in [-12, 12] mm) with the slot (|x| < 10.15 mm) cut out, two rectangles of two
triangles each, ASCII STL `floor.stl`. silodem's floor is its analytic plate with the slot."""

W, L, D = 0.06, 0.024, 0.0203


def rect(x0, x1, y0, y1):
    a, b, c, d = (x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)
    return [(a, b, c), (a, c, d)]


tris = rect(-W / 2, -D / 2, -L / 2, L / 2) + rect(D / 2, W / 2, -L / 2, L / 2)
with open("floor.stl", "w") as f:
    f.write("solid floor\n")
    for t in tris:
        f.write(" facet normal 0 0 1\n  outer loop\n")
        for v in t:
            f.write("   vertex %.9g %.9g %.9g\n" % v)
        f.write("  endloop\n endfacet\n")
    f.write("endsolid floor\n")
