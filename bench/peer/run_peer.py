#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Peer benchmark: pelletdem against LIGGGHTS 3.8 on the same periodic roller-screen slice.

Generates one case for both codes (20 rolls of 75 mm at 80 rpm, 13 gaps of 8.8 mm, 3 of 14 mm,
3 of 18 mm, 15 deg by tilted gravity, x = roll axis periodic), fills it from empty, times a window
after the fill at 1 and 2 threads / MPI ranks and prints one table of speeds and stream splits.
Python standard library only. See bench/peer/README.md.

    python3 bench/peer/run_peer.py --quick          # smoke test, ~1-2 min
    python3 bench/peer/run_peer.py                  # full run (widths 0.1,0.3; see README)
"""

import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

DT = 1.0e-4                 # s, both codes
N_FACETS = 50               # facets around a mesh roll
N_ROLLS = 20
# Gap counts per section of base_case.toml's `order` (the brief: 13 x 8.8, 3 x 14, 3 x 18 mm).
SECTION_GAP_COUNTS = {"undersize": 13, "onsize_14": 3, "onsize_18": 3}
FEED_KG_S_PER_M = 20.0      # 36 kg/s per 1.8 m screen (base case: 130 t/h = 36.1 kg/s)
FEED_VEL = (0.0, 0.3, -0.3)  # m/s, y downhill
FEED_INTERVAL = 0.05        # s between insertion batches (LIGGGHTS insert_every 500)
FIRST_ROLL_Y = 0.05         # m, axis of roll 1 (back plate at y = 0), as the reference
INS_BOX_YZ = ((0.01, 0.17), (0.06, 0.16))   # insertion box over rolls 1-2 (y, z), as the reference
DOMAIN_Y_MIN, DOMAIN_Z = -0.02, (-0.06, 0.30)
DOMAIN_Y_PAST_LAST = 0.25   # m of domain past the last roll axis (oversize falls below z = 0 there)
# Plant size distribution as 6 discrete classes by mass (reference table, liggghts-peer.md).
PSD_MM = [5.9, 8.4, 9.4, 11.25, 14.25, 18.0]
PSD_MASS_PCT = [2.2, 2.8, 4.2, 29.6, 48.6, 12.6]
D50_MM = 13.3               # pellet used for the SJKR k mapping (reference)
STREAMS = ["undersize", "onsize", "oversize"]
# LIGGGHTS seeds (must be primes > 10000)
SEED_INS, SEED_PDD = 86028157, 32452843
SEED_PTS = [15485863, 49979687, 67867967, 104395301, 122949829, 141650939]
LIG_SKIN = 0.005            # m, reference's best
LIG_MIN_RESTITUTION = 0.051  # LIGGGHTS refuses e <= 0.05

T0 = time.monotonic()


def log(msg):
    print(f"[{time.monotonic() - T0:8.1f} s] {msg}", flush=True)


def fnum(x):
    """A float for TOML / LIGGGHTS decks: round-trip exact, always with a decimal point."""
    s = repr(float("%.12g" % x))
    return s if ("." in s or "e" in s or "inf" in s or "nan" in s) else s + ".0"


# ----------------------------------------------------------------------------------- inputs

def load_inputs():
    base = tomllib.loads((REPO / "cases" / "base_case.toml").read_text())
    mats = tomllib.loads((REPO / "data" / "materials.toml").read_text())
    scr = base["screen"]
    sections = []
    for name in scr["order"]:
        sec = scr["sections"][name]
        stream = sec.get("stream", name)
        stream = "onsize" if stream.startswith("onsize") else stream
        sections.append({"name": name, "gap_mm": float(sec["gap_mm"]),
                         "count": SECTION_GAP_COUNTS[name], "stream": stream})
    geo_in = {
        "inclination_deg": float(scr.get("inclination_deg", 15.0)),
        "roll_d": float(scr.get("roll_diameter_mm", 75.0)) * 1e-3,
        "rpm": float(scr.get("speed_rpm", 80.0)),
        "sections": sections,
    }
    by_name = {m["name"]: dict(m) for m in mats["material"]}
    for m in by_name.values():
        if "youngs_modulus" in m:
            m["E"] = float(m["youngs_modulus"])
        else:
            m["E"] = 2.0 * float(m["shear_modulus"]) * (1.0 + float(m["poisson"]))
    inter = {}
    for it in mats["interaction"]:
        inter[tuple(sorted(it["pair"]))] = it
    return geo_in, by_name, inter, mats


def psd_check():
    """The 6 classes reproduce the plant curve (data/feed_psd_plant.csv) at 8, 10, 12.5, 16, 20 mm."""
    assert abs(sum(PSD_MASS_PCT) - 100.0) < 1e-9
    rows = [l.split(",") for l in (REPO / "data" / "feed_psd_plant.csv").read_text().split()[1:]]
    curve = {float(d): float(p) for d, p in rows}
    for d_cut in (8.0, 10.0, 12.5, 16.0, 20.0):
        passing = sum(p for d, p in zip(PSD_MM, PSD_MASS_PCT) if d < d_cut)
        assert abs(passing - curve[d_cut]) < 1e-6, (d_cut, passing, curve[d_cut])


def geometry(geo_in, width):
    d = geo_in["roll_d"]
    gaps, gap_stream = [], []
    for s in geo_in["sections"]:
        gaps += [s["gap_mm"] * 1e-3] * s["count"]
        gap_stream += [s["stream"]] * s["count"]
    assert len(gaps) == N_ROLLS - 1
    ys = [FIRST_ROLL_Y]
    for g in gaps:
        ys.append(ys[-1] + d + g)
    # stream boundaries at roll axes: undersize up to the axis after the last 8.8 mm gap, etc.
    n_under = sum(1 for s in gap_stream if s == "undersize")
    assert gap_stream == ["undersize"] * n_under + ["onsize"] * (len(gaps) - n_under)
    y_lo, y_hi = DOMAIN_Y_MIN, ys[-1] + DOMAIN_Y_PAST_LAST
    theta = math.radians(geo_in["inclination_deg"])
    return {
        "W": width, "R": 0.5 * d, "D": d, "rpm": geo_in["rpm"], "roll_y": ys, "gaps": gaps,
        "gap_stream": gap_stream,
        "stream_y": {"undersize": (y_lo, ys[n_under]), "onsize": (ys[n_under], ys[-1]),
                     "oversize": (ys[-1], y_hi)},
        "dom_min": (0.0, y_lo, DOMAIN_Z[0]), "dom_max": (width, y_hi, DOMAIN_Z[1]),
        "g_vec": (0.0, 9.81 * math.sin(theta), -9.81 * math.cos(theta)),
        "g_dir": (0.0, math.sin(theta), -math.cos(theta)),
        "feed_kg_s": FEED_KG_S_PER_M * width,
        "ins_min": (0.0, INS_BOX_YZ[0][0], INS_BOX_YZ[1][0]),
        "ins_max": (width, INS_BOX_YZ[0][1], INS_BOX_YZ[1][1]),
    }


def contact_params(mats, inter, sjkr_pulloff, mur_pp_factor):
    """Pellet/steel parameters for both codes, with the reference's SJKR k mapping."""
    p, s = mats["pellet"], mats["steel"]
    pp, ps = inter[("pellet", "pellet")], inter[("pellet", "steel")]

    def estar(a, b):
        return 1.0 / ((1 - a["poisson"] ** 2) / a["E"] + (1 - b["poisson"] ** 2) / b["E"])

    r50 = 0.5 * D50_MM * 1e-3
    e_pp, e_ps = estar(p, p), estar(p, s)
    rs_pp, rs_ps = 0.5 * r50, r50       # two d50 pellets; d50 pellet on a flat wall

    def k_sjkr(gamma, es, rs):
        # SJKR F = k*A (A ~ 2 pi R* delta) on Hertz: the largest net attraction is
        # F_max = (2/3) pi^3 k^3 R*^2 / E*^2; set it to sjkr_pulloff * pi * gamma * R*.
        return (sjkr_pulloff * 3.0 * gamma * es ** 2 / (2.0 * math.pi ** 2 * rs)) ** (1.0 / 3.0)

    lig = {
        "E": (p["E"], s["E"]), "nu": (p["poisson"], s["poisson"]),
        "e": (max(pp["restitution"], LIG_MIN_RESTITUTION), ps["restitution"], ps["restitution"]),
        "mu": (pp.get("static_friction", 0.0), ps.get("static_friction", 0.0),
               ps.get("static_friction", 0.0)),
        "mur": (mur_pp_factor * pp.get("rolling_friction", 0.0), ps.get("rolling_friction", 0.0),
                ps.get("rolling_friction", 0.0)),
        "k": (k_sjkr(pp.get("surface_energy", 0.0), e_pp, rs_pp),
              k_sjkr(ps.get("surface_energy", 0.0), e_ps, rs_ps)),
        "density": p["density"],
    }
    lig["k"] = (lig["k"][0], lig["k"][1], lig["k"][1])
    if abs(sjkr_pulloff - 1.5) < 1e-12 and abs(pp.get("surface_energy", 0) - 1.5) < 1e-12:
        # the reference's numbers (liggghts-peer.md): 8.40e4 and 7.34e4 J/m3
        assert abs(lig["k"][0] / 8.40e4 - 1) < 0.005 and abs(lig["k"][1] / 7.34e4 - 1) < 0.005, lig["k"]
    return {"pellet": p, "steel": s, "pp": pp, "ps": ps, "lig": lig,
            "estar_pp": e_pp, "estar_ps": e_ps}


