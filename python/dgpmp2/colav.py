"""D-GPMP2-COLREGs with the shape of NTNU colav-simulator's ``ICOLAV`` interface, so it drops into
that simulator (``colav_systems=[(0, Dgpmp2Colav())]``) or any loop that calls it the same way.

colav-simulator works in north-east coordinates: the own ship's state is ``[x, y, psi, u, v, r]``
(x north, y east, heading psi from north, surge, sway, yaw rate), waypoints are ``2 × N`` north-east
points, and each obstacle in ``do_list`` is ``(id, [x, y, Vx, Vy], covariance, length, width)``.
``plan`` returns the reference trajectory as a ``9 × N`` array of ``[x, y, psi, x_dot, y_dot,
psi_dot, x_ddot, y_ddot, psi_ddot]`` (north-east, the same rows as its LOS guidance returns), one
column per ``dt_s`` along the plan. The map is open water around the ship, its route and the
obstacles (``enc`` charts are not read: give land through ``planning`` scenarios instead).

    >>> import numpy as np
    >>> from dgpmp2.colav import Dgpmp2Colav
    >>> colav = Dgpmp2Colav(horizon_s=60.0)
    >>> refs = colav.plan(0.0, np.array([[0.0, 300.0], [0.0, 0.0]]), np.array([5.0, 5.0]),
    ...     np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0]), [])
    >>> refs.shape[0], bool(abs(refs[0, -1] - 300.0) < 1.0)
    (9, True)
"""

import math
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from ._native import Scenario, plan

Array = NDArray[np.float64]


