"""Frames of the walker for Gymnasium's render modes: legs with round feet, the hip, the floor
with its steps and the current set-point pulse, drawn as the web demo draws them.

The raster path is numpy alone, into one reused ``(height, width, 3)`` ``uint8`` array: a copy
of the background, the floor as filled blocks, and the legs, feet and hip as a round pen stamped
along their paths (one fancy-indexed write each): about a millisecond or less a frame at 480×320,
where a matplotlib figure per frame costs tens of milliseconds (``biped-studies bench --kind
render`` measures it; docs/performance.md quotes the figure).

Coordinates are the FMU's outputs (m, the slope frame: the floor is level in the picture). The
camera pages: it keeps still while the hip crosses the middle of the view and jumps forward by
half a view when the hip passes 70 % of it, so the walker's pixels move with its hip
(``pixel_of`` gives the mapping a frame used).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

#: The two physical legs' colours (the web demo's), indexed by the FMU's ``stance_leg``.
LEG_COLORS = ((31, 111, 235), (217, 115, 26))
HIP_COLOR = (20, 20, 20)
FLOOR_COLOR = (120, 124, 130)
FLOOR_FILL = (222, 224, 228)
SKY = (250, 250, 252)
PULSE_COLOR = (200, 40, 60)
FALLEN_TINT = (255, 236, 236)
#: Half-angle of the drawn foot arc, rad (the demo's).
FOOT_SPAN = 1.0


@dataclass
class Pose:
    """What a frame shows of the walker, from the FMU's outputs (m, rad)."""

    hip: tuple[float, float]
    stance_sole: tuple[float, float]
    swing_sole: tuple[float, float]
    #: Which physical leg stands (0 or 1), so that each leg keeps its colour.
    stance_leg: int
    #: The set-point pulse in effect, rad.
    phi_act: float
    fallen: bool = False


@dataclass
class FloorProfile:
    """A level floor with steps: beyond ``edges[i][0]`` m the floor is at height ``edges[i][1]`` m
    (sorted by position; height 0 before the first edge)."""

    edges: list[tuple[float, float]] = field(default_factory=list)

    def height_at(self, x: float) -> float:
        h = 0.0
        for position, height in self.edges:
            if position >= x:
                break
            h = height
        return h

    def add_step(self, position: float, height: float) -> None:
        """A step at ``position`` m to ``height`` m (kept sorted; a later step at the same place
        replaces the earlier one)."""
        self.edges = [e for e in self.edges if e[0] < position] + [(position, height)]

    def clear(self) -> None:
        self.edges.clear()