# ----------------------------------------------------------------------------------- STL

def stl_text(name, tris):
    out = [f"solid {name}"]
    for a, b, c in tris:
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        ln = math.sqrt(sum(x * x for x in n))
        n = [x / ln + 0.0 if abs(x / ln) > 1e-15 else 0.0 for x in n]
        out.append("  facet normal %.9e %.9e %.9e" % tuple(n))
        out.append("    outer loop")
        for p in (a, b, c):
            out.append("      vertex %.12e %.12e %.12e" % tuple(0.0 if abs(x) < 1e-15 else x for x in p))
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def roll_tris(radius, width, facets):
    """Open cylinder along x, x in [0, width], axis through y = z = 0: `facets` flat faces around,
    one segment along x (2 triangles per face), vertices on the circle, normals outward."""
    def ring(i, x):
        phi = 2.0 * math.pi * (i % facets) / facets
        return (x, radius * math.cos(phi), radius * math.sin(phi))
    tris = []
    for i in range(facets):
        p0, p1, q0, q1 = ring(i, 0.0), ring(i + 1, 0.0), ring(i, width), ring(i + 1, width)
        tris.append((p0, p1, q1))
        tris.append((p0, q1, q0))
    return tris


def rect_z0_tris(width, y0, y1):
    a, b, c, d = (0.0, y0, 0.0), (width, y0, 0.0), (width, y1, 0.0), (0.0, y1, 0.0)
    return [(a, b, c), (a, c, d)]


def read_stl_vertices(path):
    return [tuple(float(v) for v in l.split()[1:4])
            for l in path.read_text().splitlines() if l.strip().startswith("vertex")]


# ----------------------------------------------------------------------------------- pelletdem case

def pelletdem_case(geo, cp, variant, fill, timed, interval, mesh_rel):
    W, R = geo["W"], geo["R"]
    p, s, pp, ps = cp["pellet"], cp["steel"], cp["pp"], cp["ps"]
    L = []
    a = L.append
    a(f"# Generated by bench/peer/run_peer.py: peer benchmark against LIGGGHTS (do not edit).")
    a(f"# {W} m periodic slice (x = roll axis) of a 20-roll screen; rolls: {variant}.")
    a("[simulation]")
    a(f"duration = {fnum(fill + timed)}")
    a(f"dt = {fnum(DT)}")
    a(f"gravity = [{', '.join(fnum(x) for x in geo['g_vec'])}]   # 15 deg by tilting gravity")
    a("seed = 1")
    a("")
    a("[domain]")
    a(f"min = [{', '.join(fnum(x) for x in geo['dom_min'])}]")
    a(f"max = [{', '.join(fnum(x) for x in geo['dom_max'])}]")
    a("periodic = [true, false, false]")
    a("")
    a("[contact]")
    a('model = "hertz_mindlin_jkr"')
    a('rolling = "constant_torque"')
    a("")
    for m in (p, s):
        a("[[material]]")
        a(f'name = "{m["name"]}"')
        a(f"poisson = {fnum(m['poisson'])}")
        if "youngs_modulus" in m:
            a(f"youngs_modulus = {fnum(m['youngs_modulus'])}")
        else:
            a(f"shear_modulus = {fnum(m['shear_modulus'])}")
        a(f"density = {fnum(m['density'])}")
        a("")
    for it in (pp, ps):
        a("[[interaction]]")
        a(f'pair = ["{it["pair"][0]}", "{it["pair"][1]}"]')
        for k in ("restitution", "static_friction", "rolling_friction", "surface_energy"):
            if k in it:
                a(f"{k} = {fnum(it[k])}")
        a("")
    a("[[wall]]   # back plate at the feed end")
    a('type = "plane"')
    a("point = [0.0, 0.0, 0.0]")
    a("normal = [0.0, 1.0, 0.0]")
    a('material = "steel"')
    a("")
    for i, y in enumerate(geo["roll_y"]):
        a(f"[[wall]]   # roll {i + 1}: top surface moves +y (downhill)")
        if variant == "cylinder":
            a('type = "cylinder"')
            a(f"center = [{fnum(0.5 * W)}, {fnum(y)}, 0.0]")
            a("axis = [-1.0, 0.0, 0.0]")
            a(f"radius = {fnum(R)}")
            a(f"length = {fnum(W + 0.2)}   # ends outside the periodic box")
            a(f"speed_rpm = {fnum(geo['rpm'])}")
        else:
            a('type = "mesh"')
            a(f'file = "{mesh_rel}"')
            a(f'name = "roll{i + 1:02d}"')
            a(f"translate = [0.0, {fnum(y)}, 0.0]")
            a("rotation_axis = [-1.0, 0.0, 0.0]")
            a(f"rotation_point = [0.0, {fnum(y)}, 0.0]")
            a(f"speed_rpm = {fnum(geo['rpm'])}")
        a('material = "steel"')
        a("")
    a("[[factory]]")
    a('name = "feed"')
    a('material = "pellet"')
    a(f"box_min = [{', '.join(fnum(x) for x in geo['ins_min'])}]")
    a(f"box_max = [{', '.join(fnum(x) for x in geo['ins_max'])}]")
    a(f"mass_rate = {fnum(geo['feed_kg_s'])}")
    a(f"interval = {fnum(FEED_INTERVAL)}")
    a(f"velocity = [{', '.join(fnum(x) for x in FEED_VEL)}]")
    a("size_distribution = { classes_mm = [%s], mass_fractions = [%s] }"
      % (", ".join(fnum(x) for x in PSD_MM), ", ".join(fnum(x / 100.0) for x in PSD_MASS_PCT)))
    a("")
    for name in STREAMS:
        y0, y1 = geo["stream_y"][name]
        a("[[sink]]   # below the line of the roll axes (z = 0)")
        a(f'name = "{name}"')
        a(f"box_min = [0.0, {fnum(y0)}, {fnum(geo['dom_min'][2])}]")
        a(f"box_max = [{fnum(W)}, {fnum(y1)}, 0.0]")
        a("")
    a("[output]")
    a(f"streams_interval = {fnum(interval)}")
    a("vtk_interval = 0.0")
    if timed < fill:   # one particle snapshot at the end of the fill (outside the timed window)
        a('particles_csv = "particles.csv"')
        a(f"particles_interval = {fnum(fill)}")
    return "\n".join(L) + "\n"


