"""The COLREG compliance checker (rules 8 and 13-17) on any own-ship trajectory, and
D-GPMP2-COLREGs (``dgpmp2.planning.plan(scenario, colregs=True)``).

    >>> from dgpmp2.colregs import check
    >>> callable(check)
    True
"""

from ._native import check_trajectory

#: The checker on a trajectory (``N × 5``: t, x, y, vx, vy) against a scenario's targets.
check = check_trajectory

__all__ = ["check", "check_trajectory"]
