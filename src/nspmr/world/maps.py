"""Map loaders: MovingAI ``.map`` / ``.scen``, ROS map_server YAML, and plain images.

Every loader validates its input and raises :class:`~nspmr.scenario.ScenarioError`
naming the file and what is wrong.  All of them return a
:class:`~nspmr.grid.GridMap` whose row 0 is the bottom row.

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

from nspmr.world.grid import GridMap
from nspmr.core.observation import Point
from nspmr.core.errors import ScenarioError

MOVINGAI_FREE = set(".GS")
MOVINGAI_BLOCKED = set("@OTW")


def _read_text(path: str) -> str:
    if not os.path.exists(path):
        raise ScenarioError(path, None, "no such file")
    if os.path.isdir(path):
        raise ScenarioError(path, None, "is a directory, not a map file")
    try:
        with open(path, encoding="ascii") as f:
            return f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(path, None, f"cannot read as text: {e}") from None


def load_movingai_map(path: str) -> GridMap:
    """A MovingAI ``.map`` file (``type``, ``height``, ``width``, ``map``, then the rows)."""
    lines = _read_text(path).splitlines()
    header: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].strip() != "map":
        parts = lines[k].split()
        if len(parts) != 2:
            raise ScenarioError(path, f"line {k + 1}",
                                f"expected a header line 'key value' or 'map', got {lines[k]!r}")
        header[parts[0]] = parts[1]
        k += 1
    if k == len(lines):
        raise ScenarioError(path, "map", "no 'map' line: the file is truncated or not a .map")
    for key in ("height", "width"):
        if key not in header:
            raise ScenarioError(path, key, "missing from the header")
        if not header[key].isdigit() or int(header[key]) < 1:
            raise ScenarioError(path, key, f"must be a positive integer, got {header[key]!r}")
    h, w = int(header["height"]), int(header["width"])
    rows = lines[k + 1:]
    while rows and rows[-1].strip() == "":
        rows.pop()
    if len(rows) < h:
        raise ScenarioError(path, "map", f"truncated: the header says height {h}, "
                            f"but there are {len(rows)} rows")
    if len(rows) > h:
        raise ScenarioError(path, "height", f"the header says {h}, but there are {len(rows)} rows")
    blocked = np.zeros((h, w), dtype=bool)
    for y, row in enumerate(rows):
        row = row.rstrip("\r")
        if len(row) != w:
            raise ScenarioError(path, f"row {y}", f"has {len(row)} cells, the header says "
                                f"width {w}")
        for x, ch in enumerate(row):
            if ch in MOVINGAI_BLOCKED:
                blocked[h - 1 - y, x] = True
            elif ch not in MOVINGAI_FREE:
                raise ScenarioError(path, f"row {y}, column {x}",
                                    f"unknown cell character {ch!r} (free: . G S; "
                                    "blocked: @ O T W)")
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
            for name, (x, y) in (("start", r.start), ("goal", r.goal)):
                if not (0 <= x < cols and 0 <= y < rows):
                    raise ScenarioError(path, where, f"{name} ({x}, {y}) is outside the "
                                        f"{cols}x{rows} map")
                if grid.blocked[rows - 1 - y, x]:
                    raise ScenarioError(path, where, f"{name} ({x}, {y}) is a blocked cell")
        out.append(r)
    return out


def _read_pgm(path: str) -> np.ndarray:
    """A PGM image (P5 binary or P2 ASCII) as a (rows, cols) float array in [0, 1]."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ScenarioError(path, None, f"cannot read: {e.strerror}") from None
    tokens: list[bytes] = []
    pos = 0
    # header: magic, width, height, maxval, with # comments
    while len(tokens) < 4 and pos < len(data):
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while pos < len(data) and data[pos:pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    if len(tokens) < 4 or tokens[0] not in (b"P5", b"P2"):
        raise ScenarioError(path, None, "not a PGM image (P5 or P2)")
    try:
        w, h, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    except ValueError:
        raise ScenarioError(path, None, "malformed PGM header") from None
    if w < 1 or h < 1 or not 0 < maxval < 65536:
        raise ScenarioError(path, None, f"bad PGM size {w}x{h} or maxval {maxval}")
    if tokens[0] == b"P5":
        pos += 1
        dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
        count = w * h
        raw = np.frombuffer(data[pos:pos + count * np.dtype(dtype).itemsize], dtype=dtype)
        if raw.size != count:
            raise ScenarioError(path, None, f"truncated: {raw.size} of {count} pixels")
        img = raw.reshape(h, w).astype(float)
    else:
        vals = data[pos:].split()
        if len(vals) < w * h:
            raise ScenarioError(path, None, f"truncated: {len(vals)} of {w * h} pixels")
        img = np.array([int(v) for v in vals[:w * h]], dtype=float).reshape(h, w)
    return img / maxval


def read_image(path: str) -> np.ndarray:
    """A PGM or PNG image as a (rows, cols) grey level in [0, 1], row 0 at the top."""
    if not os.path.exists(path):
        raise ScenarioError(path, None, "no such image file")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".pgm":
        return _read_pgm(path)
    if ext == ".png":
        import matplotlib.image as mpimg

        try:
            img = mpimg.imread(path)
        except Exception as e:  # noqa: BLE001 - any decoder error is a bad file
            raise ScenarioError(path, None, f"cannot decode PNG: {e}") from None
        img = np.asarray(img, dtype=float)
        if img.ndim == 3:
            img = img[..., :3].mean(axis=2)
        if img.max() > 1.0:
            img = img / 255.0
        return img
    raise ScenarioError(path, None, f"unsupported image type {ext or '(none)'} (use .pgm or .png)")


def load_image_map(path: str, resolution: float, origin: Point = (0.0, 0.0),
                   threshold: float = 0.5) -> GridMap:
    """A plain image: pixels darker than ``threshold`` (0 black .. 1 white) are blocked."""
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution) and resolution > 0):
        raise ScenarioError(path, "resolution", f"must be a positive number, got {resolution!r}")
    img = read_image(path)
    return GridMap(np.flipud(img < threshold).copy(), float(resolution),
                   (float(origin[0]), float(origin[1])), os.path.basename(path))


