"""The resumable store of a sweep: one small JSON record per finished point, written atomically.

Layout of ``STORE`` (by default ``sweep.points/`` beside ``sweep.nc``)::

    STORE/sweep.json            the spec's digest and canonical form (written first)
    STORE/a012-h003.json        the record of angle index 12, thickness index 3

A point's file appears (by rename) only when its record is complete, so a sweep killed at any
moment — even by SIGKILL — leaves only whole records behind, and a rerun redoes exactly the
missing points.  Every record carries a SHA-256 of its content (``record_sha256``) and is read by
the one reader (:func:`retrogressive.contract.reader.read_json`: a regular file, size-capped,
UTF-8); a record that is damaged, edited by hand, of the wrong type or without a checksum is not
used: its point is recomputed and the run says so in a note (:attr:`PointStore.rejected`).  A store made by a different configuration (another digest) is refused with the
settings that differ, never mixed into.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, Iterator

from ..errors import ConfigError
from ..contract.guard import atomic_path
from .spec import SweepSpec

__all__ = ["PointStore", "default_store_path"]

SPEC_FILE = "sweep.json"


def default_store_path(out: str | os.PathLike) -> Path:
    """``sweep.nc`` → ``sweep.points`` (the store sits next to the output)."""
    out = Path(out)
    return out.with_name(out.stem + ".points") if out.suffix else out.with_name(out.name + ".points")


def _flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    """Nested canonical form → {"case.friction.kappa": "1.0", ...} (the dataclass "fields" level dropped)."""
    if isinstance(data, dict):
        items: dict[str, Any] = {}
        for k, v in data.items():
            items.update(_flatten(v, prefix if k == "fields" else (f"{prefix}.{k}" if prefix else k)))
        return items
    return {prefix: data}


def _describe_difference(old: dict[str, Any], new: dict[str, Any], limit: int = 4) -> str:
    a, b = _flatten(old), _flatten(new)
    keys = sorted(set(a) | set(b))
    diffs = []
    for key in keys:
        if a.get(key) != b.get(key):
            shown = key.removeprefix("case.")
            va, vb = a.get(key, "absent"), b.get(key, "absent")
            if isinstance(va, list) or isinstance(vb, list):
                diffs.append(f"{shown} (a different axis)")
            else:
                diffs.append(f"{shown} {va} -> {vb}")
    more = f" and {len(diffs) - limit} more" if len(diffs) > limit else ""
    return ", ".join(diffs[:limit]) + more


CHECKSUM_KEY = "record_sha256"
"""Key of the SHA-256 over a record's canonical JSON (every other key, sorted), stamped by :meth:`PointStore.write`."""


def record_checksum(record: dict[str, Any]) -> str:
    """SHA-256 (hex) of ``record`` without its checksum key, as canonical JSON."""
    body = {k: v for k, v in record.items() if k != CHECKSUM_KEY}
    return hashlib.sha256(json.dumps(body, allow_nan=False, sort_keys=True).encode()).hexdigest()


def _type_problem(record: dict[str, Any]) -> str:
    """Why ``record`` cannot be used (a field of the wrong type), or ''."""
    from .record import NUMERIC_FIELDS, OUTCOMES, TEXT_FIELDS

    for key in NUMERIC_FIELDS + ("zeta", "h0", "angle_deg"):
        value = record.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            return f"{key} = {value!r} is not a number"
    for key in TEXT_FIELDS:
        value = record.get(key)
        if value is not None and not isinstance(value, str):
            return f"{key} = {value!r} is not text"
    if record.get("outcome") not in OUTCOMES:
        return f"outcome = {record.get('outcome')!r} is not one of {', '.join(OUTCOMES)}"
    return ""


