"""What one run of each study does with the FMU, and how its outcome is classified.

Every protocol is a function ``(walker, params, protocol) -> dict`` where ``params`` are FMU
parameters (by name) and ``protocol`` the settings of the run that are not FMU variables
(heights, durations, thresholds). The returned dict holds only JSON-able values (numbers,
strings, booleans, lists) and becomes one row of the study's table.

Heel strikes are seen through the ``step_count`` output: the FMU's trajectory does not depend on
the communication step (it integrates on its own grid and interpolates), so the step ``dt`` only
has to be short enough that no two heel strikes fall into one communication step (a step lasts
≥ 0.15 s in every gait seen; the default dt is 0.01 s). Should two heel strikes land in one
communication step anyway, the run fails loudly instead of silently missing one ω_dv.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

from .fmu import FmuError, Walker

#: The paper's step-down heights, m (12, 16, ..., 40 mm).
PAPER_HEIGHTS = (0.012, 0.016, 0.020, 0.024, 0.028, 0.032, 0.036, 0.040)

#: Output names used by the protocols (FMU variables).
OUT_STEPS = "step_count"
OUT_TRIALS = "trial_count"
OUT_FALLEN = "fallen"
OUT_OMEGA = "omega_dv"
OUT_TRIAL_P = "trial_average_reward"
OUT_TRIAL_END = "trial_end"
OUT_TRIAL_STEPS = "trial_steps_done"

IN_OFFSET = "set_point_offset"
IN_STEP_DOWN = "step_down_height"


def trial_ends(model) -> dict[int, str]:
    """The core's trial ends by ``trial_end`` code ("fell", "converged", "truncated"), read from
    the FMU's model description (its Enumeration type; code 0, "none", left out)."""
    return {code: name for code, name in model.item_names(OUT_TRIAL_END).items() if code != 0}


class ProtocolError(RuntimeError):
    """The run could not be carried out as specified (e.g. a communication step too long)."""


def _strikes_error(n: int, dt: float, t: float) -> ProtocolError:
    return ProtocolError(
        f"{n} heel strikes within one communication step of {dt} s ending at t = {t:.4f} s; "
        "use a shorter dt (protocol key `dt`)"
    )


def _get(protocol: Mapping[str, Any], key: str, default: Any) -> Any:
    v = protocol.get(key, default)
    return default if v is None else v


def enumeration_codes(model, params: Mapping[str, Any]) -> dict[str, Any]:
    """``params`` with each Enumeration value given by its item name (``agent_kind = "linear"``)
    replaced by its code, from the FMU's model description; a code, or a number as text, is kept
    as it is. A name the Enumeration does not have is a ValueError naming the ones it has."""
    out = dict(params)
    for name, value in params.items():
        items = model.enumerations.get(name) if isinstance(value, str) else None
        if not items:
            continue
        codes = {item: code for code, item in items.items()}
        if value in codes:
            out[name] = codes[value]
            continue
        try:
            float(value)
        except ValueError:
            raise ValueError(f"`{name}` = {value!r} is not one of {', '.join(sorted(codes))}") from None
    return out


# --------------------------------------------------------------------------- stability map


