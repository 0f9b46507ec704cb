"""Values and noise models: types kept, errors named, arrays out, GTSAM's whitening, pickling."""

import pickle

import gtsam
import numpy as np
import pytest

from dgpmp2.factorgraph import (
    L,
    Pose2,
    Pose3,
    Rot2,
    Rot3,
    Values,
    X,
    extract_pose2,
    key_string,
    noiseModel,
    symbol,
    symbol_parts,
    symbol_shorthand,
    utilities,
)


def test_keys_are_gtsams():
    assert symbol("x", 3) == gtsam.symbol("x", 3) == X(3)
    assert L(7) == gtsam.symbol_shorthand.L(7) == symbol_shorthand.L(7)
    assert key_string(X(3)) == "x3" and key_string(42) == "42"
    assert symbol_parts(X(3)) == ("x", 3) and symbol_parts(42) is None
    with pytest.raises(ValueError, match="symbol character"):
        symbol("xy", 1)


def test_values_keep_each_type():
    v = Values()
    v.insert(X(0), Pose2(1.0, 2.0, 0.5))
    v.insert(X(1), Pose3(Rot3.Rx(0.2), [1.0, 2.0, 3.0]))
    v.insert(X(2), Rot2(0.3))
    v.insert(X(3), Rot3.Ry(0.1))
    v.insert(L(0), np.array([1.0, 2.0]))
    v.insert(L(1), [1.0, 2.0, 3.0])
    v.insert(L(2), np.arange(5.0))
    assert len(v) == 7 and v.size() == 7 and v.dim() == 3 + 6 + 1 + 3 + 2 + 3 + 5
    assert v.atPose2(X(0)).y() == 2.0
    assert isinstance(v.at(X(1)), Pose3) and isinstance(v.at(X(2)), Rot2)
    np.testing.assert_array_equal(v.atPoint2(L(0)), [1.0, 2.0])
    np.testing.assert_array_equal(v.atPoint3(L(1)), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(v.atVector(L(2)), np.arange(5.0))
    assert v.exists(X(3)) and X(3) in v and X(9) not in v
    assert v.keys() == sorted(v.keys())
    v.update(X(0), Pose2(5.0, 0.0, 0.0))
    assert v.atPose2(X(0)).x() == 5.0
    v.erase(X(0))
    assert not v.exists(X(0))
    w = Values()
    w.insert(v)
    assert w.keys() == v.keys()


def test_values_errors_are_named():
    v = Values()
    v.insert(X(0), Pose2())
    with pytest.raises(ValueError, match="already in the values"):
        v.insert(X(0), Pose2())
    with pytest.raises(KeyError, match="x1"):
        v.atPose2(X(1))
    with pytest.raises(TypeError, match="x0 holds a Pose2, not a Pose3"):
        v.atPose3(X(0))
    with pytest.raises(TypeError, match="holds a Pose2, not a Point2"):
        v.update(X(0), np.zeros(2))
    with pytest.raises(TypeError, match="not a str"):
        v.insert(X(5), "a pose")
    with pytest.raises(ValueError, match="finite"):
        v.insert(X(6), [1.0, float("nan")])


def test_extract_poses():
    v = Values()
    for i in range(4):
        v.insert(X(3 - i), Pose2(float(3 - i), 0.0, 0.1 * (3 - i)))
    a = extract_pose2(v)
    assert a.shape == (4, 3)
    np.testing.assert_allclose(a[:, 0], [0, 1, 2, 3])
    np.testing.assert_allclose(a[:, 2], [0, 0.1, 0.2, 0.3])
    w = Values()
    w.insert(0, Pose3(Rot3.Rz(0.5), [1.0, 2.0, 3.0]))
    m = utilities.extractPose3(w)
    assert m.shape == (1, 4, 4)
    np.testing.assert_allclose(m[0], w.atPose3(0).matrix())


def test_values_pickle_to_the_bit():
    v = Values()
    v.insert(X(0), Pose2(1.0, 2.0, 0.5))
    v.insert(X(1), Pose3(Rot3.Ypr(0.1, 0.2, 0.3), [1.0, 2.0, 3.0]))
    v.insert(L(0), np.array([0.1, 0.2]))
    back = pickle.loads(pickle.dumps(v))
    assert back.keys() == v.keys()
    np.testing.assert_array_equal(back.atPose3(X(1)).matrix(), v.atPose3(X(1)).matrix())
    np.testing.assert_array_equal(back.atPoint2(L(0)), v.atPoint2(L(0)))


def test_noise_models_whiten_as_gtsams(rng):
    e = rng.normal(size=3)
    cov = np.array([[0.5, 0.1, 0.0], [0.1, 0.3, 0.05], [0.0, 0.05, 0.2]])
    pairs = [
        (noiseModel.Isotropic.Sigma(3, 0.2), gtsam.noiseModel.Isotropic.Sigma(3, 0.2)),
        (noiseModel.Isotropic.Variance(3, 0.04), gtsam.noiseModel.Isotropic.Variance(3, 0.04)),
        (noiseModel.Isotropic.Precision(3, 25.0), gtsam.noiseModel.Isotropic.Precision(3, 25.0)),
        (noiseModel.Diagonal.Sigmas([0.1, 0.2, 0.3]), gtsam.noiseModel.Diagonal.Sigmas([0.1, 0.2, 0.3])),
        (noiseModel.Diagonal.Variances([0.01, 0.04, 0.09]), gtsam.noiseModel.Diagonal.Variances([0.01, 0.04, 0.09])),
        (noiseModel.Diagonal.Precisions([100.0, 25.0, 4.0]), gtsam.noiseModel.Diagonal.Precisions([100.0, 25.0, 4.0])),
        (noiseModel.Gaussian.Covariance(cov), gtsam.noiseModel.Gaussian.Covariance(cov)),
        (noiseModel.Gaussian.Information(np.linalg.inv(cov)), gtsam.noiseModel.Gaussian.Information(np.linalg.inv(cov))),
        (noiseModel.Unit.Create(3), gtsam.noiseModel.Unit.Create(3)),
    ]
    for ours, theirs in pairs:
        # a square-root information is unique up to an orthogonal factor: compare what it weighs
        assert float(ours.whiten(e) @ ours.whiten(e)) == pytest.approx(float(theirs.whiten(e) @ theirs.whiten(e)), rel=1e-12)
        np.testing.assert_allclose(ours.information(), theirs.information(), rtol=1e-10)
        np.testing.assert_allclose(ours.covariance(), theirs.covariance(), rtol=1e-10, atol=1e-15)
        back = pickle.loads(pickle.dumps(ours))
        np.testing.assert_array_equal(back.whiten(e), ours.whiten(e))
    r = np.linalg.cholesky(np.linalg.inv(cov)).T
    np.testing.assert_allclose(noiseModel.Gaussian.SqrtInformation(r).information(), np.linalg.inv(cov), rtol=1e-10)
    np.testing.assert_allclose(noiseModel.Diagonal.Sigmas([0.1, 0.2]).sigmas(), [0.1, 0.2])


def test_robust_models_and_their_errors():
    base = noiseModel.Isotropic.Sigma(2, 0.5)
    for kernel in ["Huber", "Cauchy", "Tukey", "GemanMcClure"]:
        ours = noiseModel.Robust.Create(getattr(noiseModel.mEstimator, kernel).Create(1.5), base)
        assert ours.isRobust() and ours.dim() == 2
        back = pickle.loads(pickle.dumps(ours))
        assert back.isRobust() and repr(back) == repr(ours)
    with pytest.raises(ValueError, match="outside the allowed range"):
        noiseModel.mEstimator.Huber.Create(-1.0)
    with pytest.raises(ValueError, match="cannot wrap another robust"):
        noiseModel.Robust.Create(noiseModel.mEstimator.Huber.Create(1.0), noiseModel.Robust.Create(noiseModel.mEstimator.Huber.Create(1.0), base))


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda: noiseModel.Isotropic.Sigma(3, -1.0), "isotropic sigma = -1 is outside the allowed range"),
        (lambda: noiseModel.Isotropic.Sigma(0, 1.0), "dim = 0 is outside the allowed range [1, 1000]"),
        (lambda: noiseModel.Diagonal.Sigmas([0.1, float("nan")]), "sigmas = an array holding NaN"),
        (lambda: noiseModel.Diagonal.Variances([0.1, 0.0]), "a variance = 0"),
        (lambda: noiseModel.Gaussian.Covariance([[1.0, 2.0], [2.0, 1.0]]), "not symmetric positive definite"),
        (lambda: noiseModel.Gaussian.Covariance([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), "covariance"),
    ],
)
def test_bad_noise_is_a_value_error(call, words):
    with pytest.raises(ValueError) as e:
        call()
    assert words in str(e.value)