class WalkerRenderer:
    """Draws :class:`Pose` and :class:`FloorProfile` into ``(height, width, 3)`` uint8 frames."""

    def __init__(self, leg_length: float, foot_radius: float, *, width: int = 480, height: int = 320,
                 span: float = 1.6, max_phi: float = 2.0):
        for name, v in (("leg_length", leg_length), ("span", span), ("max_phi", max_phi)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        if not (isinstance(foot_radius, (int, float)) and math.isfinite(foot_radius) and 0 <= foot_radius < leg_length):
            raise ValueError(f"foot_radius must be in [0, leg_length), got {foot_radius!r}")
        if not (isinstance(width, int) and isinstance(height, int) and 16 <= width <= 8192 and 16 <= height <= 8192):
            raise ValueError(f"width and height must be integers in 16..8192, got {width!r} x {height!r}")
        self.leg_length, self.foot_radius = float(leg_length), float(foot_radius)
        self.width, self.height, self.span, self.max_phi = width, height, float(span), float(max_phi)
        #: Pixels per metre.
        self.scale = width / self.span
        self.base_y = 0.8 * height  # pixel row of floor height 0
        self.camera_x: float | None = None  # world x at the left edge of the view, m
        self._frame = np.empty((height, width, 3), dtype=np.uint8)
        self._sky = np.empty_like(self._frame)
        self._sky[:] = SKY
        self._fallen = np.empty_like(self._frame)
        self._fallen[:] = FALLEN_TINT
        # Pixel offsets of a round pen: a stroke is the pen stamped along its path.
        self._pen = _disc(max(1.0, 0.006 * self.scale))
        self._hip_pen = _disc(max(2.0, 0.02 * self.scale))
        self._thin_pen = _disc(1.0)
        # Unit angles of a foot arc (FOOT_SPAN either side of the leg's direction).
        self._arc = np.linspace(-FOOT_SPAN, FOOT_SPAN, 17)

    def reset_camera(self) -> None:
        """The next frame places the view afresh around the hip (a new episode)."""
        self.camera_x = None

    def _follow(self, hip_x: float) -> None:
        if self.camera_x is None or not (self.camera_x <= hip_x <= self.camera_x + self.span):
            self.camera_x = hip_x - 0.35 * self.span
        elif hip_x > self.camera_x + 0.7 * self.span:
            self.camera_x += 0.5 * self.span

    def pixel_of(self, x: float, y: float) -> tuple[float, float]:
        """The pixel (column, row) of world point (x, y) m in the last frame drawn."""
        cx = self.camera_x if self.camera_x is not None else x
        return (x - cx) * self.scale, self.base_y - y * self.scale

    def frame(self, pose: Pose, floor: FloorProfile) -> np.ndarray:
        """One frame, a new ``(height, width, 3)`` uint8 array."""
        self._follow(pose.hip[0])
        out = self._frame
        np.copyto(out, self._fallen if pose.fallen else self._sky)
        self._floor(floor)
        hx, hy = self.pixel_of(*pose.hip)
        # Swing leg first, so that the stance leg is drawn over it.
        for sole, leg in ((pose.swing_sole, 1 - pose.stance_leg), (pose.stance_sole, pose.stance_leg)):
            colour = LEG_COLORS[leg & 1]
            cx, cy = self.pixel_of(sole[0], sole[1] + self.foot_radius)  # the foot's arc centre
            path = [(hx, hy), (cx, cy)]
            self._stroke(np.array(path), colour, self._pen)
            if self.foot_radius > 0:
                r = self.foot_radius * self.scale
                angles = self._arc + math.atan2(cy - hy, cx - hx)
                self._stroke(np.column_stack((cx + r * np.cos(angles), cy + r * np.sin(angles))), colour, self._pen)
        self._stroke(np.array([(hx, hy)]), HIP_COLOR, self._hip_pen)
        self._pulse(pose.phi_act)
        return out.copy()

    def _stroke(self, path: np.ndarray, colour: tuple[int, int, int], pen: np.ndarray) -> None:
        """Stamps ``pen`` along the polyline ``path`` (pixel columns, rows), at most 1 px apart."""
        if len(path) > 1:
            seg = np.diff(path, axis=0)
            n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]))).astype(np.int64)
            i = np.repeat(np.arange(len(seg)), n)
            start = np.repeat(np.cumsum(n) - n, n)
            t = (np.arange(len(i)) - start) / n[i]
            path = np.vstack((path[i] + seg[i] * t[:, None], path[-1:]))
        pts = np.rint(path).astype(np.int64)
        cols = (pts[:, 0:1] + pen[:, 0]).ravel()
        rows = (pts[:, 1:2] + pen[:, 1]).ravel()
        keep = (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        self._frame[rows[keep], cols[keep]] = colour

    def _floor(self, floor: FloorProfile) -> None:
        """Level pieces filled below and outlined (2 px), with the steps' faces between them."""
        x0 = self.camera_x if self.camera_x is not None else 0.0
        x1 = x0 + self.span
        w, h, f = self.width, self.height, self._frame
        row = lambda y: max(0, min(h, round(self.base_y - y * self.scale)))  # noqa: E731
        col = lambda x: max(0, min(w, round((x - x0) * self.scale)))  # noqa: E731
        level, start = floor.height_at(x0), x0
        pieces = []
        for position, height in floor.edges:
            if x0 < position < x1:
                pieces.append((start, position, level))
                level, start = height, position
        pieces.append((start, x1, level))
        for (a, b, y) in pieces:
            c0, c1, r = col(a), col(b), row(y)
            f[r:, c0:c1] = FLOOR_FILL
            f[max(0, r - 1):r + 1, c0:c1] = FLOOR_COLOR
        for (_, b, y), (_, _, y_next) in zip(pieces, pieces[1:]):
            c, ra, rb = col(b), row(y), row(y_next)
            f[max(0, min(ra, rb) - 1):max(ra, rb) + 1, max(0, c - 1):c + 1] = FLOOR_COLOR

    def _pulse(self, phi_act: float) -> None:
        """A bar at the top left: the pulse's share of ``max_phi``."""
        w, h, m = round(0.3 * self.width), max(4, round(0.03 * self.height)), 6
        self._frame[m:m + h, m:m + w] = FLOOR_FILL
        share = min(1.0, max(0.0, phi_act / self.max_phi))
        if share > 0:
            self._frame[m:m + h, m:m + round(w * share)] = PULSE_COLOR


def _disc(radius: float) -> np.ndarray:
    """Integer (column, row) offsets of a filled disc of ``radius`` px."""
    k = int(math.ceil(radius))
    c, r = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1))
    inside = c * c + r * r <= radius * radius + 0.25
    return np.column_stack((c[inside], r[inside]))


def benchmark(frames: int = 5_000, width: int = 480, height: int = 320) -> dict[str, float]:
    """Frames per second of :meth:`WalkerRenderer.frame` on one core, for a walking pose that
    moves along a floor with steps (the drawing alone: no FMU)."""
    r = WalkerRenderer(0.4, 0.2, width=width, height=height)
    floor = FloorProfile([(0.5 + 0.3 * i, -0.004 * (i % 3)) for i in range(40)])
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(frames):
        x = 0.002 * i
        q = 0.3 * math.sin(0.05 * i)
        hip = (x, 0.38)
        r.frame(Pose(hip, (x - 0.2 * math.sin(q), 0.0), (x + 0.2 * math.sin(q), 0.01), i // 40 % 2,
                     2.0 * (i % 25 < 5)), floor)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"frames": frames, "width": width, "height": height, "seconds": seconds, "cpu_seconds": cpu,
            "fps": frames / seconds, "fps_cpu": frames / cpu}

