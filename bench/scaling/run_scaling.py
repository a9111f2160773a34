#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Cost per step against the number of particles, at 1 and 2 threads (bench/RESULTS.md; its history in bench/history/).

Two scans:
  bed     bench_settled_bed over N (default 1e4 .. 4e5): a settled bed of the plant distribution in
          a steel box, the same depth for every N, JKR + constant-torque rolling; R rounds,
          each timing every N once in a rotated order (the fastest round, and the median over
          rounds of each N's cost against the smallest N's in the same round); also the engine's
          bytes per particle.
  screen  the base screen as one periodic slice (cases/base_slice300.toml, the width set here)
          filling from empty: performance.csv gives the wall time of every 0.5 s bin with its mean
          particle count, so one run scans N from a few hundred to its final count.
  widths  (not in the default scans) the base screen as periodic slices of several widths, each
          filling from empty for the same time: in each 1 s window every slice carries the
          same flow and N in proportion to its width, so the cost per particle-step against
          the narrowest slice's in the same window is the screen's cost against N (the full
          1.8 m case costs as the 1.8 m slice: bench/history/2026-12-12_to_2026-12-24.md, session 15). With
          --widths-paired the widths run at once, taking turns (SIGSTOP/SIGCONT) in which the
          one furthest behind in simulated time runs alone on its threads: the same window of
          every width then falls in the same minutes, so a shared machine's slow and fast
          minutes fall on all widths alike (bench/history/2026-12-12_to_2026-12-24.md, session 17).

  snapshots  (not in the default scans) the same slices from a snapshot of each at
          --snap-time s (a particle CSV turned into a case of [[particle]] entries, made once
          and kept in --snap-cache), each timed over --snap-window s in rounds that take every
          width once: minutes instead of the widths scan's quarter hour, for comparing builds
          at the screen's largest N. The snapshot starts without contact memory and with the
          feed's fall empty; the first 0.05 s bin is left out (bench/history/2026-12-12_to_2026-12-24.md, session 18).

    python3 bench/scaling/run_scaling.py                      # both scans, defaults below
    python3 bench/scaling/run_scaling.py --bed-n 10000,40000 --screen-width 0.3 --screen-time 4
