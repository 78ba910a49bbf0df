"""Map loaders (MovingAI, ROS map_server, images) and the grid reference optimum."""

import json
import math
import os

import numpy as np
import pytest

import nspmr
from helpers import DEV, DEV_PAIRS, requires_movingai  # noqa: E402
from nspmr.cli import main
from nspmr.evaluation.optimum import octile_path
from nspmr.scenarios.spec import ScenarioError
from nspmr.world.maps import (
    load_image_map,
    load_movingai_map,
    load_movingai_scen,
    load_ros_map,
    movingai_centre,
)

PAIRS = DEV_PAIRS


@requires_movingai
def test_the_dev_set_is_there():
    assert len(PAIRS) == 3


@requires_movingai
@pytest.mark.parametrize("map_path, scen_path", PAIRS, ids=[os.path.basename(s) for _, s in PAIRS])
def test_astar_matches_every_scen_optimum(map_path, scen_path):
    grid = load_movingai_map(map_path)
    rows = load_movingai_scen(scen_path, grid)
    assert rows
    for r in rows:
        sp = octile_path(grid, movingai_centre(grid, *r.start), movingai_centre(grid, *r.goal))
        assert sp.length == pytest.approx(r.optimal_length, abs=1e-4), r.row


@requires_movingai
def test_movingai_coordinates_put_the_origin_top_left():
    grid = load_movingai_map(f"{DEV}/room-32-32-4.map")
    with open(f"{DEV}/room-32-32-4.map") as f:
        rows = f.read().splitlines()[4:]
    h = grid.shape[0]
    for y in (0, 5, 31):
        for x in (0, 7, 31):
            assert grid.blocked[h - 1 - y, x] == (rows[y][x] == "@")
    assert movingai_centre(grid, 0, 0) == (0.5, 31.5)


@requires_movingai
def test_a_scen_row_becomes_a_scenario_and_runs(tmp_path):
    scen = nspmr.load_scenario(f"{DEV}/room-32-32-4.map", scen=f"{DEV}/room-32-32-4-even-10.scen",
                               row=3)
    assert scen.name == "room-32-32-4.map#3"
    assert scen.robot.step == 2.0 and scen.sensor_range == 3.0
    for planner in ("nspmr", "bug2"):
        r = nspmr.simulate(scen, planner)
        assert r.reached
        grid = scen.grid
        # independent check: every segment stays off blocked cells (as boxes)
        import shapely
        cells = [shapely.box(c, j, c + 1, j + 1) for j in range(32) for c in range(32)
                 if grid.blocked[j, c]]
        assert not shapely.LineString(r.trajectory).intersects(shapely.union_all(cells))


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


GOOD_MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"


