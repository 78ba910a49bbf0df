"""The moves each planner needs on each built-in scenario: the table behind ``MAX_EPISODE_STEPS``.

    python benchmarks/gym_episode_steps.py [--planners nspmr,bug1,bug2,tangentbug,dstar-lite,nspmr-m]

For each built-in scenario it prints the straight start-goal line in moves of
delta/2, the simulator's safety bound (:func:`nspmr.default_max_steps`) and,
per planner, the status and number of moves of its run (a 20 s wall-clock
bound per run).  ``nspmr/Navigate-v0`` is registered with a ``TimeLimit``
that a planner which knows where it is going fits in with room to spare
(``docs/gym.md``).  Step counts are deterministic: the table does not depend
on the machine.
"""

from __future__ import annotations

import math
import os
import sys

import nspmr
from nspmr.scenarios.catalogue import BUILTIN

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402


def main() -> None:
    ap = harness.parser(__doc__)
    ap.add_argument("--planners", type=harness.planner_list,
                    default=["nspmr", "bug1", "bug2", "tangentbug", "dstar-lite", "nspmr-m"],
                    help="comma-separated (default nspmr,bug1,bug2,tangentbug,dstar-lite,nspmr-m)")
    args = ap.parse_args()
    planners = args.planners
    print("| scenario | straight | safety bound | " + " | ".join(planners) + " |")
    print("|---" * (3 + len(planners)) + "|")
    for name in BUILTIN:
        s = nspmr.load_scenario(name)
        cells = []
        for p in planners:
            r = nspmr.simulate(s, p, timeout=20)
            cells.append(f"{r.steps:,}" + ("" if r.status.value == "reached"
                                           else f" ({r.status.value})"))
        straight = math.dist(s.start, s.goal) / (s.robot.step / 2)
        print(f"| {name} | {straight:,.0f} | {nspmr.default_max_steps(s):,} | "
              + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