Standard library only. Prints one markdown table per scan and writes them (and the raw JSON)
to the work folder (default bench/scaling/work/).
"""
import argparse
import csv
import json
import os
import signal
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def bed_scan(args, work):
    exe = os.path.join(args.build, "bench", "bench_settled_bed")
    if not os.path.exists(exe):
        sys.exit(f"{exe} not found: cmake --build {args.build} --target bench_settled_bed")
    out_json = os.path.join(work, "bed.json")
    cmd = [exe, "--n", args.bed_n, "--threads", args.threads, "--steps", str(args.bed_steps),
           "--reps", str(args.bed_reps), "--settle-time", str(args.bed_settle),
           "--json", out_json]
    if args.bed_cache:
        cmd += ["--bed-cache", args.bed_cache]
    if not args.bed_sequential:
        cmd += ["--interleave", "--round-psteps", str(args.bed_round_psteps)]
    log("bed: " + " ".join(cmd))
    with open(os.path.join(work, "bed.log"), "w") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
    runs = json.load(open(out_json))["runs"]
    base = {}
    inter = not args.bed_sequential
    rows = ["| N | threads | particle-steps/s | µs / particle-step | vs smallest N | " +
            ("median µs | median vs smallest N, same round | " if inter else "") +
            "bytes / particle | list entries / particle | cpu/wall |",
            "|---:|---:|---:|---:|---:|" + ("---:|---:|" if inter else "") + "---:|---:|---:|"]
    for r in runs:
        t = r["threads"]
        base.setdefault(t, r["us_per_particle_step"])
        rows.append(f"| {r['n']} | {t} | {r['particle_steps_per_s']:.3g} | "
                    f"{r['us_per_particle_step']:.3f} | "
                    f"{r['us_per_particle_step'] / base[t]:.2f} | " +
                    (f"{r['median_us_per_particle_step']:.3f} | "
                     f"{r['median_ratio_to_smallest_n']:.2f} | " if inter else "") +
                    f"{r.get('bytes_per_particle', 0):.0f} | {r['pairs_per_particle']:.2f} | "
                    f"{r['cpu_s'] / r['wall_s']:.2f} |")
    # The goal's reading (the project's scaling goal: cost per step linear in N within 20 %):
    # each thread count's costliest N against its smallest, from the median over rounds where
    # there are rounds.
    def ratio(r):
        if inter:
            return r["median_ratio_to_smallest_n"]
        return r["us_per_particle_step"] / base[r["threads"]]

    verdict = []
    for t in sorted(base):
        mine = [r for r in runs if r["threads"] == t]
        worst = max(mine[1:], key=ratio, default=None)
        if worst is not None:
            verdict.append(f"{t} thread(s) {ratio(worst):.2f} (N = {worst['n']})")
    if verdict:
        rows.append("\nlinearity (costliest N against the smallest, µs per particle-step" +
                    (", median over rounds" if inter else "") + "; goal at most 1.20): " +
                    ", ".join(verdict))
    return "\n".join(rows)


def screen_scan(args, work):
    exe = args.pelletdem
    rows = ["| threads | t (s) | mean particles | particle-steps/s | µs / particle-step | "
            "rebuilds per step |", "|---:|---:|---:|---:|---:|---:|"]
    for t in [int(x) for x in args.threads.split(",")]:
        out = os.path.join(work, f"screen_w{args.screen_width:g}_t{t}")
        cmd = [exe, "run", os.path.join(ROOT, "cases", "base_slice300.toml"), "--out", out, "-q",
               "--threads", str(t), "--set", f"screen.slice_width={args.screen_width}",
               "--set", f"simulation.duration={args.screen_time}",
               "--set", "output.vtk_interval=0", "--set", "output.streams_interval=0.5"]
        log("screen: " + " ".join(cmd))
        with open(out + ".log", "w") as f:
            subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
        perf = list(csv.DictReader(open(os.path.join(out, "performance.csv"))))
        for a, b in zip(perf, perf[1:]):
            steps = int(b["steps"]) - int(a["steps"])
            if steps <= 0:
                continue
            wall = float(b["wall_s"]) - float(a["wall_s"])
            ps = float(b["particle_steps"]) - float(a["particle_steps"])
            if ps <= 0 or wall <= 0:
                continue
            reb = int(b["neighbour_rebuilds"]) - int(a["neighbour_rebuilds"])
            rows.append(f"| {t} | {float(b['time_s']):.1f} | {ps / steps:.0f} | {ps / wall:.3g} | "
                        f"{1e6 * wall / ps:.3f} | {reb / steps:.3f} |")
    return "\n".join(rows)


def run_paired(cmds, outs, logs, slice_s):
    """Run the commands at once but one at a time, in turns of slice_s seconds (SIGSTOP and
    SIGCONT), each turn going to the run that is furthest behind in simulated time: each runs
    on all its threads alone, and the runs pass each simulated time within a few turns of each
    other, so the same window of every run falls in the same minutes of a noisy machine. Return
    each run's performance.csv rows with wall_s made the time the run was running (the stopped
    turns taken out)."""
    perf = [os.path.join(out, "performance.csv") for out in outs]
    for path in perf:  # a run's clock starts at its first row: none left from an earlier run
        if os.path.exists(path):
            os.remove(path)
    procs, log_files = [], []
    for cmd, log_path in zip(cmds, logs):
        log_files.append(open(log_path, "w"))
        # Each run in a session of its own: when the shell that started this script exits, its
        # process group is orphaned, and the kernel then sends SIGHUP and SIGCONT to every
        # stopped member (POSIX); a run sharing that group was resumed in the middle of another's
        # turn (the 2-4 s windows of session 17). A group of its own is never orphaned that way.
        pr = subprocess.Popen(cmd, stdout=log_files[-1], stderr=subprocess.STDOUT,
                              start_new_session=True)
        os.kill(pr.pid, signal.SIGSTOP)
        procs.append(pr)
    # Turns are timed on the monotonic clock, the one the runs' wall_s counts on (steady_clock):
    # the system clock can be stepped under a VM, which would misplace rows against turns.
    t0 = [None] * len(procs)  # when each run's clock started (its first performance row)
    running = [[] for _ in procs]  # [start, end] of each turn after t0
    sim = [-1.0] * len(procs)  # simulated time of each run's last performance row
    poll = 0.02

    def first_row(k):
        if t0[k] is None and os.path.exists(perf[k]):
            t0[k] = time.monotonic()
            running[k].append([t0[k], None])

    def progress(k):
        try:
            with open(perf[k]) as f:
                last = f.read().strip().splitlines()[-1]
            sim[k] = float(last.split(",")[0])
        except (OSError, ValueError, IndexError):
            pass

    last_k = -1
    while any(pr.poll() is None for pr in procs):
        alive = [k for k, pr in enumerate(procs) if pr.poll() is None]
        k = min(alive, key=lambda q: (sim[q], q == last_k))
        last_k = k
        pr = procs[k]
        os.kill(pr.pid, signal.SIGCONT)
        start = time.monotonic()
        if t0[k] is not None:
            running[k].append([start, None])
        while time.monotonic() - start < slice_s and pr.poll() is None:
            first_row(k)
            time.sleep(poll)
        if pr.poll() is None:
            os.kill(pr.pid, signal.SIGSTOP)
        first_row(k)
        if running[k]:
            running[k][-1][1] = time.monotonic()
        progress(k)
    for f in log_files:
        f.close()
    turns = os.path.join(os.path.dirname(outs[0]), f"turns_{os.path.basename(outs[0])}.json")
    with open(turns, "w") as f:  # (kept for checking afterwards)
        json.dump({"outs": outs, "t0": t0, "running": running}, f)
    tabs = []
    for k, pr in enumerate(procs):
        if pr.returncode != 0:
            sys.exit(f"{' '.join(cmds[k])} failed ({pr.returncode}): see {logs[k]}")
        with open(perf[k]) as f:
            rows = list(csv.DictReader(f))
        outside = []
        for row in rows:  # the run's own clock to its running time
            at = t0[k] + float(row["wall_s"])
            # A row is written while its run runs: one that falls in a stopped turn means the
            # clocks were matched wrongly, and the windows around it are not to be trusted.
            if not any(a - 0.05 <= at <= b + 0.05 for a, b in running[k] if b):
                outside.append(row["time_s"])
            row["wall_s"] = str(sum(max(0.0, min(b, at) - a) for a, b in running[k] if b))
        if outside:
            log(f"warning: {outs[k]}: rows at t = {', '.join(outside)} s fall in a stopped turn")
        tabs.append(rows)
    return tabs


def widths_scan(args, work):
    """The base screen as periodic slices of several widths, each filling from empty for the
    same time: at a given time every slice holds the same flow (the feed is scaled by width), so
    N grows with the width alone and the cost per particle-step of one window against the
    narrowest slice's in the same window is the cost against N on a screen."""
    exe = args.pelletdem
    widths = [float(w) for w in args.widths.split(",")]
    rows = ["| threads | window (s) | " + " | ".join(f"{w:g} m: particles, µs" for w in widths) +
            " | " + " | ".join(f"{w:g} m / {widths[0]:g} m" for w in widths[1:]) + " |",
            "|---:|---:|" + "---:|" * (2 * len(widths) - 1)]
    summary = []
    for t in [int(x) for x in args.threads.split(",")]:
        ratios = {w: [] for w in widths[1:]}
        for rep in range(args.widths_reps):
            order = widths[rep % len(widths):] + widths[:rep % len(widths)]
            tabs = {}
            cmds, outs = [], []
            for w in order:
                out = os.path.join(work, f"widths_w{w:g}_t{t}_r{rep + 1}")
                cmds.append([exe, "run", os.path.join(ROOT, "cases", "base_slice300.toml"),
                             "--out", out, "-q", "--threads", str(t),
                             "--set", f"screen.slice_width={w}",
                             "--set", f"simulation.duration={args.widths_time}",
                             "--set", "output.vtk_interval=0",
                             "--set", "output.streams_interval=0.5"])
                outs.append(out)
            if args.widths_paired:
                for cmd in cmds:
                    log("widths (paired): " + " ".join(cmd))
                paired = run_paired(cmds, outs, [o + ".log" for o in outs], args.widths_slice)
                for w, perf_rows in zip(order, paired):
                    tabs[w] = perf_rows
            else:
                for w, cmd, out in zip(order, cmds, outs):
                    log("widths: " + " ".join(cmd))
                    with open(out + ".log", "w") as f:
                        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
                    tabs[w] = list(csv.DictReader(open(os.path.join(out, "performance.csv"))))
            nrow = min(len(v) for v in tabs.values())
            for k in range(0, nrow - 2, 2):  # 1 s windows of two 0.5 s rows
                cells, cost = [], {}
                for w in widths:
                    a, b = tabs[w][k], tabs[w][k + 2]
                    steps = int(b["steps"]) - int(a["steps"])
                    ps = float(b["particle_steps"]) - float(a["particle_steps"])
                    wall = float(b["wall_s"]) - float(a["wall_s"])
                    if steps <= 0 or ps <= 0 or wall <= 0:
                        break
                    cost[w] = 1e6 * wall / ps
                    cells.append(f"{ps / steps:.0f}, {cost[w]:.4f}")
                if len(cost) < len(widths):
                    continue
                # Windows where the narrowest slice holds few particles measure the per-step
                # overheads, not the cost per particle: left out of the summary.
                ref = tabs[widths[0]]
                n0 = (float(ref[k]["particles"]) + float(ref[k + 2]["particles"])) / 2
                for w in widths[1:]:
                    if n0 >= args.widths_min_n:
                        ratios[w].append(cost[w] / cost[widths[0]])
                window = f"{float(ref[k]['time_s']):.0f}–{float(ref[k + 2]['time_s']):.0f}"
                rel = " | ".join(f"{cost[w] / cost[widths[0]]:.2f}" for w in widths[1:])
                rows.append(f"| {t} | {window} | " + " | ".join(cells) + f" | {rel} |")
        for w in widths[1:]:
            r = sorted(ratios[w])
            if r:
                med = statistics.median(r)
                summary.append(f"{t} thread(s), {w:g} m against {widths[0]:g} m: median {med:.2f} "
                               f"over {len(r)} windows (range {r[0]:.2f}–{r[-1]:.2f}; linearity goal at "
                               "most 1.20)")
    return "\n".join(rows) + "\n\n" + "\n".join(f"- {x}" for x in summary)


