"""Files the command line reads and writes: checked before any work, written atomically.

Two rules, used by every sub-command of :mod:`wtmrc.cli`:

* **Check first.** :func:`check_output_paths` checks every output path of a
  command (not empty, not a folder, its folder exists and is writable, an
  existing file is writable, no two outputs are the same file) and
  :func:`check_input_file` every input file (exists, is a file, readable),
  before the expensive work starts. A failure is a :class:`ValueError` naming
  the option and the path (exit status 2 on the command line).
* **Replace only by a complete file.** :func:`atomic_write` writes to a
  temporary file in the target's folder and renames it into place
  (:func:`os.replace`, atomic on POSIX within one file system): a failed write
  (disk full, interrupted) leaves the previous file untouched and no partial
  file behind. :func:`write_text` is the one-call form.

The folder check uses :func:`os.access` and then creates and removes a
temporary file in the folder: :func:`os.access` says "writable" to the
super-user for almost everything, the probe file also catches a read-only
mount or ``/proc``. A write that still fails later (disk full) raises
:class:`OutputError`, which the command line reports in one line (exit 1).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator

from wtmrc.exceptions import OutputError

__all__ = ["check_output_paths", "check_output_dir", "check_input_file", "atomic_write",
           "write_text", "write_columns", "describe_os_error"]


def process_runs(pid: int) -> bool:
    """Whether a process ``pid`` exists (one of another user counts as running): for the files a process
    leaves behind it (scratch folders, a build's marker), whether their owner is still there."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def describe_os_error(exc: OSError) -> str:
    """The short reason of an :class:`OSError` (``strerror`` when there is one)."""
    return exc.strerror or str(exc) or type(exc).__name__


def _as_path(option: str, path, kind: str = "file") -> Path:
    if path is None:
        raise ValueError(f"{option} is missing: a {kind} path is required")
    try:
        text = os.fspath(path)
    except TypeError:
        raise ValueError(f"{option} must be a {kind} path, got {path!r}") from None
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text.strip():
        raise ValueError(f"{option} must not be empty: give a {kind} path")
    if "\0" in text:
        raise ValueError(f"{option} must not contain a NUL character, got {text!r}")
    return Path(text)


def _check_folder(option: str, path: Path, folder: Path) -> None:
    shown = str(path)
    if not folder.exists():
        raise ValueError(f"{option}: the folder {str(folder)!r} of {shown!r} does not exist")
    if not folder.is_dir():
        raise ValueError(f"{option}: {str(folder)!r} (the folder of {shown!r}) is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: the folder {str(folder)!r} is not writable")
    _probe(option, folder)


def _probe(option: str, folder: Path) -> None:
    """Create and remove a temporary file in ``folder``: the one check that also holds for the super-user
    (``os.access`` says yes to root, a read-only mount or /proc still refuses)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".wtmrc-probe.", dir=folder)
    except OSError as exc:
        raise ValueError(f"{option}: cannot write into the folder {str(folder)!r}: {describe_os_error(exc)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def check_output_paths(**paths) -> dict[str, Path]:
    """Check output files before any work; return them as :class:`~pathlib.Path` objects.

    Parameters
    ----------
    **paths
        ``option=path`` pairs, e.g. ``check_output_paths(**{"--csv": "a.csv"})``;
        a ``None`` path (an output that is not asked for) is skipped.

    Raises
    ------
    ValueError
        Naming the option and the path: an empty path, a path that is a
        folder or a special file (``/dev/null``, a pipe), a folder that does not exist or is not writable, an existing
        file that is not writable, or two options naming the same file.
    """
    out: dict[str, Path] = {}
    seen: dict[str, str] = {}
    for option, raw in paths.items():
        if raw is None:
            continue
        path = _as_path(option, raw)
        if path.is_dir():
            raise ValueError(f"{option} must be a file, {str(path)!r} is a folder")
        folder = path.parent if str(path.parent) else Path(".")
        _check_folder(option, path, folder)
        if path.exists() and not path.is_file():
            # a device, a pipe, a socket: renaming a new file onto it would replace it
            raise ValueError(f"{option} must be a regular file, {str(path)!r} is a special file")
        if path.exists() and not os.access(path, os.W_OK):
            raise ValueError(f"{option}: the file {str(path)!r} exists and is not writable")
        key = os.path.normcase(os.path.realpath(path))
        if key in seen:
            raise ValueError(f"{option} and {seen[key]} name the same file {str(path)!r}; give two different files")
        seen[key] = option
        out[option] = path
    return out


def check_output_dir(option: str, path) -> Path:
    """Check a folder to write into; create it (with its parents) if missing.

    Raises
    ------
    ValueError
        For an empty path, a path that is a file, a missing parent folder, or a
        folder that is not writable.
    """
    folder = _as_path(option, path, "folder")
    if folder.exists():
        if not folder.is_dir():
            raise ValueError(f"{option} must be a folder, {str(folder)!r} is a file")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ValueError(f"{option}: the folder {str(folder)!r} is not writable")
        _probe(option, folder)
        return folder
    parent = folder.parent if str(folder.parent) else Path(".")
    # the nearest existing ancestor must be a writable folder (mkdir -p creates the rest)
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{option}: {str(parent)!r} (on the way to {str(folder)!r}) is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: cannot create {str(folder)!r}: the folder {str(parent)!r} is not writable")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{option}: cannot create the folder {str(folder)!r}: {describe_os_error(exc)}") from None
    _probe(option, folder)
    return folder


def check_input_file(option: str, path, *, what: str = "the file") -> Path:
    """Check an input file: it exists, is a file (not a folder) and is readable.

    Raises
    ------
    ValueError
        Naming the option, ``what`` and the path.
    """
    p = _as_path(option, path)
    if not p.exists():
        raise ValueError(f"{option}: cannot read {what} {str(p)!r}: it does not exist")
    if p.is_dir():
        raise ValueError(f"{option}: cannot read {what} {str(p)!r}: it is a folder")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{option}: cannot read {what} {str(p)!r}: it is not readable")
    return p


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", *, encoding: str | None = "utf-8", newline: str | None = "") -> Iterator:
    """Open a temporary file next to ``path``; on success rename it to ``path``.

    Use as ``with atomic_write(p) as fh: fh.write(...)``. If the block raises
    (or the write, flush or ``fsync`` fails), the temporary file is removed,
    ``path`` keeps its previous content, and the exception propagates (an
    :class:`OSError` is re-raised as :class:`OutputError` naming ``path``).
    The new file gets the permissions a plain ``open`` would have given it.

    Parameters
    ----------
    path : str or os.PathLike
        Target file.
    mode : {'w', 'wb'}
        Text or binary.
    encoding, newline
        As for :func:`open` (text mode only).
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputError(exc.errno, f"cannot write {str(target)!r}: {describe_os_error(exc)}") from None
    try:
        kwargs = {} if mode == "wb" else {"encoding": encoding, "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(exc.errno, f"cannot write {str(target)!r}: {describe_os_error(exc)}") from None
        raise


def write_text(path, text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`); return the path."""
    with atomic_write(path, "w", encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def write_columns(path, names, columns) -> Path:
    """Write equally long columns as CSV to ``path`` atomically (see :func:`atomic_write`); return the path.

    A header row with ``names``, then one row per index; every value is written as
    :func:`repr` gives it (for a float Python's shortest round-trip representation).

    Parameters
    ----------
    path : str or os.PathLike
        Target file.
    names : sequence of str
        The header, one name per column.
    columns : sequence of sequences
        The columns (lists of Python numbers, e.g. ``array.tolist()``), in the order of ``names``.
    """
    # each column is formatted in one pass (map), then the rows joined: the same text as
    # formatting row by row, in about three quarters of the time (5000 rows x 18 columns: 0.08 s)
    rows = zip(*[list(map(repr, c)) for c in columns])
    with atomic_write(path) as fh:  # a failed write leaves any previous file as it was
        fh.write(",".join(names) + "\n")
        fh.writelines([",".join(row) + "\n" for row in rows])
    return Path(path)
