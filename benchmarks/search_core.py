"""The search core's cost: readable against compiled, and a compiled A* as the floor.

    python benchmarks/search_core.py [--rows 3] [--planners dstar-lite,field-dstar,nspmr-m]
                                     [--rays 8,72] [--maps all|small|NAME,...]
                                     [--max-steps N] [--out search_core.jsonl] [--compile]

For every planner, ray count and row (``--rows`` evenly spread rows of each MovingAI dev
map, read in place from ``../shared/maps/movingai`` or ``$NSPMR_MOVINGAI_DIR``) it runs the
planner twice in this process, with the readable core (``NSPMR_REFERENCE=1``) and with the
compiled one, and records the CPU time of the planner's ``act`` (``time.process_time``
around each call: the machine may be shared, and CPU time is less disturbed than wall
time), the steps, the expansions, and whether the two runs are identical (status, steps,
trajectory, statistics).  On the compiled run's last state it then times a compiled A*
(:mod:`nspmr.kernels.search_floor`) over the same graph, costs and heuristic, from the
robot's last cell: the floor for one expansion.  Kernels are loaded before anything is
timed.  Each record is one JSON line of ``--out``; a second run with the same ``--out``
skips the records already there (resumable).  The summary pools every record: per planner
and ray count, microseconds per step and per expansion, readable and compiled, the ratio,
and the floor; then the planning time of a run of a few steps.  ``--compile`` first
times the kernels' compilation in a child process with an empty numba cache, and their
loading from the cache in a second one.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
MOVINGAI = pathlib.Path(os.environ.get("NSPMR_MOVINGAI_DIR",
                                       HERE.parent.parent / "shared" / "maps" / "movingai"))
SMALL = ["empty-16-16", "random-32-32-10", "room-32-32-4"]
WARM = ("import time; t = time.perf_counter(); from nspmr.planners.search import twin as t2; "
        "t2.warm_up(); print(time.perf_counter() - t)")


fail = harness.fail


def parse(argv):
    ap = harness.parser(__doc__)          # one error: line, exit 2
    ap.add_argument("--rows", type=int, default=3, help="rows per map (default 3)")
    ap.add_argument("--planners", default="dstar-lite,field-dstar,nspmr-m")
    ap.add_argument("--rays", default="8,72", help="ray counts (default 8,72)")
    ap.add_argument("--maps", default="all", help="all, small, or map names without .map")
    ap.add_argument("--max-steps", type=int, default=None, help="cap on steps per run")
    ap.add_argument("--out", default="search_core.jsonl", help="JSON lines, resumable")
    ap.add_argument("--compile", action="store_true",
                    help="also time the kernels' compilation and their loading from cache")
    a = ap.parse_args(argv)
    if a.rows < 1:
        fail("--rows must be at least 1")
    try:
        a.rays = [int(r) for r in a.rays.split(",")]
    except ValueError:
        fail(f"--rays must be integers separated by commas, got {a.rays!r}")
    if any(r < 8 or r % 8 for r in a.rays):
        fail("--rays must be multiples of 8")
    a.planners = a.planners.split(",")
    bad = [p for p in a.planners if p not in ("dstar-lite", "field-dstar", "nspmr-m")]
    if bad:
        fail(f"--planners: {bad[0]!r} does not use the search core")
    if a.max_steps is not None and a.max_steps < 1:
        fail("--max-steps must be at least 1")
    if not MOVINGAI.is_dir():
        fail(f"the MovingAI maps are not in {MOVINGAI} (set NSPMR_MOVINGAI_DIR)")
    names = sorted(p.stem for p in MOVINGAI.glob("*.map"))
    if a.maps == "small":
        a.maps = SMALL
    elif a.maps == "all":
        a.maps = names
    else:
        a.maps = a.maps.split(",")
        unknown = [m for m in a.maps if m not in names]
        if unknown:
            fail(f"--maps: no map {unknown[0]!r} in {MOVINGAI}")
    return a


def timed_run(nspmr, scen, planner, rays, max_steps, reference: bool):
    """(result, CPU seconds in act, the planner) of one run with the chosen core."""
    os.environ["NSPMR_REFERENCE"] = "1" if reference else "0"
    p = nspmr.make_planner(planner, rays=rays)
    act, spent = p.act, [0.0]

    def counted(obs):
        t = time.process_time()
        try:
            return act(obs)
        finally:
            spent[0] += time.process_time() - t

    p.act = counted
    r = nspmr.simulate(scen, p, max_steps=max_steps)
    return r, spent[0], p


def expansions(stats) -> int:
    return int(stats.get("cells_expanded", stats.get("expansions", 0)))


def floor(p):
    """(expansions, CPU seconds per A*) on the compiled run's last graph, or None."""
    from nspmr.kernels.search import START
    from nspmr.kernels.search_floor import astar
    t = getattr(p, "search", None) if p.name == "nspmr-m" else getattr(p, "twin", None)
    if t is None or not hasattr(t, "sc"):
        return None
    sc = t.sc.copy()
    # from the robot's start (cell or lattice point (0, 0)) to the goal, on what it learnt
    sc[START] = t.local(0) if p.name == "nspmr-m" else t.local(0, 0)
    args = (sc, t.gra, t.gc, t.fp)
    astar(*args)
    n, t0, reps = 0, time.process_time(), 0
    while time.process_time() - t0 < 0.02:
        n, _ = astar(*args)
        reps += 1
    return int(n), (time.process_time() - t0) / reps


