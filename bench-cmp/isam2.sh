#!/usr/bin/env bash
# The incremental harness side by side with GTSAM 4.3's ISAM2, interleaved (compare_isam2.py).
# Usage: isam2.sh [DATA_DIR] [ROUNDS] [SET,SET,...]
set -euo pipefail
cd "$(dirname "$0")"
data="${1:-$(cd .. && pwd)/data/posegraph}"
rounds="${2:-3}"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
  .venv/bin/pip install -q gtsam==4.3.0
fi
(cd .. && cargo build -q --release)
python3 compare_isam2.py "$data" "$rounds" "$(pwd)/.venv/bin/python" ${3:+"$3"}
