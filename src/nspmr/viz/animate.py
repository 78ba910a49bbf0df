"""Animations of runs: the robot, its sensor rays, moving obstacles, the growing trajectory.

``animate(path, scenario, results)`` writes a GIF (matplotlib's Pillow
writer) or an MP4 (its ffmpeg writer, where ffmpeg is installed).  Runs are
shown on one clock: frame k is the moment k / (frames - 1) of the longest
run's simulated time, and each panel shows its robot where it was then.
Long runs are thinned to at most ``max_frames`` frames.
"""

from __future__ import annotations

import bisect
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib import animation
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.text import Text

from nspmr.core import output
from nspmr.core.cells import plain
from nspmr.core.errors import ScenarioError
from nspmr.scenarios.spec import Scenario
from nspmr.sim.result import Result
from nspmr.viz.plots import COLORS, draw_scenario

EXTENSIONS = (".gif", ".mp4")
MAX_BYTES = 10 * 1024 * 1024


def check_path(path: str) -> None:
    """Raise ScenarioError for a path we cannot write an animation to."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in EXTENSIONS:
        raise ScenarioError(path, "--animate", f"unknown animation extension {ext or '(none)'} "
                            "(use .gif, or .mp4 where ffmpeg is installed)")
    if ext == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ScenarioError(path, "--animate", "an .mp4 needs ffmpeg, which is not installed "
                            "(use .gif)")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise ScenarioError(path, "--animate", f"directory {parent} does not exist")


def _index_at(result: Result, t: float) -> int:
    times = result.times or list(range(len(result.trajectory)))
    return max(0, bisect.bisect_right(times, t) - 1)


@dataclass
class _Panel:
    """One run's panel and the artists each frame redraws."""

    result: Result
    ax: Axes
    line: Line2D                 # the trajectory so far
    dot: Line2D                  # the robot now
    angles: np.ndarray           # the rays drawn (at most max_rays of the ring)
    rays: LineCollection
    movers: list[PolygonPatch]   # the moving obstacles now
    title: Text

    def artists(self) -> list[Artist]:
        return [self.line, self.dot, self.rays, *self.movers, self.title]


def animate(path: str, scenario: Scenario, results: Sequence[Result], max_frames: int = 200,
            fps: int = 20, max_rays: int = 72) -> int:
    """Animate runs side by side on one clock and write the animation.

    Parameters
    ----------
    path : str
        A ``.gif``, or an ``.mp4`` where ffmpeg is installed.
    scenario : Scenario
        The world (moving obstacles move with the clock).
    results : sequence of Result
        The runs, one panel each.
    max_frames : int
        Long runs are thinned to at most this many frames.
    fps : int
        Frames per second of the file.
    max_rays : int
        At most this many sensor rays drawn per frame.

    Returns
    -------
    int
        The number of frames written.

    Raises
    ------
    ScenarioError
        A path that cannot be written, or an ``.mp4`` without ffmpeg.
    """
    check_path(path)
    end = max((r.times[-1] if r.times else len(r.trajectory) - 1) for r in results)
    steps = max(len(r.trajectory) for r in results)
    frames = max(2, min(max_frames, steps))
    clock = np.linspace(0.0, end, frames) if end > 0 else np.zeros(frames)
    fig, canvas, panels = _layout(scenario, results, max_rays)
    images = _frames(fig, canvas, panels, scenario, clock)
    with output.replacing(path, "--animate") as tmp:
        _write(tmp, images, fps)
        size = os.path.getsize(tmp)
    if size > MAX_BYTES and max_frames > 40:
        return animate(path, scenario, results, max_frames=max_frames // 2, fps=fps,
                       max_rays=max_rays)
    return frames


