"""`biped-studies baselines` (issue 26): the rows mean what they say, on a small run."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from conftest import subprocess_env


@pytest.fixture(scope="module")
def bl(fmu):
    from biped_studies import baselines

    return baselines


def test_the_ids_are_the_registered_tasks(bl):
    from biped_studies.gym_env import TASKS

    assert bl.env_ids() == sorted(TASKS)


def test_pd_falls_on_36_mm_and_the_shipped_policy_does_not(bl, fmu):
    rows = {r.agent: r for r in bl.run(["BipedStepDown-v0"], ["pd", "shipped", "random"], episodes=4,
                                       first_seed=7, fmu=fmu)}
    # The paper's walker tolerates about 13 mm with PD alone (model notes §4).
    assert rows["pd"].fall_rate == 1.0 and rows["pd"].mean_return < -50
    assert rows["shipped"].fall_rate == 0.0 and rows["shipped"].mean_return > 0
    for r in rows.values():
        assert r.episodes == 4 and math.isfinite(r.mean_return) and r.ci95 >= 0 and r.train_episodes == 0
    # Deterministic episodes: PD alone on one height gives the same return every time.
    assert rows["pd"].ci95 == 0.0


def test_sarsa_trains_through_the_env_on_the_continuous_id_too(bl, fmu):
    row = bl.evaluate("BipedStepDownContinuous-v0", "sarsa", episodes=3, train_episodes=24, fmu=fmu)
    assert row.train_episodes == 24 and math.isfinite(row.mean_return)


def test_the_scenario_is_one_long_episode_the_recommended_policy_walks(bl, fmu):
    rows = {(r.walker, r.agent): r for r in bl.run(["BipedScenario-v0"], ["pd", "shipped"], ["paper", "recommended"],
                                                   episodes=2, fmu=fmu)}
    # PD alone falls at 14 mm; the recommended variant's policy walks all 15 drops (the report:
    # 20 of 20 recommended policies walk the scenario, 0 of 20 faithful ones).
    assert rows[("paper", "pd")].fall_rate == 1.0 and rows[("recommended", "pd")].fall_rate == 1.0
    assert rows[("recommended", "shipped")].fall_rate == 0.0 and rows[("recommended", "shipped")].mean_steps > 70
    assert rows[("paper", "shipped")].fall_rate == 1.0


def test_the_interval_uses_students_t(bl):
    assert bl.t975(1) == 12.706 and bl.t975(9) == 2.262 and bl.t975(11) == 2.228 and bl.t975(200) == 1.96


def test_the_command_writes_the_table_and_refuses_bad_arguments(fmu, tmp_path):
    cmd = [sys.executable, "-m", "biped_studies", "baselines", "--fmu", str(fmu), "--out", str(tmp_path),
           "--ids", "BipedStepDown-v0", "--agents", "pd,shipped", "--episodes", "3", "--walkers", "paper"]
    run = subprocess.run(cmd, env=subprocess_env(), capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    rows = json.loads((tmp_path / "baselines.json").read_text())
    assert [r["agent"] for r in rows] == ["pd", "shipped"]
    assert "| BipedStepDown-v0 | pd | paper | 3 |" in (tmp_path / "baselines.md").read_text()
    assert (tmp_path / "baselines.png").stat().st_size > 1000
    for bad in (["--ids", "Nope-v0"], ["--agents", "oracle"], ["--episodes", "1"], ["--walkers", "robot"]):
        run = subprocess.run(cmd + bad, env=subprocess_env(), capture_output=True, text=True, timeout=120)
        assert run.returncode == 2 and "error" in run.stderr, (bad, run.stderr)
