"""Runs in a planner's compiled twin: sense, decide, check and move in one kernel call.

The readable loop (:func:`nspmr.sim.simulator.run`) calls the world's two
queries and the planner through Python at every step; for NSPMR that
overhead is most of the step.  A planner that declares a compiled twin
(:meth:`~nspmr.planners.base.Planner.compiled_twin`) runs here instead, on a
static :class:`~nspmr.world.polygon.PolygonWorld` or
:class:`~nspmr.world.grid.GridWorld` without noise: the kernel
(:mod:`nspmr.kernels.nspmr_run`) casts the rays with the world's own kernels,
decides with the planner's twin and checks each move with the same collision
kernel.  The result is the readable loop's, bit for bit
(``tests/sim/test_nspmr_twin.py``); ``NSPMR_REFERENCE=1`` turns this off.
``planning_time_s`` is the time of the whole kernel call (sensing is not
timed apart), and the planner object stays as ``reset`` left it.
"""

from __future__ import annotations

import time

import numpy as np

from nspmr import kernels
from nspmr.core.actions import Event
from nspmr.core.status import Status


def twin_for(world, planner):
    """The planner's compiled twin for ``world``, or None where the readable loop must run."""
    from nspmr.world.grid import GridWorld
    from nspmr.world.polygon import PolygonWorld

    declare = getattr(planner, "compiled_twin", None)
    if declare is None or type(world) not in (PolygonWorld, GridWorld) or not kernels.wanted():
        return None
    try:
        return declare()
    except Exception:  # noqa: BLE001 -- a plugin's faulty declaration: run the readable loop
        return None


def run_twin(setup, planner, twin, tol: float):
    """The run of ``planner`` in ``setup``, in the kernel its ``twin`` names; see the module."""
    from nspmr.sim.result import Result
    from nspmr.sim.sensing import RangeSensor
    from nspmr.world.grid import GridWorld

    k = kernels.load("nspmr_run")
    sensor_cfg = planner.sensor()
    dxs, dys = RangeSensor(sensor_cfg).directions()
    world = setup.world
    goal = (float(setup.goal[0]), float(setup.goal[1]))
    start = (float(setup.start[0]), float(setup.start[1]))
    planner.reset(start, goal)
    lens = np.array(twin.lengths, dtype=np.float64)
    angles = np.array(twin.angles, dtype=np.float64)
    if isinstance(world, GridWorld):
        kind = k.GRID
        g = _EMPTY_EDGES
        occ, res, x0, y0, nx, ny = world.occ, world.res, world.x0, world.y0, world.nx, world.ny
        h = 1.0
    else:
        kind = k.POLYGON
        g = world.grid
        occ, res, x0, y0, nx, ny, h = _NO_OCC, 1.0, g.x0, g.y0, g.nx, g.ny, g.h
    n = len(dxs) - 1
    with kernels.held():
        xs, ys, ts, out, state, trail, used, dead = k.new_run(start[0], start[1],
                                                              int(setup.max_steps), n)
    px, py, length, sim_time, steps = start[0], start[1], 0.0, 0.0, 0
    c0 = kernels.compile_seconds()
    t0 = time.perf_counter()
    while True:         # slices of k.BUDGET steps: signals wait for the end of a slice
        with kernels.held():
            (outcome, steps, length, sim_time, xs, ys, ts, tx, ty, trail, px,
             py) = k.run_loop(kind, start[0], start[1], goal[0], goal[1], float(tol),
                              int(setup.max_steps), float(setup.speed), twin.pitch,
                              twin.sensor_range, lens, angles, dxs, dys,
                              float(sensor_cfg.range), twin.rule_i, twin.rule_ii,
                              twin.rule_iii, twin.literal_eq3,
                              g.ex1, g.ey1, g.ex2, g.ey2, g.cell_start, g.cell_items,
                              float(x0), float(y0), float(h), int(nx), int(ny), g.mark, occ,
                              float(res), xs, ys, ts, out, state, trail, used, dead, px, py,
                              length, sim_time, steps, k.BUDGET)
        if outcome != k.RUNNING:
            break
    # compiling (or loading the cache) is set-up, not planning
    loop_time = time.perf_counter() - t0 - (kernels.compile_seconds() - c0)
    n_used, n_dead = len(used), len(dead)
    xs, ys, ts = xs[:steps + 1], ys[:steps + 1], ts[:steps + 1]
    trajectory = list(zip(xs.tolist(), ys.tolist()))
    status, message, extra = _outcome(k, outcome, setup.max_steps, trajectory[-1], (tx, ty),
                                      steps)
    stats = {"open_moves": int(state[4]), "passable_moves": int(state[5]),
             "step_backs": int(state[6]), "dead_points": int(n_dead),
             "lattice_points_visited": int(n_used) + 1}
    return Result(
        scenario=setup.scenario, planner=planner.name, status=status, path_length=length,
        travel_time_s=sim_time, steps=steps, planning_time_s=loop_time,
        trajectory=trajectory, sensor=sensor_cfg, start=setup.start, goal=goal,
        step=setup.step, speed=setup.speed, max_steps=setup.max_steps, message=message,
        events=list(planner.events) + extra, planner_options=planner.options(), stats=stats,
        noise=None, believed_trajectory=None, times=ts.tolist())


def _outcome(k, outcome: int, max_steps: int, pos, target, steps: int
             ) -> tuple[Status, str, list[Event]]:
    """The status, message and simulator events of the kernel's ``outcome`` code."""
    if outcome == k.REACHED:
        return Status.REACHED, "", []
    if outcome == k.STEP_LIMIT:
        return Status.STEP_LIMIT, f"stopped after max_steps={max_steps} steps", []
    if outcome == k.GAVE_UP_NO_RULE_III:        # a heuristic stop: proves nothing
        return Status.GAVE_UP, "no valid direction left (rule III disabled)", []
    if outcome == k.GAVE_UP_EXHAUSTED:          # the lattice search is exhausted: a verdict
        return Status.UNREACHABLE, ("rule III would step back past the start: every lattice "
                                    "direction reachable from the start has been tried"), []
    tx, ty = target
    message = (f"move from ({pos[0]:.6g}, {pos[1]:.6g}) to ({tx:.6g}, {ty:.6g}) touches "
               "an obstacle")
    return Status.COLLISION, message, [Event("collision", (float(tx), float(ty)), steps, message)]


_EMPTY = np.zeros(0)


class _NoEdges:
    ex1 = ey1 = ex2 = ey2 = _EMPTY
    cell_start = np.zeros(2, dtype=np.int64)
    cell_items = np.zeros(0, dtype=np.int64)
    mark = np.zeros(1, dtype=np.int64)


_EMPTY_EDGES = _NoEdges()
_NO_OCC = np.zeros((1, 1), dtype=np.bool_)