@pytest.mark.parametrize("text, needle", [
    ("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n", "truncated"),
    ("type octile\nheight 3\nwidth 4\n", "truncated"),
    ("type octile\nheight 3\nwidth 5\nmap\n....\n.@@.\n....\n", "width 5"),
    ("type octile\nheight 2\nwidth 4\nmap\n....\n.@@.\n....\n", "height"),
    ("type octile\nheight 3\nwidth 4\nmap\n....\n.#@.\n....\n", "unknown cell character '#'"),
    ("type octile\nheight x\nwidth 4\nmap\n", "height"),
])
def test_bad_map_files(tmp_path, capsys, text, needle):
    path = write(tmp_path, "bad.map", text)
    with pytest.raises(ScenarioError, match=needle):
        load_movingai_map(path)
    code = main(["run", path, "--start", "0,0", "--goal", "3,2"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith(f"error: {path}")


@pytest.mark.parametrize("row, needle", [
    ("0\tm.map\t4\t3\t0\t0\t9\t2\t9.0\n", "outside"),
    ("0\tm.map\t4\t3\t0\t0\t1\t1\t1.4\n", "blocked cell"),
    ("0\tm.map\t4\t3\t0\t0\t3\n", "9 fields"),
])
def test_bad_scen_rows(tmp_path, capsys, row, needle):
    mp = write(tmp_path, "m.map", GOOD_MAP)
    sc = write(tmp_path, "m.scen", "version 1\n" + row)
    code = main(["run", mp, "--scen", sc, "--row", "0"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and sc in err[0] and needle in err[0]


def test_cli_on_a_map_with_start_and_goal(tmp_path, capsys):
    mp = write(tmp_path, "m.map", GOOD_MAP)
    assert main(["run", mp, "--start", "0,1", "--goal", "3,1", "--json"]) == 0
    import json
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "reached"
    assert d["trajectory"][0] == [0.5, 1.5] and d["trajectory"][-1] == [3.5, 1.5]
    assert main(["run", mp]) == 2
    assert "--start" in capsys.readouterr().err


def pgm(path, img):
    h, w = img.shape
    with open(path, "wb") as f:
        f.write(f"P5\n# made by a test\n{w} {h}\n255\n".encode())
        f.write(img.astype(np.uint8).tobytes())


def test_ros_map_server_yaml(tmp_path):
    img = np.full((4, 6), 254, dtype=np.uint8)   # free (white)
    img[0, :] = 0                                # top row occupied (black)
    img[2, 2] = 205                              # unknown grey: blocked on request
    pgm(tmp_path / "floor.pgm", img)
    y = write(tmp_path, "floor.yaml", "image: floor.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\n"
              "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    g = load_ros_map(y, unknown="blocked")
    assert g.resolution == 0.5 and g.origin == (1.0, 2.0)
    assert g.blocked[3].all()                    # image row 0 is the top: grid row 3
    assert g.blocked[1, 2] and g.blocked.sum() == 7
    assert load_ros_map(y).blocked.sum() == 6    # by default unknown is free (nav2's default)
    scen = nspmr.load_scenario(y, start=(1.25, 2.25), goal=(3.75, 2.25))
    r = nspmr.simulate(scen, "nspmr")
    assert r.reached
    neg = write(tmp_path, "neg.yaml", "image: floor.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
                "negate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    assert load_ros_map(neg).blocked[3].sum() == 0   # negated: black is free


@pytest.mark.parametrize("text, needle", [
    ("image: nothere.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
     "occupied_thresh: 0.65\nfree_thresh: 0.196\n", "does not exist"),
    ("resolution: 0.5\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
     "image"),
    ("image: floor.pgm\nresolution: -1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
     "free_thresh: 0.196\n", "resolution"),
])
def test_bad_ros_yaml(tmp_path, text, needle):
    pgm(tmp_path / "floor.pgm", np.full((2, 2), 254, dtype=np.uint8))
    y = write(tmp_path, "map.yaml", text)
    with pytest.raises(ScenarioError, match=needle):
        load_ros_map(y)


def test_plain_png_at_a_resolution(tmp_path):
    import matplotlib.pyplot as plt

    img = np.ones((5, 8))
    img[:, 4] = 0.0
    img[4, 4] = 1.0                                # a gap at the bottom of the wall
    plt.imsave(tmp_path / "wall.png", img, cmap="gray", vmin=0, vmax=1)
    g = load_image_map(str(tmp_path / "wall.png"), 0.25)
    assert g.blocked.shape == (5, 8) and g.blocked[:, 4].sum() == 4 and not g.blocked[0, 4]
    scen = nspmr.load_scenario(str(tmp_path / "wall.png"), resolution=0.25,
                               start=(0.3, 1.1), goal=(1.9, 1.1))
    r = nspmr.simulate(scen, "nspmr")
    assert r.reached
    assert_collision_free_grid(scen, r)
    # the gap is one 0.25 m pixel: narrower than Bug2's two standoffs of 0.3 m.  0.2 answered
    # unreachable here, which was false; since 0.3 the standoff falls to fit the gap
    r = nspmr.simulate(scen, "bug2")
    assert r.status is nspmr.Status.REACHED
    assert any(e.kind == "standoff" for e in r.events)
    assert_collision_free_grid(scen, r)


def assert_collision_free_grid(scen, r):
    import shapely
    g = scen.grid
    res = g.resolution
    cells = [shapely.box(c * res, j * res, (c + 1) * res, (j + 1) * res)
             for j in range(g.shape[0]) for c in range(g.shape[1]) if g.blocked[j, c]]
    assert not shapely.LineString(r.trajectory).intersects(shapely.union_all(cells))


def test_scenario_file_may_name_a_map(tmp_path):
    write(tmp_path, "m.map", GOOD_MAP)
    y = write(tmp_path, "s.yaml", "start: [0.5, 1.5]\ngoal: [3.5, 1.5]\nmap: m.map\n")
    scen = nspmr.load_scenario(y)
    assert scen.grid is not None and scen.bounds == ((0.0, 0.0), (4.0, 3.0))
    assert nspmr.simulate(scen, "nspmr", step=1.0).reached
    bad = write(tmp_path, "b.yaml", "start: [1.5, 1.5]\ngoal: [3.5, 1.5]\nmap: m.map\n")
    with pytest.raises(ScenarioError, match="blocked cell"):
        nspmr.load_scenario(bad)


# -- issue 22: ROS maps as map_server and nav2's costmap read them ---------------------------

def ros_yaml(tmp_path, img, name="m", **keys):
    pgm(tmp_path / f"{name}.pgm", np.asarray(img, dtype=np.uint8))
    text = {"image": f"{name}.pgm", "resolution": 0.5, "origin": "[0.0, 0.0, 0.0]",
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.25, **keys}
    return write(tmp_path, f"{name}.yaml", "".join(f"{k}: {v}\n" for k, v in text.items()))


# grey levels and what each mode makes of them (occ = 1 - v/255; thresholds 0.65, 0.25):
# 0 black occ 1.0; 60 occ 0.765; 128 occ 0.498; 200 occ 0.216; 255 white occ 0.0;
# 100 occ 0.608 (and raw 100)
LEVELS = [[0, 60, 128, 200, 255, 100]]


@pytest.mark.parametrize("mode, negate, expected", [
    ("trinary", 0, [100, 100, -1, 0, 0, -1]),
    ("scale", 0, [100, 100, 62, 0, 0, 89]),    # rint((occ - 0.25) / 0.4 * 100)
    ("raw", 0, [0, 60, -1, -1, -1, 100]),      # round(shade * 255) where 0..100; no negate
    ("trinary", 1, [0, 0, -1, 100, 100, -1]),  # negated: occ = v / 255
    ("raw", 1, [0, 60, -1, -1, -1, 100]),
])
def test_ros_map_modes_give_map_servers_values(mode, negate, expected):
    from nspmr.world.ros_map import occupancy

    shade = np.asarray(LEVELS, dtype=float) / 255.0
    assert occupancy(shade, mode, bool(negate), 0.65, 0.25).tolist() == [expected]


@pytest.mark.parametrize("mode, unknown, blocked", [
    ("trinary", "free", [1, 1, 0, 0, 0, 0]),
    ("trinary", "blocked", [1, 1, 1, 0, 0, 1]),
    ("scale", "free", [1, 1, 0, 0, 0, 0]),     # 1..99 is free (lethal only at 100)
    ("raw", "free", [0, 0, 0, 0, 0, 1]),       # only a raw 100 is lethal
    ("raw", "blocked", [0, 0, 1, 1, 1, 1]),
])
def test_ros_map_mode_and_unknown_choose_the_blocked_cells(tmp_path, mode, unknown, blocked):
    y = ros_yaml(tmp_path, LEVELS * 2, mode=mode)
    g = load_ros_map(y, unknown=unknown)
    assert g.blocked.astype(int).tolist() == [blocked, blocked]


def test_ros_map_scale_mode_reads_a_png_alpha_as_unknown(tmp_path):
    from PIL import Image

    rgba = np.zeros((1, 3, 4), dtype=np.uint8)
    rgba[..., :3] = 255                                  # white: free
    rgba[..., 3] = [255, 128, 255]                      # the middle pixel half transparent
    Image.fromarray(rgba, "RGBA").save(tmp_path / "a.png")
    y = write(tmp_path, "a.yaml", "image: a.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
              "occupied_thresh: 0.65\nfree_thresh: 0.25\nmode: scale\n")
    assert load_ros_map(y, unknown="blocked").blocked.tolist() == [[False, True, False]]
    y2 = write(tmp_path, "b.yaml", "image: a.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
               "occupied_thresh: 0.65\nfree_thresh: 0.25\nmode: trinary\n")
    assert not load_ros_map(y2, unknown="blocked").blocked.any()   # trinary ignores alpha


def test_ros_map_bad_mode_and_unknown(tmp_path):
    y = ros_yaml(tmp_path, [[255, 255]], mode="colour")
    with pytest.raises(ScenarioError, match="mode.*trinary, scale, raw"):
        load_ros_map(y)
    y = ros_yaml(tmp_path, [[255, 255]], name="ok", mode="Trinary")   # map_server lower-cases
    assert not load_ros_map(y).blocked.any()
    with pytest.raises(ScenarioError, match="unknown"):
        load_ros_map(y, unknown="maybe")


def test_a_rotated_ros_map_rotates_the_world(tmp_path):
    from nspmr.world.ros_map import from_map_frame, to_map_frame

    img = np.full((4, 6), 255)
    img[:, 3] = 0                                      # a wall down the middle column
    img[0, 3] = 255                                    # with a gap at the top
    y = ros_yaml(tmp_path, img, origin="[2.0, 1.0, 0.5235987755982988]")   # yaw 30 deg
    g = load_ros_map(y)
    assert g.yaw == pytest.approx(math.pi / 6) and g.origin == (2.0, 1.0)
    assert g.blocked[:3, 3].all() and not g.blocked[3, 3]   # the grid itself is not resampled
    p = (3.0, 4.0)
    q = from_map_frame(g, p)
    assert to_map_frame(g, q) == pytest.approx(p)
    # a point one cell along the image's x axis in the map frame is one cell along x here
    along = (2.0 + 0.5 * math.cos(math.pi / 6), 1.0 + 0.5 * math.sin(math.pi / 6))
    assert from_map_frame(g, along) == pytest.approx((2.5, 1.0))
    r = nspmr.simulate(nspmr.load_scenario(y, start=(2.25, 1.25), goal=(4.75, 1.25)), "nspmr")
    assert r.reached                                   # around the wall, in the rotated frame


def test_ros_map_defaults_suit_a_mobile_robot(tmp_path):
    from nspmr.api import ROS_SENSOR_RANGE, ROS_SPEED

    y = ros_yaml(tmp_path, np.full((8, 8), 255))
    s = nspmr.load_scenario(y, start=(0.25, 0.25), goal=(3.75, 3.75))
    assert (s.sensor_range, s.robot.speed) == (ROS_SENSOR_RANGE, ROS_SPEED) == (3.5, 0.22)
    assert s.robot.step == 1.0                         # still two cells
    r = nspmr.simulate(s, "nspmr")
    assert r.travel_time_s == pytest.approx(r.path_length / 0.22)
    mp = write(tmp_path, "w.map", "type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    assert nspmr.load_scenario(mp, start=(0, 0), goal=(1, 1)).sensor_range == 3.0   # unchanged


def test_unknown_from_the_command_line_and_a_scenario_yaml(tmp_path, capsys):
    from nspmr.cli import main

    img = np.full((3, 6), 255)
    img[:, 3] = 150                                    # an unknown band (occ 0.41) across the map
    y = ros_yaml(tmp_path, img)
    args = ["run", str(y), "--start", "0.25,0.75", "--goal", "2.75,0.75", "--json"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "reached"
    assert main(args + ["--unknown", "blocked"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "unreachable"
    assert main(args + ["--unknown", "maybe"]) == 2
    assert "--unknown" in capsys.readouterr().err
    scen = write(tmp_path, "s.yaml", f"name: s\nstart: [0.25, 0.75]\ngoal: [2.75, 0.75]\n"
                 f"map: {{file: {y}, unknown: blocked}}\n")
    s = nspmr.load_scenario(scen)
    assert s.grid.blocked[:, 3].all() and s.to_dict()["map"]["unknown"] == "blocked"
    bad = write(tmp_path, "t.yaml", f"name: t\nstart: [0.25, 0.75]\ngoal: [2.75, 0.75]\n"
                f"map: {{file: {y}, unknown: sometimes}}\n")
    with pytest.raises(ScenarioError, match="map.unknown"):
        nspmr.load_scenario(bad)
    mp = write(tmp_path, "w.map", "type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    with pytest.raises(ScenarioError, match="ROS map"):
        nspmr.load_scenario(mp, start=(0, 0), goal=(1, 1), unknown="free")
