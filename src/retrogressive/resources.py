"""Memory needed by a run against memory available, checked before anything is allocated."""

from __future__ import annotations

import os

from .errors import ResourceError

BYTES_PER_CELL_SOLVER = 8 * 16
"""float64 arrays per cell the stepper holds: state h, hū, their copies and the kernels' work arrays."""


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (MemAvailable, capped by a cgroup limit); None if unknown."""
    available = None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    available = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    if available is None:
        try:
            available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            return None
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit_file, encoding="ascii") as fh:
                text = fh.read().strip()
            if text == "max":
                continue
            with open(usage_file, encoding="ascii") as fh:
                used = int(fh.read().strip())
            available = min(available, max(int(text) - used, 0))
        except (OSError, ValueError):
            continue
    return available


def format_bytes(n: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} bytes"


def require_memory(needed: float, *, what: str) -> None:
    """Raise :class:`~retrogressive.errors.ResourceError` if ``needed`` bytes exceed the memory available."""
    available = available_memory()
    if available is not None and needed > available:
        raise ResourceError(f"{what} needs about {format_bytes(needed)} of memory, but only "
                            f"{format_bytes(available)} is available; use fewer cells, a shorter t_end or longer output intervals")
