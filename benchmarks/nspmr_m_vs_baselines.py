"""nspmr-m against the baselines, sensor for sensor: the goals table of issue 23.

One ``nspmr bench`` sweep (one SQLite database, so ``nspmr report`` works on
it and a killed run resumes where it stopped: every run is stored as it
finishes) over:

* every MovingAI dev map in ``NSPMR_MOVINGAI_DIR`` (default
  ``../shared/maps/movingai``), ``--rows-per-map`` rows spread evenly over
  each ``.scen`` file (all of a smaller file);
* the generated suites ``indoor:20:1``, ``traps:30:1`` and ``traps:30:2``
  (the second seed of the traps goal), ``random:20:1``, ``dynamic:60:1`` and
  the new seeds ``dynamic:60:10`` and ``dynamic:60:11``;
* the built-in worlds ``paper-1`` and ``office``;

for nspmr-m, dstar-lite and field-dstar, each with NSPMR's 8 rays and with
72.  Then it prints the paired tables (``nspmr.evaluation.paired``) against
each baseline and against their virtual best (per row the better of the two
at the same ring), and the goals table of issue 23.

Full run (the figures of docs/nspmr-m.md say which run they come from)::

    python benchmarks/nspmr_m_vs_baselines.py --db out/nspmr-m.sqlite

Smaller runs: ``--rows-per-map 20`` and smaller suites (``--suite-size``),
or ``--quick`` (10 rows per map, 10 worlds per suite).  ``--report-only``
prints the tables of an existing database without running anything.
``--rerun-changed`` runs again the stored runs of a planner whose source
changed since (``nspmr bench --rerun-changed``), e.g. nspmr-m after a change,
into a database that holds the baselines already.
"""

from __future__ import annotations

import glob
import os
import re
import sqlite3
import sys

import numpy as np

from nspmr.cli import main as nspmr_main
from nspmr.core.errors import NspmrError
from nspmr.evaluation import paired
from nspmr.planners import PLANNERS

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

NAME = "nspmr-m-vs-baselines"
#: (kind, default size, seed) of the generated suites
SUITES = (("indoor", 20, 1), ("traps", 30, 1), ("traps", 30, 2), ("random", 20, 1),
          ("dynamic", 60, 1), ("dynamic", 60, 10), ("dynamic", 60, 11))
SCENARIOS = ("paper-1", "office")


def dev_maps(folder: str) -> list[tuple[str, str]]:
    """(map, scen) pairs: every .scen in the folder with the .map it names."""
    out = []
    for scen in sorted(glob.glob(os.path.join(folder, "*.scen"))):
        base = re.sub(r"-(even|random)-\d+\.scen$", ".map", os.path.basename(scen))
        mp = os.path.join(folder, base)
        if os.path.isfile(mp):
            out.append((mp, scen))
    return out


def label(name: str, rays: int) -> str:
    """The configuration label of ``name`` with ``rays`` rays (72 is the baselines' own)."""
    return name if rays == 72 else f"{name}:rays={rays}"


def pairs(rays_list=(8, 72)) -> list[tuple[str, str, int]]:
    """(nspmr-m label, baseline label, rays) for every baseline, their virtual best, and
    sensor."""
    out = []
    baselines = ["dstar-lite"] + (["field-dstar"] if "field-dstar" in PLANNERS else [])
    for rays in rays_list:
        m = "nspmr-m" if rays == 8 else f"nspmr-m:rays={rays}"
        for b in baselines + ([paired.VIRTUAL] if len(baselines) == 2 else []):
            out.append((m, label(b, rays), rays))
    return out


def labels() -> list[str]:
    """The configurations the sweep runs (the virtual best is made from two of them)."""
    out = []
    for a, b, _ in pairs():
        for x in (a, b):
            if x not in out and not x.startswith(paired.VIRTUAL):
                out.append(x)
    return out


def planners_arg(only: str | None = None) -> str:
    """The -p list of the sweep: every label, or those of ``only`` (comma-separated)."""
    every = labels()
    if only is None:
        return ",".join(every)
    chosen = [x.strip() for x in only.split(",") if x.strip()]
    unknown = [x for x in chosen if x not in every]
    if unknown or not chosen:
        raise ValueError(f"--planners: {', '.join(unknown) or 'none given'}: choose among "
                         f"{', '.join(every)}")
    return ",".join(chosen)


