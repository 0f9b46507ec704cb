"""BatchFixedLagSmoother against GTSAM's on a pose chain with loop closures inside the lag."""

import gtsam
import numpy as np
import pytest

import dgpmp2.factorgraph as fg


def drive(lib, n=40, lag=6.0):
    params = lib.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-12)
    params.setAbsoluteErrorTol(1e-12)
    smoother = lib.BatchFixedLagSmoother(lag, params)
    odo = lib.noiseModel.Diagonal.Sigmas(np.array([0.05, 0.05, 0.02]))
    step = (1.0, 0.0, 2 * np.pi / 16)
    rng = np.random.default_rng(3)
    truth = [lib.Pose2()]
    for i in range(1, n):
        truth.append(truth[-1].compose(lib.Pose2(*step)))
    for i in range(n):
        g, v = lib.NonlinearFactorGraph(), lib.Values()
        if i == 0:
            g.add(lib.PriorFactorPose2(0, lib.Pose2(), lib.noiseModel.Isotropic.Sigma(3, 1e-3)))
        else:
            m = lib.Pose2(*step).compose(lib.Pose2(*(rng.normal(size=3) * [0.02, 0.02, 0.01])))
            g.add(lib.BetweenFactorPose2(i - 1, i, m, odo))
        if i >= 4:
            g.add(lib.BetweenFactorPose2(i - 4, i, truth[i - 4].between(truth[i]), odo))
        v.insert(i, truth[i].compose(lib.Pose2(0.2, -0.1, 0.03)))
        if lib is gtsam:
            stamps = gtsam.FixedLagSmootherKeyTimestampMap()
            stamps.insert((i, float(i)))
            smoother.update(g, v, stamps)
        else:
            smoother.update(g, v, {i: float(i)})
    return smoother


def test_the_window_is_gtsams():
    ours, theirs = drive(fg), drive(gtsam)
    e_ours, e_theirs = ours.calculateEstimate(), theirs.calculateEstimate()
    assert e_ours.keys() == sorted(int(k) for k in e_theirs.keys())
    for k in e_ours.keys():
        q = e_theirs.atPose2(k)
        # GTSAM holds the separator's variables at their linearisation point (enforceConsistency);
        # ours relinearises them: the windows differ by about 1e-4 here
        assert e_ours.atPose2(k).equals(fg.Pose2(q.x(), q.y(), q.theta()), 1e-3), k
    assert [k for k, _ in ours.timestamps()] == e_ours.keys()


def test_errors_are_named():
    s = fg.BatchFixedLagSmoother(1.0)
    v = fg.Values()
    v.insert(0, fg.Pose2())
    g = fg.NonlinearFactorGraph([fg.PriorFactorPose2(0, fg.Pose2(), fg.noiseModel.Isotropic.Sigma(3, 0.1))])
    with pytest.raises(ValueError, match="no timestamp"):
        s.update(g, v, {})
    with pytest.raises(ValueError, match="lag_s = 0"):
        fg.BatchFixedLagSmoother(0.0)
    assert s.update(g, v, [(0, 0.0)])["variables"] == 1
