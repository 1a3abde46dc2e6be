"""Reading the small text inputs (configs, material files, measurement CSVs) with bounded memory.

A path that is missing, a folder, unreadable or larger than the cap gives one
:class:`~retrogressive.errors.ConfigError` naming the file; ``/dev/zero`` is read no further than
the cap.
"""

from __future__ import annotations

import os

from ..errors import ConfigError


def read_bounded(path: str | os.PathLike, *, what: str, max_bytes: int, hint: str = "") -> bytes:
    """The bytes of ``path`` (a ``what``, e.g. "config file"), refusing files over ``max_bytes``."""
    name = os.fspath(path)
    try:
        with open(path, "rb") as f:
            raw = f.read(max_bytes + 1)
    except FileNotFoundError:
        raise ConfigError(f"{what} {name!r} does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} {name!r} is a folder") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {name!r}: {exc.strerror or exc}") from None
    if len(raw) > max_bytes:
        size = f"{max_bytes >> 20} MiB" if max_bytes >= 1 << 20 else (
            f"{max_bytes >> 10} KiB" if max_bytes >= 1 << 10 else f"{max_bytes} bytes")
        raise ConfigError(f"{what} {name!r} is larger than {size}{'; ' + hint if hint else ''}")
    return raw
