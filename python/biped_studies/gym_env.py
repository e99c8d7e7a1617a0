"""Gymnasium environments over the BipedWalker FMU: one env step = one walking step = one
``fmi2DoStep``.

``import biped_studies`` registers (``gymnasium.make("biped_studies:BipedStepDown-v0")`` works
without importing first)

* ``BipedStepDown-v0`` — ``Discrete(21)``: action ``a`` is the set-point pulse φ_act = 0.1·a rad;
* ``BipedStepDownContinuous-v0`` — float32 ``Box(-1, 1, (1,))``: φ_act = (a + 1) rad, i.e.
  [−1, 1] mapped linearly onto 0–2 rad;
* ``BipedRandomStepDown-v0`` — as the first, the step-down's height drawn per episode from the
  paper's heights (``step_down="random"``);
* ``BipedRoughFloor-v0`` — a random rough floor per episode (``terrain="rough"``, see below),
  the episode ``distance`` (5 m) long;
* ``BipedScenario-v0`` — the paper's test scenario as one episode (``task="scenario"``): the
  step-downs 12, 14, …, 40 mm, each scheduled at the first heel strike at or after its time
  (2 s, 4 s, …, 30 s from the start; the env can act only at heel strikes, so each lands one
  step later than in the core's scenario, which schedules it mid-step), 34 s in all;
  ``terminated`` with outcome ``completed`` at the end, or on a fall; 400 steps at most;

all with ``max_episode_steps`` = 200 and a ``vector_entry_point``
(:class:`BipedStepDownVectorEnv`: ``gymnasium.make_vec(id, n, vectorization_mode="vector_entry_point")``
steps n FMU instances in one process; ``"sync"`` and ``"async"`` work too).

An episode is the paper's trial (§III), run by the core's trial state machine inside the FMU:

* It starts on the nominal PD limit cycle just after a heel strike. The walker meets a step-down of
  ``step_down`` m (36 mm by default; ``"random"``: one of the paper's heights drawn with the
  env's ``np_random``; ``reset(options={"step_down": h})`` for one episode) at landing
  ``drop_landing`` (3).
* ``step(action)`` sets the FMU input ``step_action`` and calls ``fmi2DoStep`` once: with the FMU
  parameter ``stop_at_heel_strike`` it returns (``fmi2Discard``, ``fmi2LastSuccessfulTime`` = the
  exact event time) right after the next heel strike or fall. The core applies φ_act as a
  rectangular pulse of ``pulse_duration`` (0.1 s) from the heel strike, exactly as its own
  learning controller does, and scores the step.
* Reward, outcome and ω_dv are the FMU's outputs ``last_reward``, ``trial_end``, ``omega_dv``
  (the core's, not recomputed here): 5 − φ_act(k−1) − ω_dv(k) per heel strike, −100 and
  ``terminated`` on a fall; ``terminated`` also when the walker is back on the cycle
  (``converge_steps`` heel strikes with |ω_dv| < ``converge_threshold`` after the step-down);
  ``truncated`` at ``max_steps`` steps (the core's step cap, = ``max_episode_steps``).
* Observation: ``[ω_dv]`` (rad/s, the last heel strike's), or with ``observation="full"``
  ``[ω_dv, q1, q2, q1d, q2d, hip_y]`` (the state just after the last heel strike). At the end of
  an episode the core has already started the next trial on the cycle: the terminal observation
  keeps the last heel strike's ω_dv (and, in "full", the state of the step before a fall, or the
  cycle's start state after convergence or truncation).
* ``info``: ``outcome`` ("walking", "fell", "converged", "truncated"; "completed" at the end of
  the scenario), ``fell``, ``converged``, ``step_down_m``, ``heel_strike_time`` (s, exact),
  ``time`` (s, FMU time), ``omega_dv``, ``phi_act``, ``step``, ``on_lower_floor``.

**Terrain** (``terrain=``): ``"step_downs"`` (the default: the step-down of ``step_down`` above),
``"flat"`` (no step-down), or a rough floor: ``"rough"`` (the defaults of :class:`RoughFloor`),
a :class:`RoughFloor` or a dict of its fields (``h``: steps uniform in ±h m at each segment's
start; ``segment``: segment lengths uniform in [a, b] m; ``slope``: each segment's slope uniform
in ±s rad; ``start``: where the first segment starts, m, level before it). Each episode draws a
new floor from the env's ``np_random`` (so ``reset(seed=s)`` gives the same floor), writes it as
a ``biped-rl/floor`` profile into the env's temporary directory and re-initialises the FMU with
``floor_profile`` naming it (the FMU reads and checks the file; a floor has at most 100,000
segments). On a rough floor:

* the episode is a walk of ``distance`` m: ``truncated`` when the hip passes ``distance`` m
  (outcome ``"truncated"``), ``terminated`` on a fall (−100); ``max_steps`` caps the steps too
  (a walker that stalls without falling);
* the reward is the FMU's 5 − φ_act(k−1) − ω_dv(k) per heel strike, as above (the trial does not
  end on convergence: one trial per episode);
* the observation is as above (``[ω_dv]``, or ``observation="full"``); ``info`` adds
  ``floor_height`` (m, the floor under the hip) and ``hip_x`` (m), as on every terrain.

The walker is the paper's (``configuration="paper"``, the default); ``configuration="recommended"``
takes the FMU's own start values, the walker whose policy the FMU ships. ``fmu_params`` override
either.

The env acts on every step; the paper's agent only acts when ω_dv > 0.1 (and sends action 0
otherwise): that rule belongs to the agent (see ``examples/train_sarsa_gym.py``).

Resets: ``reset(seed=...)`` restores the FMU state saved after initialisation, so a seeded episode
is the same bit for bit whatever ran before. ``reset()`` without a seed after an episode that the
core ended itself continues with the trial the core has just started (no FMU state copy; the only
difference to a restored start is the absolute time, which shifts the last bits of the floats), so
a vector env's sub-env k equals a single env given the same seed and the same actions.
"""

