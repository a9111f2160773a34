#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Write a closed N-facet roll (a prism around a circle) as an ASCII STL file, or with --open
its mantle alone (a tube, open at both ends: the angle-of-repose rig's hollow cylinder).

The triangulation is the engine's make_cylinder_mesh (src/geometry/mesh.cpp): vertices on the
circle, each side quad split into two triangles, each end cap a fan around its centre, all wound
counter-clockwise seen from outside. The axis runs along x through the origin, as a CAD export of
a roll often has it; a case file turns and places it ([[wall]] type = "mesh": scale,
rotate_z_deg, translate).

    scripts/make_roll_stl.py --facets 50 --radius 37.5 --length 140 cases/meshes/roll50.stl
    scripts/make_roll_stl.py --open --axis z --facets 64 --radius 97.5 --length 300 \
        --name tube195 cases/meshes/tube195.stl

With --axis z the axis runs along z instead, from z = 0 to z = length (a tube standing on a plate).

Lengths are written as given (millimetres above: use scale = 0.001 in the case).
"""
import argparse
import math


def roll_triangles(facets, radius, length, caps=True):
    half = 0.5 * length

    # Ring vertex i at angle 2 pi i / N in the (y, z) plane: y = cos, z = sin (the frame
    # make_cylinder_mesh picks for an axis along x).
    def ring(i, x):
        phi = 2.0 * math.pi * i / facets
        return (x, radius * math.cos(phi), radius * math.sin(phi))

    bottom_c, top_c = (-half, 0.0, 0.0), (half, 0.0, 0.0)
    tris = []
    for i in range(facets):
        j = (i + 1) % facets
        b0, b1, t0, t1 = ring(i, -half), ring(j, -half), ring(i, half), ring(j, half)
        tris.append((b0, b1, t1))  # side quad, outward winding
        tris.append((b0, t1, t0))
        if caps:
            tris.append((bottom_c, b1, b0))  # end cap at -x, normal -x
            tris.append((top_c, t0, t1))  # end cap at +x, normal +x
    return tris


def standing(v, length):
    """(x, y, z) of a roll along x to the same shape along z, from z = 0 up (right-handed)."""
    x, y, z = v
    return (y, z, x + 0.5 * length)


def normal(a, b, c):
    u = [b[k] - a[k] for k in range(3)]
    v = [c[k] - a[k] for k in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    length = math.sqrt(sum(x * x for x in n))
    return tuple(x / length for x in n)


def fmt(x):
    s = "%.6f" % x
    return "0.000000" if s == "-0.000000" else s  # one spelling per coordinate, so vertices weld


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("output")
    p.add_argument("--facets", type=int, default=50)
    p.add_argument("--radius", type=float, default=37.5)
    p.add_argument("--length", type=float, default=140.0)
    p.add_argument("--name", default=None)
    p.add_argument("--open", action="store_true", help="the mantle only, no end caps (a tube)")
    p.add_argument("--axis", choices=["x", "z"], default="x")
    a = p.parse_args()
    if a.facets < 3 or a.radius <= 0 or a.length <= 0:
        p.error("need at least 3 facets and a positive radius and length")
    name = a.name or "roll%d" % a.facets
    lines = ["solid " + name]
    for t in roll_triangles(a.facets, a.radius, a.length, caps=not a.open):
        if a.axis == "z":
            t = tuple(standing(v, a.length) for v in t)
        lines.append("  facet normal " + " ".join(fmt(x) for x in normal(*t)))
        lines.append("    outer loop")
        for v in t:
            lines.append("      vertex " + " ".join(fmt(x) for x in v))
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid " + name)
    with open(a.output, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
