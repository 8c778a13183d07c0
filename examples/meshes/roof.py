"""Write roof.stl: the obstacle example's conical roof as a triangle mesh.

The cone of examples/obstacle.toml (base radius 9 mm at 12 mm above the bottom, apex at
20 mm) tessellated into SEGMENTS sectors and two rings: a fan of SEGMENTS triangles round
the apex and a band of 2 x SEGMENTS triangles below it, 3 x SEGMENTS in all, in mm (the
scene reads it with scale = 0.001). Run from this folder: python3 roof.py
"""

import math

SEGMENTS = 48
APEX = (0.0, 0.0, 20.0)
RINGS = [(4.5, 16.0), (9.0, 12.0)]  # (radius, height), mm, on the cone's generatrix


def ring(radius, height):
    return [
        (radius * math.cos(2 * math.pi * k / SEGMENTS),
         radius * math.sin(2 * math.pi * k / SEGMENTS),
         height)
        for k in range(SEGMENTS)
    ]


def main():
    upper, lower = (ring(r, z) for r, z in RINGS)
    tris = []
    for k in range(SEGMENTS):
        m = (k + 1) % SEGMENTS
        tris.append((APEX, upper[k], upper[m]))
        tris.append((upper[k], lower[k], lower[m]))
        tris.append((upper[k], lower[m], upper[m]))
    with open("roof.stl", "w") as f:
        f.write("solid roof\n")
        for t in tris:
            f.write("  facet normal 0 0 0\n    outer loop\n")
            for x, y, z in t:
                f.write(f"      vertex {x:.9e} {y:.9e} {z:.9e}\n")
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid roof\n")


if __name__ == "__main__":
    main()