# ----------------------------------------------------------------------------------- LIGGGHTS decks

def lig_model():
    return "model hertz tangential history cohesion sjkr rolling_friction cdt"


def lig_deck(geo, cp, stage, wtag, steps, n_thermo, fill_steps):
    """stage 'fill': from empty, ends with write_restart; stage 'timed': read_restart, run."""
    W = geo["W"]
    lg = cp["lig"]
    gd = geo["g_dir"]
    L = []
    a = L.append
    a(f"# Generated by bench/peer/run_peer.py ({stage}, W = {W} m). Do not edit.")
    a("atom_style granular")
    a("atom_modify map array")
    a("boundary p f f")
    a("newton off")
    a("communicate single vel yes")
    a("units si")
    a("processors 1 * 1")
    if stage == "fill":
        lo, hi = geo["dom_min"], geo["dom_max"]
        a(f"region domain block {fnum(lo[0])} {fnum(hi[0])} {fnum(lo[1])} {fnum(hi[1])} "
          f"{fnum(lo[2])} {fnum(hi[2])} units box")
        a("create_box 2 domain")
    else:
        a("read_restart restart.bin")
    a(f"neighbor {fnum(LIG_SKIN)} bin")
    a("neigh_modify delay 0")
    a("soft_particles yes")
    a("hard_particles yes")
    a("# type 1 pellet, type 2 steel (data/materials.toml; see README for the mapping)")
    a(f"fix m1 all property/global youngsModulus peratomtype {fnum(lg['E'][0])} {fnum(lg['E'][1])}")
    a(f"fix m2 all property/global poissonsRatio peratomtype {fnum(lg['nu'][0])} {fnum(lg['nu'][1])}")
    for fid, key, v in (("m3", "coefficientRestitution", lg["e"]),
                        ("m4", "coefficientFriction", lg["mu"]),
                        ("m5", "coefficientRollingFriction", lg["mur"]),
                        ("m6", "cohesionEnergyDensity", lg["k"])):
        a(f"fix {fid} all property/global {key} peratomtypepair 2 "
          f"{'%.6g' % v[0]} {'%.6g' % v[1]} {'%.6g' % v[1]} {'%.6g' % v[2]}")
    a(f"pair_style gran {lig_model()}")
    a("pair_coeff * *")
    a(f"timestep {fnum(DT)}")
    a(f"fix gravi all gravity 9.81 vector {'%.9f' % gd[0]} {'%.9f' % gd[1]} {'%.9f' % gd[2]}")
    a("# rolls: one 50-facet mesh each, spanning the periodic width")
    for i, y in enumerate(geo["roll_y"]):
        a(f"fix roll{i + 1} all mesh/surface file ../../meshes/roll_{wtag}.stl type 2 move 0.0 {fnum(y)} 0.0")
    names = " ".join(f"roll{i + 1}" for i in range(N_ROLLS))
    a(f"fix rolls all wall/gran {lig_model()} mesh n_meshes {N_ROLLS} meshes {names}")
    a(f"fix back all wall/gran {lig_model()} primitive type 2 yplane 0.0")
    period = 60.0 / geo["rpm"]
    for i, y in enumerate(geo["roll_y"]):
        a(f"fix rot{i + 1} all move/mesh mesh roll{i + 1} rotate origin 0.0 {fnum(y)} 0.0 "
          f"axis -1.0 0.0 0.0 period {fnum(period)}")
    a("# stream planes at z = 0 (line of the roll axes), split at roll axes; count downward crossings")
    for name in STREAMS:
        a(f"fix pl_{name} all mesh/surface/planar file ../../meshes/plane_{name}_{wtag}.stl type 2")
        a(f"fix mf_{name} all massflow/mesh mesh pl_{name} vec_side 0.0 0.0 -1.0 count once")
    a("# feed: 6 classes by mass, box over rolls 1-2")
    for k, (dmm, sd) in enumerate(zip(PSD_MM, SEED_PTS)):
        a(f"fix pts{k + 1} all particletemplate/sphere {sd} atom_type 1 density constant "
          f"{fnum(lg['density'])} radius constant {'%.6g' % (0.5e-3 * dmm)}")
    dist = " ".join(f"pts{k + 1} {'%.6g' % (w / 100.0)}" for k, w in enumerate(PSD_MASS_PCT))
    a(f"fix pdd all particledistribution/discrete/massbased {SEED_PDD} {len(PSD_MM)} {dist}")
    lo, hi = geo["ins_min"], geo["ins_max"]
    a(f"region ins block {fnum(lo[0])} {fnum(hi[0])} {fnum(lo[1])} {fnum(hi[1])} "
      f"{fnum(lo[2])} {fnum(hi[2])} units box")
    n_ins = int(round(FEED_INTERVAL / DT))
    # first batch at step n_ins (t = 0.05 s) as pelletdem's factory; after the restart the fix
    # keeps its schedule (no 'start')
    start = f" start {n_ins}" if stage == "fill" else ""
    a(f"fix ins all insert/rate/region seed {SEED_INS} distributiontemplate pdd nparticles INF "
      f"massrate {fnum(geo['feed_kg_s'])} insert_every {n_ins}{start} "
      f"overlapcheck yes all_in yes vel constant {' '.join(fnum(v) for v in FEED_VEL)} region ins")
    a("fix integr all nve/sphere")
    if stage == "fill":
        nts = 1000 if fill_steps % 1000 == 0 else n_thermo
        a(f"fix ts all check/timestep/gran {nts} 0.5 0.5")
    a("variable nat equal atoms")
    a("variable mass equal mass(all)")
    a("variable ycm equal xcm(all,y)")
    a("variable vycm equal vcm(all,y)")
    a(f"fix avn all ave/time 1 {n_thermo} {n_thermo} v_nat")
    a("thermo_style custom step atoms f_avn v_mass v_ycm v_vycm "
      + " ".join(f"f_mf_{n}[1]" for n in STREAMS) + " cpu")
    a(f"thermo {n_thermo}")
    a("thermo_modify lost ignore norm no flush yes")
    if stage == "fill":   # one snapshot at the end of the fill (and an empty one at step 0)
        a(f"dump snap all custom {steps} fill_end.dump id radius x y z vx vy vz")
    a(f"run {steps}")
    if stage == "fill":
        a("undump snap")
        a("write_restart restart.bin")
        a("variable ray equal f_ts[1]")
        a("variable hz equal f_ts[2]")
        a('print "PEER_TIMESTEP dt/rayleigh ${ray} dt/hertz ${hz}"')
    return "\n".join(L) + "\n"


# ----------------------------------------------------------------------------------- checks

