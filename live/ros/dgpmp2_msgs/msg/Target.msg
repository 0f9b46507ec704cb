# One target vessel as dgpmp2 run takes it over ROS 1, in the mission's local frame (x east,
# y north, metres: the ENU frame of REP-103 at the mission's datum).
uint32 id        # stable id (an MMSI where there is one; at most 999999999)
float64 x        # east, m
float64 y        # north, m
float64 speed    # over ground, m/s
float64 course   # over ground, degrees clockwise from north
float64 length   # m (0: unknown)
float64 width    # m (0: unknown)