def _layout(scenario: Scenario, results: Sequence[Result],
            max_rays: int) -> tuple[Figure, FigureCanvasAgg, list[_Panel]]:
    """The figure (a panel per run, up to three a row, one legend below) and its panels."""
    n = len(results)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    # drawn off screen on an Agg canvas (no pyplot): the backend in use is not touched
    fig = Figure(figsize=(4.6 * cols, 4.0 * rows + 0.4), dpi=72)
    canvas = FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False)
    panels = []
    for k, (ax, r) in enumerate(zip(axes.ravel(), results)):
        draw_scenario(ax, scenario, results)
        color = COLORS[k % len(COLORS)]
        line, = ax.plot([], [], color=color, linewidth=1.2, zorder=3)
        dot, = ax.plot([], [], "o", color=color, markersize=6, zorder=6)
        every = max(1, r.sensor.rays // max_rays)
        angles = np.arange(0, r.sensor.rays, every) * (2 * math.pi / r.sensor.rays)
        rays = LineCollection([], colors=color, linewidths=0.4, alpha=0.5, zorder=2)
        ax.add_collection(rays)
        movers = [ax.add_patch(PolygonPatch(m.polygon, closed=True, facecolor="tab:purple",
                                            alpha=0.6, zorder=2))
                  for m in scenario.dynamic_obstacles]
        title = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=9,
                        bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"), zorder=7)
        ax.set_title(plain(r.planner))
        panels.append(_Panel(r, ax, line, dot, angles, rays, movers, title))
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    # one legend for all panels, below them: what the markers and outlines mean
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if scenario.dynamic_obstacles:
        handles.append(PolygonPatch([(0, 0), (1, 0), (1, 1)], facecolor="tab:purple", alpha=0.6))
        labels.append("moving obstacle now")
    handles.append(LineCollection([], colors="0.3", linewidths=0.6))
    labels.append("sensor rays")
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0, 0.4 / (4.0 * rows + 0.4), 1, 1))
    return fig, canvas, panels


def _frames(fig: Figure, canvas: FigureCanvasAgg, panels: list[_Panel], scenario: Scenario,
            clock: np.ndarray) -> list[np.ndarray]:
    """The RGB images of the frames at the times of ``clock``.

    Everything that does not move is drawn once; each frame redraws the rest
    over a copy of that background (blitting).
    """
    world = scenario.world()
    for p in panels:
        for a in p.artists():
            a.set_animated(True)
    canvas.draw()
    backgrounds = [canvas.copy_from_bbox(p.ax.bbox) for p in panels]
    images = []
    for f in range(len(clock)):
        t = float(clock[f])
        for p, bg in zip(panels, backgrounds):
            canvas.restore_region(bg)
            r = p.result
            i = _index_at(r, t)
            pts = r.trajectory[:i + 1]
            p.line.set_data([q[0] for q in pts], [q[1] for q in pts])
            x, y = pts[-1]
            p.dot.set_data([x], [y])
            c, si = np.cos(p.angles), np.sin(p.angles)
            dist = world.ray_distances((x, y), c, si, r.sensor.range, t)
            segments = np.stack([np.column_stack([np.full_like(c, x), np.full_like(c, y)]),
                                 np.column_stack([x + dist * c, y + dist * si])], axis=1)
            p.rays.set_segments(list(segments))
            for patch, m in zip(p.movers, scenario.dynamic_obstacles):
                patch.set_xy(m.at(t))
            done = i == len(r.trajectory) - 1
            p.title.set_text(plain(f"{r.planner}: t = {t:.2f} s"
                                   + (f", {r.status.value}" if done else "")))
            for a in (*p.movers, p.rays, p.line, p.dot, p.title):
                p.ax.draw_artist(a)
        canvas.blit(fig.bbox)
        images.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return images


def _write(path: str, images: list[np.ndarray], fps: int) -> None:
    if path.lower().endswith(".gif"):
        from PIL import Image

        # one palette, made from the last frame (it holds every colour), for all frames
        # (128 colours: with fewer, the gold of the goal turns brown)
        palette = Image.fromarray(images[-1]).quantize(colors=128)
        frames = [Image.fromarray(im).quantize(palette=palette, dither=Image.Dither.NONE)
                  for im in images]
        frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                       duration=max(20, int(1000 / fps)), optimize=True)
        return
    h, w = images[0].shape[:2]
    writer = animation.FFMpegWriter(fps=fps)
    fig = Figure(figsize=(w / 72, h / 72), dpi=72)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    shown = ax.imshow(images[0])
    with writer.saving(fig, path, dpi=72):
        for im in images:
            shown.set_data(im)
            writer.grab_frame()
