"""``nspmr report DB --html DIR``: a self-contained page, checked in headless Chromium."""

import json
import math
import re
import sqlite3

import numpy as np
import pytest

import browser
from helpers import write_ros_map
from nspmr.cli import main
from nspmr.evaluation import html
from nspmr.evaluation import trajectories as tr


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A database of polygon, moving-obstacle and ROS-map runs (one with a radius, one
    without a stored path), and its HTML report."""
    folder = tmp_path_factory.mktemp("html")
    ros = write_ros_map(str(folder))
    scen = folder / "burger.yaml"
    scen.write_text(f"name: burger-room\nmap: {ros}\nstart: [0.4, 1.5]\ngoal: [3.6, 1.4]\n"
                    "robot: {step: 0.1, radius: 0.105}\nsensor: {range: 0.15}\n")
    # no obstacle and no bounds: no clearance (a missing value in the runs table)
    open_world = folder / "open.yaml"
    open_world.write_text("name: open\nstart: [0, 0]\ngoal: [3, 1]\nobstacles: []\n")
    db = str(folder / "b.sqlite")
    common = ["--db", db, "--workers", "2", "--no-progress"]
    assert main(["bench", "--scenario", "paper-1", "--scenario", str(scen), "--suite",
                 "dynamic:1:3", "--scenario", str(open_world), "--planners", "nspmr,bug2",
                 *common]) == 0
    assert main(["bench", "--scenario", "paper-1", "--planners", "pointbug", "--extend",
                 "--no-trajectories", *common]) == 0
    # the same world with a robot body, in another experiment: its geometry is stored once
    assert main(["bench", "--scenario", "paper-1", "--planners", "tangentbug", "--radius",
                 "0.2", "--name", "body", *common]) == 0
    out = folder / "site"
    assert main(["report", db, "--html", str(out)]) == 0
    return db, out / "index.html"


def runs_in(db):
    with sqlite3.connect(db) as c:
        return c.execute("SELECT r.id, r.map, c.planner, r.status FROM runs r JOIN "
                         "planner_configs c ON c.id = r.config_id ORDER BY r.id").fetchall()


def embedded(page: str) -> dict:
    m = re.search(r'<script id="nspmr-data" type="application/json">(.*?)</script>', page, re.S)
    return json.loads(m.group(1))


def test_the_page_is_self_contained(report):
    db, index = report
    page = index.read_text(encoding="utf-8")
    # nothing is fetched: no external src/href, no CSS url() or @import, no fetch()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert not re.search(r"url\(\s*['\"]?(https?:)?//|@import|fetch\(", page)
    assert "| paper-1 |" not in page                      # tables are HTML, not markdown
    assert "<td style='text-align:left'>paper-1</td>" in page
    assert page.count("data:image/png;base64,") >= 2      # lengths and success figures
    data = embedded(page)
    assert sorted(r["id"] for r in data["runs"]) == [i for i, *_ in runs_in(db)]
    with sqlite3.connect(db) as conn:
        for r in data["runs"]:
            if r["planner"] == "pointbug":
                assert r["xy"] is None and r["world"] is None     # --no-trajectories
                continue
            stored = tr.read(conn, r["id"], db)["xy"]
            page = html.read_page_path(r)
            # the page's vertices: the stored ones rounded to 0.1 mm, as its script computes
            assert r["q"] == html.PATH_QUANTUM
            assert np.array_equal(page, np.round(stored / r["q"]) * r["q"])
            assert np.abs(page - stored).max() <= r["q"] / 2 + 1e-12
            # and the path metrics of the run, as stored
            row = conn.execute("SELECT clearance_min_m, sharp_turns, travel_time_s FROM runs "
                               "WHERE id = ?", (r["id"],)).fetchone()
            assert (r["clear_min"], r["sharp"], r["travel"]) == row
    radius = {r["radius"] for r in data["runs"] if r["map"] == "burger-room"}
    assert radius == {0.105}
    assert len(data["grids"]) == 1                         # the ROS map's image, once
    # each world's geometry once: paper-1 (with and without a body), the ROS room, the
    # dynamic world, the open one; the grown paper-1 for the body once
    assert len(data["worlds"]) == 4
    (paper,) = {r["world"] for r in data["runs"] if r["map"] == "paper-1" and r["xy"]}
    assert list(data["grown"]) == [f"{paper}:0.2"]


def test_bad_html_dir(report, tmp_path, capsys):
    db, _ = report
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["report", db, "--html", str(blocker)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--html" in err[0] and "not a directory" in err[0]


@pytest.mark.skipif(browser.missing() is not None, reason=browser.missing() or "")
def test_the_page_in_headless_chromium(report, tmp_path):
    from PIL import Image

    db, index = report
    runs = runs_in(db)
    b = browser.Browser()
    try:
        b.get(index.as_uri())
        b.run("return window.nspmrReady")
        # nothing was fetched, and nothing went wrong
        assert b.run("return performance.getEntriesByType('resource').map(e => e.name)") == []
        errors = [e for e in b.console() if e.get("level") in ("SEVERE", "ERROR")]
        assert errors == []

        def visible():
            return b.run("return [...document.querySelectorAll('#runs tbody tr')]"
                         ".filter(t => t.style.display !== 'none').map(t => +t.dataset.runId)")

        def choose(select, value):
            b.run("const s = document.getElementById(arguments[0]); s.value = arguments[1];"
                  "s.dispatchEvent(new Event('change'));", select, value)

        assert sorted(visible()) == [i for i, *_ in runs]
        choose("f-map", "paper-1")
        assert sorted(visible()) == [i for i, m, *_ in runs if m == "paper-1"]
        choose("f-planner", "bug2")
        assert visible() == [i for i, m, p, _ in runs if m == "paper-1" and p == "bug2"]
        choose("f-map", "")
        choose("f-planner", "")
        choose("f-status", "reached")
        assert sorted(visible()) == [i for i, *_, s in runs if s == "reached"]
        choose("f-status", "")

        # sort: a click on a heading orders the runs by it, missing values last, ties by
        # id; a second click reverses it
        with sqlite3.connect(db) as conn:
            column = {k: dict(conn.execute(f"SELECT id, {k} FROM runs"))
                      for k in ("path_length", "clearance_min_m")}
        for key, col in (("length", "path_length"), ("clear_min", "clearance_min_m")):
            values = column[col]
            have = [i for i in values if values[i] is not None]
            missing = sorted(i for i in values if values[i] is None)
            b.click(f"#runs thead th[data-key='{key}']")
            assert visible() == sorted(have, key=lambda i: (values[i], i)) + missing
            assert b.run("return document.querySelector(`#runs thead th[data-key='${arguments[0]}']`)"
                         ".className", key) == "sorted-asc"
            b.click(f"#runs thead th[data-key='{key}']")
            assert visible() == sorted(have, key=lambda i: (-values[i], i)) + missing
        assert [labels for labels in missing] == [i for i, m, *_ in runs if m == "open"]

        # click a run: the canvas draws its stored path, vertex for vertex
        target = next(i for i, m, p, _ in runs if m == "burger-room" and p == "bug2")
        b.run("document.getElementById('explorer').scrollIntoView()")
        b.click(f"#runs tbody tr[data-run-id='{target}']")
        b.run("return new Promise(r => { const c = document.getElementById('view');"
              " const t = () => c.dataset.runId == arguments[0] && c.dataset.drawn ? r() :"
              " setTimeout(t, 20); t(); })", target)
        drawn = json.loads(b.run("return document.getElementById('view').dataset.vertices"))
        with sqlite3.connect(db) as conn:
            stored = tr.read(conn, target, db)["xy"]
        q = html.PATH_QUANTUM
        assert np.array_equal(np.asarray(drawn), np.round(stored / q) * q)
        ink = b.run("const c = document.getElementById('view');"
                    "const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
                    "let n = 0, blue = 0; for (let i = 0; i < d.length; i += 4) {"
                    " if (d[i] < 250 || d[i+1] < 250 || d[i+2] < 250) n++;"
                    " if (d[i] < 90 && d[i+1] > 90 && d[i+2] > 150) blue++; } return [n, blue];")
        assert ink[0] > 5000 and ink[1] > 50          # the map and the path are on the canvas
        shot = tmp_path / "report.png"
        b.screenshot(str(shot))
        img = np.asarray(Image.open(shot).convert("RGB"))
        assert img.shape[0] > 500 and img.shape[1] > 800
        assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 50   # not blank
        # axes and a scale bar: round steps in metres
        tick, bar = b.run("const c = document.getElementById('view');"
                          "return [+c.dataset.tick, +c.dataset.scaleBar]")
        assert tick > 0 and bar > 0
        assert round(bar / 10 ** math.floor(math.log10(bar)), 6) in (1, 2, 2.5, 5)

        # overlay: every run of paper-1's task on one canvas, each in its colour, in the legend
        first = next(i for i, m, p, _ in runs if m == "paper-1" and p == "bug2")
        b.click(f"#runs tbody tr[data-run-id='{first}']")
        b.click("#overlay-task")
        b.run("return new Promise(r => { const c = document.getElementById('view');"
              " const t = () => JSON.parse(c.dataset.overlay).length > 1 ? r() :"
              " setTimeout(t, 20); t(); })")
        overlay = json.loads(b.run("return document.getElementById('view').dataset.overlay"))
        with sqlite3.connect(db) as conn:
            with_path = {i for (i,) in conn.execute("SELECT run_id FROM trajectories")}
        task = {i for i, m, *_ in runs if m == "paper-1" and i in with_path}
        assert overlay[0] == first and set(overlay) == task and len(task) == 3
        legend = b.run("return [...document.querySelectorAll('#legend li')]"
                       ".map(li => li.textContent)")
        assert legend[:2] == ["start", "goal"]
        labels = {i: p for i, _, p, _ in runs}
        assert [entry.split(":")[0] for entry in legend[2:]] == [
            f"run {i} {labels[i]}" + (" r=0.2" if labels[i] == "tangentbug" else "")
            for i in overlay]
        colours = json.loads(b.run("return document.getElementById('view').dataset.colors"))
        counts = b.run("const c = document.getElementById('view');"
                       "const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
                       "return arguments[0].map(h => { const v = [1, 3, 5].map(k =>"
                       " parseInt(h.substr(k, 2), 16)); let n = 0;"
                       " for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - v[0]) < 40 &&"
                       " Math.abs(d[i+1] - v[1]) < 40 && Math.abs(d[i+2] - v[2]) < 40) n++;"
                       " return n; })", colours)
        assert len(set(colours)) == 3 and min(counts) > 100, counts   # every path is drawn
        b.screenshot(str(tmp_path / "overlay.png"))
        b.click("#overlay-clear")
        b.run("return new Promise(r => { const c = document.getElementById('view');"
              " const t = () => JSON.parse(c.dataset.overlay).length == 1 ? r() :"
              " setTimeout(t, 20); t(); })")

        # a run without a stored path says so
        none = next(i for i, m, p, _ in runs if p == "pointbug")
        b.click(f"#runs tbody tr[data-run-id='{none}']")
        assert "no stored path" in b.run("return document.getElementById('view-info')"
                                         ".textContent")
        assert [e for e in b.console() if e.get("level") in ("SEVERE", "ERROR")] == []
    finally:
        b.close()
