"""The typed edge of IR-SIM (``pip install 'pacexec[sim]'``): one headless environment per robot.

IR-SIM has no type hints and some process-wide habits, which this module keeps in: importing it
tries to switch matplotlib to an interactive backend and prints each failure to stdout
(:func:`load_irsim` silences the prints and puts the caller's backend back); each environment
adds a loguru sink writing to stdout (ours log at ``ERROR`` only, and IR-SIM drops loguru's own
stderr handler the first time, for the whole process); an environment is built from a YAML file
(written to a temporary directory and read at once). The environment is headless (no figure),
noise-free and seeded, so a run is the same every time; the module-level parameter objects IR-SIM
rebinds on each call of an environment make several environments in one process independent.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from types import ModuleType
from typing import Any, cast

import numpy as np
import yaml

from .._model.map2d.spec import MapSpec
from .follower import DriveLimits

__all__ = ["IRSimBody", "irsim_available", "load_irsim"]

_INSTALL = "IR-SIM is not installed; pip install 'pacexec[sim]' (ir-sim>=2.12,<3)"


def load_irsim() -> ModuleType:
    """Import IR-SIM's environment module quietly, leaving matplotlib's backend as it was.

    Raises ImportError naming the extra to install when IR-SIM is absent.
    """
    try:
        import matplotlib  # noqa: PLC0415
    except ImportError as exc:  # pragma: no cover - IR-SIM depends on matplotlib
        raise ImportError(_INSTALL) from exc
    backend = matplotlib.get_backend()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            import irsim.env as irsim_env  # noqa: PLC0415
    except ImportError as exc:
        raise ImportError(f"{_INSTALL}: {exc}") from exc
    finally:
        if matplotlib.get_backend() != backend:
            matplotlib.use(backend)
    return cast(ModuleType, irsim_env)


def irsim_available() -> bool:
    """Whether IR-SIM can be imported."""
    try:
        load_irsim()
    except ImportError:
        return False
    return True


class IRSimBody:
    """One IR-SIM environment holding the map's walls and obstacles and one differential-drive
    robot: a disc of ``radius`` [m] with the limits of ``limits``, stepped ``limits.dt`` at a
    time in IR-SIM's ``stop`` collision mode (a robot that touches anything stops for good).

    The boundary is a closed line (the walls), every obstacle a polygon. Gates are gaps between
    obstacles and need nothing of their own: whether the chair in a gap lets the robot through is
    the mission's model (the robot ends its move at the gap's entry when it does not).
    """

    def __init__(
        self,
        spec: MapSpec,
        *,
        radius: float,
        pose: tuple[float, float, float],
        limits: DriveLimits,
        seed: int = 0,
    ) -> None:
        irsim_env = load_irsim()
        xs = [p[0] for p in spec.boundary]
        ys = [p[1] for p in spec.boundary]
        v_top = spec.v_max if limits.v_max is None else limits.v_max
        walls = [*([float(x), float(y)] for x, y in spec.boundary)]
        config: dict[str, Any] = {
            "world": {
                "width": max(xs) - min(xs),
                "height": max(ys) - min(ys),
                "offset": [min(xs), min(ys)],
                "step_time": limits.dt,
                "sample_time": limits.dt,
                "collision_mode": "stop",
                "control_mode": "auto",
            },
            "robot": [
                {
                    "name": "robot",
                    "kinematics": {"name": "diff"},
                    "shape": {"name": "circle", "radius": float(radius)},
                    "state": [float(v) for v in pose],
                    "vel_max": [v_top, limits.omega_max],
                    "vel_min": [-v_top, -limits.omega_max],
                    "acce": [limits.a_max, limits.alpha_max],
                    "goal": None,
                }
            ],
            "obstacle": [
                {
                    "name": "walls",
                    "shape": {"name": "linestring", "vertices": [*walls, walls[0]]},
                    "state": [0.0, 0.0, 0.0],
                },
                *(
                    {
                        "name": f"obstacle {i}",
                        "shape": {
                            "name": "polygon",
                            "vertices": [[float(x), float(y)] for x, y in polygon],
                        },
                        "state": [0.0, 0.0, 0.0],
                    }
                    for i, polygon in enumerate(spec.obstacles)
                ),
            ],
        }
        with tempfile.TemporaryDirectory(prefix="pacexec-irsim-") as folder:
            path = os.path.join(folder, "world.yaml")
            with open(path, "w", encoding="utf-8") as file:
                yaml.safe_dump(config, file)
            self._env: Any = irsim_env.EnvBase(path, headless=True, log_level="ERROR", seed=seed)
        self._robot: Any = self._env.robot
        self.steps = 0

    def step(self, v: float, omega: float) -> None:
        """Advance the simulation one step under the command ``(v, omega)`` (clipped by the
        drive's velocity and acceleration limits)."""
        self._env.step(np.array([[float(v)], [float(omega)]]))
        self.steps += 1

    @property
    def pose(self) -> tuple[float, float, float]:
        """``(x, y, theta)`` [m, m, rad]."""
        state = self._robot.state
        return float(state[0, 0]), float(state[1, 0]), float(state[2, 0])

    @property
    def velocity(self) -> tuple[float, float]:
        """``(v, omega)`` [m/s, rad/s]: what the drive did in the last step."""
        velocity = self._robot.velocity
        return float(velocity[0, 0]), float(velocity[1, 0])

    def collision(self) -> str | None:
        """What the robot touched in the last step (None: nothing)."""
        if not self._robot.collision_flag:
            return None
        return ", ".join(str(obj.name) for obj in self._robot.collision_obj) or "something"
