"""Nonlinear least squares on manifolds with GTSAM's Python habits.

Classes and functions keep GTSAM's names (``Pose2``, ``Values``, ``noiseModel.Diagonal.Sigmas``,
``PriorFactorPose2``, ``CustomFactor``, ``LevenbergMarquardtOptimizer``, ``Marginals``,
``readG2o``); points and vectors are numpy arrays; keys are plain integers (``symbol('x', 3)``,
``X(3)``). Every answer is the Rust library's (``dgpmp2-factorgraph``), computed with the
interpreter released. Errors are Python exceptions with the library's message: ``ValueError``
for bad input (naming the value and its allowed range), ``KeyError`` for a missing variable,
``TypeError`` for a variable of another type, ``IndeterminantLinearSystemError`` for an
unconstrained variable (naming it).

    >>> import numpy as np
    >>> from dgpmp2.factorgraph import (BetweenFactorPose2, LevenbergMarquardtOptimizer,
    ...     NonlinearFactorGraph, Pose2, PriorFactorPose2, Values, X, noiseModel)
    >>> graph = NonlinearFactorGraph()
    >>> graph.add(PriorFactorPose2(X(0), Pose2(), noiseModel.Diagonal.Sigmas([0.3, 0.3, 0.1])))
    >>> odometry = noiseModel.Diagonal.Sigmas([0.2, 0.2, 0.1])
    >>> graph.add(BetweenFactorPose2(X(0), X(1), Pose2(2.0, 0.0, 0.0), odometry))
    >>> initial = Values()
    >>> initial.insert(X(0), Pose2(0.5, 0.0, 0.2))
    >>> initial.insert(X(1), Pose2(2.3, 0.1, -0.2))
    >>> result = LevenbergMarquardtOptimizer(graph, initial).optimize()
    >>> round(result.atPose2(X(1)).x(), 6)
    2.0
"""

from typing import Callable

from ._native import (
    BatchFixedLagSmoother,
    BearingRangeFactor2D,
    BearingRangeFactor3D,
    BetweenFactorPoint2,
    BetweenFactorPoint3,
    BetweenFactorPose2,
    BetweenFactorPose3,
    BetweenFactorRot2,
    BetweenFactorRot3,
    CustomFactor,
    DoglegOptimizer,
    DoglegParams,
    GaussNewtonOptimizer,
    GaussNewtonParams,
    GPSFactor,
    GPSFactorPose2,
    ISAM2,
    ISAM2Params,
    IndeterminantLinearSystemError,
    LevenbergMarquardtOptimizer,
    LevenbergMarquardtParams,
    Marginals,
    NoiseModel,
    NonlinearFactor,
    NonlinearFactorGraph,
    Pose2,
    Pose3,
    PriorFactorPoint2,
    PriorFactorPoint3,
    PriorFactorPose2,
    PriorFactorPose3,
    PriorFactorRot2,
    PriorFactorRot3,
    RobustKernel,
    Rot2,
    Rot3,
    Values,
    extract_pose2,
    extract_pose3,
    key_string,
    read_g2o,
    symbol,
    symbol_parts,
    write_g2o,
)


def X(j: int) -> int:
    """Pose or state ``j``: ``symbol('x', j)``."""
    return symbol("x", j)


def L(j: int) -> int:
    """Landmark ``j``: ``symbol('l', j)``."""
    return symbol("l", j)


def V(j: int) -> int:
    """Velocity ``j``: ``symbol('v', j)``."""
    return symbol("v", j)


class symbol_shorthand:
    """GTSAM's ``symbol_shorthand``: ``symbol_shorthand.X(3) == symbol('x', 3)``, A to Z.

    >>> from dgpmp2.factorgraph import key_string, symbol_shorthand
    >>> key_string(symbol_shorthand.B(2))
    'b2'
    """

    @staticmethod
    def A(j: int) -> int:
        return symbol("a", j)

    @staticmethod
    def B(j: int) -> int:
        return symbol("b", j)

    @staticmethod
    def C(j: int) -> int:
        return symbol("c", j)

    @staticmethod
    def D(j: int) -> int:
        return symbol("d", j)

    @staticmethod
    def E(j: int) -> int:
        return symbol("e", j)

    @staticmethod
    def F(j: int) -> int:
        return symbol("f", j)

    @staticmethod
    def G(j: int) -> int:
        return symbol("g", j)

    @staticmethod
    def H(j: int) -> int:
        return symbol("h", j)

    @staticmethod
    def I(j: int) -> int:
        return symbol("i", j)

    @staticmethod
    def J(j: int) -> int:
        return symbol("j", j)

    @staticmethod
    def K(j: int) -> int:
        return symbol("k", j)

    @staticmethod
    def L(j: int) -> int:
        return symbol("l", j)

    @staticmethod
    def M(j: int) -> int:
        return symbol("m", j)

    @staticmethod
    def N(j: int) -> int:
        return symbol("n", j)

    @staticmethod
    def O(j: int) -> int:
        return symbol("o", j)

    @staticmethod
    def P(j: int) -> int:
        return symbol("p", j)

    @staticmethod
    def Q(j: int) -> int:
        return symbol("q", j)

    @staticmethod
    def R(j: int) -> int:
        return symbol("r", j)

    @staticmethod
    def S(j: int) -> int:
        return symbol("s", j)

    @staticmethod
    def T(j: int) -> int:
        return symbol("t", j)

    @staticmethod
    def U(j: int) -> int:
        return symbol("u", j)

    @staticmethod
    def V(j: int) -> int:
        return symbol("v", j)

    @staticmethod
    def W(j: int) -> int:
        return symbol("w", j)

    @staticmethod
    def X(j: int) -> int:
        return symbol("x", j)

    @staticmethod
    def Y(j: int) -> int:
        return symbol("y", j)

    @staticmethod
    def Z(j: int) -> int:
        return symbol("z", j)


