"""Verdict soundness: does any planner answer ``unreachable`` where the goal is reachable?

    python benchmarks/verdicts.py [--planners bug1,bug2,...] [--radii 0,0.105]
                                  [--suite-seeds 10] [--rows-per-map 10] [--workers 2]
                                  [--timeout 60] [--json out.json] [--records runs.jsonl]

Runs every planner on the generated suite worlds (seeds 1..N of each suite),
on a sample of rows of every MovingAI dev map (``$NSPMR_MOVINGAI_DIR``, by
default ``../shared/maps/movingai`` beside the repository; every row with ``--rows-per-map 0``)
and on the nav2 depot map's pairs (``$NSPMR_DEPOT``, by default
``../shared/maps/ros/depot.yaml`` beside the repository), at each robot radius.
What is not found is skipped, with a line on stderr saying so.  The reference is the exact optimum of the
same scenario with the same radius (:func:`nspmr.evaluation.optimum.shortest_path`:
the visibility graph among the grown polygons, or octile A* over the inflated
cells): a goal it reaches is reachable.  A task whose start or goal is within
the radius of an obstacle is refused by the simulator and counted as
``refused``.

It prints, per planner, the runs and their statuses, with ``unreachable``
split into ``unreachable ok`` (the reference agrees) and ``UNSOUND`` (the
reference reaches the goal), lists every unsound run, and exits 1 if there
is one.  The machine's load changes which runs hit ``--timeout``, never a
verdict.

With ``--records FILE`` every task's records are appended to FILE (JSON lines)
as the task finishes, and a second start with the same settings resumes: the
tasks already in FILE are not run again (a FILE made with other settings is
refused, so two sweeps never mix).  Use it for the long sweeps
(``--rows-per-map 0`` is tens of hours on two cores).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import pathlib
import sys
import time
from collections import Counter, defaultdict

import nspmr

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

MOVINGAI = harness.movingai_dir()
DEPOT = pathlib.Path(os.environ.get("NSPMR_DEPOT", pathlib.Path(__file__).resolve().parents[2]
                                    / "shared" / "maps" / "ros" / "depot.yaml"))
#: start/goal pairs on the depot map (metres): the ones issue 19 and tests/test_radius.py name
DEPOT_PAIRS = [((13.0, 5.5), (20.0, 4.2)), ((14.0, 5.5), (20.0, 4.2)), ((1.0, 1.0), (9.0, 7.0))]


def worlds(suite_seeds: int, rows_per_map: int) -> list[tuple]:
    """The tasks, as (key, how) pairs that :func:`scenario` turns into a scenario."""
    from nspmr.scenarios.generate import SUITES

    out = [(f"{s}:{seed}", ("suite", s, seed)) for s in SUITES for seed in range(1, suite_seeds + 1)]
    for m in sorted(MOVINGAI.glob("*.map")):
        scen = next(iter(sorted(MOVINGAI.glob(m.stem + "-*.scen"))), None)
        if scen is None:
            continue
        n = sum(1 for line in scen.read_text().splitlines()[1:] if line.strip())
        k = 1 if rows_per_map <= 0 else max(1, n // rows_per_map)
        out += [(f"{m.stem}#{row}", ("map", str(m), str(scen), row)) for row in range(0, n, k)]
    if not out or not any(how[0] == "map" for _, how in out):
        print(f"note: no MovingAI dev map in {MOVINGAI} (set NSPMR_MOVINGAI_DIR): skipped",
              file=sys.stderr)
    if DEPOT.is_file():
        out += [(f"depot {s}->{g}", ("depot", s, g)) for s, g in DEPOT_PAIRS]
    else:
        print(f"note: no depot map at {DEPOT} (set NSPMR_DEPOT): skipped", file=sys.stderr)
    return out


def scenario(how: tuple):
    if how[0] == "suite":
        from nspmr.scenarios.generate import SUITES
        return SUITES[how[1]](how[2])
    if how[0] == "map":
        return nspmr.load_scenario(how[1], scen=how[2], row=how[3])
    return nspmr.load_scenario(str(DEPOT), start=how[1], goal=how[2])


def run_task(task: tuple) -> list[dict]:
    """Every planner of ``task`` at one radius; one record per run."""
    from nspmr.evaluation.optimum import shortest_path

    key, how, radius, planners, timeout = task
    base = {"world": key, "radius": radius}
    try:
        scen = scenario(how).with_overrides(radius=radius)
        reachable = shortest_path(scen).reachable
    except nspmr.NspmrError as e:
        return [{**base, "planner": p, "status": "refused", "message": str(e)} for p in planners]
    out = []
    for p in planners:
        t0 = time.perf_counter()
        try:
            r = nspmr.simulate(scen, p, timeout=timeout)
            status, message = r.status.value, r.message
        except nspmr.NspmrError as e:
            status, message = "refused", str(e)
        if status == "unreachable":
            status = "UNSOUND" if reachable else "unreachable ok"
        out.append({**base, "planner": p, "status": status, "message": message,
                    "reachable": reachable, "seconds": round(time.perf_counter() - t0, 3)})
    return out


def table(rows: list[dict]) -> str:
    order = ["reached", "unreachable ok", "UNSOUND", "gave_up", "step_limit", "timeout",
             "collision", "invalid_action", "error", "refused"]
    counts: dict[str, Counter] = defaultdict(Counter)
    for r in rows:
        counts[r["planner"]][r["status"]] += 1
    cols = [c for c in order if any(c in v for v in counts.values())]
    lines = ["| planner | runs | " + " | ".join(cols) + " |",
             "|---|---:|" + "---:|" * len(cols)]
    for p, c in counts.items():
        lines.append(f"| {p} | {sum(c.values())} | " + " | ".join(str(c[k]) for k in cols) + " |")
    return "\n".join(lines)


def resume(path: str, settings: dict) -> tuple[set, list[dict]]:
    """The (world, radius) tasks already in a records file, and their records.

    A file whose first line holds other settings raises ValueError: its records
    answer another question and must not be pooled with these.
    """
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return set(), []
    done: set = set()
    rows: list[dict] = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    try:
        head = json.loads(lines[0]) if lines else {}
    except json.JSONDecodeError:
        head = None
    if not isinstance(head, dict) or "settings" not in head:
        raise ValueError("its first line is not the settings line of a verdict sweep")
    if head.get("settings") != settings:
        raise ValueError(f"it holds a sweep with other settings ({head.get('settings')}); "
                         "give another file")
    by_task: dict = defaultdict(dict)
    for line in lines[1:]:
        try:
            r = json.loads(line)
        except json.JSONDecodeError:    # a line cut by a crash: that task runs again
            continue
        by_task[(r["world"], r["radius"])][r["planner"]] = r     # a re-run replaces
    for key, recs in by_task.items():
        if set(recs) == set(settings["planners"]):     # a whole task (a cut one runs again)
            done.add(key)
            rows += recs.values()
    return done, rows


def main(argv=None) -> int:
    ap = harness.parser(__doc__)          # one error: line, exit 2
    ap.add_argument("--planners", default=",".join(nspmr.PLANNERS),
                    help="comma-separated planner names (default: all)")
    ap.add_argument("--radii", default="0,0.105", help="robot radii in metres (default 0,0.105)")
    ap.add_argument("--suite-seeds", type=int, default=10,
                    help="seeds 1..N of every generated suite (default 10)")
    ap.add_argument("--rows-per-map", type=int, default=10,
                    help="rows sampled evenly from each dev map's .scen; 0: every row (default 10)")
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per run (default 60)")
    ap.add_argument("--json", help="write every record to this file")
    ap.add_argument("--records", help="append each task's records here as it finishes (JSON "
                    "lines) and resume from them")
    a = ap.parse_args(argv)
    planners = [p for p in a.planners.split(",") if p]
    unknown = [p for p in planners if p not in nspmr.PLANNERS]
    if unknown:
        print(f"error: --planners: unknown planner {unknown[0]!r}", file=sys.stderr)
        return 2
    try:
        radii = [float(x) for x in a.radii.split(",")]
    except ValueError:
        print(f"error: --radii: expected numbers, got {a.radii!r}", file=sys.stderr)
        return 2
    if min(a.suite_seeds, a.rows_per_map, 0) < 0 or a.workers < 1 or not a.timeout > 0:
        print("error: --suite-seeds and --rows-per-map must be >= 0, --workers >= 1, "
              "--timeout > 0", file=sys.stderr)
        return 2
    tasks = [(key, how, r, planners, a.timeout)
             for key, how in worlds(a.suite_seeds, a.rows_per_map) for r in radii]
    t0 = time.time()
    rows: list[dict] = []
    settings = {"planners": planners, "radii": radii, "suite_seeds": a.suite_seeds,
                "rows_per_map": a.rows_per_map, "timeout": a.timeout}
    sink = None
    if a.records:
        try:
            done, rows = resume(a.records, settings)
            sink = open(a.records, "a", encoding="utf-8")
        except (OSError, ValueError) as e:      # also a folder that does not exist
            print(f"error: --records {a.records}: {getattr(e, 'strerror', None) or e}",
                  file=sys.stderr)
            return 2
        tasks = [t for t in tasks if (t[0], t[2]) not in done]
        if not done:
            sink.write(json.dumps({"settings": settings}) + "\n")
        print(f"{len(done)} tasks already in {a.records}; {len(tasks)} to run", file=sys.stderr)
    with mp.Pool(a.workers) as pool:
        for i, out in enumerate(pool.imap_unordered(run_task, tasks), 1):
            rows += out
            if sink is not None:            # nothing lost: the task is on disk before the next
                sink.write("".join(json.dumps(r) + "\n" for r in out))
                sink.flush()
                os.fsync(sink.fileno())
            if i % 50 == 0:
                print(f"{i}/{len(tasks)} tasks, {time.time() - t0:.0f} s", file=sys.stderr)
    if sink is not None:
        sink.close()
        tasks_total = len({(r["world"], r["radius"]) for r in rows})
    else:
        tasks_total = len(tasks)
    rows.sort(key=lambda r: (r["world"], r["radius"], r["planner"]))
    print(f"{tasks_total} tasks ({tasks_total // len(radii)} worlds x {len(radii)} radii), "
          f"{len(rows)} runs in {time.time() - t0:.0f} s\n")
    print(table(rows))
    bad = [r for r in rows if r["status"] == "UNSOUND"]
    for r in bad:
        print(f"UNSOUND: {r['planner']} on {r['world']} r={r['radius']}: {r['message']}")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(rows, indent=0))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
