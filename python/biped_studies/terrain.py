"""Rough floors (issue 24): their distributions (:class:`RoughFloor`, shared with the Gymnasium
env), and the ``terrain`` study: one run walks one seeded rough floor with one controller and
reports whether and when it fell.

A run's protocol keys: ``h`` (m; steps uniform in ±h at each segment's start), ``controller``
(``pd``: PD alone, controller_mode 0; ``shipped``: the greedy policy the FMU ships for the run's
walker, controller_mode 1), ``floor_seed`` (the floor's draw), ``segment_min``/``segment_max``
(segment lengths, m, default 0.2–0.6), ``slope`` (slopes uniform in ±slope rad, default 0),
``start`` (the first segment's start, m, default 0.5), ``max_steps`` (250: a walk that reaches it
has not fallen), ``dt`` (communication step, s, default 0.01). The floor is written as a
``biped-rl/floor`` profile the FMU reads (``floor_profile``).

Summary per h × controller: the fall rate and the mean steps to fall (heel strikes before the
fall, over the runs that fell), with the mean steps over all runs (a walk cut at ``max_steps``
counted at its cap, so a lower bound of the mean first-passage time).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

#: The floor profile format the FMU's ``floor_profile`` reads (the core's ``biped-rl/floor``).
FLOOR_FORMAT, FLOOR_VERSION = "biped-rl/floor", 1
#: Most segments a floor may have (the core's ``MAX_FLOOR_SEGMENTS``).
MAX_FLOOR_SEGMENTS = 100_000
#: Controllers of the study and the FMU's controller_mode of each.
CONTROLLERS = {"pd": 0, "shipped": 1}
#: The shipped policy of each walker (FMU resources; the Walker's configuration).
POLICY_OF = {"paper": "policy_paper.json", "recommended": "policy.json"}
PROTOCOL_KEYS = frozenset({"h", "controller", "floor_seed", "segment_min", "segment_max", "slope", "start",
                           "max_steps", "dt"})


@dataclasses.dataclass(frozen=True)
class RoughFloor:
    """A rough floor's distributions: steps uniform in ±``h`` m at each segment's start, segment
    lengths uniform in ``segment`` = [a, b] m, slopes uniform in ±``slope`` rad (relative to the
    walker's slope), from ``start`` m (level before it)."""

    h: float = 0.003
    segment: tuple[float, float] = (0.2, 0.6)
    slope: float = 0.0
    start: float = 0.5

    def __post_init__(self) -> None:
        pair = isinstance(self.segment, (tuple, list)) and len(self.segment) == 2
        a, b = self.segment if pair else (None, None)
        num = lambda x: isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)  # noqa: E731
        if not (num(self.h) and 0.0 <= self.h <= 0.5):
            raise ValueError(f"RoughFloor.h must be a height in [0, 0.5] m, got {self.h!r}")
        if not (num(a) and num(b) and 0.0 < a <= b):
            raise ValueError(f"RoughFloor.segment must be lengths (a, b) m with 0 < a <= b, got {self.segment!r}")
        if not (num(self.slope) and 0.0 <= self.slope < 0.5):
            raise ValueError(f"RoughFloor.slope must be in [0, 0.5) rad, got {self.slope!r}")
        if not num(self.start):
            raise ValueError(f"RoughFloor.start must be a finite position, m, got {self.start!r}")
        object.__setattr__(self, "segment", (float(a), float(b)))

    @classmethod
    def of(cls, spec: Any) -> "RoughFloor":
        """A RoughFloor from itself, ``"rough"`` (the defaults) or a dict of its fields."""
        if isinstance(spec, cls):
            return spec
        if spec == "rough":
            return cls()
        if isinstance(spec, Mapping):
            unknown = set(spec) - {f.name for f in dataclasses.fields(cls)}
            if unknown:
                raise ValueError(f"unknown rough-floor fields {sorted(unknown)} (known: h, segment, slope, start)")
            return cls(**spec)
        raise ValueError(f"terrain must be 'step_downs', 'flat', 'rough', a RoughFloor or a dict of its fields, "
                         f"got {spec!r}")

    def segments(self, rng: np.random.Generator, until: float) -> list[dict[str, float]]:
        """The segments of one floor drawn with ``rng`` up to ``until`` m (per segment: its
        length, its rise, its slope)."""
        a, b = self.segment
        if (until - self.start) / a > MAX_FLOOR_SEGMENTS:
            raise ValueError(f"a rough floor to {until} m with segments of {a} m has more than "
                             f"{MAX_FLOOR_SEGMENTS} segments")
        out, x = [], self.start
        while x < until:
            length, rise, slope = rng.uniform(a, b), rng.uniform(-self.h, self.h), rng.uniform(-self.slope, self.slope)
            out.append({"start": float(x), "rise": float(rise), "slope": float(slope)})
            x += length
        return out

    def profile(self, rng: np.random.Generator, until: float) -> str:
        """One floor as ``biped-rl/floor`` JSON (see :meth:`segments`)."""
        return json.dumps({"format": FLOOR_FORMAT, "version": FLOOR_VERSION, "segments": self.segments(rng, until)})


