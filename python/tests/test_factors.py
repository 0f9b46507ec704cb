"""Built-in factors: errors equal GTSAM's same factors at the same values; pickling keeps them."""

import pickle

import gtsam
import numpy as np
import pytest

import dgpmp2.factorgraph as fg


def poses2(rng):
    return [fg.Pose2(*rng.uniform(-3, 3, 3)) for _ in range(2)]


def test_factor_errors_match_gtsam(rng):
    for _ in range(20):
        a2, b2 = poses2(rng)
        a3, b3 = (fg.Pose3.Expmap(rng.uniform(-1, 1, 6)) for _ in range(2))
        p2, q2, p3, q3 = rng.uniform(-4, 4, 2), rng.uniform(-4, 4, 2), rng.uniform(-4, 4, 3), rng.uniform(-4, 4, 3)
        r2a, r2b = fg.Rot2(rng.uniform(-3, 3)), fg.Rot2(rng.uniform(-3, 3))
        r3a, r3b = fg.Rot3.Expmap(rng.uniform(-1, 1, 3)), fg.Rot3.Expmap(rng.uniform(-1, 1, 3))
        m2 = fg.Pose2(*rng.uniform(-1, 1, 3))
        m3 = fg.Pose3.Expmap(rng.uniform(-1, 1, 6))
        g2 = lambda p: gtsam.Pose2(p.x(), p.y(), p.theta())  # noqa: E731
        g3 = lambda p: gtsam.Pose3(p.matrix())  # noqa: E731
        gr3 = lambda r: gtsam.Rot3(r.matrix())  # noqa: E731
        s2, s3, s1 = [0.1, 0.2, 0.05], [0.1, 0.2, 0.3, 0.05, 0.06, 0.07], [0.3]
        n = lambda s: fg.noiseModel.Diagonal.Sigmas(s)  # noqa: E731
        gn = lambda s: gtsam.noiseModel.Diagonal.Sigmas(np.array(s))  # noqa: E731
        ours, theirs = fg.Values(), gtsam.Values()
        for k, (o, t) in enumerate([(a2, g2(a2)), (b2, g2(b2)), (a3, g3(a3)), (b3, g3(b3))]):
            ours.insert(k, o)
            theirs.insert(k, t)
        ours.insert(10, p2), theirs.insert(10, gtsam.Point2(*p2))
        ours.insert(11, q2), theirs.insert(11, gtsam.Point2(*q2))
        ours.insert(12, p3), theirs.insert(12, gtsam.Point3(*p3))
        ours.insert(13, q3), theirs.insert(13, gtsam.Point3(*q3))
        ours.insert(20, r2a), theirs.insert(20, gtsam.Rot2(r2a.theta()))
        ours.insert(21, r2b), theirs.insert(21, gtsam.Rot2(r2b.theta()))
        ours.insert(22, r3a), theirs.insert(22, gr3(r3a))
        ours.insert(23, r3b), theirs.insert(23, gr3(r3b))
        pairs = [
            (fg.PriorFactorPose2(0, m2, n(s2)), gtsam.PriorFactorPose2(0, g2(m2), gn(s2))),
            (fg.BetweenFactorPose2(0, 1, m2, n(s2)), gtsam.BetweenFactorPose2(0, 1, g2(m2), gn(s2))),
            (fg.PriorFactorPose3(2, m3, n(s3)), gtsam.PriorFactorPose3(2, g3(m3), gn(s3))),
            (fg.BetweenFactorPose3(2, 3, m3, n(s3)), gtsam.BetweenFactorPose3(2, 3, g3(m3), gn(s3))),
            (fg.PriorFactorPoint2(10, q2, n(s2[:2])), gtsam.PriorFactorPoint2(10, q2, gn(s2[:2]))),
            (fg.BetweenFactorPoint2(10, 11, p3[:2], n(s2[:2])), gtsam.BetweenFactorPoint2(10, 11, p3[:2], gn(s2[:2]))),
            (fg.PriorFactorPoint3(12, q3, n(s2)), gtsam.PriorFactorPoint3(12, q3, gn(s2))),
            (fg.BetweenFactorPoint3(12, 13, p2.tolist() + [0.5], n(s2)), gtsam.BetweenFactorPoint3(12, 13, np.r_[p2, 0.5], gn(s2))),
            (fg.PriorFactorRot2(20, r2b, n(s1)), gtsam.PriorFactorRot2(20, gtsam.Rot2(r2b.theta()), gn(s1))),
            (fg.BetweenFactorRot2(20, 21, r2b, n(s1)), gtsam.BetweenFactorRot2(20, 21, gtsam.Rot2(r2b.theta()), gn(s1))),
            (fg.PriorFactorRot3(22, r3b, n(s2)), gtsam.PriorFactorRot3(22, gr3(r3b), gn(s2))),
            (fg.BetweenFactorRot3(22, 23, r3b, n(s2)), gtsam.BetweenFactorRot3(22, 23, gr3(r3b), gn(s2))),
            (fg.GPSFactor(2, q3, n(s2)), gtsam.GPSFactor(2, q3, gn(s2))),
            (
                fg.BearingRangeFactor2D(0, 10, fg.Rot2(0.3), 2.5, n([0.05, 0.1])),
                gtsam.BearingRangeFactor2D(0, 10, gtsam.Rot2(0.3), 2.5, gn([0.05, 0.1])),
            ),
        ]
        for o, t in pairs:
            assert o.error(ours) == pytest.approx(t.error(theirs), rel=1e-9, abs=1e-12), type(o).__name__
            back = pickle.loads(pickle.dumps(o))
            assert type(back) is type(o) and back.keys() == o.keys() and back.error(ours) == o.error(ours)