def readG2o(filename: str, is3D: bool = False) -> "tuple[NonlinearFactorGraph, Values]":
    """GTSAM's ``readG2o(filename, is3D)``: ``(graph, initial)`` keyed by the vertex ids."""
    return read_g2o(filename, is3D)


def writeG2o(graph: NonlinearFactorGraph, estimate: Values, filename: str) -> None:
    """GTSAM's ``writeG2o(graph, estimate, filename)``."""
    write_g2o(graph, estimate, filename)


def _kernel(kind: str) -> Callable[[float], RobustKernel]:
    return lambda k: RobustKernel(kind, k)


class noiseModel:
    """GTSAM's ``noiseModel`` namespace.

    >>> from dgpmp2.factorgraph import noiseModel
    >>> noiseModel.Isotropic.Sigma(3, 0.1).dim()
    3
    """

    class Isotropic:
        Sigma = staticmethod(NoiseModel.isotropic_sigma)
        Variance = staticmethod(NoiseModel.isotropic_variance)
        Precision = staticmethod(NoiseModel.isotropic_precision)

    class Diagonal:
        Sigmas = staticmethod(NoiseModel.diagonal_sigmas)
        Variances = staticmethod(NoiseModel.diagonal_variances)
        Precisions = staticmethod(NoiseModel.diagonal_precisions)

    class Gaussian:
        Covariance = staticmethod(NoiseModel.gaussian_covariance)
        Information = staticmethod(NoiseModel.gaussian_information)
        SqrtInformation = staticmethod(NoiseModel.gaussian_sqrt_information)

    class Unit:
        Create = staticmethod(NoiseModel.unit)

    class Robust:
        Create = staticmethod(NoiseModel.robust)

    class mEstimator:
        """``Huber``, ``Cauchy``, ``Tukey``, ``GemanMcClure``, each with ``Create(k)``."""

        class Huber:
            Create = staticmethod(_kernel("huber"))

        class Cauchy:
            Create = staticmethod(_kernel("cauchy"))

        class Tukey:
            Create = staticmethod(_kernel("tukey"))

        class GemanMcClure:
            Create = staticmethod(_kernel("geman_mcclure"))


class utilities:
    """GTSAM's ``utilities``: ``extractPose2(values)`` (N × 3) and ``extractPose3(values)`` (N × 4 × 4).

    >>> from dgpmp2.factorgraph import Pose2, Values, utilities
    >>> v = Values(); v.insert(0, Pose2(1.0, 2.0, 0.0))
    >>> utilities.extractPose2(v).shape
    (1, 3)
    """

    extractPose2 = staticmethod(extract_pose2)
    extractPose3 = staticmethod(extract_pose3)


__all__ = [
    "BatchFixedLagSmoother",
    "BearingRangeFactor2D",
    "BearingRangeFactor3D",
    "BetweenFactorPoint2",
    "BetweenFactorPoint3",
    "BetweenFactorPose2",
    "BetweenFactorPose3",
    "BetweenFactorRot2",
    "BetweenFactorRot3",
    "CustomFactor",
    "DoglegOptimizer",
    "DoglegParams",
    "GPSFactor",
    "GPSFactorPose2",
    "ISAM2",
    "ISAM2Params",
    "GaussNewtonOptimizer",
    "GaussNewtonParams",
    "IndeterminantLinearSystemError",
    "L",
    "LevenbergMarquardtOptimizer",
    "LevenbergMarquardtParams",
    "Marginals",
    "NoiseModel",
    "NonlinearFactor",
    "NonlinearFactorGraph",
    "Pose2",
    "Pose3",
    "PriorFactorPoint2",
    "PriorFactorPoint3",
    "PriorFactorPose2",
    "PriorFactorPose3",
    "PriorFactorRot2",
    "PriorFactorRot3",
    "RobustKernel",
    "Rot2",
    "Rot3",
    "V",
    "Values",
    "X",
    "extract_pose2",
    "extract_pose3",
    "key_string",
    "noiseModel",
    "readG2o",
    "read_g2o",
    "symbol",
    "symbol_parts",
    "symbol_shorthand",
    "utilities",
    "writeG2o",
    "write_g2o",
]
