"""The house rules: planners see observations only, and data flows one way."""

import ast
import pathlib

import pytest

import nspmr
from nspmr.planners import PLANNERS
from nspmr.world import PolygonWorld

SRC = pathlib.Path(nspmr.__file__).parent

# The subpackages are the layers; a package imports only from its own rank or below.
# core (shared types), kernels (compiled code) < world, planners < sim < scenarios < api
# < viz, envs < evaluation < cli
RANK = {
    "core": 0, "_version": 0,
    "kernels": 0,           # the only package that imports numba
    "world": 1,
    "planners": 1,          # a planner sees observations only: core, kernels, its own package
    "sim": 2,
    "scenarios": 3,
    "api": 4,
    "viz": 5,
    "evaluation": 6,
    # the Gymnasium environment (the [gym] extra): a consumer, like cli, above evaluation since
    # its episodes' final info carries evaluation's reference optimum (nothing below imports it)
    "envs": 7,
    "cli": 7,
    "__init__": 8, "__main__": 9,
}


def imports_of(path: pathlib.Path) -> set[str]:
    """The nspmr modules (first component after 'nspmr.') and third-party roots imported."""
    tree = ast.parse(path.read_text())
    rel = path.relative_to(SRC).with_suffix("")
    package = ["nspmr", *rel.parts[:-1]]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                found.add(a.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                if node.module is None:
                    found.update(f"{mod}.{a.name}" for a in node.names)
                else:
                    found.add(mod)
            else:
                found.add(node.module)
    return found


def planner_modules():
    return sorted((SRC / "planners").rglob("*.py"))


@pytest.mark.parametrize("path", planner_modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_planners_never_import_the_world(path):
    for mod in imports_of(path):
        if mod.startswith("nspmr."):
            assert mod.startswith(("nspmr.core", "nspmr.kernels", "nspmr.planners")), \
                f"{path.name} imports {mod}: a planner sees observations only"
        else:
            assert mod.split(".")[0] not in ("shapely",), f"{path.name} imports {mod}"


def test_every_registered_planner_lives_in_its_own_module():
    # planners/<family>/<algorithm>.py, or planners/<algorithm>.py for a family of one
    shared = {"__init__", "base", "boundary", "loops", "motion", "ltg", "options", "registry",
              "lattice", "core", "twin", "graph"}
    modules = {cls.__module__ for cls in PLANNERS.values()}
    assert len(modules) == len(PLANNERS), "one module per planner"
    files = {".".join(p.relative_to(SRC).with_suffix("").parts)
             for p in (SRC / "planners").rglob("*.py") if p.stem not in shared}
    files = {f for f in files if not f.split(".")[1] == "nspmr_m" or f.endswith("planner")}
    assert {m.removeprefix("nspmr.") for m in modules} == files


def test_every_package_has_a_rank():
    top = {p.stem for p in SRC.glob("*.py")} | {p.name for p in SRC.iterdir()
                                                if (p / "__init__.py").is_file()}
    assert top == set(RANK), "a new top-level module or package needs a place in RANK"


def rank(mod: str) -> int:
    parts = mod.split(".")
    return RANK[parts[1]] if len(parts) > 1 else RANK["__init__"]


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_nothing_below_imports_from_above(path):
    rel = path.relative_to(SRC)
    me = rel.parts[0].removesuffix(".py")
    mine = RANK[me]
    for mod in imports_of(path):
        if mod.startswith("nspmr.") and not mod.startswith(f"nspmr.{me}"):
            assert rank(mod) <= mine, f"{rel} (rank {mine}) imports {mod} (rank {rank(mod)})"
            if me == "planners":
                assert mod.startswith(("nspmr.core", "nspmr.kernels")), f"{rel} imports {mod}"
            if me == "kernels":
                assert mod.startswith("nspmr.core"), f"{rel} imports {mod}"


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_only_the_kernel_layer_imports_numba(path):
    rel = path.relative_to(SRC)
    if rel.parts[0] == "kernels":
        return
    numba = {m for m in imports_of(path) if m.split(".")[0] == "numba"}
    assert not numba, f"{rel} imports {sorted(numba)}: compiled code lives in nspmr/kernels/"


def test_the_simulator_picks_no_planner_by_name():
    for path in (SRC / "sim").rglob("*.py"):
        text = path.read_text()
        assert "__name__ ==" not in text and "._len" not in text and "sensor._dx" not in text, \
            f"{path.name}: the compiled loop is a capability the planner declares"


def reachable_objects(root, depth=4):
    seen = set()
    stack = [(root, 0)]
    while stack:
        obj, d = stack.pop()
        if id(obj) in seen or d > depth:
            continue
        seen.add(id(obj))
        yield obj
        if isinstance(obj, dict):
            children = list(obj.keys()) + list(obj.values())
        elif isinstance(obj, (list, tuple, set, frozenset)):
            children = list(obj)[:200]
        elif hasattr(obj, "__dict__"):
            children = list(vars(obj).values())
        else:
            children = []
        stack.extend((c, d + 1) for c in children)


@pytest.mark.parametrize("name", list(PLANNERS))
def test_a_planner_holds_no_world_after_a_run(name):
    planner = nspmr.make_planner(name, step=0.2, sensor_range=1.0)
    nspmr.simulate("paper-1", planner)
    assert not any(isinstance(o, PolygonWorld) for o in reachable_objects(planner))