def measure(nspmr, task, max_steps):
    mapfile, scenfile, row, planner, rays = task
    scen = nspmr.load_scenario(mapfile, scen=scenfile, row=row)
    ref, ref_cpu, _ = timed_run(nspmr, scen, planner, rays, max_steps, True)
    fast, fast_cpu, p = timed_run(nspmr, scen, planner, rays, max_steps, False)
    same = (ref.status == fast.status and ref.steps == fast.steps and ref.message == fast.message
            and ref.trajectory == fast.trajectory and ref.stats == fast.stats)
    fl = floor(p)
    return {"map": pathlib.Path(mapfile).stem, "row": row, "planner": planner, "rays": rays,
            "status": str(ref.status.value), "steps": ref.steps,
            "expansions": expansions(ref.stats), "same": same,
            "readable_cpu_s": ref_cpu, "compiled_cpu_s": fast_cpu,
            "astar_expansions": None if fl is None else fl[0],
            "astar_cpu_s": None if fl is None else fl[1]}


def tasks(a, nspmr):
    out = []
    for m in a.maps:
        scen = next(iter(sorted(MOVINGAI.glob(m + "*.scen"))), None)
        if scen is None:
            continue
        n = len(nspmr.world.maps.load_movingai_scen(str(scen), nspmr.world.maps.load_movingai_map(
            str(MOVINGAI / (m + ".map")))))
        rows = sorted({round(k * (n - 1) / max(1, a.rows - 1)) for k in range(a.rows)})
        for row in rows:
            for planner in a.planners:
                for rays in a.rays:
                    out.append((str(MOVINGAI / (m + ".map")), str(scen), row, planner, rays))
    return out


def short_runs(nspmr) -> None:
    """Planning time of a run of a few steps (paper-1, start and goal 0.4 m apart), both
    cores: the set-up the robot pays before it has seen much (best of 5 runs)."""
    import dataclasses
    scen = dataclasses.replace(nspmr.load_scenario("paper-1"), start=(1.0, 1.0),
                               goal=(1.4, 1.0))
    for planner in ("dstar-lite", "field-dstar", "nspmr-m"):
        line = []
        for reference in (True, False):
            best = min(timed_run(nspmr, scen, planner, 72, None, reference)[1]
                       for _ in range(5))
            line.append(f"{'readable' if reference else 'compiled'} {best * 1e3:.3f} ms")
        r = nspmr.simulate(scen, planner, rays=72)
        print(f"short run ({r.steps} steps), {planner}: {', '.join(line)}")


def summary(records) -> None:
    groups: dict = {}
    for r in records:
        groups.setdefault((r["planner"], r["rays"]), []).append(r)
    print(f"{'planner':12} {'rays':>4} {'rows':>4} {'same':>5} {'us/step ref':>11} "
          f"{'us/step':>8} {'ratio':>6} {'us/exp ref':>10} {'us/exp':>7} {'A* us/exp':>9} "
          f"{'x floor':>7}")
    for (planner, rays), rs in sorted(groups.items()):
        steps = sum(r["steps"] for r in rs) or 1
        exp = sum(r["expansions"] for r in rs) or 1
        ref = sum(r["readable_cpu_s"] for r in rs)
        fast = sum(r["compiled_cpu_s"] for r in rs)
        fl = [r for r in rs if r["astar_cpu_s"] and r["astar_expansions"]]
        a_exp = (sum(r["astar_cpu_s"] for r in fl) / sum(r["astar_expansions"] for r in fl)
                 if fl else float("nan"))
        print(f"{planner:12} {rays:4d} {len(rs):4d} {sum(r['same'] for r in rs):5d} "
              f"{ref / steps * 1e6:11.1f} {fast / steps * 1e6:8.1f} "
              f"{ref / max(fast, 1e-12):6.1f} {ref / exp * 1e6:10.3f} {fast / exp * 1e6:7.3f} "
              f"{a_exp * 1e6:9.3f} {fast / exp / a_exp:7.1f}")


def main(argv=None) -> int:
    a = parse(argv)
    import nspmr
    import nspmr.world.maps  # the MovingAI readers
    from nspmr.planners.search import twin as _search_twin
    if a.compile:
        env = dict(os.environ)
        with tempfile.TemporaryDirectory() as cache:
            env["NUMBA_CACHE_DIR"] = cache
            for what in ("compile (empty cache)", "load (from the cache)"):
                out = subprocess.run([sys.executable, "-c", WARM], env=env, text=True,
                                     capture_output=True, check=True)
                print(f"kernels, {what}: {float(out.stdout):.2f} s")
    _search_twin.warm_up()
    out = pathlib.Path(a.out)
    records = [json.loads(line) for line in out.read_text().splitlines()
               if line.strip().endswith("}")] if out.exists() else []
    done = {(r["map"], r["row"], r["planner"], r["rays"]) for r in records}
    with out.open("a") as f:
        for t in tasks(a, nspmr):
            key = (pathlib.Path(t[0]).stem, t[2], t[3], t[4])
            if key in done:
                continue
            rec = measure(nspmr, t, a.max_steps)
            records.append(rec)
            f.write(json.dumps(rec) + "\n")
            f.flush()
            print(f"{key[0]}#{key[1]} {key[2]} {key[3]}: {rec['steps']} steps, "
                  f"{'same' if rec['same'] else 'DIFFERENT'}, readable "
                  f"{rec['readable_cpu_s']:.3f} s, compiled {rec['compiled_cpu_s']:.3f} s",
                  flush=True)
    summary([r for r in records if (r["planner"] in a.planners and r["rays"] in a.rays
                                    and r["map"] in a.maps)])
    short_runs(nspmr)
    return 0 if all(r["same"] for r in records) else 1


if __name__ == "__main__":
    raise SystemExit(main())
