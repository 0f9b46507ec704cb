#!/usr/bin/env bash
# Side by side, interleaved: factorgraph, factrs 0.3 and GTSAM 4.3 (C++ through its Python wheel)
# on the standard pose graphs, 2-D and 3-D; prints medians and the median within-round ratios.
# Usage: run.sh [DATA_DIR] [ROUNDS] [SET,SET,...]
set -euo pipefail
cd "$(dirname "$0")"
data="${1:-$(cd .. && pwd)/data/posegraph}"
rounds="${2:-7}"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
  .venv/bin/pip install -q gtsam==4.3.0
fi
cargo build -q --release
python3 compare.py "$data" "$rounds" "$(pwd)/.venv/bin/python" ${3:+"$3"}
