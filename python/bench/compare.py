"""The Python package against GTSAM's wheel, from Python, interleaved: batch LM on pose graphs and
the same graphs with their odometry as Python CustomFactors (the same error function for both).

    python bench-cmp/python_vs_gtsam.py [ROUNDS]   (dgpmp2 and gtsam installed in this Python)

Prints per case the median seconds of each over the rounds, the ratio (ours / GTSAM's) and both
final errors.
"""

import pathlib
import statistics
import sys
import time

import gtsam
import numpy as np

import dgpmp2.factorgraph as fg

DATA = pathlib.Path(__file__).resolve().parents[1] / "data" / "posegraph"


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
    result = lib.LevenbergMarquardtOptimizer(graph, initial, lib.LevenbergMarquardtParams()).optimize()
    return time.perf_counter() - t, graph.error(result)


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    cases = [("M3500", False), ("sphere2500", False), ("M3500", True)]
    problems = {(lib.__name__, c): problem(lib, *c) for c in cases for lib in (fg, gtsam)}
    times = {k: [] for k in problems}
    errors = {}
    for _ in range(rounds):
        for c in cases:
            for lib in (fg, gtsam):
                k = (lib.__name__, c)
                t, e = solve(lib, *problems[k])
                times[k].append(t)
                errors[k] = e
    print(f"{'case':<26} {'dgpmp2 s':>10} {'gtsam s':>10} {'ratio':>7} {'dgpmp2 error':>16} {'gtsam error':>16}")
    for c in cases:
        ours, theirs = (statistics.median(times[(n, c)]) for n in ("dgpmp2.factorgraph", "gtsam"))
        label = f"{c[0]}{' CustomFactor' if c[1] else ''}"
        print(f"{label:<26} {ours:>10.4f} {theirs:>10.4f} {ours / theirs:>7.2f} {errors[('dgpmp2.factorgraph', c)]:>16.6f} {errors[('gtsam', c)]:>16.6f}")


if __name__ == "__main__":
    main()