def perf_window(path):
    """us per particle-step and the phases' shares of it, from the second row of a
    performance.csv to its last."""
    rows = list(csv.DictReader(open(path)))
    a, b = rows[1], rows[-1]
    ps = float(b["particle_steps"]) - float(a["particle_steps"])
    cost = {k: 1e6 * (float(b[k]) - float(a[k])) / ps
            for k in ("wall_s", "rebuild_s", "pair_forces_s")}
    n = (float(a["particles"]) + float(b["particles"])) / 2
    return n, cost


def snapshot_case(args, exe, width, cache, threads):
    """A case that starts from the slice `width` m wide at --snap-time s: made once (a run
    from empty writing its particles at that time), then read from the cache."""
    case = os.path.join(cache, f"snap_w{width:g}_t{args.snap_time:g}.toml")
    # Data files resolve beside the case or in a data/ folder beside it.
    data = os.path.join(cache, "data")
    if not os.path.exists(data):
        os.symlink(os.path.join(ROOT, "data"), data)
    if os.path.exists(case):
        return case
    out = os.path.join(cache, f"fill_w{width:g}")
    cmd = [exe, "run", os.path.join(ROOT, "cases", "base_slice300.toml"), "--out", out, "-q",
           "--threads", str(threads), "--set", f"screen.slice_width={width}",
           "--set", f"simulation.duration={args.snap_time}", "--set", "output.vtk_interval=0",
           "--set", "output.particles_csv=particles.csv",
           "--set", f"output.particles_interval={args.snap_time}"]
    log("snapshot: " + " ".join(cmd))
    with open(out + ".log", "w") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
    with open(os.path.join(out, "particles.csv")) as f:
        rows = list(csv.DictReader(f))
    t_last = max(float(r["t"]) for r in rows)
    rows = [r for r in rows if float(r["t"]) == t_last]
    tmp = case + ".part"
    with open(tmp, "w") as f:
        f.write(f"# The {width:g} m slice at t = {t_last:g} s ({len(rows)} particles, from "
                f"{out}); run_scaling.py --scans snapshots\n")
        f.write(f'extends = "{os.path.join(ROOT, "cases", "base_slice300.toml")}"\n\n'
                f"[screen]\nslice_width = {width}\n")
        for r in rows:
            f.write(f'\n[[particle]]\nmaterial = "{args.snap_material}"\nradius = {r["radius"]}\n'
                    f'position = [{r["x"]}, {r["y"]}, {r["z"]}]\n'
                    f'velocity = [{r["vx"]}, {r["vy"]}, {r["vz"]}]\n'
                    f'angular_velocity = [{r["wx"]}, {r["wy"]}, {r["wz"]}]\n')
    os.replace(tmp, case)
    log(f"snapshot: {case}, {len(rows)} particles at t = {t_last:g} s")
    return case


