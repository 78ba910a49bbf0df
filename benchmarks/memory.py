"""Peak resident memory of one process running planners on a 256 x 256 MovingAI map.

    python benchmarks/memory.py [--python /work/rel01/.venv/bin/python] [--rows 0,480,959]
                                [--planners nspmr,dstar-lite,bug2,tangentbug]

A bench worker is one process running one run after another; this runs, in
a fresh process per planner, that planner on the given rows of
``Boston_0_256`` (256 x 256 cells) and prints the process's peak resident
memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) after importing the
package and after the runs.  ``--python`` runs the same under another
interpreter (e.g. release 0.1) in the same sitting.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

DEV = os.environ.get("NSPMR_MOVINGAI_DIR", "/work/shared/maps/movingai")

PROBE = """
import json, os, resource, sys
import nspmr
import numpy
rss = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
after_import = rss()
dev, planner, rows = sys.argv[1], sys.argv[2], [int(r) for r in sys.argv[3].split(",")]
steps = 0
for row in rows:
    s = nspmr.load_scenario(os.path.join(dev, "Boston_0_256.map"),
                            scen=os.path.join(dev, "Boston_0_256-even-10.scen"), row=row)
    steps += nspmr.simulate(s, planner).steps
print(json.dumps({"import_mb": after_import, "peak_mb": rss(), "steps": steps}))
"""


def measure(python: str, planner: str, rows: str) -> dict:
    p = subprocess.run([python, "-c", PROBE, DEV, planner, rows], capture_output=True,
                       text=True, check=True, cwd="/")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", action="append", default=None,
                    help="interpreter(s) to measure (default: this one)")
    ap.add_argument("--rows", default="0,480,959")
    ap.add_argument("--planners", default="nspmr,dstar-lite,bug2,tangentbug")
    args = ap.parse_args()
    pythons = args.python or [sys.executable]
    print(f"Boston_0_256 rows {args.rows}: peak resident memory of one process, MB "
          "(after import / after the runs)")
    print(f"{'planner':<11}" + "".join(f" {p[-40:]:>42}" for p in pythons))
    for planner in args.planners.split(","):
        line = f"{planner:<11}"
        for py in pythons:
            r = measure(py, planner, args.rows)
            line += f" {r['import_mb']:>27.0f} / {r['peak_mb']:>5.0f} ({r['steps']} st)"
        print(line, flush=True)


if __name__ == "__main__":
    main()
