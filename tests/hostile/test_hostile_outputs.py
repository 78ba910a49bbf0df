"""Issue 20, class 7: output failures end with one ``error:`` line and leave no half-written file.

A full disk is simulated where the bytes are written (matplotlib's ``savefig``, Pillow's
``save``, the CSV writer): each writes part of its file and then fails with ``ENOSPC``.
The target must then hold what it held before (or not exist), no temporary file may be
left beside it, and the command must end with exit 2 and one line naming the flag.
Standard output that is full (``/dev/full``) or closed ends with exit 1 and one line.
"""

import errno
import os
import subprocess
import sys
import tempfile

import pytest
from hostile_cases import scenario_yaml

from nspmr.cli import main

FULL = OSError(errno.ENOSPC, "No space left on device")


def _fill(path, *args, **kwargs):
    """A writer on a disk that fills up: some bytes, then ENOSPC."""
    with open(path if isinstance(path, (str, os.PathLike)) else path.name, "wb") as f:
        f.write(b"\x89PNG half a file")
    raise FULL


@pytest.fixture
def world(in_tmp):
    (in_tmp / "w.yaml").write_text(scenario_yaml("w"), encoding="utf-8")
    return in_tmp


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    d = tmp_path_factory.mktemp("outputs")
    (d / "w.yaml").write_text(scenario_yaml("w"), encoding="utf-8")
    assert main(["bench", "--scenario", str(d / "w.yaml"), "-p", "bug2", "--db",
                 str(d / "r.sqlite"), "--workers", "1", "--no-progress"]) == 0
    return d / "r.sqlite"


def _left_alone(folder, name, before):
    """``name`` holds ``before`` (None: absent) and no temporary file is left in ``folder``."""
    path = os.path.join(folder, name)
    if before is None:
        assert not os.path.exists(path)
    else:
        with open(path, "rb") as f:
            assert f.read() == before
    stray = [f for f in os.listdir(folder) if f.startswith(".") and ".part" in f]
    assert not stray, stray


@pytest.mark.parametrize("argv, target", [
    (["run", "w.yaml", "-p", "bug2", "--plot", "p.png"], "p.png"),
    (["compare", "w.yaml", "-p", "bug2,nspmr", "--plot", "p.png"], "p.png"),
])
@pytest.mark.parametrize("existing", [None, b"the plot of yesterday"])
def test_disk_full_during_plot(world, refused, monkeypatch, argv, target, existing):
    from matplotlib.figure import Figure

    if existing is not None:
        (world / target).write_bytes(existing)
    monkeypatch.setattr(Figure, "savefig", lambda self, path, **kw: _fill(path))
    refused(argv, target, "--plot", "No space left on device")
    _left_alone(world, target, existing)


def test_disk_full_during_animate(world, refused, monkeypatch):
    from PIL import Image

    (world / "a.gif").write_bytes(b"GIF89a old")
    monkeypatch.setattr(Image.Image, "save", lambda self, path, *a, **kw: _fill(path))
    refused(["run", "w.yaml", "-p", "bug2", "--animate", "a.gif", "--frames", "3"],
            "a.gif", "--animate", "No space left on device")
    _left_alone(world, "a.gif", b"GIF89a old")


def test_disk_full_during_report_out_html_and_csv(db, in_tmp, refused, monkeypatch):
    import csv

    from matplotlib.figure import Figure

    os.mkdir("out")
    (in_tmp / "out" / "lengths.png").write_bytes(b"old figure")
    with monkeypatch.context() as m:
        m.setattr(Figure, "savefig", lambda self, path, **kw: _fill(path))
        refused(["report", str(db), "--out", "out"], "--out", "No space left on device")
        _left_alone(in_tmp / "out", "lengths.png", b"old figure")
        refused(["report", str(db), "--html", "h"], "--html", "No space left on device")
        _left_alone(in_tmp / "h", "index.html", None)

    class Full:
        def __init__(self, f, *a, **kw):
            self.f = f

        def writerow(self, row):
            self.f.write("map,row\n")

        def writerows(self, rows):
            raise FULL
    (in_tmp / "r.csv").write_text("old,csv\n")
    monkeypatch.setattr(csv, "writer", Full)
    refused(["report", str(db), "--csv", "r.csv"], "r.csv", "--csv", "No space left on device")
    _left_alone(in_tmp, "r.csv", b"old,csv\n")


