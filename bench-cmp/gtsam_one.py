"""One timed GTSAM 4.3 Levenberg-Marquardt solve (C++, through the Python wheel) of a g2o pose graph
from the file's initial guess, with a prior of variance 1e-6 on the first pose; one JSON line."""
import json, sys, time
import gtsam

path = sys.argv[1]
with open(path) as f:
    is3d = any(l.startswith("VERTEX_SE3") for l in f)
graph, initial = gtsam.readG2o(path, is3d)
first = min(initial.keys())
if is3d:
    graph.add(gtsam.PriorFactorPose3(first, initial.atPose3(first), gtsam.noiseModel.Diagonal.Variances([1e-6] * 6)))
else:
    graph.add(gtsam.PriorFactorPose2(first, initial.atPose2(first), gtsam.noiseModel.Diagonal.Variances([1e-6] * 3)))
optimizer = gtsam.LevenbergMarquardtOptimizer(graph, initial, gtsam.LevenbergMarquardtParams())
t = time.perf_counter()
result = optimizer.optimize()
dt = time.perf_counter() - t
print(json.dumps({"library": "gtsam", "seconds": dt, "iterations": optimizer.iterations(), "final_error": graph.error(result)}))
