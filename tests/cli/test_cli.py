"""The command line: outputs, and every kind of bad input (exit 2, one line, no traceback)."""

import json
import os
import re
import subprocess
import sys

import pytest

from helpers import BOX_YAML  # noqa: E402
from nspmr.cli import main

GOOD = BOX_YAML


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, text, name="scen.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_run_json_has_the_contract_fields(capsys):
    code, out, err = run(["run", "paper-1", "--planner", "nspmr", "--json"], capsys)
    assert code == 0 and err == ""
    d = json.loads(out)
    for key in ("scenario", "planner", "status", "path_length", "travel_time_s", "steps",
                "planning_time_s", "trajectory", "sensor"):
        assert key in d
    assert d["status"] == "reached" and d["scenario"] == "paper-1"
    assert 36.32 <= d["path_length"] <= 40.5
    assert d["travel_time_s"] == pytest.approx(d["path_length"] / 10.0)
    assert d["sensor"] == {"rays": 8, "range": 1.0}
    assert d["trajectory"][0] == [0.0, 0.0] and d["trajectory"][-1] == [25.0, 25.0]
    assert d["steps"] == len(d["trajectory"]) - 1


def test_run_text_and_plot(tmp_path, capsys):
    png = tmp_path / "run.png"
    code, out, err = run(["run", write(tmp_path, GOOD), "-p", "bug2", "--plot", str(png)], capsys)
    assert code == 0
    assert "bug2 on box: reached" in out
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"


def test_compare_prints_a_table_and_json(tmp_path, capsys):
    png = tmp_path / "cmp.png"
    code, out, err = run(["compare", "paper-1", "--planners", "nspmr,bug1,bug2",
                          "--plot", str(png)], capsys)
    assert code == 0
    assert "shortest path 36.32 m" in out
    assert all(name in out for name in ("nspmr", "bug1", "bug2"))
    assert png.exists()
    code, out, err = run(["compare", "paper-1", "--planners", "nspmr,bug2", "--json"], capsys)
    rows = json.loads(out)
    assert [r["planner"] for r in rows] == ["nspmr", "bug2"]
    assert all(r["optimal_length"] == pytest.approx(36.318, abs=1e-3) for r in rows)


def test_list_and_optimal(capsys):
    code, out, _ = run(["list"], capsys)
    assert code == 0 and "nspmr" in out and "paper-1" in out and "walled-goal" in out
    code, out, _ = run(["optimal", "paper-1", "--json"], capsys)
    d = json.loads(out)
    assert d["length"] == pytest.approx(36.32, abs=0.01)
    code, out, _ = run(["optimal", "walled-goal"], capsys)
    assert "cannot be reached" in out


def test_options_reach_the_planner(capsys):
    code, out, _ = run(["run", "paper-1", "-p", "bug2", "-o", "standoff=0.5", "--json"], capsys)
    assert json.loads(out)["planner_options"]["standoff"] == 0.5
    code, out, _ = run(["run", "u-cup", "-p", "nspmr", "-o", "rule_ii=false", "-o",
                        "rule_iii=false", "--max-steps", "300", "--json"], capsys)
    assert json.loads(out)["status"] in ("step_limit", "unreachable")


def test_overrides_are_recorded(capsys):
    code, out, _ = run(["run", "paper-1", "--sensor-range", "2.5", "--step", "0.4", "--json"],
                       capsys)
    d = json.loads(out)
    assert d["sensor"]["range"] == 2.5 and d["robot"]["step"] == 0.4


def replace(key_line, new):
    return GOOD.replace(key_line, new)


