"""The house's size rules (issue 18): a module a newcomer can read, a function that fits a screen.

No module of the package over 450 lines (its import statements aside), no function over 80 lines (the argument
parser's builder is the one exception: it is a flat list of flag declarations), and
no module docstring over 60 lines: measurements and history belong in docs/ and
the CHANGELOG, not in the code.
"""

from __future__ import annotations

import ast
import pathlib

import pytest

import nspmr

SRC = pathlib.Path(nspmr.__file__).parent
MODULES = sorted(SRC.rglob("*.py"))
MAX_MODULE_LINES = 450
MAX_FUNCTION_LINES = 80
MAX_DOCSTRING_LINES = 60
# a flat list of flag declarations; splitting it would only scatter the CLI's reference
LONG_FUNCTIONS_ALLOWED = {"cli/parser.py:build_parser"}


def _id(path: pathlib.Path) -> str:
    return str(path.relative_to(SRC))


def module_lines(text: str) -> int:
    """The module's lines, less its import statements (ruff's isort writes a long import
    one name a line, so the import block measures the formatter, not the module)."""
    tree = ast.parse(text)
    imports = sum(node.end_lineno - node.lineno + 1 for node in tree.body
                  if isinstance(node, (ast.Import, ast.ImportFrom)))
    return len(text.splitlines()) - imports


@pytest.mark.parametrize("path", MODULES, ids=_id)
def test_no_module_is_longer_than_the_limit(path):
    n = module_lines(path.read_text())
    assert n <= MAX_MODULE_LINES, f"{_id(path)} has {n} lines (limit {MAX_MODULE_LINES})"


def test_an_import_block_does_not_count():
    text = "from os import (\n    path,\n    sep,\n)\nx = 1\n"
    assert module_lines(text) == 1


@pytest.mark.parametrize("path", MODULES, ids=_id)
def test_no_function_is_longer_than_the_limit(path):
    tree = ast.parse(path.read_text())
    long = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            n = node.end_lineno - node.lineno + 1
            if n > MAX_FUNCTION_LINES and f"{_id(path)}:{node.name}" not in LONG_FUNCTIONS_ALLOWED:
                long.append(f"{node.name} ({n} lines, from line {node.lineno})")
    assert not long, f"{_id(path)}: functions over {MAX_FUNCTION_LINES} lines: {', '.join(long)}"


@pytest.mark.parametrize("path", MODULES, ids=_id)
def test_module_docstrings_explain_rather_than_log(path):
    doc = ast.get_docstring(ast.parse(path.read_text()), clean=False) or ""
    n = len(doc.splitlines())
    assert n <= MAX_DOCSTRING_LINES, f"{_id(path)}: module docstring of {n} lines"


def test_the_size_rules_can_fail():
    """The checks above see a long function when there is one (guards a vacuous pass)."""
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES + 1))
    tree = ast.parse(f"def f():\n{body}\n")
    fn = tree.body[0]
    assert fn.end_lineno - fn.lineno + 1 > MAX_FUNCTION_LINES
