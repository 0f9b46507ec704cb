"""Interleaved side by side of the incremental harness (issue 31): `dgpmp2 g2o FILE --incremental`
against GTSAM 4.3's ISAM2 (gtsam_isam2.py), both with ISAM2's defaults. Every round runs every data
set once with each, in a rotating order, each in a fresh process; ratios are taken within a round
(the same minute of this machine's drifting speed) and their medians reported beside the median
times. Peak memory is each process's maximum resident set (wait4)."""
import json, os, statistics, subprocess, sys

data, rounds, python = sys.argv[1], int(sys.argv[2]), sys.argv[3]
sets = sys.argv[4].split(",") if len(sys.argv) > 4 else ["M3500", "manhattanOlson3500", "city10000", "sphere2500", "parking-garage"]
ours_bin = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "target", "release", "dgpmp2")
libs = ["ours", "gtsam"]

def run(lib, path):
    cmd = [ours_bin, "g2o", path, "--incremental", "--json"] if lib == "ours" else [python, "gtsam_isam2.py", path]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        raise SystemExit(f"{' '.join(cmd)} failed")
    j = json.loads(out.strip().splitlines()[-1])
    seconds = j["total_ms"] / 1e3 if lib == "ours" else j["seconds"]
    return {"seconds": seconds, "p50": j["step_ms"]["p50"], "p99": j["step_ms"]["p99"], "max": j["step_ms"]["max"],
            "final_error": j["final_error"], "rss_mb": usage.ru_maxrss / 1024}

rows = {s: {l: [] for l in libs} for s in sets}
for r in range(rounds):
    for s in sets:
        for lib in (libs if r % 2 == 0 else libs[::-1]):
            rows[s][lib].append(run(lib, f"{data}/{s}.g2o"))
    print(f"round {r + 1}/{rounds} done", file=sys.stderr)

med = lambda xs: statistics.median(xs)
print(f"{'data set':<20}{'total ours':>11}{'GTSAM':>9}{'ratio':>7}{'p99 ours':>10}{'GTSAM':>8}{'ratio':>7}"
      f"{'p50 ours':>10}{'GTSAM':>8}{'max ours':>10}{'GTSAM':>8}{'MB ours':>9}{'GTSAM':>7}   final error (ours / GTSAM)")
for s in sets:
    o, g = rows[s]["ours"], rows[s]["gtsam"]
    ratio = lambda k: med([a[k] / b[k] for a, b in zip(o, g)])
    print(f"{s:<20}{med([x['seconds'] for x in o]):>10.2f}s{med([x['seconds'] for x in g]):>8.2f}s{ratio('seconds'):>7.2f}"
          f"{med([x['p99'] for x in o]):>8.1f}ms{med([x['p99'] for x in g]):>6.1f}ms{ratio('p99'):>7.2f}"
          f"{med([x['p50'] for x in o]):>8.3f}ms{med([x['p50'] for x in g]):>6.3f}ms"
          f"{med([x['max'] for x in o]):>8.1f}ms{med([x['max'] for x in g]):>6.1f}ms"
          f"{med([x['rss_mb'] for x in o]):>9.0f}{med([x['rss_mb'] for x in g]):>7.0f}"
          f"   {o[-1]['final_error']:.4f} / {g[-1]['final_error']:.4f}")
