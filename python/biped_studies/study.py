"""Studies as lists of independent runs; study files; the on-disk result store.

A **run** is ``(study, params, protocol)``: ``params`` are FMU variables by name, ``protocol``
the settings the FMU does not know (see ``protocols.PROTOCOL_KEYS``). Its ``run_id`` is a hash
of those three (canonical JSON; ints and floats of equal value hash alike), so it is stable
across sessions, machines and the order of the grid.

A **study file** (TOML or JSON) lists the grid::

    study = "tolerance"            # optional when given on the command line (must agree)
    [params]                       # FMU parameters of every run
    phi_d = 0.5
    [protocol]                     # protocol settings of every run
    max_steps = 200
    [grid]                         # cartesian product (FMU names or protocol keys)
    kp = [2.5, 3.0, 3.5]
    kd = [0.3]
    height = [0.012, 0.016]
    [[runs]]                       # extra single runs, laid over params/protocol
    kp = 3.0
    kd = 0.3
    height = 0.036

The **store** of a study is a directory: ``runs/<run_id>.json`` (one small file per finished
run, written atomically as the run completes) and ``results.parquet`` (all runs, one row each,
written by :func:`consolidate`). Resuming skips every run_id found in either.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import pandas as pd

from . import files
from .protocols import PAPER_HEIGHTS, PROTOCOL_KEYS

STUDIES = tuple(PROTOCOL_KEYS)

#: Columns every row has (the rest are parameters, protocol settings and results).
META_COLUMNS = ("run_id", "study", "status", "error", "error_type", "wall_time_s", "worker", "fmu_sha256",
                "fmu_guid", "fmu_path", "spec")


def _canon(x: Any) -> Any:
    """Canonical JSON-able form for hashing: numbers as floats (bools stay bools), sorted keys."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, (int, float)):
        f = float(x)
        if math.isnan(f):
            return "NaN"
        if math.isinf(f):
            return "Infinity" if f > 0 else "-Infinity"
        return f
    if isinstance(x, Mapping):
        return {str(k): _canon(v) for k, v in sorted(x.items(), key=lambda kv: str(kv[0]))}
    if isinstance(x, (list, tuple)):
        return [_canon(v) for v in x]
    if hasattr(x, "item"):  # numpy scalar
        return _canon(x.item())
    return str(x)


def canonical_json(x: Any) -> str:
    return json.dumps(_canon(x), sort_keys=True, separators=(",", ":"))