def test_factor_surface():
    f = fg.BetweenFactorPose2(fg.X(0), fg.X(1), fg.Pose2(1.0, 0.0, 0.0), fg.noiseModel.Isotropic.Sigma(3, 0.5))
    assert f.keys() == [fg.X(0), fg.X(1)] and f.size() == 2 and f.dim() == 3
    assert repr(f) == "BetweenFactorPose2(x0, x1)"
    assert isinstance(f, fg.NonlinearFactor)
    v = fg.Values()
    v.insert(fg.X(0), fg.Pose2())
    v.insert(fg.X(1), fg.Pose2(2.0, 0.0, 0.0))
    np.testing.assert_allclose(f.unwhitenedError(v), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(f.whitenedError(v), [2.0, 0.0, 0.0])
    assert f.error(v) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="lists variable x0 twice"):
        fg.BetweenFactorPose2(fg.X(0), fg.X(0), fg.Pose2(), fg.noiseModel.Isotropic.Sigma(3, 0.5))
    with pytest.raises(ValueError, match="dimension"):
        fg.PriorFactorPose2(0, fg.Pose2(), fg.noiseModel.Isotropic.Sigma(2, 0.5))
    with pytest.raises(ValueError, match="the length of the point"):
        fg.PriorFactorPoint2(0, [1.0, 2.0, 3.0], fg.noiseModel.Isotropic.Sigma(2, 0.5))


def test_graph_add_index_pickle():
    n = fg.noiseModel.Isotropic.Sigma(3, 0.5)
    g = fg.NonlinearFactorGraph()
    g.add(fg.PriorFactorPose2(0, fg.Pose2(), n))
    h = fg.NonlinearFactorGraph([fg.BetweenFactorPose2(0, 1, fg.Pose2(1.0, 0.0, 0.0), n)])
    g.push_back(h)
    assert len(g) == 2 and g.keys() == [0, 1]
    assert isinstance(g[-1], fg.BetweenFactorPose2)
    with pytest.raises(IndexError):
        g[2]
    v = fg.Values()
    v.insert(0, fg.Pose2(0.1, 0.0, 0.0))
    v.insert(1, fg.Pose2(1.5, 0.0, 0.0))
    back = pickle.loads(pickle.dumps(g))
    assert back.error(v) == g.error(v) > 0
