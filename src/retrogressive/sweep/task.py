"""The task of one sweep point: a pure function of (spec, i, j) returning a small record dict.

It runs in a Dask worker process (or in-process for ``--workers 0``), so it takes only picklable
values and returns only JSON-ready ones.  The same inputs give the same record on any worker,
except ``wall_time``, which measures the machine.
"""

from __future__ import annotations

from typing import Any

from ..errors import RetrogressiveError, SimulationBlowUp
from .record import failed_record, record_from_run
from .spec import SweepSpec, display_degrees

__all__ = ["run_point"]


def run_point(spec: SweepSpec, i: int, j: int) -> dict[str, Any]:
    """Simulate point (i, j) of ``spec`` — ζ = spec.angles[i], h0 = spec.h0s[j] — and return its record.

    A run that blows up (or a case the solver rejects) gives a record with outcome ``failed`` and
    the error as its reason, so that one bad point does not stop a sweep; any other exception is a
    bug and propagates.
    """
    from ..cases import run_case

    case = spec.case_at(i, j)
    head = {"i": int(i), "j": int(j), "angle_deg": display_degrees(case.zeta), "zeta": case.zeta, "h0": case.h0,
            "digest": spec.digest()}
    try:
        result = run_case(case, progress=False)
    except SimulationBlowUp as exc:
        return head | failed_record("blew_up", str(exc), case.friction, case.zeta, case.h0)
    except RetrogressiveError as exc:
        return head | failed_record("rejected", str(exc), case.friction, case.zeta, case.h0)
    record = record_from_run(result.summary(), result.dataset, case.friction, case.zeta, case.h0)
    if record["status"] != "completed" and record["outcome_source"] != "summary":
        record["outcome"], record["reason"] = "failed", f"run ended with status {record['status']!r}"
    return head | record
