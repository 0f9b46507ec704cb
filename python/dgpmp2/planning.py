"""D-GPMP2 and D-GPMP2-COLREGs from Python: scenarios (TOML files, TOML text or dicts of the same
shape), one-shot plans returned as dicts with the command line's JSON keys (``dgpmp2 plan
--json``) and the trajectories as numpy arrays, and the COLREG checker on any trajectory.

    >>> from dgpmp2.planning import Scenario, plan
    >>> r = plan(Scenario.from_dict({"map": {"width_m": 300.0, "height_m": 100.0, "cell_m": 1.0},
    ...     "start": {"x_m": 20.0, "y_m": 50.0}, "goal": {"x_m": 280.0, "y_m": 50.0},
    ...     "planner": {"total_time_s": 60.0, "intervals": 10}}))
    >>> r["planner"], r["dense"].shape[1]
    ('D-GPMP2', 5)
"""

from ._native import Scenario, check_trajectory, plan

#: The COLREG checker on a trajectory (``N × 5``: t, x, y, vx, vy) against a scenario's targets.
check = check_trajectory

__all__ = ["Scenario", "check", "check_trajectory", "plan"]
