"""dgpmp2: GTSAM-style factor graphs (and, in Rust, Gaussian-process motion planning for USVs).

The factor-graph library is :mod:`dgpmp2.factorgraph`, in GTSAM's Python habits; the planners are
:mod:`dgpmp2.planning`, the COLREG checker :mod:`dgpmp2.colregs`, closed-loop missions and AIS
decoding :mod:`dgpmp2.sim`::

    >>> from dgpmp2.factorgraph import Pose2
    >>> Pose2(1.0, 2.0, 0.0).compose(Pose2(1.0, 0.0, 0.0)).x()
    2.0
"""

from . import colav, colregs, factorgraph, planning, sim

__all__ = ["colav", "colregs", "factorgraph", "planning", "sim"]
