"""Runs a study's independent FMU runs on dask.distributed, incrementally and resumably.

* By default a ``LocalCluster`` on this machine (``n_workers`` processes, one thread each: an
  FMU instance is not shared between threads); ``scheduler="tcp://host:8786"`` uses an
  existing cluster instead.
* The FMU reaches the workers as a path (a local cluster, or a shared file system) or is
  uploaded to every worker with ``Client.upload_file`` (``ship_fmu="upload"``; the default for
  an external scheduler), under a content-addressed name so two builds never collide.
* Finished runs (a ``runs/<run_id>.json`` or a row in ``results.parquet``) are skipped; each
  result is written as soon as it arrives (on the client: workers need no access to the
  output directory); the table is consolidated at the end (and on Ctrl-C).
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import pandas as pd

from .fmu import file_sha256
from .runner import FmuRef, execute_batch, execute_run
from .study import Store, Study

log = logging.getLogger("biped_studies")


@contextlib.contextmanager
def dask_client(n_workers: int = 2, scheduler: str | None = None, threads_per_worker: int = 1,
                processes: bool = True, quiet: bool = True) -> Iterator[Any]:
    """A ``distributed.Client``: to ``scheduler`` if given, else to a new LocalCluster."""
    from distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    if quiet:
        for name in ("distributed", "distributed.nanny", "distributed.scheduler", "distributed.worker",
                     "distributed.core", "distributed.http.proxy"):
            logging.getLogger(name).setLevel(logging.WARNING)
    cluster = LocalCluster(
        n_workers=n_workers,
        threads_per_worker=threads_per_worker,
        processes=processes,
        dashboard_address=":0",  # a free port: several clusters (tests, parallel studies) never clash
        silence_logs=logging.WARNING if quiet else logging.INFO,
    )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def ship_fmu(client: Any, fmu_path: str | os.PathLike, mode: str = "auto", external: bool = False) -> FmuRef:
    """Makes the FMU available to the workers and returns how they find it.

    ``mode``: ``path`` (workers open the same path: local cluster or shared file system),
    ``upload`` (``client.upload_file``, also reaches workers that join later), ``auto``
    (``upload`` for an external scheduler, else ``path``).
    """
    ref = FmuRef.local(fmu_path)
    if mode == "auto":
        mode = "upload" if external else "path"
    if mode == "path":
        return ref
    if mode != "upload":
        raise ValueError(f"ship_fmu must be auto, path or upload, got {mode!r}")
    name = f"BipedWalker-{ref.sha256[:16]}.fmu"
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d) / name
        shutil.copyfile(ref.path, tmp)
        client.upload_file(str(tmp), load=False)
    return FmuRef(ref.path, ref.sha256, uploaded_name=name)


def ship_package(client: Any) -> None:
    """Uploads this package (as a zip) to every worker, for clusters whose workers have the
    dependencies (python/requirements.txt) but not biped_studies itself."""
    import zipfile

    pkg = Path(__file__).resolve().parent
    with tempfile.TemporaryDirectory() as d:
        zpath = Path(d) / "biped_studies.zip"
        with zipfile.ZipFile(zpath, "w", zipfile.ZIP_DEFLATED) as z:
            for f in sorted(pkg.rglob("*.py")):
                z.write(f, f.relative_to(pkg.parent).as_posix())
        client.upload_file(str(zpath), load=True)


@dataclass
class StudyReport:
    """What ``run_study`` did."""

    study: str
    total: int
    skipped: int
    ran: int
    ok: int
    errors: int
    lost: list[tuple[str, str]] = field(default_factory=list)  # (run_id, exception) — not stored
    wall_time_s: float = 0.0
    startup_s: float = 0.0  # cluster start-up and FMU shipping (part of wall_time_s)
    batch: int = 1  # runs per dask task
    stale: int = 0  # finished runs (kept) that were made with another FMU build
    frame: pd.DataFrame | None = None

    @property
    def runs_per_second(self) -> float:
        """Throughput of the runs themselves (wall time without the cluster start-up)."""
        dt = self.wall_time_s - self.startup_s
        return self.ran / dt if dt > 0 else float("nan")

    def summary(self) -> str:
        s = (f"{self.study}: {self.total} runs, {self.skipped} already done, {self.ran} run now "
             f"({self.ok} ok, {self.errors} error) in {self.wall_time_s:.1f} s")
        if self.ran:
            s += (f" (cluster start {self.startup_s:.1f} s; {self.runs_per_second:.2f} runs/s after it, "
                  f"{self.batch} run(s) per task)")
        if self.lost:
            s += f"; {len(self.lost)} LOST (worker or FMU failure, not stored: rerun on resume)"
        if self.stale:
            s += f"; {self.stale} kept results come from another FMU build (--rerun-stale)"
        return s


def _progress(total: int, enabled: bool, desc: str):
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not enabled, desc=desc, unit="run", file=sys.stderr, dynamic_ncols=True)


def run_study(
    study: Study,
    out_dir: str | os.PathLike,
    fmu_path: str | os.PathLike,
    *,
    client: Any = None,
    n_workers: int = 2,
    scheduler: str | None = None,
    ship: str = "auto",
    progress: bool = True,
    retry_errors: bool = False,
    run_log: str | os.PathLike | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    batch: int | None = None,
    upload_package: bool = False,
    rerun_stale: bool = False,
) -> StudyReport:
    """Runs the study's unfinished runs and consolidates ``out_dir/results.parquet``."""
    store = Store(out_dir)
    store.ensure()
    sha = file_sha256(fmu_path)
    done = store.finished(retry_errors=retry_errors, fmu_sha256=sha if rerun_stale else None)
    todo = [r for r in study.runs if r.run_id not in done]
    report = StudyReport(study.name, len(study), len(study) - len(todo), 0, 0, 0)
    if not rerun_stale:
        report.stale = store.stale(sha, [r.run_id for r in study.runs if r.run_id in done])
        if report.stale:
            log.warning("%d stored runs of this study were made with another FMU build (kept; "
                        "use rerun_stale / --rerun-stale to recompute them)", report.stale)
    t0 = time.perf_counter()
    try:
        if todo:
            with contextlib.ExitStack() as stack:
                if client is None:
                    client = stack.enter_context(dask_client(n_workers=n_workers, scheduler=scheduler))
                external = scheduler is not None
                if upload_package:
                    ship_package(client)
                ref = ship_fmu(client, fmu_path, ship, external=external)
                report.startup_s = time.perf_counter() - t0
                _submit_and_collect(client, todo, ref, store, report, progress, str(run_log) if run_log else None,
                                    on_row, batch)
    finally:
        # Also on Ctrl-C / errors: what finished is in runs/*.json and gets into the table.
        report.wall_time_s = time.perf_counter() - t0
        report.frame = store.consolidate(order=study.ids())
    return report


