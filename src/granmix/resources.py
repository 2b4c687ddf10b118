"""Memory budget: estimate before allocating, refuse in one line (issue 14).

Every computation whose memory grows with its input (order-N brackets, parameter grids, DSMC
particle arrays) estimates its peak before it allocates and calls :func:`check_memory`, which
raises :class:`ResourceError` (a :class:`~granmix.mixture.ParameterError`, so the command line
prints one ``error: ...`` line and exits 2) when the estimate exceeds the budget.

The budget is the memory available to this process, the smaller of

* the kernel's ``MemAvailable`` (``/proc/meminfo``; elsewhere the free physical pages), and
* what the address-space limit (``ulimit -v``, ``RLIMIT_AS``) leaves above the current size,

unless :func:`set_memory_budget` (the ``--max-memory`` option of the commands) or the
environment variable ``GRANMIX_MAX_MEMORY`` sets it. Sizes are written as ``500M``, ``8G``,
``1.5T`` or a number of bytes.
"""

from __future__ import annotations

import os
import re

from .mixture import ParameterError

__all__ = ["ResourceError", "available_memory", "memory_budget", "set_memory_budget",
           "check_memory", "format_bytes", "parse_size"]

_UNITS = {"": 1, "B": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}

#: the budget set by :func:`set_memory_budget` (None: what is available)
_budget: int | None = None


class ResourceError(ParameterError):
    """A computation would need more memory than the budget allows."""


def parse_size(text: str | int | float) -> int:
    """Bytes of ``"500M"``, ``"8G"``, ``"1.5T"``, ``"123456"`` (binary units, case-insensitive;
    a trailing ``B``/``iB`` is allowed)."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value, unit = float(text), ""
    else:
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([kKmMgGtT]?)(i?[bB])?\s*",
                         str(text))
        if m is None:
            raise ParameterError(f"max_memory must be a size such as 500M, 8G or 1.5T, "
                                 f"got {text!r}")
        value, unit = float(m.group(1)), m.group(2).upper()
    if not (value > 0 and value < float("inf")):
        raise ParameterError(f"max_memory must be a positive size, got {text!r}")
    return int(value * _UNITS[unit])


def format_bytes(n: float) -> str:
    """``n`` bytes as ``"1.2 GB"`` (binary multiples, one decimal below 10)."""
    n = float(n)
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if n < 1024 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "B" or n >= 10 else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def _meminfo_available() -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _address_space_left() -> int | None:
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):
        return None
    if soft == resource.RLIM_INFINITY or soft < 0:
        return None
    size = 0
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    size = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    return max(0, soft - size)


def available_memory() -> int | None:
    """Bytes this process can still allocate (None if the system does not say)."""
    values = [v for v in (_meminfo_available(), _address_space_left()) if v is not None]
    return min(values) if values else None


def set_memory_budget(size: str | int | float | None) -> int | None:
    """Set the budget of :func:`check_memory` (a size, see :func:`parse_size`); None: back to
    the available memory (or ``GRANMIX_MAX_MEMORY``). Returns the previous setting (bytes or
    None), which can be passed back to restore it."""
    global _budget
    previous = _budget
    _budget = None if size is None else parse_size(size)
    return previous


def memory_budget() -> tuple[int | None, str]:
    """(bytes, where the number comes from): the --max-memory value, GRANMIX_MAX_MEMORY, or
    the available memory."""
    if _budget is not None:
        return _budget, "--max-memory"
    env = os.environ.get("GRANMIX_MAX_MEMORY")
    if env:
        return parse_size(env), "GRANMIX_MAX_MEMORY"
    return available_memory(), "available"


def check_memory(need: float, what: str, hint: str = "") -> None:
    """Raise :class:`ResourceError` if ``what`` needs more than the budget.

    The message is one line: ``<what> needs about <need> of memory (<source> <budget>; set
    --max-memory to change); <hint>``.
    """
    budget, source = memory_budget()
    if budget is None or need <= budget:
        return
    text = (f"{what} needs about {format_bytes(need)} of memory ({source} "
            f"{format_bytes(budget)}; --max-memory or GRANMIX_MAX_MEMORY sets the budget)")
    raise ResourceError(text + (f"; {hint}" if hint else ""))
