"""The one reader of every input file: configs (TOML), material files, CSVs, fields, store records, frames.

Every file a command reads goes through here, with the same limits, each failure one
:class:`~retrogressive.errors.ConfigError` naming the file (exit status 2 on the command line):

* **regular files only**: a FIFO, a device, a socket or a folder is refused.  The file is opened
  with ``O_NONBLOCK`` and checked with ``fstat`` *before* a byte is read, so a FIFO with no writer
  or ``/dev/zero`` never hangs or fills memory (:func:`open_regular`, :func:`check_regular`);
* **a size cap** per kind of file (:data:`LIMITS`); nothing beyond the cap is read;
* **UTF-8 text** with no NUL bytes, for the text formats;
* **TOML nesting** at most :data:`MAX_TOML_DEPTH` deep (a config has one level of ``[sections]``),
  checked before parsing, so a hostile file cannot exhaust the recursion;
* **CSV**: at most :data:`MAX_CSV_FIELD` characters in a cell and :data:`MAX_CSV_ROWS` rows;
* **a time bound on parsing** follows from these caps: the largest accepted TOML (1 MiB, depth 8)
  parses in well under a second, and the largest CSV (:data:`MAX_CSV_ROWS` rows) is what ``fit``
  handles in seconds (see docs/reference/security.md);
* **paths inside a config** resolve relative to the config's own folder (:func:`resolve_beside`).

Nothing here imports numpy, xarray or netCDF, so the module is light to import.
"""

from __future__ import annotations

import csv
import io
import json
import os
import stat
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError

__all__ = [
    "LIMITS", "MAX_TOML_DEPTH", "MAX_CSV_FIELD", "MAX_CSV_ROWS", "MAX_FRAMES", "open_regular", "check_regular",
    "read_bytes", "read_text", "read_toml", "parse_toml", "toml_depth", "read_csv", "read_json",
    "resolve_beside", "human_size",
]

LIMITS: dict[str, int] = {
    "config file": 1 << 20,
    "sweep config": 1 << 20,
    "material file": 1 << 16,
    "data file": 16 << 20,
    "scans file": 512 << 20,
    "thickness field": 2 << 30,
    "store record": 1 << 20,
    "image": 256 << 20,
    "video": 64 << 30,
    "file": 1 << 20,
}
"""The largest file read of each kind (bytes).  A config is a few hundred bytes; a measurement CSV a few KiB."""

MAX_TOML_DEPTH = 8
"""Deepest nesting of brackets and braces accepted in a TOML file (a config has sections one level deep)."""
MAX_CSV_FIELD = 1024
"""Most characters in one CSV cell (a cell holds a number or a word)."""
MAX_CSV_ROWS = 100_000
"""Most data rows in a CSV (a material data set holds tens to thousands of points)."""
MAX_FRAMES = 1_000_000
"""Most images in a frame folder."""

_KINDS = {stat.S_IFIFO: "a FIFO (named pipe)", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFSOCK: "a socket", stat.S_IFDIR: "a folder", stat.S_IFLNK: "a symbolic link"}


def human_size(n: int) -> str:
    for unit, scale in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n} bytes"


def _kind_of(mode: int) -> str:
    return _KINDS.get(stat.S_IFMT(mode), "not a regular file")


def _cap(what: str, max_bytes: int | None) -> int:
    return LIMITS.get(what, LIMITS["file"]) if max_bytes is None else max_bytes


def open_regular(path: str | os.PathLike, *, what: str = "file") -> int:
    """A read-only descriptor of ``path``, refused (ConfigError) unless it is a regular file.

    ``O_NONBLOCK`` makes opening a FIFO with no writer return at once; ``fstat`` then tells what
    was opened, before anything is read.  The caller closes the descriptor.
    """
    name = os.fspath(path)
    if not str(name).strip():
        raise ConfigError(f"{what} name {name!r} is empty")
    try:
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        if str(name) == "-":  # the shell's convention for standard input, which no reader takes
            raise ConfigError(f"{what} '-': reading standard input is not supported; give a file name") from None
        raise ConfigError(f"{what} {name!r} does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} {name!r} is a folder; give a file") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {name!r}: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{what} {name!r} is {_kind_of(info.st_mode)}, not a regular file; "
                              f"give a file")
        os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return fd


def check_regular(path: str | os.PathLike, *, what: str = "file", max_bytes: int | None = None) -> Path:
    """Check that ``path`` is an existing regular file no larger than the cap, for readers (netCDF,
    images, videos) that open the file themselves.  Returns it as a Path."""
    fd = open_regular(path, what=what)
    try:
        size = os.fstat(fd).st_size
    finally:
        os.close(fd)
    cap = _cap(what, max_bytes)
    if size > cap:
        raise ConfigError(f"{what} {os.fspath(path)!r} is {human_size(size)}, larger than the "
                          f"{human_size(cap)} accepted")
    return Path(path)


