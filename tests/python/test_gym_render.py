"""Rendering of the Gymnasium environments (issue 26): frames, their truth to the FMU's hip
position, trajectories that rendering leaves bit-identical, videos through Gymnasium's own
RecordVideo, and the render modes every registered id offers to training libraries."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env


@pytest.fixture(scope="module")
def envmod(fmu):
    import biped_studies.gym_env as m

    return m


def _ids():
    import biped_studies  # noqa: F401  (registers)

    return sorted(i for i, spec in gym.registry.items() if str(spec.entry_point).startswith("biped_studies"))


def _actions(n, seed):
    rng = np.random.default_rng(seed)
    return [int(a) for a in rng.integers(0, 21, n)]


def test_frames_are_rgb_uint8_of_the_asked_size(envmod):
    env = envmod.BipedStepDownEnv(render_mode="rgb_array", render_size=(320, 200))
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (200, 320, 3) and frame.dtype == np.uint8
    env.step(0)
    assert not np.array_equal(env.render(), frame)  # the walker moved
    env.close()


def test_the_walkers_hip_is_drawn_where_the_fmu_says(envmod):
    from biped_studies.render import HIP_COLOR

    env = envmod.BipedStepDownEnv(render_mode="rgb_array_list", step_down=0.008)
    seen = []  # (hip_x from the FMU, the camera's left edge, the frame) of every frame drawn
    on_frame = env._on_frame

    def spy():
        on_frame()
        seen.append((env._fmu.frame_real[0], env._renderer.camera_x, env._frames[-1]))

    env._on_frame = spy
    env.reset(seed=3)
    for _ in range(8):
        _, _, term, trunc, _ = env.step(0)
        assert not (term or trunc)
    # One frame per 1/render_fps s of walking (a nominal step lasts about 0.44 s).
    assert len(seen) >= 8 * 0.3 * envmod.RENDER_FPS
    scale = env._renderer.scale
    columns = []
    for hip_x, camera_x, frame in seen:
        mask = np.all(frame == HIP_COLOR, axis=2)
        assert mask.any(), "no hip in a frame"
        columns.append(np.nonzero(mask)[1].mean())
        assert abs(columns[-1] - (hip_x - camera_x) * scale) <= 1.0
    # The camera pages, so the hip's pixels travel across the view with hip_x.
    assert max(columns) - min(columns) > 0.3 * env._renderer.width
    assert seen[-1][0] - seen[0][0] > 0.5  # eight steps forward
    env.close()


@pytest.mark.parametrize("mode", ["rgb_array", "rgb_array_list"])
def test_rendering_leaves_the_trajectory_bit_identical(envmod, mode):
    plain = envmod.BipedStepDownEnv(step_down="random", observation="full")
    drawn = envmod.BipedStepDownEnv(step_down="random", observation="full", render_mode=mode)
    for episode, seed in enumerate((5, None, 6)):
        actions = _actions(60, 100 + episode)
        traces = []
        for env in (plain, drawn):
            obs, info = env.reset(seed=seed)
            trace = [(obs.tobytes(), info["time"])]
            for a in actions:
                obs, r, term, trunc, info = env.step(a)
                if mode == "rgb_array_list":
                    env.render() if env is drawn else None
                trace.append((obs.tobytes(), r, term, trunc, info["time"], info["heel_strike_time"], info["outcome"]))
                if term or trunc:
                    break
            traces.append(trace)
        assert traces[0] == traces[1]
        assert len(traces[0]) > 3
    plain.close()
    drawn.close()


def test_a_fall_is_drawn_as_the_last_pose_tinted(envmod):
    from biped_studies.render import FALLEN_TINT

    env = envmod.BipedStepDownEnv(render_mode="rgb_array_list", step_down=0.05)
    env.reset(seed=2)
    for _ in range(40):
        _, _, term, _, info = env.step(0)
        if term:
            break
    assert info["fell"], "PD alone should fall on 50 mm"
    frames = env.render()
    assert np.array_equal(frames[-1][0, -1], FALLEN_TINT) and not np.array_equal(frames[-2][0, -1], FALLEN_TINT)
    env.close()


def test_record_video_writes_a_playable_file(envmod, tmp_path):
    import imageio_ffmpeg
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("BipedStepDown-v0", render_mode="rgb_array"), str(tmp_path / "videos"),
                      episode_trigger=lambda e: e == 0, disable_logger=True)
    env.reset(seed=4)
    for _ in range(30):
        _, _, term, trunc, _ = env.step(0)
        if term or trunc:
            break
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(videos[0]))
    assert frames > 0 and seconds > 0


def test_every_id_makes_with_both_image_modes():
    ids = _ids()
    assert {"BipedStepDown-v0", "BipedStepDownContinuous-v0"} <= set(ids)
    for env_id in ids:
        for mode in ("rgb_array", "rgb_array_list"):
            env = gym.make(env_id, render_mode=mode)
            env.reset(seed=0)
            env.step(env.action_space.sample())
            out = env.render()
            frame = out if mode == "rgb_array" else out[-1]
            assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
            env.close()


CHECK_ON_A_DISPLAY = """
import json, warnings
import gymnasium as gym, matplotlib
import biped_studies
from gymnasium.utils.env_checker import check_env
out = {"warnings": {}}
for env_id in sorted(i for i, s in gym.registry.items() if str(s.entry_point).startswith("biped_studies")):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)  # every declared render mode, "human" included
    out["warnings"][env_id] = [str(w.message) for w in caught]
    env.close()
