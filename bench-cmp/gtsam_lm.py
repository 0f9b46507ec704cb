"""Times GTSAM's Levenberg-Marquardt (C++, from the Python wheel) on g2o pose graphs from the file's
initial guess, with a prior of variance 1e-6 on the first pose; one JSON line per data set."""
import json, statistics, sys, time
import gtsam

def main(directory, runs):
    for name in ["M3500", "manhattanOlson3500", "city10000"]:
        graph, initial = gtsam.readG2o(f"{directory}/{name}.g2o", False)
        first = min(initial.keys())
        graph.add(gtsam.PriorFactorPose2(first, initial.atPose2(first), gtsam.noiseModel.Diagonal.Variances([1e-6] * 3)))
        times, result, optimizer = [], None, None
        for _ in range(runs):
            optimizer = gtsam.LevenbergMarquardtOptimizer(graph, initial, gtsam.LevenbergMarquardtParams())
            t = time.perf_counter()
            result = optimizer.optimize()
            times.append(time.perf_counter() - t)
        print(json.dumps({"library": "gtsam", "set": name, "median_s": statistics.median(times),
                          "iterations": optimizer.iterations(), "final_error": graph.error(result)}))

if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5)
