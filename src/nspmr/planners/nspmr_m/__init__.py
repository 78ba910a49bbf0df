"""NSPMR-M: NSPMR with memory (ours, not the paper's).

Builds on: H. T. Nguyen and H. X. Le, "Path planning and Obstacle avoidance
approaches for Mobile robot" (NSPMR: sec. 4.1, Eqs. 2-4, Table 1, rules
I-III; assumption 5 of sec. 3.1, "the MR has a large memory enough to store
all the points which it passed"); S. Koenig and M. Likhachev, "D* Lite",
Proc. AAAI 2002, 476-483 (Fig. 4, the optimised version); A. Nash, K. Daniel,
S. Koenig and A. Felner, "Theta*: Any-Angle Path Planning on Grids", Proc.
AAAI 2007, 1177-1183 (its line-of-sight test, used here as A*'s
post-smoothing along the current plan, one of the baselines of that paper).

The package: ``memory`` (the lattice, its integer costs, what the rays
taught), ``search`` (the lattice graph for the shared D* Lite core
``nspmr.planners.search.core``), ``flight`` (Eq. 4 along the goal ray) and
``planner`` (:class:`NSPMRM`, the step).  ``nspmr.planners.nspmr_m`` is the
old module path and still imports everything it did.

The robot senses what ``nspmr`` senses: the 8 rays I1..I8 along the
lattice directions (range d, never less than a diagonal step) and the goal
ray of ``Observation.goal_range``; or, with ``rays`` = 8 m (e.g. 72, D*
Lite's ring), a finer ring whose rays k * m are I1..I8.  It keeps NSPMR's
lattice of pitch delta/2 anchored at the start.  It adds a memory of its own
readings and, once the greedy motion would loop, plans over that memory.

nspmr-m 2: the decisions and the numbers behind them.  "The 200 rows" are 20
rows spread evenly over each of the 10 MovingAI dev maps, one sweep with
``nspmr bench --limit 20``, compared row by row with ``nspmr report --paired``
(wins/ties/losses, a tie within 1 %); "the suites" are traps:30:1,
indoor:20:1 and random:20:1.  Tuned on those only.  These comparisons were
made on this branch before nspmr-m moved onto the shared search core (same
rules, but the suspect penalty was then charged on entering only); the
figures of the current code are those of
``benchmarks/nspmr_m_vs_baselines.py`` in ``docs/nspmr-m.md``.

* What a ray teaches.  The lattice rays: free edges up to the reading, the
  blocked edge at its end, the cell beyond suspect (as in 0.1).  Every other
  ray of a finer ring: the lattice cell its obstacle point falls in (nudged
  past the face) becomes suspect, unless the robot stood there or a ray
  swept it, or the point lies on a cell border (either side may be it: the
  same rule as D* Lite's vertex hits).
* The corner rule.  Two suspect points that are diagonal neighbours close
  the diagonal edge that squeezes between them, unless a ray swept that edge
  free.  Reason: on grid maps every wall at an angle is a staircase of cells
  touching at corners; with the freespace assumption 0.1 believed each corner
  a gap and walked along such walls probing them one by one (Boston row 303:
  nspmr-m 822 m, D* Lite with the same 8 rays 373 m).  Measured on the 200
  rows: 26 rows won, 174 tied, 0 lost against 0.1's rule; pooled median
  1.152 -> 1.146, p90 3.800 -> 3.552.  The closures are guesses, so they are
  dropped (``Memory.drop_corners``) and the plan made again before the robot
  answers ``unreachable``: the verdict rests on ray-touched edges only.
* Diagonals beside suspect points (``side``, on by default).  A diagonal
  edge runs between the two axis neighbours of its ends; each of them that
  is suspect charges it the penalty as well.  This is D* Lite's "no corner
  cutting" (a diagonal move needs both side cells free), priced rather than
  forbidden as suspect points are.  Reason: on grid maps the diagonal past a
  wall cell runs through the cell's corner, so its own ray reads it blocked
  only when the robot gets there; without the rule the plan kept routing
  through such corners, learnt one edge, and replanned.  Measured on the
  1,070 rows (one sweep each, ``side=false`` against ``side=true``): 8 rays
  273 rows won, 43 lost (Boston 74-2, lak303d 73-5; maze-128 4-19 lost),
  pooled median 1.182 -> 1.169, p90 3.601 -> 3.536; 72 rays 505 won, 96 lost
  (room-32-32-4 median 1.180 -> 1.052), pooled median 1.127 -> 1.069.  It
  costs 1.3x (8 rays) to 1.5x (72 rays) the planning time per step: more
  edges change when a point turns suspect, and the search expands more.
* How unknown space is priced: the freespace assumption (an unknown edge
  costs its length), a suspect point ``penalty`` (1000 m) at each end of an
  edge.  The shared core needs symmetric costs, so the penalty is charged at
  both ends of an edge rather than on entering; a path through one suspect
  point pays it twice, which keeps "fewer suspect points first".  A higher
  penalty (10^6 m) changed nothing on Boston rows 0 and 303.
* When the greedy step is trusted: with NSPMR's 8 rays, Eq. 4 until it would
  close a loop or has no way (where rules II and III fire), then the
  memory's plan for good; with a finer ring, the plan from the first step
  (``greedy``: none, the default, chooses so; true or false forces it).
  Measured in one sweep of "the 1,070 rows" (100 evenly spread rows of each
  of the 10 dev maps and traps:30:1, indoor:20:1, random:20:1; ``nspmr
  bench --limit 100``, then ``nspmr report --paired``), both with distance
  ties: at 72 rays planning at once won 283 and lost 185 rows (pooled median
  1.146 -> 1.124; it lost indoor 4-6 and random 0-5); at 8 rays it won 241
  and lost 231 but the median went 1.182 -> 1.210 and traps 1.874 -> 2.109,
  so the greedy phase stays there.  (0.2.0, on 200 rows with bearing ties:
  plan at once 1.169 against 1.152 at 8 rays.)  Reason: with 72 rays the
  memory sees walls the 8 lattice rays of Eq. 3 miss, and Eq. 4 walks into
  them; with 8 rays the memory knows no more than Eq. 3 does.
* Ties among plan steps of equal cost: the nearest to the goal (``ties =
  "distance"``, D* Lite's, the default) or Eq. 4's bearing rule
  (``"bearing"``).  Measured on the 1,050 rows of one sweep (the dev maps,
  traps:30:1 and indoor:20:1): "distance" won 134 and lost 43 at 8 rays
  (Boston 19-5, lak303d 26-1, room-32 33-4; indoor 4-4; pooled median
  1.192 -> 1.190, p90 3.602 -> 3.610), and 122 against 56 of the 1,070 rows
  at 72 rays (traps 3-6).  It lengthens the built-in office from 145.8 m to
  204.9 m; one world, not a reason.  (0.2.0 kept "bearing" on the strength
  of 200 rows, 19-6 for distance, and that office.)
* Any-angle extraction: goal-ray flights (below) and certified shortcuts,
  both as in 0.1; with 8 rays the flights are what counts.  Flights are also
  what makes nspmr-m shorter than the octile optimum on open maps (empty-16-16
  median 0.938 of the optimum, D* Lite 1.000, in docs/nspmr-m.md).
* Moving obstacles.  The memory notices motion from contradictions only: a
  ray that reads an obstacle on an edge some ray swept free (it came), or
  sweeps free an edge it held blocked (it left).  In a static world without
  noise neither can happen, so until then nothing below is active and a
  static run is the static planner's.  Once things move: (a) ageing: an edge
  not seen blocked for ``forget_after`` seconds (2 s) is forgotten and the
  plan repaired (a decrease of cost in D* Lite); an edge a ray sweeps free is
  unblocked at once; (b) wait or detour: whenever something is within
  ``caution`` (0.3 m) the robot waits one step's time and looks again; the
  lattice directions within 45 deg of a ray that shrank meanwhile are left
  out of this move (detour), and when every direction is left out it waits
  again; (c) flight legs are cut to ``caution`` and none starts with
  something within it; (d) a closed plan means "wait" (a quarter of
  ``forget_after``, up to 3 ``forget_after`` in all) before ``unreachable``.
  Measured on dynamic:60:1: 0.1 collided in 7 of 60 runs; with (a)-(d) 3 of
  60 (seeds 100021, 100057, 100058), each the *first* mover the robot met,
  coming from between two rays or sideways onto the robot before any
  contradiction: with 8 rays nothing in the memory can tell it from a wall.
  (e) the guard (``guard``, 0.45 pitch; active from the first step, since it
  is about the first mover): two neighbouring lattice rays that meet points
  close together (no farther apart than 1.1 x the shorter reading) see a
  flat face; a static face is the same line in world coordinates from one
  scan to the next, a moving one is not.  A move that would end within the
  guard of a face that is not the same line as last scan, and no farther
  from it than the robot is, is *tight*: the greedy step takes Eq. 4 over
  the other moves (if that point is new), the plan step the best other
  successor costing at most one diagonal step more (once per lattice point,
  so the cost to go still falls), and no flight starts with a tight first
  leg.  Flight legs are cut at the last lattice crossing within
  ``GUARDED_LEG`` (3 pitches) and flown on along the same line, so that a
  mover coming from the side has a leg's time of 0.03 s, not 0.1 s, and is
  looked at at every stop (the goal ray of a stop is the same line, so in a
  static world it reads the whole leg's reading less the way flown, and the
  flight goes on).  (f) Once things move and something is within one
  lattice step, there is no second look (a wait there was hit): the robot
  leaves out the lattice directions within 45 deg of the rays that read it
  (only the nearest one to each, when that leaves no free move) and moves;
  a plan with no open successor then steps along the longest free lattice
  ray (the plan knows nothing behind the robot).  Measured on
  dynamic:60:1, the suite of the benchmark, which these rules were
  developed on: 8 rays 57/60 -> 60/60, 72 rays 56/60 -> 60/60.  On suites
  2 to 5, looked at while developing: 60, 59, 60, 58 of 60.  On suites 6
  and 7, looked at only once, at the end (``guard=0`` against the default,
  both with (f); measured again with the final defaults): 7 collisions ->
  3 of 120.  So the guard helps where it
  was not tuned, and a first mover still gets through: 8 rays cannot see
  it between them.  Static cost, on the 162 worlds of
  ``benchmarks/regression.py`` (``guard=0`` against the default): 145 the
  same within 1 %, 10 shorter, 5 longer (room-32-32-4 row 100 53.2 ->
  64.4 m, traps:4 43.8 -> 48.5 m; faces first seen beside the robot are
  taken for movers), mean ratio 0.999.  Without the same-line test, 5 of
  the 22 polygon worlds were 1-11 % longer; without the 1.1 x bound (two
  points of two obstacles taken for one face), 51 of the 120 MovingAI rows
  were longer; with 1.5 x instead of 1.1 x, 300064 still collided and 3
  more MovingAI rows were longer.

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
robot follows D* Lite (the shared core, over the graph of ``Search``), run
backwards from the goal over the memory with the freespace assumption (an
edge costs its length unless it is known blocked), replanning incrementally
from the edges, suspect points and goal links that each step's readings
change.  It moves to the successor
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
* ``compute_shortest_path()`` runs every step (it returns at once when
  nothing changed), so that the robot's own vertex is always consistent
  after a shortcut or a flight.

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

Stops.  ``Action.declare_unreachable`` for the verdict below (proven);
``Action.give_up`` when the goal is within a step but out of sight (a
heuristic stop); ``PlannerError`` if it ever planned a move its own ray
reads blocked (a broken invariant).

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
from .memory import AXIS, COST, DIAG, INF, LEN, Memory, edge_key, ij_of, node_of
from .planner import NSPMRM
from .search import Search

__all__ = ["NSPMRM", "Memory", "Search", "AXIS", "COST", "DIAG", "INF", "LEN", "edge_key",
           "ij_of", "node_of"]
