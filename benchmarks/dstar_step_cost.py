"""D* Lite's cost per step on 256 x 256 maps, against release 0.1, trajectories compared.

    python benchmarks/dstar_step_cost.py [--rows 8] [--old /work/rel01/.venv/bin/python]
                                          [--profile]

A plain script, not a test: quote the ratio printed by one run.  It runs ``dstar-lite``
(72 rays, the defaults) on ``--rows`` evenly spread rows of ``Boston_0_256`` and
``lak303d`` (read in place from ``../shared/maps/movingai`` or ``$NSPMR_MOVINGAI_DIR``),
once with the interpreter of release 0.1 (a worktree of commit ea8e2b4 with its own venv)
and once with this checkout, each in a child process that uses only the public API
(``nspmr.load_scenario``, ``nspmr.simulate``).  It prints, per map, microseconds per step
of the whole ``simulate()`` call (world set-up included) and of the planner alone (its
``act``), both in CPU time of the child (``time.process_time``: the machine is shared, and
CPU time is far less disturbed by the other processes than wall time), the ratios old /
new, and whether every trajectory (status, steps, length within 1e-9 m) is the same.

What profiling found (``--profile``: cProfile of the new code on the same rows; 0.1's
profile is the first list below, taken on rows 100 and 500 of each map, 1,320 steps):

* In 0.1, 98 % of a step is planning.  Of that, the edge cost ``cost(u, v)`` was called
  1.04 million times for 1,320 steps (1.3 s of 6.3 s of profiled time, the largest
  item): once per neighbour in every expansion, once per neighbour in every
  ``min_successor``, and twice per edge in ``learn`` for every cell that entered the
  search box (a box that widens by a row of 256 cells makes 4,000 cost calls).
  ``calculate_key`` (240,000 calls, with ``h`` on tuples) was second, then the
  neighbour lists and dict look-ups of tuple vertices.
* The number of expansions, key updates and heap operations is fixed by the algorithm
  and the trajectories (which must not change), so the speed has to come from the cost
  of each operation, i.e. the data layout:
  1. vertices are ints (a cell id), not (i, j) tuples: g, rhs, U, the blocked and
     visited sets hash ints, and a neighbour is an addition away;
  2. ``succ(u)`` gives all finite edges of u in one call, from a bit mask of open
     directions per cell that is updated once when a cell is found blocked (0.1
     re-derived every edge from the blocked set, side cells included, at every use);
  3. the cells entering the box had both edge costs infinite before: they are recorded
     as such without calling ``cost``, and an edge whose old cost and far-end g are both
     infinite cannot change any rhs, so its new cost is not computed either.
* What is left (see ``--profile``) is the core itself: the lazy heap, ``calculate_key``
  and the dict look-ups of g and rhs, i.e. pure-Python bookkeeping of Fig. 4: per step
  about 150 ``calculate_key`` calls, 70 heap pushes and 1,400 dict look-ups.

Result (one run, ``--rows 8``, 5,567 steps, on the shared machine under a load of about
15): the planner 1.31x and the whole run 1.28x fewer CPU microseconds per step than 0.1,
trajectories identical.  Issue 13's goal of 3x is not met; it would need a compiled core
(numba over flat arrays of the box, reproducing 0.1's tie order in U exactly), which is
not written.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
MOVINGAI = pathlib.Path(os.environ.get("NSPMR_MOVINGAI_DIR",
                                       HERE.parent.parent / "shared" / "maps" / "movingai"))
MAPS = [("Boston_0_256.map", "Boston_0_256-even-10.scen"), ("lak303d.map", "lak303d-even-10.scen")]
OLD = "/work/rel01/.venv/bin/python"


def rows_of(scen: pathlib.Path, n: int) -> list[int]:
    total = sum(1 for line in scen.read_text().splitlines()[1:] if line.strip())
    return [round(k * (total - 1) / max(1, n - 1)) for k in range(n)] if n > 1 else [total // 2]


def child(n: int) -> None:
    """Run the rows in this interpreter and print one JSON record per run."""
    import nspmr

    # the planner's own CPU time: every act() call of the registered class, timed
    cls = nspmr.PLANNERS["dstar-lite"]
    act = cls.act
    spent = [0.0]

    def timed_act(self, obs):
        t = time.process_time()
        try:
            return act(self, obs)
        finally:
            spent[0] += time.process_time() - t

    cls.act = timed_act
    out = []
    for m, s in MAPS:
        for row in rows_of(MOVINGAI / s, n):
            scen = nspmr.load_scenario(str(MOVINGAI / m), scen=str(MOVINGAI / s), row=row)
            spent[0] = 0.0
            t0 = time.process_time()
            r = nspmr.simulate(scen, planner="dstar-lite")
            cpu = time.process_time() - t0
            out.append({"map": m, "row": row, "status": str(getattr(r.status, "value", r.status)),
                        "steps": r.steps, "length": r.path_length, "cpu_s": cpu,
                        "planning_s": spent[0]})
    print(json.dumps(out))


def profile(n: int) -> None:
    import cProfile
    import pstats

    cProfile.runctx("child(n)", globals(), {"child": child, "n": n}, "/tmp/dstar_step_cost.prof")
    pstats.Stats("/tmp/dstar_step_cost.prof").sort_stats("tottime").print_stats(15)


def run(python: str, n: int) -> list[dict]:
    proc = subprocess.run([python, __file__, "--child", "--rows", str(n)], capture_output=True,
                          text=True, check=True, cwd="/tmp")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=8, help="rows per map, evenly spread")
    ap.add_argument("--old", default=OLD, help="the interpreter of release 0.1")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--profile", action="store_true", help="cProfile this checkout instead")
    args = ap.parse_args()
    if args.child:
        return child(args.rows)
    if args.profile:
        return profile(args.rows)
    missing = [m for m, s in MAPS for f in (m, s) if not (MOVINGAI / f).is_file()]
    if missing:
        sys.exit(f"error: {MOVINGAI / missing[0]} not found (set NSPMR_MOVINGAI_DIR)")
    if not pathlib.Path(args.old).is_file():
        sys.exit(f"error: --old: {args.old} not found (release 0.1's interpreter)")
    old, new = run(args.old, args.rows), run(sys.executable, args.rows)
    same = all(a["status"] == b["status"] and a["steps"] == b["steps"]
               and abs(a["length"] - b["length"]) <= 1e-9 for a, b in zip(old, new))
    print(f"{'map':<14} {'runs':>4} {'steps':>6} {'0.1 run us':>11} {'new run us':>11} "
          f"{'ratio':>6} {'0.1 plan us':>11} {'new plan us':>11} {'ratio':>6}")
    for m, _ in [*MAPS, ("all", None)]:
        a = [r for r in old if m in ("all", r["map"])]
        b = [r for r in new if m in ("all", r["map"])]
        steps = sum(r["steps"] for r in a)
        ca, cb = (sum(r["cpu_s"] for r in x) / steps * 1e6 for x in (a, b))
        pa, pb = (sum(r["planning_s"] for r in x) / steps * 1e6 for x in (a, b))
        print(f"{m.removesuffix('.map'):<14} {len(a):>4} {steps:>6} {ca:>11.1f} {cb:>11.1f} "
              f"{ca / cb:>6.2f} {pa:>11.1f} {pb:>11.1f} {pa / pb:>6.2f}")
    print(f"trajectories identical (status, steps, length within 1e-9 m): {same}")


if __name__ == "__main__":
    main()
