"""Closed-loop missions (``dgpmp2 sim``) with the project's hull models, and AIS decoding.

    >>> from dgpmp2.sim import decode_ais
    >>> decode_ais("!AIVDM,1,1,,B,15M67FC000G?ufbE`FepT@3n00Sa,0*5C")[0][0]["mmsi"]
    366053209
"""

from ._native import decode_ais, run_mission

__all__ = ["decode_ais", "run_mission"]
