"""Map loaders: MovingAI ``.map`` / ``.scen``, ROS map_server YAML, and plain images.

The ROS map_server loader lives in :mod:`nspmr.world.ros_map` (its modes,
``negate``, unknown cells and a rotated origin) and is re-exported here.

Every loader validates its input and raises :class:`~nspmr.core.errors.ScenarioError`
naming the file and what is wrong.  All of them return a
:class:`~nspmr.world.grid.GridMap` whose row 0 is the bottom row.

MovingAI coordinates (``.map`` and ``.scen``; see the Moving AI Lab benchmark
format) put (0, 0) at the top-left cell, x to the right and y downwards, and
the robot goes from cell centre to cell centre.  With one metre per cell, cell
(x, y) of a map H cells high has its centre at world point
(x + 0.5, H - y - 0.5): :func:`movingai_centre` does that conversion.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from nspmr.core import checks
from nspmr.core.errors import ScenarioError
from nspmr.core.limits import MAX_CELLS, MAX_COORDINATE, MAX_FILE_BYTES, MAX_YAML_BYTES, MIN_LENGTH  # noqa: F401
from nspmr.core.observation import Point
from nspmr.world.grid import GridMap
from nspmr.world.images import _extent, read_image  # noqa: F401 (read_image is public here)

MOVINGAI_FREE = set(".GS")
MOVINGAI_BLOCKED = set("@OTW")
_FREE_CODES = np.frombuffer("".join(sorted(MOVINGAI_FREE)).encode(), dtype=np.uint8)
_BLOCKED_CODES = np.frombuffer("".join(sorted(MOVINGAI_BLOCKED)).encode(), dtype=np.uint8)


def _read_text(path: str) -> str:
    return checks.read_text(path, MAX_FILE_BYTES, "map file", encoding="ascii")


def load_movingai_map(path: str) -> GridMap:
    """A MovingAI ``.map`` file (``type``, ``height``, ``width``, ``map``, then the rows)."""
    lines = _read_text(path).splitlines()
    header: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].strip() != "map":
        parts = lines[k].split()
        if len(parts) != 2:
            raise ScenarioError(path, f"line {k + 1}", "expected a header line 'key value' or "
                                f"'map', got {checks.echo(lines[k])}")
        header[parts[0]] = parts[1]
        k += 1
    if k == len(lines):
        raise ScenarioError(path, "map", "no 'map' line: the file is truncated or not a .map")
    for key in ("height", "width"):
        if key not in header:
            raise ScenarioError(path, key, "missing from the header")
        v = header[key]
        if not (v.isascii() and v.isdigit()) or len(v) > 9 or int(v) < 1:
            raise ScenarioError(path, key, f"must be a positive integer of at most 9 digits, "
                                f"got {checks.echo(v)}")
    h, w = int(header["height"]), int(header["width"])
    if h * w > MAX_CELLS:
        raise ScenarioError(path, "height", f"{w:,} x {h:,} cells is above the limit of "
                            f"{MAX_CELLS:,} cells")
    rows = lines[k + 1:]
    while rows and rows[-1].strip() == "":
        rows.pop()
    if len(rows) < h:
        raise ScenarioError(path, "map", f"truncated: the header says height {h}, "
                            f"but there are {len(rows)} rows")
    if len(rows) > h:
        raise ScenarioError(path, "height", f"the header says {h}, but there are {len(rows)} rows")
    for y, row in enumerate(rows):
        if len(row) != w:
            raise ScenarioError(path, f"row {y}", f"has {len(row)} cells, the header says "
                                f"width {w}")
    cells = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(h, w)
    known = np.isin(cells, _FREE_CODES) | np.isin(cells, _BLOCKED_CODES)
    if not known.all():
        y, x = (int(i) for i in np.argwhere(~known)[0])
        raise ScenarioError(path, f"row {y}, column {x}",
                            f"unknown cell character {chr(cells[y, x])!r} (free: . G S; "
                            "blocked: @ O T W)")
    blocked = np.flipud(np.isin(cells, _BLOCKED_CODES)).copy()
    return GridMap(blocked, 1.0, (0.0, 0.0), os.path.basename(path))


def movingai_centre(grid: GridMap, x: int, y: int) -> Point:
    """World centre of MovingAI cell (x, y), y counted from the top."""
    return grid.centre(x, grid.shape[0] - 1 - y)


@dataclass(frozen=True)
class ScenRow:
    """One problem of a ``.scen`` file; ``row`` is 0-based after the version line."""

    row: int
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]      # MovingAI cell coordinates (x, y from the top)
    goal: tuple[int, int]
    optimal_length: float


def load_movingai_scen(path: str, grid: GridMap | None = None) -> list[ScenRow]:
    """The rows of a MovingAI ``.scen`` file, checked against ``grid`` when given."""
    lines = [ln for ln in _read_text(path).splitlines() if ln.strip()]
    if not lines or not lines[0].lower().startswith("version"):
        raise ScenarioError(path, "line 1", "expected a 'version' header")
    out = []
    for n, line in enumerate(lines[1:]):
        parts = line.split("\t") if "\t" in line else line.split()
        where = f"row {n} (line {n + 2})"
        if len(parts) != 9:
            raise ScenarioError(path, where, f"expected 9 fields, got {len(parts)}")
        try:
            bucket, w, h, sx, sy, gx, gy = (int(parts[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            opt = float(parts[8])
        except ValueError:
            raise ScenarioError(path, where, "fields 1 and 3-8 must be integers and field 9 "
                                "a number") from None
        if not math.isfinite(opt) or opt < 0:
            raise ScenarioError(path, where, f"optimal length must be finite and >= 0, got {opt}")
        r = ScenRow(n, bucket, parts[1], w, h, (sx, sy), (gx, gy), opt)
        if grid is not None:
            rows, cols = grid.shape
            # the row must be about this map: same name, same size (else its cells mean
            # something else)
            named = parts[1].replace("\\", "/").rsplit("/", 1)[-1]
            if grid.name and named != grid.name:
                raise ScenarioError(path, where, f"is for map {checks.echo(parts[1])}, not "
                                    f"{grid.name!r}")
            if (w, h) != (cols, rows):
                raise ScenarioError(path, where, f"gives the map's size as {w:,}x{h:,}, but "
                                    f"{grid.name or 'the map'} is {cols}x{rows}")
            for name, (x, y) in (("start", r.start), ("goal", r.goal)):
                if not (0 <= x < cols and 0 <= y < rows):
                    raise ScenarioError(path, where, f"{name} ({x}, {y}) is outside the "
                                        f"{cols}x{rows} map")
                if grid.blocked[rows - 1 - y, x]:
                    raise ScenarioError(path, where, f"{name} ({x}, {y}) is a blocked cell")
        out.append(r)
    return out


def load_image_map(path: str, resolution: float, origin: Point = (0.0, 0.0),
                   threshold: float = 0.5) -> GridMap:
    """A plain image: pixels darker than ``threshold`` (0 black .. 1 white) are blocked."""
    resolution = checks.number(resolution, path, "resolution", lo=MIN_LENGTH,
                               hi=MAX_COORDINATE, unit=" m per pixel")
    origin = (checks.number(origin[0], path, "origin", lo=-MAX_COORDINATE, hi=MAX_COORDINATE),
              checks.number(origin[1], path, "origin", lo=-MAX_COORDINATE, hi=MAX_COORDINATE))
    img = read_image(path)
    _extent(path, "resolution", resolution, origin, *img.shape)
    return GridMap(np.flipud(img < threshold).copy(), float(resolution),
                   (float(origin[0]), float(origin[1])), os.path.basename(path))


from nspmr.world.ros_map import UNKNOWN, load_ros_map  # noqa: E402, F401  (re-exported: maps is the loaders' home)
