"""The one JSON writer of every ``--json`` (the conventions of ``docs/reference/json.md``).

- Every number is SI (metres, seconds, m/s, m²/s, radians) unless its key ends in ``_deg``
  (degrees).  One quantity has one key everywhere: ``wave_speed`` (the upslope speed of the
  failure front, m/s, positive upslope), ``surface_speed`` (u_s, m/s), ``angle_deg``, ``h0``, ...
- A value that does not exist is ``null``, with a sibling ``<key>_reason`` string saying why.
  :func:`missing` builds the pair;
  :func:`fill_reasons` adds the reasons to a record that lacks them.
- An infinite value is the JSON string ``"inf"`` or ``"-inf"`` (so ``float(v)`` reads it back and
  "unbounded" is told apart from "undefined"); NaN, which has no meaning to carry, is ``null``.
- numpy scalars and arrays become Python numbers and lists; tuples become lists.

Imports only the standard library.
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any, Mapping


_REAL_STDOUT: list[Any] = []


def json_stream() -> Any:
    """Where the one JSON document goes: the command's real standard output, also while :func:`stdout_to_stderr`
    sends everything else printed there (a law of one's own that prints) to stderr."""
    return _REAL_STDOUT[-1] if _REAL_STDOUT else sys.stdout


class stdout_to_stderr:
    """While a command runs with --json, anything else printed on stdout (a ``print`` in a law of one's own, a
    library's chatter) goes to stderr, so that stdout holds the JSON document alone; :func:`json_stream` is the
    real stdout."""

    def __enter__(self) -> "stdout_to_stderr":
        _REAL_STDOUT.append(sys.stdout)
        self._saved = sys.stdout
        sys.stdout = sys.stderr
        return self

    def __exit__(self, *exc_info: Any) -> None:
        sys.stdout = self._saved
        _REAL_STDOUT.pop()


def missing(key: str, reason: str) -> dict[str, Any]:
    """``{key: None, key + "_reason": reason}``: a value that does not exist, and why."""
    return {key: None, f"{key}_reason": str(reason)}


def json_value(value: Any) -> Any:
    """``value`` as JSON-ready Python data under the rules above (recursively)."""
    if isinstance(value, Mapping):
        return {str(k): json_value(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_value(v) for v in value]
    if isinstance(value, (str, bool)) or value is None:
        return value
    if hasattr(value, "tolist") and callable(value.tolist) and not isinstance(value, (int, float)):
        return json_value(value.tolist())  # numpy arrays and scalars
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return float(value)  # a float subclass (e.g. Degrees) as a plain float
    if isinstance(value, int):
        return int(value)
    if hasattr(value, "__fspath__"):
        return str(value.__fspath__())
    return value


def fill_reasons(record: Mapping[str, Any], reasons: Mapping[str, str]) -> dict[str, Any]:
    """``record`` with ``<key>_reason`` set from ``reasons`` for every key whose value is None or NaN."""
    out = dict(record)
    for key, reason in reasons.items():
        value = out.get(key)
        if value is None or (isinstance(value, float) and math.isnan(value)):
            out[key] = None
            out.setdefault(f"{key}_reason", reason)
    return out


def to_json(record: Mapping[str, Any], *, indent: int | None = 2) -> str:
    """``record`` as one JSON document under the rules above (never a bare NaN or Infinity)."""
    return json.dumps(json_value(record), indent=indent, allow_nan=False, ensure_ascii=False)


def emit(record: Mapping[str, Any], *, indent: int | None = 2, file: Any = None) -> None:
    """Print ``record`` as JSON (one document, then a newline) on stdout or ``file``."""
    stream = json_stream() if file is None else file
    stream.write(to_json(record, indent=indent) + "\n")
    stream.flush()


def rename_keys(record: Mapping[str, Any], names: Mapping[str, str]) -> dict[str, Any]:
    """``record`` with keys renamed by ``names`` (``<old>_reason`` follows ``<old>``), the order kept."""
    out: dict[str, Any] = {}
    for key, value in record.items():
        new = names.get(key)
        if new is None and key.endswith("_reason") and key[:-7] in names:
            new = names[key[:-7]] + "_reason"
        out[new or key] = value
    return out


def _is_null(value: Any) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def complete_reasons(record: Mapping[str, Any], related: Mapping[str, str] | None = None) -> dict[str, Any]:
    """``record`` with a ``<key>_reason`` for every null ``key`` that lacks one, in nested tables too.

    The reason comes from ``related[key]``: a key holding a string (its text), a key whose
    ``_reason`` applies, or a sentence (the reason itself); else from the longest key that ``key``
    begins with and that has a reason (``wave_speed`` explains ``wave_speed_window``).  A null
    with no reason found is left as it is (:func:`unexplained_nulls` finds it).
    """
    related = related or {}
    out: dict[str, Any] = {}
    for key, value in record.items():
        if isinstance(value, Mapping):
            value = complete_reasons(value, related)
        elif isinstance(value, list):
            value = [complete_reasons(v, related) if isinstance(v, Mapping) else v for v in value]
        out[key] = value
    for key in list(out):
        if key.endswith("_reason") or not _is_null(out[key]) or isinstance(out.get(f"{key}_reason"), str):
            continue
        reason = None
        hint = related.get(key)
        if hint is not None:
            if isinstance(out.get(hint), str) and out[hint]:
                reason = out[hint]  # a key whose text says why
            elif isinstance(out.get(f"{hint}_reason"), str) and out[f"{hint}_reason"]:
                reason = out[f"{hint}_reason"]  # a key whose reason applies
            elif hint not in out and f"{hint}_reason" not in out and " " in hint:
                reason = hint  # the reason itself
        if reason is None:
            prefixes = [k for k in out if key != k and key.startswith(k + "_") and isinstance(out.get(f"{k}_reason"), str)]
            if prefixes:
                reason = out[f"{max(prefixes, key=len)}_reason"]
        if isinstance(reason, str):
            out[f"{key}_reason"] = reason
    return out


def unexplained_nulls(record: Any, path: str = "") -> list[str]:
    """The paths of every null (in nested tables too) that has no ``<key>_reason`` string beside it."""
    found: list[str] = []
    if isinstance(record, Mapping):
        for key, value in record.items():
            where = f"{path}.{key}" if path else str(key)
            if _is_null(value) and not str(key).endswith("_reason") and not isinstance(record.get(f"{key}_reason"), str):
                found.append(where)
            else:
                found += unexplained_nulls(value, where)
    elif isinstance(record, list):
        for i, value in enumerate(record):
            if isinstance(value, (Mapping, list)):
                found += unexplained_nulls(value, f"{path}[{i}]")
    return found
