# One simulated pedestrian (map frame, REP 103 units).
uint32 id                       # stable while the pedestrian exists; respawns get a new id
geometry_msgs/Point position    # [m], z = 0
geometry_msgs/Vector3 velocity  # [m/s], z = 0
float64 radius                  # [m] body radius
string flow                     # name of the flow (route) it walks
