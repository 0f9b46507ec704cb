#!/bin/sh
# --max-time nan (or inf) is accepted; with a goal the vessel never meets (goal velocity 50,50 m/s) the loop never ends
# (default --max-time 300 ends it in 0.8 s). Log memory grows while it runs.
timeout 20 ./target/release/dgpmp2 sim data/robustness/hang_sim_maxtime_nan.toml --max-time nan --json; echo "rc=$? (124 = killed by timeout)"
