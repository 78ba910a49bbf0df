"""The planner registry and the one planner-configuration type.

* :data:`PLANNERS` maps a name to a planner class: the built-in planners,
  the planners of installed packages that declare an entry point in the
  group ``nspmr.planners`` (loaded by :func:`load_plugins` when ``nspmr`` is
  imported, so that a worker process finds them too), and classes given to
  :func:`register_planner` in a script or a notebook.
* :class:`PlannerConfig` is a planner name and its option values, written
  ``NAME`` or ``NAME:KEY=VALUE:KEY=VALUE`` (the ``--planners`` syntax, and the
  label of a configuration in reports).  Building one checks every key and
  value against the option's declared type and range
  (:mod:`nspmr.planners.options`) and raises :class:`OptionError`, naming the
  planner and the key, for anything else.
"""

from __future__ import annotations

import json
import re
import warnings
from dataclasses import dataclass, fields, is_dataclass
from typing import Any

from nspmr.core.errors import OptionError
from nspmr.planners.base import Planner
from nspmr.planners.options import check_options, option_fields, spec_of

#: the entry-point group a package uses to offer planners
ENTRY_POINT_GROUP = "nspmr.planners"

#: a planner name: lower-case letters, digits, '-', '_' and '.'; no ':', ',' or '='
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_.-]*$")

PLANNERS: dict[str, type[Planner]] = {}
#: where each planner came from: "built-in", "entry point DIST VERSION" or "registered"
ORIGINS: dict[str, str] = {}
_VERSIONS: dict[str, str] = {}


def _check_class(cls: Any) -> str:
    if not (isinstance(cls, type) and issubclass(cls, Planner)):
        raise OptionError(repr(cls), None, "a planner must be a subclass of nspmr.Planner")
    if not is_dataclass(cls):
        raise OptionError(cls.__qualname__, None, "a planner class must be a @dataclass "
                          "(its options are dataclass fields)")
    name = cls.name
    if not isinstance(name, str) or not NAME_PATTERN.match(name):
        raise OptionError(cls.__qualname__, "name", f"a planner needs a name of lower-case "
                          f"letters, digits, '-', '_' or '.', got {name!r}")
    return name


def register_planner(cls: type[Planner], *, replace: bool = False,
                     version: str | None = None, origin: str = "registered") -> type[Planner]:
    """Make ``cls`` a planner of this process under ``cls.name``; returns ``cls``.

    Usable as a class decorator.  A name already taken is refused unless
    ``replace`` (never for a built-in planner).  Worker processes of
    ``nspmr bench`` started by fork inherit it; for spawned or Dask workers,
    declare an entry point instead (see docs/plugins.md).
    """
    name = _check_class(cls)
    if name in PLANNERS and PLANNERS[name] is not cls:
        if ORIGINS.get(name) == "built-in" or not replace:
            raise OptionError(name, None, f"a planner named {name!r} is registered already "
                              f"({ORIGINS.get(name, 'registered')})")
    PLANNERS[name] = cls
    ORIGINS[name] = origin
    _VERSIONS[name] = cls.version or version or ""
    return cls


def _register_builtin(*classes: type[Planner]) -> None:
    for cls in classes:
        register_planner(cls, origin="built-in")