def statuses(db: str) -> dict[str, dict[str, dict[str, int]]]:
    """{label: {map: {status: count}}} with correct unreachable verdicts as 'reached'."""
    from nspmr.evaluation.report import config_label
    conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    rows = conn.execute("SELECT c.planner, c.options, c.sensor_range, r.map, r.status, "
                        "r.reachable FROM runs r JOIN planner_configs c ON c.id = r.config_id"
                        ).fetchall()
    conn.close()
    out: dict = {}
    for planner, options, d, mp, status, reachable in rows:
        if status == "unreachable" and reachable == 0:
            status = "reached"
        d2 = out.setdefault(config_label(planner, options, d), {}).setdefault(mp, {})
        d2[status] = d2.get(status, 0) + 1
    return out


def kind_of(mp: str) -> str:
    if mp.endswith(".map"):
        return "map"
    if mp.startswith("dynamic"):
        return "dynamic"
    return "static"


def safety(st: dict, lines: list[str]) -> None:
    """Goal 3: 100 % success and 0 collisions on every static world and on each dynamic
    suite, for every nspmr-m configuration."""
    for lab in sorted(x for x in st if x.startswith("nspmr-m")):
        groups: dict[str, dict[str, int]] = {}
        for mp, d in st[lab].items():
            name = {"map": "the dev maps", "static": "the static suites and worlds"}.get(
                kind_of(mp), f"the dynamic suite {mp}")
            c = groups.setdefault(name, {})
            for k, v in d.items():
                c[k] = c.get(k, 0) + v
        for name in sorted(groups):
            c = groups[name]
            n, ok = sum(c.values()), c.get("reached", 0)
            fails = ", ".join(f"{k} {v}" for k, v in sorted(c.items()) if k != "reached")
            goal_row(lines, f"`{lab}` on {name}: 100 % success, 0 collisions",
                     f"{ok}/{n} = {100 * ok / n:.1f} %" + (f" ({fails})" if fails else ""),
                     ok == n)


def goal_row(lines: list[str], goal: str, measured: str, ok: bool) -> None:
    lines.append(f"| {goal} | {measured} | {'yes' if ok else '**no**'} |")


def lengths(runs: dict, m: str, rays: int, lines: list[str]) -> None:
    """Goal 1 at one ring: pooled over the dev maps, median and p90 no worse than the
    virtual best and better than each baseline; wins >= losses on 8 of 10 dev maps; and
    goal 2, planning per step <= 1/3 of dstar-lite's."""
    for b in ("dstar-lite", "field-dstar", paired.VIRTUAL):
        bl = label(b, rays)
        if m not in runs or bl not in runs:
            continue
        entries = paired.compare(runs[m], runs[bl])
        maps = [e for e in entries if e.map.endswith(".map")]
        if not maps:
            continue
        pool = paired.compare(runs[m], runs[bl], {"dev maps": [e.map for e in maps]})[-1]
        virtual = b == paired.VIRTUAL
        for q, name in ((pool.median, "median"), (pool.p90, "p90")):
            va, vb = q("a"), q("b")
            goal_row(lines, f"{rays} rays, dev maps pooled: {name} ÷ opt of `{m}` "
                     f"{'≤' if virtual else '<'} `{bl}`",
                     f"{va:.3f} vs {vb:.3f} ({pool.rows} paired rows)",
                     va <= vb if virtual else va < vb)
        if virtual:
            continue
        bad = [e for e in maps if e.wins < e.losses]
        goal_row(lines, f"{rays} rays vs `{bl}`: wins ≥ losses on ≥ 8 of the dev maps",
                 f"{len(maps) - len(bad)}/{len(maps)}" + (
                     "; missed: " + ", ".join(f"{e.map} {e.wins}-{e.losses}" for e in bad)
                     if bad else ""), len(maps) - len(bad) >= min(8, len(maps)))
        if b == "dstar-lite":
            ta, tb = pool.step_time("a"), pool.step_time("b")
            goal_row(lines, f"{rays} rays, dev maps pooled: planning per step ≤ 1/3 of `{bl}`",
                     f"{ta * 1e3:.4f} vs {tb * 1e3:.4f} ms = {ta / tb:.2f}", ta * 3 <= tb)


def traps(runs: dict, m: str, rays: int, lines: list[str]) -> None:
    """Goal 4: on each traps suite, nspmr-m's median ≤ the best baseline's (the lower of
    the two medians, each over the rows it reached)."""
    seeds = sorted({mp for rows in runs.values() for mp, _, _ in rows if mp.startswith("traps")})
    for suite in seeds:
        med = {}
        for x in (m, label("dstar-lite", rays), label("field-dstar", rays)):
            r = [v.length / v.optimum for (mp, _, _), v in runs.get(x, {}).items()
                 if mp == suite and v.status == "reached" and v.length and v.optimum]
            if r:
                med[x] = float(np.median(r))
        if m not in med or len(med) < 2:
            continue
        best = min((v, k) for k, v in med.items() if k != m)
        goal_row(lines, f"{rays} rays, {suite}: median of `{m}` ≤ the best baseline's",
                 f"{med[m]:.3f} vs {best[0]:.3f} (`{best[1]}`)", med[m] <= best[0])


