"""dgpmp2: GTSAM-style factor graphs (and, in Rust, Gaussian-process motion planning for USVs).

The factor-graph library is :mod:`dgpmp2.factorgraph`, in GTSAM's Python habits::

    >>> from dgpmp2.factorgraph import Pose2
    >>> Pose2(1.0, 2.0, 0.0).compose(Pose2(1.0, 0.0, 0.0)).x()
    2.0
"""

from . import factorgraph

__all__ = ["factorgraph"]
