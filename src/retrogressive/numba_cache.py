"""A writable home for Numba's on-disk cache of compiled kernels, or none: never a failure; cached kernels
keyed on every kernel source they may depend on (:func:`key_on_kernel_sources`); the OpenMP wait policy of
the parallel kernels (:func:`prefer_passive_openmp`); and Numba's start without its BLAS probe in the
command line's processes (:func:`blas_probe_spared`).

The kernels are compiled with ``cache=True``.  Numba stores the machine code beside the source
(``__pycache__``) or in the user's cache folder (``~/.cache/numba``), and *refuses to define* a
cached function when neither can be written ("cannot cache function ...: no locator
available"), e.g. for a read-only installation run with a read-only HOME.  :func:`configure`
runs once when the package is imported, before Numba is, and picks in order:

1. the package's own ``__pycache__`` folders or the user's cache folder, when writable
   (Numba's defaults; nothing is changed);
2. ``retrogressive-numba-cache-UID`` in ``$TMPDIR``, ``/tmp`` or ``/var/tmp`` (via
   ``NUMBA_CACHE_DIR``), when it can be made and belongs to this user alone;
3. no cache: the kernels compile in every process (a few seconds), with one warning.

Numba keys a cached function on the SHA-256 of its own source file, but the machine code it stores holds
every function the kernel inlines or calls from other files (:mod:`.solver.cell_physics`, the one-core 2-D
row functions inlined into the parallel kernel, the slot numbers of the parameter vectors it freezes as
constants).  Edit only those files, and a kernel module left untouched would load its stale machine code.
:func:`key_on_kernel_sources`, which every kernel module calls before it defines a kernel, makes the key of
each of the package's cached kernels cover the source of all its kernel sub-packages
(:data:`KERNEL_SOURCES`): any edit there recompiles them all, and nothing else does.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import stat
import sys
import tempfile
import warnings
from collections.abc import Iterator
from pathlib import Path

_PACKAGE = Path(__file__).parent
_CACHED_SOURCES = ("solver", "solver2d", "exact")
"""Sub-packages holding ``cache=True`` kernels."""
KERNEL_SOURCES = ("solver", "solver2d", "exact", "friction")
"""Sub-packages whose source the compiled kernels may hold (the kernels, the per-cell physics, the parameter
slots, the compiled friction laws): the key of every cached kernel of the package covers them all."""

mode: str | None = None
"""What :func:`configure` chose: "default", the fallback folder, or "uncached"."""


class NumbaCacheWarning(UserWarning):
    """No folder can hold Numba's cache; kernels are compiled afresh in every process."""


def _writable(folder: Path) -> bool:
    """True if ``folder`` exists or can be created, and a file can be created in it (Numba's own test)."""
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


def _user_cache_folder() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")) / "numba"


def _private(folder: Path) -> bool:
    """The fallback folder is used only if this user owns it and nobody else can write to it."""
    try:
        info = folder.lstat()
    except OSError:
        return False
    return stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid() and not info.st_mode & 0o022


def configure(*, force: bool = False) -> str:
    """Choose where Numba caches (see the module docstring); return the choice.  Idempotent unless ``force``."""
    global mode
    if mode is not None and not force:
        return mode
    user_dir = os.environ.get("NUMBA_CACHE_DIR")
    if user_dir and _writable(Path(user_dir)):
        mode = "default"
        return mode
    if all(_writable(_PACKAGE / sub / "__pycache__") for sub in _CACHED_SOURCES) or _writable(_user_cache_folder()):
        mode = "default"
        return mode
    temporary = [os.environ.get(name) for name in ("TMPDIR", "TEMP", "TMP")] + ["/tmp", "/var/tmp"]
    for base in dict.fromkeys(t for t in temporary if t):  # never the working folder, unlike tempfile
        fallback = Path(base) / f"retrogressive-numba-cache-{os.getuid()}"
        try:
            if not fallback.exists():
                fallback.mkdir(mode=0o700)
        except OSError:
            continue
        if _private(fallback) and _writable(fallback):
            _use_cache_dir(str(fallback))
            mode = str(fallback)
            return mode
    _disable_caching()
    warnings.warn(
        "no writable folder for Numba's cache (the package folder, ~/.cache and the temporary folder are "
        "read-only); the kernels are compiled afresh in this process (a few seconds). Set NUMBA_CACHE_DIR "
        "to a writable folder to cache them.", NumbaCacheWarning, stacklevel=2)
    mode = "uncached"
    return mode


def _use_cache_dir(folder: str) -> None:
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:  # already imported: its config has read the environment
        import numba

        numba.config.CACHE_DIR = folder


def _disable_caching() -> None:
    """Make ``cache=True`` a no-op: a dispatcher then compiles in memory only."""
    os.environ.pop("NUMBA_CACHE_DIR", None)
    from numba.core import dispatcher

    dispatcher.Dispatcher.enable_caching = lambda self: None  # type: ignore[method-assign]


