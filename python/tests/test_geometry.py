"""Rot2, Pose2, Rot3, Pose3: values against GTSAM's wheel, Jacobians against central differences,
pickling to the bit, and bad input refused with a ValueError that names it."""

import copy
import math
import pickle

import gtsam
import numpy as np
import pytest

from dgpmp2.factorgraph import Pose2, Pose3, Rot2, Rot3

from conftest import numerical_jacobian


def random_pose2(rng):
    return Pose2(*rng.uniform(-3, 3, 2), rng.uniform(-3, 3))


def random_pose3(rng):
    return Pose3.Expmap(rng.uniform(-1.5, 1.5, 6))


def group_retract(x, d):
    return x.retract(d)


def group_local(a, b):
    if isinstance(a, np.ndarray):
        return b - a
    if isinstance(a, float):
        return np.array([b - a])
    return a.localCoordinates(b)


def as_gtsam2(p):
    return gtsam.Pose2(p.x(), p.y(), p.theta())


def as_gtsam3(p):
    return gtsam.Pose3(p.matrix())


def test_pose2_operations_match_gtsam(rng):
    for _ in range(50):
        a, b = random_pose2(rng), random_pose2(rng)
        ga, gb = as_gtsam2(a), as_gtsam2(b)
        p = rng.uniform(-5, 5, 2)
        np.testing.assert_allclose(a.compose(b).matrix(), ga.compose(gb).matrix(), atol=1e-12)
        np.testing.assert_allclose(a.between(b).matrix(), ga.between(gb).matrix(), atol=1e-12)
        np.testing.assert_allclose(a.inverse().matrix(), ga.inverse().matrix(), atol=1e-12)
        np.testing.assert_allclose(a.transformFrom(p), ga.transformFrom(p), atol=1e-12)
        np.testing.assert_allclose(a.transformTo(p), ga.transformTo(p), atol=1e-12)
        assert a.range(p) == pytest.approx(ga.range(p), abs=1e-12)
        assert a.bearing(p).theta() == pytest.approx(ga.bearing(p).theta(), abs=1e-12)
        np.testing.assert_allclose(Pose2.Logmap(a), gtsam.Pose2.Logmap(ga), atol=1e-12)
        v = rng.uniform(-2, 2, 3)
        np.testing.assert_allclose(Pose2.Expmap(v).matrix(), gtsam.Pose2.Expmap(v).matrix(), atol=1e-12)
        np.testing.assert_allclose(a.localCoordinates(b), ga.localCoordinates(gb), atol=1e-9)


def test_pose3_operations_match_gtsam(rng):
    for _ in range(50):
        a, b = random_pose3(rng), random_pose3(rng)
        ga, gb = as_gtsam3(a), as_gtsam3(b)
        p = rng.uniform(-5, 5, 3)
        np.testing.assert_allclose(a.compose(b).matrix(), ga.compose(gb).matrix(), atol=1e-12)
        np.testing.assert_allclose(a.between(b).matrix(), ga.between(gb).matrix(), atol=1e-12)
        np.testing.assert_allclose(a.transformFrom(p), ga.transformFrom(p), atol=1e-12)
        np.testing.assert_allclose(a.transformTo(p), ga.transformTo(p), atol=1e-12)
        assert a.range(p) == pytest.approx(ga.range(p), abs=1e-12)
        np.testing.assert_allclose(Pose3.Logmap(a), gtsam.Pose3.Logmap(ga), atol=1e-9)
        xi = rng.uniform(-1, 1, 6)
        np.testing.assert_allclose(Pose3.Expmap(xi).matrix(), gtsam.Pose3.Expmap(xi).matrix(), atol=1e-12)
        r = a.rotation()
        np.testing.assert_allclose(r.matrix(), ga.rotation().matrix(), atol=1e-12)
        w, x, y, z = r.quaternion()
        gq = ga.rotation().toQuaternion()
        np.testing.assert_allclose(np.sign(w) * np.array([w, x, y, z]), np.sign(gq.w()) * np.array([gq.w(), gq.x(), gq.y(), gq.z()]), atol=1e-12)
    y, p, r = 0.3, -0.2, 0.1
    np.testing.assert_allclose(Rot3.Ypr(y, p, r).matrix(), gtsam.Rot3.Ypr(y, p, r).matrix(), atol=1e-12)
    np.testing.assert_allclose(Rot3.RzRyRx(r, p, y).matrix(), gtsam.Rot3.RzRyRx(r, p, y).matrix(), atol=1e-12)


