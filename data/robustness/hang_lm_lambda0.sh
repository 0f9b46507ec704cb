#!/bin/sh
# planner.lm_lambda_initial = 0.0 passes validation ("finite and not negative") but LM's lambda *= 10 stays 0 on a
# rejected step: endless inner loop (gdb: factorgraph/src/optimizer.rs:662). Same file with 100.0 plans in 10 ms.
timeout 20 ./target/release/dgpmp2 plan data/robustness/hang_lm_lambda0_p2.toml --json; echo "rc=$?"
