"""How much a stored trajectory costs in a bench database, and what other encodings would.

    python benchmarks/trajectory_size.py [DB]

Without DB it runs a small sweep (paper-1 and ten rows of the MovingAI
room-32-32-4 map, four planners) into a temporary database first.  It prints
the mean bytes per run of each column of the ``trajectories`` table, and the
trajectory (x, y) under other encodings for comparison: raw float64, plain
zlib of float64, zlib of float32 (lossy), and the stored byte-shuffled zlib.
"""

from __future__ import annotations

import os
import sqlite3
import sys
import tempfile
import zlib

import numpy as np

from nspmr.cli import main
from nspmr.evaluation.trajectories import pack, unpack

MOVINGAI = os.environ.get("NSPMR_MOVINGAI_DIR", os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "maps", "movingai"))


def sweep(db: str) -> None:
    argv = ["bench", "--scenario", "paper-1", "--planners", "nspmr,bug1,bug2,tangentbug",
            "--db", db, "--no-progress"]
    room = os.path.join(MOVINGAI, "room-32-32-4.map")
    if os.path.isfile(room):
        argv += ["--map", room, "--scen", os.path.join(MOVINGAI, "room-32-32-4-even-10.scen"),
                 "--limit", "10"]
    assert main(argv) == 0


def measure(db: str) -> None:
    conn = sqlite3.connect(db)
    rows = conn.execute("SELECT points, xy, times, events, meta FROM trajectories").fetchall()
    if not rows:
        sys.exit(f"{db}: no stored trajectories")
    n = len(rows)
    tot = {k: 0 for k in ("points", "xy", "times", "events", "meta", "raw f8", "zlib f8",
                          "zlib f4 (lossy)", "shuffled, interleaved")}
    for points, xy, times, events, meta in rows:
        a = unpack(xy, 2 * points).reshape(2, points).T
        tot["points"] += points
        tot["xy"] += len(xy)
        tot["times"] += len(times)
        tot["events"] += len(events)
        tot["meta"] += len(meta)
        tot["raw f8"] += a.nbytes
        tot["zlib f8"] += len(zlib.compress(a.tobytes(), 9))
        tot["zlib f4 (lossy)"] += len(zlib.compress(a.astype("<f4").tobytes(), 9))
        tot["shuffled, interleaved"] += len(pack(a))
    print(f"{n} runs, {tot['points'] / n:.1f} points a run on average")
    stored = tot["xy"] + tot["times"] + tot["events"] + tot["meta"]
    print(f"stored per run: {stored / n:.0f} bytes = xy {tot['xy'] / n:.0f} + times "
          f"{tot['times'] / n:.0f} + events {tot['events'] / n:.0f} + meta "
          f"{tot['meta'] / n:.0f}")
    print("the path (x, y) alone, bytes per run:")
    for k in ("raw f8", "zlib f8", "zlib f4 (lossy)", "shuffled, interleaved", "xy"):
        label = "stored (shuffled, x then y)" if k == "xy" else k
        print(f"  {label:<28} {tot[k] / n:8.0f}")


if __name__ == "__main__":
    if len(sys.argv) > 1:
        measure(sys.argv[1])
    else:
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "size.sqlite")
            sweep(path)
            measure(path)
