"""Field D* against D* Lite on the same worlds: length ratio, verdicts and CPU per step.

The worlds are ``benchmarks/regression.py``'s (the 11 built-ins, its 22 suite worlds and
``--rows-per-map`` evenly spread rows of every MovingAI dev map).  Each world runs both
planners with ``--rays`` rays; every finished world is appended to ``--out`` (JSON lines)
at once, and a re-run skips the worlds already there, so a killed run resumes.  Then it
prints the ratio field-dstar / dstar-lite per group of worlds.

    .venv/bin/python benchmarks/field_dstar_vs_dstar_lite.py --rows-per-map 4 --out out/fd.jsonl
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import statistics
import sys
import time

import nspmr

sys.path.insert(0, os.path.dirname(__file__))
from regression import suite_scenario, tasks  # noqa: E402


def scenario_of(how):
    if how[0] == "builtin":
        return nspmr.load_scenario(how[1])
    if how[0] == "suite":
        return suite_scenario(how[1], how[2])
    return nspmr.load_scenario(how[1], scen=how[2], row=how[3])


def run_world(key, how, rays):
    scen = scenario_of(how)
    rec = {"world": key}
    for name in ("dstar-lite", "field-dstar"):
        label = name if rays == 72 else f"{name}:rays={rays}"
        t = time.process_time()
        r = nspmr.simulate(scen, label)
        rec[name] = {"status": r.status.value, "length": r.path_length, "steps": r.steps,
                     "cpu_s": time.process_time() - t}
    return rec


def summary(records) -> str:
    groups = collections.defaultdict(list)
    for r in records:
        w = r["world"]
        groups[w.split("#")[0] if "#" in w else w.split(":")[0]].append(r)
    lines = ["| worlds | n | same status | median length ratio | shorter | longer | "
             "CPU per step ratio |", "|---|---:|---:|---:|---:|---:|---:|"]

    def row(name, rs):
        same = sum(r["dstar-lite"]["status"] == r["field-dstar"]["status"] for r in rs)
        ratio = [r["field-dstar"]["length"] / r["dstar-lite"]["length"] for r in rs
                 if r["dstar-lite"]["status"] == r["field-dstar"]["status"] == "reached"
                 and r["dstar-lite"]["length"] > 0]
        cpu = [sum(r[p]["cpu_s"] for r in rs) / max(1, sum(r[p]["steps"] for r in rs))
               for p in ("field-dstar", "dstar-lite")]
        med = f"{statistics.median(ratio):.3f}" if ratio else "-"
        lines.append(f"| {name} | {len(rs)} | {same} | {med} | {sum(x < 0.99 for x in ratio)} "
                     f"| {sum(x > 1.01 for x in ratio)} | "
                     f"{cpu[0] / cpu[1]:.1f} |" if cpu[1] > 0 else "| - |")
    for name, rs in groups.items():
        row(name, rs)
    row("all", records)
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows-per-map", type=int, default=4)
    ap.add_argument("--rays", type=int, default=72)
    ap.add_argument("--out", default="out/field-dstar-vs-dstar-lite.jsonl")
    args = ap.parse_args(argv)
    if args.rays < 8 or args.rays % 8 or args.rows_per_map < 1:
        print(f"error: --rays must be a multiple of 8 (got {args.rays}) and --rows-per-map "
              f"at least 1 (got {args.rows_per_map})", file=sys.stderr)
        return 2
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    done = {}
    if os.path.exists(args.out):
        with open(args.out) as f:
            lines = [line for line in f if line.strip()]
        for i, line in enumerate(lines, 1):
            try:
                rec = json.loads(line)
                done[rec["world"]] = rec
            except (ValueError, KeyError, TypeError):
                if i == len(lines):           # a line torn by a crash: drop it, rerun it
                    with open(args.out, "w") as f:
                        f.writelines(lines[:-1])
                    break
                print(f"error: {args.out}: line {i} is not a record of this script",
                      file=sys.stderr)
                return 2
    with open(args.out, "a") as f:
        for key, how, _ in tasks(args.rows_per_map, ["-"]):
            if key in done:
                continue
            rec = run_world(key, how, args.rays)
            done[key] = rec
            f.write(json.dumps(rec) + "\n")
            f.flush()
    print(summary(list(done.values())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
