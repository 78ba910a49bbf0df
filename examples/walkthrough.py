# %% [markdown]
# # A walk through nspmr
#
# Run it as a script (`python examples/walkthrough.py --out DIR`) or cell by cell in an editor
# that knows `# %%` cells (VS Code, Spyder, PyCharm, Jupytext). Each cell is short; together
# they tour what the package does: scenarios, planners, results, the optimum, plots, noise,
# maps and an animation.

# %%
import argparse
import os
import sys

import nspmr
from nspmr.evaluation.optimum import shortest_path
from nspmr.viz.animate import animate
from nspmr.viz.plots import plot_runs, save_runs

parser = argparse.ArgumentParser(description="a walk through nspmr")
parser.add_argument("--out", default=".", help="directory for the figures (default: .)")
OUT = parser.parse_args([] if "ipykernel" in sys.modules else None).out
os.makedirs(OUT, exist_ok=True)

# %% [markdown]
# ## A scenario and a run
# `paper-1` is the paper's scenario 1: three boxes between (0, 0) and (25, 25). A `Result`
# holds the status, the measures and the trajectory; its repr is one line.

# %%
scen = nspmr.load_scenario("paper-1")
print(scen.name, scen.start, scen.goal, f"{len(scen.obstacles)} obstacles")
r = nspmr.simulate(scen, "nspmr")
print(repr(r))

# %% [markdown]
# ## Against the true shortest path
# The reference optimum is exact among polygons (a visibility graph): every benchmark
# normalises by it.

# %%
best = shortest_path(scen)
print(f"optimum {best.length:.3f} m through {len(best.points)} waypoints; "
      f"NSPMR's path is {r.path_length / best.length:.3f} x as long")

# %% [markdown]
# ## Every planner on the same world

# %%
results = {name: nspmr.simulate(scen, name) for name in nspmr.PLANNERS}
for name, res in sorted(results.items(), key=lambda kv: kv[1].path_length):
    print(f"{name:<11} {res.status.value:<10} {res.path_length:8.2f} m  {res.steps:6d} steps")

# %% [markdown]
# ## A plot like the paper's Fig. 11
# `plot_runs` returns a matplotlib figure (a notebook shows it); `save_runs` writes one.

# %%
fig = plot_runs(scen, [results["nspmr"], results["bug2"], results["tangentbug"]],
                optimum=best.points)
fig.savefig(os.path.join(OUT, "walkthrough-paper-1.png"), dpi=90, bbox_inches="tight")
print("wrote", os.path.join(OUT, "walkthrough-paper-1.png"))

# %% [markdown]
# ## Planner options and sensors
# Options are the planner's dataclass fields (`nspmr list` prints them). In the U-shaped cup,
# NSPMR's rule III (step back, mark the point dead) is what gets it out; without it the robot
# gives up. Bug2's standoff is how far it keeps from the wall it follows.

# %%
cup = nspmr.load_scenario("u-cup")
print(repr(nspmr.simulate(cup, "nspmr", rule_iii=False)))
for standoff in (0.2, 0.5):
    print(f"bug2 standoff {standoff}:", repr(nspmr.simulate(cup, "bug2", standoff=standoff)))

# %% [markdown]
# ## Noise
# Range noise and dropouts, seeded: the same seed gives the same run.

# %%
from nspmr.sim.noise import Noise  # noqa: E402

noisy = [nspmr.simulate(scen, "bug2", noise=Noise(range_sigma=0.05, dropout=0.02, seed=s))
         for s in range(3)]
print([f"{n.status.value} {n.path_length:.2f} m" for n in noisy])

# %% [markdown]
# ## A moving world, animated

# %%
dyn = nspmr.load_scenario("crossing")
runs = [nspmr.simulate(dyn, p) for p in ("nspmr", "dstar-lite")]
gif = os.path.join(OUT, "walkthrough-crossing.gif")
frames = animate(gif, dyn, runs, max_frames=25)
print(f"wrote {gif} ({frames} frames):", ", ".join(f"{x.planner} {x.status.value}" for x in runs))

# %% [markdown]
# ## A grid map
# Maps are MovingAI `.map` files, ROS map_server YAML or images. Here a small map written on
# the spot in the MovingAI format (`@` blocked, `.` free); start and goal are cells.

# %%
rows = ["........",
        ".@@@@@@.",
        "......@.",
        ".@@@@.@.",
        ".@....@.",
        ".@.@@@@.",
        ".@......",
        "........"]
path = os.path.join(OUT, "walkthrough.map")
with open(path, "w") as f:
    f.write(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows)
            + "\n")
grid = nspmr.load_scenario(path, start=(0, 0), goal=(4, 4))
runs = [nspmr.simulate(grid, p) for p in ("nspmr", "bug2")]
save_runs(os.path.join(OUT, "walkthrough-grid.png"), grid, runs,
          optimum=shortest_path(grid).points)
print(f"grid optimum {shortest_path(grid).length:.2f} m;",
      ", ".join(f"{x.planner} {x.status.value} {x.path_length:.2f} m" for x in runs))