from __future__ import annotations

import ctypes
import dataclasses
import json
import math
import operator
import os
import shutil
import sys
import tempfile
import time as _time
from typing import Any, Mapping, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .fmu import FmuModel, Walker, find_fmu, load_model
from .protocols import PAPER_HEIGHTS, trial_ends
from .render import FloorProfile, Pose, WalkerRenderer
from .terrain import FLOOR_FORMAT, FLOOR_VERSION, RoughFloor

ENV_ID = "BipedStepDown-v0"
ENV_ID_CONTINUOUS = "BipedStepDownContinuous-v0"
ENV_ID_RANDOM = "BipedRandomStepDown-v0"
ENV_ID_SCENARIO = "BipedScenario-v0"
ENV_ID_ROUGH = "BipedRoughFloor-v0"
MAX_EPISODE_STEPS = 200
#: The scenario's 34 s are about 80 nominal steps; the cap only stops a walker that stalls.
SCENARIO_MAX_STEPS = 400

#: Outputs read after every step (one fmi2GetReal and one fmi2GetInteger).
REAL_OUTPUTS = ("omega_dv", "last_reward", "last_heel_strike_time", "q1", "q2", "q1d", "q2d", "hip_y", "hip_x",
                "floor_height")
INTEGER_OUTPUTS = ("trial_count", "trial_end")

#: Outputs a rendered frame draws (read after every frame-sized step).
FRAME_REAL_OUTPUTS = ("hip_x", "hip_y", "stance_foot_x", "stance_foot_y", "swing_foot_x", "swing_foot_y", "phi_act")
FRAME_INTEGER_OUTPUTS = ("stance_leg",)

_FMI_OK, _FMI_WARNING, _FMI_DISCARD = 0, 1, 2
_LAST_SUCCESSFUL_TIME = 2  # fmi2StatusKind fmi2LastSuccessfulTime