def auto_batch(n_runs: int, n_workers: int) -> int:
    """Runs per task: 1 for small studies, up to 16 while every worker still gets >= 8 tasks.

    The scheduler costs a few ms per task (about 6 ms on a 2-core machine), comparable to a
    short PD trial (10-40 ms), so short runs are grouped; results are still stored per run.
    """
    return max(1, min(16, n_runs // (8 * max(1, n_workers))))


def _n_workers(client: Any) -> int:
    try:
        return max(1, len(client.scheduler_info()["workers"]))
    except Exception:
        return 1


def _submit_and_collect(client, todo, ref, store, report, progress, run_log, on_row, batch=None) -> None:
    from distributed import as_completed

    b = batch or auto_batch(len(todo), _n_workers(client))
    report.batch = b
    futures = {}
    for i in range(0, len(todo), b):
        chunk = todo[i : i + b]
        key = f"{chunk[0].study}-{chunk[0].run_id}-x{len(chunk)}-{os.urandom(4).hex()}"
        fut = client.submit(execute_batch, [s.to_dict() for s in chunk], ref, run_log, key=key, pure=False)
        futures[fut] = chunk
    bar = _progress(len(todo), progress, report.study)
    try:
        for fut in as_completed(futures):
            chunk = futures[fut]
            try:
                rows = fut.result()
            except Exception as e:  # infrastructure (KilledWorker, cancelled): not stored, rerun on resume
                report.lost.extend((s.run_id, f"{type(e).__name__}: {e}") for s in chunk)
                bar.update(len(chunk))
                continue
            for row in rows:
                if "lost" in row:
                    report.lost.append((row["run_id"], row["lost"]))
                    continue
                store.write_row(row)
                report.ran += 1
                if row.get("status") == "ok":
                    report.ok += 1
                else:
                    report.errors += 1
                    spec = next((c for c in chunk if c.run_id == row["run_id"]), None)
                    what = ", ".join(f"{k}={v}" for k, v in {**spec.params, **spec.protocol}.items()) if spec else ""
                    bar.write(f"run {row['run_id']} ({what}) failed: {str(row.get('error', ''))[:300]}")
                if on_row:
                    on_row(row)
            bar.update(len(chunk))
    finally:
        bar.close()
        for fut in futures:
            fut.release()


def run_in_process(study: Study, fmu_path: str | os.PathLike, run_log: str | None = None) -> list[dict[str, Any]]:
    """The same runs without dask (single process, in order): the reference path for tests."""
    ref = FmuRef.local(fmu_path)
    return [execute_run(s.to_dict(), ref, run_log) for s in study.runs]


def bench(study: Study, fmu_path: str | os.PathLike, workers: Sequence[int] = (1, 2),
          batch: int | None = None) -> list[dict[str, Any]]:
    """Throughput of the study's runs: in-process and on LocalClusters of each worker count.

    Cluster start-up is timed separately; ``runs_per_s`` is over submit → last result, after a
    warm-up task per worker (so every process has the FMU extracted and loaded): steady state.
    """
    out = []
    run_in_process(Study(study.name, study.runs[:1]), fmu_path)  # warm-up (extract, load)
    t = time.perf_counter()
    rows = run_in_process(study, fmu_path)
    dt = time.perf_counter() - t
    out.append({"mode": "in-process", "workers": 1, "batch": len(rows), "runs": len(rows), "seconds": dt,
                "runs_per_s": len(rows) / dt, "startup_s": 0.0, "errors": sum(r["status"] != "ok" for r in rows)})
    specs = [s.to_dict() for s in study.runs]
    for n in workers:
        t = time.perf_counter()
        with dask_client(n_workers=n) as client:
            startup = time.perf_counter() - t
            ref = ship_fmu(client, fmu_path, "path")
            warm = [client.submit(execute_run, specs[0], ref, None, pure=False, workers=[w])
                    for w in client.scheduler_info()["workers"]]
            client.gather(warm)
            b = batch or auto_batch(len(specs), n)
            t = time.perf_counter()
            futs = [client.submit(execute_batch, specs[i : i + b], ref, None, pure=False)
                    for i in range(0, len(specs), b)]
            rows = [r for chunk in client.gather(futs) for r in chunk if "lost" not in r]
            dt = time.perf_counter() - t
        out.append({"mode": "dask LocalCluster", "workers": n, "batch": b, "runs": len(rows), "seconds": dt,
                    "runs_per_s": len(rows) / dt, "startup_s": startup,
                    "errors": sum(r["status"] != "ok" for r in rows)})
    return out