def _get(protocol: Mapping[str, Any], key: str, default: Any) -> Any:
    v = protocol.get(key, default)
    return default if v is None else v


def protocol(walker, params: Mapping[str, Any], protocol: Mapping[str, Any]) -> dict[str, Any]:
    """One run of the ``terrain`` study (see the module docstring)."""
    from .protocols import OUT_FALLEN, OUT_STEPS, ProtocolError

    controller = str(_get(protocol, "controller", "pd"))
    if controller not in CONTROLLERS:
        raise ProtocolError(f"controller must be one of {sorted(CONTROLLERS)}, got {controller!r}")
    floor = RoughFloor(h=float(protocol["h"]),
                       segment=(float(_get(protocol, "segment_min", 0.2)), float(_get(protocol, "segment_max", 0.6))),
                       slope=float(_get(protocol, "slope", 0.0)), start=float(_get(protocol, "start", 0.5)))
    max_steps = int(_get(protocol, "max_steps", 250))
    dt = float(_get(protocol, "dt", 0.01))
    seed = int(_get(protocol, "floor_seed", 0))
    # A nominal step is about 0.15 m long: the floor reaches well beyond max_steps of them.
    text = floor.profile(np.random.default_rng(seed), floor.start + 0.3 * max_steps + 1.0)
    p = dict(params)
    p.update(controller_mode=CONTROLLERS[controller], restart_after_fall=False, stop_on_fall=False, end_trials=False,
             trial_step_down=0.0)
    if controller == "shipped":
        p.setdefault("policy_file", POLICY_OF.get(walker.configuration, "policy.json"))
    fd, path = tempfile.mkstemp(prefix="biped-floor-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        p["floor_profile"] = path
        walker.start(p)  # the FMU reads the profile when it is set
    finally:
        os.unlink(path)
    rd = walker.reader([OUT_STEPS, OUT_FALLEN, "hip_x"])
    o = rd.read()
    limit = float(walker.get(["step_time_limit"])["step_time_limit"])
    last, last_time = o[OUT_STEPS], walker.time
    while not o[OUT_FALLEN] and o[OUT_STEPS] < max_steps:
        walker.step(dt)
        o = rd.read()
        if o[OUT_STEPS] != last:
            last, last_time = o[OUT_STEPS], walker.time
        elif walker.time - last_time > 2 * limit + 1.0:
            raise ProtocolError(f"no heel strike and no fall for {walker.time - last_time:.1f} s")
    fell = bool(o[OUT_FALLEN])
    return {"fell": fell, "steps": int(o[OUT_STEPS]), "distance_m": float(o["hip_x"]), "sim_time": walker.time,
            "n_segments": text.count('"start"')}


def summary(df) -> "Any":
    """Per h × controller: runs, fall rate, mean steps to fall (over the falls) and mean steps."""
    import pandas as pd

    rows = []
    for (h, c), g in df.groupby(["h", "controller"], sort=True):
        falls = g[g["fell"].astype(bool)]
        rows.append({"h": float(h), "controller": c, "runs": len(g), "fall_rate": float(g["fell"].astype(bool).mean()),
                     "mean_steps_to_fall": float(falls["steps"].mean()) if len(falls) else math.nan,
                     "mean_steps": float(g["steps"].mean())})
    return pd.DataFrame(rows)


def lines(df) -> list[str]:
    """The summary as text lines (the command's output)."""
    return [f"  h {1e3 * r.h:g} mm, {r.controller}: {r.runs} floors, fall rate {100 * r.fall_rate:.0f} %, "
            f"mean steps to fall {r.mean_steps_to_fall:.1f}, mean steps {r.mean_steps:.1f}"
            for r in summary(df).itertuples()]


def plot(df, out_dir, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Fall rate and mean steps against h, one line per controller."""
    from .plots import _ok, _save, plt

    s = summary(_ok(df))
    fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3.2))
    for c, g in s.groupby("controller"):
        a.plot(1e3 * g["h"], 100 * g["fall_rate"], "o-", label=c)
        b.plot(1e3 * g["h"], g["mean_steps"], "o-", label=c)
    a.set(xlabel="h, mm (steps in ±h)", ylabel="fall rate, %")
    b.set(xlabel="h, mm (steps in ±h)", ylabel="mean steps (cut at max_steps)")
    a.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out_dir, "terrain", formats)
