#!/usr/bin/env python3
"""Writes one scenario file per Imazu-style encounter case of ../../data/encounters/imazu.json.

Scaling (the data's README suggests it for a WAM-V-class USV): D = 300 m, U = 3 m/s, so the own ship
runs from (0, -300) to (0, 300) in 200 s on course 000 and every target, 6 x 3 m (R = 9 m with
zeta = 2), reaches the origin with it at t = 100 s if nobody manoeuvres. The own ship is under way at
the start and the goal (velocity (0, 3)). Open water, 800 x 800 m at 2 m cells around the origin.

    python3 scenarios/encounters/make_imazu.py [--speed U] [--out DIR] [path/to/imazu.json]

`--speed 1.95 --out scenarios/encounters_wamv` writes the same geometry at the WAM-V's cruise speed
(85 % of its 2.30 m/s top speed: `sim::vessel::CRUISE_FRACTION`), every speed scaled with U;
`--speed 8.2 --distance 1500 --out scenarios/encounters_telemetron` the Telemetron's (85 % of
9.67 m/s) on a 3 km route; `--speed 8.2 --distance 7500 --out scenarios/encounters_long` the long
routes (15 km, targets starting kilometres away), `--speed 1.95 --distance 7500 --out
scenarios/encounters_long_wamv` the same at the WAM-V's cruise (about two hours each).
"""
import argparse
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("src", nargs="?", default=os.path.join(here, "../../data/encounters/imazu.json"))
ap.add_argument("--speed", type=float, default=3.0, help="U, the own ship's speed, m/s")
ap.add_argument("--distance", type=float, default=300.0, help="D, half the route, m")
ap.add_argument("--out", default=here, help="folder to write the scenarios to")
args = ap.parse_args()
D, U = args.distance, args.speed
half = 4.0 * D / 3.0  # the map reaches 1.33 D around the origin
cell = max(2.0, round(2.0 * half / 800.0))
os.makedirs(args.out, exist_ok=True)
cases = json.load(open(args.src))["cases"]
for case in cases:
    own = case["own"]
    lines = [
        f"# Imazu-style encounter case {case['id']} (data/encounters/imazu.json), scaled D = {D:.0f} m,",
        f"# U = {U:g} m/s: made by make_imazu.py, do not edit. Targets 6 x 3 m (R = 9 m).",
        f'name = "imazu-{case["id"]:02d}"',
        "",
        "[map]",
        f"width_m = {2 * half:.1f}",
        f"height_m = {2 * half:.1f}",
        f"cell_m = {cell:.1f}",
        f"origin_x_m = {-half:.1f}",
        f"origin_y_m = {-half:.1f}",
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
    with open(os.path.join(args.out, f"imazu_{case['id']:02d}.toml"), "w") as f:
        f.write("\n".join(lines) + "\n")
print(f"{len(cases)} cases written")
