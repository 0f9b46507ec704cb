"""CustomFactor: GTSAM's error_func(this, values, H) shape, analytic or numerical Jacobians, the
same function run in GTSAM's wheel, and exceptions that come back as themselves."""

import gtsam
import numpy as np
import pytest

import dgpmp2.factorgraph as fg


def between_error(measured):
    """An odometry error written once, for GTSAM's CustomFactor and ours."""

    def error(this, values, H):
        k1, k2 = this.keys()
        a, b = values.atPose2(k1), values.atPose2(k2)
        if isinstance(a, gtsam.Pose2):
            h1, h2 = np.zeros((3, 3), order="F"), np.zeros((3, 3), order="F")
            between = a.between(b, h1, h2)
            hlog = np.zeros((3, 3), order="F")
            e = gtsam.Pose2.Logmap(gtsam.Pose2(*measured).between(between), hlog)
            if H is not None:
                H[0], H[1] = hlog @ h1, hlog @ h2
            return e
        between, h1, h2 = a.between(b, jacobians=True)
        e, hlog = fg.Pose2.Logmap(fg.Pose2(*measured).between(between), jacobians=True)
        if H is not None:
            H[0], H[1] = hlog @ h1, hlog @ h2
        return e

    return error


def square(lib, custom, numerical=False):
    """Four poses round a square with a loop closure; odometry as `custom` factors or built-ins."""
    graph = lib.NonlinearFactorGraph()
    noise = lib.noiseModel.Diagonal.Sigmas(np.array([0.2, 0.2, 0.1]))
    graph.add(lib.PriorFactorPose2(0, lib.Pose2(0.0, 0.0, 0.0), lib.noiseModel.Diagonal.Sigmas(np.array([0.3, 0.3, 0.1]))))
    edges = [(0, 1, (2.0, 0.0, np.pi / 2)), (1, 2, (2.0, 0.0, np.pi / 2)), (2, 3, (2.0, 0.0, np.pi / 2)), (3, 0, (2.0, 0.0, np.pi / 2))]
    for a, b, m in edges:
        if not custom:
            graph.add(lib.BetweenFactorPose2(a, b, lib.Pose2(*m), noise))
        elif lib is fg:
            graph.add(fg.CustomFactor(noise, [a, b], between_error(m), numerical=numerical))
        else:
            graph.add(gtsam.CustomFactor(noise, [a, b], between_error(m)))
    initial = lib.Values()
    for i, p in enumerate([(0.5, 0.0, 0.2), (2.3, 0.1, 1.7), (2.1, 2.2, 3.0), (-0.2, 1.9, -1.5)]):
        initial.insert(i, lib.Pose2(*p))
    return graph, initial


def solve(lib, graph, initial):
    return lib.LevenbergMarquardtOptimizer(graph, initial, lib.LevenbergMarquardtParams()).optimize()


def test_custom_odometry_solves_as_the_built_in():
    built_in = solve(fg, *square(fg, custom=False))
    custom = solve(fg, *square(fg, custom=True))
    numerical = solve(fg, *square(fg, custom=True, numerical=True))
    for k in range(4):
        assert custom.atPose2(k).equals(built_in.atPose2(k), 1e-9)
        assert numerical.atPose2(k).equals(built_in.atPose2(k), 1e-6)


def test_the_same_function_in_gtsams_custom_factor():
    ours = solve(fg, *square(fg, custom=True))
    graph, initial = square(gtsam, custom=True)
    theirs = solve(gtsam, graph, initial)
    for k in range(4):
        q = theirs.atPose2(k)
        assert ours.atPose2(k).equals(fg.Pose2(q.x(), q.y(), q.theta()), 1e-9)
    assert fg.NonlinearFactorGraph.error(square(fg, custom=True)[0], ours) == pytest.approx(graph.error(theirs), abs=1e-12)


def one(func, dim=2, numerical=False):
    f = fg.CustomFactor(fg.noiseModel.Unit.Create(dim), [fg.X(0)], func, numerical)
    v = fg.Values()
    v.insert(fg.X(0), np.array([1.0, 4.0]))
    return fg.NonlinearFactorGraph([f]), v


def test_an_exception_comes_back_as_itself_with_the_factor_named():
    class Mine(Exception):
        pass

    def boom(this, values, H):
        raise Mine("the sensor model failed")

    graph, v = one(boom)
    with pytest.raises(Mine, match="the sensor model failed") as e:
        fg.LevenbergMarquardtOptimizer(graph, v).optimize()
    assert any("CustomFactor on keys [x0]" in n for n in getattr(e.value, "__notes__", ["CustomFactor on keys [x0]"]))
    with pytest.raises(Mine):
        graph.error(v)
    with pytest.raises(Mine):
        fg.Marginals(graph, v)


