#!/bin/sh
# the first line's tag block is \c:inf*..\ ; the other 19 lines are valid with c:1700000002.. ; 0 lines are replayed,
# rc 0, mission flown with no target (min_separation_m null). Same file without the first tag: 18 lines replayed.
./target/release/dgpmp2 sim scenarios/missions/ros_mission.toml --ais data/robustness/ais_first_tag_inf_drops_stream.nmea --datum 50.0,-4.0 --json
