#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Reads pelletdem's ParaView output back with VTK's own XML reader and compares it with the
values the writer was given (tests/regression/vtk_output_test.cpp writes them as JSON).

usage: read_vtk.py DIR [EXPECTED_JSON]   (default DIR/expected.json)
exit status: 0 all checks pass, 1 some check failed (each one printed), 2 cannot run (no VTK,
bad arguments).

Needs VTK's Python modules (Debian: python3-paraview, which scripts/setup installs, or
python3-vtk9, which conflicts with it); ParaView's vtkPVDReader is not in plain VTK, so the .pvd
collections are read with xml.etree and every file they list with vtkXMLPolyDataReader.
"""
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkCommonCore import (VTK_DOUBLE, VTK_INT, VTK_UNSIGNED_INT,
                                          VTK_UNSIGNED_SHORT, vtkIdList, vtkOutputWindow,
                                          vtkStringOutputWindow)
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError as e:
    print(f"read_vtk.py: cannot import VTK ({e}); install the Debian package python3-paraview "
          "(scripts/setup does)", file=sys.stderr)
    sys.exit(2)

failures = []


def fail(msg):
    failures.append(msg)


# Any error or warning VTK prints while reading counts as a failure.
vtk_log = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(vtk_log)


def read_pvd(path):
    """[(timestep text, file)] of a ParaView collection, in file order."""
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail(f"{path}: not a VTK Collection")
        return []
    coll = root.find("Collection")
    if coll is None:
        fail(f"{path}: no <Collection>")
        return []
    return [(d.get("timestep"), d.get("file")) for d in coll.findall("DataSet")]


def read_vtp(path):
    if not os.path.isfile(path):
        fail(f"{path}: missing")
        return None
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    text = vtk_log.GetOutput()
    if text:
        fail(f"{path}: VTK reported: {text.strip()}")
        vtk_log.Initialize()
    pd = r.GetOutput()
    if pd is None:
        fail(f"{path}: no output")
    return pd


def array(data, name, vtk_type, ncomp, ntuples, where):
    a = data.GetArray(name)
    if a is None:
        fail(f"{where}: no array {name}")
        return None
    if a.GetDataType() != vtk_type:
        fail(f"{where}: {name} is {a.GetDataTypeAsString()}")
    if a.GetNumberOfComponents() != ncomp:
        fail(f"{where}: {name} has {a.GetNumberOfComponents()} components, expected {ncomp}")
    if a.GetNumberOfTuples() != ntuples:
        fail(f"{where}: {name} has {a.GetNumberOfTuples()} tuples, expected {ntuples}")
        return None
    return a


def values(a):
    n, c = a.GetNumberOfTuples(), a.GetNumberOfComponents()
    if c == 1:
        return [a.GetValue(i) for i in range(n)]
    return [list(a.GetTuple(i)) for i in range(n)]


def compare(got, want, name, where):
    """Exact comparison (the files hold the very doubles and integers that were written)."""
    if len(got) != len(want):
        fail(f"{where}: {name}: {len(got)} values, expected {len(want)}")
        return
    bad = [i for i, (g, w) in enumerate(zip(got, want)) if g != w]
    if bad:
        i = bad[0]
        fail(f"{where}: {name}: {len(bad)} wrong values, first row {i}: {got[i]} != {want[i]}")


def cells(cell_array):
    out, ids = [], vtkIdList()
    cell_array.InitTraversal()
    while cell_array.GetNextCell(ids):
        out.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
    return out


def check_time(pd, want, where):
    a = pd.GetFieldData().GetArray("TimeValue")
    if a is None or a.GetNumberOfTuples() != 1:
        fail(f"{where}: no TimeValue field data")
    elif a.GetValue(0) != want:
        fail(f"{where}: TimeValue {a.GetValue(0)} != {want}")


def check_particles(pd, f, where):
    n = f["n"]
    if pd.GetNumberOfPoints() != n:
        fail(f"{where}: {pd.GetNumberOfPoints()} points, expected {n}")
        return
    verts = cells(pd.GetVerts())
    if verts != [[i] for i in range(n)]:
        fail(f"{where}: expected one vertex cell per point, got {len(verts)} cells")
    if pd.GetNumberOfPolys() or pd.GetNumberOfLines() or pd.GetNumberOfStrips():
        fail(f"{where}: particle file has polygons, lines or strips")
    compare([list(pd.GetPoint(i)) for i in range(n)], f["points"], "points", where)
    pdata = pd.GetPointData()
    for name, vtk_type, ncomp in (("radius", VTK_DOUBLE, 1), ("velocity", VTK_DOUBLE, 3),
                                  ("angular_velocity", VTK_DOUBLE, 3), ("force", VTK_DOUBLE, 3),
                                  ("id", VTK_UNSIGNED_INT, 1), ("material", VTK_UNSIGNED_SHORT, 1),
                                  ("class", VTK_INT, 1), ("diameter_mm", VTK_DOUBLE, 1),
                                  ("category", VTK_INT, 1)):
        a = array(pdata, name, vtk_type, ncomp, n, where)
        if a is not None:
            compare(values(a), f[name], name, where)


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def check_walls(pd, f, where, cylinder_angles):
    """Triangle counts and ids; every shape's triangles where they belong, facing outwards."""
    nt = f["triangles"]
    if pd.GetNumberOfPolys() != nt:
        fail(f"{where}: {pd.GetNumberOfPolys()} triangles, expected {nt}")
        return
    if pd.GetNumberOfVerts() or pd.GetNumberOfLines() or pd.GetNumberOfStrips():
        fail(f"{where}: wall file has vertices, lines or strips")
    tris = cells(pd.GetPolys())
    if any(len(t) != 3 for t in tris):
        fail(f"{where}: a polygon is not a triangle")
        return
    cdata = pd.GetCellData()
    cols = {}
    for name in ("wall_id", "wall_kind", "wall_index"):
        a = array(cdata, name, VTK_INT, 1, nt, where)
        if a is None:
            return
        cols[name] = values(a)
    compare(cols["wall_id"], f["wall_id"], "wall_id", where)
    compare(cols["wall_kind"], f["wall_kind"], "wall_kind", where)
    compare(cols["wall_index"], f["wall_index"], "wall_index", where)
    pts = [list(pd.GetPoint(i)) for i in range(pd.GetNumberOfPoints())]

    def of(kind, index):
        return [t for t, k, i in zip(tris, cols["wall_kind"], cols["wall_index"])
                if k == kind and i == index]

    def normal(t):
        return cross(sub(pts[t[1]], pts[t[0]]), sub(pts[t[2]], pts[t[0]]))

    def centroid(t):
        return [sum(pts[k][c] for k in t) / 3.0 for c in range(3)]

    def facing(ts, outward, what):
        """outward(t): the direction triangle t must face."""
        for t in ts:
            nrm = normal(t)
            if dot(nrm, nrm) == 0.0:
                fail(f"{where}: {what}: degenerate triangle {t}")
            elif dot(nrm, outward(t)) <= 0.0:
                fail(f"{where}: {what}: triangle {t} faces inwards")
                return

    for i, w in enumerate(f["planes"]):
        ts, what = of(0, i), f"plane {i}"
        n = unit(w["normal"])
        corners = sorted({k for t in ts for k in t})
        if len(ts) != 2 or len(corners) != 4:
            fail(f"{where}: {what}: {len(ts)} triangles on {len(corners)} points")
            continue
        mid = [sum(pts[k][c] for k in corners) / 4.0 for c in range(3)]
        for c in range(3):
            if not close(mid[c], w["square_center"][c]):
                fail(f"{where}: {what}: square centred at {mid}, expected {w['square_center']}")
                break
        for k in corners:
            d = sub(pts[k], w["point"])
            if abs(dot(d, n)) > 1e-12:
                fail(f"{where}: {what}: corner {pts[k]} off the plane")
            e = sub(pts[k], mid)
            if not close(math.sqrt(dot(e, e)), w["size"] / math.sqrt(2.0)):
                fail(f"{where}: {what}: corner {pts[k]} not at half the diagonal of the square")
        facing(ts, lambda t: n, what)
    for i, w in enumerate(f["rects"]):
        ts, what = of(1, i), f"rectangle {i}"
        if len(ts) != 2:
            fail(f"{where}: {what}: {len(ts)} triangles")
            continue
        n, u = w["normal"], w["u"]
        v = cross(n, u)
        for k in {k for t in ts for k in t}:
            d = sub(pts[k], w["center"])
            if (abs(dot(d, n)) > 1e-12 or not close(abs(dot(d, u)), w["half_u"])
                    or not close(abs(dot(d, v)), w["half_v"])):
                fail(f"{where}: {what}: {pts[k]} is not a corner")
        facing(ts, lambda t: n, what)
    for i, w in enumerate(f["boxes"]):
        ts, what = of(2, i), f"box {i}"
        if len(ts) != 12:
            fail(f"{where}: {what}: {len(ts)} triangles")
            continue
        used = {k for t in ts for k in t}
        for c in range(3):
            got = (min(pts[k][c] for k in used), max(pts[k][c] for k in used))
            if got != (w["min"][c], w["max"][c]):
                fail(f"{where}: {what}: extent {got} along axis {c}")
        centre = [(w["min"][c] + w["max"][c]) / 2.0 for c in range(3)]
        facing(ts, lambda t: sub(centroid(t), centre), what)
        # Together the faces cover each of the six sides once: area 2 (ab + bc + ca).
        e = sub(w["max"], w["min"])
        area = sum(math.sqrt(dot(normal(t), normal(t))) / 2.0 for t in ts)
        if not close(area, 2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]), 1e-9):
            fail(f"{where}: {what}: surface area {area}")
    for i, w in enumerate(f["cylinders"]):
        ts, what = of(3, i), f"cylinder {i}"
        if len(ts) != 4 * w["facets"]:
            fail(f"{where}: {what}: {len(ts)} triangles, expected {4 * w['facets']}")
            continue
        a, c, rad, h = unit(w["axis"]), w["center"], w["radius"], w["half_length"]
        e1 = unit(cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0]))
        e2 = cross(a, e1)
        ring = {}
        for k in sorted({k for t in ts for k in t}):
            d = sub(pts[k], c)
            ax = dot(d, a)
            r = [d[j] - a[j] * ax for j in range(3)]
            rl = math.sqrt(dot(r, r))
            if not close(abs(ax), h):
                fail(f"{where}: {what}: point {pts[k]} not on an end")
            elif rl > 1e-12:
                if not close(rl, rad):
                    fail(f"{where}: {what}: ring point {pts[k]} at radius {rl}")
                ring[k] = math.atan2(dot(r, e2), dot(r, e1))
        if len(ring) != 2 * w["facets"]:
            fail(f"{where}: {what}: {len(ring)} ring points, expected {2 * w['facets']}")

        def out(t):
            d = sub(centroid(t), c)
            ax = dot(d, a)
            if close(abs(ax), h):  # an end cap
                return [a[j] * ax for j in range(3)]
            return [d[j] - a[j] * ax for j in range(3)]

        facing(ts, out, what)
        # The tessellation turns by omega t: every ring point, followed through the frames by its
        # index, has turned by omega (t - t0) since the first frame.
        first = cylinder_angles.setdefault(i, (f["time"], ring))
        for k, phi in ring.items():
            if k not in first[1]:
                fail(f"{where}: {what}: ring point {k} not in the first frame")
                break
            turn = w["omega"] * (f["time"] - first[0])
            diff = math.remainder(phi - first[1][k] - turn, 2.0 * math.pi)
            if abs(diff) > 1e-9:
                fail(f"{where}: {what}: ring point {k} turned by {phi - first[1][k]}, "
                     f"expected {turn} (mod 2 pi)")
                break
    for i, w in enumerate(f["meshes"]):
        ts, what = of(4, i), f"mesh {i}"
        if len(ts) != len(w["triangles"]):
            fail(f"{where}: {what}: {len(ts)} triangles, expected {len(w['triangles'])}")
            continue
        for t, want in zip(ts, w["triangles"]):
            got = [pts[k] for k in t]
            exp = [w["vertices_now"][k] for k in want]
            if got != exp:
                fail(f"{where}: {what}: triangle {want} drawn at {got}, expected {exp}")
                break


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    root = sys.argv[1]
    expected_path = sys.argv[2] if len(sys.argv) == 3 else os.path.join(root, "expected.json")
    with open(expected_path) as fh:
        expected = json.load(fh)
    nfiles = 0
    for series in expected["series"]:
        pvd = os.path.join(root, series["pvd"])
        if not os.path.isfile(pvd):
            fail(f"{pvd}: missing")
            continue
        try:
            listed = read_pvd(pvd)
        except ET.ParseError as e:
            fail(f"{pvd}: not valid XML: {e}")
            continue
        frames = series["frames"]
        if [f for _, f in listed] != [f["file"] for f in frames]:
            fail(f"{pvd}: lists {[f for _, f in listed]}, expected "
                 f"{[f['file'] for f in frames]}")
            continue
        cylinder_angles = {}
        for (timestep, _), f in zip(listed, frames):
            where = f"{series['pvd']}: {f['file']}"
            if timestep is None or float(timestep) != f["time"]:
                fail(f"{where}: timestep {timestep}, expected {f['time']!r}")
            pd = read_vtp(os.path.join(root, f["file"]))
            nfiles += 1
            if pd is None:
                continue
            check_time(pd, f["time"], where)
            if series["kind"] == "particles":
                check_particles(pd, f, where)
            else:
                check_walls(pd, f, where, cylinder_angles)
    for msg in failures[:50]:
        print("FAIL", msg)
    if failures:
        print(f"read_vtk.py: {len(failures)} failed checks", file=sys.stderr)
        return 1
    print(f"read_vtk.py: {nfiles} files in {len(expected['series'])} series read back by VTK "
          f"{__import__('vtkmodules.vtkCommonCore').vtkCommonCore.vtkVersion.GetVTKVersion()}, "
          "all values match")
    return 0


if __name__ == "__main__":
    sys.exit(main())
