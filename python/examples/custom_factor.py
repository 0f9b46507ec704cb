"""GTSAM's CustomFactorExample.py with dgpmp2: a robot on a line, odometry between its states and
GPS-like fixes of some of them, both written as Python CustomFactors with their Jacobians; checked
against the same problem in built-in factors, then pickled and solved again.

    python python/examples/custom_factor.py
"""

import pickle
from typing import Callable, Optional

import numpy as np
from numpy.typing import NDArray

import dgpmp2.factorgraph as fg

Array = NDArray[np.float64]
ErrorFunc = Callable[[fg.CustomFactor, fg.Values, Optional[list[object]]], Array]


def gps_error(measurement: Array) -> ErrorFunc:
    """The error of a position fix of a 1-D state: ``x − z``, Jacobian 1."""

    def error(this: fg.CustomFactor, values: fg.Values, H: Optional[list[object]]) -> Array:
        x = values.atVector(this.keys()[0])
        if H is not None:
            H[0] = np.eye(1)
        return x - measurement

    return error


def odometry_error(measurement: Array) -> ErrorFunc:
    """The error of a step between two 1-D states: ``(x2 − x1) − z``."""

    def error(this: fg.CustomFactor, values: fg.Values, H: Optional[list[object]]) -> Array:
        k1, k2 = this.keys()
        x1, x2 = values.atVector(k1), values.atVector(k2)
        if H is not None:
            H[0] = -np.eye(1)
            H[1] = np.eye(1)
        return (x2 - x1) - measurement

    return error


def build(custom: bool) -> "tuple[fg.NonlinearFactorGraph, fg.Values]":
    truth = [0.0, 1.0, 2.0, 3.0, 4.0]
    odometry = [1.1, 0.9, 1.05, 0.95]
    fixes = {0: 0.05, 2: 1.9, 4: 4.1}
    gps_noise = fg.noiseModel.Isotropic.Sigma(1, 0.3)
    odo_noise = fg.noiseModel.Isotropic.Sigma(1, 0.1)
    graph = fg.NonlinearFactorGraph()
    for k, z in fixes.items():
        if custom:
            graph.add(fg.CustomFactor(gps_noise, [fg.X(k)], gps_error(np.array([z]))))
        else:
            graph.add(fg.PriorFactorPoint2(fg.X(k), [z, 0.0], fg.noiseModel.Diagonal.Sigmas([0.3, 1e-3])))
    for k, z in enumerate(odometry):
        if custom:
            graph.add(fg.CustomFactor(odo_noise, [fg.X(k), fg.X(k + 1)], odometry_error(np.array([z]))))
        else:
            graph.add(fg.BetweenFactorPoint2(fg.X(k), fg.X(k + 1), [z, 0.0], fg.noiseModel.Diagonal.Sigmas([0.1, 1e-3])))
    initial = fg.Values()
    for k, x in enumerate(truth):
        initial.insert(fg.X(k), np.array([x + 0.3]) if custom else np.array([x + 0.3, 0.0]))
    return graph, initial


def main() -> None:
    graph, initial = build(custom=True)
    result = fg.LevenbergMarquardtOptimizer(graph, initial).optimize()
    reference_graph, reference_initial = build(custom=False)
    reference = fg.LevenbergMarquardtOptimizer(reference_graph, reference_initial).optimize()
    for k in range(5):
        x, r = result.atVector(fg.X(k))[0], reference.atPoint2(fg.X(k))[0]
        print(f"x{k} = {x:.6f} (built-in factors: {r:.6f})")
        assert abs(x - r) < 1e-6
    # graphs and values pickle (a CustomFactor pickles when its function does: these are closures,
    # so the built-in graph and the solution travel here)
    again = pickle.loads(pickle.dumps(reference_graph))
    assert again.error(reference) == reference_graph.error(reference)
    assert pickle.loads(pickle.dumps(result)).atVector(fg.X(4))[0] == result.atVector(fg.X(4))[0]


if __name__ == "__main__":
    main()
