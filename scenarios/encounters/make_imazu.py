#!/usr/bin/env python3
"""Writes one scenario file per Imazu-style encounter case of ../../data/encounters/imazu.json.

Scaling (the data's README suggests it for a WAM-V-class USV): D = 300 m, U = 3 m/s, so the own ship
runs from (0, -300) to (0, 300) in 200 s on course 000 and every target, 6 x 3 m (R = 9 m with
zeta = 2), reaches the origin with it at t = 100 s if nobody manoeuvres. The own ship is under way at
the start and the goal (velocity (0, 3)). Open water, 800 x 800 m at 2 m cells around the origin.

    python3 scenarios/encounters/make_imazu.py [path/to/imazu.json]
"""
import json
import os
import sys

D, U = 300.0, 3.0
here = os.path.dirname(os.path.abspath(__file__))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../data/encounters/imazu.json")
cases = json.load(open(src))["cases"]
for case in cases:
    own = case["own"]
    lines = [
        f"# Imazu-style encounter case {case['id']} (data/encounters/imazu.json), scaled D = {D:.0f} m,",
        f"# U = {U:.0f} m/s: made by make_imazu.py, do not edit. Targets 6 x 3 m (R = 9 m).",
        f'name = "imazu-{case["id"]:02d}"',
        "",
        "[map]",
        "width_m = 800.0",
        "height_m = 800.0",
        "cell_m = 2.0",
        "origin_x_m = -400.0",
        "origin_y_m = -400.0",
        "",
        "[start]",
        f"x_m = {own['x'] * D:.3f}",
        f"y_m = {own['y'] * D:.3f}",
        f"vx_mps = 0.0",
        f"vy_mps = {U * own['speed']:.3f}",
        "",
        "[goal]",
        f"x_m = {own['goal']['x'] * D:.3f}",
        f"y_m = {own['goal']['y'] * D:.3f}",
        f"vx_mps = 0.0",
        f"vy_mps = {U * own['speed']:.3f}",
        "",
        "[planner]",
        f"total_time_s = {2 * D / (U * own['speed']):.1f}",
        "intervals = 40",
        "interpolation_points = 4",
        "safety_distance_m = 1.0",
        "obstacle_sigma = 0.1",
    ]
    for t in case["targets"]:
        lines += [
            "",
            "[[targets]]",
            f"x_m = {t['x'] * D:.3f}",
            f"y_m = {t['y'] * D:.3f}",
            f"speed_mps = {t['speed'] * U:.3f}",
            f"course_deg = {t['course_deg']:.1f}",
            "length_m = 6.0",
            "width_m = 3.0",
        ]
    with open(os.path.join(here, f"imazu_{case['id']:02d}.toml"), "w") as f:
        f.write("\n".join(lines) + "\n")
print(f"{len(cases)} cases written")