def snapshots_scan(args, work):
    """The screen slices from their snapshots, each width timed once per round."""
    exe = args.pelletdem
    widths = [float(w) for w in args.widths.split(",")]
    threads = [int(x) for x in args.threads.split(",")]
    cache = args.snap_cache or os.path.join(work, "snapshots")
    os.makedirs(cache, exist_ok=True)
    cases = {w: snapshot_case(args, exe, w, cache, max(threads)) for w in widths}
    rows = ["| threads | round | " + " | ".join(f"{w:g} m: particles, µs (rebuild, pairs)"
                                                for w in widths) +
            " | " + " | ".join(f"{w:g} m / {widths[0]:g} m" for w in widths[1:]) + " |",
            "|---:|---:|" + "---:|" * (2 * len(widths) - 1)]
    summary = []
    for t in threads:
        ratios = {w: [] for w in widths[1:]}
        for rnd in range(args.snap_rounds):
            order = widths[rnd % len(widths):] + widths[:rnd % len(widths)]
            cost = {}
            for w in order:
                out = os.path.join(work, f"snap_w{w:g}_t{t}")
                cmd = [exe, "run", cases[w], "--out", out, "-q", "--threads", str(t),
                       "--set", f"simulation.duration={args.snap_window}",
                       "--set", "output.vtk_interval=0", "--set", "output.streams_interval=0.05"]
                with open(out + ".log", "w") as f:
                    subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
                cost[w] = perf_window(os.path.join(out, "performance.csv"))
            cells = [f"{cost[w][0]:.0f}, {cost[w][1]['wall_s']:.4f} "
                     f"({cost[w][1]['rebuild_s']:.4f}, {cost[w][1]['pair_forces_s']:.4f})"
                     for w in widths]
            rel = []
            for w in widths[1:]:
                r = cost[w][1]["wall_s"] / cost[widths[0]][1]["wall_s"]
                ratios[w].append(r)
                rel.append(f"{r:.2f}")
            rows.append(f"| {t} | {rnd + 1} | " + " | ".join(cells) + " | " + " | ".join(rel) +
                        " |")
        for w in widths[1:]:
            r = sorted(ratios[w])
            summary.append(f"snapshots: {t} thread(s), {w:g} m against {widths[0]:g} m at "
                           f"t = {args.snap_time:g} s: median {statistics.median(r):.2f} over "
                           f"{len(r)} rounds (range {r[0]:.2f}–{r[-1]:.2f})")
    return "\n".join(rows) + "\n\n" + "\n".join(f"- {x}" for x in summary)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--pelletdem", default=None, help="default: BUILD/pelletdem")
    ap.add_argument("--work", default=os.path.join(ROOT, "bench", "scaling", "work"))
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--scans", default="bed,screen")
    ap.add_argument("--bed-n", default="10000,20000,50000,100000,200000,400000")
    ap.add_argument("--bed-steps", type=int, default=100)
    ap.add_argument("--bed-reps", type=int, default=None,
                    help="rounds (default 7), or with --bed-sequential repetitions per N "
                         "(default 3)")
    ap.add_argument("--bed-settle", type=float, default=0.3, help="s of settling per N")
    ap.add_argument("--bed-cache", default=None,
                    help="folder for the settled beds (bench_settled_bed --bed-cache): a rerun "
                         "starts from them instead of settling again")
    ap.add_argument("--bed-sequential", action="store_true",
                    help="time each N in turn (best of R) instead of in interleaved rounds "
                         "(bench_settled_bed --interleave, the default: R rounds each taking "
                         "every N once, so that the machine's drift falls on all N alike)")
    ap.add_argument("--bed-round-psteps", type=float, default=4e7,
                    help="with interleaved rounds, particle-steps timed per N in a round")
    ap.add_argument("--widths", default="0.3,0.6,1.2,1.8",
                    help="widths and snapshots scans: slice widths, m (the first is the reference)")
    ap.add_argument("--widths-time", type=float, default=6.0,
                    help="widths scan: s simulated from empty")
    ap.add_argument("--widths-reps", type=int, default=1,
                    help="widths scan: repetitions, the order of the widths rotated each time")
    ap.add_argument("--widths-paired", action="store_true",
                    help="widths scan: run the widths at once, taking turns of --widths-slice "
                         "s (each alone on its threads while the others are stopped), so that "
                         "they share the machine's slow and fast minutes; wall times exclude "
                         "the stopped turns")
    ap.add_argument("--widths-slice", type=float, default=2.0,
                    help="with --widths-paired: s of each turn")
    ap.add_argument("--widths-min-n", type=float, default=4000,
                    help="widths scan: windows where the narrowest slice holds fewer particles "
                         "are shown but left out of the median")
    ap.add_argument("--snap-time", type=float, default=12.0,
                    help="snapshots scan: s simulated from empty to the snapshot")
    ap.add_argument("--snap-window", type=float, default=0.45,
                    help="snapshots scan: s simulated from the snapshot in each timing")
    ap.add_argument("--snap-rounds", type=int, default=3,
                    help="snapshots scan: rounds, each timing every width once (rotated order)")
    ap.add_argument("--snap-cache", default=None,
                    help="snapshots scan: folder for the snapshot cases (default WORK/snapshots): "
                         "a rerun starts from them")
    ap.add_argument("--snap-material", default="pellet",
                    help="snapshots scan: material of the snapshot's particles")
    ap.add_argument("--screen-width", type=float, default=0.9, help="m, slice width")
    ap.add_argument("--screen-time", type=float, default=8.0, help="s simulated from empty")
    args = ap.parse_args()
    if args.bed_reps is None:
        args.bed_reps = 3 if args.bed_sequential else 7
    args.pelletdem = args.pelletdem or os.path.join(args.build, "pelletdem")
    os.makedirs(args.work, exist_ok=True)
    t0 = time.time()
    parts = []
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    parts.append(f"commit {commit}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                 f"nproc {os.cpu_count()}, load average {os.getloadavg()[0]:.2f} at start")
    scans = args.scans.split(",")
    if "bed" in scans:
        parts.append("### Settled bed\n\n" + bed_scan(args, work=args.work))
    if "screen" in scans:
        parts.append(f"### Screen slice {args.screen_width:g} m wide, filling from empty\n\n" +
                     screen_scan(args, work=args.work))
    if "widths" in scans:
        parts.append(f"### Screen slices {args.widths} m wide, {args.widths_time:g} s from "
                     "empty, cost per particle-step in 1 s windows\n\n" +
                     widths_scan(args, work=args.work))
    if "snapshots" in scans:
        parts.append(f"### Screen slices {args.widths} m wide from snapshots at "
                     f"{args.snap_time:g} s, {args.snap_window:g} s each\n\n" +
                     snapshots_scan(args, work=args.work))
    parts.append(f"load average {os.getloadavg()[0]:.2f} at end; {time.time() - t0:.0f} s in all")
    text = "\n\n".join(parts) + "\n"
    open(os.path.join(args.work, "scaling.md"), "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