def verify_geometry(geo, pd_cases, lig_deck_text, roll_stl, plane_stls):
    """Roll axes, surface gaps and streams as generated (read back from the files)."""
    R, W = geo["R"], geo["W"]
    want_gaps = geo["gaps"]
    # the list itself: 13 x 8.8, 3 x 14, 3 x 18 mm
    assert [round(g * 1e3, 6) for g in want_gaps] == [8.8] * 13 + [14.0] * 3 + [18.0] * 3, want_gaps

    def check_axes(ys, what):
        assert len(ys) == N_ROLLS, (what, len(ys))
        assert abs(ys[0] - FIRST_ROLL_Y) < 1e-12, what
        for k in range(N_ROLLS - 1):
            surf_gap = (ys[k + 1] - R) - (ys[k] + R)
            assert abs(surf_gap - want_gaps[k]) < 1e-9, (what, k, surf_gap, want_gaps[k])

    for variant, text in pd_cases.items():
        case = tomllib.loads(text)
        walls = case["wall"][1:]
        assert case["wall"][0]["type"] == "plane"
        if variant == "cylinder":
            assert all(w["type"] == "cylinder" and w["radius"] == R and w["axis"] == [-1.0, 0.0, 0.0]
                       and w["center"][2] == 0.0 and w["speed_rpm"] == geo["rpm"] for w in walls)
            ys = [w["center"][1] for w in walls]
        else:
            assert all(w["type"] == "mesh" and w["translate"][1] == w["rotation_point"][1]
                       and w["rotation_axis"] == [-1.0, 0.0, 0.0] for w in walls)
            ys = [w["translate"][1] for w in walls]
        check_axes(ys, f"pelletdem {variant}")
        sinks = {s["name"]: s for s in case["sink"]}
        n_under = 13
        assert abs(sinks["undersize"]["box_max"][1] - ys[n_under]) < 1e-12
        assert abs(sinks["onsize"]["box_min"][1] - ys[n_under]) < 1e-12
        assert abs(sinks["onsize"]["box_max"][1] - ys[-1]) < 1e-12
        assert abs(sinks["oversize"]["box_min"][1] - ys[-1]) < 1e-12
        assert case["simulation"]["dt"] == DT
    ys = [float(m.group(1)) for m in
          re.finditer(r"^fix roll\d+ all mesh/surface file \S+ type 2 move 0\.0 (\S+) 0\.0$",
                      lig_deck_text, re.M)]
    check_axes(ys, "LIGGGHTS")
    orig = [float(m.group(1)) for m in
            re.finditer(r"^fix rot\d+ all move/mesh mesh roll\d+ rotate origin 0\.0 (\S+) 0\.0", lig_deck_text, re.M)]
    assert orig == ys
    # the STL: 50 faces around (100 triangles), vertices on the circle, x in [0, W]
    v = read_stl_vertices(roll_stl)
    assert len(v) == 3 * 2 * N_FACETS
    assert all(abs(math.hypot(p[1], p[2]) - R) < 1e-9 for p in v)
    assert abs(min(p[0] for p in v)) < 1e-12 and abs(max(p[0] for p in v) - W) < 1e-12
    angles = sorted({round(math.atan2(p[2], p[1]), 9) for p in v})
    assert len(angles) == N_FACETS
    # faceted rolls: the gap between two facet midpoints is up to 2R(1 - cos(pi/N)) wider
    for name, path in plane_stls.items():
        pv = read_stl_vertices(path)
        y0, y1 = geo["stream_y"][name]
        assert all(p[2] == 0.0 for p in pv)
        assert abs(min(p[1] for p in pv) - max(y0, geo["dom_min"][1] + 1e-3)) < 1e-12
        assert abs(max(p[1] for p in pv) - min(y1, geo["dom_max"][1] - 1e-3)) < 1e-12


# ----------------------------------------------------------------------------------- running

REPORT_ONLY = False


def run_logged(cmd, cwd, logfile, what, env=None):
    if REPORT_ONLY:
        log(f"reading {what}  (log: {os.path.relpath(logfile, REPO)})")
        return (0 if Path(logfile).exists() else 1), float("nan")
    log(f"start  {what}  (log: {os.path.relpath(logfile, REPO)})")
    t = time.monotonic()
    with open(logfile, "w") as f:
        f.write("# " + " ".join(str(c) for c in cmd) + "\n")
        f.flush()
        rc = subprocess.call([str(c) for c in cmd], cwd=cwd, stdout=f, stderr=subprocess.STDOUT, env=env)
    el = time.monotonic() - t
    log(f"{'done ' if rc == 0 else 'FAILED'}  {what}  in {el:.1f} s" + ("" if rc == 0 else f" (exit {rc})"))
    return rc, el


def ensure_liggghts():
    if shutil.which("liggghts"):
        return True
    log("liggghts not found: apt-get install -y liggghts")
    pre = [] if os.geteuid() == 0 else (["sudo"] if shutil.which("sudo") else [])
    subprocess.call(pre + ["apt-get", "update"])
    subprocess.call(pre + ["apt-get", "install", "-y", "liggghts"])
    return shutil.which("liggghts") is not None


def mpirun_cmd(np_, deck, logname, extra):
    cmd = ["mpirun"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    cmd += extra + ["-np", str(np_), "liggghts", "-in", deck, "-log", logname]
    return cmd


# ----------------------------------------------------------------------------------- parsing

def read_csv(path):
    lines = path.read_text().strip().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, l.split(","))) for l in lines[1:]]


def row_at(rows, key, t, tol):
    best = min(rows, key=lambda r: abs(float(r[key]) - t))
    if abs(float(best[key]) - t) > tol:
        raise ValueError(f"no row at {key} = {t} (nearest {best[key]})")
    return best


def sub_rates(times, cum, t0, t1, k):
    """Rates over k equal sub-windows of [t0, t1] from a cumulative series (times ascending)."""
    def at(t):
        i = min(range(len(times)), key=lambda j: abs(times[j] - t))
        if abs(times[i] - t) > 1e-6:
            raise ValueError(f"no sample at t = {t}")
        return cum[i]
    edges = [t0 + (t1 - t0) * j / k for j in range(k + 1)]
    vals = [at(e) for e in edges]
    return [(vals[j + 1] - vals[j]) / (edges[j + 1] - edges[j]) for j in range(k)]


def rate_stats(rates, total_rate):
    err = statistics.stdev(rates) / math.sqrt(len(rates)) if len(rates) > 1 else float("nan")
    return {"kg_s": total_rate, "err_kg_s": err, "sub_kg_s": rates}


def parse_pelletdem(out, fill, timed, nsub, geo, rho):
    perf = read_csv(out / "performance.csv")
    tol = 0.5 * DT + 1e-6
    a, b = row_at(perf, "time_s", fill, tol), row_at(perf, "time_s", fill + timed, tol)
    wall = float(b["wall_s"]) - float(a["wall_s"])
    steps = int(b["steps"]) - int(a["steps"])
    ps = float(b["particle_steps"]) - float(a["particle_steps"])
    runj = json.loads((out / "run.json").read_text())
    # streams: per bin and sink, summed over classes
    bins = {}
    for r in read_csv(out / "streams.csv"):
        key = (round(float(r["t_end"]), 9), r["sink"])
        bins[key] = bins.get(key, 0.0) + float(r["mass_kg"])
    t_ends = sorted({k[0] for k in bins})
    times = [0.0] + t_ends
    streams = {}
    for name in STREAMS:
        cum = [0.0]
        for t in t_ends:
            cum.append(cum[-1] + bins.get((t, name), 0.0))
        sub = sub_rates_exact(times, cum, fill, fill + timed, nsub)
        st = rate_stats(sub, statistics.fmean(sub))
        st["kg_end"] = cum[-1]
        streams[name] = st
    res = {
        "ok": runj.get("status") == "complete", "wall_s": wall, "steps": steps,
        "particle_steps": ps, "particles": ps / steps if steps else float("nan"),
        "sim_s": steps * DT, "particle_steps_per_s": ps / wall if wall > 0 else float("nan"),
        "streams": streams,
        "balance": runj.get("balance", {}), "dt_fraction_of_rayleigh": runj.get("dt_fraction_of_rayleigh"),
        "neighbour_rebuilds": int(b["neighbour_rebuilds"]) - int(a["neighbour_rebuilds"]),
        "total_wall_s": runj.get("wall_seconds"), "threads_reported": runj.get("threads"),
        "fill_state": pelletdem_fill_state_snap(out, fill, geo, rho),
    }
    bal = res["balance"]
    res["holdup_kg_end"] = bal.get("in_domain_kg")
    res["lost_kg"] = bal.get("lost_kg")
    res["inserted_kg"] = bal.get("inserted_kg")
    fs = res["fill_state"]
    if fs and "mass_kg" in fs and bal.get("lost", 1) == 0:
        # inserted by t = fill = in the domain + collected by then (nothing was lost)
        coll_fill = sum(s["kg_end"] - s["kg_s"] * timed for s in streams.values())
        res["feed_kg_s"] = (bal["inserted_kg"] - fs["mass_kg"] - coll_fill) / timed
    return res