BAD_FILES = {
    "malformed YAML": ("start: [0, 0\ngoal: [1, 1]\n", "malformed YAML"),
    "not a mapping": ("- 1\n- 2\n", "mapping"),
    "missing start": (replace("start: [0, 0]\n", ""), "start"),
    "missing goal": (replace("goal: [6, 0]\n", ""), "goal"),
    "missing obstacles": (GOOD.split("obstacles:")[0] + "robot: {step: 0.2}\n", "obstacles"),
    "start wrong type": (replace("start: [0, 0]", "start: here"), "start"),
    "vertex wrong type": (replace("[[2, -1], [3, -1], [3, 1], [2, 1]]", "[[2, -1], 7, [3, 1]]"),
                          "obstacles[0][1]"),
    "obstacles wrong type": (GOOD.split("obstacles:")[0] + "obstacles: 5\n", "obstacles"),
    "step wrong type": (replace("step: 0.2", "step: fast"), "robot.step"),
    "boolean number": (replace("goal: [6, 0]", "goal: [true, 0]"), "goal"),
    "NaN start": (replace("start: [0, 0]", "start: [.nan, 0]"), "start"),
    "inf vertex": (replace("[3, 1], [2, 1]]", "[3, .inf], [2, 1]]"), "obstacles[0]"),
    "two vertices": (replace("[[2, -1], [3, -1], [3, 1], [2, 1]]", "[[2, -1], [3, -1]]"),
                     "at least 3 vertices"),
    "self-intersecting": (replace("[[2, -1], [3, -1], [3, 1], [2, 1]]",
                                  "[[2, -1], [3, 1], [3, -1], [2, 1]]"), "not a simple polygon"),
    "start inside obstacle": (replace("start: [0, 0]", "start: [2.5, 0]"), "obstacles[0]"),
    "goal on obstacle edge": (replace("goal: [6, 0]", "goal: [3, 0]"), "goal"),
    "start outside bounds": (replace("start: [0, 0]", "start: [-5, 0]"), "bounds"),
    "goal on the bounds": (replace("goal: [6, 0]", "goal: [9, 0]"), "bounds"),
    "zero step": (replace("step: 0.2", "step: 0"), "robot.step"),
    "negative range": (replace("range: 1.0", "range: -1"), "sensor.range"),
    "zero rays": (replace("rays: 8", "rays: 0"), "sensor.rays"),
    "negative speed": (replace("speed: 10", "speed: -3"), "robot.speed"),
    "unknown key": (GOOD + "obstacle: []\n", "unknown key"),
    "bad bounds": (replace("bounds: [[-3, -4], [9, 4]]", "bounds: [[9, 4], [-3, -4]]"), "bounds"),
}


def assert_one_line_error(code, err, *needles):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], (n, lines[0])


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_scenario_files(case, tmp_path, capsys):
    text, needle = BAD_FILES[case]
    path = write(tmp_path, text)
    code, out, err = run(["run", path], capsys)
    assert_one_line_error(code, err, path, needle)
    assert out == ""


@pytest.mark.parametrize("argv, needle", [
    (["run", "paper-1", "--planner", "dijkstra"], "unknown planner 'dijkstra'"),
    (["compare", "paper-1", "--planners", "nspmr,nope"], "unknown planner 'nope'"),
    (["run", "no-such-world"], "no-such-world"),
    (["run", "missing/file.yaml"], "missing/file.yaml: no such file"),
    (["run", "paper-1", "--step", "0"], "--step"),
    (["run", "paper-1", "--step", "-0.1"], "--step"),
    (["run", "paper-1", "--sensor-range", "0"], "--sensor-range"),
    (["run", "paper-1", "--sensor-range", "nan"], "--sensor-range"),
    (["run", "paper-1", "--max-steps", "0"], "--max-steps"),
    (["run", "paper-1", "--plot", "out.jpeg2000"], "unknown image extension"),
    (["run", "paper-1", "-o", "nonsense"], "KEY=VALUE"),
    (["run", "paper-1", "-o", "wings=2"], "wings"),
    (["run", "paper-1", "-o", "rule_i=maybe"], "nspmr: rule_i: must be true or false"),
    (["run", "paper-1", "-p", "bug1", "-o", "standoff=-1"], "standoff"),
    (["run", "paper-1", "-p", "bug2", "-o", "turn=up"], "turn"),
    (["run", "paper-1", "-p", "nspmr", "-o", "rays=16"], "8 lattice rays"),
    (["frobnicate"], "invalid choice"),
    (["run"], "scenario"),
])
def test_bad_arguments(argv, needle, capsys):
    code, out, err = run(argv, capsys)
    assert_one_line_error(code, err, needle)


def test_a_directory_is_not_a_scenario(tmp_path, capsys):
    code, out, err = run(["run", str(tmp_path)], capsys)
    assert_one_line_error(code, err, str(tmp_path), "directory")


