"""Build your own world: a scenario from YAML text and one from Python, then compare planners.

    python examples/own_world.py [--out DIR]
"""

from __future__ import annotations

import argparse
import os

import nspmr
from nspmr.evaluation.optimum import shortest_path
from nspmr.scenarios.generate import wall
from nspmr.scenarios.spec import Robot, parse_scenario
from nspmr.viz.plots import save_runs

# the scenario file format (docs/formats.md): polygons, bounds, robot, sensor
CORRIDOR = """\
name: two-rooms
start: [1, 1]
goal: [11, 5]
bounds: [[0, 0], [12, 6]]
obstacles:
  - [[5.8, 0], [6.2, 0], [6.2, 4], [5.8, 4]]         # a wall with a door from y = 4 to 5
  - [[5.8, 5], [6.2, 5], [6.2, 6], [5.8, 6]]
  - [[8, 3], [9, 3], [9, 4.2], [8, 4.2]]             # a box in the second room
robot: {step: 0.2, speed: 1.0}
sensor: {range: 2.0}
"""


def from_python() -> nspmr.Scenario:
    """The same kind of world in code: walls are thin polygons (``wall`` makes one)."""
    return nspmr.Scenario(
        name="zigzag", start=(1.0, 1.0), goal=(9.0, 9.0), bounds=((0.0, 0.0), (10.0, 10.0)),
        obstacles=(wall((0.0, 3.5), (7.0, 3.5), 0.3), wall((3.0, 6.5), (10.0, 6.5), 0.3)),
        robot=Robot(step=0.2, speed=1.0), sensor_range=1.5)


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    for scen in (parse_scenario(CORRIDOR, "two-rooms.yaml"), from_python()):
        best = shortest_path(scen)
        results = [nspmr.simulate(scen, p) for p in ("nspmr", "bug2", "tangentbug")]
        print(f"{scen.name}: optimum {best.length:.2f} m")
        for r in results:
            print(f"  {r.planner:<11} {r.status.value:<11} {r.path_length:7.2f} m")
        path = os.path.join(out, f"{scen.name}.png")
        save_runs(path, scen, results, optimum=best.points)
        print(f"  wrote {path}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=".", help="directory for the plots (default: .)")
    main(p.parse_args().out)