class PointStore:
    """A folder of per-point records for one spec (see the module docstring)."""

    def __init__(self, path: Path, spec: SweepSpec):
        self.path = Path(path)
        self.spec = spec
        self.digest = spec.digest()
        self.rejected: dict[str, str] = {}
        """Record files found but not used (file name -> reason); their points are recomputed."""

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, path: str | os.PathLike, spec: SweepSpec) -> "PointStore":
        """Open (or create) the store at ``path`` for ``spec``; refuse one made by another configuration."""
        path = Path(path)
        if path.exists() and not path.is_dir():
            raise ConfigError(f"the sweep store {str(path)!r} exists and is not a folder; remove it or choose another --out")
        store = cls(path, spec)
        spec_file = path / SPEC_FILE
        if spec_file.exists():
            from ..contract.reader import read_json

            try:
                stored = read_json(spec_file, what="sweep store spec")
                if not isinstance(stored, dict):
                    raise ValueError("not a JSON object")
            except (ConfigError, ValueError) as exc:
                raise ConfigError(f"the sweep store {str(path)!r} has an unreadable {SPEC_FILE} ({exc}); "
                                  f"remove the folder to start afresh") from None
            if not isinstance(stored.get("digest"), str):  # "{}" or another program's sweep.json: no store of ours
                raise ConfigError(f"the folder {str(path)!r} holds a {SPEC_FILE} that is not a retrogressive sweep "
                                  f"store's (it has no digest); choose another --store (or --out), or remove it")
            if stored.get("digest") != store.digest:
                raise ConfigError(
                    f"the sweep store {str(path)!r} holds points of a different configuration (digest "
                    f"{stored.get('digest')} vs {store.digest}; differs in: "
                    f"{_describe_difference(stored.get('spec', {}), spec.canonical())}); it is never mixed in: "
                    f"rerun with the original settings to resume it, or choose another --out (or delete the folder)"
                )
        else:
            if not path.parent.is_dir():  # outputs never create folders (contract.guard)
                raise ConfigError(f"the sweep store {str(path)!r}: the folder {str(path.parent)!r} does not exist; "
                                  f"create it first")
            try:
                path.mkdir(exist_ok=True)
                with atomic_path(spec_file) as tmp:
                    tmp.write_text(json.dumps({"digest": store.digest, "spec": spec.canonical()}, indent=1))
            except OSError as exc:
                raise ConfigError(f"cannot create the sweep store {str(path)!r}: {exc.strerror or exc}") from None
        return store

    # ------------------------------------------------------------------ points
    def point_path(self, i: int, j: int) -> Path:
        return self.path / f"a{i:03d}-h{j:03d}.json"

    def write(self, record: dict[str, Any]) -> None:
        """Store one finished point (atomically: the file appears whole or not at all), with its checksum."""
        if record.get("digest") != self.digest:
            raise ValueError(f"record of digest {record.get('digest')} written to a store of digest {self.digest}")
        record = {k: v for k, v in record.items() if k != CHECKSUM_KEY}
        record[CHECKSUM_KEY] = record_checksum(record)
        text = json.dumps(record, allow_nan=False, sort_keys=True)
        with atomic_path(self.point_path(record["i"], record["j"])) as tmp:
            tmp.write_text(text)

    def read(self, i: int, j: int) -> dict[str, Any] | None:
        """The stored record of point (i, j), or None if it is missing or not a whole, intact record of this spec.

        A record file that exists but fails (unreadable, not a regular file, a wrong type, a checksum
        that does not match: edited or damaged) is listed in :attr:`rejected` with the reason, and is
        recomputed by the next run.
        """
        from ..contract.reader import read_json

        path = self.point_path(i, j)
        if not os.path.lexists(path):
            return None
        try:
            record = read_json(path, what="store record")
        except ConfigError as exc:
            return self._reject(path, str(exc).split(": ", 1)[-1])
        if not isinstance(record, dict):
            return self._reject(path, "not a JSON object")
        if (record.get("digest") != self.digest or record.get("i") != i or record.get("j") != j
                or record.get("h0") != self.spec.h0s[j]):
            return self._reject(path, "of another point or configuration")
        stored = record.get(CHECKSUM_KEY)
        if not isinstance(stored, str) or stored != record_checksum(record):
            return self._reject(path, "no checksum" if stored is None else "checksum does not match (edited or damaged)")
        problem = _type_problem(record)
        if problem:
            return self._reject(path, problem)
        return {k: v for k, v in record.items() if k != CHECKSUM_KEY}

    def _reject(self, path: Path, reason: str) -> None:
        self.rejected[path.name] = reason
        return None

    def missing(self) -> list[tuple[int, int]]:
        """The points of the spec with no whole stored record, angle-major."""
        return [(i, j) for i, j in self.spec.indices() if self.read(i, j) is None]

    def records(self) -> Iterator[dict[str, Any]]:
        for i, j in self.spec.indices():
            record = self.read(i, j)
            if record is not None:
                yield record

    def remove_stale_temporaries(self) -> int:
        """Delete temporary files left by a killed writer; returns how many."""
        count = 0
        for tmp in self.path.glob(".*.tmp"):
            try:
                tmp.unlink()
                count += 1
            except OSError:
                pass
        return count
