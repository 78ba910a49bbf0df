"""The scripts of ``benchmarks/``: each answers ``--help``, refuses a bad flag in one line, names no machine path.

The benchmarks themselves are long and not run here; what is checked is what a newcomer
meets first: ``python benchmarks/X.py --help`` describes the script (exit 0, a usage line
and a description), an unknown flag is one ``error:`` line with exit code 2, and nothing in
the folder points at one machine's files (an old release's venv, a shared data folder): the
old release's interpreter is an argument (``--old PYTHON``) and the MovingAI maps come from
``$NSPMR_MOVINGAI_DIR`` or a path relative to the repository.
"""

from __future__ import annotations

import concurrent.futures
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
#: modules the scripts import, not scripts themselves
LIBRARIES = {"harness.py"}
SCRIPTS = sorted(p.name for p in BENCH.iterdir()
                 if p.suffix in (".py", ".sh") and p.name not in LIBRARIES)
MACHINE_PATH = re.compile(r"/(work|root|home)/")


def _argv(name: str, *args: str) -> list[str]:
    return (["bash"] if name.endswith(".sh") else [sys.executable]) + [str(BENCH / name), *args]


def _run(argv: list[str]) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run(argv, capture_output=True, text=True, timeout=120, env=env,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def answers() -> dict:
    """{(script, what): completed process} for --help and a bad flag of every script."""
    jobs = {(s, w): _argv(s, *a) for s in SCRIPTS
            for w, a in (("help", ["--help"]), ("bad", ["--no-such-flag"]))}
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        done = dict(zip(jobs, pool.map(_run, jobs.values())))
    return done


def test_the_folder_holds_the_scripts():
    assert {"regression.py", "startup.py", "readme_results.sh"} <= set(SCRIPTS)
    assert (BENCH / "harness.py").is_file()


@pytest.mark.parametrize("script", SCRIPTS)
def test_help_describes_the_script(answers, script):
    p = answers[script, "help"]
    assert p.returncode == 0, p.stderr[-2000:]
    lines = p.stdout.splitlines()
    assert lines and lines[0].startswith(f"usage: {script}"), p.stdout[:500]
    # a description after the usage: at least one sentence of prose
    prose = [line for line in lines[1:] if len(line.split()) >= 5 and not line.startswith(" ")]
    assert prose, f"{script} --help has no description:\n{p.stdout[:1000]}"
    assert p.stderr == ""


@pytest.mark.parametrize("script", SCRIPTS)
def test_a_bad_flag_is_one_error_line_and_exit_2(answers, script):
    p = answers[script, "bad"]
    assert p.returncode == 2, (p.returncode, p.stderr[-2000:])
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "--no-such-flag" in lines[0], \
        p.stderr[-2000:]
    assert p.stdout == ""


def test_no_machine_paths_in_benchmarks():
    found = []
    for path in sorted(BENCH.rglob("*")):
        if not path.is_file() or "__pycache__" in path.parts:
            continue
        for i, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if MACHINE_PATH.search(line):
                found.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not found, "machine paths in benchmarks/:\n" + "\n".join(found)


# -- the shared harness -------------------------------------------------------------------

@pytest.fixture(scope="module")
def harness():
    sys.path.insert(0, str(BENCH))
    try:
        import harness as h
    finally:
        sys.path.remove(str(BENCH))
    return h


def test_json_lines_resume_and_drop_a_torn_last_line(harness, tmp_path):
    path = tmp_path / "sub" / "out.jsonl"
    with harness.JsonLines(path, key=("world", "planner")) as out:
        out.add({"world": "a", "planner": "p", "v": 1})
        out.add({"world": "b", "planner": "p", "v": 2})
    with open(path, "a") as f:
        f.write('{"world": "c", "pla')                 # killed in the middle of a line
    again = harness.JsonLines(path, key=("world", "planner"))
    assert ("a", "p") in again and ("b", "p") in again and ("c", "p") not in again
    assert [r["v"] for r in again.records()] == [1, 2]
    assert path.read_text().count("\n") == 2 and '"c"' not in path.read_text()
    path.write_text('not json\n{"world": "a", "planner": "p"}\n')
    with pytest.raises(SystemExit) as e:
        harness.JsonLines(path, key=("world", "planner"))
    assert e.value.code == 2


def test_run_process_times_a_whole_process_and_its_memory(harness):
    code = "import time; b = bytearray(80 * 2**20); t = time.process_time()\n" \
           "while time.process_time() - t < 0.2: pass\nprint('done')"
    p = harness.run_process([sys.executable, "-c", code], stdout=True)
    assert p.code == 0 and p.out.strip() == "done"
    assert p.cpu >= 0.2 and p.wall >= p.cpu * 0.5
    assert p.peak_mb >= 80
    with pytest.raises(SystemExit) as e:
        harness.run_process([sys.executable, "-c", "raise SystemExit(3)"])
    assert e.value.code == 2


def test_another_interpreter_runs_without_pythonpath(harness, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", "/somewhere/src")
    assert "PYTHONPATH" not in harness.env(clean=True)
    assert harness.env(clean=False)["PYTHONPATH"] == "/somewhere/src"
    got = harness.run_json(sys.executable, ["-c", "import json, os; "
                                            "print(json.dumps(os.environ.get('PYTHONPATH')))"])
    assert got is None


def test_clock_sums_wall_and_cpu(harness):
    clock = harness.Clock()
    for _ in range(2):
        with clock:
            sum(range(200_000))
    assert clock.cpu > 0 and clock.wall > 0 and clock.get("cpu") == clock.cpu
    assert harness.spread(960, 3) == [0, 480, 959] and harness.spread(10, 1) == [5]


def test_the_verdict_sweep_keeps_each_task_and_resumes(tmp_path):
    """verdicts.py --records: every task on disk as it ends, a restart runs only what is missing,
    a file of another sweep is refused (exit 2, one error line)."""
    import json

    records = tmp_path / "runs.jsonl"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), NSPMR_MOVINGAI_DIR=str(tmp_path),
               NSPMR_DEPOT=str(tmp_path / "no-depot.yaml"))
    args = [sys.executable, str(BENCH / "verdicts.py"), "--planners", "bug2,nspmr", "--radii", "0",
            "--suite-seeds", "1", "--workers", "1", "--records", str(records)]

    def run(*extra):
        return subprocess.run(args + list(extra), capture_output=True, text=True, env=env,
                              cwd=ROOT, timeout=300)

    first = run()
    assert first.returncode == 0, first.stderr
    lines = records.read_text().splitlines()
    assert json.loads(lines[0])["settings"]["planners"] == ["bug2", "nspmr"]
    n_tasks = len({(json.loads(x)["world"], json.loads(x)["radius"]) for x in lines[1:]})
    assert n_tasks >= 3 and len(lines) == 1 + 2 * n_tasks
    # a crash that cut the last task: its records are dropped, that task alone runs again
    records.write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:10])
    second = run()
    assert second.returncode == 0, second.stderr
    assert f"{n_tasks - 1} tasks already in" in second.stderr and "; 1 to run" in second.stderr
    table = first.stdout.split("\n\n", 1)[1]
    assert second.stdout.split("\n\n", 1)[1] == table        # the same counts, nothing twice
    other = run("--timeout", "30")
    assert other.returncode == 2
    assert other.stderr.strip().splitlines()[-1].startswith(f"error: --records {records}:")


@pytest.mark.parametrize("content,problem", [(None, "No such file or directory"),
                                             ("not json\n", "not the settings line")])
def test_the_verdict_sweep_refuses_a_records_file_it_cannot_use(tmp_path, content, problem):
    records = tmp_path / ("missing-folder/runs.jsonl" if content is None else "runs.jsonl")
    if content is not None:
        records.write_text(content)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), NSPMR_MOVINGAI_DIR=str(tmp_path),
               NSPMR_DEPOT=str(tmp_path / "no-depot.yaml"))
    p = subprocess.run([sys.executable, str(BENCH / "verdicts.py"), "--planners", "bug2",
                        "--radii", "0", "--suite-seeds", "1", "--records", str(records)],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=300)
    assert p.returncode == 2
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith(f"error: --records {records}:") and problem in last
    assert "Traceback" not in p.stderr
