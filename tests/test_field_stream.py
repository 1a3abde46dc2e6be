"""The 2-D snapshot stream (:class:`retrogressive.io.stream.FieldStream`), written in the stepping thread or by a
thread of its own (``background=True``, the console script's ``simulate2d``): the same file, and a failure of the
writer thread reaches the run as the same one-line error, leaving nothing behind."""

from __future__ import annotations

import errno
import threading
from types import SimpleNamespace

import netCDF4
import numpy as np
import pytest

from retrogressive.cases2d import PointFailureCase, run_point_case
from retrogressive.solver2d.initial import Perturbation2D
from retrogressive.errors import OutputError
from retrogressive.io.stream import FieldStream

SMALL = PointFailureCase(cells_x=60, cells_y=30, length=0.03, width=0.015, t_end=0.05,
                         perturbation=Perturbation2D(kind="point", x=0.02, radius=2e-3))


def _contents(path):
    with netCDF4.Dataset(path) as nc:
        return nc.retrogressive_sha256, {name: np.array(nc[name][:]) for name in nc.variables}


def test_background_writes_give_the_same_file(tmp_path):
    a = run_point_case(SMALL, out=tmp_path / "a.nc")
    b = run_point_case(SMALL, out=tmp_path / "b.nc", background_writes=True)
    assert a.output.name == "a.nc" and b.output.name == "b.nc"
    checksum_a, fields_a = _contents(a.output)
    checksum_b, fields_b = _contents(b.output)
    assert checksum_a == checksum_b
    assert fields_a.keys() == fields_b.keys() and fields_a["t"].size > 3
    for name in fields_a:
        np.testing.assert_array_equal(fields_a[name], fields_b[name])
    assert not list(tmp_path.glob(".*.tmp"))
    assert not [t for t in threading.enumerate() if t.name == "retrogressive-snapshots"]


def _fake_sim(k):
    h = np.full((3, 4), 1e-3 * (1 + k))
    return SimpleNamespace(t=0.01 * k, h=h, u=np.zeros_like(h), v=np.zeros_like(h), backend="numba")


@pytest.mark.parametrize("fail_at", [0, 2])
def test_a_failing_writer_thread_raises_in_the_run_and_leaves_nothing(tmp_path, monkeypatch, fail_at):
    out = tmp_path / "s.nc"
    out.write_bytes(b"the previous output")
    original = FieldStream._write
    calls = []

    def full_disk(self, k, *args):
        calls.append(threading.current_thread().name)
        if k >= fail_at:
            raise OSError(errno.ENOSPC, "No space left on device")
        original(self, k, *args)

    monkeypatch.setattr(FieldStream, "_write", full_disk)
    stream = FieldStream(out, x=np.arange(4.0), y=np.arange(3.0), interval=0.01, x_attrs={"units": "m"},
                         y_attrs={"units": "m"}, background=True)
    with pytest.raises(OutputError, match="no space left on device writing .*s.nc"):
        stream.start(_fake_sim(0))
        for k in range(1, 50):  # the queue holds two: the failure is seen within a few snapshots
            stream(_fake_sim(k))
        stream.complete(out, attrs={}, variables={})
    stream.discard()
    assert set(calls) == {"retrogressive-snapshots"}
    assert out.read_bytes() == b"the previous output"
    assert not list(tmp_path.glob(".*.tmp"))
    assert not [t for t in threading.enumerate() if t.name == "retrogressive-snapshots"]


def test_background_stream_completes_onto_the_partial_name_after_an_interrupt(tmp_path):
    stream = FieldStream(tmp_path / "s.nc", x=np.arange(4.0), y=np.arange(3.0), interval=0.01, x_attrs={"units": "m"},
                         y_attrs={"units": "m"}, background=True)
    stream.start(_fake_sim(0))
    for k in range(1, 6):
        stream(_fake_sim(k))
    partial = stream.complete(tmp_path / "s.partial.nc", attrs={"status": "interrupted"}, variables={})
    with netCDF4.Dataset(partial) as nc:
        assert nc["t"].shape == (6,) and nc.status == "interrupted"
        np.testing.assert_array_equal(nc["h"][5], np.full((3, 4), 6e-3))
    assert not (tmp_path / "s.nc").exists() and not list(tmp_path.glob(".*.tmp"))