def stability(walker: Walker, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> dict[str, Any]:
    """Fig. 4 point: PD only from the FMU's default start, ``sim_time`` s (default 20).

    Classification (column ``classification``; ``stable`` is True only for "stable"):

    * ``no_gait`` — the FMU refuses to initialise: its start is the period-1 limit cycle of the
      given gains, and there is none that is stable (its own Newton + Floquet test);
    * ``fell`` — the ``fallen`` output became true within ``sim_time``;
    * ``too_few_steps`` — fewer than ``window`` (10) heel strikes in ``sim_time``;
    * ``not_converged`` — some of the last ``window`` heel strikes have |ω_dv| ≥ ``threshold``
      (0.1 rad/s, the paper's convergence threshold);
    * ``stable`` — no fall, and each of the last ``window`` heel strikes has |ω_dv| < ``threshold``.

    ``period`` reports the periodicity of the last ``window`` ω_dv: 1 when their spread
    (max − min) is below ``periodic_tol`` (1e-3 rad/s), 2 when ω_dv(k) and ω_dv(k−2) agree to
    that tolerance but consecutive ones do not, else 0. Optional ``kick`` (rad): a set-point
    pulse of that size for ``kick_duration`` (0.1 s) at t = 0 (external set-point mode), to test
    the basin rather than the cycle itself.
    """
    sim_time = float(_get(protocol, "sim_time", 20.0))
    dt = float(_get(protocol, "dt", 0.01))
    window = int(_get(protocol, "window", 10))
    thr = float(_get(protocol, "threshold", 0.1))
    ptol = float(_get(protocol, "periodic_tol", 1e-3))
    kick = float(_get(protocol, "kick", 0.0))
    kick_duration = float(_get(protocol, "kick_duration", 0.1))
    p = dict(params)
    p.update(controller_mode=3 if kick else 0, restart_after_fall=False, stop_on_fall=False)
    base = {"sim_time": sim_time}
    try:
        walker.start(p)
    except FmuError as e:
        if e.no_gait:
            return {**base, "classification": "no_gait", "stable": False, "fell": False, "n_strikes": 0,
                    "note": str(e), "period": 0}
        raise
    rd = walker.reader([OUT_STEPS, OUT_FALLEN, OUT_OMEGA, "hip_x", "energy"])
    o = rd.read()
    hip0 = o["hip_x"]
    omegas: list[float] = []
    times: list[float] = []
    last = o[OUT_STEPS]
    fell = False
    fall_time = math.nan
    vr_off = walker.model.var(IN_OFFSET).vr if kick else None
    if kick:
        walker.set_real(vr_off, kick)
    n = int(math.ceil(sim_time / dt - 1e-9))
    kicked = bool(kick)
    for i in range(n):
        h = min(dt, sim_time - walker.time)
        if h <= 1e-12:
            break
        if kicked and walker.time + h > kick_duration - 1e-12:
            h = max(min(h, kick_duration - walker.time), 1e-9)
        walker.step(h)
        if kicked and walker.time >= kick_duration - 1e-12:
            walker.set_real(vr_off, 0.0)
            kicked = False
        o = rd.read()
        sc = o[OUT_STEPS]
        if sc > last:
            if sc - last > 1:
                raise _strikes_error(sc - last, dt, walker.time)
            omegas.append(o[OUT_OMEGA])
            times.append(walker.time)
            last = sc
        if o[OUT_FALLEN]:
            fell = True
            fall_time = walker.time
            break
    tail = omegas[-window:]
    out: dict[str, Any] = {
        **base,
        "fell": fell,
        "fall_time": fall_time,
        "n_strikes": len(omegas),
        "omega_dv_tail": tail,
        "omega_dv_max_abs_tail": max((abs(x) for x in tail), default=math.nan),
        "omega_dv_spread_tail": (max(tail) - min(tail)) if tail else math.nan,
        "energy_end": o["energy"],
    }
    if len(times) >= 2:
        k = min(len(times) - 1, window)
        out["step_period_s"] = (times[-1] - times[-1 - k]) / k
    else:
        out["step_period_s"] = math.nan
    out["speed_mps"] = (o["hip_x"] - hip0) / walker.time if not fell and walker.time > 0 else math.nan
    period = 0
    if len(tail) >= 3:
        if max(tail) - min(tail) < ptol:
            period = 1
        elif all(abs(tail[i] - tail[i - 2]) < ptol for i in range(2, len(tail))):
            period = 2
    out["period"] = period
    if fell:
        cls = "fell"
    elif len(omegas) < window:
        cls = "too_few_steps"
    elif max(abs(x) for x in tail) >= thr:
        cls = "not_converged"
    else:
        cls = "stable"
    out["classification"] = cls
    out["stable"] = cls == "stable"
    return out


# --------------------------------------------------------------------------- step-down tolerance


def tolerance(walker: Walker, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> dict[str, Any]:
    """One PD step-down trial, the native core's protocol (``biped tolerance``), run by the
    core's trial state machine inside the FMU (``end_trials``):

    start on the nominal limit cycle (the FMU's default start), walk ``drop_after_steps`` (2)
    heel strikes on the level floor, then the floor under the next landing foot is ``height`` m
    lower (the 3rd landing). The FMU's ``trial_end`` output says how the trial ended:
    **survived** (converged: ``converge_steps`` consecutive heel strikes with |ω_dv| <
    ``converge_threshold``), **fell**, or **truncated** (``max_steps`` heel strikes, not survived);
    ``steps`` is its ``trial_steps_done`` (heel strikes, plus one for the fall). This function
    only reads ω_dv at each heel strike for the table.

    ``drop_via``: ``input`` (default) sets the ``step_down_height`` input at the first
    communication point where ``step_count`` = ``drop_after_steps``; ``parameter`` lets the FMU
    do it (``trial_step_down`` = height).
    """
    height = float(protocol["height"])
    drop_after = int(_get(protocol, "drop_after_steps", 2))
    conv_n = int(_get(protocol, "converge_steps", 10))
    thr = float(_get(protocol, "converge_threshold", 0.1))
    max_steps = int(_get(protocol, "max_steps", 200))
    dt = float(_get(protocol, "dt", 0.01))
    via = str(_get(protocol, "drop_via", "input"))
    max_step_time = float(_get(protocol, "max_step_time", 10.0))
    if via not in ("input", "parameter"):
        raise ProtocolError(f"drop_via must be `input` or `parameter`, got {via!r}")
    if not (math.isfinite(height) and height >= 0):
        raise ProtocolError(f"height must be a finite number >= 0, got {height!r}")
    p = dict(params)
    p.update(controller_mode=0, restart_after_fall=False, stop_on_fall=False, end_trials=True,
             steps_before_drop=drop_after, trial_max_steps=max_steps, converge_steps=conv_n,
             converge_threshold=thr)
    if via == "parameter":
        p.update(trial_step_down=height)
    walker.start(p)
    rd = walker.reader([OUT_STEPS, OUT_FALLEN, OUT_OMEGA, OUT_TRIAL_END, OUT_TRIAL_STEPS])
    vr_drop = walker.model.var(IN_STEP_DOWN).vr
    o = rd.read()
    last = o[OUT_STEPS]
    omegas: list[float] = []
    last_strike_time = walker.time
    if via == "input" and height > 0 and drop_after == 0:
        walker.set_real(vr_drop, height)
    while o[OUT_TRIAL_END] == 0:
        walker.step(dt)
        o = rd.read()
        if o[OUT_TRIAL_END] != 0:
            # The trial ended at a heel strike (converged, truncated) or a fall; a new one may have begun.
            if o[OUT_TRIAL_END] != 1:
                omegas.append(o[OUT_OMEGA])
            break
        sc = o[OUT_STEPS]
        if sc > last:
            if sc - last > 1:
                raise _strikes_error(sc - last, dt, walker.time)
            last = sc
            last_strike_time = walker.time
            omegas.append(o[OUT_OMEGA])
            if via == "input" and height > 0 and sc == drop_after:
                walker.set_real(vr_drop, height)
        if walker.time - last_strike_time > max_step_time:
            raise ProtocolError(f"no heel strike and no fall for {max_step_time} s at t = {walker.time:.3f} s")
    end = trial_ends(walker.model).get(int(o[OUT_TRIAL_END]))
    if end is None:
        raise ProtocolError(f"unknown trial_end {o[OUT_TRIAL_END]!r}")
    outcome = "survived" if end == "converged" else end
    after = omegas[drop_after:]
    return {
        "outcome": outcome,
        "survived": outcome == "survived",
        "fell": outcome == "fell",
        "steps": int(o[OUT_TRIAL_STEPS]),
        "n_strikes": len(omegas),
        "end_time": walker.time,
        "omega_dv_landing": omegas[drop_after] if len(omegas) > drop_after else math.nan,
        "omega_dv_max_after_drop": max(after, default=math.nan),
        "omega_dv": omegas,
    }


# --------------------------------------------------------------------------- learning experiment


def learning(walker: Walker, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> dict[str, Any]:
    """One learning experiment (paper Fig. 8): the FMU in learning mode (controller_mode 2)
    with ``restart_after_fall`` true, every trial meeting ``trial_step_down`` after
    ``steps_before_drop`` heel strikes, until ``n_trials`` (20) trials have ended.

    Per trial it records what the core's trial state machine reports at the communication point
    where ``trial_count`` increments: ``trial_average_reward`` (r̄_a, paper eq. 6; the P curve is
    its mean over seeds), ``trial_steps_done`` (rewarded steps) and ``trial_end`` (``fell``,
    ``converged`` or ``truncated``).

    Exploration: the FMU's ``epsilon`` is a fixed parameter, so ε stays constant over the
    experiment unless the FMU offers an exploration schedule parameter (``explore_trials``:
    used when present).

    The agent is an axis like any FMU parameter: ``agent_kind`` (``"table"``, the paper's Q-table,
    or ``"linear"``, linear Sarsa(λ) over tile-coded features; by name or code) and the linear
    agent's ``tilings``, ``hash_size`` and ``width_*``. The row's ``agent`` is the kind the FMU
    ran, read back from it.
    """
    n_trials = int(_get(protocol, "n_trials", 20))
    dt = float(_get(protocol, "dt", 0.02))
    p = dict(params)
    p.setdefault("trial_step_down", 0.036)
    p.update(controller_mode=2, restart_after_fall=True, stop_on_fall=False,
             converge_steps=int(_get(protocol, "converge_steps", 10)),
             converge_threshold=float(_get(protocol, "converge_threshold", 0.1)))
    explore = protocol.get("explore_trials")
    note = ""
    if explore is not None:
        if walker.model.has("explore_trials"):
            p["explore_trials"] = explore
        else:
            note = "explore_trials ignored: the FMU has no exploration schedule parameter (epsilon constant)"
    p = enumeration_codes(walker.model, p)
    walker.start(p)
    has_agent = walker.model.has("agent_kind")
    got = walker.get(["trial_max_steps", "step_time_limit", "epsilon", *(["agent_kind"] if has_agent else [])])
    max_steps = int(got["trial_max_steps"])
    # Safety net only: every trial ends by a fall, convergence or the step cap, and a step
    # lasting longer than step_time_limit is a fall.
    max_time = float(_get(protocol, "max_time", n_trials * (max_steps + 1) * float(got["step_time_limit"])))
    rd = walker.reader([OUT_TRIALS, OUT_TRIAL_P, OUT_TRIAL_END, OUT_TRIAL_STEPS])
    ends = trial_ends(walker.model)
    o = rd.read()
    prev_trial = o[OUT_TRIALS]
    rewards: list[float] = []
    outcomes: list[str] = []
    steps: list[int] = []
    end_times: list[float] = []
    while len(rewards) < n_trials:
        if walker.time > max_time:
            raise ProtocolError(f"only {len(rewards)} of {n_trials} trials ended within max_time = {max_time} s")
        walker.step(dt)
        o = rd.read()
        tc = o[OUT_TRIALS]
        if tc != prev_trial:
            if tc - prev_trial > 1:
                raise ProtocolError(
                    f"{tc - prev_trial} trials ended within one communication step at t = {walker.time:.3f} s; "
                    "use a shorter dt"
                )
            # The core's trial state machine says how the trial ended and how many steps it had.
            rewards.append(o[OUT_TRIAL_P])
            outcomes.append(ends.get(int(o[OUT_TRIAL_END]), "unknown"))
            steps.append(int(o[OUT_TRIAL_STEPS]))
            end_times.append(walker.time)
        prev_trial = tc
    tail = rewards[-5:]
    return {
        "n_trials": n_trials,
        "trial_average_reward": rewards,
        "trial_outcome": outcomes,
        "trial_steps": steps,
        "trial_end_time": end_times,
        "P_first": rewards[0],
        "P_last5": sum(tail) / len(tail),
        "n_fell": sum(1 for x in outcomes if x == "fell"),
        "first_success_trial": next((i + 1 for i, x in enumerate(outcomes) if x != "fell"), 0),
        "sim_time": walker.time,
        "epsilon_used": float(got["epsilon"]),
        # FMUs from before the linear agent learn with the Q-table.
        "agent": walker.model.item_names("agent_kind")[int(got["agent_kind"])] if has_agent else "table",
        "note": note,
    }


from . import terrain as _terrain  # noqa: E402  (it imports this module's names lazily)

PROTOCOLS: dict[str, Callable[[Walker, Mapping[str, Any], Mapping[str, Any]], dict[str, Any]]] = {
    "stability-map": stability,
    "tolerance": tolerance,
    "learning": learning,
    "terrain": _terrain.protocol,
}

#: Keys of a run that are protocol settings (everything else is an FMU variable).
PROTOCOL_KEYS: dict[str, frozenset[str]] = {
    "stability-map": frozenset({"sim_time", "dt", "window", "threshold", "periodic_tol", "kick", "kick_duration"}),
    "tolerance": frozenset({"height", "drop_after_steps", "converge_steps", "converge_threshold", "max_steps", "dt",
                            "drop_via", "max_step_time"}),
    "learning": frozenset({"n_trials", "dt", "converge_steps", "converge_threshold", "max_time", "explore_trials"}),
    "terrain": _terrain.PROTOCOL_KEYS,
}