def read_bytes(path: str | os.PathLike, *, what: str = "file", max_bytes: int | None = None, hint: str = "") -> bytes:
    """The bytes of the regular file ``path``, at most the cap for ``what`` (nothing beyond it is read)."""
    cap = _cap(what, max_bytes)
    fd = open_regular(path, what=what)
    try:
        with os.fdopen(fd, "rb", closefd=True) as fh:
            raw = fh.read(cap + 1)
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {os.fspath(path)!r}: {exc.strerror or exc}") from None
    if len(raw) > cap:
        raise ConfigError(f"{what} {os.fspath(path)!r} is larger than {human_size(cap)}"
                          f"{'; ' + hint if hint else ''}")
    return raw


def read_text(path: str | os.PathLike, *, what: str = "file", max_bytes: int | None = None, hint: str = "",
              bom: bool = False) -> str:
    """The UTF-8 text of ``path`` (no NUL bytes), under the cap; ``bom`` accepts a leading byte-order mark."""
    name = os.fspath(path)
    raw = read_bytes(path, what=what, max_bytes=max_bytes, hint=hint)
    try:
        text = raw.decode("utf-8-sig" if bom else "utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what} {name!r} is not UTF-8 text (byte {exc.start}: "
                          f"{raw[exc.start:exc.start + 1]!r}){'; ' + hint if hint else ''}") from None
    if "\x00" in text:
        raise ConfigError(f"{what} {name!r} contains NUL bytes; it must be a text file")
    return text


def toml_depth(text: str) -> int:
    """An upper bound of the bracket nesting (brackets in strings and comments counted too: a safe over-estimate)."""
    depth = deepest = 0
    for char in text:
        if char in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
        elif char in "]}":
            depth = max(depth - 1, 0)
    return deepest


def parse_toml(text: str, *, source: str, what: str = "config file", max_depth: int = MAX_TOML_DEPTH) -> dict[str, Any]:
    """Parse TOML text with the nesting bound; a one-line ConfigError names ``source`` on any fault."""
    if toml_depth(text) > max_depth:
        raise ConfigError(f"{what} {source!r} nests brackets more than {max_depth} deep; "
                          f"a config has one level of [sections]")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{what} {source!r} is not valid TOML: {exc}") from None
    except (RecursionError, MemoryError):
        raise ConfigError(f"{what} {source!r} nests too deeply to read") from None


def read_toml(path: str | os.PathLike, *, what: str = "config file", max_bytes: int | None = None,
              hint: str = "a config is a short TOML text file") -> dict[str, Any]:
    """Read and parse a TOML file with every limit of this module."""
    text = read_text(path, what=what, max_bytes=max_bytes, hint=hint)
    return parse_toml(text, source=os.fspath(path), what=what)


def read_json(path: str | os.PathLike, *, what: str = "store record", max_bytes: int | None = None) -> Any:
    """Read and parse a JSON file (a store record) with the size, type and encoding limits."""
    text = read_text(path, what=what, max_bytes=max_bytes)
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise ConfigError(f"{what} {os.fspath(path)!r} is not valid JSON: {exc}") from None


@dataclass(frozen=True)
class CsvRow:
    """One non-blank, non-comment CSV line: its 1-based line number and its stripped cells."""

    line: int
    cells: list[str]


def read_csv(text: str, *, source: str, max_field: int = MAX_CSV_FIELD, max_rows: int = MAX_CSV_ROWS) -> list[CsvRow]:
    """Split CSV ``text`` into rows, skipping blank lines and ``#`` comments, with the field and row caps.

    The first row returned is the header; at most ``max_rows`` rows may follow it.
    """
    rows: list[CsvRow] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if len(rows) > max_rows:
            raise ConfigError(f"{source}: more than {max_rows} data rows; split the file (a material data set "
                              f"holds tens to thousands of points)")
        if len(line) > max_field * 64:
            raise ConfigError(f"{source} row {number}: the line is {len(line)} characters long; a row holds a few "
                              f"short cells")
        try:
            cells = next(csv.reader(io.StringIO(line)))
        except csv.Error as exc:
            raise ConfigError(f"{source} row {number}: not valid CSV ({exc})") from None
        except StopIteration:
            continue
        for column, cell in enumerate(cells, start=1):
            if len(cell) > max_field:
                raise ConfigError(f"{source} row {number}, cell {column}: {len(cell)} characters, more than "
                                  f"{max_field}; a cell holds a number or a word")
        rows.append(CsvRow(number, [c.strip() for c in cells]))
    return rows


def resolve_beside(value: str, config: str | os.PathLike | None, *, key: str) -> Path:
    """A path named in a config (``key``), resolved relative to the config's own folder.

    An absolute path is taken as it is (a config can name any file its user can read; see
    docs/reference/security.md).  With no config file (``config`` None, e.g. a mapping given to
    the API), a relative path is relative to the working folder.
    """
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(f"{config or 'config'}: {key} = {value!r} must be a non-empty path")
    target = Path(value).expanduser()
    if target.is_absolute() or config is None:
        return target
    return Path(config).parent / target