def test_console_script_end_to_end(tmp_path):
    """The installed entry point, in a fresh process: status line, then a bad file."""
    exe = os.path.join(os.path.dirname(sys.executable), "nspmr")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "nspmr"]
    ok = subprocess.run(cmd + ["run", "paper-1", "-p", "bug2"], capture_output=True, text=True,
                        timeout=120)
    assert ok.returncode == 0 and "reached" in ok.stdout
    bad = write(tmp_path, "start: [0, 0\n")
    res = subprocess.run(cmd + ["run", bad], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.startswith("error: ") and bad in res.stderr
    assert "Traceback" not in res.stderr


def test_compare_takes_planner_configurations(capsys):
    code, out, err = run(["compare", "crossing", "--planners",
                          "nspmr,nspmr:forget_after=5:caution=0.3", "--json"], capsys)
    assert code == 0, err
    faithful, aged = json.loads(out)
    assert faithful["planner"] == "nspmr" and faithful["status"] == "collision"
    assert aged["planner"] == "nspmr:caution=0.3:forget_after=5"     # the label report uses
    assert aged["status"] == "reached"
    assert aged["planner_options"]["forget_after"] == 5 and aged["planner_options"]["caution"] == 0.3


# -- issue 22: logging, completion, list and bench as data, readable help and output -------

def test_verbose_and_quiet_set_the_log_level(tmp_path, capsys):
    code, out, err = run(["run", "paper-1", "-p", "bug2"], capsys)
    assert code == 0 and err == ""
    code, out, err = run(["run", "paper-1", "-p", "bug2", "-v"], capsys)
    assert "bug2 on paper-1: reached after" in err and "DEBUG" not in err
    code, out, err = run(["-vv", "run", "paper-1", "-p", "bug2"], capsys)
    assert "DEBUG: simulate bug2 on paper-1" in err
    plot = str(tmp_path / "p.png")
    code, out, err = run(["run", "paper-1", "-p", "bug2", "--plot", plot, "-q"], capsys)
    assert code == 0 and err == "" and os.path.exists(plot)       # no 'wrote' note either
    code, out, err = run(["run", "paper-1", "-v", "-q"], capsys)
    assert code == 2 and err.startswith("error: ")


def test_list_is_aligned_with_readable_bounds(capsys):
    code, out, _ = run(["list"], capsys)
    assert code == 0 and "1,000,000,000,000" not in out and "int 0 … 10¹²" in out
    option_lines = [ln for ln in out.splitlines() if "=" in ln and ln.startswith("    ")]
    assert len(option_lines) > 30
    # the type column starts at the same place on every option line of every planner
    starts = {re.match(r"^\s+\S+=\S+\s+", ln).end() for ln in option_lines}
    assert len(starts) == 1, starts
    planners = out.split("scenarios")[0]
    heads = [ln for ln in planners.splitlines() if re.match(r"^  \S", ln)]
    assert len(heads) == 11 and len({re.match(r"^  \S+\s+", ln).end() for ln in heads}) == 1
    scen = [ln for ln in out.split("scenarios")[1].splitlines() if re.match(r"^  \S", ln)]
    assert len({re.match(r"^  \S+\s+", ln).end() for ln in scen}) == 1
    assert any(ln.startswith("  paper-1-dynamic  the paper") for ln in scen)


def test_list_json(capsys):
    code, out, _ = run(["list", "--json"], capsys)
    d = json.loads(out)
    nspmr_ = next(p for p in d["planners"] if p["name"] == "nspmr")
    retries = next(o for o in nspmr_["options"] if o["key"] == "retries")
    assert retries["default"] == 10 and retries["kind"] == "int"
    assert (retries["low"], retries["high"]) == (0, 10 ** 12)
    assert {s["name"] for s in d["scenarios"]} >= {"paper-1", "walled-goal"}


def test_bench_json_header_and_summary_by_status(tmp_path, capsys):
    db = str(tmp_path / "b.sqlite")
    argv = ["bench", "--scenario", "paper-1", "--scenario", "walled-goal", "-p", "bug2",
            "--db", db, "--workers", "1"]
    code, out, err = run(argv, capsys)
    assert code == 0
    head = out.splitlines()[0]
    assert head == f'bench "bench": 2 runs (2 worlds x 1 planner config) -> {db}'
    assert out.splitlines()[-1] == 'stored for "bench": reached 1, unreachable (correct) 1'
    code, out, err = run(argv + ["--json", "--sensor-range", "1,2", "--extend"], capsys)
    d = json.loads(out)
    assert (d["ran"], d["skipped"], d["total"], d["stored"]) == (4, 0, 4, 6)
    assert sum(d["by_status"].values()) == 6 and d["experiment"] == "bench"
    assert "2 sensor ranges" in err                 # the header goes to stderr with --json


def test_an_interrupted_bench_says_what_is_stored_and_how_to_resume(tmp_path, capsys,
                                                                    monkeypatch):
    from nspmr.evaluation import bench as b

    real = b.bench

    def interrupted(*a, on_result=None, **k):
        def stop(task, row):
            on_result(task, row)
            raise KeyboardInterrupt
        return real(*a, on_result=stop, **k)

    monkeypatch.setattr(b, "bench", interrupted)
    db = str(tmp_path / "i.sqlite")
    argv = ["bench", "--scenario", "paper-1", "--scenario", "triangles", "-p", "bug2",
            "--db", db, "--workers", "1", "--name", "try"]
    code, out, err = run(argv, capsys)
    assert code == 130
    assert err.strip() == (f'interrupted: 1 run of experiment "try" stored in {db} (1 by this '
                           'command); run the same command to resume')
    monkeypatch.setattr(b, "bench", real)
    code, out, err = run(argv, capsys)
    assert code == 0 and "done: 1 run now, 1 already stored, 2 in all" in out


@pytest.mark.parametrize("columns", [60, 79, 80, 93, 100, 120, 151])
def test_help_never_cuts_a_planner_name(columns, monkeypatch, capsys):
    from nspmr.planners import PLANNERS

    monkeypatch.setenv("COLUMNS", str(columns))
    for cmd in ("bench", "compare", "run"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        text = capsys.readouterr().out
        assert not [ln for ln in text.splitlines() if ln.rstrip().endswith("-")
                    and not ln.rstrip().endswith(" -")], (cmd, columns)
        for name in PLANNERS:
            assert name in text.replace("\n", " ") or cmd == "run", (cmd, name)


def test_bench_writes_no_bar_and_no_escape_where_stderr_is_not_a_terminal(tmp_path):
    db = str(tmp_path / "t.sqlite")
    p = subprocess.run([sys.executable, "-m", "nspmr", "bench", "--scenario", "paper-1",
                        "-p", "nspmr,bug2", "--db", db, "--workers", "1"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "\r" not in p.stderr and "\x1b" not in p.stderr + p.stdout and "bench:" not in p.stderr


def test_no_stray_escape_code_on_a_terminal():
    """numba's colorama used to write ESC[0m to a terminal at exit."""
    pty = pytest.importorskip("pty")
    master, slave = pty.openpty()
    p = subprocess.Popen([sys.executable, "-m", "nspmr", "run", "paper-1"], stdout=slave,
                         stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    data = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    p.wait(timeout=120)
    os.close(master)
    assert p.returncode == 0 and b"reached" in data
    assert b"\x1b" not in data, data[-80:]


def test_bash_completion(tmp_path, capsys):
    import shutil

    if shutil.which("bash") is None:
        pytest.skip("no bash")
    code, script, _ = run(["completion", "bash"], capsys)
    assert code == 0
    (tmp_path / "c.sh").write_text(script)
    probe = tmp_path / "probe.sh"
    probe.write_text(
        f"source {tmp_path / 'c.sh'}\n"
        't() { COMP_WORDS=("$@"); COMP_CWORD=$(( ${#COMP_WORDS[@]} - 1 )); COMPREPLY=(); '
        '_nspmr; echo "${COMPREPLY[*]}"; }\n'
        "t nspmr ru\nt nspmr run --pl\nt nspmr run -p bu\nt nspmr bench -p nspmr,bu\n"
        't nspmr run m.yaml --unknown ""\nt nspmr -v run pap\nt nspmr run --frames ""\n')
    out = subprocess.run(["bash", str(probe)], capture_output=True, text=True, cwd=tmp_path,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["run", "--planner --plot", "bug1 bug2",
                                       "nspmr,bug1 nspmr,bug2", "blocked free",
                                       "paper-1 paper-1-dynamic", ""]
