"""Write paddle.stl: the stirred example's paddle, a flat blade on a horizontal shaft.

The blade lies in the plane y = 0 and crosses the shaft (the x axis through z = 40 mm
above the bottom): x from -12 to 12 mm, z from 22 to 58 mm, a grid of NX x NZ squares
cut into two triangles each (2 x NX x NZ triangles), in mm (the scene reads it with
scale = 0.001). Turning about the shaft its corners stay 21.6 mm from the silo axis,
8.4 mm (more than a sphere's diameter) inside the 30 mm cylinder.
Run from this folder: python3 paddle.py
"""

NX, NZ = 6, 9
X = (-12.0, 12.0)
Z = (22.0, 58.0)


def corner(i, k):
    x = X[0] + (X[1] - X[0]) * i / NX
    z = Z[0] + (Z[1] - Z[0]) * k / NZ
    return (x, 0.0, z)


def main():
    tris = []
    for i in range(NX):
        for k in range(NZ):
            a, b = corner(i, k), corner(i + 1, k)
            c, d = corner(i + 1, k + 1), corner(i, k + 1)
            tris.append((a, b, c))
            tris.append((a, c, d))
    with open("paddle.stl", "w") as f:
        f.write("solid paddle\n")
        for t in tris:
            f.write("  facet normal 0 -1 0\n    outer loop\n")
            for x, y, z in t:
                f.write(f"      vertex {x:.9e} {y:.9e} {z:.9e}\n")
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid paddle\n")


if __name__ == "__main__":
    main()
