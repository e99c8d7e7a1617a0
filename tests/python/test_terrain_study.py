"""The `terrain` study kind (issue 24) on a 2-worker LocalCluster: h × controller × floor seeds,
resumable as the other kinds, and its runs equal to a single-process FMU run."""

from __future__ import annotations

from pathlib import Path

from biped_studies import build_study, run_study
from biped_studies.fmu import Walker
from biped_studies.terrain import lines, protocol, summary


def _count(log: Path) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def test_a_small_terrain_sweep_reports_falls_and_resumes(fmu, client, tmp_path):
    log = tmp_path / "runs.log"
    grid = {"h": [0.002, 0.009], "controller": ["pd", "shipped"], "floor_seed": [1, 2]}
    st = build_study("terrain", grid, {"max_steps": 40})
    rep = run_study(st, tmp_path / "out", fmu, client=client, progress=False, run_log=log)
    assert rep.ran == 8 and not rep.lost and _count(log) == 8
    df = rep.frame
    assert set(df["status"]) == {"ok"}
    s = summary(df).set_index(["h", "controller"])
    # ±2 mm is walked for 40 steps by both; ±9 mm trips PD alone (its step-up tolerance is below it).
    for c in ("pd", "shipped"):
        assert s.loc[(0.002, c), "fall_rate"] == 0.0 and s.loc[(0.002, c), "mean_steps"] == 40.0
    assert s.loc[(0.009, "pd"), "fall_rate"] > 0.0 and s.loc[(0.009, "pd"), "mean_steps_to_fall"] < 40
    assert any("mean steps to fall" in line for line in lines(df))
    # One run again in this process: the same figures.
    row = df[(df["h"] == 0.009) & (df["controller"] == "pd") & (df["floor_seed"] == 1)].iloc[0]
    with Walker(fmu) as w:
        again = protocol(w, {}, {"h": 0.009, "controller": "pd", "floor_seed": 1, "max_steps": 40})
    assert (again["fell"], again["steps"], again["distance_m"]) == (bool(row["fell"]), int(row["steps"]),
                                                                     float(row["distance_m"]))
    # Resumed: nothing runs again; a wider grid runs only its new points.
    assert run_study(st, tmp_path / "out", fmu, client=client, progress=False, run_log=log).ran == 0
    wider = build_study("terrain", {**grid, "floor_seed": [1, 2, 3]}, {"max_steps": 40})
    rep2 = run_study(wider, tmp_path / "out", fmu, client=client, progress=False, run_log=log)
    assert (rep2.skipped, rep2.ran) == (8, 4) and _count(log) == 12
