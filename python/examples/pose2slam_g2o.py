"""GTSAM's Pose2SLAMExample_g2o.py with dgpmp2: read a g2o file, anchor the first pose, optimise
with Gauss-Newton, print the error and write the result.

    python python/examples/pose2slam_g2o.py data/posegraph/M3500.g2o /tmp/M3500_out.g2o
"""

import argparse
import pathlib

import dgpmp2.factorgraph as fg

DEFAULT = pathlib.Path(__file__).resolve().parents[2] / "data" / "posegraph" / "M3500.g2o"


def main() -> float:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input", nargs="?", default=str(DEFAULT), help="a g2o file of SE(2) poses")
    parser.add_argument("output", nargs="?", help="where to write the optimised graph")
    parser.add_argument("--max-iterations", type=int, default=100)
    args = parser.parse_args()

    graph, initial = fg.readG2o(args.input, False)
    prior = fg.noiseModel.Diagonal.Variances([1e-6, 1e-6, 1e-8])
    graph.add(fg.PriorFactorPose2(0, fg.Pose2(), prior))

    params = fg.GaussNewtonParams()
    params.setVerbosity("Termination")
    params.setMaxIterations(args.max_iterations)
    optimizer = fg.GaussNewtonOptimizer(graph, initial, params)
    result = optimizer.optimize()

    error = graph.error(result)
    print(f"initial error {graph.error(initial):.6f}, final error {error:.6f}")
    if args.output:
        fg.writeG2o(graph, result, args.output)
        print(f"wrote {args.output}")
    poses = fg.utilities.extractPose2(result)
    print(f"{poses.shape[0]} poses, the last at ({poses[-1, 0]:.3f}, {poses[-1, 1]:.3f})")
    return error


if __name__ == "__main__":
    final = main()
    assert final < 1e3, final