class Dgpmp2Colav:
    """D-GPMP2-COLREGs (or D-GPMP2 with ``colregs=False``) as a colav-simulator COLAV system.

    >>> from dgpmp2.colav import Dgpmp2Colav
    >>> Dgpmp2Colav().get_current_plan().shape
    (9, 1)
    """

    def __init__(
        self,
        colregs: bool = True,
        horizon_s: float = 120.0,
        interval_s: float = 5.0,
        dt_s: float = 1.0,
        safety_distance_m: float = 5.0,
        margin_m: float = 200.0,
        seeds: int = 4,
    ) -> None:
        if not (horizon_s > 0 and interval_s > 0 and dt_s > 0 and margin_m > 0):
            raise ValueError(
                f"horizon_s = {horizon_s}, interval_s = {interval_s}, dt_s = {dt_s} and margin_m = {margin_m} must all be > 0"
            )
        self.colregs = colregs
        self.horizon_s = horizon_s
        self.interval_s = interval_s
        self.dt_s = dt_s
        self.safety_distance_m = safety_distance_m
        self.margin_m = margin_m
        self.seeds = seeds
        self._references: Array = np.zeros((9, 1))
        self._last: Optional[dict[str, Any]] = None
        self._t = 0.0

    def reset(self) -> None:
        """Forgets the last plan."""
        self._references = np.zeros((9, 1))
        self._last = None
        self._t = 0.0

    def _goal(self, p: Array, waypoints: Array, speed: float) -> tuple[Array, Array]:
        """The point one horizon ahead along the waypoints from the projection of ``p``, and the
        velocity to pass it with (along the route at ``speed``; zero at the route's end), north-east."""
        wps = waypoints.T
        if len(wps) == 1:
            return np.asarray(wps[0], dtype=float), np.zeros(2)
        # the segment nearest the ship, then along the route
        best, at = 0, 0.0
        best_d = math.inf
        for i in range(len(wps) - 1):
            a, b = wps[i], wps[i + 1]
            ab = b - a
            s = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
            d = float(np.linalg.norm(a + s * ab - p))
            if d < best_d:
                best, at, best_d = i, s, d
        left = max(speed, 0.5) * self.horizon_s
        point = wps[best] + at * (wps[best + 1] - wps[best])
        for i in range(best, len(wps) - 1):
            end = wps[i + 1]
            step = float(np.linalg.norm(end - point))
            if step >= left:
                direction = (end - point) / max(step, 1e-12)
                return np.asarray(point + direction * left, dtype=float), np.asarray(direction * speed, dtype=float)
            left -= step
            point = end
        return np.asarray(wps[-1], dtype=float), np.zeros(2)

    def plan(
        self,
        t: float,
        waypoints: Array,
        speed_plan: Array,
        ownship_state: Array,
        do_list: list[Any],
        enc: Any = None,
        goal_state: Optional[Array] = None,
        w: Any = None,
        **kwargs: Any,
    ) -> Array:
        """Plans from the own ship's state along the waypoints among the obstacles; returns the
        ``9 × N`` references (see the module)."""
        xs = np.asarray(ownship_state, dtype=float)
        north, east, psi, u, v = xs[0], xs[1], xs[2], xs[3], xs[4]
        vn = u * math.cos(psi) - v * math.sin(psi)
        ve = u * math.sin(psi) + v * math.cos(psi)
        speed_ref = float(np.asarray(speed_plan, dtype=float).reshape(-1)[0]) if np.size(speed_plan) else max(math.hypot(u, v), 1.0)
        wps = np.asarray(waypoints, dtype=float).reshape(2, -1)
        if goal_state is not None:
            goal, goal_velocity = np.asarray(goal_state, dtype=float)[:2], np.zeros(2)
        else:
            goal, goal_velocity = self._goal(np.array([north, east]), wps, speed_ref)
        # our frame: x east, y north, on a map whose origin is the south-west corner of the box
        points = [(east, north), (goal[1], goal[0])]
        targets = []
        for item in do_list:
            _, state, _, length, width = item
            tn, te, tvn, tve = (float(x) for x in np.asarray(state, dtype=float)[:4])
            points.append((te, tn))
            targets.append((te, tn, math.hypot(tvn, tve), math.degrees(math.atan2(tve, tvn)) % 360.0, float(length), float(width)))
        xs_e, ys_n = [p[0] for p in points], [p[1] for p in points]
        x0, y0 = min(xs_e) - self.margin_m, min(ys_n) - self.margin_m
        width = max(xs_e) - x0 + self.margin_m
        height = max(ys_n) - y0 + self.margin_m
        cell = max(1.0, math.ceil(max(width, height) / 400.0))
        width, height = math.ceil(width / cell) * cell, math.ceil(height / cell) * cell
        distance = math.hypot(goal[1] - east, goal[0] - north)
        total = max(distance / max(speed_ref, 0.1), self.interval_s * 2)
        spec: dict[str, Any] = {
            "name": "colav",
            "map": {"width_m": width, "height_m": height, "cell_m": cell},
            "start": {"x_m": east - x0, "y_m": north - y0, "vx_mps": ve, "vy_mps": vn},
            "goal": {"x_m": goal[1] - x0, "y_m": goal[0] - y0, "vx_mps": goal_velocity[1], "vy_mps": goal_velocity[0]},
            "planner": {
                "total_time_s": total,
                "intervals": int(min(max(math.ceil(total / self.interval_s), 4), 200)),
                "safety_distance_m": self.safety_distance_m,
            },
            "targets": [
                {"x_m": e - x0, "y_m": n - y0, "speed_mps": s, "course_deg": c, "length_m": max(length, 1.0), "width_m": max(wd, 1.0)}
                for e, n, s, c, length, wd in targets
            ],
        }
        result = plan(Scenario.from_dict(spec), colregs=self.colregs and bool(targets), seeds=self.seeds)
        self._last = result
        self._t = t
        dense = result["dense"]
        times = np.arange(dense[0, 0], dense[-1, 0] + 1e-9, self.dt_s)
        e = np.interp(times, dense[:, 0], dense[:, 1]) + x0
        n = np.interp(times, dense[:, 0], dense[:, 2]) + y0
        ve_t = np.interp(times, dense[:, 0], dense[:, 3])
        vn_t = np.interp(times, dense[:, 0], dense[:, 4])
        heading = np.unwrap(np.arctan2(ve_t, vn_t))
        def grad(a: Array) -> Array:
            return np.gradient(a, times) if len(times) > 1 else np.zeros_like(a)

        refs = np.vstack([n, e, heading, vn_t, ve_t, grad(heading), grad(vn_t), grad(ve_t), grad(grad(heading))])
        self._references = refs
        return refs

    def get_current_plan(self) -> Array:
        """The references of the last ``plan`` (``9 × N``)."""
        return self._references

    def get_colav_data(self) -> dict[str, Any]:
        """The last plan's report (the keys of ``dgpmp2 plan --json``) and its references."""
        return {"nominal_trajectory": self._references[:6, :], "t": self._t, "plan": self._last}

    def plot_results(self, ax_map: Any, enc: Any, plt_handles: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        """Draws the current plan on ``ax_map`` (east on the horizontal axis, as colav-simulator)."""
        refs = self._references
        if refs.shape[1] > 1:
            if "dgpmp2_plan" in plt_handles:
                plt_handles["dgpmp2_plan"].set_data(refs[1, :], refs[0, :])
            else:
                plt_handles["dgpmp2_plan"] = ax_map.plot(refs[1, :], refs[0, :], color="tab:green", lw=1.5)[0]
        return plt_handles


__all__ = ["Dgpmp2Colav"]
