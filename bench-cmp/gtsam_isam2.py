"""GTSAM 4.3's ISAM2 (C++, through the Python wheel) on the incremental harness of issue 31, the same
as `dgpmp2 g2o FILE --incremental` (factorgraph::isam2::harness): step i adds pose i (ascending id),
initialised from the current estimate of pose i-1 composed with the odometry edge i-1 -> i (the
file's pose where there is none), and every edge whose newer end is i; the first pose gets a prior of
variance 1e-6; a step is `update` plus reading the newest pose's estimate. ISAM2's defaults
(relinearize threshold 0.1, skip 10, Gauss-Newton, wildfire 0.001). One JSON line."""
import json, sys, time
import gtsam

path = sys.argv[1]
threshold = float(sys.argv[2]) if len(sys.argv) > 2 else 0.1
skip = int(sys.argv[3]) if len(sys.argv) > 3 else 10
with open(path) as f:
    is3d = any(l.startswith("VERTEX_SE3") for l in f)
graph, initial = gtsam.readG2o(path, is3d)
at = lambda v, k: v.atPose3(k) if is3d else v.atPose2(k)
ids = sorted(initial.keys())
rank = {k: i for i, k in enumerate(ids)}
by_newer = [[] for _ in ids]
for i in range(graph.size()):
    f = graph.at(i)
    if f is None:
        continue
    ks = f.keys()
    if len(ks) == 2 and ks[0] != ks[1]:
        by_newer[max(rank[ks[0]], rank[ks[1]])].append(f)
params = gtsam.ISAM2Params()
params.setRelinearizeThreshold(threshold)
params.relinearizeSkip = skip
isam = gtsam.ISAM2(params)
steps = []
start = time.perf_counter()
for i, key in enumerate(ids):
    t0 = time.perf_counter()
    g = gtsam.NonlinearFactorGraph()
    v = gtsam.Values()
    guess = at(initial, key)
    if i == 0:
        noise = gtsam.noiseModel.Diagonal.Variances([1e-6] * (6 if is3d else 3))
        g.add(gtsam.PriorFactorPose3(key, guess, noise) if is3d else gtsam.PriorFactorPose2(key, guess, noise))
    else:
        prev = ids[i - 1]
        for f in by_newer[i]:
            ks = list(f.keys())
            if sorted(ks) == sorted([prev, key]):
                m = f.measured()
                last = isam.calculateEstimatePose3(prev) if is3d else isam.calculateEstimatePose2(prev)
                guess = last.compose(m) if ks[0] == prev else last.compose(m.inverse())
                break
    for f in by_newer[i]:
        g.add(f)
    v.insert(key, guess)
    isam.update(g, v)
    _ = isam.calculateEstimatePose3(key) if is3d else isam.calculateEstimatePose2(key)
    steps.append(time.perf_counter() - t0)
if len(sys.argv) > 4:
    open(sys.argv[4], "w").write("\n".join(str(1e3 * t) for t in steps))
estimate = isam.calculateEstimate()
total = time.perf_counter() - start
whole = gtsam.NonlinearFactorGraph(graph)
first = ids[0]
noise = gtsam.noiseModel.Diagonal.Variances([1e-6] * (6 if is3d else 3))
whole.add(gtsam.PriorFactorPose3(first, at(initial, first), noise) if is3d else gtsam.PriorFactorPose2(first, at(initial, first), noise))
s = sorted(steps)
q = lambda p: s[min(len(s) - 1, max(0, int(-(-p * len(s) // 1)) - 1))]
print(json.dumps({"library": "gtsam-isam2", "seconds": total, "step_ms": {"p50": 1e3 * q(0.5), "p99": 1e3 * q(0.99), "max": 1e3 * s[-1]},
                  "final_error": whole.error(estimate)}))