def make_run_id(study: str, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> str:
    """16 hex digits of SHA-256 over the canonical (study, params, protocol)."""
    doc = {"study": study, "params": params, "protocol": protocol}
    return hashlib.sha256(canonical_json(doc).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class RunSpec:
    study: str
    params: dict[str, Any]
    protocol: dict[str, Any]
    run_id: str = ""

    @staticmethod
    def make(study: str, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> "RunSpec":
        p, q = dict(params), dict(protocol)
        return RunSpec(study, p, q, make_run_id(study, p, q))

    def to_dict(self) -> dict[str, Any]:
        return {"study": self.study, "params": self.params, "protocol": self.protocol, "run_id": self.run_id}

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "RunSpec":
        return RunSpec.make(d["study"], d["params"], d["protocol"])


@dataclass
class Study:
    """A named list of runs (in grid order)."""

    name: str
    runs: list[RunSpec] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.runs)

    def ids(self) -> list[str]:
        return [r.run_id for r in self.runs]


def split_keys(study: str, values: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Splits a flat mapping into (FMU params, protocol settings)."""
    keys = PROTOCOL_KEYS[study]
    params = {k: v for k, v in values.items() if k not in keys}
    protocol = {k: v for k, v in values.items() if k in keys}
    return params, protocol


def build_study(
    study: str,
    grid: Mapping[str, Sequence[Any]] | None = None,
    params: Mapping[str, Any] | None = None,
    protocol: Mapping[str, Any] | None = None,
    runs: Iterable[Mapping[str, Any]] = (),
) -> Study:
    """Cartesian product of ``grid`` over the fixed ``params``/``protocol``, plus ``runs``.

    Duplicate runs (same run_id) are kept once, in first-seen order.
    """
    if study not in PROTOCOL_KEYS:
        raise ValueError(f"unknown study {study!r} (one of {', '.join(STUDIES)})")
    base_p, base_q = split_keys(study, dict(params or {}))
    extra_p, extra_q = split_keys(study, dict(protocol or {}))
    base_p.update(extra_p)
    base_q.update(extra_q)
    specs: list[RunSpec] = []
    grid = dict(grid or {})
    for k, v in grid.items():
        if isinstance(v, (str, bytes)) or not isinstance(v, Sequence):
            raise ValueError(f"grid entry `{k}` must be a list, got {v!r}")
    keys = list(grid)
    if keys:
        for combo in itertools.product(*(grid[k] for k in keys)):
            gp, gq = split_keys(study, dict(zip(keys, combo)))
            specs.append(RunSpec.make(study, {**base_p, **gp}, {**base_q, **gq}))
    for r in runs:
        rp, rq = split_keys(study, dict(r))
        specs.append(RunSpec.make(study, {**base_p, **rp}, {**base_q, **rq}))
    if not keys and not specs:
        specs.append(RunSpec.make(study, base_p, base_q))
    seen: set[str] = set()
    unique = []
    for s in specs:
        if s.run_id not in seen:
            seen.add(s.run_id)
            unique.append(s)
    return Study(study, unique)


def load_study_file(path: str | os.PathLike, study: str | None = None) -> Study:
    """Reads a TOML (``.toml``) or JSON study file (see the module docstring)."""
    path = Path(path)
    try:
        text = files.read_bytes(path)
    except files.FileRefused as e:
        raise ValueError(f"study file: {e}") from None
    try:
        doc = tomllib.loads(text.decode()) if path.suffix.lower() == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"cannot parse study file {path}: {e}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"study file {path}: the top level must be a table/object")
    unknown = set(doc) - {"study", "params", "protocol", "grid", "runs", "description"}
    if unknown:
        raise ValueError(f"study file {path}: unknown top-level keys {sorted(unknown)}")
    name = doc.get("study")
    if study and name and study != name:
        raise ValueError(f"study file {path} is a `{name}` study, not `{study}`")
    name = study or name
    if not name:
        raise ValueError(f"study file {path}: no `study = ...` and none given on the command line")
    runs = doc.get("runs", [])
    if not isinstance(runs, list) or not all(isinstance(r, dict) for r in runs):
        raise ValueError(f"study file {path}: `runs` must be a list of tables/objects")
    return build_study(name, doc.get("grid"), doc.get("params"), doc.get("protocol"), runs)


# --------------------------------------------------------------------------- default grids


def linspace(lo: float, hi: float, n: int) -> list[float]:
    if n <= 1:
        return [float(lo)]
    return [round(lo + (hi - lo) * i / (n - 1), 12) for i in range(n)]


def default_grid(study: str) -> tuple[dict[str, list[Any]], dict[str, Any]]:
    """(grid, fixed) of each study when nothing is given on the command line."""
    if study == "stability-map":
        # The native `biped stability-map` ranges (kp 0.5–20, kd 0.05–2), coarser (14 x 14).
        return {"phi_d": [0.3, 0.5, 1.0], "kp": linspace(0.5, 20.0, 14), "kd": linspace(0.05, 2.0, 14)}, {}
    if study == "tolerance":
        return {"kp": [2.0, 2.5, 3.0, 3.5, 4.0], "kd": [0.2, 0.3, 0.4], "height": list(PAPER_HEIGHTS)}, {}
    if study == "learning":
        return {"seed": list(range(1, 21))}, {"trial_step_down": 0.036, "n_trials": 20}
    if study == "terrain":
        return {"h": [0.002, 0.004, 0.006, 0.008], "controller": ["pd", "shipped"],
                "floor_seed": list(range(1, 11))}, {"max_steps": 250}
    raise ValueError(study)


# --------------------------------------------------------------------------- the store


def _json_default(x: Any) -> Any:
    if hasattr(x, "item"):
        return x.item()
    if hasattr(x, "tolist"):
        return x.tolist()
    return str(x)


class Store:
    """The result directory of one study (``runs/*.json`` + ``results.parquet``)."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)
        self.runs_dir = self.root / "runs"
        self.parquet = self.root / "results.parquet"

    def ensure(self) -> None:
        self.runs_dir.mkdir(parents=True, exist_ok=True)

    def write_row(self, row: Mapping[str, Any]) -> Path:
        """Atomically writes one run's row (rename of a temp file in the same directory)."""
        self.ensure()
        dst = self.runs_dir / f"{row['run_id']}.json"
        fd, tmp = tempfile.mkstemp(dir=self.runs_dir, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(dict(row), f, default=_json_default, allow_nan=True)
            os.replace(tmp, dst)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise
        return dst

    def partial_rows(self) -> list[dict[str, Any]]:
        rows = []
        if not self.runs_dir.is_dir():
            return rows
        for p in sorted(self.runs_dir.glob("*.json")):
            try:
                rows.append(json.loads(p.read_text()))
            except (OSError, json.JSONDecodeError):
                continue  # a torn file cannot exist (atomic rename), but never trust a directory
        return rows

    def consolidated(self) -> pd.DataFrame | None:
        if not self.parquet.is_file():
            return None
        return pd.read_parquet(self.parquet)

    def rows(self) -> list[dict[str, Any]]:
        """Every stored row, newest per run_id (per-run files win over the consolidated table)."""
        by_id: dict[str, dict[str, Any]] = {}
        df = self.consolidated()
        if df is not None:
            for rec in df.to_dict("records"):
                by_id[rec["run_id"]] = _from_parquet_record(rec)
        for r in self.partial_rows():
            by_id[r["run_id"]] = r
        return list(by_id.values())

    def finished(self, retry_errors: bool = False, fmu_sha256: str | None = None) -> dict[str, str]:
        """run_id → status of runs that need not run again.

        ``retry_errors``: runs stored with an error are not finished; ``fmu_sha256``: runs made
        with another FMU build are not finished (``--rerun-stale``).
        """
        out = {}
        for r in self.rows():
            if retry_errors and r.get("status") != "ok":
                continue
            if fmu_sha256 and r.get("fmu_sha256") not in (None, fmu_sha256):
                continue
            out[r["run_id"]] = r.get("status", "?")
        return out

    def stale(self, fmu_sha256: str, run_ids: Iterable[str]) -> int:
        """How many of ``run_ids`` are stored with results of another FMU build."""
        ids = set(run_ids)
        return sum(1 for r in self.rows() if r["run_id"] in ids and r.get("fmu_sha256") not in (None, fmu_sha256))

    def consolidate(self, order: Sequence[str] | None = None) -> pd.DataFrame:
        """Writes ``results.parquet`` from every stored row (atomically) and returns it."""
        rows = self.rows()
        df = rows_to_frame(rows, order)
        self.root.mkdir(parents=True, exist_ok=True)
        tmp = self.root / ".results.parquet.tmp"
        df.to_parquet(tmp, engine="pyarrow", index=False)
        os.replace(tmp, self.parquet)
        return df


def _from_parquet_record(rec: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in rec.items():
        if hasattr(v, "tolist"):
            v = v.tolist()
        elif hasattr(v, "item") and not isinstance(v, (str, bytes)):
            v = v.item()
        if v is None or (isinstance(v, float) and math.isnan(v) and k in META_COLUMNS):
            continue
        out[k] = v
    return out


def rows_to_frame(rows: Sequence[Mapping[str, Any]], order: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per run; meta columns first; rows in ``order`` (run_ids) when given."""
    df = pd.DataFrame(list(rows))
    if df.empty:
        return pd.DataFrame(columns=list(META_COLUMNS))
    if order is not None:
        rank = {rid: i for i, rid in enumerate(order)}
        df["_o"] = df["run_id"].map(lambda r: rank.get(r, len(rank)))
        df = df.sort_values(["_o", "run_id"], kind="stable").drop(columns="_o")
    else:
        df = df.sort_values("run_id", kind="stable")
    cols = [c for c in META_COLUMNS if c in df.columns] + [c for c in df.columns if c not in META_COLUMNS]
    df = df[cols].reset_index(drop=True)
    # Mixed object columns (e.g. a param that is NaN in an error row and a float elsewhere) are
    # fine for pyarrow only when their values have one type; make scalar object columns strings.
    for c in df.columns:
        if df[c].dtype == object:
            kinds = {type(v) for v in df[c] if v is not None and not (isinstance(v, float) and math.isnan(v))}
            if len(kinds) > 1 and not kinds <= {int, float} and not kinds <= {list}:
                df[c] = df[c].map(lambda v: None if v is None else (json.dumps(v) if isinstance(v, list) else str(v)))
    return df