def sub_rates_exact(times, cum, t0, t1, k):
    edges = [t0 + (t1 - t0) * j / k for j in range(k + 1)]
    idx = []
    for e in edges:
        i = min(range(len(times)), key=lambda j: abs(times[j] - e))
        if abs(times[i] - e) > 1e-6:
            raise ValueError(f"streams bins do not fall at t = {e}")
        idx.append(i)
    return [(cum[idx[j + 1]] - cum[idx[j]]) / (edges[j + 1] - edges[j]) for j in range(k)]


def bed_state(parts, geo, rho):
    """parts: (radius, y, z, vy) of the pellets in the domain at one time."""
    if not parts:
        return {"particles": 0}
    ys = geo["roll_y"]
    edges = [0.5 * (ys[k - 1] + ys[k]) for k in (5, 10, 15)]
    prof = [0, 0, 0, 0]
    m_sum = my = mvy = 0.0
    for r, y, z, vy in parts:
        m = rho * 4.0 / 3.0 * math.pi * r ** 3
        m_sum += m
        my += m * y
        mvy += m * vy
        prof[sum(1 for e in edges if y >= e)] += 1
    n = len(parts)
    return {"particles": n, "mass_kg": m_sum, "ycm": my / m_sum, "vycm": mvy / m_sum,
            "z_mean": statistics.fmean(p[2] for p in parts),
            "below_axes": sum(1 for p in parts if p[2] < 0.0),
            "profile_pct": [100.0 * c / n for c in prof]}


def liggghts_fill_state(path, geo, rho):
    if not path.exists():
        return None
    lines = path.read_text().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")]
    if not starts:
        return None
    i0 = starts[-1]
    cols = lines[i0].split()[2:]
    n = int(lines[i0 - 5].split()[0]) if lines[i0 - 6].startswith("ITEM: NUMBER") else None
    rows = [dict(zip(cols, map(float, l.split()))) for l in lines[i0 + 1:i0 + 1 + (n or 10**9)] if l.strip()]
    return bed_state([(r["radius"], r["y"], r["z"], r["vy"]) for r in rows], geo, rho)


def pelletdem_fill_state_snap(out, fill, geo, rho):
    path = out / "particles.csv"
    if not path.exists():
        return None
    parts = []
    with open(path) as f:
        head = f.readline().strip().split(",")
        it, iy, iz, ivy, ir = (head.index(k) for k in ("t", "y", "z", "vy", "radius"))
        for line in f:
            c = line.split(",")
            if abs(float(c[it]) - fill) <= 0.5 * DT + 1e-9:
                parts.append((float(c[ir]), float(c[iy]), float(c[iz]), float(c[ivy])))
    return bed_state(parts, geo, rho)


THERMO_COLS = ["Step", "Atoms", "f_avn", "v_mass", "v_ycm", "v_vycm",
               "f_mf_undersize[1]", "f_mf_onsize[1]", "f_mf_oversize[1]", "CPU"]


def parse_liggghts_log(path):
    """Thermo rows of the (last) run and its loop time."""
    rows, loop, in_thermo, errors, warnings, extra, cols = [], None, False, [], [], {}, THERMO_COLS
    for line in path.read_text(errors="replace").splitlines():
        w = line.split()
        if line.startswith("ERROR"):
            errors.append(line.strip())
        if line.startswith("WARNING"):
            warnings.append(line.strip())
        if w[:1] == ["Step"] and len(w) == len(THERMO_COLS):   # LIGGGHTS abbreviates the names
            cols, in_thermo, rows = THERMO_COLS, True, []
            continue
        m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", line)
        if m:
            loop = {"wall_s": float(m.group(1)), "procs": int(m.group(2)),
                    "steps": int(m.group(3)), "atoms": int(m.group(4))}
            in_thermo = False
            continue
        m = re.search(r"\(mass (\S+)\) inserted so far", line)
        if m:
            extra["inserted_kg"] = float(m.group(1))
        m = re.match(r"PEER_TIMESTEP dt/rayleigh (\S+) dt/hertz (\S+)", line)
        if m:
            extra["dt_rayleigh"], extra["dt_hertz"] = float(m.group(1)), float(m.group(2))
        if in_thermo and len(w) == len(cols):
            try:
                rows.append(dict(zip(cols, [float(x) for x in w])))
            except ValueError:
                pass
    stdout = path.with_suffix(".stdout")   # errors of aborted runs only reach stdout/stderr
    if stdout.exists():
        for line in stdout.read_text(errors="replace").splitlines():
            if line.startswith("ERROR") and line.strip() not in errors:
                errors.append(line.strip())
    return rows, loop, errors, warnings, extra


def lig_stream_col(name):
    return f"f_mf_{name}[1]"


def parse_liggghts_timed(path, fill_rows, fill_extra, fill, timed, nsub):
    rows, loop, errors, warnings, extra = parse_liggghts_log(path)
    if loop is None or not rows:
        return {"ok": False, "errors": errors or ["no Loop time in log"]}
    steps = loop["steps"]
    nat = [r["f_avn"] for r in rows[1:]]
    mean_n = statistics.fmean(nat) if nat else float("nan")
    times = [r["Step"] * DT for r in rows]
    streams = {}
    last_fill = fill_rows[-1] if fill_rows else None
    for name in STREAMS:
        col = lig_stream_col(name)
        cum = [r[col] for r in rows]
        # f_ID[1] is restored from the restart in LIGGGHTS 3.8; add the fill's value if not
        offset = (last_fill[col] - cum[0]) if last_fill else 0.0
        tot = (cum[-1] - cum[0]) / timed
        st = rate_stats(sub_rates(times, cum, fill, fill + timed, nsub), tot)
        st["kg_end"] = cum[-1] + offset
        st["restart_offset_kg"] = offset
        streams[name] = st
    out = {
        "ok": not errors, "errors": errors, "warnings": len(warnings),
        "wall_s": loop["wall_s"], "steps": steps, "particles": mean_n,
        "particle_steps": mean_n * steps, "sim_s": steps * DT,
        "particle_steps_per_s": mean_n * steps / loop["wall_s"] if loop["wall_s"] > 0 else float("nan"),
        "atoms_end": loop["atoms"], "procs": loop["procs"], "streams": streams,
        "holdup_kg_end": rows[-1]["v_mass"],
    }
    ins_end, ins_fill = extra.get("inserted_kg"), fill_extra.get("inserted_kg")
    if ins_end is not None and ins_fill is not None:
        out["feed_kg_s"] = (ins_end - ins_fill) / timed
        out["inserted_kg"] = ins_end
        out["lost_kg"] = ins_end - rows[-1]["v_mass"] - sum(s["kg_end"] for s in streams.values())
    return out


# ----------------------------------------------------------------------------------- report

def fmt_sci(x):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def fmt_rate(st):
    if st is None:
        return "n/a"
    e = st["err_kg_s"]
    return f"{st['kg_s']:.4f} ± {e:.4f}" if not math.isnan(e) else f"{st['kg_s']:.4f}"


def best(values):
    vals = [v for v in values if v is not None and not math.isnan(v)]
    return max(vals) if vals else float("nan")