def goals(db: str) -> str:
    runs = paired.load_runs(db)
    lines = ["| goal | measured | met |", "|---|---|---|"]
    safety(statuses(db), lines)
    for rays in (8, 72):
        m = "nspmr-m" if rays == 8 else f"nspmr-m:rays={rays}"
        lengths(runs, m, rays, lines)
        traps(runs, m, rays, lines)
    return "\n".join(lines)


def report(db: str) -> str:
    runs = paired.load_runs(db)
    parts = []
    for a, b, _ in pairs():
        if a in runs and b in runs:
            parts.append(paired.table(paired.compare(runs[a], runs[b]), a, b))
    parts.append("Goals (issue 23)\n\n" + goals(db))
    return "\n\n".join(parts)


def main(argv=None) -> int:
    ap = harness.parser(__doc__)
    ap.add_argument("--db", default="out/nspmr-m-vs-baselines.sqlite",
                    help="the sweep's database (a re-run resumes it)")
    ap.add_argument("--rows-per-map", type=harness.positive_int, default=100, metavar="N",
                    help="rows spread evenly over each .scen file (default 100)")
    ap.add_argument("--suite-size", type=harness.positive_int, default=None, metavar="N",
                    help="worlds per generated suite (default: indoor 20, traps 30, random 20, "
                    "dynamic 60)")
    ap.add_argument("--quick", action="store_true",
                    help="10 rows per map and 10 worlds per suite")
    ap.add_argument("--workers", type=harness.positive_int, default=None)
    ap.add_argument("--timeout", type=float, default=900.0, metavar="S",
                    help="wall-clock bound of each run (status timeout; default 900 s)")
    ap.add_argument("--maps", default=str(harness.movingai_dir()),
                    help="folder of the MovingAI dev maps (default $NSPMR_MOVINGAI_DIR, else "
                    "../shared/maps/movingai)")
    ap.add_argument("--planners", default=None, metavar="LABELS",
                    help="run only these of the labels (comma-separated), e.g. the baselines "
                    "first and nspmr-m later into the same database (a resume)")
    ap.add_argument("--rerun-changed", action="store_true",
                    help="run again the stored runs of a planner whose source changed")
    ap.add_argument("--report-only", action="store_true",
                    help="print the tables of an existing database")
    args = ap.parse_args(argv)
    try:
        return run(args)
    except (NspmrError, ValueError) as e:           # bad input: one line, exit 2
        print(f"error: {e}", file=sys.stderr)
        return 2


def run(args) -> int:
    if args.quick:
        args.rows_per_map, args.suite_size = 10, 10
    sizes = {} if args.suite_size is None else {k: args.suite_size for k, _, _ in SUITES}
    planners = planners_arg(args.planners)           # checked before anything runs
    if args.report_only and not os.path.isfile(args.db):
        raise ValueError(f"--db: {args.db}: no such file")
    if not args.report_only:
        os.makedirs(os.path.dirname(os.path.abspath(args.db)), exist_ok=True)
        cmd = ["bench", "--no-progress", "--db", args.db, "--name", NAME, "-p", planners,
               "--limit", str(args.rows_per_map)]
        found = dev_maps(args.maps)
        if not found:
            print(f"warning: no MovingAI maps in {args.maps}; running the suites only",
                  file=sys.stderr)
        for mp, scen in found:
            cmd += ["--map", mp, "--scen", scen]
        for s in SCENARIOS:
            cmd += ["--scenario", s]
        for kind, size, seed in SUITES:
            cmd += ["--suite", f"{kind}:{sizes.get(kind, size)}:{seed}"]
        cmd += ["--timeout", str(args.timeout)]
        if args.workers:
            cmd += ["--workers", str(args.workers)]
        if args.rerun_changed:
            cmd += ["--rerun-changed"]
        if args.planners:
            cmd += ["--extend"]          # some of the labels: the others may be stored already
        rc = nspmr_main(cmd)
        if rc:
            return rc
    print(report(args.db))
    return 0


if __name__ == "__main__":
    sys.exit(main())
