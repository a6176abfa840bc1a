#!/usr/bin/python3
"""fold.obj: a 2x2 floor (z = 0, normal +z) and a 2x2 wall (x = 0, normal -x) meeting at a
hard 90-degree edge along y, every face with its own vertex normals (issue 14's rims and
bevels).  The floor's u runs across the edge, the wall's along it, so the tangent turns by
90 deg at the edge.  The wall's v is continuous with the floor's across the edge (one chart,
`--wall continuous`) or mirrored (`--wall mirrored`: a chart of its own).
  fold_mesh.py --wall continuous|mirrored OUT.obj"""
import argparse


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall", choices=("continuous", "mirrored"), required=True)
    ap.add_argument("out")
    a = ap.parse_args()
    sz = -0.2 if a.wall == "continuous" else 0.2

    def uv_floor(x, y, z):
        return (0.5 + 0.2 * x + 0.1 * y, 0.1 + 0.2 * y)

    def uv_wall(x, y, z):
        return (0.5 + 0.1 * y, 0.1 + 0.2 * y + sz * z)

    floor = [(-2, 0, 0), (0, 0, 0), (0, 2, 0), (-2, 2, 0)]
    wall = [(0, 0, 0), (0, 0, 2), (0, 2, 2), (0, 2, 0)]
    V, T, N, F = [], [], [], []
    for quad, uv, n in ((floor, uv_floor, (0, 0, 1)), (wall, uv_wall, (-1, 0, 0))):
        b = len(V)
        for p in quad:
            V.append(p)
            T.append(uv(*p))
            N.append(n)
        F += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    with open(a.out, "w") as f:
        f.writelines("v %g %g %g\n" % v for v in V)
        f.writelines("vt %g %g\n" % t for t in T)
        f.writelines("vn %g %g %g\n" % n for n in N)
        f.writelines("f %d/%d/%d %d/%d/%d %d/%d/%d\n" % tuple(j + 1 for j in t for _ in range(3)) for t in F)


if __name__ == "__main__":
    main()
