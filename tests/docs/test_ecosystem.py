"""What a newcomer meets first: CLI output lines, plot legends and framing, repr, licence, citation."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest
import yaml

import nspmr
from nspmr.cli import main
from nspmr.evaluation.optimum import shortest_path
from nspmr.viz.plots import frame, plot_runs

ROOT = pathlib.Path(__file__).resolve().parents[2]


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_run_prints_the_optimum_and_the_ratio_and_what_it_wrote(tmp_path, capsys):
    png = tmp_path / "run.png"
    code, out, err = run(["run", "paper-1", "--plot", str(png)], capsys)
    assert code == 0 and png.stat().st_size > 10_000
    assert err.strip() == f"wrote {png}"
    opt = shortest_path(nspmr.load_scenario("paper-1")).length
    r = nspmr.simulate("paper-1")
    assert (f"optimum       {opt:.3f} m (visibility graph, zero clearance), this path "
            f"{r.path_length / opt:.3f} x") in out
    code, out, err = run(["run", "paper-1", "--json"], capsys)
    assert json.loads(out)["optimal_length"] == pytest.approx(opt)
    code, out, err = run(["run", "walled-goal", "-p", "bug2", "--max-steps", "50"], capsys)
    assert "optimum       none: the goal cannot be reached" in out


def test_compare_says_what_it_wrote(tmp_path, capsys):
    png = tmp_path / "cmp.png"
    code, out, err = run(["compare", "paper-1", "-p", "nspmr,bug2", "--plot", str(png)], capsys)
    assert code == 0 and err.strip() == f"wrote {png}" and png.is_file()


def test_optimal_prints_one_waypoint_a_line(capsys):
    code, out, _ = run(["optimal", "paper-1"], capsys)
    lines = out.splitlines()
    sp = shortest_path(nspmr.load_scenario("paper-1"))
    assert lines[0] == f"paper-1: {sp.length:.4f} m (visibility graph, zero clearance), " \
                       f"{len(sp.points)} waypoints:"
    got = [tuple(float(v) for v in line.split()) for line in lines[1:]]
    assert got == [pytest.approx(p) for p in sp.points]


def test_legend_names_start_and_goal_and_events_are_in_run_colours():
    scen = nspmr.load_scenario("paper-1")
    runs = [nspmr.simulate(scen, "bug1"), nspmr.simulate(scen, "bug2")]
    fig = plot_runs(scen, runs)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]   # its own axes
    assert labels[:2] == ["start (O)", "goal (S)"]
    assert "hit point (in the run's colour)" in labels
    # the runs come before the event kinds in the legend
    assert labels.index(f"bug2: {runs[1].path_length:.2f} m") < labels.index(
        "hit point (in the run's colour)")


def test_a_small_arena_in_a_large_unknown_image_is_framed_on_the_arena(tmp_path):
    from PIL import Image

    img = np.full((400, 400), 128, dtype=np.uint8)        # unknown: p = 0.5, between thresholds
    img[180:220, 100:160] = 254                            # a 60 x 40 cell free arena
    img[195:205, 128:132] = 0                              # a pillar
    Image.fromarray(img).save(tmp_path / "arena.pgm")
    (tmp_path / "arena.yaml").write_text(
        "image: arena.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    scen = nspmr.load_scenario(str(tmp_path / "arena.yaml"), start=(5.5, 10.0), goal=(7.5, 10.0))
    x0, y0, x1, y1 = frame(scen)
    # the arena spans x 5..8 m, y 9..11 m; the image is 20 m square
    assert 4.7 < x0 < 5.0 and 8.0 < x1 < 8.3 and 8.7 < y0 < 9.0 and 11.0 < y1 < 11.3
    r = nspmr.simulate(scen, "bug2")
    ax = plot_runs(scen, [r]).axes[0]
    assert ax.get_xlim() == pytest.approx(frame(scen, [r])[::2])


def test_repr_is_short_and_html_is_a_table():
    r = nspmr.simulate("paper-1", "bug2")
    text = repr(r)
    assert len(text) < 250 and "status=reached" in text and f"{len(r.trajectory)} trajectory" in text
    html = r._repr_html_()
    assert html.startswith("<table>") and "reached" in html and len(html) < 2000


def test_licence_and_citation():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "the nspmr developers" in text
    toml = (ROOT / "pyproject.toml").read_text()
    assert 'license = "MIT"' in toml
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "MIT"
    paper = cff["references"][0]
    assert paper["title"] == "Path planning and Obstacle avoidance approaches for Mobile robot"
    assert [(a["given-names"], a["family-names"]) for a in paper["authors"]] == [
        ("Hoc Thai", "Nguyen"), ("Hai Xuan", "Le")]
