"""The kernel layer's plain-Python texts (run readable, and compiled by the kernels).

``nspmr.kernels.cells`` and ``nspmr.kernels.sight`` are the one text of a rule that the
readable code calls and a numba module compiles; the identity of the two forms is tested
end to end by ``tests/planners/test_search_twin.py`` and
``tests/evaluation/test_grid_optimum.py``.  Here: the rule itself, and that the readable
side never loads numba.
"""

import subprocess
import sys

from hypothesis import given
from hypothesis import strategies as st

from nspmr.kernels.cells import box_mask
from nspmr.planners.lattice import DI, DJ

coords = st.integers(-6, 6)


@given(st.integers(0, 255), coords, coords, coords, coords, st.integers(0, 5), st.integers(0, 5))
def test_box_mask_keeps_exactly_the_directions_that_stay_in_the_box(m, i, j, i0, j0, w, h):
    i1, j1 = i0 + w, j0 + h
    got = box_mask(m, i, j, i0, j0, i1, j1)
    if not (i0 <= i <= i1 and j0 <= j <= j1):
        assert got == 0                                 # not a vertex of the graph
        return
    want = 0
    for k in range(8):
        if m >> k & 1 and i0 <= i + DI[k] <= i1 and j0 <= j + DJ[k] <= j1:
            want |= 1 << k
    assert got == want


def test_the_plain_texts_and_the_readable_planners_never_load_numba():
    code = ("import sys; import nspmr.kernels.cells, nspmr.kernels.sight; "
            "import nspmr.planners.search, nspmr.evaluation.grid_optimum; "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
