"""Issue 20, class 5: reports that cannot be injected, and report figures of bounded size.

Seeded hostile names (formula starts, pipes, line breaks, U+2028/2029, tags, mathtext) as
scenario names and as the experiment's ``--name`` go through ``bench`` into every report:
CSV cells are neutralised by OWASP's rule, Markdown and HTML table rows keep their cells,
and the names are drawn as plain text in ``run --plot``, ``report --out``, ``--html`` and
``--animate``.
"""

import csv
import html.parser
import io
import os
import re

import pytest
from hostile_cases import HOSTILE, hostile_names, scenario_yaml
from hypothesis import given
from hypothesis import strategies as st

from nspmr.cli import main

#: OWASP's formula starts, and the line breaks of str.splitlines (as nspmr.core.cells has them)
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
LINE_BREAKS = "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"

NAMES = hostile_names(seed=20, n=10)
EXPERIMENT = '=HYPERLINK("http://x","y")'


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """A bench database of bug2 on ten small worlds with hostile names."""
    d = tmp_path_factory.mktemp("reports")
    argv = ["bench", "-p", "bug2", "--db", str(d / "r.sqlite"), "--workers", "1",
            "--no-progress", "--name", EXPERIMENT]
    for i, name in enumerate(NAMES):
        (d / f"s{i}.yaml").write_text(scenario_yaml(name), encoding="utf-8")
        argv += ["--scenario", str(d / f"s{i}.yaml")]
    assert main(argv) == 0
    return d / "r.sqlite"


def _one_line(name: str) -> str:
    """A name as a table shows it: line breaks made spaces, the ends trimmed."""
    return re.sub(f"[{re.escape(LINE_BREAKS)}]", " ", name).strip()


def test_csv_cells_are_neutralised(db, tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert main(["report", str(db), "--csv", str(out)]) == 0
    rows = list(csv.reader(io.StringIO(out.read_text(encoding="utf-8"), newline="")))
    head, body = rows[0], rows[1:]
    assert len(body) == len(NAMES)
    maps = []
    for row in body:
        assert len(row) == len(head)
        for cell in row:
            assert not cell.startswith(FORMULA_START), row  # no cell a spreadsheet evaluates
        maps.append(row[head.index("map")])
        assert row[head.index("experiment")] == "'" + EXPERIMENT
    # the names are all there, a formula start behind one quote, nothing else changed
    want = sorted(("'" + n) if n.startswith(FORMULA_START) else n for n in NAMES)
    assert sorted(maps) == want


def _md_rows(text: str) -> list[list[str]]:
    from nspmr.core.cells import md_split

    return [md_split(ln) for ln in text.splitlines() if ln.startswith("|")]


def test_markdown_rows_keep_their_cells(db, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["report", str(db), "--out", str(out)]) == 0
    text = (out / "report.md").read_text(encoding="utf-8")
    rows = _md_rows(text)
    assert len(rows) == 2 + len(NAMES) + 1                 # head, rule, maps, pooled
    assert len({len(r) for r in rows}) == 1, rows          # no row has a cell more or less
    maps = [r[0] for r in rows[2:-1]]
    assert sorted(maps) == sorted(_one_line(n) for n in NAMES)
    assert all(r[1] == "bug2" for r in rows[2:])
    for line in text.splitlines():                         # no raw tag in the Markdown
        assert re.search(r"(?<!\\)<img", line) is None, line
    capsys.readouterr()
    assert main(["report", str(db), "--pivot"]) == 0
    pivot = _md_rows(capsys.readouterr().out)
    assert len({len(r) for r in pivot}) == 1 and len(pivot) == 2 + len(NAMES) + 1


class _Tables(html.parser.HTMLParser):
    """The cells of each row of each ``table.stats`` of a page."""

    def __init__(self):
        super().__init__()
        self.tables, self._in, self._cell = [], False, None

    def handle_starttag(self, tag, attrs):
        if tag == "table" and ("class", "stats") in attrs:
            self._in = True
            self.tables.append([])
        elif self._in and tag == "tr":
            self.tables[-1].append([])
        elif self._in and tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag == "table":
            self._in = False
        elif self._in and tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell))
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def test_html_tables_keep_their_cells(db, tmp_path, capsys):
    out = tmp_path / "h"
    assert main(["report", str(db), "--html", str(out)]) == 0
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "<img src=x" not in page                        # the tag is escaped
    p = _Tables()
    p.feed(page)
    assert p.tables, "no stats table"
    for rows in p.tables:
        assert len({len(r) for r in rows}) == 1, rows      # every row as wide as the head
    maps = sorted(r[0] for r in p.tables[0][1:-1])
    assert maps == sorted(_one_line(n) for n in NAMES)


