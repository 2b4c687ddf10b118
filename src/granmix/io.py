"""Small I/O helpers shared by the commands: atomic writes of text, JSON and NPZ files.

Every write goes to a temporary file in the target's folder and is moved over the target with
``os.replace``, so a reader sees the old file or the new one, never half a file (an
interrupted or failed write, e.g. a full disk, removes the temporary file and leaves the old
file as it was). Missing parent folders are created.

File modes: a new file gets the mode an ordinary ``open()`` gives it, ``0o666 & ~umask``
(``-rw-r--r--`` under the usual umask 022); a file that already exists keeps its mode. (The
temporary file of ``tempfile.mkstemp`` is 0600; it is changed before the rename.)

A target that exists and is not a regular file (a terminal, a pipe, ``/dev/null``,
``/dev/full``) is written in place, since replacing it would put a regular file where the
device was. Every ``OSError`` of a write comes out as :class:`WriteError` naming the target
path (not the temporary file) and the reason.
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_text", "atomic_write_json", "atomic_write_npz", "atomic_write_stream",
           "atomic_write_bytes", "to_jsonable", "WriteError", "file_mode", "make_folder",
           "use_writable_numba_cache"]


class WriteError(OSError):
    """A file could not be written: ``filename`` is the target, ``strerror`` the reason
    (``errno`` that of the underlying error)."""

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (/proc/self/status),
    else by setting and restoring it once."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode of a file created now by ``open(path, "w")``: ``0o666 & ~umask``."""
    return 0o666 & ~_umask()


def _error(exc: OSError, path: Path, detail: str = "") -> WriteError:
    reason = exc.strerror or str(exc) or type(exc).__name__
    return WriteError(exc.errno, reason + detail, str(path))


def make_folder(path: str | os.PathLike) -> Path:
    """Create the folder ``path`` and its parents (if missing); :class:`WriteError` if not
    possible (read-only or missing parent, permission, a file in the way)."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        where = exc.filename if exc.filename is not None else path
        raise _error(exc, path, f" (cannot create the folder {os.fsdecode(where)})") from exc
    return path


def _atomic(path: str | os.PathLike, write) -> Path:
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise _error(exc, path) from exc
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise WriteError(21, "it is a directory", str(path))
    if st is not None and not stat.S_ISREG(st.st_mode):
        try:  # a device or pipe: write in place, never replace it by a regular file
            with open(path, "wb") as fh:
                write(fh)
                fh.flush()
        except OSError as exc:
            raise _error(exc, path) from exc
        return path
    try:
        make_folder(path.parent)
    except WriteError as exc:
        raise WriteError(exc.errno, exc.strerror, str(path)) from exc
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _error(exc, path) from exc
    try:
        os.fchmod(fd, stat.S_IMODE(st.st_mode) if st is not None else file_mode())
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, WriteError):
            raise _error(exc, path) from exc
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file and ``os.replace`` (never half-written)."""
    return _atomic(path, lambda fh: fh.write(text.encode("utf-8")))


def atomic_write_stream(path: str | os.PathLike, writer) -> Path:
    """Atomically write the text that ``writer(stream)`` writes to a text stream, as it comes
    (constant memory for output of any length; UTF-8, newlines as written)."""
    import io as _io

    def write(fh):
        text = _io.TextIOWrapper(fh, encoding="utf-8", newline="")
        try:
            writer(text)
            text.flush()
        finally:
            text.detach()  # leave the binary file to _atomic (fsync, close)

    return _atomic(path, write)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file and ``os.replace``."""
    return _atomic(path, lambda fh: fh.write(data))


def atomic_write_json(path: str | os.PathLike, data: Any) -> Path:
    """Atomically write ``data`` as indented JSON (NaN written as null)."""
    return atomic_write_text(path, json.dumps(to_jsonable(data), indent=2) + "\n")


def atomic_write_npz(path: str | os.PathLike, **arrays: np.ndarray) -> Path:
    """Atomically write arrays with ``numpy.savez``."""
    named: dict[str, Any] = dict(arrays)  # savez's keywords are the array names
    return _atomic(path, lambda fh: np.savez(fh, **named))


def to_jsonable(obj: Any) -> Any:
    """``obj`` in plain JSON types: the one NaN -> null cleaning of every JSON granmix writes.

    dicts (keys as strings), lists and tuples, numpy arrays and scalars, objects with an
    ``as_dict()`` method (estimates, run configurations); NaN and +-inf become None (JSON
    null), so the output is strict JSON.
    """
    if hasattr(obj, "as_dict") and callable(obj.as_dict):
        return to_jsonable(obj.as_dict())
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, np.str_):
        return str(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return None if (f != f or f in (float("inf"), float("-inf"))) else f
    return obj


def use_writable_numba_cache(module_file: str) -> None:
    """Give numba a writable cache folder before it is imported (call it at the top of a
    module of ``njit(cache=True)`` kernels, with that module's ``__file__``).

    With the package folder read-only (a system-wide install) and no writable ``~/.cache``,
    ``njit(cache=True)`` raises at import, before the command line can report anything. Then
    the cache goes to a per-user folder in the temporary directory (``NUMBA_CACHE_DIR``, if
    set, is kept)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    here = os.path.dirname(os.path.abspath(module_file))
    in_tree = os.path.join(here, "__pycache__")
    user = os.path.join(os.path.expanduser("~"), ".cache")
    for folder in (in_tree, here, user, os.path.expanduser("~")):
        if os.path.isdir(folder) and os.access(folder, os.W_OK | os.X_OK):
            return
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(),
                                                 f"granmix-numba-cache-{uid}")
