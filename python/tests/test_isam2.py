"""ISAM2 from Python: GTSAM's habits, the batch answer with threshold 0 and skip 1, parity with
GTSAM's ISAM2 on the pose-by-pose harness, factor removal, a CustomFactor inside, errors named."""

import gtsam
import numpy as np
import pytest

import dgpmp2.factorgraph as fg

from conftest import DATA


def harness(lib, name, n, params):
    """The g2o file fed pose by pose (issue 31's harness): pose i from the estimate of pose i−1 and
    the odometry, every edge ending at i, a prior of variance 1e-6 on the first pose."""
    graph, initial = lib.readG2o(str(DATA / f"{name}.g2o"), False)
    by_end = {}
    for k in range(graph.size()):
        f = graph.at(k) if lib is gtsam else graph[k]
        a, b = f.keys()
        if max(a, b) < n:
            by_end.setdefault(max(a, b), []).append(f)
    isam = lib.ISAM2(params)
    for i in range(n):
        g = lib.NonlinearFactorGraph()
        v = lib.Values()
        if i == 0:
            g.add(lib.PriorFactorPose2(0, initial.atPose2(0), lib.noiseModel.Isotropic.Variance(3, 1e-6)))
            v.insert(0, initial.atPose2(0))
        else:
            guess = None
            for f in by_end.get(i, []):
                a, b = f.keys()
                if (a, b) == (i - 1, i):
                    guess = isam.calculateEstimatePose2(i - 1).compose(f.measured() if lib is gtsam else f_measured(f))
                g.add(f)
            v.insert(i, guess if guess is not None else initial.atPose2(i))
        isam.update(g, v)
    return isam


def f_measured(f):
    """A BetweenFactorPose2's measurement, from its pickled arguments."""
    return f.__reduce__()[1][2]


def gtsam_params(threshold, skip):
    p = gtsam.ISAM2Params()
    p.setRelinearizeThreshold(threshold)
    p.relinearizeSkip = skip
    return p


def our_params(threshold, skip):
    p = fg.ISAM2Params()
    p.setRelinearizeThreshold(threshold)
    p.relinearizeSkip = skip
    return p


def test_parity_with_gtsams_isam2_on_m3500():
    n = 800
    ours = harness(fg, "M3500", n, our_params(0.1, 10))
    theirs = harness(gtsam, "M3500", n, gtsam_params(0.1, 10))
    e_ours, e_theirs = ours.calculateEstimate(), theirs.calculateEstimate()
    worst = 0.0
    for k in range(n):
        q = e_theirs.atPose2(k)
        worst = max(worst, float(np.abs(e_ours.atPose2(k).localCoordinates(fg.Pose2(q.x(), q.y(), q.theta()))).max()))
    # both are approximations of the same problem (relinearised at 0.1): they agree to its scale
    assert worst < 1e-2
    # the same graph's error at both estimates
    graph, _ = fg.readG2o(str(DATA / "M3500.g2o"), False)
    sub = fg.NonlinearFactorGraph([graph[k] for k in range(len(graph)) if max(graph[k].keys()) < n])
    sub.add(fg.PriorFactorPose2(0, e_ours.atPose2(0), fg.noiseModel.Isotropic.Variance(3, 1e-6)))
    theirs_as_ours = fg.Values()
    for k in range(n):
        q = e_theirs.atPose2(k)
        theirs_as_ours.insert(k, fg.Pose2(q.x(), q.y(), q.theta()))
    assert sub.error(e_ours) == pytest.approx(sub.error(theirs_as_ours), rel=1e-3)
    np.testing.assert_allclose(ours.marginalCovariance(n - 1), theirs.marginalCovariance(n - 1), rtol=1e-3, atol=1e-9)


def test_threshold_zero_is_the_batch_step():
    isam = harness(fg, "M3500", 200, our_params(0.0, 1))
    graph, initial = fg.readG2o(str(DATA / "M3500.g2o"), False)
    sub = fg.NonlinearFactorGraph([graph[k] for k in range(len(graph)) if max(graph[k].keys()) < 200])
    sub.add(fg.PriorFactorPose2(0, initial.atPose2(0), fg.noiseModel.Isotropic.Variance(3, 1e-6)))
    batch = fg.LevenbergMarquardtOptimizer(sub, isam.calculateEstimate()).optimize()
    assert isam.error() == pytest.approx(sub.error(batch), rel=1e-6)


def test_removal_custom_factors_and_errors():
    noise = fg.noiseModel.Isotropic.Sigma(3, 0.1)
    isam = fg.ISAM2()
    g = fg.NonlinearFactorGraph([fg.PriorFactorPose2(0, fg.Pose2(), noise)])
    v = fg.Values()
    v.insert(0, fg.Pose2(0.2, 0.0, 0.0))
    isam.update(g, v)

    def pull(this, values, H):
        x = values.atPose2(this.keys()[0])
        if H is not None:
            H[0] = np.eye(3)
        return np.array([x.x() - 1.0, x.y(), x.theta()])

    r = isam.update(fg.NonlinearFactorGraph([fg.CustomFactor(noise, [0], pull)]))
    assert r["new_factors"] == [1] and isam.size() == 2
    assert isam.calculateEstimatePose2(0).x() == pytest.approx(0.5, abs=1e-6)
    isam.update(remove_factor_indices=[1])
    assert isam.size() == 1 and isam.calculateEstimatePose2(0).x() == pytest.approx(0.0, abs=1e-6)

    def boom(this, values, H):
        raise ArithmeticError("sensor model")

    with pytest.raises(ArithmeticError, match="sensor model"):
        isam.update(fg.NonlinearFactorGraph([fg.CustomFactor(noise, [0], boom)]))
    with pytest.raises(ValueError, match="relinearize_skip"):
        p = fg.ISAM2Params()
        p.relinearizeSkip = 0
        fg.ISAM2(p)
    lonely = fg.Values()
    lonely.insert(9, fg.Pose2())
    with pytest.raises(Exception, match="9"):
        fg.ISAM2().update(fg.NonlinearFactorGraph(), lonely)
