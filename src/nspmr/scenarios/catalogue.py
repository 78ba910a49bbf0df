"""The catalogue of built-in scenarios (``nspmr list``)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from typing import TYPE_CHECKING

if TYPE_CHECKING:   # the scenario format loads yaml and the worlds: only when a scenario is made
    from nspmr.scenarios.spec import Scenario


@dataclass(frozen=True)
class Builtin:
    name: str
    description: str
    factory: Callable[[], Scenario]

    def make(self) -> Scenario:
        return self.factory()


def _packaged(filename: str) -> Callable[[], Scenario]:
    def load() -> Scenario:
        from nspmr.scenarios.spec import parse_scenario

        text = resources.files("nspmr.scenarios").joinpath(filename).read_text("utf-8")
        return parse_scenario(text, source=f"builtin:{filename}")
    return load


def _named(name: str, factory: str) -> Callable[[], Scenario]:
    """The generator ``factory`` of :mod:`.generate` (imported when a scenario is made: shapely)."""
    def make() -> Scenario:
        from nspmr.scenarios import generate
        from nspmr.scenarios.spec import Scenario

        s = getattr(generate, factory)()
        return Scenario(**{**s.__dict__, "name": name, "source": f"builtin:{name}"})
    return make


_ENTRIES = [
    Builtin("paper-1", "the paper's scenario 1 (Table 3, Fig. 11): 3 boxes, (0,0) to (25,25), "
            "d = 1 m", _packaged("paper-1.yaml")),
    Builtin("u-cup", "a U-shaped cup opening towards the start, goal behind it (optimum ~17 m)",
            _named("u-cup", "u_cup")),
    Builtin("cup-row", "three cups in a row on the start-goal line",
            _named("cup-row", "cup_row")),
    Builtin("spiral", "a square spiral of walls, goal at its centre",
            _named("spiral", "spiral")),
    Builtin("maze", "a seeded 6x6 perfect maze of 2 m cells, corner to corner",
            _named("maze", "maze")),
    Builtin("triangles", "12 seeded random triangles between (0,0) and (20,20)",
            _named("triangles", "triangles")),
    Builtin("office", "a reconstruction (ours) of PointBug's office world of Fig. 12: 8 rooms, "
            "a corridor, dead-end rooms", _named("office", "office")),
    Builtin("crossing", "moving boxes cross the straight line from start to goal",
            _named("crossing", "crossing")),
    Builtin("corridor", "a corridor closed at first by a slowly sliding door, a box patrolling "
            "beyond it", _named("corridor", "corridor")),
    Builtin("paper-1-dynamic", "the paper's scenario 1 plus two moving boxes",
            _named("paper-1-dynamic", "paper1_dynamic")),
    Builtin("walled-goal", "the goal is inside a closed square of walls (unreachable)",
            _named("walled-goal", "walled_goal")),
]

BUILTIN: dict[str, Builtin] = {b.name: b for b in _ENTRIES}
