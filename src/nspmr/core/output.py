"""Writing output files: checked before any work, written whole or not at all.

Every file nspmr writes (``--plot``, ``--animate``, ``--csv``, ``--export``,
``report --out`` and ``--html``, ``reproduce --out``) goes through this
module, so that each way an output can fail gets the same answer: one
:class:`~nspmr.core.errors.OutputError` naming the path, the flag and the
cause (exit code 2 on the command line), and never a half-written file.

* :func:`check_target` runs before any work: the path is not a directory, not
  a dangling symbolic link nor a link loop, its folder exists, and a file can
  really be created there (a probe file is made and removed: ``os.access``
  says yes to root on a read-only mount).
* :func:`replacing` yields a temporary path in the same folder as the target
  (so the rename cannot cross file systems); the caller writes it, and only
  when that succeeds is it renamed over the target with ``os.replace``
  (atomic on POSIX).  On any failure (a full disk, a quota, a folder that
  became read-only) the temporary file is removed and the target is left as
  it was.

A symbolic link to a file is written through: the link stays, its target is
replaced.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator

from nspmr.core.errors import OutputError


def _why(e: OSError) -> str:
    """The cause of an OS error in a few words (``No space left on device``)."""
    if e.errno == errno.ELOOP:
        return "a symbolic link loop"
    return e.strerror or type(e).__name__


def resolve(path: str | os.PathLike, flag: str) -> str:
    """The file that writing ``path`` would replace (links followed), or OutputError."""
    text = os.fspath(path)
    if os.path.islink(text):
        try:
            os.stat(text)
        except OSError as e:
            if e.errno == errno.ELOOP:
                raise OutputError(text, flag, "is a symbolic link loop") from None
            try:
                dest = os.readlink(text)
            except OSError:
                dest = "?"
            raise OutputError(text, flag, f"is a dangling symbolic link (to {dest}): "
                              "remove it or give another name") from None
    try:
        return os.path.realpath(text)
    except (OSError, ValueError) as e:
        raise OutputError(text, flag, f"cannot be resolved: {e}") from None


def check_target(path: str | os.PathLike, flag: str) -> str:
    """Check, before any work, that ``path`` can be written; return the file it names.

    Raises :class:`OutputError` for a directory, a dangling link or a link
    loop, a missing folder, an existing file that may not be replaced, and a
    folder in which no file can be created.
    """
    text = os.fspath(path)
    real = resolve(text, flag)
    if os.path.isdir(real):
        raise OutputError(text, flag, "is a directory; give a file name")
    parent = os.path.dirname(real)
    if not os.path.isdir(parent):
        raise OutputError(text, flag, f"directory {parent} does not exist")
    if os.path.exists(real) and not os.access(real, os.W_OK):
        raise OutputError(text, flag, "exists and is not writable")
    _probe(parent, text, flag, f"in {parent}")
    return real


def check_folder(path: str | os.PathLike, flag: str) -> str:
    """Create the output folder ``path`` if need be and check a file can be made in it."""
    text = os.fspath(path)
    real = resolve(text, flag)
    if os.path.exists(real) and not os.path.isdir(real):
        raise OutputError(text, flag, "exists and is not a directory")
    try:
        os.makedirs(real, exist_ok=True)
    except OSError as e:
        raise OutputError(text, flag, f"cannot create: {_why(e)}") from None
    _probe(real, text, flag, "in it")
    return real


def _probe(folder: str, text: str, flag: str, where: str) -> None:
    """Create and remove a file in ``folder``, or raise OutputError saying it cannot be made
    (``os.access`` says yes to root on a read-only mount: only a real file tells)."""
    try:
        fd, probe = tempfile.mkstemp(prefix=".nspmr-probe-", dir=folder)
    except OSError as e:
        raise OutputError(text, flag, f"cannot create a file {where}: {_why(e)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def _mode() -> int:
    """The mode a new file gets under the current umask (mkstemp makes it 0600)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def replacing(path: str | os.PathLike, flag: str) -> Iterator[str]:
    """Yield a temporary path beside ``path``; on success it becomes ``path``.

    The temporary name keeps the target's extension, so writers that choose
    a format by extension (matplotlib, Pillow, ffmpeg) choose the same one.
    Any ``OSError`` inside the block or in the rename is turned into
    :class:`OutputError` naming ``path`` and ``flag``, after the temporary
    file is removed; ``path`` is then as it was before.
    """
    text = os.fspath(path)
    real = resolve(text, flag)
    parent, base = os.path.split(real)
    ext = os.path.splitext(base)[1]
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{base[:40]}.", suffix=f".part{ext}", dir=parent)
    except OSError as e:
        raise OutputError(text, flag, f"cannot create a file in {parent}: {_why(e)}") from None
    os.close(fd)
    done = False
    try:
        yield tmp
        os.chmod(tmp, _mode())
        os.replace(tmp, real)
        done = True
    except OSError as e:
        raise OutputError(text, flag, f"cannot write: {_why(e)}") from None
    finally:
        if not done:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_text(path: str | os.PathLike, flag: str, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` whole, or raise OutputError and leave it as it was."""
    with replacing(path, flag) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def save_figure(fig, path: str | os.PathLike, flag: str, **kwargs) -> None:
    """``fig.savefig`` to ``path`` through :func:`replacing`, with text drawn as plain text
    (no TeX, whatever the user's matplotlibrc says)."""
    import matplotlib

    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower() or None
    with replacing(path, flag) as tmp, matplotlib.rc_context({"text.usetex": False}):
        fig.savefig(tmp, format=fmt, **kwargs)