env = gym.make("BipedStepDown-v0", render_mode="human")
env.reset(seed=0)
env.step(0)
import matplotlib.pyplot as plt
out["backend"] = matplotlib.get_backend()
out["figures"] = [[list(im.get_array().shape) for ax in plt.figure(n).axes for im in ax.images]
                  for n in plt.get_fignums()]
env.close()
out["figures_after_close"] = len(plt.get_fignums())
print(json.dumps(out))
"""


def test_check_env_without_warnings_and_a_human_window_on_a_display(tmp_path):
    """On a virtual X display (Xvfb): check_env passes with no warning for every id, through
    every declared render mode; "human" opens a window of the frame's size and closes it."""
    import json
    import os
    import shutil
    import subprocess
    import sys
    import time

    from conftest import missing, subprocess_env

    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        missing("Xvfb is missing (scripts/setup.sh --for test installs it)")
    number = 90 + os.getpid() % 100
    server = subprocess.Popen([xvfb, f":{number}", "-screen", "0", "800x600x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        socket = f"/tmp/.X11-unix/X{number}"
        deadline = time.monotonic() + 10
        while not os.path.exists(socket):
            assert server.poll() is None and time.monotonic() < deadline, "Xvfb did not start"
            time.sleep(0.05)
        env = {**subprocess_env(), "DISPLAY": f":{number}"}
        env.pop("MPLBACKEND", None)
        run = subprocess.run([sys.executable, "-c", CHECK_ON_A_DISPLAY], env=env, capture_output=True, text=True,
                             timeout=300)
        assert run.returncode == 0, run.stderr[-3000:]
        out = json.loads(run.stdout.strip().splitlines()[-1])
    finally:
        server.kill()
        server.wait()
    assert {"BipedStepDown-v0", "BipedStepDownContinuous-v0"} <= set(out["warnings"])
    assert all(not w for w in out["warnings"].values()), out["warnings"]
    assert out["backend"].lower() != "agg", out["backend"]
    assert out["figures"] == [[[320, 480, 3]]] and out["figures_after_close"] == 0  # one window, one frame


def test_the_vector_entry_point_renders_every_sub_env():
    venv = gym.make_vec("BipedStepDown-v0", 2, vectorization_mode="vector_entry_point", render_mode="rgb_array")
    venv.reset(seed=0)
    venv.step(np.zeros(2, dtype=np.int64))
    frames = venv.render()
    assert len(frames) == 2 and all(f.shape == (320, 480, 3) for f in frames)
    venv.close()


def test_unsupported_modes_and_a_missing_display_are_refused_clearly(envmod, monkeypatch):
    with pytest.raises(AssertionError, match="ansi"):
        envmod.BipedStepDownEnv(render_mode="ansi")
    with pytest.raises(ValueError, match="render_size"):
        envmod.BipedStepDownEnv(render_mode="rgb_array", render_size=(4, 4))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(envmod.sys, "platform", "linux")
    with pytest.raises(gym.error.Error, match="needs a display.*DISPLAY"):
        envmod.BipedStepDownEnv(render_mode="human")
    env = envmod.BipedStepDownEnv()
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    env.close()
