"""The learning study's agent axis (issue 25): ``agent_kind`` (table | linear, by name or code)
and the linear agent's FMU parameters as study axes, through the real FMU on dask, resumable."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from biped_studies import build_study, run_in_process, run_study
from biped_studies.cli import build_parser, study_from_args
from biped_studies.protocols import enumeration_codes

SHORT = {"trial_step_down": 0.036, "n_trials": 12, "seed": 3}


def test_enumeration_names_become_codes_and_bad_names_are_refused():
    model = SimpleNamespace(enumerations={"agent_kind": {0: "table", 1: "linear"}})
    assert enumeration_codes(model, {"agent_kind": "linear", "tilings": 4}) == {"agent_kind": 1, "tilings": 4}
    assert enumeration_codes(model, {"agent_kind": 0}) == {"agent_kind": 0}
    assert enumeration_codes(model, {"agent_kind": "1"}) == {"agent_kind": "1"}  # a code as text: coerce's
    assert enumeration_codes(model, {"kp": "3"}) == {"kp": "3"}  # not an Enumeration: untouched
    with pytest.raises(ValueError, match="`agent_kind` = 'tabel' is not one of linear, table"):
        enumeration_codes(model, {"agent_kind": "tabel"})


def test_the_agents_flag_is_a_grid_axis():
    args = build_parser().parse_args(["learning", "--seeds", "1:2", "--agents", "table,linear", "--trials", "3"])
    st = study_from_args(args)
    assert sorted((r.params["seed"], r.params["agent_kind"]) for r in st.runs) == [
        (1, "linear"), (1, "table"), (2, "linear"), (2, "table")]
    assert len(set(st.ids())) == 4
    # Without the flag the grid is the paper's (no agent axis: the FMU's start value).
    st = study_from_args(build_parser().parse_args(["learning", "--seeds", "1:2"]))
    assert all("agent_kind" not in r.params for r in st.runs)


@pytest.fixture(scope="module")
def agents_study(fmu, client, tmp_path_factory):
    out = tmp_path_factory.mktemp("agents")
    st = build_study("learning", {"agent_kind": ["table", "linear"]}, SHORT,
                     runs=[{"agent_kind": "linear", "tilings": 4, "width_omega_dv": 0.4}])
    return st, out, run_study(st, out, fmu, client=client, progress=False)


def test_both_agents_learn_in_the_fmu_and_the_row_names_the_agent(agents_study):
    st, _, rep = agents_study
    df = rep.frame
    assert rep.ran == len(st) == 3 and rep.errors == 0, df.get("error")
    assert sorted(df["agent"]) == ["linear", "linear", "table"]
    for _, r in df.iterrows():
        assert r["agent"] == r["agent_kind"]
        p = list(r["trial_average_reward"])
        assert len(p) == 12 and all(math.isfinite(x) for x in p)
        for x, o in zip(p, r["trial_outcome"]):
            assert (x < 0) == (o == "fell")
    by = {(r["agent_kind"], r.get("tilings")): list(r["trial_average_reward"]) for _, r in df.iterrows()}
    curves = list(by.values())
    # Same seed, same walker: the agents (and the linear agent's tilings) are what differs. The
    # first trials agree (every row starts at zero and the draws are the same), later ones not.
    assert len({tuple(c) for c in curves}) == 3, by


def test_agent_runs_match_a_single_process_run(agents_study, fmu):
    st, _, rep = agents_study
    got = rep.frame.set_index("run_id")
    for r in run_in_process(st, fmu):
        assert r["status"] == "ok", r["error"]
        assert r["trial_average_reward"] == list(got.loc[r["run_id"], "trial_average_reward"])  # bit for bit


def test_agent_study_resumes(agents_study, fmu, client):
    st, out, _ = agents_study
    again = run_study(st, out, fmu, client=client, progress=False)
    assert again.ran == 0 and again.skipped == len(st)
    more = build_study("learning", {"agent_kind": ["table", "linear", 1]}, SHORT,
                       runs=[{"agent_kind": "linear", "tilings": 4, "width_omega_dv": 0.4}])
    # `1` is the linear agent's code: another run_id (the spec differs), the same result.
    rep = run_study(more, out, fmu, client=client, progress=False)
    assert rep.ran == 1 and rep.skipped == 3
    rows = {r["run_id"]: r for _, r in rep.frame.iterrows()}
    by_code = next(r for r in more.runs if r.params["agent_kind"] == 1)
    by_name = next(r for r in more.runs if r.params["agent_kind"] == "linear" and "tilings" not in r.params)
    assert rows[by_code.run_id]["agent"] == "linear"
    assert list(rows[by_code.run_id]["trial_average_reward"]) == list(rows[by_name.run_id]["trial_average_reward"])


def test_a_bad_agent_name_is_a_stored_error_not_a_crash(fmu):
    st = build_study("learning", params={**SHORT, "agent_kind": "tabel"})
    (row,) = run_in_process(st, fmu)
    assert row["status"] == "error" and row["error_type"] == "ValueError"
    assert "`agent_kind` = 'tabel' is not one of linear, table" in row["error"]
