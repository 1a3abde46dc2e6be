"""Output targets, checked before any work: writable folder, no foreign file replaced, one writer at a time.

A command that writes ``--out`` calls :func:`check_output_file` (or :func:`check_output_dir`)
before it computes anything, and holds :class:`OutputLock` while it runs, so that

* an empty name, a folder in place of a file, or a read-only folder fail in a second, not after
  the run;
* an existing file is replaced only if this package wrote it (its netCDF global attribute
  :data:`PRODUCER_ATTRIBUTE`), or with ``force``;
* a second run with the same target fails fast instead of silently overwriting the first.
"""

from __future__ import annotations

import errno
import fcntl
import os
import tempfile
from pathlib import Path

from ..errors import OutputError

PRODUCER_ATTRIBUTE = "retrogressive_version"
"""Global attribute that every netCDF file written by :func:`~retrogressive.io.write_netcdf` carries."""

_NETCDF_MAGIC = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05")


def is_own_file(path: str | os.PathLike) -> bool:
    """True if ``path`` is a netCDF file that carries :data:`PRODUCER_ATTRIBUTE` (written by this package)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError:
        return False
    if not any(head.startswith(magic) for magic in _NETCDF_MAGIC):
        return False
    try:
        import netCDF4

        with netCDF4.Dataset(path, "r") as nc:
            return PRODUCER_ATTRIBUTE in nc.ncattrs()
    except Exception:  # a damaged or foreign file: not ours
        return False


def _probe_folder(folder: Path, what: str) -> None:
    """Create (with parents) and write a scratch file in ``folder``, or raise OutputError saying why not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{what}: {str(folder)!r} exists and is not a folder") from None
    except OSError as exc:
        raise OutputError(f"{what}: cannot create the folder {str(folder)!r}: {exc.strerror or exc}") from None
    if not folder.is_dir():
        raise OutputError(f"{what}: {str(folder)!r} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".retrogressive-probe-"):
            pass
    except OSError as exc:
        reason = exc.strerror or str(exc)
        if exc.errno == errno.EROFS:
            reason = "read-only file system"
        raise OutputError(f"{what}: cannot write to the folder {str(folder)!r} ({reason})") from None


def check_output_file(path: str | os.PathLike, *, force: bool = False, what: str = "--out") -> Path:
    """Check that ``path`` can be written and may be replaced; return it as a Path.

    Raises :class:`~retrogressive.errors.OutputError` for an empty name, a folder, a folder that
    cannot be written, or an existing file that this package did not write (unless ``force``).
    """
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError(f"{what} {text!r} is empty; give a file name such as run.nc")
    target = Path(text)
    if target.is_dir():
        raise OutputError(f"{what} {text!r} is a folder; give a file name such as {os.path.join(text, 'run.nc')}")
    _probe_folder(target.parent if str(target.parent) else Path("."), what)
    if target.exists() or target.is_symlink():
        if not target.is_file():
            raise OutputError(f"{what} {text!r} exists and is not a regular file")
        if not force and not is_own_file(target):
            raise OutputError(
                f"{what} {text!r} exists and was not written by retrogressive; "
                f"pass --force to replace it, or choose another name"
            )
    return target


def check_output_dir(path: str | os.PathLike, *, what: str = "--out") -> Path:
    """Check that the folder ``path`` exists or can be created, and can be written; return it."""
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError(f"{what} {text!r} is empty; give a folder name such as retrogressive-output")
    folder = Path(text)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{what} {text!r} exists and is not a folder")
    _probe_folder(folder, what)
    return folder


class OutputLock:
    """An exclusive, non-blocking lock on an output target, held by a ``with`` block.

    The lock is ``flock`` on ``.NAME.lock`` beside the target (a folder target: inside it); the
    kernel releases it when the process dies, so a killed run never leaves the target locked.
    A second process fails at once with :class:`~retrogressive.errors.OutputError`.
    """

    def __init__(self, target: str | os.PathLike, *, what: str = "--out", inside: bool = False):
        target = Path(target)
        self.target = target
        self.what = what
        self.path = target / ".retrogressive.lock" if inside else target.with_name(f".{target.name}.lock")
        self._fd: int | None = None

    def __enter__(self) -> "OutputLock":
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise OutputError(f"{self.what}: cannot create the lock file {str(self.path)!r}: "
                                  f"{exc.strerror or exc}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = _read_pid(fd)
                os.close(fd)
                who = f"another retrogressive run (pid {owner})" if owner else "another retrogressive run"
                raise OutputError(
                    f"{self.what} {str(self.target)!r} is being written by {who}; "
                    f"wait for it to finish or choose another {self.what}"
                ) from None
            # The holder before us may have unlinked the file after we opened it: lock the live one.
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def __exit__(self, *exc_info) -> None:
        if self._fd is None:
            return
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        return int(text) if text.isdigit() else None
    except OSError:
        return None
