"""SIGINT while numba compiles, or inside ``kernels.held()``, waits for the end of the hold.

The signal is sent to a second thread (``pthread_kill``), as the kernel does
with a process-directed signal while the main thread blocks it: the C handler
runs there, and the main thread meets the pending signal at its next bytecode,
wherever that is (in numba's compiler, or an llvmlite callback that would
swallow the KeyboardInterrupt).  The KeyboardInterrupt must come out of the
hold's end (``_deliver``), once, with the handlers restored.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent("""
    import signal, sys, threading, time, traceback
    from nspmr import kernels

    def poke():                      # SIGINT to this (non-main) thread once a hold is on
        while kernels._depth == 0:
            time.sleep(0.0005)
        time.sleep(float(sys.argv[2]))
        signal.pthread_kill(threading.get_ident(), signal.SIGINT)

    def where(e):
        return traceback.extract_tb(e.__traceback__)[-1].name

    threading.Thread(target=poke, daemon=True).start()
    try:
        if sys.argv[1] == "compile":
            kernels._guard()
            import numba

            @numba.njit(cache=False)
            def f(n):
                s = 0.0
                for i in range(n):
                    s += i ** 0.5
                return s
            f(10)
        else:
            with kernels.held():
                t = time.perf_counter()
                while time.perf_counter() - t < 0.3:
                    sum(range(100))
        print("no interrupt")
    except KeyboardInterrupt as e:
        print("interrupted in", where(e))
    print("handler restored", signal.getsignal(signal.SIGINT) is signal.default_int_handler)
    print("depth", kernels._depth)
""")


def _run(what: str, after: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", SCRIPT, what, str(after)], capture_output=True,
                          text=True, timeout=120)


def test_a_signal_during_a_compile_comes_out_at_its_end():
    for after in (0.0, 0.05, 0.2):
        p = _run("compile", after)
        assert p.returncode == 0, p.stderr
        assert p.stdout.splitlines() == ["interrupted in _deliver", "handler restored True",
                                         "depth 0"], (after, p.stdout, p.stderr)
        assert "Exception ignored" not in p.stderr, p.stderr


def test_a_signal_inside_held_comes_out_at_its_end():
    p = _run("held", 0.05)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == ["interrupted in _deliver", "handler restored True",
                                     "depth 0"], (p.stdout, p.stderr)