class _FmuSteps:
    """One FMU instance driven one walking step per ``fmi2DoStep`` through the FMU's C functions
    with preallocated buffers: per step one fmi2SetReal, fmi2DoStep, fmi2GetRealStatus,
    fmi2GetReal and fmi2GetInteger (fmpy's wrappers are bypassed on this path only; set-up,
    state copies and error messages go through :class:`Walker`)."""

    def __init__(self, model: FmuModel, params: Mapping[str, Any], instance_name: str, configuration: str):
        self.walker = Walker(model, instance_name=instance_name, configuration=configuration)
        self.walker.start(params)
        s = self.walker.slave
        self._dll, self._comp = s.dll, s.component
        vr = lambda n: model.var(n).vr  # noqa: E731
        self._action_vr = (ctypes.c_uint * 2)(vr("step_action"), vr("step_down_height"))
        self._action = (ctypes.c_double * 2)(0.0, 0.0)
        self._real_vr = (ctypes.c_uint * len(REAL_OUTPUTS))(*[vr(n) for n in REAL_OUTPUTS])
        self.real = (ctypes.c_double * len(REAL_OUTPUTS))()
        self._int_vr = (ctypes.c_uint * len(INTEGER_OUTPUTS))(*[vr(n) for n in INTEGER_OUTPUTS])
        self.integer = (ctypes.c_int * len(INTEGER_OUTPUTS))()
        #: ``trial_end`` codes → the core's names, from the model description.
        self.outcomes = trial_ends(model)
        self._frame_vr = (ctypes.c_uint * len(FRAME_REAL_OUTPUTS))(*[vr(n) for n in FRAME_REAL_OUTPUTS])
        self.frame_real = (ctypes.c_double * len(FRAME_REAL_OUTPUTS))()
        self._frame_int_vr = (ctypes.c_uint * len(FRAME_INTEGER_OUTPUTS))(*[vr(n) for n in FRAME_INTEGER_OUTPUTS])
        self.frame_integer = (ctypes.c_int * len(FRAME_INTEGER_OUTPUTS))()
        self._stop_time = ctypes.c_double(0.0)
        # Longest possible step: the core fails a step that lasts step_time_limit.
        self.horizon = 1.5 * float(self.walker.get(["step_time_limit"])["step_time_limit"]) + 1.0
        self.walker.save("start")
        self.time = 0.0
        self.fmu_seconds = 0.0  # wall time spent inside the FMU's step calls
        self.read()

    def _fail(self, function: str, status: int) -> None:
        raise self.walker.failed(function, status, f"t = {self.time}")

    def _get(self, real_vr, reals, int_vr, integers) -> None:
        """One fmi2GetReal and one fmi2GetInteger into the preallocated buffers."""
        dll, c = self._dll, self._comp
        st = dll.fmi2GetReal(c, real_vr, len(reals), reals)
        if st > _FMI_WARNING:
            self._fail("fmi2GetReal", st)
        st = dll.fmi2GetInteger(c, int_vr, len(integers), integers)
        if st > _FMI_WARNING:
            self._fail("fmi2GetInteger", st)

    def read(self) -> None:
        """The outputs the env reads after every step, into ``real`` and ``integer``."""
        self._get(self._real_vr, self.real, self._int_vr, self.integer)

    def restart(self, params: Mapping[str, Any]) -> None:
        """Re-initialises the FMU with ``params`` (a new floor) and saves its start state anew."""
        self.walker.start(params)
        self._dll, self._comp = self.walker.slave.dll, self.walker.slave.component
        self.walker.save("start")
        self.time = 0.0
        self.read()

    def restore(self) -> None:
        """Back to the state right after initialisation (t = 0)."""
        self.walker.restore("start")
        self.time = self.walker.time
        self.read()

    def read_frame(self) -> None:
        """The outputs a rendered frame draws, into ``frame_real`` and ``frame_integer``."""
        self._get(self._frame_vr, self.frame_real, self._frame_int_vr, self.frame_integer)

    def step(self, phi_act: float, step_down: float, frame_dt: float | None = None, on_frame=None) -> None:
        """One walking step with the pulse ``phi_act`` rad; ``step_down`` m (> 0, changed from the
        value the FMU saw last) lowers the floor under the next landing foot.

        With ``frame_dt`` (s), the step is taken in communication steps of that length, calling
        ``on_frame()`` after each one that ends before the heel strike (the outputs then hold
        that instant). The core integrates on its own grid and reads communication points off
        its dense output, so the walk is the same bit for bit as in one ``fmi2DoStep``."""
        dll, c = self._dll, self._comp
        t0 = _time.perf_counter()
        self._action[0] = phi_act
        self._action[1] = step_down
        st = dll.fmi2SetReal(c, self._action_vr, 2, self._action)
        if st > _FMI_WARNING:
            self._fail("fmi2SetReal", st)
        start = self.time
        h = self.horizon if frame_dt is None else frame_dt
        while True:
            st = dll.fmi2DoStep(c, self.time, h, 1)
            if st == _FMI_DISCARD:
                break
            if st > _FMI_DISCARD:
                self._fail("fmi2DoStep", st)
            self.time += h
            if frame_dt is None or self.time - start > self.horizon:
                raise RuntimeError(f"no heel strike and no fall within {self.horizon} s from t = {start} s")
            self.fmu_seconds += _time.perf_counter() - t0
            self.read_frame()
            on_frame()
            t0 = _time.perf_counter()
        st = dll.fmi2GetRealStatus(c, _LAST_SUCCESSFUL_TIME, ctypes.byref(self._stop_time))
        if st > _FMI_WARNING:
            self._fail("fmi2GetRealStatus", st)
        self.time = self._stop_time.value
        self.read()
        self.fmu_seconds += _time.perf_counter() - t0

    def close(self) -> None:
        self.walker.close()


#: The paper's test scenario (§IV; the core's ``Scenario::default``): step-downs of 12, 14, …,
#: 40 mm, the first at t = 2 s and then every 2 s, and 4 s of walking after the last.
SCENARIO_HEIGHTS = tuple(0.012 + 0.002 * i for i in range(15))
SCENARIO_FIRST, SCENARIO_INTERVAL, SCENARIO_TAIL = 2.0, 2.0, 4.0
SCENARIO_END = SCENARIO_FIRST + SCENARIO_INTERVAL * (len(SCENARIO_HEIGHTS) - 1) + SCENARIO_TAIL


def scenario_drop_time(i: int) -> float:
    """When the scenario's step-down i is due, s from the episode's start."""
    return SCENARIO_FIRST + SCENARIO_INTERVAL * i


RENDER_MODES = ["rgb_array", "rgb_array_list", "human"]
RENDER_FPS = 50


class UnsupportedRenderMode(gym.error.Error, ValueError, AssertionError):
    """A render mode the env does not offer (an ``AssertionError`` as from the check in
    Gymnasium's env template, and a ``ValueError``)."""


def _check_render_mode(render_mode: Any, modes: Sequence[str]) -> None:
    if render_mode is not None and render_mode not in modes:
        raise UnsupportedRenderMode(f"render_mode {render_mode!r} is not supported; the modes are {list(modes)}")