def load_plugins() -> list[str]:
    """Register the planners of the ``nspmr.planners`` entry points; return their names.

    A plugin that fails to import (an exception, or ``sys.exit()`` at its top
    level), or that is not a valid planner, is skipped with a warning naming
    its entry point: a broken third-party package must not stop nspmr itself.
    (Ctrl-C during the import still interrupts.)
    """
    from importlib.metadata import entry_points

    found = []
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in PLANNERS and ORIGINS.get(ep.name, "").startswith("entry point"):
            found.append(ep.name)
            continue
        dist = getattr(ep, "dist", None)
        where = f"entry point {dist.name} {dist.version}" if dist else "entry point"
        try:
            cls = ep.load()
        except (Exception, SystemExit) as e:  # noqa: BLE001 - any error of a third-party
            # import, sys.exit() at its top level included: it must not stop nspmr itself
            warnings.warn(f"nspmr: planner plugin {ep.name!r} ({ep.value}) cannot be loaded: "
                          f"{type(e).__name__}: {e}", RuntimeWarning, stacklevel=2)
            continue
        try:
            if getattr(cls, "name", None) != ep.name:
                raise OptionError(ep.value, "name", f"the entry point is named {ep.name!r} "
                                  f"but the class's name is {getattr(cls, 'name', None)!r}")
            register_planner(cls, version=dist.version if dist else None, origin=where)
        except OptionError as e:
            warnings.warn(f"nspmr: planner plugin {ep.name!r} is skipped: {e}", RuntimeWarning,
                          stacklevel=2)
            continue
        found.append(ep.name)
    return found


def get_planner(name: str, source: str = "planner") -> type[Planner]:
    """The planner class of ``name``; :class:`OptionError` for an unknown name."""
    try:
        return PLANNERS[name]
    except (KeyError, TypeError):
        raise OptionError(source, None, f"unknown planner {name!r} "
                          f"(known: {', '.join(PLANNERS)})") from None


def planner_version(name: str) -> str:
    """The version a planner's results belong to: its own, its package's, or "" for a
    built-in planner (whose version is nspmr's)."""
    get_planner(name)
    return _VERSIONS.get(name, "")


def _parse_value(planner: str, cls: type[Planner], key: str, text: str, where: str) -> Any:
    """A ``KEY=VALUE`` value as the option's declared kind."""
    by_name = {f.name: f for f in option_fields(cls)}
    if key not in by_name:
        raise OptionError(planner, key, f"no such option (its options: "
                          f"{', '.join(by_name)}){where}")
    spec = spec_of(by_name[key])
    low = text.strip().lower()
    if low == "none" and (spec is None or spec.none):
        return None
    kind = spec.kind if spec is not None else None
    if kind == "str":
        return text
    if kind == "bool" or (kind is None and low in ("true", "false")):
        if low not in ("true", "false"):
            raise OptionError(planner, key, f"must be true or false, got {text!r}{where}")
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        if spec is None:                         # an undeclared option: the text as it is
            return text
        raise OptionError(planner, key, f"must be a number ({spec.describe()}), got {text!r}"
                          f"{where}") from None
    return value