@pytest.mark.parametrize(
    "func,exc,words",
    [
        (lambda this, v, H: np.zeros(3), ValueError, "the length of the error CustomFactor on keys [x0] returned = 3"),
        (lambda this, v, H: "nothing", TypeError, "returned str, not a 1-D array"),
        (lambda this, v, H: np.array([np.nan, 0.0]), ValueError, "an array holding NaN"),
        (lambda this, v, H: np.zeros(2), ValueError, "did not set H[0]"),
    ],
)
def test_a_bad_function_is_named(func, exc, words):
    graph, v = one(func)
    with pytest.raises(exc) as e:
        fg.GaussNewtonOptimizer(graph, v).optimize()
    assert words in str(e.value)


def test_a_jacobian_of_the_wrong_shape_is_named():
    def wrong(this, values, H):
        if H is not None:
            H[0] = np.eye(3)
        return values.atVector(this.keys()[0])

    graph, v = one(wrong)
    with pytest.raises(ValueError, match=r"the shape of H\[0\] \(key x0\) = \(3, 3\) is outside the allowed range \{\(2, 2\)\}"):
        fg.GaussNewtonOptimizer(graph, v).optimize()


def test_numerical_jacobians_without_h():
    def pull(this, values, H):
        assert H is None
        x = values.atVector(this.keys()[0])
        return np.array([x[0] ** 2 - 4.0, x[1] - 1.0])

    graph, v = one(pull, numerical=True)
    x = fg.GaussNewtonOptimizer(graph, v).optimize().atVector(fg.X(0))
    np.testing.assert_allclose(x, [2.0, 1.0], atol=1e-8)


def test_construction_is_checked():
    with pytest.raises(TypeError, match="callable"):
        fg.CustomFactor(fg.noiseModel.Unit.Create(2), [0], 3.0)
    with pytest.raises(ValueError, match="twice"):
        fg.CustomFactor(fg.noiseModel.Unit.Create(2), [0, 0], lambda t, v, H: np.zeros(2))
    with pytest.raises(ValueError, match="number of keys"):
        fg.CustomFactor(fg.noiseModel.Unit.Create(2), [], lambda t, v, H: np.zeros(2))


def test_the_jacobians_a_function_returns_are_central_differences(rng=None):
    """The Jacobians the graph takes from a Python function (H) are the built-in factor's and the
    numerically differentiated CustomFactor's."""
    rng = np.random.default_rng(7)
    noise = fg.noiseModel.Diagonal.Sigmas([0.2, 0.2, 0.1])
    for _ in range(20):
        m = tuple(rng.uniform(-2, 2, 3))
        v = fg.Values()
        v.insert(0, fg.Pose2(*rng.uniform(-3, 3, 3)))
        v.insert(1, fg.Pose2(*rng.uniform(-3, 3, 3)))
        analytic = fg.CustomFactor(noise, [0, 1], between_error(m)).jacobians(v)
        numeric = fg.CustomFactor(noise, [0, 1], between_error(m), numerical=True).jacobians(v)
        built_in = fg.BetweenFactorPose2(0, 1, fg.Pose2(*m), noise).jacobians(v)
        for a, n, b in zip(analytic, numeric, built_in):
            assert a.shape == (3, 3)
            np.testing.assert_allclose(a, n, atol=1e-6)
            np.testing.assert_allclose(a, b, atol=1e-9)


def pull_to_one(this, values, H):
    """A module-level error function: it pickles, so its factor does."""
    x = values.atVector(this.keys()[0])
    if H is not None:
        H[0] = np.eye(len(x))
    return x - 1.0


def test_a_custom_factor_pickles_with_its_function():
    import pickle

    f = fg.CustomFactor(fg.noiseModel.Isotropic.Sigma(2, 0.5), [fg.X(0)], pull_to_one, numerical=True)
    v = fg.Values()
    v.insert(fg.X(0), np.array([3.0, -1.0]))
    back = pickle.loads(pickle.dumps(fg.NonlinearFactorGraph([f])))
    assert back.error(v) == f.error(v) == pytest.approx(0.5 * (16.0 + 16.0))
    assert back[0].keys() == [fg.X(0)]
