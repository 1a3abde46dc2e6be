"""Snapshots streamed to a netCDF file as a run goes, so that large 2-D runs keep little in memory.

:class:`FieldStream` is a stepping-loop callback: at ``start`` it creates a temporary file beside
the target (``.NAME.PID-RANDOM.tmp``, the convention of :mod:`.atomic`), and every ``interval``
seconds it appends h, u and v on (t, y, x).  Nothing reaches the target name until
:meth:`FieldStream.complete` adds the run's diagnostics and attributes, stamps the checksum of
:func:`.netcdf.data_checksum` (computed by reading the open file back variable by variable) and renames
the file into place; :meth:`FieldStream.discard` removes it.  A run that stops early completes
onto the ``.partial.nc`` name instead, so an existing output is never touched.

With ``background=True`` the snapshots are written, compressed and flushed by a thread of their own while the
stepping goes on (the 2-D kernels release the GIL, and so does the netCDF library): in the console script's
default ``simulate2d`` that takes the snapshots' writing (0.07 s, timed in process) and the compression otherwise
done when the file is completed (0.085 s) off the stepping thread.  The netCDF-C library is not thread-safe, so this is
only for a process where no other thread uses netCDF during the run; the stream's own calls never overlap (the
thread is joined before the file is completed or discarded).
"""

from __future__ import annotations

import hashlib
import os
import queue
import threading
from pathlib import Path

import numpy as np

from ..errors import OutputError
from . import cf
from ..contract.guard import deferred_interrupts, temporary_beside
from ..contract.guard import PRODUCER_ATTRIBUTE

FIELDS = {
    "h": {"long_name": "flow thickness", "units": "m"},
    "u": {"long_name": "depth-averaged downslope velocity", "units": "m s-1"},
    "v": {"long_name": "depth-averaged cross-slope velocity", "units": "m s-1"},
}


def _attr(value):
    if isinstance(value, bool):
        return int(value)
    if value is None:
        return ""
    return value