MATHTEXT = ["a$\\foo$b", "$x^$", "\\$$\\alpha$", "$$", "a$b"]


def test_mathtext_names_are_drawn_as_text(in_tmp, capsys):
    """Every name in ``run --plot`` (the legend and the title); the campaign's example
    through ``--animate``, ``bench`` and ``report --out``/``--html``."""
    for i, name in enumerate(MATHTEXT):
        (in_tmp / f"m{i}.yaml").write_text(scenario_yaml(name), encoding="utf-8")
        assert main(["run", f"m{i}.yaml", "-p", "bug2", "--plot", f"m{i}.png"]) == 0, \
            capsys.readouterr().err
        assert os.path.getsize(f"m{i}.png") > 0
    assert main(["run", "m0.yaml", "-p", "bug2", "--animate", "m.gif", "--frames", "3"]) == 0
    assert main(["bench", "--scenario", "m0.yaml", "--scenario", "m1.yaml", "-p", "bug2",
                 "--db", "m.sqlite", "--workers", "1", "--no-progress",
                 "--name", MATHTEXT[2]]) == 0
    assert main(["report", "m.sqlite", "--out", "out", "--html", "h"]) == 0, \
        capsys.readouterr().err
    for f in ("m.gif", "out/lengths.png", "h/index.html"):
        assert os.path.getsize(f) > 0


@given(st.text(alphabet=st.sampled_from(HOSTILE + list("ab\\ ")), max_size=12))
def test_plain_text_never_starts_mathtext(text):
    """Whatever the text, matplotlib reads plain(text) as no mathtext, and draws it."""
    from matplotlib.text import Text

    from nspmr.core.cells import plain

    shown, ismath = Text()._preprocess_math(plain(text))
    assert ismath is False
    assert shown == re.sub(r"[\x00-\x1f\u2028\u2029]", " ", text)


@given(st.lists(st.text(alphabet=st.sampled_from(HOSTILE + list("ab\\ ")), max_size=8),
                min_size=1, max_size=5))
def test_markdown_cells_round_trip(cells):
    from nspmr.core.cells import LINE_BREAKS as breaks
    from nspmr.core.cells import md_cell, md_split

    assert breaks == LINE_BREAKS
    row = "| " + " | ".join(md_cell(c) for c in cells) + " |"
    assert len(row.splitlines()) == 1
    got = md_split(row)
    want = [_one_line(c) for c in cells]
    # a trailing empty cell is dropped by the reader, as Markdown does
    while want and not want[-1]:
        want.pop()
    assert got[:len(want)] == want


def test_report_figures_are_bounded(tmp_path):
    """1,000 maps: the pooled panel and an evenly spaced sample, in a figure of bounded size."""
    import random

    from PIL import Image

    from nspmr.evaluation import report as rp

    rng = random.Random(7)
    groups = [rp.Group(c, c, f"map-{i:04d}", statuses={"reached": 2, "collision": 1},
                       ratios=[1 + rng.random(), 1 + rng.random()], per_step=[1e-4])
              for i in range(1000) for c in ("bug2", "nspmr")]
    maps, drawn, note = rp.panel_maps(groups)
    assert len(maps) == rp.MAX_PANELS and maps[0] == rp.ALL_MAPS and "1,000 maps" in note
    assert len(set(maps)) == len(maps) and maps[1] == "map-0000"
    small = [g for g in groups if g.map < "map-0030"]      # 30 maps: sampled too, quickly
    paths = rp.plots(small, str(tmp_path))
    cols = rp.PANEL_COLUMNS
    for p in paths:
        w, h = Image.open(p).size
        assert w <= (4.5 * cols + 1) * 100 and h <= 4.5 * 2 * 100, (p, w, h)
