"""The one output guard of every file a command writes.

* **Checked before any work** (:func:`check_output_file`, :func:`check_output_dir`): an empty
  name, a folder in place of a file, a missing or read-only parent folder fail in a second, not
  after the run.  **A missing parent folder is an error naming it**: ``--out`` never creates
  folders (``simulate --out /nonexistent/dir/x.nc`` must not make ``/nonexistent``).  An output
  that *is* a folder (``reproduce --out DIR``, a movie of PNG frames) may itself be created, but
  only inside a folder that exists.
* **No foreign file replaced**: an existing file is replaced only if this package wrote it
  (:func:`is_own_file`: a netCDF file with the :data:`PRODUCER_ATTRIBUTE`, or any other file
  carrying :data:`MARKER` near its start: figures, material files, scan CSVs, movies), or with
  ``--force``.
* **Atomic writes** (:func:`atomic_path`): a temporary ``.NAME.PID-RANDOM.tmp`` beside the
  target, renamed over it when complete; temporaries of dead processes are removed by the next
  write (:func:`remove_stale_temporaries`).
* **One writer at a time** (:class:`OutputLock`): ``flock`` on ``.NAME.lock`` beside the target,
  opened with ``O_NOFOLLOW`` relative to the folder's descriptor and checked with ``fstat`` to
  be a regular file with one link, so a lock name planted as a symlink (or a hard link) to
  another file is refused and that file is never touched.
* **Ctrl-C** (:func:`deferred_interrupts`, :func:`interrupt_once`, :func:`interrupt_requested`):
  a file that must not be lost is written with SIGINT held back; a command that saves a partial
  result stops at the first Ctrl-C and ignores the later ones.

Nothing here imports numpy, xarray or netCDF at import time.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import re
import secrets
import signal
import stat
import tempfile
import threading
import time
from pathlib import Path
from typing import Iterator

from ..errors import OutputError

__all__ = [
    "PRODUCER_ATTRIBUTE", "MARKER", "is_own_file", "check_output_file", "check_output_dir", "check_parent",
    "check_folder_contents",
    "OutputLock", "atomic_path", "temporary_beside", "remove_stale_temporaries", "deferred_interrupts",
    "interrupt_once", "interrupt_requested", "raise_interrupt", "quiet_unraisable", "StopOnInterrupt",
]

PRODUCER_ATTRIBUTE = "retrogressive_version"
"""Global attribute that every netCDF file written by :func:`~retrogressive.io.write_netcdf` carries."""
MARKER = b"retrogressive"
"""Bytes that every non-netCDF file this package writes carries near its start (figure metadata,
the header comment of a material file or a scan CSV, the comment tag of a movie)."""

_NETCDF_MAGIC = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05")
_MARKER_SPAN = 1 << 16
_STALE_UNKNOWN_OWNER_S = 3600.0
"""Temporaries of the older ``.NAME.XXXXXXXX.tmp`` form (no pid) are removed once this old (s)."""


# ------------------------------------------------------------------------------------ own files
def is_own_file(path: str | os.PathLike) -> bool:
    """True if ``path`` was written by this package: a netCDF file with :data:`PRODUCER_ATTRIBUTE`, or
    another regular file with :data:`MARKER` in its first or last 64 KiB."""
    path = Path(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            return False
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        try:
            head = os.read(fd, _MARKER_SPAN)
        finally:
            os.close(fd)
    except OSError:
        return False
    if MARKER not in head and info.st_size > _MARKER_SPAN:  # PDF and MP4 keep their metadata at the end
        try:
            with open(path, "rb") as fh:
                fh.seek(max(info.st_size - _MARKER_SPAN, 0))
                head += fh.read(_MARKER_SPAN)
        except OSError:
            return False
    if any(head.startswith(magic) for magic in _NETCDF_MAGIC):
        try:
            import netCDF4

            with netCDF4.Dataset(path, "r") as nc:
                return PRODUCER_ATTRIBUTE in nc.ncattrs()
        except Exception:  # a damaged or foreign file: not ours
            return False
    return MARKER in head


def _folder_of(target: Path) -> Path:
    return target.parent if str(target.parent) else Path(".")


def check_parent(target: str | os.PathLike, what: str = "--out") -> Path:
    """The folder that will hold ``target``: it must exist, be a folder and be writable (never created)."""
    folder = _folder_of(Path(target))
    try:
        info = os.stat(folder)
    except FileNotFoundError:
        missing = folder
        while not missing.parent.exists() and missing.parent != missing:
            missing = missing.parent
        raise OutputError(f"{what} {os.fspath(target)!r}: the folder {str(missing)!r} does not exist; "
                          f"create it first (outputs never create folders)") from None
    except OSError as exc:
        raise OutputError(f"{what} {os.fspath(target)!r}: cannot use the folder {str(folder)!r}: "
                          f"{exc.strerror or exc}") from None
    if not stat.S_ISDIR(info.st_mode):
        raise OutputError(f"{what} {os.fspath(target)!r}: {str(folder)!r} is not a folder")
    try:  # the only sure test (os.access says yes to root even on a read-only mount): make a file there
        with tempfile.TemporaryFile(dir=folder, prefix=".retrogressive-probe-"):
            pass
    except OSError as exc:
        reason = "read-only file system" if exc.errno == errno.EROFS else (exc.strerror or str(exc))
        raise OutputError(f"{what}: cannot write to the folder {str(folder)!r} ({reason})") from None
    return folder


def check_output_file(path: str | os.PathLike, *, force: bool = False, what: str = "--out") -> Path:
    """Check that the file ``path`` can be written and may be replaced; return it as a Path.

    Raises :class:`~retrogressive.errors.OutputError` for an empty name, a folder, a missing or
    unwritable parent folder, something that is not a regular file, or an existing file that this
    package did not write (unless ``force``).
    """
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError(f"{what} {text!r} is empty; give a file name")
    if str(text) == "-":  # the shell's convention for standard output: a file named '-' would surprise
        raise OutputError(f"{what} '-': writing to standard output is not supported; give a file name "
                          f"(./- for a file of that name)")
    target = Path(text)
    if target.is_dir():
        raise OutputError(f"{what} {text!r} is a folder; give a file name inside it")
    check_parent(target, what)
    if target.exists() or target.is_symlink():
        if target.is_symlink() or not target.is_file():
            kind = "a symbolic link" if target.is_symlink() else "not a regular file"
            raise OutputError(f"{what} {text!r} exists and is {kind}; remove it or choose another name")
        if not force and not is_own_file(target):
            raise OutputError(f"{what} {text!r} exists and was not written by retrogressive; "
                              f"pass --force to replace it, or choose another name")
    return target


def check_output_dir(path: str | os.PathLike, *, what: str = "--out", force: bool = True,
                     create: bool = True) -> Path:
    """Check the output folder ``path``: it exists (and is writable), or its parent does and it can be
    made (with ``create``, made now, one level only).  Without ``force`` an existing non-empty folder
    is refused."""
    text = os.fspath(path)
    if not str(text).strip():
        raise OutputError(f"{what} {text!r} is empty; give a folder name")
    if str(text) == "-":
        raise OutputError(f"{what} '-': writing to standard output is not supported; give a folder name")
    folder = Path(text)
    if folder.is_symlink() and not folder.is_dir():
        raise OutputError(f"{what} {text!r} is a symbolic link to no folder")
    if folder.exists():
        if not folder.is_dir():
            raise OutputError(f"{what} {text!r} exists and is not a folder")
        if not force and any(folder.iterdir()):
            raise OutputError(f"{what} {text!r} exists and is not empty; give a new folder or pass --force")
        check_parent(folder / "x", what)
        return folder
    check_parent(folder, what)
    if create:
        try:
            folder.mkdir()
        except OSError as exc:
            raise OutputError(f"{what}: cannot create the folder {text!r}: {exc.strerror or exc}") from None
    return folder


REDRAWN_SUFFIXES = (".png", ".pdf", ".svg", ".gif", ".mp4")
"""The kinds of file a command redraws into the subfolders that :func:`check_folder_contents` checks."""


def check_folder_contents(folder: str | os.PathLike, *, files: tuple[str, ...] = (), folders: tuple[str, ...] = (),
                          what: str = "--out", accept: frozenset[str] = frozenset()) -> None:
    """Refuse, before any work, an output folder that holds a file of another program where a command writes.

    ``files`` are names inside ``folder`` that the command (re)writes; ``folders`` are subfolders into which it
    redraws figures and movies (``reproduce``'s figures/ and movies/): their files of those kinds
    (:data:`REDRAWN_SUFFIXES`) are checked, any other file there (a note of the user's) is left alone.  Each that exists must be a regular file that
    this package wrote (:func:`is_own_file`), or one of ``accept`` (paths relative to ``folder`` that a record
    of ours lists, e.g. the movies of an earlier version, which carried no mark); anything else is an
    :class:`OutputError` naming it, and nothing is written.  The caches a command recomputes itself (``reproduce``'s data/) are not checked here.
    """
    folder = Path(folder)
    candidates = [folder / name for name in files]
    for sub in folders:
        path = folder / sub
        if path.is_symlink():  # writes stay inside the folder the user named: point that folder elsewhere instead
            raise OutputError(f"{what} {str(folder)!r}: {str(path)!r} is a symbolic link, and this command writes only "
                              f"into real folders inside {what}; remove the link, or give {what} the folder you "
                              f"want the output in (it may itself be a link)")
        if path.exists() and not path.is_dir():
            raise OutputError(f"{what} {str(folder)!r}: {str(path)!r} must be a folder (this command writes into "
                              f"it); remove it or choose another {what}")
        if path.is_dir():
            candidates += sorted(p for p in path.iterdir()
                                 if not p.name.startswith(".") and p.suffix.lower() in REDRAWN_SUFFIXES)
    for path in candidates:
        if not (path.exists() or path.is_symlink()):
            continue
        if path.is_symlink() or not path.is_file():
            kind = "a symbolic link" if path.is_symlink() else "not a regular file"
            raise OutputError(f"{what} {str(folder)!r}: {str(path)!r} is {kind}; remove it or choose another {what}")
        if not is_own_file(path) and path.relative_to(folder).as_posix() not in accept:
            where = ("this command writes that file" if path.parent == folder else
                     f"this command redraws its figures and movies into {str(path.parent)!r} and does not mix them "
                     f"with another program's")
            raise OutputError(f"{what} {str(folder)!r}: {str(path)!r} was not written by retrogressive, and {where}; "
                              f"move it away or choose another {what}")


# ------------------------------------------------------------------------------------ the lock
class OutputLock:
    """An exclusive, non-blocking lock on an output target, held by a ``with`` block.

    The lock is ``flock`` on ``.NAME.lock`` beside the target (a folder target: inside it); the
    kernel releases it when the process dies, so a killed run never leaves the target locked.
    The lock file is opened relative to the folder's descriptor with ``O_NOFOLLOW``, and
    ``fstat`` must show a regular file with a single link owned by this user: a symlink or hard
    link planted under the lock's name is refused, and the file it points to is never written.
    A second process fails at once with :class:`~retrogressive.errors.OutputError`.
    """

    def __init__(self, target: str | os.PathLike, *, what: str = "--out", inside: bool = False):
        target = Path(target)
        self.target = target
        self.what = what
        self.path = target / ".retrogressive.lock" if inside else target.with_name(f".{target.name}.lock")
        self._fd: int | None = None
        self._dir_fd: int | None = None

    def _refuse(self, why: str) -> OutputError:
        return OutputError(f"{self.what}: the lock file {str(self.path)!r} {why}; remove it and run again")

    def __enter__(self) -> "OutputLock":
        folder, name = _folder_of(self.path), self.path.name
        try:
            dir_fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0))
        except OSError as exc:
            raise OutputError(f"{self.what}: cannot open the folder {str(folder)!r}: {exc.strerror or exc}") from None
        flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
        try:
            while True:
                try:
                    fd = os.open(name, flags, 0o644, dir_fd=dir_fd)
                except OSError as exc:
                    if exc.errno == errno.ELOOP:
                        raise self._refuse("is a symbolic link") from None
                    raise OutputError(f"{self.what}: cannot create the lock file {str(self.path)!r}: "
                                      f"{exc.strerror or exc}") from None
                info = os.fstat(fd)
                if not stat.S_ISREG(info.st_mode) or info.st_nlink != 1 or info.st_uid != os.geteuid():
                    os.close(fd)
                    kind = ("is not a regular file" if not stat.S_ISREG(info.st_mode) else
                            "has another name (a hard link)" if info.st_nlink != 1 else "belongs to another user")
                    raise self._refuse(kind)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    owner = _read_pid(fd)
                    os.close(fd)
                    who = f"another retrogressive run (pid {owner})" if owner else "another retrogressive run"
                    raise OutputError(f"{self.what} {str(self.target)!r} is being written by {who}; "
                                      f"wait for it to finish or choose another {self.what}") from None
                # The holder before us may have unlinked the file after we opened it: lock the live one.
                try:
                    same = os.fstat(fd).st_ino == os.stat(name, dir_fd=dir_fd, follow_symlinks=False).st_ino
                except FileNotFoundError:
                    same = False
                if same:
                    break
                os.close(fd)
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except BaseException:
            os.close(dir_fd)
            raise
        self._fd, self._dir_fd = fd, dir_fd
        return self

    def __exit__(self, *exc_info) -> None:
        if self._fd is None:
            return
        try:
            if os.fstat(self._fd).st_ino == os.stat(self.path.name, dir_fd=self._dir_fd, follow_symlinks=False).st_ino:
                os.unlink(self.path.name, dir_fd=self._dir_fd)
        except OSError:
            pass
        os.close(self._fd)
        os.close(self._dir_fd)
        self._fd = self._dir_fd = None


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        return int(text) if text.isdigit() else None
    except OSError:
        return None


# ------------------------------------------------------------------------------------ atomic writes
def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def remove_stale_temporaries(target: str | os.PathLike) -> list[Path]:
    """Remove ``.NAME.*.tmp`` files beside ``target`` left by processes that no longer run; return them."""
    target = Path(target)
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.(?:(\d+)-)?[A-Za-z0-9_]+\.tmp$")
    removed: list[Path] = []
    try:
        entries = list(os.scandir(_folder_of(target)))
    except OSError:
        return removed
    now = time.time()
    for entry in entries:
        match = pattern.match(entry.name)
        if not match:
            continue
        try:
            if match.group(1) is not None:
                stale = not _pid_alive(int(match.group(1)))
            else:
                stale = now - entry.stat(follow_symlinks=False).st_mtime > _STALE_UNKNOWN_OWNER_S
            if stale:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def temporary_beside(target: str | os.PathLike) -> Path:
    """Create (empty, usual permissions) and return a new temporary ``.NAME.PID-RANDOM.tmp`` beside ``target``,
    after removing the stale ones; the caller renames it onto ``target`` or removes it.  The folder must
    exist (outputs never create folders)."""
    target = Path(target)
    folder = _folder_of(target)
    if not folder.is_dir():
        raise OutputError(f"cannot write {str(target)!r}: the folder {str(folder)!r} does not exist "
                          f"(outputs never create folders)")
    remove_stale_temporaries(target)
    while True:
        tmp_path = target.with_name(f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")
        try:
            fd = os.open(tmp_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
            break
        except FileExistsError:
            continue
    os.close(fd)
    os.chmod(tmp_path, 0o666 & ~_umask())
    return tmp_path


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success rename it onto ``target``.

    On any error (Ctrl-C included) the temporary file is removed and an existing ``target`` is left untouched.
    """
    target = Path(target)
    tmp_path = temporary_beside(target)
    umask = _umask()
    try:
        yield tmp_path
        if tmp_path.exists():
            os.chmod(tmp_path, 0o666 & ~umask)  # writers that recreate the file
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


# ------------------------------------------------------------------------------------ Ctrl-C
_deferring = 0
_interrupted: list[int] = []
"""Signals caught by :func:`interrupt_once` in this process (see :func:`interrupt_requested`)."""


@contextlib.contextmanager
def deferred_interrupts() -> Iterator[list[int]]:
    """Hold SIGINT and SIGTERM back for the duration of the block, then act on them.

    The signals that arrive meanwhile are collected in the yielded list; after the block each one
    held is passed to the handler that was in place before (so a plain SIGINT then raises
    :class:`KeyboardInterrupt`, and one under :func:`interrupt_once` that is already stopping is
    ignored).  Nested blocks hold until the outermost ends.  Outside the main thread (where
    Python cannot set handlers) this does nothing.
    """
    global _deferring
    held: list[int] = []
    if threading.current_thread() is not threading.main_thread() or _deferring:
        yield held
        return
    previous = {}

    def hold(signum, frame):  # noqa: ARG001
        held.append(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        previous[signum] = signal.signal(signum, hold)
    _deferring += 1
    try:
        yield held
    finally:
        _deferring -= 1
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    for signum in dict.fromkeys(held):
        handler = previous[signum]
        if callable(handler):
            handler(signum, None)
        elif handler == signal.SIG_DFL:
            signal.raise_signal(signum)


@contextlib.contextmanager
def interrupt_once() -> Iterator[None]:
    """The first Ctrl-C (SIGINT) raises :class:`KeyboardInterrupt`; later ones are ignored, also after the block.

    A command that saves a partial result on interrupt runs under this, so that repeated Ctrl-C
    cannot interrupt the save.  A Ctrl-C whose :class:`KeyboardInterrupt` was swallowed (raised
    inside a callback of C code, e.g. Numba's cache loader, which prints "Exception ignored")
    is still remembered: :func:`interrupt_requested` says so, and :class:`StopOnInterrupt`
    raises it again at the next step.  Outside the main thread this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _interrupted:  # a Ctrl-C came before (and its exception was swallowed): stop before the run starts
        raise KeyboardInterrupt
    stopping: list[int] = []

    def first_only(signum, frame):  # noqa: ARG001
        if not stopping:
            stopping.append(signum)
            _interrupted.append(signum)
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, first_only)
    try:
        yield
    finally:
        if not stopping:  # after a Ctrl-C the process is on its way out: later ones stay ignored
            signal.signal(signal.SIGINT, previous)


def raise_interrupt(signum, frame):  # noqa: ARG001
    """The command's SIGINT handler outside :func:`interrupt_once`: remember the Ctrl-C, then raise
    :class:`KeyboardInterrupt` (so that a Ctrl-C whose exception is swallowed is still honoured)."""
    _interrupted.append(signum)
    raise KeyboardInterrupt


def quiet_unraisable(previous):
    """A ``sys.unraisablehook`` that remembers a :class:`KeyboardInterrupt` raised where Python cannot
    propagate it (a callback of C code, e.g. Numba's cache loader; Python would print "Exception ignored"
    with a traceback and go on) instead of printing it; other exceptions go to ``previous``."""

    def hook(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _interrupted.append(signal.SIGINT)
            return
        previous(unraisable)

    return hook


def interrupt_requested() -> bool:
    """True once a Ctrl-C was caught by :func:`interrupt_once` in this process."""
    return bool(_interrupted)


class StopOnInterrupt:
    """A stepping-loop callback that raises :class:`KeyboardInterrupt` if a Ctrl-C was caught but its
    exception was lost (see :func:`interrupt_once`), so that the run stops with its state intact."""

    def __init__(self, interval: float | None = None):
        self.interval = interval
        """Seconds of simulated time between checks (give the run's diagnostic interval: no extra stops)."""

    def start(self, sim) -> None:  # noqa: ARG002
        self._check()

    def __call__(self, sim) -> None:  # noqa: ARG002
        self._check()

    def finish(self, sim, status: str) -> None:  # noqa: ARG002
        pass  # the run is ending anyway; the command checks interrupt_requested() after it

    @staticmethod
    def _check() -> None:
        if _interrupted:
            raise KeyboardInterrupt