def build_report(cfg, results, fill_entries, rho):
    """results: list of dicts {code, variant, width, threads, rep, res}; fill_entries: with fill_state."""
    groups = {}
    for r in results:
        if not r["res"] or not r["res"].get("ok"):
            continue
        groups.setdefault((r["code"], r["variant"], r["width"], r["threads"]), []).append(r["res"])
    summary = {}
    for key, lst in groups.items():
        walls = [x["wall_s"] for x in lst]
        pss = [x["particle_steps_per_s"] for x in lst]
        summary[key] = {
            "reps": len(lst), "particles": statistics.fmean(x["particles"] for x in lst),
            "sim_s": lst[0]["sim_s"], "wall_s_best": min(walls), "wall_s_median": statistics.median(walls),
            "particle_steps_per_s_best": max(pss), "particle_steps_per_s_median": statistics.median(pss),
            "streams": lst[0]["streams"], "first": lst[0],
        }

    def ratio(variant, width, threads):
        p = summary.get(("pelletdem", variant, width, threads))
        q = summary.get(("LIGGGHTS", "movemesh", width, threads))
        if not p or not q:
            return float("nan")
        return p["particle_steps_per_s_best"] / q["particle_steps_per_s_best"]

    order = sorted(summary, key=lambda k: (k[2], k[0] != "LIGGGHTS", k[1], k[3]))
    md = []
    a = md.append
    a("## Speed (timed window after the fill, dt = 1e-4 s)")
    a("")
    a(f"fill {cfg['fill']} s from empty, then timed {cfg['timed']} s; best of {cfg['reps']} "
      f"(median in brackets when reps > 1)")
    a("")
    a("| code / variant | width m | threads | particles (mean) | sim s | wall s | particle-steps/s | pelletdem/LIGGGHTS |")
    a("|---|---:|---:|---:|---:|---:|---:|---:|")
    for k in order:
        s = summary[k]
        med = cfg["reps"] > 1
        wall = f"{s['wall_s_best']:.2f}" + (f" ({s['wall_s_median']:.2f})" if med else "")
        pss = f"{s['particle_steps_per_s_best']:.3g}" + (f" ({s['particle_steps_per_s_median']:.3g})" if med else "")
        rt = "" if k[0] == "LIGGGHTS" else fmt_ratio(ratio(k[1], k[2], k[3]))
        a(f"| {k[0]} / {k[1]} | {k[2]:g} | {k[3]} | {s['particles']:.0f} | {s['sim_s']:.3g} | {wall} | {pss} | {rt} |")
    a("")
    a("## Streams (kg/s in the timed window ± standard error from "
      f"{cfg['nsub']} sub-windows; kg cumulative at the end, fill included)")
    a("")
    a("| code / variant | width m | threads | feed kg/s (set) | feed kg/s (inserted) | undersize kg/s | on-size kg/s | oversize kg/s | undersize kg | on-size kg | oversize kg | hold-up kg (end) | lost kg |")
    a("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k in order:
        st = summary[k]["streams"]
        f = summary[k]["first"]
        a(f"| {k[0]} / {k[1]} | {k[2]:g} | {k[3]} | {FEED_KG_S_PER_M * k[2]:.3g} | {fmt_f(f.get('feed_kg_s'), 4)} | "
          + " | ".join(fmt_rate(st[n]) for n in STREAMS) + " | "
          + " | ".join(f"{st[n]['kg_end']:.3f}" for n in STREAMS)
          + f" | {fmt_f(f.get('holdup_kg_end'), 3)} | {fmt_f(f.get('lost_kg'), 3)} |")
    a("")
    # agreement: pelletdem vs LIGGGHTS, same width and threads, in combined standard errors
    agree = []
    for k in order:
        if k[0] != "pelletdem":
            continue
        q = summary.get(("LIGGGHTS", "movemesh", k[2], k[3]))
        if not q:
            continue
        parts = []
        for n in STREAMS:
            p_, q_ = summary[k]["streams"][n], q["streams"][n]
            e = math.hypot(p_["err_kg_s"], q_["err_kg_s"])
            z = (p_["kg_s"] - q_["kg_s"]) / e if e > 0 and not math.isnan(e) else float("nan")
            parts.append(f"{n} {p_['kg_s'] - q_['kg_s']:+.4f} kg/s ({'n/a' if math.isnan(z) else f'{z:+.1f}'} σ)")
        agree.append(f"- {k[1]}, {k[2]:g} m, {k[3]} thread(s), pelletdem − LIGGGHTS: " + "; ".join(parts))
    if agree:
        a("Agreement (difference of rates, in combined standard errors):")
        a("")
        md.extend(agree)
        a("")
    if fill_entries:
        a("## State at the end of the fill (sanity: pellets on the rolls, moving downhill; y, vy mass-weighted)")
        a("")
        a("| code / variant | width m | particles | in domain kg | mean y m | mean vy m/s | mean z m | below axes | % on rolls 1-5 / 6-10 / 11-15 / 16-20 |")
        a("|---|---:|---:|---:|---:|---:|---:|---:|---|")
        seen = set()
        for r in fill_entries:
            key = (r["code"], r["variant"], r["width"])
            if key in seen:
                continue
            seen.add(key)
            f = r["fill_state"]
            prof = " / ".join(f"{x:.0f}" for x in f.get("profile_pct", []))
            a(f"| {r['code']} / {r['variant']} | {r['width']:g} | {f.get('particles', 0)} | "
              f"{fmt_sci(f.get('mass_kg'))} | {fmt_sci(f.get('ycm'))} | {fmt_sci(f.get('vycm'))} | "
              f"{fmt_sci(f.get('z_mean'))} | {f.get('below_axes', 'n/a')} | {prof} |")
        a("")
    failed = [r for r in results if not r["res"] or not r["res"].get("ok")]
    if failed:
        a("## Failed runs")
        a("")
        for r in failed:
            a(f"- {r['code']} / {r['variant']} W = {r['width']:g} threads {r['threads']} rep {r['rep']}: "
              f"see {r.get('log')}")
        a("")
    lines = []
    for w in sorted({k[2] for k in summary}):
        if abs(w - 0.3) < 1e-9:
            continue
        lines.append(f"peer ratio, mesh variant (pelletdem/LIGGGHTS, {w * 1000:.0f} mm slice): "
                     f"1 thread {fmt_ratio(ratio('mesh', w, 1))}, 2 threads {fmt_ratio(ratio('mesh', w, 2))}")
        lines.append(f"peer ratio (pelletdem/LIGGGHTS, {w * 1000:.0f} mm slice): "
                     f"1 thread {fmt_ratio(ratio('cylinder', w, 1))}, 2 threads {fmt_ratio(ratio('cylinder', w, 2))}")
    lines.append(f"peer ratio, mesh variant (pelletdem/LIGGGHTS, 300 mm slice): "
                 f"1 thread {fmt_ratio(ratio('mesh', 0.3, 1))}, 2 threads {fmt_ratio(ratio('mesh', 0.3, 2))}")
    lines.append(f"peer ratio (pelletdem/LIGGGHTS, 300 mm slice): "
                 f"1 thread {fmt_ratio(ratio('cylinder', 0.3, 1))}, 2 threads {fmt_ratio(ratio('cylinder', 0.3, 2))}")
    md.extend(lines)
    js = {"config": cfg,
          "summary": [dict(code=k[0], variant=k[1], width=k[2], threads=k[3],
                           **{a_: b_ for a_, b_ in v.items() if a_ != "first"}) for k, v in summary.items()],
          "runs": results,
          "peer_ratio_300mm": {"cylinder": {"1": ratio("cylinder", 0.3, 1), "2": ratio("cylinder", 0.3, 2)},
                               "mesh": {"1": ratio("mesh", 0.3, 1), "2": ratio("mesh", 0.3, 2)}},
          "peer_ratio_lines": lines}
    return "\n".join(md) + "\n", js


def fmt_f(x, nd):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def fmt_ratio(x):
    return "n/a" if x is None or math.isnan(x) else f"{x:.2f}"


def json_safe(o):
    if isinstance(o, float):
        return None if (math.isnan(o) or math.isinf(o)) else o
    if isinstance(o, dict):
        return {str(k): json_safe(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [json_safe(v) for v in o]
    return o


# ----------------------------------------------------------------------------------- main

def pick_interval(fill, timed, nsub):
    """streams_interval = timed / nsub, such that t = fill and t = fill + timed are bin ends."""
    for k in [nsub] + list(range(nsub + 1, 41)):
        iv = timed / k
        n_fill, n_iv = fill / iv, iv / DT
        if abs(n_fill - round(n_fill)) < 1e-6 and abs(n_iv - round(n_iv)) < 1e-6:
            return iv, k
    raise SystemExit(f"fill {fill} s is not a multiple of timed/{nsub}: choose other --fill/--timed")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pelletdem", default=str(REPO / "build" / "release" / "pelletdem"))
    ap.add_argument("--work", default=str(HERE / "work"))
    ap.add_argument("--widths", default="0.1,0.3", help="slice widths, m")
    ap.add_argument("--threads", default="1,2", help="threads (pelletdem) = MPI ranks (LIGGGHTS)")
    ap.add_argument("--fill", type=float, default=6.0, help="s from empty before the timed window")
    ap.add_argument("--timed", type=float, default=1.0, help="s, timed window")
    ap.add_argument("--variants", default="cylinder,mesh", help="pelletdem roll variants")
    ap.add_argument("--reps", type=int, default=1, help="repetitions of every timed run, interleaved")
    ap.add_argument("--subwindows", type=int, default=4, help="sub-windows for the stream errors")
    ap.add_argument("--fill-ranks", type=int, default=None, help="LIGGGHTS ranks of the fill (default 2; --quick 1)")
    ap.add_argument("--skip-liggghts", action="store_true")
    ap.add_argument("--skip-pelletdem", action="store_true")
    ap.add_argument("--reuse-fill", action="store_true", help="reuse an existing LIGGGHTS restart of the same deck")
    ap.add_argument("--mur-pp-factor", type=float, default=2.0,
                    help="LIGGGHTS pellet-pellet rolling friction = factor x materials.toml (README)")
    ap.add_argument("--sjkr-pulloff", type=float, default=1.5,
                    help="SJKR k matched to a pull-off of this x pi gamma R* (1.5: reference; 3: pelletdem's JKR)")
    ap.add_argument("--mpirun-args", default="", help="extra mpirun arguments, e.g. '--bind-to none'")
    ap.add_argument("--pelletdem-set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra --set for pelletdem (repeatable)")
    ap.add_argument("--generate-only", action="store_true", help="write and check the cases, run nothing")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rebuild the table from the logs and outputs already in the work folder")
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: width 0.1, fill 0.2 s, timed 0.1 s, 1 thread")
    args = ap.parse_args()
    global REPORT_ONLY
    REPORT_ONLY = args.report_only
    if args.quick:
        args.widths, args.fill, args.timed, args.threads = "0.1", 0.2, 0.1, "1"
        if args.fill_ranks is None:
            args.fill_ranks = 1
    if args.fill_ranks is None:
        args.fill_ranks = 2
    widths = [float(x) for x in args.widths.split(",") if x]
    threads = [int(x) for x in args.threads.split(",") if x]
    variants = [v for v in args.variants.split(",") if v]
    assert all(v in ("cylinder", "mesh") for v in variants), variants
    work = Path(args.work).resolve()
    for sub in ("meshes", "liggghts", "pelletdem"):
        (work / sub).mkdir(parents=True, exist_ok=True)
    interval, nsub = pick_interval(args.fill, args.timed, args.subwindows)
    n_iv = int(round(interval / DT))
    n_thermo = math.gcd(n_iv, 250)
    fill_steps = int(round(args.fill / DT))
    timed_steps = int(round(args.timed / DT))

    psd_check()
    geo_in, mats, inter, _ = load_inputs()
    cp = contact_params(mats, inter, args.sjkr_pulloff, args.mur_pp_factor)
    cfg = {"fill": args.fill, "timed": args.timed, "dt": DT, "widths": widths, "threads": threads,
           "variants": variants, "reps": args.reps, "nsub": nsub, "streams_interval": interval,
           "fill_ranks": args.fill_ranks, "mur_pp_factor": args.mur_pp_factor,
           "sjkr_pulloff": args.sjkr_pulloff, "sjkr_k": cp["lig"]["k"], "liggghts_mur": cp["lig"]["mur"],
           "liggghts_restitution": cp["lig"]["e"], "pelletdem": args.pelletdem,
           "pelletdem_set": args.pelletdem_set, "started": time.strftime("%Y-%m-%d %H:%M:%S"),
           "load_average_start": os.getloadavg()}
    log(f"work folder {work}; fill {args.fill} s, timed {args.timed} s, widths {widths}, "
        f"threads {threads}, variants {variants}, reps {args.reps}")
    log(f"LIGGGHTS: SJKR k pp {cp['lig']['k'][0]:.4g}, ps {cp['lig']['k'][1]:.4g} J/m3; "
        f"mu_r pp {cp['lig']['mur'][0]:g} (x{args.mur_pp_factor:g}), ps {cp['lig']['mur'][1]:g}; "
        f"e pp {cp['lig']['e'][0]:g}")

    do_lig, do_pd = not args.skip_liggghts, not args.skip_pelletdem
    pelletdem = Path(args.pelletdem).resolve()
    if do_pd and not pelletdem.exists():
        raise SystemExit(f"pelletdem not found at {pelletdem} (use --pelletdem PATH)")
    if do_lig and not ensure_liggghts():
        raise SystemExit("LIGGGHTS is not installed and apt-get install -y liggghts failed")
    mpi_extra = args.mpirun_args.split()
    env1 = dict(os.environ, OMP_NUM_THREADS="1")
    pd_sets = sum((["--set", s] for s in args.pelletdem_set), [])

    # -------- generate everything, verify geometry, check the pelletdem cases
    plan = []
    for W in widths:
        geo = geometry(geo_in, W)
        wtag = f"W{int(round(W * 1000)):03d}"
        roll_stl = work / "meshes" / f"roll_{wtag}.stl"
        roll_stl.write_text(stl_text(f"roll_{wtag}", roll_tris(geo["R"], W, N_FACETS)))
        planes = {}
        for name in STREAMS:
            y0, y1 = geo["stream_y"][name]
            y0, y1 = max(y0, geo["dom_min"][1] + 1e-3), min(y1, geo["dom_max"][1] - 1e-3)
            planes[name] = work / "meshes" / f"plane_{name}_{wtag}.stl"
            planes[name].write_text(stl_text(f"plane_{name}", rect_z0_tris(W, y0, y1)))
        ldir = work / "liggghts" / wtag
        ldir.mkdir(exist_ok=True)
        fill_deck = lig_deck(geo, cp, "fill", wtag, fill_steps, n_thermo, fill_steps)
        timed_deck = lig_deck(geo, cp, "timed", wtag, timed_steps, n_thermo, fill_steps)
        (ldir / "in.fill").write_text(fill_deck)
        (ldir / "in.timed").write_text(timed_deck)
        pd_text = {}
        for v in variants if variants else ["cylinder"]:
            pd_text[v] = pelletdem_case(geo, cp, v, args.fill, args.timed, interval, f"../meshes/roll_{wtag}.stl")
        pd_text.setdefault("cylinder", pelletdem_case(geo, cp, "cylinder", args.fill, args.timed, interval, ""))
        verify_geometry(geo, pd_text, fill_deck, roll_stl, planes)
        assert timed_deck.count("move/mesh") == N_ROLLS
        cases = {}
        for v in variants:
            cpath = work / "pelletdem" / f"{wtag}_{v}.toml"
            cpath.write_text(pd_text[v])
            cases[v] = cpath
            if do_pd:
                rc, _ = run_logged([pelletdem, "check", cpath] + pd_sets, work / "pelletdem",
                                   work / "pelletdem" / f"{wtag}_{v}.check.log", f"pelletdem check {cpath.name}")
                if rc != 0:
                    raise SystemExit(f"pelletdem check failed: see {cpath.with_suffix('.check.log')}")
        log(f"geometry {wtag}: roll axes y = {geo['roll_y'][0]:.4f} .. {geo['roll_y'][-1]:.4f} m, "
            f"gaps {sorted(set(round(g * 1e3, 3) for g in geo['gaps']))} mm (asserted), "
            f"feed {geo['feed_kg_s']:.3g} kg/s")
        plan.append((W, wtag, geo, ldir, cases))

    if args.generate_only:
        log("generated (--generate-only): nothing run")
        return
    results = []
    rho = cp["pellet"]["density"]
    for W, wtag, geo, ldir, cases in plan:
        fill_rows, fill_extra = [], {}
        fill_state_lig = None
        if do_lig:
            restart = ldir / "restart.bin"
            stamp = ldir / "restart.deck"
            if REPORT_ONLY:
                rc = 0 if (ldir / "fill.log").exists() else 1
            elif args.reuse_fill and restart.exists() and stamp.exists() and stamp.read_text() == (ldir / "in.fill").read_text():
                log(f"reusing LIGGGHTS fill {wtag} ({restart})")
                rc = 0
            else:
                if restart.exists():
                    restart.unlink()
                rc, _ = run_logged(mpirun_cmd(args.fill_ranks, "in.fill", "fill.log", mpi_extra), ldir,
                                   ldir / "fill.stdout", f"LIGGGHTS fill {wtag} {args.fill} s, {args.fill_ranks} rank(s)", env1)
                if rc == 0 and restart.exists():
                    stamp.write_text((ldir / "in.fill").read_text())
            rows, loop, errors, warns, extra = parse_liggghts_log(ldir / "fill.log") if (ldir / "fill.log").exists() else ([], None, ["no log"], [], {})
            fill_rows, fill_extra = rows, extra
            if rows:
                r = rows[-1]
                fill_state_lig = liggghts_fill_state(ldir / "fill_end.dump", geo, rho) or {
                    "particles": int(r["Atoms"]), "mass_kg": r["v_mass"], "ycm": r["v_ycm"], "vycm": r["v_vycm"]}
                fill_state_lig.update(extra)
                fill_state_lig.update({f"{n}_kg": r[lig_stream_col(n)] for n in STREAMS})
                fill_state_lig["fill_wall_s"] = loop["wall_s"] if loop else None
                log(f"LIGGGHTS fill {wtag}: {int(r['Atoms'])} particles, {r['v_mass']:.3f} kg in domain, "
                    f"mean y {r['v_ycm']:.3f} m, mean vy {r['v_vycm']:.3f} m/s; "
                    + (f"dt = {extra['dt_rayleigh']:.3f} of Rayleigh, {extra['dt_hertz']:.3f} of Hertz time; " if extra else "")
                    + f"{len(warns)} warnings, {len(errors)} errors")
            if errors:
                log("LIGGGHTS fill errors: " + "; ".join(errors[:3]))
            results.append({"code": "LIGGGHTS", "variant": "movemesh", "width": W, "threads": args.fill_ranks,
                            "rep": 0, "res": None, "log": str(ldir / "fill.log"), "fill_state": fill_state_lig,
                            "skip_summary": True})
            lig_ok = rc == 0 and restart.exists()
        for rep in range(1, args.reps + 1):
            for nt in threads:
                if do_lig and lig_ok:
                    lname = f"timed_np{nt}_rep{rep}.log"
                    rc, _ = run_logged(mpirun_cmd(nt, "in.timed", lname, mpi_extra), ldir,
                                       ldir / (lname[:-4] + ".stdout"),
                                       f"LIGGGHTS timed {wtag} {args.timed} s, {nt} rank(s), rep {rep}", env1)
                    try:
                        res = parse_liggghts_timed(ldir / lname, fill_rows, fill_extra, args.fill, args.timed, nsub) \
                            if (ldir / lname).exists() else {"ok": False}
                    except (OSError, ValueError, KeyError) as e:
                        res = {"ok": False, "error": str(e)}
                        log(f"  could not read LIGGGHTS results: {e}")
                    if rc != 0:
                        res["ok"] = False
                    if res.get("errors"):
                        log("  LIGGGHTS errors: " + "; ".join(res["errors"][:3]))
                    if res.get("ok"):
                        log(f"  LIGGGHTS {wtag} np{nt}: {res['particles']:.0f} particles, loop {res['wall_s']:.2f} s, "
                            f"{res['particle_steps_per_s']:.3g} particle-steps/s")
                    results.append({"code": "LIGGGHTS", "variant": "movemesh", "width": W, "threads": nt,
                                    "rep": rep, "res": res, "log": str(ldir / lname)})
                if do_pd:
                    for v in variants:
                        out = work / "pelletdem" / f"{wtag}_{v}_t{nt}_rep{rep}"
                        if out.exists() and not REPORT_ONLY:
                            shutil.rmtree(out)
                        rc, el = run_logged([pelletdem, "run", cases[v], "--out", out, "--threads", nt] + pd_sets,
                                            work / "pelletdem", work / "pelletdem" / f"{out.name}.log",
                                            f"pelletdem {v} {wtag} fill+timed {args.fill + args.timed:g} s, {nt} thread(s), rep {rep}")
                        res = None
                        try:
                            res = parse_pelletdem(out, args.fill, args.timed, nsub, geo, rho) if rc == 0 else {"ok": False}
                        except (OSError, ValueError, KeyError) as e:
                            res = {"ok": False, "error": str(e)}
                            log(f"  could not read pelletdem results: {e}")
                        if res.get("ok"):
                            log(f"  pelletdem {v} {wtag} t{nt}: {res['particles']:.0f} particles, timed wall "
                                f"{res['wall_s']:.2f} s (whole run {el:.1f} s), {res['particle_steps_per_s']:.3g} particle-steps/s")
                        results.append({"code": "pelletdem", "variant": v, "width": W, "threads": nt, "rep": rep,
                                        "res": res, "log": str(work / "pelletdem" / f"{out.name}.log"),
                                        "fill_state": (res or {}).get("fill_state") if rep == 1 else None})

    rep_results = [r for r in results if not r.get("skip_summary")]
    fill_entries = [r for r in results if r.get("fill_state")]
    cfg["load_average_end"] = os.getloadavg()
    cfg["elapsed_s"] = time.monotonic() - T0
    md, js = build_report(cfg, rep_results, fill_entries, cp["pellet"]["density"])
    header = (f"# pelletdem vs LIGGGHTS peer benchmark\n\n{cfg['started']}; load average at start "
              f"{' '.join(f'{x:.2f}' for x in cfg['load_average_start'])}, at end "
              f"{' '.join(f'{x:.2f}' for x in cfg['load_average_end'])}; harness elapsed {cfg['elapsed_s']:.0f} s\n\n")
    (work / "peer_results.md").write_text(header + md)
    js["runs"] = results
    (work / "peer_results.json").write_text(json.dumps(json_safe(js), indent=2) + "\n")
    print()
    print(header + md, end="")

if __name__ == "__main__":
    main()
