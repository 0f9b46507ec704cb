"""The colav-simulator-shaped planner: its frame (north-east, heading from north), its 9 × N
references, and a closed loop through a crossing judged from the logged positions."""

import math

import numpy as np
import pytest

from dgpmp2.colav import Dgpmp2Colav


def test_references_are_north_east_with_the_heading_from_north():
    colav = Dgpmp2Colav(horizon_s=60.0, dt_s=2.0)
    # heading east (psi = 90°) at 5 m/s from (100 N, 50 E), waypoints due east
    own = np.array([100.0, 50.0, math.pi / 2, 5.0, 0.0, 0.0])
    refs = colav.plan(0.0, np.array([[100.0, 100.0], [50.0, 600.0]]), np.array([5.0, 5.0]), own, [])
    assert refs.shape[0] == 9 and refs.shape[1] > 10
    np.testing.assert_allclose(refs[:2, 0], [100.0, 50.0], atol=1.0)
    assert refs[2, 0] == pytest.approx(math.pi / 2, abs=0.05)
    np.testing.assert_allclose(refs[3:5, 0], [0.0, 5.0], atol=0.3)
    # one horizon ahead along the route: 300 m east
    assert refs[1, -1] == pytest.approx(350.0, abs=2.0) and refs[0, -1] == pytest.approx(100.0, abs=2.0)
    # positions and velocities agree (trapezoids over each 2 s step), and it passes the goal under way
    np.testing.assert_allclose(np.diff(refs[1]), (refs[4, 1:] + refs[4, :-1]), rtol=0.05, atol=0.2)
    assert refs[4, -1] == pytest.approx(5.0, abs=0.5)
    assert colav.get_current_plan() is refs
    assert colav.get_colav_data()["plan"]["feasible"]


def test_a_closed_loop_crossing_keeps_clear_and_gives_way():
    colav = Dgpmp2Colav(horizon_s=120.0)
    waypoints, speed = np.array([[0.0, 1200.0], [0.0, 0.0]]), np.array([6.0, 6.0])
    own = np.array([0.0, 0.0, 0.0, 6.0, 0.0, 0.0])
    target = np.array([600.0, 600.0, 0.0, -6.0])
    gaps, ahead = [], []
    for step in range(200):
        refs = colav.plan(float(step), waypoints, speed, own, [(7, target, np.eye(4), 30.0, 8.0)])
        j = min(3, refs.shape[1] - 1)
        course, v = math.atan2(refs[4, j], refs[3, j]), math.hypot(refs[3, j], refs[4, j])
        own[2] += ((course - own[2] + math.pi) % (2 * math.pi) - math.pi) / 5.0
        own[3] += (v - own[3]) / 3.0
        own[0] += own[3] * math.cos(own[2])
        own[1] += own[3] * math.sin(own[2])
        target[:2] += target[2:]
        gaps.append(math.hypot(own[0] - target[0], own[1] - target[1]))
        # crossing the target's track (north 600) while it is still to the west of us = ahead of it
        ahead.append(abs(own[0] - 600.0) < 10.0 and target[1] > own[1])
        if own[0] > 1150.0:
            break
    assert own[0] > 1150.0, "did not arrive"
    assert min(gaps) > 38.0  # the target's safe radius (30 x 8 m)
    assert not any(ahead), "crossed ahead of the stand-on vessel"


def test_bad_settings():
    with pytest.raises(ValueError, match="must all be > 0"):
        Dgpmp2Colav(horizon_s=0.0)