class FieldStream:
    """Callback writing h, u, v every ``interval`` s (and at the start and the finish) to a temporary netCDF file."""

    def __init__(self, target: str | os.PathLike, *, x: np.ndarray, y: np.ndarray, interval: float | None,
                 x_attrs: dict, y_attrs: dict, complevel: int = 1, background: bool = False):
        from ..solver.callbacks import check_interval

        check_interval(interval, "FieldStream")
        self.target = Path(target)
        self.interval = interval
        self.x, self.y = np.asarray(x), np.asarray(y)
        self.x_attrs, self.y_attrs = x_attrs, y_attrs
        self.complevel = complevel
        self.times: list[float] = []
        self.backend: str = ""
        """The backend of the last snapshot's run (written as the file's ``backend``; see complete())."""
        self.tmp: Path | None = None
        self._nc = None
        self.background = bool(background)
        self._queue: queue.Queue | None = None
        self._writer: threading.Thread | None = None
        self._write_error: BaseException | None = None

    # -- callback protocol -------------------------------------------------------------------
    def start(self, sim) -> None:
        with deferred_interrupts():  # a Ctrl-C while the file is made leaves no half-made temporary behind
            self._start(sim)

    def _start(self, sim) -> None:
        import netCDF4

        self.tmp = temporary_beside(self.target)
        try:
            nc = netCDF4.Dataset(self.tmp, "w", format="NETCDF4")
            nc.createDimension("t", None)
            nc.createDimension("y", self.y.size)
            nc.createDimension("x", self.x.size)
            for name, values, attrs in (("x", self.x, self.x_attrs), ("y", self.y, self.y_attrs)):
                var = nc.createVariable(name, "f8", (name,), fill_value=False)  # CF: no _FillValue on coordinates
                var[:] = values
                var.setncatts(cf.coordinate_attributes(name) | attrs)
            tv = nc.createVariable("t", "f8", ("t",), fill_value=False)
            tv.setncatts(cf.coordinate_attributes("t") | {"long_name": "time", "units": "s"})
            chunk = (1, self.y.size, self.x.size)
            for name, attrs in FIELDS.items():
                var = nc.createVariable(name, "f8", ("t", "y", "x"), zlib=True, complevel=self.complevel,
                                        chunksizes=chunk)
                var.setncatts(attrs)
        except (OSError, RuntimeError) as exc:
            self.discard()
            raise OutputError(f"cannot write {str(self.target)!r}: {getattr(exc, 'strerror', None) or exc}") from None
        self._nc = nc
        if self.background:
            self._queue = queue.Queue(maxsize=2)  # at most two snapshots wait: the memory stays bounded
            self._writer = threading.Thread(target=self._write_queued, name="retrogressive-snapshots", daemon=True)
            self._writer.start()
        self._take(sim)

    def __call__(self, sim) -> None:
        self._take(sim)

    def finish(self, sim, status: str) -> None:
        if self._nc is not None and (not self.times or sim.t > self.times[-1]):
            self._take(sim)

    def _take(self, sim) -> None:
        k = len(self.times)
        # Ctrl-C is held back while a snapshot is written (or queued): t, h, u and v then always have the same length
        with deferred_interrupts():
            if self._queue is not None:
                self._raise_write_error()
                self._queue.put((k, float(sim.t), np.array(sim.h), np.array(sim.u), np.array(sim.v)))
            else:
                try:
                    self._write(k, sim.t, sim.h, sim.u, sim.v)  # no sync per snapshot: the file is a temporary
                except (OSError, RuntimeError) as exc:
                    raise OutputError(_write_failure(self.target, exc)) from None
            self.times.append(float(sim.t))
            self.backend = getattr(sim, "backend", "") or self.backend

    def _write(self, k: int, t, h, u, v) -> None:
        self._nc["t"][k] = t
        self._nc["h"][k] = h
        self._nc["u"][k] = u
        self._nc["v"][k] = v

    def _write_queued(self) -> None:
        """The writer thread: each queued snapshot written and flushed (compressed) at once, until ``None``.  After a
        failure it keeps taking snapshots off the queue, unwritten, so that the stepping never blocks on it."""
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._write_error is None:
                try:
                    self._write(*item)
                    self._nc.sync()  # compress now, in this thread, not all at once when the file is completed
                except BaseException as exc:  # noqa: BLE001 - handed to the stepping thread, which raises it
                    self._write_error = exc

    def _raise_write_error(self) -> None:
        exc = self._write_error
        if exc is not None:
            if isinstance(exc, (OSError, RuntimeError)):
                raise OutputError(_write_failure(self.target, exc)) from None
            raise exc

    def _join_writer(self) -> None:
        """Wait until every queued snapshot is written and stop the writer thread (no-op without one)."""
        if self._writer is not None:
            self._queue.put(None)
            self._writer.join()
            self._writer = None
            self._queue = None

    # -- the end -----------------------------------------------------------------------------
    def complete(self, target: str | os.PathLike, *, attrs: dict, variables: dict[str, tuple]) -> Path:
        """Add ``variables`` (name -> (dims, values, attrs); dims among t, y, x or a new one named after the
        variable's own coordinate as ``("t_diag",)``) and the global ``attrs``, stamp the checksum, close
        and rename onto ``target``.  Ctrl-C is held back meanwhile."""
        from .. import __version__

        target = Path(target)
        with deferred_interrupts():
            self._join_writer()
            if self._write_error is not None:
                self.discard()
                self._raise_write_error()
            try:
                nc = self._nc
                for name, (dims, values, var_attrs) in variables.items():
                    for dim, size in zip(dims, np.shape(values)):
                        if dim not in nc.dimensions:
                            nc.createDimension(dim, size)
                    values = np.asarray(values)
                    dtype = "i1" if values.dtype == np.bool_ else values.dtype.str.lstrip("<>=|")
                    coordinate = dims == (name,)
                    var = nc.createVariable(name, dtype, dims, zlib=True, complevel=self.complevel,
                                            **({"fill_value": False} if coordinate else {}))
                    var[:] = values.astype(np.int8) if values.dtype == np.bool_ else values
                    var.setncatts((cf.coordinate_attributes(name) if coordinate else {}) | var_attrs)
                nc.setncatts({k: _attr(v) for k, v in attrs.items()})
                if self.backend:  # what ran, which differs from the requested backend after a numpy fallback
                    nc.setncattr("backend", self.backend)
                nc.setncatts(cf.global_attributes(attrs))
                nc.setncattr(PRODUCER_ATTRIBUTE, __version__)
                nc.sync()
                # read back from the open file (no second open): the checksum is of what HDF5 stores
                nc.setncattr("retrogressive_sha256", _dataset_checksum(nc))
                nc.close()
                self._nc = None
                os.replace(self.tmp, target)
                self.tmp = None
            except (OSError, RuntimeError) as exc:
                self.discard()
                raise OutputError(_write_failure(target, exc)) from None
        return target

    def discard(self) -> None:
        """Close and remove the temporary file (an existing target is never touched)."""
        with deferred_interrupts():  # the writer thread finishes its snapshot first: the file is closed whole
            self._join_writer()
        if self._nc is not None:
            try:
                self._nc.close()
            except (OSError, RuntimeError):
                pass
            self._nc = None
        if self.tmp is not None:
            try:
                self.tmp.unlink()
            except OSError:
                pass
            self.tmp = None


def _dataset_checksum(nc) -> str:
    """:func:`.netcdf.data_checksum` of an open netCDF4 dataset, read one variable (and time slice) at a time."""
    digest = hashlib.sha256()
    nc.set_auto_mask(False)
    for name in sorted(nc.variables):
        var = nc.variables[name]
        dtype = np.dtype(var.dtype)
        digest.update(f"{name}|{dtype.str}|{tuple(var.shape)}|".encode())
        if var.ndim == 3:
            for k in range(var.shape[0]):
                digest.update(np.ascontiguousarray(var[k]).tobytes())
        else:
            digest.update(np.ascontiguousarray(var[:]).tobytes())
    return digest.hexdigest()


def _write_failure(target: Path, exc: BaseException) -> str:
    import errno
    import shutil

    text = getattr(exc, "strerror", None) or str(exc)
    try:
        free = shutil.disk_usage(target.parent if str(target.parent) else ".").free
    except OSError:
        free = None
    # the HDF5 library reports a full disk only as "NetCDF: HDF error"
    if ("No space" in text or getattr(exc, "errno", None) in (errno.ENOSPC, errno.EDQUOT)
            or (free is not None and free < 1 << 20 and "HDF error" in text)):
        where = f" ({free} bytes free)" if free is not None else ""
        return f"no space left on device writing {str(target)!r}{where}; free some space or write elsewhere"
    return f"cannot write {str(target)!r}: {text}"