def _in_kernel_sources(path: str | os.PathLike) -> bool:
    """True for a file of one of :data:`KERNEL_SOURCES` (not for the generated modules of laws of one's own,
    which :mod:`.solver.law_cache` keys itself)."""
    try:
        parts = Path(path).resolve().relative_to(_package_resolved()).parts
    except (OSError, ValueError):
        return False
    return len(parts) >= 2 and parts[0] in KERNEL_SOURCES


@functools.lru_cache(maxsize=None)
def _package_resolved() -> Path:
    return _PACKAGE.resolve()


@functools.lru_cache(maxsize=1)
def kernel_sources_digest() -> bytes:
    """SHA-256 of the name and bytes of every ``.py`` file of :data:`KERNEL_SOURCES` (read once per process)."""
    digest = hashlib.sha256()
    for sub in KERNEL_SOURCES:
        for path in sorted((_PACKAGE / sub).rglob("*.py")):
            digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0")
            try:
                digest.update(path.read_bytes() + b"\0")
            except OSError as exc:  # a file removed or made unreadable meanwhile: still a key, never a failure
                digest.update(f"unreadable: {exc.errno}".encode() + b"\0")
    return digest.digest()


def key_on_kernel_sources() -> None:
    """Key Numba's cache of the package's kernels on all of :data:`KERNEL_SOURCES` (module docstring).

    Puts, in front of Numba's cache locators, subclasses of its three file-backed ones (a ``NUMBA_CACHE_DIR``,
    the source tree's ``__pycache__``, the user's cache folder) that take only the package's kernel files and
    add :func:`kernel_sources_digest` to the file's own stamp; the folders and file names are Numba's.  Must run
    before the first ``cache=True`` function is defined (Numba picks the locator then); idempotent.  If Numba's
    caching module lacks what this needs (another Numba version), Numba's own keys are kept."""
    try:
        from numba.core import caching

        impl = caching.CacheImpl
        bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator)
        classes = list(impl._locator_classes)
    except (ImportError, AttributeError):
        return
    if any(getattr(cls, "keyed_on_kernel_sources", False) for cls in classes):
        return

    def keyed(base):
        class Locator(base):
            keyed_on_kernel_sources = True

            @classmethod
            def from_function(cls, py_func, py_file):
                if not _in_kernel_sources(py_file):
                    return None
                return super().from_function(py_func, py_file)

            def get_source_stamp(self):
                return super().get_source_stamp(), kernel_sources_digest()

        Locator.__name__ = Locator.__qualname__ = f"KernelSources{base.__name__}"
        return Locator

    impl._locator_classes = [keyed(base) for base in bases if base in classes] + classes


def prefer_passive_openmp() -> None:
    """Let the OpenMP threads of the ``numba-parallel`` kernels sleep at barriers instead of spinning, unless
    ``OMP_WAIT_POLICY`` is set already (the user's choice is kept).  Called when a parallel kernel module is
    imported, before Numba starts its threads (the OpenMP runtime reads the variable then; once it runs, this
    changes nothing).  Spinning threads cost 2–10× on a machine whose other cores are busy, and on a quiet 2-core
    machine the 2-D kernel ran 1.54× one core's speed spinning against 1.75× passive at 10⁶ cells
    (docs/explanation/performance.md)."""
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


spare_blas_probe = False
"""Set by the console script (:func:`retrogressive.cli.run`), whose process compiles and runs the package's
kernels only: none of them calls BLAS or LAPACK.  Off in every other process (a program, a notebook, a test),
where code of the user's own may."""


@contextlib.contextmanager
def blas_probe_spared() -> Iterator[None]:
    """The first load of a kernel, without Numba's probe for scipy's BLAS, where :data:`spare_blas_probe` is set.

    When the first kernel of a process is loaded, Numba builds its array registry (``numba.np.arraymath``), which
    imports ``scipy.linalg.cython_blas`` to learn whether ``np.dot`` can be compiled.  That import runs
    ``scipy.linalg``'s whole ``__init__``: 0.15–0.2 s of a 0.6–1.2 s start with scipy 1.17 and numpy 2.4
    (docs/explanation/performance.md), for a capability no kernel of ours uses.  Here the import fails at once
    (``sys.modules["scipy.linalg"] = None``), so Numba records that BLAS is absent, for this process only, and
    ``scipy.linalg`` imports normally again afterwards.  A no-op where the flag is off, where Numba's registry is
    built already, or where ``scipy.linalg`` is imported already (the probe then costs nothing)."""
    if not spare_blas_probe or "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        yield
        return
    sys.modules["scipy.linalg"] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        if "scipy.linalg" in sys.modules and sys.modules["scipy.linalg"] is None:
            del sys.modules["scipy.linalg"]
