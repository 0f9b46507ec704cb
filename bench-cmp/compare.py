"""Interleaved side-by-side: every round solves every data set once with each library, in a
rotating order, each solve in a fresh process; ratios are taken within a round (same minute of the
machine's drifting speed) and their median reported beside the median times."""
import json, statistics, subprocess, sys

data, rounds, python = sys.argv[1], int(sys.argv[2]), sys.argv[3]
sets = sys.argv[4].split(",") if len(sys.argv) > 4 else ["M3500", "manhattanOlson3500", "city10000", "sphere2500", "parking-garage"]
libs = ["ours", "factrs", "gtsam"]

def solve(lib, path):
    cmd = [python, "gtsam_one.py", path] if lib == "gtsam" else ["./target/release/bench-cmp", lib, path]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])

rows = {s: {l: [] for l in libs} for s in sets}
for r in range(rounds):
    for s in sets:
        path = f"{data}/{s}.g2o"
        order = libs[r % 3:] + libs[:r % 3]
        for lib in order:
            rows[s][lib].append(solve(lib, path))
    print(f"round {r + 1}/{rounds} done", file=sys.stderr)

print(f"{'data set':<20}{'ours':>10}{'factrs':>10}{'GTSAM':>10}{'factrs/ours':>13}{'GTSAM/ours':>12}   final errors (ours / factrs / GTSAM)")
for s in sets:
    t = {l: [x["seconds"] for x in rows[s][l]] for l in libs}
    med = {l: statistics.median(t[l]) for l in libs}
    rf = statistics.median(f / o for f, o in zip(t["factrs"], t["ours"]))
    rg = statistics.median(g / o for g, o in zip(t["gtsam"], t["ours"]))
    e = {l: rows[s][l][-1]["final_error"] for l in libs}
    print(f"{s:<20}{med['ours']:>9.4f}s{med['factrs']:>9.4f}s{med['gtsam']:>9.4f}s{rf:>13.2f}{rg:>12.2f}"
          f"   {e['ours']:.6g} / {e['factrs']:.6g} / {e['gtsam']:.6g}")