@dataclass(frozen=True)
class PlannerConfig:
    """A planner and its option values: ``PlannerConfig.parse("nspmr:forget_after=5")``.

    ``options`` is a sorted tuple of (key, value) pairs, so that a config is
    hashable and equal configs compare equal.  Every value has been checked
    against the option's declared type and range.
    """

    name: str
    options: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        cls = get_planner(self.name)
        opts = dict(self.options)
        if len(opts) != len(self.options):
            raise OptionError(self.name, None, "an option is given twice")
        opts = check_options(self.name, cls, opts)
        object.__setattr__(self, "options", tuple(sorted(opts.items())))

    @classmethod
    def of(cls, name: str, options: dict[str, Any] | None = None) -> PlannerConfig:
        return cls(name, tuple((options or {}).items()))

    @classmethod
    def parse(cls, text: str, source: str = "") -> PlannerConfig:
        """``NAME`` or ``NAME:KEY=VALUE:KEY=VALUE``; values as the options' kinds."""
        if not isinstance(text, str):
            raise OptionError(repr(text), None, "a planner configuration is NAME or "
                              "NAME:KEY=VALUE:...")
        where = f" (in {source} {text!r})" if source else f" (in {text!r})"
        name, *items = text.strip().split(":")
        name = name.strip()
        if not name:
            raise OptionError(source or text, None, f"no planner name{where}")
        planner = get_planner(name, source or "planner")
        opts: dict[str, Any] = {}
        for item in items:
            key, sep, value = item.partition("=")
            key = key.strip()
            if not key:
                raise OptionError(name, None, f"an empty option: expected KEY=VALUE{where}")
            if not sep:
                raise OptionError(name, key, f"expected KEY=VALUE, got {item!r}{where}")
            if key in opts:
                raise OptionError(name, key, f"given twice{where}")
            opts[key] = _parse_value(name, planner, key, value, where)
        return cls.of(name, opts)

    @classmethod
    def from_json(cls, name: str, options_json: str) -> PlannerConfig:
        return cls.of(name, json.loads(options_json or "{}"))

    @property
    def planner_class(self) -> type[Planner]:
        return get_planner(self.name)

    @property
    def version(self) -> str:
        return planner_version(self.name)

    def as_dict(self) -> dict[str, Any]:
        return dict(self.options)

    def options_json(self) -> str:
        """The options as JSON with sorted keys (the bench database's form)."""
        return json.dumps(self.as_dict(), sort_keys=True)

    def with_options(self, **more: Any) -> PlannerConfig:
        """This config with further options; its own win over ``more``."""
        return PlannerConfig.of(self.name, {**more, **self.as_dict()})

    def label(self) -> str:
        """``NAME:KEY=VALUE...`` with sorted keys, as ``--planners`` takes it."""
        return format_label(self.name, self.as_dict())

    def with_text_options(self, items: list[tuple[str, str]], source: str = "") -> PlannerConfig:
        """This config with ``KEY=VALUE`` texts (e.g. from ``-o``) under its own options."""
        where = f" (in {source})" if source else ""
        cls = self.planner_class
        more = {key: _parse_value(self.name, cls, key, text, where) for key, text in items}
        return self.with_options(**more)

    def __str__(self) -> str:
        return self.label()

    def build(self, **settings: Any) -> Planner:
        """The planner, with ``settings`` (step, sensor_range, rays, ...) under this config's
        options.  A value the planner itself refuses is an :class:`OptionError`."""
        cls = self.planner_class
        merged = check_options(self.name, cls, {**settings, **self.as_dict()})
        try:
            return cls(**merged)
        except OptionError:
            raise
        except (TypeError, ValueError) as e:
            raise OptionError(self.name, None, str(e)) from None
        except Exception as e:  # noqa: BLE001 - a third-party planner's constructor
            if ORIGINS.get(self.name) == "built-in":
                raise                   # a bug of nspmr's own: shown as one
            raise OptionError(self.name, None, f"the planner cannot be built: "
                              f"{type(e).__name__}: {e}") from None


def format_label(name: str, options: dict[str, Any]) -> str:
    """``NAME:KEY=VALUE...`` with sorted keys (no check: a stored label may name a planner
    that is not installed here)."""
    text = name
    for key, value in sorted(options.items()):
        shown = "none" if value is None else str(value).lower() if isinstance(value, bool) \
            else value
        text += f":{key}={shown}"
    return text


def make_planner(name: str | PlannerConfig, **options: Any) -> Planner:
    """Build a planner from a name, a ``NAME:KEY=VALUE`` text or a :class:`PlannerConfig`.

    Parameters
    ----------
    name : str or PlannerConfig
        A registered planner's name (``nspmr list``), with options in the
        text (``"nspmr:forget_after=5"``), or a configuration.
    **options
        Further options; those of the text or config win over them.

    Returns
    -------
    Planner
        A fresh instance.

    Raises
    ------
    OptionError
        An unknown planner, an unknown option or a value outside its declared
        range (also a ``ValueError``).
    """
    config = name if isinstance(name, PlannerConfig) else PlannerConfig.parse(name)
    return config.build(**options)


def option_table(name: str) -> list[tuple[str, Any, str, str]]:
    """(key, default, declared type and range, doc) of each option of a planner."""
    out = []
    for f in fields(get_planner(name)):
        if not f.init or f.name in ("step", "sensor_range"):
            continue
        spec = spec_of(f)
        out.append((f.name, f.default, spec.describe() if spec else "undeclared",
                    spec.doc if spec else ""))
    return out
