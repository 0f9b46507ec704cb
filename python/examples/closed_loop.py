"""Two closed loops from Python, drawn with matplotlib.

Left: the project's own mission loop (``dgpmp2.sim.run_mission``) with the WAM-V's 3-DOF hull
model and D-GPMP2-COLREGs on the paper's head-on encounter (scenarios/vessel/head_on_wamv.toml). Right: ``dgpmp2.colav.Dgpmp2Colav``
driven the way colav-simulator drives a COLAV system (north-east frame, a plan every second, the
first reference tracked by a simple course/speed ship) through a crossing from starboard. Each
closest approach is computed from the logged positions at the same times.

    python python/examples/closed_loop.py [FIGURE.png]
"""

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from dgpmp2.colav import Dgpmp2Colav  # noqa: E402
from dgpmp2.planning import Scenario  # noqa: E402
from dgpmp2.sim import run_mission  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def mission(ax: Axes) -> float:
    scenario = Scenario.from_file(ROOT / "scenarios" / "vessel" / "head_on_wamv.toml")
    r = run_mission(scenario, model="wamv", colregs=True)
    log = r["log"]
    own, targets = log["own"], log["targets"]
    separation = np.hypot(*(own[:, None, :2] - targets).transpose(2, 0, 1)).min()
    radius = scenario.targets[0]["safe_radius_m"]
    circle = np.linspace(0.0, 2 * np.pi, 60)
    i = int(np.argmin(np.hypot(*(own[:, :2] - targets[:, 0]).T)))
    ax.plot(targets[i, 0, 0] + radius * np.cos(circle), targets[i, 0, 1] + radius * np.sin(circle), color="tab:red", ls=":", lw=1, label=f"safe radius R = {radius:.1f} m at the CPA")
    ax.plot(*own[i, :2], "o", color="tab:blue", ms=4)
    ax.plot(own[:, 0], own[:, 1], color="tab:blue", label="own ship (WAM-V, 3-DOF)")
    for k in range(targets.shape[1]):
        ax.plot(targets[:, k, 0], targets[:, k, 1], color="tab:red", label=f"target {k}")
    verdict = r["colregs"]["verdicts"][0]
    ax.set_title(f"run_mission: {verdict['encounter']}, CPA {separation:.1f} m, compliant {verdict['compliant']}", fontsize=9)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.axis("equal")
    ax.legend(fontsize=8)
    return float(separation)


def colav_loop(ax: Axes) -> float:
    """A kinematic ship (course and speed follow the first reference with 5 s / 3 s time
    constants) and a target crossing from starboard, in north-east coordinates."""
    colav = Dgpmp2Colav(horizon_s=120.0, safety_distance_m=5.0)
    waypoints = np.array([[0.0, 1200.0], [0.0, 0.0]])  # due north
    speed_plan = np.array([6.0, 6.0])
    own = np.array([0.0, 0.0, 0.0, 6.0, 0.0, 0.0])
    target = np.array([600.0, 600.0, 0.0, -6.0])  # from the east heading west: we give way (rule 15)
    length, width = 30.0, 8.0
    dt, steps = 1.0, 200
    own_track, target_track = [], []
    for step in range(steps):
        t = step * dt
        refs = colav.plan(t, waypoints, speed_plan, own, [(1, target, np.eye(4), length, width)])
        j = min(3, refs.shape[1] - 1)
        course = math.atan2(refs[4, j], refs[3, j])
        speed = math.hypot(refs[3, j], refs[4, j])
        d = (course - own[2] + math.pi) % (2 * math.pi) - math.pi
        own[2] += dt * d / 5.0
        own[3] += dt * (speed - own[3]) / 3.0
        own[0] += dt * own[3] * math.cos(own[2])
        own[1] += dt * own[3] * math.sin(own[2])
        target[0] += dt * target[2]
        target[1] += dt * target[3]
        own_track.append(own[:2].copy())
        target_track.append(target[:2].copy())
        if own[0] > 1150.0:
            break
    o: NDArray[np.float64] = np.array(own_track)
    g: NDArray[np.float64] = np.array(target_track)
    gaps = np.hypot(*(o - g).T)
    separation = float(gaps.min())
    i = int(np.argmin(gaps))
    ax.plot(o[i, 1], o[i, 0], "o", color="tab:blue", ms=4)
    ax.plot(g[i, 1], g[i, 0], "o", color="tab:red", ms=4, label="both at the CPA")
    ax.plot(o[:, 1], o[:, 0], color="tab:blue", label="own ship (course/speed model)")
    ax.plot(g[:, 1], g[:, 0], color="tab:red", label="target, crossing from starboard")
    ax.set_title(f"Dgpmp2Colav in a colav-simulator loop: CPA {separation:.1f} m", fontsize=9)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.axis("equal")
    ax.legend(fontsize=8)
    return separation


def main() -> None:
    out = sys.argv[1] if len(sys.argv) > 1 else "closed_loop.png"
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5.5))
    a = mission(left)
    b = colav_loop(right)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"head-on mission CPA {a:.1f} m, colav loop CPA {b:.1f} m; wrote {out}")
    # the head-on target's safe radius is 9 m (R), the crossing one's about 38 m
    assert a > 9.0 and b > 38.0, (a, b)


if __name__ == "__main__":
    main()
