"""Desired trajectories (states and controls over time) and their generators: sweeping, surveillance,
random goals."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .motion import DifferentialDrive, wrap_angle


# ------------------------------------------------------------------------------------- trajectories
@dataclass(frozen=True, eq=False)
class Trajectory:
    r"""A desired trajectory :math:`((\mathbf x^\star_1, \mathbf u^\star_1), \dots, (\mathbf x^\star_T, \mathbf u^\star_T))`.

    ``controls[t]`` is applied from step ``t`` to ``t + 1`` (the last row is unused);
    ``states[t + 1] = drive.motion(states[t], controls[t])`` holds exactly.

    Examples
    --------
    >>> tr = Trajectory.from_waypoints([(0, 0), (2, 0), (2, 2)], DifferentialDrive(dt=0.5), speed=1.0)
    >>> tr.num_steps, tr.states[-1].round(6).tolist()
    (13, [2.0, 2.0, 1.570796])
    """

    states: np.ndarray
    controls: np.ndarray
    drive: Any

    def __post_init__(self):
        s = np.asarray(self.states, dtype=float)
        u = np.asarray(self.controls, dtype=float)
        if s.ndim != 2 or s.shape[1] != 3 or s.shape[0] < 2:
            raise ValueError(f"states must have shape (T, 3) with T >= 2, got {s.shape}")
        if u.shape != (s.shape[0], self.drive.control_dim):
            raise ValueError(f"controls must have shape ({s.shape[0]}, {self.drive.control_dim}), got {u.shape}")
        if not (np.isfinite(s).all() and np.isfinite(u).all()):
            raise ValueError("states and controls must be finite")
        s.setflags(write=False)
        u.setflags(write=False)
        object.__setattr__(self, "states", s)
        object.__setattr__(self, "controls", u)

    @property
    def num_steps(self) -> int:
        """:math:`T`."""
        return int(self.states.shape[0])

    @property
    def length(self) -> float:
        """Path length in metres."""
        return float(np.hypot(*np.diff(self.states[:, :2], axis=0).T).sum())

    @classmethod
    def from_waypoints(cls, waypoints, drive=None, speed: float = 0.5, turn_rate: float = 1.0,
                       initial_heading: float | None = None) -> "Trajectory":
        """Turn in place towards the next waypoint, then drive straight to it; each turn and each
        straight is split into equal steps of at most ``turn_rate * dt`` rad and ``speed * dt`` m
        (constant speed per segment, fixed time step)."""
        drive = DifferentialDrive() if drive is None else drive
        if not speed > 0 or not turn_rate > 0:
            raise ValueError(f"speed and turn_rate must be positive, got {speed!r}, {turn_rate!r}")
        wp = np.asarray(waypoints, dtype=float)
        if wp.ndim != 2 or wp.shape[1] != 2 or len(wp) < 2:
            raise ValueError(f"waypoints must have shape (n >= 2, 2), got {wp.shape}")
        dt = drive.dt
        th = math.atan2(wp[1, 1] - wp[0, 1], wp[1, 0] - wp[0, 0]) if initial_heading is None else initial_heading
        states = [np.array([wp[0, 0], wp[0, 1], th])]
        controls = []

        def push(u):
            u_full = np.zeros(drive.control_dim)
            u_full[0] = u[0]
            u_full[-1] = u[1]
            controls.append(u_full)
            states.append(drive.motion(states[-1], u_full))

        for a, b in zip(wp[:-1], wp[1:]):
            d = float(np.hypot(*(b - a)))
            if d < 1e-12:
                continue
            turn = float(wrap_angle(math.atan2(b[1] - a[1], b[0] - a[0]) - states[-1][2]))
            if abs(turn) > 1e-9:
                n = math.ceil(abs(turn) / (turn_rate * dt) - 1e-9)
                for _ in range(n):
                    push((0.0, turn / (n * dt)))
            n = math.ceil(d / (speed * dt) - 1e-9)
            for _ in range(n):
                push((d / (n * dt), 0.0))
        controls.append(np.zeros(drive.control_dim))
        return cls(np.array(states), np.array(controls), drive)

    def plot(self, ax=None, **kw):
        """Draw the path."""
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.gca()
        ax.plot(self.states[:, 0], self.states[:, 1], color=kw.pop("color", "tab:blue"), lw=kw.pop("lw", 1.2), **kw)
        ax.set_aspect("equal")
        return ax


def sweeping_trajectory(width: float = 12.0, height: float = 10.0, lane_spacing: float = 2.0, margin: float = 1.0,
                        drive=None, speed: float = 0.5) -> Trajectory:
    """Boustrophedon sweeping pattern over ``width × height`` (paper Fig. 3 left; the scene is not
    given numerically in the paper and is built to its description).

    Examples
    --------
    >>> sweeping_trajectory().num_steps > 100
    True
    """
    ys = np.arange(margin, height - margin + 1e-9, lane_spacing)
    wps = []
    for i, y in enumerate(ys):
        xs = (margin, width - margin) if i % 2 == 0 else (width - margin, margin)
        wps += [(xs[0], y), (xs[1], y)]
    return Trajectory.from_waypoints(wps, drive, speed=speed)


def surveillance_trajectory(drive=None, speed: float = 0.5) -> Trajectory:
    """A patrol loop around the two obstacles of the surveillance scene (paper Fig. 3 right; built
    to its description) in a 14 m × 10 m room.

    Examples
    --------
    >>> surveillance_trajectory().num_steps > 100
    True
    """
    wps = [(1.5, 1.5), (12.5, 1.5), (12.5, 8.5), (7.0, 8.5), (7.0, 1.5), (7.0, 8.5), (1.5, 8.5), (1.5, 1.5)]
    return Trajectory.from_waypoints(wps, drive, speed=speed)


def random_goal_trajectory(seed: int, num_goals: int = 6, size: float = 15.0, margin: float = 1.0,
                           drive=None, speed: float = 0.5) -> Trajectory:
    """Straight segments connecting ``num_goals`` goals sampled uniformly in a ``size × size`` area
    (paper §VI-B: six goals in 15 m × 15 m); seeded.

    Examples
    --------
    >>> a, b = random_goal_trajectory(3), random_goal_trajectory(3)
    >>> bool(np.array_equal(a.states, b.states))
    True
    """
    rng = np.random.default_rng(seed)
    goals = rng.uniform(margin, size - margin, size=(num_goals, 2))
    return Trajectory.from_waypoints(goals, drive, speed=speed)
