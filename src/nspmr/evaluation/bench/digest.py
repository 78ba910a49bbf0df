"""A digest of a planner's source, stored with every run.

Versions alone do not tell a changed planner apart (nspmr's version moves once a
release, a plugin's when its author remembers), so each run also records
:func:`planner_digest`: SHA-256 over the source files of the planner's class and
of every module they import (read from the source, so that the digest does not depend
on what happens to be loaded).  The walk stays inside the
planner's own code: for a built-in planner the packages ``nspmr.planners`` and
``nspmr.kernels``, for a plugin its top-level package.  Imports made inside
functions are followed too; a module loaded by name at run time is not.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
from functools import cache

from nspmr.planners.registry import PlannerConfig


def _scope(cls: type) -> tuple[str, ...]:
    top = cls.__module__.split(".")[0]
    if top == "nspmr":
        return ("nspmr.planners", "nspmr.kernels")
    return (top,)


def _inside(name: str, scope: tuple[str, ...]) -> bool:
    return any(name == s or name.startswith(s + ".") for s in scope)


def _imports(path: str, package: str) -> set[str]:
    """The modules a source file imports, anywhere in it (function-level imports too), as
    absolute names; ``from X import Y`` gives X and X.Y (Y may be a module)."""
    with open(path, "rb") as f:
        tree = ast.parse(f.read(), path)
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def _source(name: str) -> str | None:
    """The source file of module ``name``, or None (not found, not Python source)."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError, AttributeError):
        return None
    origin = getattr(spec, "origin", None) if spec else None
    return origin if origin and origin.endswith(".py") else None


@cache
def _class_digest(cls: type) -> str:
    """SHA-256 over the planner's modules: its class hierarchy's, and every module they
    import (found statically, so that the digest does not depend on what is loaded)."""
    scope = _scope(cls)
    todo = [k.__module__ for k in cls.__mro__ if k.__module__ not in ("builtins", "abc")]
    seen: dict[str, str] = {}
    while todo:
        name = todo.pop()
        if name in seen or not (_inside(name, scope) or name == cls.__module__):
            continue
        path = _source(name)
        if path is None:
            continue
        seen[name] = path
        package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
        todo.extend(_imports(path, package))
    h = hashlib.sha256()
    for name in sorted(seen):
        with open(seen[name], "rb") as f:
            h.update(name.encode() + b"\0" + f.read() + b"\0")
    return h.hexdigest()[:16]


def planner_digest(config: PlannerConfig) -> str:
    """16 hex digits of SHA-256 over the planner's source (see the module docstring)."""
    return _class_digest(config.planner_class)
