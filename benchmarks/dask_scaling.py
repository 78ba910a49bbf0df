"""Scale-out: one sweep on a Dask LocalCluster with 1 worker, then with 2.

Runs the same `nspmr bench --dask local` sweep (rows of two MovingAI maps; bug2, tangentbug and dstar-lite by default)
into two fresh databases, with ``--workers 1`` and ``--workers 2``, and prints the wall time
of each and their ratio.  Both sweeps run in one sitting, one after the other, so the ratio is
from one run; the machine's other load still adds noise.

    python benchmarks/dask_scaling.py [--every K] [--nspmr PATH]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
MAPS = pathlib.Path(os.environ.get("NSPMR_MOVINGAI_DIR",
                                   HERE.parent.parent / "shared" / "maps" / "movingai"))
PAIRS = [("room-64-64-16.map", "room-64-64-16-even-1.scen"),
         ("random-64-64-20.map", "random-64-64-20-even-10.scen")]


def sweep(nspmr: str, workers: int, limit: int, db: str, planners: str) -> float:
    argv = [nspmr, "bench", "--dask", "local", "--workers", str(workers), "--no-progress",
            "-p", planners, "--db", db, "--no-trajectories", "--limit", str(limit)]
    for m, s in PAIRS:
        argv += ["--map", str(MAPS / m), "--scen", str(MAPS / s)]
    t0 = time.perf_counter()
    out = subprocess.run(argv, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        # an older nspmr without --no-trajectories: try once without it
        if "--no-trajectories" in out.stderr:
            argv.remove("--no-trajectories")
            t0 = time.perf_counter()
            out = subprocess.run(argv, capture_output=True, text=True)
            wall = time.perf_counter() - t0
        if out.returncode != 0:
            sys.exit(f"error: {' '.join(argv)}: {out.stderr.strip()}")
    print(out.stdout.strip().splitlines()[-1])
    return wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--limit", type=int, default=30, help="rows per map (default 30)")
    ap.add_argument("--nspmr", default=shutil.which("nspmr") or "nspmr")
    ap.add_argument("--planners", default="bug2,tangentbug,dstar-lite")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="nspmr-dask-")
    one = sweep(a.nspmr, 1, a.limit, os.path.join(tmp, "w1.sqlite"), a.planners)
    two = sweep(a.nspmr, 2, a.limit, os.path.join(tmp, "w2.sqlite"), a.planners)
    print(f"1 worker: {one:.1f} s; 2 workers: {two:.1f} s; speed-up {one / two:.2f}x "
          f"({os.cpu_count()} cores)")
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
