"""NSPMR-M: NSPMR with memory (ours, not the paper's).

What.  A planner for unknown 2D worlds that senses what ``nspmr`` senses
(the 8 rays I1..I8 along NSPMR's lattice directions and the goal ray; or
``rays`` = 8 m, a finer ring whose rays k * m are I1..I8), keeps NSPMR's
lattice of pitch delta / 2 anchored at the start, and adds a memory of its
own readings.  On open ground it moves by NSPMR's Eqs. 2-4 and flies along
the goal ray where that is open; once the greedy rule would loop or has no
way (where NSPMR's rules II and III fire) it follows D* Lite over the memory
with the freespace assumption.  Moving obstacles are noticed from
contradictions in the memory only, so a static run is the static planner's.

Why.  NSPMR's greedy rule is cheap and short on open ground but has no
memory beyond its visited points, so in traps it loops or gives up (the
paper's assumption 5, "a large memory enough to store all the points which
it passed", is what this planner takes seriously); D* Lite alone plans
every step, on a grid it assumes it can see cell by cell.

Sources.  H. T. Nguyen and H. X. Le, "Path planning and Obstacle avoidance
approaches for Mobile robot" (NSPMR: sec. 4.1, Eqs. 2-4, Table 1, rules
I-III; assumption 5 of sec. 3.1); S. Koenig and M. Likhachev, "D* Lite",
Proc. AAAI 2002, 476-483 (Fig. 4, the optimised version); A. Nash, K.
Daniel, S. Koenig and A. Felner, "Theta*: Any-Angle Path Planning on Grids",
Proc. AAAI 2007, 1177-1183 (its line-of-sight test, used as post-smoothing
along the current plan).

The package: ``memory`` (the lattice, its integer costs, what the rays
taught: free and blocked edges, suspect points, the corner rule, ageing),
``search`` (the lattice graph for the shared D* Lite core
``nspmr.planners.search.core``; the compiled twin is
``nspmr.planners.search.twin.LatticeTwin``), ``flight`` (Eq. 4 along the
goal ray), ``moving`` (the guard and the second look among moving things)
and ``planner`` (:class:`NSPMRM`, the step).

Decisions (each with its measurement in docs/nspmr-m.md):

* a ray frees the lattice edges before its reading and blocks the edge its
  obstacle point lies on; the point beyond is *suspect* (costly, not
  forbidden); blocked edges are hard facts, and the ``unreachable`` verdict
  rests on them alone (guessed closures, the corner rule, are dropped and
  the plan made again before it is declared);
* a flight stop's rays (off the lattice) make the cell of each obstacle
  point suspect, as a finer ring's rays off the lattice do at lattice points
  (``flight_memory``), so that what a flight saw is not forgotten;
* two diagonal suspect points close the diagonal between them (staircase
  walls of grid maps), and a diagonal pays the penalty of its suspect side
  points (D* Lite's no corner cutting, priced);
* with 8 rays the greedy phase comes first; with a finer ring the plan
  from the first step; ties among plan steps to the nearest to the goal;
* costs are exact integers (float round-off in D* Lite's keys lost
  repairs); the search runs on a box round all that is known, grown when
  knowledge reaches its ring (a ring without known obstacles changes no
  octile length, so nothing is lost and every search is finite);
* among movers: ageing of blocked edges, wait or detour on a second look,
  short flight legs, and the guard against faces that are new or moved.

Completeness: ``unreachable`` only when the robot's vertex has no finite
path to the goal over edges not known blocked, within the box; every run
ends (between changes of knowledge the cost to go falls with every move,
flights are finite, the box holds finitely many edges to learn).
"""
from .memory import AXIS, COST, DIAG, INF, LEN, Memory, edge_key, ij_of, node_of
from .planner import NSPMRM
from .search import Search

__all__ = ["NSPMRM", "Memory", "Search", "AXIS", "COST", "DIAG", "INF", "LEN", "edge_key",
           "ij_of", "node_of"]
