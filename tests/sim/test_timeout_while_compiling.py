"""A wall-clock timeout that fires while numba compiles ends the run as ``timeout``.

Before: SIGALRM raised inside numba's code generation, which left a half-built
library behind, and the run ended as ``error`` ("no compiled object yet for
<Library ...>") with a ctypes traceback on stderr. The kernel layer now holds
the timer's signal during compilation like Ctrl-C, and hands it on after.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

SCRIPT = """
import json, nspmr
r = nspmr.simulate("paper-1", "nspmr-m", timeout=0.5)
print(json.dumps({"status": r.status.value, "message": r.message}))
"""


def test_a_timeout_during_a_cold_compile_is_a_timeout(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty-cache"), NSPMR_QUIET_COMPILE="1")
    p = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got["status"] == "timeout", got
    assert "Traceback" not in p.stderr and "Exception ignored" not in p.stderr, p.stderr
