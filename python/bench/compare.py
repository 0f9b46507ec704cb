"""The Python package measured, interleaved in one run, medians over the rounds:

- batch LM from Python against GTSAM's wheel on M3500, city10000 and sphere2500, and M3500 with its
  odometry as Python CustomFactors (the same error function for both libraries);
- M3500 LM from Python against the Rust API's own time for the same solve (the report's total);
- a scenario planned from Python against the command line's plan of it (the time it reports).

    python python/bench/compare.py [ROUNDS]   (dgpmp2, gtsam installed; the release build of dgpmp2)

Prints each case's medians, the ratio and, for the pose graphs, both final errors.
"""

import pathlib
import statistics
import sys
import time

import json
import subprocess

import gtsam
import numpy as np

import dgpmp2.factorgraph as fg
from dgpmp2.planning import Scenario, plan

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "posegraph"


def between_error(lib, measured):
    m = lib.Pose2(*measured)

    def error(this, values, H):
        k1, k2 = this.keys()
        a, b = values.atPose2(k1), values.atPose2(k2)
        if lib is gtsam:
            h1, h2, hl = (np.zeros((3, 3), order="F") for _ in range(3))
            e = gtsam.Pose2.Logmap(m.between(a.between(b, h1, h2)), hl)
        else:
            between, h1, h2 = a.between(b, jacobians=True)
            e, hl = fg.Pose2.Logmap(m.between(between), jacobians=True)
        if H is not None:
            H[0], H[1] = hl @ h1, hl @ h2
        return e

    return error


def problem(lib, name, custom):
    is3D = name == "sphere2500"
    graph, initial = lib.readG2o(str(DATA / f"{name}.g2o"), is3D)
    if custom:
        # the odometry again as CustomFactors: M3500's edges, read from the file
        graph = lib.NonlinearFactorGraph()
        for line in (DATA / f"{name}.g2o").read_text().splitlines():
            f = line.split()
            if f and f[0] == "EDGE_SE2":
                i, j = int(f[1]), int(f[2])
                x, y, t = map(float, f[3:6])
                info = list(map(float, f[6:12]))
                m = np.array([[info[0], info[1], info[2]], [info[1], info[3], info[4]], [info[2], info[4], info[5]]])
                noise = lib.noiseModel.Gaussian.Information(m)
                graph.add(lib.CustomFactor(noise, [i, j], between_error(lib, (x, y, t))))
    if is3D:
        graph.add(lib.PriorFactorPose3(0, initial.atPose3(0), lib.noiseModel.Isotropic.Variance(6, 1e-6)))
    else:
        graph.add(lib.PriorFactorPose2(0, initial.atPose2(0), lib.noiseModel.Isotropic.Variance(3, 1e-6)))
    return graph, initial


def solve(lib, graph, initial):
    t = time.perf_counter()
    optimizer = lib.LevenbergMarquardtOptimizer(graph, initial, lib.LevenbergMarquardtParams())
    result = optimizer.optimize()
    wall = time.perf_counter() - t
    inside = optimizer.report()["times"]["total"] if lib is fg else None
    return wall, graph.error(result), inside


def plan_times(scenario_path):
    """The command line's reported plan time (the map's signed distance field and the plan, ms) and
    the same work from Python: plan()'s wall time plus the field's build, which Python does once
    when it loads the scenario."""
    scenario = Scenario.from_file(ROOT / scenario_path)
    t = time.perf_counter()
    r = plan(scenario)
    ours = (time.perf_counter() - t) * 1e3 + r["timings_ms"]["sdf"]
    exe = ROOT / "target" / "release" / "dgpmp2"
    out = subprocess.run([str(exe), "plan", scenario_path, "--json"], cwd=ROOT, capture_output=True, text=True, check=True)
    return ours, json.loads(out.stdout)["timings_ms"]["total"]


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    cases = [("M3500", False), ("city10000", False), ("sphere2500", False), ("M3500", True)]
    problems = {(lib.__name__, c): problem(lib, *c) for c in cases for lib in (fg, gtsam)}
    times = {k: [] for k in problems}
    inside, errors = [], {}
    scenarios = ["scenarios/lake.toml", "scenarios/charts/drobak_narrows.toml"]
    plans = {s: ([], []) for s in scenarios}
    for _ in range(rounds):
        for c in cases:
            for lib in (fg, gtsam):
                k = (lib.__name__, c)
                t, e, rust = solve(lib, *problems[k])
                times[k].append(t)
                errors[k] = e
                if lib is fg and c == ("M3500", False):
                    inside.append(rust)
        for s in scenarios:
            ours, cli = plan_times(s)
            plans[s][0].append(ours)
            plans[s][1].append(cli)
    med = statistics.median
    print(f"{'case':<26} {'dgpmp2 s':>10} {'gtsam s':>10} {'ratio':>7} {'dgpmp2 error':>16} {'gtsam error':>16}")
    for c in cases:
        ours, theirs = (med(times[(n, c)]) for n in ("dgpmp2.factorgraph", "gtsam"))
        label = f"{c[0]}{' CustomFactor' if c[1] else ''}"
        print(f"{label:<26} {ours:>10.4f} {theirs:>10.4f} {ours / theirs:>7.3f} {errors[('dgpmp2.factorgraph', c)]:>16.6f} {errors[('gtsam', c)]:>16.6f}")
    wall = med(times[("dgpmp2.factorgraph", ("M3500", False))])
    print(f"M3500 LM from Python {wall:.4f} s, the Rust API's own {med(inside):.4f} s: ratio {wall / med(inside):.3f}")
    for s in scenarios:
        ours, cli = med(plans[s][0]), med(plans[s][1])
        print(f"{s}: plan() from Python {ours:.2f} ms, the command line's plan {cli:.2f} ms: ratio {ours / cli:.3f}")


if __name__ == "__main__":
    main()
