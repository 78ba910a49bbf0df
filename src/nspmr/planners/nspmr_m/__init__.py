"""NSPMR-M: NSPMR with memory (ours, not the paper's).

Builds on: H. T. Nguyen and H. X. Le, "Path planning and Obstacle avoidance
approaches for Mobile robot" (NSPMR: sec. 4.1, Eqs. 2-4, Table 1, rules
I-III; assumption 5 of sec. 3.1, "the MR has a large memory enough to store
all the points which it passed"); S. Koenig and M. Likhachev, "D* Lite",
Proc. AAAI 2002, 476-483 (Fig. 4, the optimised version); A. Nash, K. Daniel,
S. Koenig and A. Felner, "Theta*: Any-Angle Path Planning on Grids", Proc.
AAAI 2007, 1177-1183 (its line-of-sight test, used here as A*'s
post-smoothing along the current plan, one of the baselines of that paper).

The robot senses exactly what ``nspmr`` senses: the 8 rays I1..I8 along the
lattice directions (range d, never less than a diagonal step) and the goal
ray of ``Observation.goal_range``.  It keeps NSPMR's lattice of pitch
delta/2 anchored at the start.  It adds a memory of its own readings and,
once the greedy motion would loop, plans over that memory.

The memory (``Memory``), built only from the robot's own readings:

* every ray runs from a lattice point along a lattice line, so a reading
  says which lattice edges of that line are free (the free ray segments) and,
  below the range, which edge holds the obstacle point it met (blocked).
  Blocked edges are hard facts: the unreachable verdict rests on them alone;
* the cell an obstacle point falls in: the lattice point just beyond it on
  the ray is *suspect* (decision: suspect, not blocked, because a thin or
  slanted obstacle may leave it free).  Entering a suspect point costs
  ``penalty`` (1000 m: only when no other way is known); a ray that later
  sweeps the point clears it.  Decision: a diagonal ray that meets the
  obstacle exactly at the crossing of two diagonals (a grid vertex on a
  MovingAI map) makes nothing suspect, since any of three points may be the
  one touched;
* the lattice squares that the free ray segments close off (for any-angle
  moves, below).

Open space: NSPMR's motion.  Each step takes the lattice direction of Eq. 4
(nearest the goal bearing of Eq. 2) among the directions open by Eq. 3, else
among the passable ones, ties counter-clockwise, exactly as ``nspmr`` does;
and, where the goal ray itself is open (nothing within d, Eq. 3), Eq. 4
with theta_i = theta_d: a *flight* along the goal ray.  The goal ray is one of
the robot's own rays, so each leg, shorter than its reading, is free by
construction.  A leg ends where the ray last crosses a lattice row or column
within its reading; from any stop one move along a lattice ray of the stop
(row: E or W, column: N or S), shorter than that ray's reading, brings the
robot back onto the lattice when the goal ray closes; if both are blocked it
retraces the flight.  Decisions: a flight starts only where the octile
staircase would be at least 1 % longer than the straight line (the bearing
at least about 1.4 deg off a lattice direction) and its first leg is at
least one pitch; each lattice point starts at most one flight, so flights
cannot cycle; flight stops record nothing in the memory (their rays are
off the lattice).  NSPMR's rules I-III are not used: where they would fire
the robot plans instead.

Traps: planning.  The greedy phase ends for good the first time Eq. 4
chooses a lattice point already visited (a loop, where rule II fires) or no
direction is passable (a dead end, where rule III fires).  From then on the
robot follows D* Lite (``Search``), run backwards from the goal over the
memory with the freespace assumption (an edge costs its length unless it is
known blocked), replanning incrementally from the edges, suspect points and
goal links that each step's readings change.  It moves to the successor
minimising c + g, ties to Eq. 4.  Against D* Lite as published:

* the graph is NSPMR's lattice and the sensor its 8 rays, so an obstacle is
  learnt edge by edge, where it cuts the rays (the source assumes a robot
  that senses whole cells around it);
* the goal is a virtual vertex linked, at the Euclidean distance, to the
  lattice points within one diagonal step of it; a link is cut when the
  robot stands at that point and the goal ray does not reach the goal;
* the search runs on a box: the bounding box of the start, the goal links,
  the robot and every blocked edge, grown by a margin, and restarted larger
  when knowledge reaches its ring.  A ring that holds no known obstacle
  changes neither connectivity nor octile lengths (project a path onto the
  box), so the box loses nothing and makes every search finite, also in an
  unbounded world;
* costs are exact integers (micro lattice units): with floats, round-off in
  the key comparisons made D* Lite miss repairs and the robot oscillate;
* ``compute()`` runs every step (it returns at once when nothing changed),
  so that the robot's own vertex is always consistent after a shortcut or a
  flight.

Where the plan is open again (its cost from here is the octile distance, as
if nothing were known) and the goal ray is open, the robot flies as in open
space.  Otherwise, with ``any_angle``, it looks ahead along the plan (up to
``lookahead`` sensor ranges) and moves straight to the farthest plan point
whose segment is certified: every lattice square within ``clearance``
pitches of it must be closed off by free ray segments (its two diagonals
free, and each side free or closed by the next square's diagonals into a
diamond).  An obstacle that meets such a square without touching a free
segment lies wholly inside a face at most half a robot length across.
Decision: that is assumed not to happen (no obstacle is smaller than half
the robot); on a MovingAI map, whose blocked cells are centred on lattice
points, it cannot.  With 8 rays the faces ahead of the robot are never
closed (one point's rays only radiate), so these shortcuts exist only where
the robot comes back through ground it has swept; they are rare, and the
flights are the any-angle moves that count.  Field D* (Ferguson & Stentz
2006) and Incremental Phi* (Nash, Koenig & Likhachev 2009) are not used:
both interpolate over cells known free or blocked around the robot, which 8
rays do not give.

Every move is therefore along one of the robot's rays and shorter than its
reading (a lattice step, a flight leg, a rejoin), a retrace of moves made,
the final step onto the goal in sight, or a certified shortcut.

Completeness.  The robot answers ``unreachable`` when, after the update, its
vertex has no finite path to the goal over edges not known blocked (suspect
points only cost more), within the box: then the free region known to be
connected to it is closed and holds no goal link.  Every known-blocked edge
was touched by a ray, so in a bounded world (or whenever the goal or the
robot is walled in) the verdict is exact for the lattice.  The run always
ends: between two changes of knowledge the robot's cost to go falls with
every move, flights are finite (one per lattice point), and there are
finitely many edges and points to learn about in a bounded box.
"""
from .memory import (AXIS, COST, DIAG, INF, LEN, Memory, edge_key, ij_of, node_of)
from .planner import NSPMRM
from .search import Search

__all__ = ["NSPMRM", "Memory", "Search", "AXIS", "COST", "DIAG", "INF", "LEN", "edge_key",
           "ij_of", "node_of"]
