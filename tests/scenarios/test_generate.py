"""The generators: spanning trees, perfect mazes, connected floors, seeded suites."""

import random
from collections import deque

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nspmr.scenarios import generate
from nspmr.scenarios.generate.common import random_tree
from nspmr.scenarios.generate.rooms import _doors
from nspmr.scenarios.validate import check_built


def _reached(cells, edges):
    """The cells reached from (0, 0) over undirected edges."""
    nbrs = {c: set() for c in cells}
    for a, b in edges:
        nbrs[a].add(b)
        nbrs[b].add(a)
    seen, todo = {(0, 0)}, deque([(0, 0)])
    while todo:
        for n in nbrs[todo.popleft()] - seen:
            seen.add(n)
            todo.append(n)
    return seen


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 12), st.integers(1, 12), st.integers(0, 2**32))
def test_random_tree_is_a_spanning_tree_of_the_grid(n0, n1, seed):
    edges = list(random_tree(random.Random(seed), n0, n1))
    cells = [(i, j) for i in range(n0) for j in range(n1)]
    assert len(edges) == n0 * n1 - 1                          # a tree: one edge fewer than cells
    assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in edges)   # 4-neighbours
    assert len({b for _, b in edges}) == len(edges)           # each edge opens a new cell
    assert _reached(cells, edges) == set(cells)
    assert list(random_tree(random.Random(seed), n0, n1)) == edges        # seeded


@pytest.mark.parametrize("rows, cols, seed", [(1, 1, 1), (2, 5, 3), (6, 6, 1), (4, 3, 9)])
def test_a_maze_is_perfect(rows, cols, seed):
    # a perfect maze removes exactly the cells - 1 inner walls of its spanning tree
    inner = rows * (cols - 1) + (rows - 1) * cols
    assert len(generate.maze(rows, cols, seed=seed).obstacles) == inner - (rows * cols - 1)


@pytest.mark.parametrize("seed", range(8))
def test_the_doors_of_an_indoor_floor_join_every_room(seed):
    cells = [(i, j) for i in range(5) for j in range(3)]
    doors = _doors(random.Random(seed), 5, 3, cells, extra_doors=0.0)
    assert len(doors) == len(cells) - 1 and _reached(cells, doors) == set(cells)
    more = _doors(random.Random(seed), 5, 3, cells, extra_doors=1.0)
    assert doors <= more and len(more) == 5 * 2 + 4 * 3        # every neighbouring pair


@pytest.mark.parametrize("suite", sorted(generate.SUITES))
def test_every_suite_world_is_seeded_and_valid(suite):
    make = generate.SUITES[suite]
    for seed in range(3):
        s = make(seed)
        check_built(s, suite)
        assert make(seed).to_dict() == s.to_dict()
    assert make(0).to_dict() != make(1).to_dict()


def test_the_indoor_start_and_goal_are_in_different_rooms():
    for seed in range(10):
        s = generate.indoor(seed)
        assert [int(c // 5.0) for c in s.start] != [int(c // 5.0) for c in s.goal]


def test_the_generators_are_named_on_the_package():
    for name in generate.__all__:
        assert callable(getattr(generate, name)) or name == "SUITES"
    assert list(generate.SUITES) == ["indoor", "random", "traps", "dynamic"]