def _display_problem() -> str | None:
    """Why no window can open here, or None (Linux needs an X11 or Wayland display)."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return ("render_mode='human' needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set; "
                "on a headless machine use render_mode='rgb_array' or 'rgb_array_list' "
                "(and gymnasium.wrappers.RecordVideo or gymnasium.utils.save_video)")
    return None


class _Window:
    """A matplotlib window showing frames at the env's frame rate ("human" mode)."""

    def __init__(self, fps: int):
        import matplotlib.pyplot as plt

        self._plt, self._pause = plt, 1.0 / fps
        self._image = None

    def show(self, frame: np.ndarray) -> None:
        if self._image is None:
            self._plt.ion()
            fig, ax = self._plt.subplots(figsize=(frame.shape[1] / 100, frame.shape[0] / 100), dpi=100)
            ax.set_axis_off()
            fig.subplots_adjust(0, 0, 1, 1)
            self._image = ax.imshow(frame)
        else:
            self._image.set_data(frame)
        self._plt.pause(self._pause)

    def close(self) -> None:
        if self._image is not None:
            self._plt.close(self._image.figure)
            self._image = None


class BipedStepDownEnv(gym.Env):
    """See the module docstring."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": RENDER_FPS}

    def __init__(
        self,
        fmu_path: str | os.PathLike | None = None,
        *,
        continuous: bool = False,
        observation: str = "omega",
        step_down: float | str | None = 0.036,
        heights: Sequence[float] = PAPER_HEIGHTS,
        drop_landing: int = 3,
        pulse_duration: float = 0.1,
        n_actions: int = 21,
        action_step: float = 0.1,
        max_phi: float = 2.0,
        max_steps: int = MAX_EPISODE_STEPS,
        converge_steps: int = 10,
        converge_threshold: float = 0.1,
        fmu_params: Mapping[str, Any] | None = None,
        configuration: str = "paper",
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 320),
        task: str = "step-down",
        terrain: Any = "step_downs",
        distance: float = 5.0,
    ):
        super().__init__()
        _check_render_mode(render_mode, RENDER_MODES)
        if render_mode == "human" and (why := _display_problem()):
            raise gym.error.Error(why)
        if observation not in ("omega", "full"):
            raise ValueError(f"observation must be 'omega' or 'full', got {observation!r}")
        if task not in ("step-down", "scenario"):
            raise ValueError(f"task must be 'step-down' or 'scenario', got {task!r}")
        self.task = task
        # The terrain: today's step-down, none, or a rough floor drawn per episode.
        self.rough = None if terrain in ("step_downs", "flat") else RoughFloor.of(terrain)
        if self.rough is not None and task != "step-down":
            raise ValueError("a rough floor is a task of its own: give terrain with task='step-down'")
        if not (isinstance(distance, (int, float)) and not isinstance(distance, bool) and math.isfinite(distance)
                and distance > 0.0):
            raise ValueError(f"distance must be a positive length, m, got {distance!r}")
        self.terrain = terrain if self.rough is None else self.rough
        self.distance = float(distance)
        if terrain == "flat" or self.rough is not None:
            step_down = None
        # The ranges are the FMU's (its model description, generated from the core's table).
        self.model = load_model(find_fmu(fmu_path))
        self._check_height("step_down", step_down)
        landing = self.model.var("steps_before_drop")
        if not (isinstance(drop_landing, int) and landing.min + 1 <= drop_landing <= landing.max + 1):
            raise ValueError(f"drop_landing must be an integer in {landing.min + 1:.0f}..{landing.max + 1:.0f}, "
                             f"got {drop_landing!r}")
        cap = self.model.var("trial_max_steps")
        if not (isinstance(max_steps, int) and cap.min <= max_steps <= cap.max):
            raise ValueError(f"max_steps must be an integer in {cap.min:.0f}..{cap.max:.0f}, got {max_steps!r}")
        phi = self.model.var("step_action").max
        if not (math.isfinite(max_phi) and 0.0 < max_phi <= phi):
            raise ValueError(f"max_phi must be in (0, {phi:g}] rad, got {max_phi!r}")
        for h in heights:
            self._check_height("heights", h)
        if not (isinstance(render_size, (tuple, list)) and len(render_size) == 2
                and all(isinstance(v, int) and 16 <= v <= 8192 for v in render_size)):
            raise ValueError(f"render_size must be (width, height), integers in 16..8192 px, got {render_size!r}")
        self.render_mode = render_mode
        self.continuous = bool(continuous)
        self.observation_mode = observation
        self.step_down = step_down
        self.heights = tuple(float(h) for h in heights)
        self.drop_landing = drop_landing
        self.action_step = float(action_step)
        self.max_phi = float(max_phi)
        self.max_steps = max_steps
        if self.continuous:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        else:
            if not (isinstance(n_actions, int) and n_actions >= 1 and (n_actions - 1) * action_step <= phi):
                raise ValueError(f"n_actions must be >= 1 with (n_actions - 1)·action_step <= {phi:g} rad, got {n_actions}")
            self.action_space = spaces.Discrete(n_actions)
        n_obs = 1 if observation == "omega" else 6
        # Nothing bounds ω_dv, the angles or the rates a priori: the bounds are the largest finite
        # float, as Gymnasium's CartPole declares its velocities (an infinite bound draws a warning
        # from check_env and breaks samplers; a made-up finite one could be crossed).
        big = np.finfo(np.float64).max
        self.observation_space = spaces.Box(-big, big, shape=(n_obs,), dtype=np.float64)

        user = dict(fmu_params or {})
        owned = {"controller_mode", "stop_at_heel_strike", "end_trials", "restart_after_fall", "stop_on_fall",
                 "trial_step_down", "steps_before_drop", "trial_max_steps"}
        if self.rough is not None:
            owned.add("floor_profile")
        if owned & user.keys():
            raise ValueError(f"fmu_params must not set {sorted(owned & user.keys())}: the environment sets them")
        self.fmu_params = {
            **user,
            "controller_mode": 3,
            "stop_at_heel_strike": True,
            "end_trials": True,
            "restart_after_fall": True,
            "stop_on_fall": False,
            "trial_step_down": 0.0,  # the env schedules each episode's drop (input step_down_height)
            "steps_before_drop": drop_landing - 1,  # the trial's convergence counts after the drop
            "trial_max_steps": max_steps,
            "pulse_duration": float(pulse_duration),
            "converge_steps": int(converge_steps),
            "converge_threshold": float(converge_threshold),
        }
        if task == "scenario" or self.rough is not None:
            # One long episode: the trial ends only in a fall; the env ends it (after the scenario,
            # or when the hip has passed `distance` on a rough floor).
            self.fmu_params["end_trials"] = False
        self._floor_dir = None
        if self.rough is not None:
            # Each episode's floor is written here (and read by the FMU when it is set).
            self._floor_dir = tempfile.mkdtemp(prefix="biped-floor-")
            self._floor_file = os.path.join(self._floor_dir, "floor.json")
            with open(self._floor_file, "w") as f:
                f.write(json.dumps({"format": FLOOR_FORMAT, "version": FLOOR_VERSION, "segments": []}))
            self.fmu_params["floor_profile"] = self._floor_file
        self.configuration = configuration  # checked by FmuModel.start_values
        self._fmu = _FmuSteps(self.model, self.fmu_params, "gym", configuration)
        self._k = 0
        self._height = 0.0
        self._done = True
        self._core_restarted = False  # the core has started a new trial at the end of the last episode
        self._trials = int(self._fmu.integer[0])
        self._obs = self._observe()
        # Rendering: the frames the walker's outputs give, the floor as the feet found it.
        self._renderer = None
        self._window = None
        self._frames: list[np.ndarray] = []
        self._pose: Pose | None = None
        self._floor = FloorProfile()
        if render_mode is not None:
            geometry = self._fmu.walker.get(["leg_length", "foot_radius"])
            self._renderer = WalkerRenderer(float(geometry["leg_length"]), float(geometry["foot_radius"]),
                                            width=render_size[0], height=render_size[1], max_phi=phi)
            if render_mode == "human":
                self._window = _Window(RENDER_FPS)

    def _check_height(self, name: str, h: Any) -> None:
        if name == "step_down" and (h is None or h == "random"):
            return
        lo, hi = self.model.var("step_down_height").min, self.model.var("step_down_height").max
        if isinstance(h, bool) or not isinstance(h, (int, float)) or not (lo <= float(h) <= hi):
            also = ", 'random' or None" if name == "step_down" else ""
            raise ValueError(f"{name} must be a height in [{lo:g}, {hi:g}] m{also}, got {h!r}")

    # ----- time spent in the FMU (for the benchmark) -----

    @property
    def fmu_seconds(self) -> float:
        """Wall time spent inside the FMU's per-step C calls since construction, s."""
        return self._fmu.fmu_seconds

    # ----- helpers -----

    def _observe(self) -> np.ndarray:
        r = self._fmu.real
        if self.observation_mode == "omega":
            return np.array([r[0]], dtype=np.float64)
        return np.array([r[0], r[3], r[4], r[5], r[6], r[7]], dtype=np.float64)

    def _info(self, phi: float, outcome: str) -> dict[str, Any]:
        r = self._fmu.real
        return {
            "outcome": outcome,
            "fell": outcome == "fell",
            "converged": outcome == "converged",
            "step_down_m": self._height,
            "heel_strike_time": float(r[2]),
            "time": self._fmu.time,
            "omega_dv": float(r[0]),
            "phi_act": phi,
            "step": self._k,
            "on_lower_floor": self._height > 0.0 and self._k >= self.drop_landing,
            "hip_x": float(r[8]),
            "floor_height": float(r[9]),
        }

    def action_to_phi(self, action: Any) -> float:
        """The set-point pulse φ_act of an action, rad (ValueError outside the action space)."""
        if self.continuous:
            a = np.asarray(action, dtype=np.float32).reshape(-1)
            if a.shape != (1,) or not np.isfinite(a[0]) or not -1.0 <= a[0] <= 1.0:
                raise ValueError(f"action must be one finite value in [-1, 1], got {action!r}")
            return (float(a[0]) + 1.0) * 0.5 * self.max_phi
        try:
            if isinstance(action, (bool, np.bool_)):
                raise TypeError
            a = operator.index(action)
        except TypeError:
            raise ValueError(f"action must be an integer in 0..{self.action_space.n - 1}, got {action!r}") from None
        if not 0 <= a < self.action_space.n:
            raise ValueError(f"action {a} is not in 0..{self.action_space.n - 1}")
        return a * self.action_step

    # ----- Gymnasium API -----

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"step_down"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)} (known: step_down)")
        sd = options.get("step_down", self.step_down)
        self._check_height("step_down", sd)
        if sd == "random":
            height = float(self.heights[int(self.np_random.integers(len(self.heights)))])
        else:
            height = float(sd or 0.0)
        # The drop at landing 1 must be scheduled before the first doStep, which only a restored
        # FMU (that saw no drop yet) guarantees; otherwise the core's new trial is used as it is.
        # A scenario always starts from the restored start (its times count from there).
        if self.rough is not None:
            # A new floor from the env's np_random: written, then read by the re-initialised FMU.
            with open(self._floor_file, "w") as f:
                f.write(self.rough.profile(self.np_random, self.distance + 1.0))
            self._fmu.restart(self.fmu_params)
        elif (seed is not None or not self._core_restarted or (self.drop_landing == 1 and height > 0.0)
                or self.task == "scenario"):
            self._fmu.restore()
        self._height = 0.0 if self.task == "scenario" else height
        self._next_drop = 0  # scenario: the next of SCENARIO_HEIGHTS
        self._trials = int(self._fmu.integer[0])
        self._k = 0
        self._done = False
        self._core_restarted = False
        self._obs = self._observe()
        if self._renderer is not None:
            self._frames.clear()
            self._renderer.reset_camera()
            self._fmu.read_frame()
            self._floor.clear()
            self._level = self._fmu.frame_real[3]  # the stance sole's height: the floor's
            self._pose = self._read_pose()
            self._emit()
        return self._obs.copy(), self._info(0.0, "walking")

    # ----- rendering -----

    def _read_pose(self, fallen: bool = False) -> Pose:
        f = self._fmu.frame_real
        return Pose((f[0], f[1]), (f[2], f[3]), (f[4], f[5]), int(self._fmu.frame_integer[0]), f[6], fallen)

    def _emit(self) -> None:
        """Draws the pose (list and human modes: every frame; rgb_array draws on render())."""
        if self.render_mode == "rgb_array":
            return
        frame = self._renderer.frame(self._pose, self._floor)
        if self._window is not None:
            self._window.show(frame)
        else:
            self._frames.append(frame)

    def _on_frame(self) -> None:
        self._pose = self._read_pose()
        self._emit()

    def _heel_strike_seen(self) -> None:
        """After a heel strike inside the episode: the floor where the new stance foot landed
        (a step lies halfway between the old and the new contact, as the core places it)."""
        self._fmu.read_frame()
        f = self._fmu.frame_real
        if f[3] != self._level:
            self._floor.add_step(0.5 * (f[2] + f[4]), f[3])
            self._level = f[3]
        self._pose = self._read_pose()
        self._emit()

    def render(self):
        """``rgb_array``: the walker now (at the last heel strike), ``(H, W, 3)`` uint8;
        ``rgb_array_list``: the frames since the last ``render()`` or ``reset()``, one per
        1/``render_fps`` s of walking; ``human``: None (the window shows the walk as it goes)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render mode; "
                            "create the env with render_mode='rgb_array', e.g. gym.make(id, render_mode='rgb_array')")
            return None
        if self.render_mode == "rgb_array":
            return self._renderer.frame(self._pose, self._floor)
        if self.render_mode == "rgb_array_list":
            frames, self._frames = self._frames, []
            return frames
        return None

    def step(self, action):
        phi, reward, outcome = self._walk(action)
        return (self._obs.copy(), reward, outcome in ("fell", "converged", "completed"), outcome == "truncated",
                self._info(phi, outcome))

    def _walk(self, action) -> tuple[float, float, str]:
        """One walking step: (φ_act, reward, outcome); the observation is left in ``self._obs``."""
        if self._done:
            raise RuntimeError("step() called on a finished episode; call reset()")
        phi = self.action_to_phi(action)
        # The FMU sees 0 at every step but the one that starts at landing drop_landing − 1, so the
        # height (edge-triggered input) is a new value exactly then: the next landing is lower.
        fmu = self._fmu
        if self.task == "scenario":
            drop = 0.0
            if self._next_drop < len(SCENARIO_HEIGHTS) and fmu.time >= scenario_drop_time(self._next_drop):
                drop = self._height = SCENARIO_HEIGHTS[self._next_drop]
                self._next_drop += 1
        else:
            drop = self._height if self._height > 0.0 and self._k == self.drop_landing - 1 else 0.0
        if self.render_mode in ("rgb_array_list", "human"):
            fmu.step(phi, drop, 1.0 / RENDER_FPS, self._on_frame)
        else:
            fmu.step(phi, drop)
        self._k += 1
        trials = int(fmu.integer[0])
        if trials != self._trials:  # the core ended the trial at this step (and started the next)
            outcome = fmu.outcomes.get(int(fmu.integer[1]))
            if outcome is None:
                raise RuntimeError(f"the FMU started a new trial without a trial_end code ({fmu.integer[1]})")
            self._trials = trials
            self._core_restarted = True
            self._done = True
            if outcome != "fell":
                self._obs = self._observe()  # ω_dv of this heel strike (the state: the new trial's)
            elif self._renderer is not None:
                # The outputs are the next trial's start: the fall shows as the last pose, tinted.
                self._pose = dataclasses.replace(self._pose, fallen=True)
                self._emit()
        else:
            outcome = "walking"
            self._obs = self._observe()
            if self._renderer is not None:
                self._heel_strike_seen()
            if self.task == "scenario" and fmu.time >= SCENARIO_END:
                outcome = "completed"
                self._done = True
            elif self.rough is not None and fmu.real[8] >= self.distance:
                outcome = "truncated"  # the walk of `distance` m is done
                self._done = True
            elif (self.task == "scenario" or self.rough is not None) and self._k >= self.max_steps:
                # The core's step cap ends only trials that end without a fall: this one cannot.
                outcome = "truncated"
                self._done = True
        return phi, float(fmu.real[1]), outcome

    def close(self) -> None:
        window = getattr(self, "_window", None)
        if window is not None:
            window.close()
        fmu = getattr(self, "_fmu", None)
        if fmu is not None:
            fmu.close()
            self._fmu = None
        if getattr(self, "_floor_dir", None) is not None:
            shutil.rmtree(self._floor_dir, ignore_errors=True)
            self._floor_dir = None
        super().close()


class BipedStepDownVectorEnv(VectorEnv):
    """``num_envs`` :class:`BipedStepDownEnv` (one FMU instance each) stepped in one process, with
    Gymnasium's next-step autoreset (as ``SyncVectorEnv``): the step after an episode ended
    resets that sub-env and returns its first observation with reward 0. ``reset(seed=s)`` seeds
    sub-env k with s + k. ``fmu_seconds`` is the wall time spent inside the FMUs."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array", "rgb_array_list"],
                "render_fps": RENDER_FPS}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, **kwargs: Any):
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        _check_render_mode(kwargs.get("render_mode"), self.metadata["render_modes"])
        self.render_mode = kwargs.get("render_mode")
        if max_episode_steps is not None:
            kwargs.setdefault("max_steps", int(max_episode_steps))
        self.envs = [BipedStepDownEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = num_envs
        self.single_action_space = self.envs[0].action_space
        self.single_observation_space = self.envs[0].observation_space
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._obs = np.zeros((num_envs,) + self.single_observation_space.shape, dtype=np.float64)
        # The sub-envs' info, field by field (the keys of BipedStepDownEnv's info).
        self._info_arrays = {
            "outcome": np.full(num_envs, "walking", dtype=object),
            "fell": np.zeros(num_envs, dtype=bool),
            "converged": np.zeros(num_envs, dtype=bool),
            "step_down_m": np.zeros(num_envs),
            "heel_strike_time": np.zeros(num_envs),
            "time": np.zeros(num_envs),
            "omega_dv": np.zeros(num_envs),
            "phi_act": np.zeros(num_envs),
            "step": np.zeros(num_envs, dtype=np.int64),
            "on_lower_floor": np.zeros(num_envs, dtype=bool),
            "hip_x": np.zeros(num_envs),
            "floor_height": np.zeros(num_envs),
        }

    @property
    def fmu_seconds(self) -> float:
        return sum(e.fmu_seconds for e in self.envs)

    def _record(self, k: int, env: BipedStepDownEnv, phi: float, outcome: str) -> None:
        a = self._info_arrays
        r = env._fmu.real
        a["outcome"][k] = outcome
        a["fell"][k] = outcome == "fell"
        a["converged"][k] = outcome == "converged"
        a["step_down_m"][k] = env._height
        a["heel_strike_time"][k] = r[2]
        a["time"][k] = env._fmu.time
        a["omega_dv"][k] = r[0]
        a["phi_act"][k] = phi
        a["step"][k] = env._k
        a["on_lower_floor"][k] = env._height > 0.0 and env._k >= env.drop_landing
        a["hip_x"][k] = r[8]
        a["floor_height"][k] = r[9]

    def _infos(self) -> dict[str, Any]:
        mask = np.ones(self.num_envs, dtype=bool)
        out: dict[str, Any] = {}
        for key, values in self._info_arrays.items():
            out[key] = values.copy()
            out["_" + key] = mask
        return out

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))  # the vector env's own np_random
            seeds = [None if seed is None else int(seed) + k for k in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        for k, (env, s) in enumerate(zip(self.envs, seeds)):
            self._obs[k], _ = env.reset(seed=s, options=options)
            self._record(k, env, 0.0, "walking")
        self._autoreset[:] = False
        return self._obs.copy(), self._infos()

    def step(self, actions):
        n = self.num_envs
        rewards = np.zeros(n, dtype=np.float64)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        for k, env in enumerate(self.envs):
            if self._autoreset[k]:
                self._obs[k], _ = env.reset()
                phi, outcome = 0.0, "walking"
            else:
                phi, rewards[k], outcome = env._walk(actions[k])
                self._obs[k] = env._obs
                terminated[k] = outcome in ("fell", "converged", "completed")
                truncated[k] = outcome == "truncated"
            self._record(k, env, phi, outcome)
        self._autoreset = terminated | truncated
        return self._obs.copy(), rewards, terminated, truncated, self._infos()

    def render(self):
        """Each sub-env's :meth:`BipedStepDownEnv.render`, as a tuple (None without a render mode)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render mode")
            return None
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()


#: The registered tasks: id → (its kwargs, what it is). Versioned: a change of reward,
#: termination or observation takes a new version.
TASKS = {
    ENV_ID: ({"continuous": False}, "the paper's single step-down (36 mm at the 3rd landing), Discrete(21)"),
    ENV_ID_CONTINUOUS: ({"continuous": True}, "the same with a float32 Box(-1, 1) action mapped onto 0-2 rad"),
    ENV_ID_RANDOM: ({"continuous": False, "step_down": "random"},
                    "one step-down per episode, its height drawn from the paper's {12, 16, ..., 40} mm"),
    ENV_ID_SCENARIO: ({"continuous": False, "task": "scenario"},
                      "the paper's test scenario as one episode: 15 step-downs of 12-40 mm, 2 s apart, 34 s"),
    ENV_ID_ROUGH: ({"continuous": False, "terrain": "rough"},
                   "a random rough floor per episode (steps in ±3 mm every 0.2-0.6 m from 0.5 m), a walk of 5 m"),
}


def register_envs() -> None:
    """Registers the tasks of :data:`TASKS` (idempotent)."""
    entry = "biped_studies.gym_env:BipedStepDownEnv"
    vector_entry = "biped_studies.gym_env:BipedStepDownVectorEnv"
    for env_id, (kwargs, _) in TASKS.items():
        if env_id not in gym.registry:
            steps = SCENARIO_MAX_STEPS if kwargs.get("task") == "scenario" else MAX_EPISODE_STEPS
            gym.register(id=env_id, entry_point=entry, vector_entry_point=vector_entry,
                         max_episode_steps=steps, kwargs=kwargs)


register_envs()


def benchmark(fmu_path: str | os.PathLike | None = None, steps: int = 20_000, vector_sizes: Sequence[int] = (8, 32),
              compare_modes: Sequence[str] = ("sync", "async"), seed: int = 0) -> list[dict[str, Any]]:
    """Env steps per second with uniformly random actions on ``BipedStepDown-v0`` (36 mm), episodes
    reset as they end: one ``gymnasium.make`` env (with its standard wrappers), the vector env of
    each size in ``vector_sizes`` (one process), and ``compare_modes`` of Gymnasium's own vector
    envs with the smallest size. An env step is one walking step (next-step autoreset steps,
    which only reset, are not counted). ``fmu_share`` is the fraction of the wall time spent
    inside the FMU's per-step C calls, ctypes marshalling included (``None`` where the FMUs run in
    other processes). ``env_steps_per_cpu_s`` divides by this process's CPU time instead of the
    wall time: the figure a machine shared with other work would give unloaded (``None`` for
    subprocesses)."""
    out = []
    rng = np.random.default_rng(seed)

    def row(what: str, n_envs: int, walked: int, seconds: float, cpu_s: float | None, fmu_s: float | None,
            episodes: int) -> None:
        out.append({"what": what, "envs": n_envs, "env_steps": walked, "seconds": seconds,
                    "env_steps_per_s": walked / seconds,
                    "env_steps_per_cpu_s": None if cpu_s is None else walked / max(cpu_s, 1e-9),
                    "fmu_share": None if fmu_s is None else fmu_s / seconds,
                    "steps_per_episode": walked / max(episodes, 1)})

    env = gym.make(ENV_ID, fmu_path=fmu_path)
    actions = rng.integers(0, 21, size=steps)
    env.reset(seed=seed)
    f0, episodes = env.unwrapped.fmu_seconds, 0
    c0, t0 = _time.process_time(), _time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(int(a))
        if term or trunc:
            env.reset()
            episodes += 1
    row("gymnasium.make, 1 env", 1, steps, _time.perf_counter() - t0, _time.process_time() - c0,
        env.unwrapped.fmu_seconds - f0, episodes)
    env.close()

    def run_vector(v, n: int, what: str, fmu_seconds) -> None:
        v.reset(seed=seed)
        batches = rng.integers(0, 21, size=(max(1, steps // n), n))
        resetting = np.zeros(n, dtype=bool)
        walked = episodes = 0
        f0 = fmu_seconds()
        c0, t0 = _time.process_time(), _time.perf_counter()
        for a in batches:
            _, _, term, trunc, _ = v.step(a)
            walked += int(n - resetting.sum())
            resetting = term | trunc
            episodes += int(resetting.sum())
        seconds, cpu = _time.perf_counter() - t0, _time.process_time() - c0
        f1 = fmu_seconds()
        row(what, n, walked, seconds, None if f1 is None else cpu, None if f1 is None else f1 - f0, episodes)
        v.close()

    for n in vector_sizes:
        v = gym.make_vec(ENV_ID, n, vectorization_mode="vector_entry_point", fmu_path=fmu_path)
        run_vector(v, n, f"vector_entry_point, {n} envs", lambda v=v: v.fmu_seconds)
    n = min(vector_sizes) if vector_sizes else 8
    for mode in compare_modes:
        kwargs = {"vector_kwargs": {"context": "spawn"}} if mode == "async" else {}
        v = gym.make_vec(ENV_ID, n, vectorization_mode=mode, fmu_path=fmu_path, **kwargs)
        if mode == "sync":
            run_vector(v, n, f"sync (SyncVectorEnv), {n} envs", lambda v=v: sum(e.unwrapped.fmu_seconds for e in v.envs))
        else:
            run_vector(v, n, f"async (subprocesses), {n} envs", lambda: None)
    return out
