#!/usr/bin/env bash
# Side by side in one run: factorgraph, factrs 0.3 and GTSAM 4.3 (C++ through its Python wheel) on
# the standard pose graphs; prints a table with the ratios. Reads ../data/posegraph.
set -euo pipefail
cd "$(dirname "$0")"
data="${1:-$(cd .. && pwd)/data/posegraph}"
runs="${2:-5}"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
  .venv/bin/pip install -q gtsam==4.3.0
fi
cargo build -q --release
out=$(mktemp)
./target/release/bench-cmp "$data" "$runs" >"$out"
.venv/bin/python gtsam_lm.py "$data" "$runs" >>"$out"
python3 - "$out" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
by = {(r["library"], r["set"]): r for r in rows}
print(f"{'data set':<20}{'factorgraph':>12}{'factrs':>10}{'GTSAM':>10}{'factrs/ours':>13}{'GTSAM/ours':>12}   final errors (ours / factrs / GTSAM)")
for s in ["M3500", "manhattanOlson3500", "city10000"]:
    o, f, g = by[("factorgraph", s)], by[("factrs", s)], by[("gtsam", s)]
    print(f"{s:<20}{o['median_s']:>11.4f}s{f['median_s']:>9.4f}s{g['median_s']:>9.4f}s"
          f"{f['median_s']/o['median_s']:>13.2f}{g['median_s']/o['median_s']:>12.2f}"
          f"   {o['final_error']:.3f} / {f['final_error']:.3f} / {g['final_error']:.3f}")
PY
rm -f "$out"
