#!/usr/bin/env python3
"""Writes a conical funnel as an ASCII STL, wound to face its axis (grains inside):
a cylinder of radius R from y = top down to y = 0, then a cone down to the outlet radius r0 at
the given slope from the horizontal, both open; with --outlet-y the whole funnel is shifted so
that the outlet lies at that height instead. Usage:
  scripts/funnel_stl.py OUT.stl [--radius 0.05] [--outlet 0.015] [--slope 55] [--top 0.15]
                                [--segments 48] [--outlet-y Y]"""
import argparse
import math


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--radius", type=float, default=0.05, help="m, the cylinder's radius")
    ap.add_argument("--outlet", type=float, default=0.015, help="m, the outlet's radius")
    ap.add_argument("--slope", type=float, default=55.0, help="degrees from the horizontal")
    ap.add_argument("--top", type=float, default=0.15, help="m, the cylinder's top (its bottom is y = 0)")
    ap.add_argument("--segments", type=int, default=48, help="facets around")
    ap.add_argument("--outlet-y", type=float, default=None, help="m, the outlet's height (shifts the funnel)")
    a = ap.parse_args()
    if not (0 < a.outlet < a.radius) or not (0 < a.slope < 90) or a.top <= 0 or a.segments < 3:
        ap.error("need 0 < outlet < radius, 0 < slope < 90, top > 0, segments >= 3")
    bottom = -(a.radius - a.outlet) * math.tan(math.radians(a.slope))
    shift = 0.0 if a.outlet_y is None else a.outlet_y - bottom
    rings = [(a.outlet, bottom + shift), (a.radius, shift), (a.radius, a.top + shift)]
    tris = []
    for (r0, y0), (r1, y1) in zip(rings, rings[1:]):
        for k in range(a.segments):
            t0 = 2 * math.pi * k / a.segments
            t1 = 2 * math.pi * ((k + 1) % a.segments) / a.segments  # the seam welds
            p = lambda r, y, t: (r * math.cos(t), y, r * math.sin(t))
            q = [p(r0, y0, t0), p(r0, y0, t1), p(r1, y1, t1), p(r1, y1, t0)]
            for tri in ((q[0], q[1], q[2]), (q[0], q[2], q[3])):
                u = [tri[1][i] - tri[0][i] for i in range(3)]
                v = [tri[2][i] - tri[0][i] for i in range(3)]
                n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
                c = [sum(x[i] for x in tri) / 3 for i in range(3)]
                # Facing the axis: the normal points from the facet towards (0, y, 0).
                if n[0] * -c[0] + n[2] * -c[2] < 0:
                    tri = (tri[0], tri[2], tri[1])
                tris.append(tri)
    with open(a.out, "w") as f:
        f.write("solid funnel\n")
        for tri in tris:
            f.write("  facet normal 0 0 0\n    outer loop\n")
            for x in tri:
                f.write("      vertex %.9g %.9g %.9g\n" % x)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid funnel\n")


if __name__ == "__main__":
    main()