def load_ros_map(path: str) -> GridMap:
    """A ROS map_server map: YAML with image, resolution, origin, negate and thresholds.

    Occupancy follows map_server: p = (255 - v) / 255, or v / 255 when
    ``negate`` is 1; a cell is occupied when p > occupied_thresh, free when
    p < free_thresh, and unknown otherwise.  Unknown cells are treated as
    blocked (a robot may not plan through what the map never saw).
    """
    import yaml

    try:
        data = yaml.safe_load(_read_text(path))
    except yaml.YAMLError as e:
        raise ScenarioError(path, None, f"malformed YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise ScenarioError(path, None, "expected a map_server mapping")
    for key in ("image", "resolution", "origin", "occupied_thresh", "free_thresh"):
        if key not in data:
            raise ScenarioError(path, key, "missing required key")
    image = data["image"]
    if not isinstance(image, str):
        raise ScenarioError(path, "image", "must be a file name")
    image_path = image if os.path.isabs(image) else os.path.join(os.path.dirname(path), image)
    if not os.path.exists(image_path):
        raise ScenarioError(path, "image", f"image file {image_path} does not exist")

    def number(key, lo=-math.inf, hi=math.inf):
        v = data[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or not lo <= v <= hi:
            raise ScenarioError(path, key, f"expected a number in [{lo}, {hi}], got {v!r}")
        return float(v)

    res = number("resolution", 1e-9)
    occ_t, free_t = number("occupied_thresh", 0, 1), number("free_thresh", 0, 1)
    if free_t > occ_t:
        raise ScenarioError(path, "free_thresh", "must not exceed occupied_thresh")
    origin = data["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in origin):
        raise ScenarioError(path, "origin", "expected [x, y, yaw]")
    if origin[2] != 0:
        raise ScenarioError(path, "origin", "a rotated map (yaw != 0) is not supported")
    negate = data.get("negate", 0)
    if negate not in (0, 1):
        raise ScenarioError(path, "negate", f"must be 0 or 1, got {negate!r}")
    img = read_image(image_path)
    p = img if negate else 1.0 - img
    blocked = ~(p < free_t)          # occupied and unknown cells are blocked
    return GridMap(np.flipud(blocked).copy(), res, (float(origin[0]), float(origin[1])),
                   os.path.basename(path))
