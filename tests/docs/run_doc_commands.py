# SPDX-License-Identifier: Apache-2.0
"""Runs every command the README and the tutorial show, in order, on a fresh folder, and fails if
one fails.

The commands are the fenced ```sh blocks of each document (indented blocks and ```text blocks
are synopses with placeholders, not commands). Each block runs as one bash script
(set -euo pipefail) in a scratch folder that holds the repository's cases/, data/, scripts/ and
docs/ and build/release/pelletdem pointing at the binary under test, so the commands run as a
user types them in a checkout and write their outputs (out/, their own folders) there, never in
the source tree.

`bash scripts/setup` installs, builds and runs the main job; here the build is the one under
test, so the block runs the main job exactly as setup does. `bash scripts/test` is this very
suite and is not run again. Blocks that call pvpython need Debian's ParaView and xvfb-run: they
are skipped, with a note, where those are missing, except under CI (CI set), where that fails.

    python3 tests/docs/run_doc_commands.py --exe build/release/pelletdem --source . \\
        --work /tmp/pdem_docs README.md docs/tutorial.md
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

MAIN_JOB = "build/release/pelletdem run cases/quickstart.toml --out out/quickstart"


def sh_blocks(path):
    """(first line number, text) of every ```sh block of a Markdown file."""
    blocks, current, start = [], None, 0
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            fence = re.match(r"^\s*```(\S*)\s*$", line)
            if current is None and fence and fence.group(1) == "sh":
                current, start = [], n + 1
            elif current is not None and fence:
                blocks.append((start, "".join(current)))
                current = None
            elif current is not None:
                current.append(line)
    if current is not None:
        sys.exit(f"{path}:{start - 1}: a ```sh block is never closed")
    return blocks


def prepare(work, source, exe):
    if os.path.exists(work):
        shutil.rmtree(work)
    os.makedirs(os.path.join(work, "build", "release"))
    for name in ("cases", "data", "scripts", "docs"):
        os.symlink(os.path.join(source, name), os.path.join(work, name))
    os.symlink(os.path.abspath(exe), os.path.join(work, "build", "release", "pelletdem"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", required=True, help="the pelletdem binary under test")
    ap.add_argument("--source", required=True, help="the repository")
    ap.add_argument("--work", required=True, help="scratch folder (emptied first)")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per block")
    ap.add_argument("docs", nargs="+", help="Markdown files, relative to --source")
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    prepare(a.work, source, a.exe)
    have_paraview = shutil.which("pvpython") and shutil.which("xvfb-run")
    failed, ran = [], 0
    for doc in a.docs:
        blocks = sh_blocks(os.path.join(source, doc))
        if not blocks:
            failed.append(f"{doc}: no ```sh block: nothing the test can run")
        for line, text in blocks:
            where = f"{doc}:{line}"
            lines = []
            for cmd in text.splitlines():
                if cmd.strip() == "bash scripts/setup":
                    lines.append(MAIN_JOB + "   # what scripts/setup runs after installing")
                elif cmd.strip() == "bash scripts/test":
                    lines.append("true   # bash scripts/test: this suite")
                else:
                    lines.append(cmd)
            script = "\n".join(lines) + "\n"
            if "pvpython" in script and not have_paraview:
                if os.environ.get("CI"):
                    failed.append(f"{where}: pvpython or xvfb-run missing (scripts/setup installs them)")
                else:
                    print(f"skipped {where}: pvpython or xvfb-run missing", flush=True)
                continue
            t0 = time.monotonic()
            try:
                p = subprocess.run(["bash", "-euo", "pipefail", "-c", script], cwd=a.work,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   timeout=a.timeout, text=True)
                rc, out = p.returncode, p.stdout
            except subprocess.TimeoutExpired as e:
                out = e.stdout or ""
                rc, out = "timeout", out.decode(errors="replace") if isinstance(out, bytes) else out
            dt = time.monotonic() - t0
            ran += 1
            first = script.strip().splitlines()[0] if script.strip() else ""
            if rc == 0:
                print(f"ok {dt:7.1f} s  {where}: {first}", flush=True)
            else:
                tail = "\n".join(out.splitlines()[-25:])
                failed.append(f"{where}: exit {rc} after {dt:.1f} s\n{script}--- output (last lines):\n{tail}")
                print(f"FAILED {where} (exit {rc})", flush=True)
    print(f"{ran} blocks run, {len(failed)} failed")
    for f in failed:
        print("\n" + f)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