@pytest.mark.parametrize("make,dim", [(random_pose2, 3), (random_pose3, 6)])
def test_jacobians_are_central_differences(rng, make, dim):
    for _ in range(10):
        a, b = make(rng), make(rng)
        point = rng.uniform(-4, 4, 2 if dim == 3 else 3)
        checks = [
            (lambda x: x.compose(b), a.compose(b, jacobians=True)[1]),
            (lambda y: a.compose(y), a.compose(b, jacobians=True)[2]),
            (lambda x: x.between(b), a.between(b, jacobians=True)[1]),
            (lambda y: a.between(y), a.between(b, jacobians=True)[2]),
            (lambda x: x.inverse(), a.inverse(jacobians=True)[1]),
            (lambda x: x.transformFrom(point), a.transformFrom(point, jacobians=True)[1]),
            (lambda x: x.transformTo(point), a.transformTo(point, jacobians=True)[1]),
            (lambda x: x.range(point), a.range(point, jacobians=True)[1]),
        ]
        if dim == 3:
            checks.append((lambda x: x.bearing(point).theta(), a.bearing(point, jacobians=True)[1]))
        for f, analytic in checks:
            numeric = numerical_jacobian(f, a, group_retract, group_local, dim)
            np.testing.assert_allclose(np.atleast_2d(analytic), numeric, atol=1e-6)
        # the point's Jacobian of transform_from: a plain vector derivative
        numeric = numerical_jacobian(lambda q: a.transformFrom(q), point, lambda q, d: q + d, lambda u, v: v - u, len(point))
        np.testing.assert_allclose(a.transformFrom(point, jacobians=True)[2], numeric, atol=1e-6)


def test_rot_operations(rng):
    r = Rot2(0.5)
    assert r.compose(Rot2(0.25)).theta() == pytest.approx(0.75)
    np.testing.assert_allclose(r.rotate([1.0, 0.0]), [math.cos(0.5), math.sin(0.5)])
    q = Rot3.Rz(math.pi / 2)
    np.testing.assert_allclose(q.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(q.unrotate(q.rotate([0.3, -0.2, 0.9])), [0.3, -0.2, 0.9], atol=1e-15)
    np.testing.assert_allclose(Rot3(q.matrix()).matrix(), q.matrix(), atol=1e-15)
    np.testing.assert_allclose(Rot3(*q.quaternion()).matrix(), q.matrix(), atol=1e-15)
    w = rng.uniform(-1, 1, 3)
    np.testing.assert_allclose(Rot3.Logmap(Rot3.Expmap(w)), w, atol=1e-12)
    assert (Pose2(1, 0, 0) * Pose2(1, 0, 0)).x() == 2.0


@pytest.mark.parametrize("value", [Pose2(1.0, -2.0, 0.7), Rot2(2.9), Rot3.Ypr(0.1, -0.4, 2.0), Pose3(Rot3.Ypr(1, 2, 3), [4.0, 5.0, 6.0])])
def test_pickling_is_exact(value):
    back = pickle.loads(pickle.dumps(value))
    assert type(back) is type(value)
    np.testing.assert_array_equal(back.matrix(), value.matrix())
    np.testing.assert_array_equal(copy.deepcopy(value).matrix(), value.matrix())
    assert back == value


def test_equality_within_a_tolerance():
    a = Pose2(1.0, 2.0, 0.3)
    assert a.equals(Pose2(1.0 + 1e-7, 2.0, 0.3), 1e-6)
    assert not a.equals(Pose2(1.0 + 1e-5, 2.0, 0.3), 1e-6)
    assert a != Pose2(1.1, 2.0, 0.3)
    assert a != "a pose"


@pytest.mark.parametrize(
    "call,words",
    [
        (lambda: Pose2(float("nan"), 0.0, 0.0), "x = NaN"),
        (lambda: Pose2(0.0, 0.0, float("inf")), "theta = inf"),
        (lambda: Pose2().transformFrom([1.0, 2.0, 3.0]), "the length of p = 3"),
        (lambda: Pose3().transformFrom([1.0, float("nan"), 3.0]), "p = an array holding NaN"),
        (lambda: Rot3(np.diag([1.0, 1.0, 2.0])), "rotation matrix"),
        (lambda: Rot3(0.0, 0.0, 0.0, 0.0), "the norm of quaternion"),
        (lambda: Pose3(np.eye(3)), "the shape of T"),
        (lambda: Pose2.Expmap([1.0, 2.0]), "the length of v = 2"),
        (lambda: Pose2().retract([1.0]), "the length of v = 1"),
    ],
)
def test_bad_input_is_a_value_error_naming_it(call, words):
    with pytest.raises(ValueError) as e:
        call()
    assert words in str(e.value)


def test_snake_case_names_and_matrices(rng):
    for _ in range(10):
        a = random_pose2(rng)
        p = rng.uniform(-3, 3, 2)
        np.testing.assert_array_equal(a.transform_from(p), a.transformFrom(p))
        np.testing.assert_array_equal(a.transform_to(p), a.transformTo(p))
        assert Pose2.from_matrix(a.matrix()).equals(a, 1e-12)
        b = random_pose3(rng)
        q = rng.uniform(-3, 3, 3)
        np.testing.assert_array_equal(b.transform_from(q), b.transformFrom(q))
        assert Pose3(b.matrix()).equals(b, 1e-12)
    with pytest.raises(ValueError, match="homogeneous SE"):
        Pose2.from_matrix(np.diag([1.0, 2.0, 1.0]))
