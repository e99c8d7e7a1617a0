"""Executes one run on a worker (or in-process): resolve the FMU, run the protocol, build the row.

Every failure of the run itself — a bad parameter refused by ``fmi2SetReal`` or
``fmi2ExitInitializationMode``, an unknown variable name, a protocol error — is caught here and
becomes a row with ``status = "error"`` and the message, so one bad point never loses the others.
Only infrastructure failures (a worker process dying) surface as exceptions on the client.
"""

from __future__ import annotations

import json
import os
import socket
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from .fmu import FmuError, cached_walker, file_sha256, load_model
from .protocols import PROTOCOLS, ProtocolError
from .study import canonical_json


@dataclass(frozen=True)
class FmuRef:
    """Where a worker finds the FMU: a path it can open, or a file uploaded to its directory."""

    path: str
    sha256: str
    uploaded_name: str | None = None  # set when shipped with Client.upload_file

    def resolve(self) -> str:
        if self.uploaded_name is None:
            return self.path
        try:
            from distributed import get_worker

            p = Path(get_worker().local_directory) / self.uploaded_name
            if p.is_file():
                return str(p)
        except (ImportError, ValueError):
            pass
        return self.path  # not on a worker (or not uploaded there): fall back to the path

    @staticmethod
    def local(path: str | os.PathLike) -> "FmuRef":
        p = Path(path).resolve()
        return FmuRef(str(p), file_sha256(p))


class InfrastructureError(RuntimeError):
    """The worker cannot use the FMU (missing, unreadable, or another build than the client's).

    Raised, not stored: the run did not happen, so a resumed study runs it again.
    """


def _load(fmu: FmuRef):
    path = fmu.resolve()
    try:
        model = load_model(path)
    except Exception as e:  # missing file, a half-written zip while it is being rebuilt, ...
        raise InfrastructureError(f"cannot load the FMU {path} on {socket.gethostname()}: {e}") from e
    if model.sha256 != fmu.sha256:
        raise InfrastructureError(
            f"the FMU at {path} changed during the study (sha256 {model.sha256[:12]}, expected {fmu.sha256[:12]})")
    return path, model


def _log_run(run_log: str | None, run_id: str) -> None:
    if not run_log:
        return
    line = f"{run_id} {os.getpid()} {time.time():.3f}\n".encode()
    fd = os.open(run_log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    try:
        os.write(fd, line)  # one write(2) with O_APPEND: lines of concurrent workers never interleave
    finally:
        os.close(fd)


def execute_run(spec: Mapping[str, Any], fmu: FmuRef, run_log: str | None = None) -> dict[str, Any]:
    """Runs one spec (``RunSpec.to_dict()``) and returns its row (never raises for run errors)."""
    t0 = time.perf_counter()
    study, params, protocol, run_id = spec["study"], dict(spec["params"]), dict(spec["protocol"]), spec["run_id"]
    row: dict[str, Any] = {
        "run_id": run_id,
        "study": study,
        "spec": canonical_json({"study": study, "params": params, "protocol": protocol}),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
    }
    for k, v in {**params, **protocol}.items():
        row[k] = v
    path, model = _load(fmu)  # InfrastructureError propagates: the run is lost, not stored
    row["fmu_path"] = path
    row["fmu_sha256"] = model.sha256
    row["fmu_guid"] = model.guid
    _log_run(run_log, run_id)
    try:
        walker = cached_walker(path)
        result = PROTOCOLS[study](walker, params, protocol)
        for k, v in result.items():
            row[k] = v
        row["status"] = "ok"
        row["error"] = ""
        row["error_type"] = ""
    except FmuError as e:
        row.update(status="error", error=str(e), error_type=f"FmuError:{e.function}")
    except ProtocolError as e:
        row.update(status="error", error=str(e), error_type="ProtocolError")
    except (KeyError, ValueError, TypeError) as e:
        msg = e.args[0] if isinstance(e, KeyError) and e.args else str(e)
        row.update(status="error", error=str(msg), error_type=type(e).__name__)
    except Exception as e:  # protocol errors and anything unexpected: keep the traceback tail
        tb = traceback.format_exc(limit=4)
        row.update(status="error", error=f"{e}\n{tb}", error_type=type(e).__name__)
    row["wall_time_s"] = time.perf_counter() - t0
    # Make sure the row survives JSON (and Parquet) unchanged.
    json.dumps(row, default=str)
    return row


def execute_batch(specs: list[Mapping[str, Any]], fmu: FmuRef, run_log: str | None = None) -> list[dict[str, Any]]:
    """Several runs in one task (amortises the scheduler's per-task cost for short runs).

    A run that could not use the FMU comes back as ``{"run_id": ..., "lost": message}`` (the
    client does not store it) so that the batch's other results are kept.
    """
    out = []
    for s in specs:
        try:
            out.append(execute_run(s, fmu, run_log))
        except InfrastructureError as e:
            out.append({"run_id": s["run_id"], "lost": str(e)})
    return out
