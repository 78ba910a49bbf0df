"""Wall time of a MovingAI sweep with ``nspmr bench``, for any installed nspmr, and its memory.

    python benchmarks/sweep.py --nspmr /work/rel01/.venv/bin/nspmr [--every 50] [--workers 2]
    python benchmarks/sweep.py --nspmr .venv/bin/nspmr --every 50
    python benchmarks/sweep.py --nspmr A --nspmr B ...      # several, one after the other

It runs one ``nspmr bench`` over the 10 dev maps in ``$NSPMR_MOVINGAI_DIR``
(default ``/work/shared/maps/movingai``) and their ``.scen`` rows, with the
planners nspmr, dstar-lite, bug2 and tangentbug on ``--workers`` local
processes, into a fresh SQLite database, and times the whole process.
``--every K`` takes every K-th row of each ``.scen`` file (rows 0, K, 2K,
...: a sampled copy of the file in a temporary directory, the maps read in
place); ``--every 1`` is the full sweep (all 5,119 rows, 20,476 runs).  The
peak resident memory is that of the largest process of the sweep (the bench
process or one of its workers), read with
``resource.getrusage(RUSAGE_CHILDREN)`` in a wrapper process.

Give several ``--nspmr`` executables to time them one after the other in one
sitting; the table prints the wall time of each and its ratio to the first.  A plain
script, not a test: quote ratios of one run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

DEV = os.environ.get("NSPMR_MOVINGAI_DIR", "/work/shared/maps/movingai")
MAPS = ["empty-16-16", "random-32-32-10", "room-32-32-4", "maze-32-32-4", "random-64-64-20",
        "room-64-64-16", "warehouse-10-20-10-2-2", "maze-128-128-10", "Boston_0_256", "lak303d"]
PLANNERS = "nspmr,dstar-lite,bug2,tangentbug"

WRAP = """
import json, resource, subprocess, sys, time
t = time.perf_counter()
p = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
wall = time.perf_counter() - t
print(json.dumps({"code": p.returncode, "wall": wall, "err": p.stderr[-2000:],
                  "maxrss_kb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}))
"""


def scen_of(name: str) -> str:
    for f in sorted(os.listdir(DEV)):
        if f.startswith(name + "-") and f.endswith(".scen") or f == name + ".scen":
            return os.path.join(DEV, f)
    raise SystemExit(f"error: no .scen file for {name} in {DEV}")


def rows_of(scen: str) -> int:
    with open(scen, encoding="utf-8") as f:
        return sum(1 for line in f if line.strip()) - 1      # first line: version


def sample(scen: str, every: int, into: str) -> str:
    """A copy of ``scen`` (in a temporary directory) with every ``every``-th row."""
    with open(scen, encoding="utf-8") as f:
        lines = [line for line in f if line.strip()]
    path = os.path.join(into, os.path.basename(scen))
    with open(path, "w", encoding="utf-8") as f:
        f.write(lines[0])
        f.writelines(lines[1::every])
    return path


def sweep(exe: str, every: int, workers: int, planners: str, maps: list[str]) -> dict:
    """One ``nspmr bench`` over the sampled rows of all the maps: wall time, peak memory."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [exe, "bench"]
        rows = 0
        for m in maps:
            scen = sample(scen_of(m), every, tmp)
            rows += rows_of(scen)
            cmd += ["--map", os.path.join(DEV, m + ".map"), "--scen", scen]
        cmd += ["--planners", planners, "--workers", str(workers),
                "--db", os.path.join(tmp, "sweep.sqlite"), "--no-progress"]
        p = subprocess.run([sys.executable, "-c", WRAP, *cmd], capture_output=True,
                           text=True, check=True)
        got = json.loads(p.stdout)
        if got["code"] != 0:
            raise SystemExit(f"error: {' '.join(cmd)} exited {got['code']}: {got['err']}")
        return {"rows": rows, "runs": rows * len(planners.split(",")), "wall": got["wall"],
                "maxrss_mb": got["maxrss_kb"] / 1024, "command": " ".join(cmd)}


def label(exe: str) -> str:
    """/work/rel01/.venv/bin/nspmr -> rel01"""
    return os.path.basename(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(exe))))) or exe


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nspmr", action="append", required=True,
                    help="an nspmr executable (repeatable: timed one after the other)")
    ap.add_argument("--every", type=int, default=1,
                    help="take every K-th row of each .scen file (default: all rows)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--planners", default=PLANNERS)
    ap.add_argument("--maps", default=",".join(MAPS))
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args()
    if args.every < 1:
        raise SystemExit("error: --every must be at least 1")
    maps = args.maps.split(",")
    results = {}
    load = os.getloadavg()[0]
    for exe in args.nspmr:
        results[exe] = sweep(exe, args.every, args.workers, args.planners, maps)
        print(f"  {label(exe)}: {results[exe]['wall']:.1f} s", file=sys.stderr, flush=True)
    first = args.nspmr[0]
    r0 = results[first]
    print(f"{len(maps)} maps, every {args.every}-th row: {r0['rows']} rows x "
          f"{args.planners} = {r0['runs']} runs, {args.workers} workers "
          f"(load average {load:.1f} before, {os.getloadavg()[0]:.1f} after)")
    print(f"{'nspmr':<12} {'wall s':>8} {'peak MB':>8} {'vs first':>9}")
    for e in args.nspmr:
        r = results[e]
        print(f"{label(e):<12} {r['wall']:>8.1f} {r['maxrss_mb']:>8.0f} "
              f"{r0['wall'] / r['wall']:>8.2f}x")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
