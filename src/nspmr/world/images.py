"""Images and grid extents shared by the map loaders (:mod:`.maps`, :mod:`.ros_map`).

PGM and PNG files are read as grey levels in [0, 1] (row 0 at the top) within
the file-size and cell limits of :mod:`nspmr.core.limits`; a grid's extent is
checked against the coordinate limit.
"""

from __future__ import annotations

import os

import numpy as np

from nspmr.core import checks
from nspmr.core.errors import ScenarioError
from nspmr.core.limits import MAX_CELLS, MAX_COORDINATE, MAX_FILE_BYTES
from nspmr.core.observation import Point


def _extent(path: str, key: str, resolution: float, origin: Point, rows: int, cols: int) -> None:
    """A grid's corners must lie within +-MAX_COORDINATE (and it within MAX_CELLS)."""
    if rows * cols > MAX_CELLS:
        raise ScenarioError(path, key, f"{cols:,} x {rows:,} cells is above the limit of "
                            f"{MAX_CELLS:,} cells")
    far = (origin[0] + cols * resolution, origin[1] + rows * resolution)
    for v in (*origin, *far):
        if not abs(v) <= MAX_COORDINATE:
            raise ScenarioError(path, key, f"the map spans ({origin[0]:g}, {origin[1]:g}) to "
                                f"({far[0]:g}, {far[1]:g}); coordinates are limited to "
                                f"+-{MAX_COORDINATE:g} m")


def _read_pgm(path: str) -> np.ndarray:
    """A PGM image (P5 binary or P2 ASCII) as a (rows, cols) float array in [0, 1]."""
    data = checks.read_bytes(path, MAX_FILE_BYTES, "PGM image")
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
    if not all(t.isdigit() and len(t) <= 9 for t in tokens[1:4]):
        raise ScenarioError(path, None, "malformed PGM header: width, height and maxval must be "
                            f"whole numbers, got {checks.echo(b' '.join(tokens[1:4]))}")
    w, h, maxval = int(tokens[1]), int(tokens[2]), int(tokens[3])
    if w < 1 or h < 1 or not 0 < maxval < 65536:
        raise ScenarioError(path, None, f"bad PGM size {w}x{h} or maxval {maxval}")
    if w * h > MAX_CELLS:
        raise ScenarioError(path, None, f"{w:,} x {h:,} pixels is above the limit of "
                            f"{MAX_CELLS:,} cells")
    count = w * h
    if tokens[0] == b"P5":
        pos += 1
        dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
        size = np.dtype(dtype).itemsize
        body = data[pos:pos + count * size]
        if len(body) != count * size:
            raise ScenarioError(path, None, f"truncated: {len(body) // size} of {count} pixels")
        raw = np.frombuffer(body, dtype=dtype)
        img = raw.reshape(h, w).astype(float)
    else:
        vals = data[pos:].split()
        if len(vals) < count:
            raise ScenarioError(path, None, f"truncated: {len(vals)} of {count} pixels")
        for k, v in enumerate(vals[:count]):
            if not v.isdigit() or len(v) > 5:
                raise ScenarioError(path, f"pixel {k} (row {k // w}, column {k % w})",
                                    f"not a whole number in [0, {maxval}]: {checks.echo(v)}")
        img = np.array([int(v) for v in vals[:count]], dtype=float).reshape(h, w)
    if img.max() > maxval:
        k = int(np.argmax(img.ravel() > maxval))
        raise ScenarioError(path, f"pixel {k} (row {k // w}, column {k % w})",
                            f"value {int(img.ravel()[k])} is above the header's maxval {maxval}")
    return img / maxval


def read_image(path: str, alpha: bool = False):
    """A PGM or PNG image as a (rows, cols) grey level in [0, 1], row 0 at the top.

    The grey level is the mean of the colour channels, as map_server takes it.
    With ``alpha`` the answer is ``(grey, opacity)``, the opacity in [0, 1]
    (None for an image without an alpha channel).
    """
    ext = os.path.splitext(path)[1].lower()
    if ext == ".pgm":
        grey = _read_pgm(path)
        return (grey, None) if alpha else grey
    if ext == ".png":
        grey, opacity = _read_png(path)
        return (grey, opacity) if alpha else grey
    if not os.path.exists(path):
        raise ScenarioError(path, None, "no such image file")
    raise ScenarioError(path, None, f"unsupported image type {ext or '(none)'} (use .pgm or .png)")


def _read_png(path: str) -> tuple[np.ndarray, np.ndarray | None]:
    """A PNG's grey level (the mean of its colour channels) and its opacity (None without alpha)."""
    import io
    import struct
    import zlib

    import matplotlib.image as mpimg
    from PIL import Image

    data = checks.read_bytes(path, MAX_FILE_BYTES, "PNG image")
    # what a corrupt or hostile PNG makes Pillow raise
    broken = (OSError, SyntaxError, ValueError, EOFError, struct.error, zlib.error,
              Image.DecompressionBombError)
    try:
        with Image.open(io.BytesIO(data)) as im:      # reads the header only
            w, h = im.size
    except broken as e:
        raise ScenarioError(path, None, f"cannot decode PNG: {checks.cut(str(e))}") from None
    if w * h > MAX_CELLS:
        raise ScenarioError(path, None, f"{w:,} x {h:,} pixels is above the limit of "
                            f"{MAX_CELLS:,} cells")
    try:
        img = mpimg.imread(io.BytesIO(data), format="png")
    except broken as e:
        raise ScenarioError(path, None, f"cannot decode PNG: {checks.cut(str(e))}") from None
    img = np.asarray(img, dtype=float)
    if img.max() > 1.0:
        img = img / 255.0
    opacity = None
    if img.ndim == 3:
        if img.shape[2] in (2, 4):              # grey + alpha, RGBA
            opacity = img[..., -1]
        img = img[..., :3].mean(axis=2) if img.shape[2] >= 3 else img[..., 0]
    return img, opacity