def _unwritable_folder(tmp_path):
    """A folder no file can be created in, even by root (sysfs), else a chmod 555 one."""
    for d in ("/sys", "/proc"):
        try:
            fd, p = tempfile.mkstemp(dir=d)
        except OSError:
            return d
        os.close(fd)
        os.unlink(p)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    return str(ro)


@pytest.mark.parametrize("flag, argv", [
    ("--plot", ["run", "w.yaml", "-p", "bug2", "--plot", "{d}/p.png"]),
    ("--animate", ["run", "w.yaml", "-p", "bug2", "--animate", "{d}/a.gif"]),
    ("--export", ["scenario", "w.yaml", "--export", "{d}/e.yaml"]),
])
def test_a_read_only_folder_is_refused_before_any_work(world, refused, flag, argv):
    d = _unwritable_folder(world)
    refused([a.format(d=d) for a in argv], flag, "cannot create a file", seconds=20)


def test_report_out_into_a_read_only_folder(db, in_tmp, refused):
    d = _unwritable_folder(in_tmp)
    refused(["report", str(db), "--out", f"{d}/nspmr-report"], "--out", "cannot create")
    refused(["report", str(db), "--csv", f"{d}/r.csv"], "--csv", "cannot create a file")


@pytest.mark.parametrize("flag, argv", [
    ("--plot", ["run", "w.yaml", "-p", "bug2", "--plot", "{link}"]),
    ("--animate", ["run", "w.yaml", "-p", "bug2", "--animate", "{link}"]),
    ("--export", ["scenario", "w.yaml", "--export", "{link}"]),
])
@pytest.mark.parametrize("kind", ["loop", "dangling"])
def test_broken_links_are_refused(world, refused, flag, argv, kind):
    ext = ".gif" if flag == "--animate" else ".yaml" if flag == "--export" else ".png"
    link = f"l{ext}"
    if kind == "loop":
        os.symlink(f"m{ext}", link)
        os.symlink(link, f"m{ext}")
        needle = "symbolic link loop"
    else:
        os.symlink(f"nowhere/x{ext}", link)
        needle = "dangling symbolic link"
    refused([a.format(link=link) for a in argv], link, flag, needle, seconds=20)
    assert os.path.islink(link)


def test_a_link_to_a_file_is_written_through(world, capsys):
    (world / "real.png").write_bytes(b"old")
    os.symlink("real.png", "l.png")
    assert main(["run", "w.yaml", "-p", "bug2", "--plot", "l.png"]) == 0
    assert os.path.islink("l.png") and (world / "real.png").read_bytes()[:4] == b"\x89PNG"


def _nspmr(args, **kw):
    return subprocess.run([sys.executable, "-m", "nspmr", *args], capture_output=True,
                          text=True, timeout=120, **kw)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("args", [["run", "paper-1", "-p", "bug2", "--json"],
                                  ["list"], ["optimal", "paper-1"]])
def test_a_full_stdout_is_one_line_and_exit_1(args):
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "nspmr", *args], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=120)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 1, p.stderr
    assert lines == ["error: cannot write to stdout: No space left on device"], p.stderr


def test_a_closed_stdout_is_one_line_and_exit_1():
    p = subprocess.run(f"exec {sys.executable} -m nspmr list >&-", shell=True,
                       stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 1, p.stderr
    assert p.stderr.strip().splitlines() == ["error: stdout is closed"], p.stderr
